//! What a run will cost before it starts: the memory its recordings, traces and trained
//! hierarchies hold, the physics steps it simulates and the work of training its bottom
//! maps. Every key has its own range, but ranges multiply (10,000 trials of the longest
//! demonstration, 1000 starts of an hour's swim, a 1024x1024 map trained for 10^8 steps); a
//! run whose estimate exceeds the machine is refused with the estimate, unless the scenario
//! says `allow_large_run = true` (`hsome experiment --force`).

use anyhow::Result;
use hsome_core::HierarchyConfig;
use sim_mujoco::demonstrator::{SwimStep, TapRecord};
use sim_mujoco::salamander::{self, SalamanderWorld};
use sim_mujoco::tapping::{self, TappingWorld};

use super::tapping::Training;
use super::{Plan, SwimPlan, TappingPlan};
use crate::trace::{SwimRow, TraceRow};

/// The estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cost {
    /// Bytes of recordings and traces held at once.
    pub bytes: f64,
    /// Physics steps simulated.
    pub physics_steps: f64,
    /// Weight-steps of the bottom maps' training ([`Maps::work`]).
    pub training_work: f64,
}

/// The bottom maps a run trains: how many, of which configuration, on samples of how many
/// values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Maps<'a> {
    pub config: &'a HierarchyConfig,
    pub count: usize,
    pub dim: usize,
}

impl Maps<'_> {
    fn weights(&self) -> f64 {
        let b = &self.config.bottom;
        (b.rows * b.cols) as f64 * self.dim as f64
    }

    /// Bytes the trained hierarchies hold at once, about: each bottom map's weights twice
    /// in `f64`, as stored and unscaled for the recall (the observation part, held a third
    /// time scaled, is left out).
    pub fn bytes(&self) -> f64 {
        self.count as f64 * self.weights() * 16.0
    }

    /// Weight-steps of the trainings: a training step may update or read every weight of
    /// its map (a Gaussian neighbourhood moves them all; a Moore step's search may read
    /// them all), so this bounds the work from above.
    pub fn work(&self) -> f64 {
        self.count as f64 * self.config.bottom.steps as f64 * self.weights()
    }
}

/// Most weight-steps of training a run may take unasked: about a day on one core at the
/// 1 ns a weight that a step costs once its map outgrows the caches (docs/performance.md,
/// "The cost model"); the paper's double tap, 20 maps of 12x12 for 100,000 steps, is
/// 3.7e9.
pub(crate) const MAX_TRAINING_WORK: f64 = 1e14;

/// Most physics steps a run may take unasked: about a day on one core of this project's
/// machine at the salamander's 10,000 steps a second.
const MAX_PHYSICS_STEPS: f64 = 1e9;
/// Heap a row's vectors add beyond its own size (level winners, an observation).
const ROW_HEAP: f64 = 64.0;

/// The tapping experiment: every trial's demonstration (each control period recorded) and
/// its reproduction (each decision traced, `sample_every` control periods apart).
pub(crate) fn tapping(plan: &Plan<TappingPlan>, world: &TappingWorld) -> Result<Cost> {
    let e = &plan.experiment;
    let t = &e.teacher;
    let period = world.control_period();
    let segments = t.taps as f64 * (t.approach + t.dwell + t.retract + t.pause);
    let demo_seconds = (t.settle + segments + t.to_rest + t.hold_rest) * (1.0 + t.timing_jitter);
    let demo_steps = demo_seconds / period;
    let reproduction_steps =
        e.reproduction.settle / period + (e.reproduction.max_decisions * t.sample_every) as f64;
    let trials = e.trials as f64;
    let maps = Maps {
        config: &plan.hierarchy,
        count: match e.training {
            Training::PerTrial => e.trials,
            Training::Pooled => 1,
        },
        dim: tapping::OBSERVATION.len() + tapping::ACTION_CHANNELS.len() + 1,
    };
    let bytes = trials
        * (demo_steps * (size_of::<TapRecord>() as f64)
            + e.reproduction.max_decisions as f64 * (size_of::<TraceRow>() as f64 + ROW_HEAP))
        + maps.bytes();
    let physics_steps = trials * (demo_steps + reproduction_steps) * world.substeps() as f64;
    Ok(Cost {
        bytes,
        physics_steps,
        training_work: maps.work(),
    })
}

/// The swim: the teacher's logs and, per trial, four swims traced every control period.
pub(crate) fn swim(plan: &Plan<SwimPlan>, world: &SalamanderWorld) -> Result<Cost> {
    let e = &plan.experiment;
    let period = world.control_period();
    let swims = e.teacher.max_swims.unwrap_or(e.teacher.swims);
    let demo_steps = swims as f64 * e.teacher.duration / period;
    let trials = (e.starts.len() + e.random_starts) as f64;
    let swim_steps = trials * 4.0 * e.duration / period;
    let maps = Maps {
        config: &plan.hierarchy,
        count: 1,
        dim: world.observation_channels().len() + salamander::ACTION_CHANNELS.len() + 1,
    };
    let bytes = demo_steps * (size_of::<SwimStep>() as f64 + ROW_HEAP)
        + swim_steps * size_of::<SwimRow>() as f64
        + maps.bytes();
    let physics_steps = (demo_steps + swim_steps) * world.substeps() as f64;
    Ok(Cost {
        bytes,
        physics_steps,
        training_work: maps.work(),
    })
}

/// Refuses a run that would not fit, naming the estimate, the limit and the way out.
pub(crate) fn check<E>(plan: &Plan<E>, cost: Cost) -> Result<()> {
    if plan.allow_large_run {
        return Ok(());
    }
    let (memory, source) = memory_limit();
    let gib = |b: f64| b / f64::from(1u32 << 30);
    let problem = if cost.bytes > memory {
        format!(
            "would hold about {:.1} GiB of recordings, traces and hierarchies in memory, more \
             than the {:.1} GiB allowed ({source})",
            gib(cost.bytes),
            gib(memory)
        )
    } else if cost.physics_steps > MAX_PHYSICS_STEPS {
        format!(
            "would simulate about {:.1e} physics steps, more than the {MAX_PHYSICS_STEPS:.0e} \
             allowed (about a day on one core)",
            cost.physics_steps
        )
    } else if let Some(problem) = training_problem(cost.training_work) {
        problem
    } else {
        return Ok(());
    };
    Err(plan.key_error(
        "allow_large_run",
        format!(
            "this run {problem}. Check the trials, starts and durations and the bottom \
             map's rows, cols and steps, or set \
             `allow_large_run = true` (`hsome experiment --force`) for a deliberate big run"
        ),
    ))
}

/// What is wrong with training for `work` weight-steps, if it is too much.
pub(crate) fn training_problem(work: f64) -> Option<String> {
    (work > MAX_TRAINING_WORK).then(|| {
        format!(
            "needs about {work:.1e} weight-steps of training (steps x nodes x sample values, \
             summed over its bottom maps), more than the {MAX_TRAINING_WORK:.0e} allowed (about \
             a day on one core)"
        )
    })
}

/// Half the memory the system reports available, or 8 GiB where it cannot be read.
fn memory_limit() -> (f64, &'static str) {
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
    });
    match available {
        Some(kib) => (kib * 1024.0 / 2.0, "half the memory available"),
        None => (
            8.0 * f64::from(1u32 << 30),
            "8 GiB where the available memory is unknown",
        ),
    }
}
