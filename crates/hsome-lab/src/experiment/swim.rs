//! The salamander experiment (paper IV-B, V-B): the CPG with wall-avoidance feedback swims
//! long demonstrations, ten one-period chunks are kept, one hierarchy is trained on them, and
//! HSOME swims endogenously (STM reset every period) from each start, side by side with the
//! CPG from the same start, pool and duration.

use anyhow::{Context, Result};
use hsome_core::{Hierarchy, Recall, RecallConfig, StepView, TrainingSet};
use rayon::prelude::*;
use serde::Serialize;
use sim_mujoco::World;
use sim_mujoco::closed_loop::{LoopObserver, LoopPlan, reproduce};
use sim_mujoco::cpg::{Cpg, spine_offset};
use sim_mujoco::demonstrator::SwimRecording;
use sim_mujoco::salamander::{
    ACTION_CHANNELS, OBSERVATION_CHANNELS, SalamanderTrial, SalamanderWorld,
};
use std::time::Instant;

use super::output::{Timing, load_model, training_set};
use super::progress::Progress;
use super::seeds::{Stream, derive};
use crate::metrics::{Area, coverage, episodes, longest_stuck, mean_speed, oscillation};
use crate::scenario::{Loaded, SwimScenario, selection_weights};

/// The first seconds, from a straight body at rest, are left out of the oscillation measure.
const START_UP_S: f64 = 2.0;
/// Speed is measured over 1-s windows so the head's sway averages out.
const SPEED_WINDOW_S: f64 = 1.0;

/// One control period of a swim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimRow {
    pub time: f64,
    pub observation: [f64; 2],
    pub command: [f64; 10],
    pub joints: [f64; 10],
    pub head: [f64; 3],
    pub touching_wall: bool,
    /// HSOME's winning bottom node and its selection terms (`None` for the CPG).
    pub decision: Option<Decision>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decision {
    pub node: usize,
    pub period_step: usize,
    pub im: f64,
    pub hm: f64,
    pub ap: f64,
}

/// The measures of one swim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimMeasures {
    /// Fraction of the pool's cells the head visited.
    pub coverage: f64,
    /// Mean speed over 1-s windows, m/s.
    pub speed: f64,
    /// Longest stretch spent within the stuck radius, s.
    pub longest_stuck: f64,
    /// Separate episodes of touching a wall.
    pub wall_contacts: usize,
    /// Control periods spent touching a wall.
    pub periods_touching_wall: usize,
    /// Standard deviation of the tail joint after the start-up, rad: the oscillation.
    pub tail_oscillation: f64,
}

/// One trial: HSOME and the CPG from the same start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimTrialResult {
    pub trial: usize,
    pub start: [f64; 3],
    pub hsome: SwimMeasures,
    pub baseline: SwimMeasures,
    pub coverage_ratio: f64,
    pub speed_ratio: f64,
    pub success: bool,
}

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

/// One swim's rows, and for HSOME its decision and physics seconds and decision count.
type Swim = (Vec<SwimRow>, Option<(f64, f64, usize)>);

/// Loads the scenario's world; a missing or malformed model is an error naming the file.
pub fn load_world(loaded: &Loaded<SwimScenario>) -> Result<(SalamanderWorld, f64)> {
    load_model(loaded, &loaded.scenario.world.model, SalamanderWorld::load)
}

pub fn run(
    loaded: &Loaded<SwimScenario>,
    world: &SalamanderWorld,
    load_seconds: f64,
    progress: &Progress,
) -> Result<SwimRun> {
    let s = &loaded.scenario;
    let mut timing = Timing {
        load: load_seconds,
        ..Timing::default()
    };

    let phase = Instant::now();
    let bar = progress.bar("demonstrate", 1);
    let recording = s
        .demonstrator
        .demonstrate(world, derive(s.seed, Stream::Demonstration, 0))
        .context("the swimming demonstrations")?;
    bar.finish();
    timing.demonstrate = phase.elapsed().as_secs_f64();

    let phase = Instant::now();
    let bar = progress.bar("train", 1);
    let training = training_set(
        &OBSERVATION_CHANNELS,
        &ACTION_CHANNELS,
        recording.demonstrations(),
    )?;
    let mut config = loaded.hierarchy.clone();
    config.bottom.seed = derive(s.seed, Stream::Som, 0);
    let hierarchy = Hierarchy::train(&config, &training).with_context(|| {
        format!(
            "training the hierarchy of {}",
            loaded.hierarchy_path.display()
        )
    })?;
    bar.finish();
    timing.train = phase.elapsed().as_secs_f64();

    let phase = Instant::now();
    let weights = selection_weights(&loaded.file, s.reproduction.weights)?;
    // Endogenous rhythm (paper III-F): every chunk-long period is primed anew by the input.
    let config = RecallConfig {
        period: Some(s.demonstrator.chunk),
        historical_match: s.reproduction.historical_match,
        ..RecallConfig::new(weights)
    };
    let control_period = world.trial()?.control_period();
    let steps = (s.reproduction.duration / control_period).round() as usize;
    let starts = &s.reproduction.starts;
    let bar = progress.bar("swim", 2 * starts.len());
    // Every trial is two independent swims; run all of them side by side.
    let swims: Vec<Swim> = (0..2 * starts.len())
        .into_par_iter()
        .map(|k| {
            let start = starts[k / 2];
            let out = if k % 2 == 0 {
                hsome_swim(world, &hierarchy, config, start, steps).map(|(rows, t)| (rows, Some(t)))
            } else {
                cpg_swim(world, s, start, steps).map(|rows| (rows, None))
            };
            bar.inc(1);
            out.with_context(|| {
                format!(
                    "trial {} ({})",
                    k / 2,
                    if k % 2 == 0 { "HSOME" } else { "CPG" }
                )
            })
        })
        .collect::<Result<_>>()?;
    bar.finish();
    timing.reproduce = phase.elapsed().as_secs_f64();

    let (mut hsome, mut baseline) = (Vec::new(), Vec::new());
    for (k, (rows, t)) in swims.into_iter().enumerate() {
        if let Some((decide, physics, decisions)) = t {
            timing.hsome_decisions += decide;
            timing.physics += physics;
            timing.decisions += decisions;
        }
        if k % 2 == 0 {
            hsome.push(rows)
        } else {
            baseline.push(rows)
        }
    }
    let [x, y] = world.pool();
    let area = Area { x, y };
    let results = (0..starts.len())
        .map(|i| {
            let h = measure(&hsome[i], area, s, control_period);
            let b = measure(&baseline[i], area, s, control_period);
            let coverage_ratio = h.coverage / b.coverage.max(1e-12);
            let speed_ratio = h.speed / b.speed.max(1e-12);
            let c = &s.criteria;
            let success = coverage_ratio >= c.coverage_ratio
                && speed_ratio >= c.speed_ratio
                && h.longest_stuck <= c.max_stuck;
            SwimTrialResult {
                trial: i,
                start: starts[i],
                hsome: h,
                baseline: b,
                coverage_ratio,
                speed_ratio,
                success,
            }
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

fn measure(rows: &[SwimRow], area: Area, s: &SwimScenario, dt: f64) -> SwimMeasures {
    let path: Vec<[f64; 2]> = rows.iter().map(|r| [r.head[0], r.head[1]]).collect();
    let touching: Vec<bool> = rows.iter().map(|r| r.touching_wall).collect();
    let skip = ((START_UP_S / dt).round() as usize).min(rows.len());
    let tail: Vec<f64> = rows[skip..].iter().map(|r| r.joints[5]).collect();
    SwimMeasures {
        coverage: coverage(&path, area, s.criteria.cell),
        speed: mean_speed(&path, dt, (SPEED_WINDOW_S / dt).round() as usize),
        longest_stuck: longest_stuck(&path, dt, s.criteria.stuck_radius),
        wall_contacts: episodes(&touching),
        periods_touching_wall: touching.iter().filter(|&&t| t).count(),
        tail_oscillation: oscillation(&tail).0,
    }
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
fn cpg_swim(
    world: &SalamanderWorld,
    s: &SwimScenario,
    start: [f64; 3],
    steps: usize,
) -> Result<Vec<SwimRow>> {
    let mut t = placed(world, start)?;
    let mut cpg = Cpg::new(s.demonstrator.cpg.clone())?;
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (left, right) = t.eyes();
        let observation = [t.proximity_diff(), if t.swimming() { 1.0 } else { 0.0 }];
        let command = cpg.step(spine_offset(left, right));
        t.command(&command)?;
        t.advance()?;
        rows.push(row(&t, observation, command, None));
    }
    Ok(rows)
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
) -> Result<(Vec<SwimRow>, (f64, f64, usize))> {
    let mut t = placed(world, start)?;
    let mut recall = Recall::new(hierarchy, config)?;
    let plan = LoopPlan {
        decisions: steps,
        hold: 1,
        ..LoopPlan::default()
    };
    let mut log = Log::default();
    let outcome = reproduce(&mut t, &mut recall, &plan, &mut log)?;
    Ok((
        log.rows,
        (
            outcome.decide_seconds,
            outcome.physics_seconds,
            outcome.decisions,
        ),
    ))
}
