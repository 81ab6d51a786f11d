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
use sim_mujoco::salamander::{ACTION_CHANNELS, SalamanderTrial, SalamanderWorld};

use super::metrics::{Area, SwimTrialResult, measure};
use super::plan::{RANDOM_START_CLEARANCE, SwimPlan};
use super::task;
use super::trace::{Decision, SwimRow};
use crate::plan::Plan;
use crate::runner::progress::Progress;
use crate::runner::seeds::{Stream, derive};
use crate::runner::timing::Phase::{Demonstrate, Reproduce, Train};
use crate::runner::timing::Timing;
use crate::runner::{load_world, training_set};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct SwimRun {
    pub recording: SwimRecording,
    /// The chunks, as the training set the hierarchy learned.
    pub training: TrainingSet,
    pub hierarchy: Hierarchy,
    pub hsome: Vec<Vec<SwimRow>>,
    pub baseline: Vec<Vec<SwimRow>>,
    /// The blind controllers' swims: the clear-water chunk for ever, and the chunks in a
    /// seeded random order.
    pub blind_clear: Vec<Vec<SwimRow>>,
    pub blind_random: Vec<Vec<SwimRow>>,
    pub results: Vec<SwimTrialResult>,
    pub timing: Timing,
    /// The pool floor, `[(x0, x1), (y0, y1)]`, m.
    pub pool: [(f64, f64); 2],
}

/// Who swims: every trial is one swim of each from the same start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Swimmer {
    Hsome,
    Cpg,
    /// Replays the clear-water chunk (the one whose initial observation is nearest 0) for
    /// ever, whatever the eyes see.
    BlindClear,
    /// Replays a chunk drawn at random (seeded) every period, whatever the eyes see.
    BlindRandom,
}

impl Swimmer {
    const ALL: [Swimmer; 4] = [
        Swimmer::Hsome,
        Swimmer::Cpg,
        Swimmer::BlindClear,
        Swimmer::BlindRandom,
    ];

    fn name(self) -> &'static str {
        match self {
            Swimmer::Hsome => "HSOME",
            Swimmer::Cpg => "CPG",
            Swimmer::BlindClear => "blind, clear-water chunk",
            Swimmer::BlindRandom => "blind, random chunks",
        }
    }
}

/// One swim's rows, and for HSOME the closed loop's own account (decision and physics time).
pub(crate) struct Swim {
    pub(crate) rows: Vec<SwimRow>,
    outcome: Option<LoopOutcome>,
}

/// Loads the plan's world; a missing or malformed model is an error naming the file.
pub fn load(plan: &Plan<SwimPlan>) -> Result<(SalamanderWorld, f64)> {
    let s = &plan.experiment;
    let (rays, window, observation) = (s.eye_rays, s.eye_window, s.observation);
    let summary = s.eye_summary;
    load_world(plan, |path| {
        Ok(SalamanderWorld::load(path)?
            .with_eye_rays(rays)?
            .with_eye_window(window)?
            .with_eye_summary(summary)
            .with_observation(observation))
    })
}

/// The plan's starts, then its random ones: each drawn from its own seeded stream,
/// uniformly over the pool and every heading, until the straight body lies at least
/// [`RANDOM_START_CLEARANCE`] m from every wall.
pub fn starts(plan: &Plan<SwimPlan>, world: &SalamanderWorld) -> Result<Vec<[f64; 3]>> {
    let s = &plan.experiment;
    let [(x0, x1), (y0, y1)] = world.pool();
    let mut out = s.starts.clone();
    for k in 0..s.random_starts {
        let mut rng = ChaCha8Rng::seed_from_u64(derive(plan.seed, Stream::SwimStart, k));
        let start = random_start(world, &mut rng).ok_or_else(|| {
            plan.key_error(
                "reproduction.random_starts",
                format!(
                    "no placement {RANDOM_START_CLEARANCE} m from the walls of the pool \
                     x [{x0}, {x1}], y [{y0}, {y1}] in {START_ATTEMPTS} draws"
                ),
            )
        })?;
        out.push(start);
    }
    Ok(out)
}

/// Draws of a random start before one is given up.
const START_ATTEMPTS: usize = 10_000;

/// A start drawn from `rng` uniformly over the pool and every heading, until the straight
/// body lies at least [`RANDOM_START_CLEARANCE`] m from every wall (`None` after
/// [`START_ATTEMPTS`] draws).
pub(crate) fn random_start(world: &SalamanderWorld, rng: &mut ChaCha8Rng) -> Option<[f64; 3]> {
    let [(x0, x1), (y0, y1)] = world.pool();
    (0..START_ATTEMPTS)
        .map(|_| {
            [
                rng.random_range(x0..x1),
                rng.random_range(y0..y1),
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            ]
        })
        .find(|&[x, y, yaw]| world.fits(x, y, yaw, RANDOM_START_CLEARANCE))
}

/// Records the plan's swimming demonstration and trains its one hierarchy on the chunks,
/// timing both phases.
pub(crate) fn teach(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    timing: &mut Timing,
    progress: &Progress,
) -> Result<(SwimRecording, TrainingSet, Hierarchy)> {
    let s = &plan.experiment;
    let recording = timing.phase(Demonstrate, progress, ("demonstrate", 1), |_| {
        s.teacher
            .demonstrate(world, derive(plan.seed, Stream::Demonstration, 0))
            .context("the swimming demonstrations")
    })?;

    let (training, hierarchy) = timing.phase(Train, progress, ("train", 1), |_| {
        let training = training_set(
            world.observation_channels(),
            &ACTION_CHANNELS,
            recording.demonstrations(),
        )?;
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
    Ok((recording, training, hierarchy))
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

    let (recording, training, hierarchy) = teach(plan, world, &mut timing, progress)?;

    let control_period = world.control_period();
    let steps = task::steps(s, control_period);
    let starts = &starts(plan, world)?;
    let jobs: Vec<(usize, Swimmer)> = (0..starts.len())
        .flat_map(|i| Swimmer::ALL.map(|who| (i, who)))
        .collect();
    let chunks: Vec<Vec<[f64; 10]>> = recording
        .chunks
        .iter()
        .map(|c| {
            c.demonstration
                .samples
                .iter()
                .map(|x| std::array::from_fn(|k| x.action[k]))
                .collect()
        })
        .collect();
    let clear = recording
        .chunks
        .iter()
        .enumerate()
        .min_by(|a, b| {
            a.1.initial_observation
                .abs()
                .total_cmp(&b.1.initial_observation.abs())
        })
        .map_or(0, |(k, _)| k);
    // Every trial is two independent swims; run all of them side by side.
    let swims: Vec<Swim> = timing.phase(Reproduce, progress, ("swim", jobs.len()), |bar| {
        jobs.par_iter()
            .map(|&(i, who)| {
                let out = match who {
                    Swimmer::Hsome => hsome_swim(world, &hierarchy, s.recall, starts[i], steps),
                    Swimmer::Cpg => cpg_swim(world, s, starts[i], steps),
                    Swimmer::BlindClear => {
                        blind_swim(world, &chunks, &mut |_| clear, starts[i], steps)
                    }
                    Swimmer::BlindRandom => {
                        let mut rng =
                            ChaCha8Rng::seed_from_u64(derive(plan.seed, Stream::BlindOrder, i));
                        let mut pick = |_: usize| rng.random_range(0..chunks.len());
                        blind_swim(world, &chunks, &mut pick, starts[i], steps)
                    }
                };
                bar.inc(1);
                out.with_context(|| format!("trial {i} ({})", who.name()))
            })
            .collect()
    })?;

    let (mut hsome, mut baseline) = (Vec::new(), Vec::new());
    let (mut blind_clear, mut blind_random) = (Vec::new(), Vec::new());
    for (&(_, who), swim) in jobs.iter().zip(swims) {
        if let Some(o) = swim.outcome {
            timing.hsome_decisions += o.decide_seconds;
            timing.physics += o.physics_seconds;
            timing.decisions += o.decisions;
        }
        match who {
            Swimmer::Hsome => hsome.push(swim.rows),
            Swimmer::Cpg => baseline.push(swim.rows),
            Swimmer::BlindClear => blind_clear.push(swim.rows),
            Swimmer::BlindRandom => blind_random.push(swim.rows),
        }
    }
    let [x, y] = world.pool();
    let area = Area { x, y };
    let results = (0..starts.len())
        .map(|i| {
            let m = |rows: &[SwimRow]| measure(rows, area, &s.criteria, control_period);
            let measured = [
                m(&hsome[i]),
                m(&baseline[i]),
                m(&blind_clear[i]),
                m(&blind_random[i]),
            ];
            task::judge(i, starts[i], measured, &s.criteria)
        })
        .collect();
    Ok(SwimRun {
        recording,
        training,
        hierarchy,
        hsome,
        baseline,
        blind_clear,
        blind_random,
        results,
        timing,
        pool: [x, y],
    })
}

fn row(
    t: &SalamanderTrial<'_>,
    observation: Vec<f64>,
    command: [f64; 10],
    decision: Option<Decision>,
) -> SwimRow {
    SwimRow {
        time: t.time(),
        observation,
        command,
        joints: t.joint_angles(),
        head: t.head_position(),
        root: t.root_pose(),
        eyes: t.eyes().into(),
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

/// A blind controller: every period, the chunk `pick(period)` chooses is replayed step by
/// step, whatever the eyes see. The eyes are still recorded, for the measures.
fn blind_swim(
    world: &SalamanderWorld,
    chunks: &[Vec<[f64; 10]>],
    pick: &mut dyn FnMut(usize) -> usize,
    start: [f64; 3],
    steps: usize,
) -> Result<Swim> {
    let mut t = placed(world, start)?;
    let mut rows = Vec::with_capacity(steps);
    let mut chunk = &chunks[pick(0)];
    for step in 0..steps {
        let k = step % chunk.len();
        if k == 0 && step > 0 {
            chunk = &chunks[pick(step / chunk.len())];
        }
        let o = t.observe();
        let command = chunk[k];
        t.command(&command)?;
        t.advance()?;
        rows.push(row(&t, o, command, None));
    }
    Ok(Swim {
        rows,
        outcome: None,
    })
}

/// The baseline: the same CPG and feedback the demonstrator swims with.
fn cpg_swim(world: &SalamanderWorld, s: &SwimPlan, start: [f64; 3], steps: usize) -> Result<Swim> {
    cpg_swim_watched(world, s, start, steps, &mut |_| {})
}

/// [`cpg_swim`], showing `watch` the swimmer at the start and after every control period
/// (for videos); returns the rows.
pub(crate) fn cpg_swim_watched(
    world: &SalamanderWorld,
    s: &SwimPlan,
    start: [f64; 3],
    steps: usize,
    watch: &mut dyn FnMut(&SalamanderTrial<'_>),
) -> Result<Swim> {
    let mut t = placed(world, start)?;
    watch(&t);
    let mut cpg = Cpg::new(s.teacher.cpg.clone())?;
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (left, right) = t.eyes();
        let observation = t.observe();
        let command = cpg.step(spine_offset(left, right));
        t.command(&command)?;
        t.advance()?;
        watch(&t);
        rows.push(row(&t, observation, command, None));
    }
    Ok(Swim {
        rows,
        outcome: None,
    })
}

struct Log<'a> {
    /// Sees the swimmer after every control period (a video's recorder, or nothing).
    watch: &'a mut dyn FnMut(&SalamanderTrial<'_>),
    rows: Vec<SwimRow>,
    pending: Option<(Vec<f64>, [f64; 10], Decision)>,
}

impl LoopObserver<SalamanderTrial<'_>> for Log<'_> {
    fn decided(&mut self, _: &SalamanderTrial<'_>, o: &[f64], step: &StepView<'_>) {
        let mut command = [0.0; 10];
        command.copy_from_slice(step.command);
        let decision = Decision {
            node: step.winner,
            period_step: step.period_step,
            reprimed: step.reprimed,
            im: step.input_match,
            hm: step.historical_match,
            ap: step.activation_potential,
        };
        self.pending = Some((o.to_vec(), command, decision));
    }

    fn advanced(&mut self, t: &SalamanderTrial<'_>) {
        (self.watch)(t);
        if let Some((o, c, d)) = &self.pending {
            self.rows.push(row(t, o.clone(), *c, Some(*d)));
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
    hsome_swim_watched(world, hierarchy, config, start, steps, &mut |_| {})
}

/// [`hsome_swim`], showing `watch` the swimmer at the start and after every control period
/// (for videos).
pub(crate) fn hsome_swim_watched(
    world: &SalamanderWorld,
    hierarchy: &Hierarchy,
    config: RecallConfig,
    start: [f64; 3],
    steps: usize,
    watch: &mut dyn FnMut(&SalamanderTrial<'_>),
) -> Result<Swim> {
    let mut t = placed(world, start)?;
    watch(&t);
    let mut recall = Recall::new(hierarchy, config)?;
    let plan = LoopPlan {
        decisions: steps,
        hold: 1,
        ..LoopPlan::default()
    };
    let mut log = Log {
        watch,
        rows: Vec::new(),
        pending: None,
    };
    let outcome = reproduce(&mut t, &mut recall, &plan, &mut log)?;
    Ok(Swim {
        rows: log.rows,
        outcome: Some(outcome),
    })
}
