//! What a tapping run will cost before it starts (`plan::cost` has the limits).

use anyhow::Result;
use sim_mujoco::demonstrator::TapRecord;
use sim_mujoco::tapping::{self, TappingWorld};

use super::plan::{TappingPlan, Training};
use super::trace::TraceRow;
use crate::plan::Plan;
use crate::plan::cost::{Cost, Maps, ROW_HEAP};

/// Physics steps one core simulates a second, about: the slow end of what `hsome bench sim`
/// measured on this project's machine (24 December 2026: 39,500 to 48,300 for the tapping pair).
/// Only the estimate uses it.
const TAPPING_STEPS_PER_SECOND: f64 = 40_000.0;

/// The tapping experiment: every trial's demonstration (each control period recorded) and
/// its reproduction (each decision traced, `sample_every` control periods apart).
pub(crate) fn estimate(plan: &Plan<TappingPlan>, world: &TappingWorld) -> Result<Cost> {
    let e = &plan.experiment;
    let t = &e.teacher;
    let period = world.control_period();
    let segments = t.taps as f64 * (t.approach + t.dwell + t.retract + t.pause);
    let demo_seconds = (t.settle + segments + t.to_rest + t.hold_rest) * (1.0 + t.timing_jitter);
    let demo_periods = demo_seconds / period;
    let reproduction_periods =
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
    let per_period = world.substeps() as f64 / TAPPING_STEPS_PER_SECOND;
    Ok(Cost {
        taught_bytes: trials * demo_periods * (size_of::<TapRecord>() as f64) + maps.bytes(),
        traced_bytes: trials
            * e.reproduction.max_decisions as f64
            * (size_of::<TraceRow>() as f64 + ROW_HEAP),
        teach_seconds: trials * demo_periods * per_period,
        reproduce_seconds: trials * reproduction_periods * per_period,
        training_work: maps.work(),
    })
}
