//! What a swim run will cost before it starts (`plan::cost` has the limits).

use anyhow::Result;
use sim_mujoco::demonstrator::SwimStep;
use sim_mujoco::salamander::{self, SalamanderWorld};

use super::plan::SwimPlan;
use super::trace::SwimRow;
use crate::plan::Plan;
use crate::plan::cost::{Cost, Maps, ROW_HEAP};

/// Physics steps one core simulates a second, about: the slow end of what `hsome bench sim`
/// measured on this project's machine (24 December 2026: 7,100 to 8,200
/// for the salamander's aquarium). Only the estimate uses it.
const SALAMANDER_STEPS_PER_SECOND: f64 = 8_000.0;

/// The swim: the teacher's logs and, per trial, four swims traced every control period.
pub(crate) fn estimate(plan: &Plan<SwimPlan>, world: &SalamanderWorld) -> Result<Cost> {
    let e = &plan.experiment;
    let period = world.control_period();
    let swims = e.teacher.max_swims.unwrap_or(e.teacher.swims);
    let demo_periods = swims as f64 * e.teacher.duration / period;
    let trials = (e.starts.len() + e.random_starts) as f64;
    let swim_periods = trials * 4.0 * e.duration / period;
    let maps = Maps {
        config: &plan.hierarchy,
        count: 1,
        dim: world.observation_channels().len() + salamander::ACTION_CHANNELS.len() + 1,
    };
    let per_period = world.substeps() as f64 / SALAMANDER_STEPS_PER_SECOND;
    Ok(Cost {
        taught_bytes: demo_periods * (size_of::<SwimStep>() as f64 + ROW_HEAP) + maps.bytes(),
        traced_bytes: swim_periods * size_of::<SwimRow>() as f64,
        teach_seconds: demo_periods * per_period,
        reproduce_seconds: swim_periods * per_period,
        training_work: maps.work(),
    })
}
