//! What a run will cost before it starts: the memory its recordings and traces hold and
//! the physics steps it simulates. Every key has its own range, but ranges multiply (10,000
//! trials of the longest demonstration, 1000 starts of an hour's swim); a run whose estimate
//! exceeds the machine is refused with the estimate, unless the scenario says
//! `allow_large_run = true` (`hsome experiment --force`).

use anyhow::Result;
use sim_mujoco::demonstrator::{SwimStep, TapRecord};
use sim_mujoco::salamander::SalamanderWorld;
use sim_mujoco::tapping::TappingWorld;

use super::{Plan, SwimPlan, TappingPlan};
use crate::trace::{SwimRow, TraceRow};

/// The estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cost {
    /// Bytes of recordings and traces held at once.
    pub bytes: f64,
    /// Physics steps simulated.
    pub physics_steps: f64,
}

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
    let bytes = trials
        * (demo_steps * (size_of::<TapRecord>() as f64)
            + e.reproduction.max_decisions as f64 * (size_of::<TraceRow>() as f64 + ROW_HEAP));
    let physics_steps = trials * (demo_steps + reproduction_steps) * world.substeps() as f64;
    Ok(Cost {
        bytes,
        physics_steps,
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
    let bytes = demo_steps * (size_of::<SwimStep>() as f64 + ROW_HEAP)
        + swim_steps * size_of::<SwimRow>() as f64;
    let physics_steps = (demo_steps + swim_steps) * world.substeps() as f64;
    Ok(Cost {
        bytes,
        physics_steps,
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
            "would hold about {:.1} GiB of recordings and traces in memory, more than the \
             {:.1} GiB allowed ({source})",
            gib(cost.bytes),
            gib(memory)
        )
    } else if cost.physics_steps > MAX_PHYSICS_STEPS {
        format!(
            "would simulate about {:.1e} physics steps, more than the {MAX_PHYSICS_STEPS:.0e} \
             allowed (about a day on one core)",
            cost.physics_steps
        )
    } else {
        return Ok(());
    };
    Err(plan.key_error(
        "allow_large_run",
        format!(
            "this run {problem}. Check the trials, starts and durations, or set \
             `allow_large_run = true` (`hsome experiment --force`) for a deliberate big run"
        ),
    ))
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
