//! The salamander experiment (paper IV-B, V-B): the CPG with wall-avoidance feedback swims
//! long demonstrations, ten one-period chunks are kept, one hierarchy is trained on them, and
//! HSOME swims endogenously (STM reset every period) from each start, side by side with the
//! CPG from the same start, pool and duration.

use anyhow::{Context, Result};
use hsome_core::{Hierarchy, Recall, RecallConfig, StepView, TrainingSet};
use rayon::prelude::*;
use sim_mujoco::World;
use sim_mujoco::closed_loop::{LoopObserver, LoopOutcome, LoopPlan, reproduce};
use sim_mujoco::cpg::{Cpg, spine_offset};
use sim_mujoco::demonstrator::SwimRecording;
use sim_mujoco::salamander::{ACTION_CHANNELS, OBSERVATION, SalamanderTrial, SalamanderWorld};

use super::progress::Progress;
use super::seeds::{Stream, derive};
use super::timing::Phase::{Demonstrate, Reproduce, Train};
use super::timing::Timing;
use super::{load_world, training_set};
use crate::metrics::swim::{Area, SwimTrialResult, compare, measure};
use crate::plan::{Plan, SwimPlan};
use crate::trace::{Decision, SwimRow};

#[derive(Debug)]
pub struct SwimRun {
    pub recording: SwimRecording,
    /// The chunks, as the training set the hierarchy learned.
    pub training: TrainingSet,
    pub hierarchy: Hierarchy,
    pub hsome: Vec<Vec<SwimRow>>,
    pub baseline: Vec<Vec<SwimRow>>,
    pub results: Vec<SwimTrialResult>,
    pub timing: Timing,
    pub control_period: f64,
    /// The pool floor, `[(x0, x1), (y0, y1)]`, m.
    pub pool: [(f64, f64); 2],
}

/// Who swims: every trial is one swim of each from the same start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Swimmer {
    Hsome,
    Cpg,
}

/// One swim's rows, and for HSOME the closed loop's own account (decision and physics time).
struct Swim {
    rows: Vec<SwimRow>,
    outcome: Option<LoopOutcome>,
}

/// Loads the plan's world; a missing or malformed model is an error naming the file.
pub fn load(plan: &Plan<SwimPlan>) -> Result<(SalamanderWorld, f64)> {
    load_world(plan, SalamanderWorld::load)
}

/// Runs every phase of a swim plan in `world`.
pub fn run(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    load_seconds: f64,
    progress: &Progress,
) -> Result<SwimRun> {
    let s = &plan.experiment;
    let mut timing = Timing {
        load: load_seconds,
        ..Timing::default()
    };

    let recording = timing.phase(Demonstrate, progress, ("demonstrate", 1), |_| {
        s.teacher
            .demonstrate(world, derive(plan.seed, Stream::Demonstration, 0))
            .context("the swimming demonstrations")
    })?;

    let (training, hierarchy) = timing.phase(Train, progress, ("train", 1), |_| {
        let training = training_set(&OBSERVATION, &ACTION_CHANNELS, recording.demonstrations())?;
        let mut config = plan.hierarchy.clone();
        config.bottom.seed = derive(plan.seed, Stream::Som, 0);
        let hierarchy = Hierarchy::train(&config, &training).with_context(|| {
            format!(
                "training the hierarchy of {}",
                plan.hierarchy_path.display()
            )
        })?;
        Ok((training, hierarchy))
    })?;

    let control_period = world.trial()?.control_period();
    let steps = (s.duration / control_period).round() as usize;
    let starts = &s.starts;
    let jobs: Vec<(usize, Swimmer)> = (0..starts.len())
        .flat_map(|i| [(i, Swimmer::Hsome), (i, Swimmer::Cpg)])
        .collect();
    // Every trial is two independent swims; run all of them side by side.
    let swims: Vec<Swim> = timing.phase(Reproduce, progress, ("swim", jobs.len()), |bar| {
        jobs.par_iter()
            .map(|&(i, who)| {
                let out = match who {
                    Swimmer::Hsome => hsome_swim(world, &hierarchy, s.recall, starts[i], steps),
                    Swimmer::Cpg => cpg_swim(world, s, starts[i], steps),
                };
                bar.inc(1);
                out.with_context(|| {
                    format!(
                        "trial {i} ({})",
                        match who {
                            Swimmer::Hsome => "HSOME",
                            Swimmer::Cpg => "CPG",
                        }
                    )
                })
            })
            .collect()
    })?;

    let (mut hsome, mut baseline) = (Vec::new(), Vec::new());
    for (&(_, who), swim) in jobs.iter().zip(swims) {
        if let Some(o) = swim.outcome {
            timing.hsome_decisions += o.decide_seconds;
            timing.physics += o.physics_seconds;
            timing.decisions += o.decisions;
        }
        match who {
            Swimmer::Hsome => hsome.push(swim.rows),
            Swimmer::Cpg => baseline.push(swim.rows),
        }
    }
    let [x, y] = world.pool();
    let area = Area { x, y };
    let results = (0..starts.len())
        .map(|i| {
            let h = measure(&hsome[i], area, &s.criteria, control_period);
            let b = measure(&baseline[i], area, &s.criteria, control_period);
            compare(i, starts[i], h, b, &s.criteria)
        })
        .collect();
    Ok(SwimRun {
        recording,
        training,
        hierarchy,
        hsome,
        baseline,
        results,
        timing,
        control_period,
        pool: [x, y],
    })
}

fn row(
    t: &SalamanderTrial<'_>,
    observation: [f64; 2],
    command: [f64; 10],
    decision: Option<Decision>,
) -> SwimRow {
    SwimRow {
        time: t.time(),
        observation,
        command,
        joints: t.joint_angles(),
        head: t.head_position(),
        touching_wall: t.touching_wall(),
        decision,
    }
}

fn placed<'w>(world: &'w SalamanderWorld, start: [f64; 3]) -> Result<SalamanderTrial<'w>> {
    let mut t = world.trial()?;
    t.place(start[0], start[1], start[2])
        .with_context(|| format!("start {start:?}"))?;
    Ok(t)
}

/// The baseline: the same CPG and feedback the demonstrator swims with.
fn cpg_swim(world: &SalamanderWorld, s: &SwimPlan, start: [f64; 3], steps: usize) -> Result<Swim> {
    let mut t = placed(world, start)?;
    let mut cpg = Cpg::new(s.teacher.cpg.clone())?;
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (left, right) = t.eyes();
        let o = t.observe();
        let observation = [o[0], o[1]];
        let command = cpg.step(spine_offset(left, right));
        t.command(&command)?;
        t.advance()?;
        rows.push(row(&t, observation, command, None));
    }
    Ok(Swim {
        rows,
        outcome: None,
    })
}

#[derive(Debug, Default)]
struct Log {
    rows: Vec<SwimRow>,
    pending: Option<([f64; 2], [f64; 10], Decision)>,
}

impl LoopObserver<SalamanderTrial<'_>> for Log {
    fn decided(&mut self, _: &SalamanderTrial<'_>, o: &[f64], step: &StepView<'_>) {
        let mut command = [0.0; 10];
        command.copy_from_slice(step.command);
        let decision = Decision {
            node: step.winner,
            period_step: step.period_step,
            im: step.input_match,
            hm: step.historical_match,
            ap: step.activation_potential,
        };
        self.pending = Some(([o[0], o.get(1).copied().unwrap_or(0.0)], command, decision));
    }

    fn advanced(&mut self, t: &SalamanderTrial<'_>) {
        if let Some((o, c, d)) = self.pending {
            self.rows.push(row(t, o, c, Some(d)));
        }
    }
}

/// HSOME in endogenous mode: one decision per control period, STM reset every chunk.
fn hsome_swim(
    world: &SalamanderWorld,
    hierarchy: &Hierarchy,
    config: RecallConfig,
    start: [f64; 3],
    steps: usize,
) -> Result<Swim> {
    let mut t = placed(world, start)?;
    let mut recall = Recall::new(hierarchy, config)?;
    let plan = LoopPlan {
        decisions: steps,
        hold: 1,
        ..LoopPlan::default()
    };
    let mut log = Log::default();
    let outcome = reproduce(&mut t, &mut recall, &plan, &mut log)?;
    Ok(Swim {
        rows: log.rows,
        outcome: Some(outcome),
    })
}
