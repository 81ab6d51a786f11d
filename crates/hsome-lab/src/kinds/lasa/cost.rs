//! What a LASA run will cost before it starts (`plan::cost` has the limits).

use anyhow::Result;

use super::plan::LasaPlan;
use super::world::{LasaWorld, folds};
use crate::plan::Plan;
use crate::plan::cost::{Cost, Maps};

/// Physics steps of the planar point one core simulates a second, about: the slow end of
/// what a LASA run measured on this project's machine (25 December 2026). Only the estimate
/// uses it.
const POINT_STEPS_PER_SECOND: f64 = 200_000.0;

/// Every fold trains one hierarchy and reproduces one demonstration per method; the run
/// keeps every reproduction (two numbers a sample).
pub(crate) fn estimate(plan: &Plan<LasaPlan>, world: &LasaWorld) -> Result<Cost> {
    let e = &plan.experiment;
    let folds = folds(world);
    let samples: f64 = folds
        .iter()
        .map(|&(i, k)| world.shapes[i].demos[k].positions.len() as f64)
        .sum();
    let maps = Maps {
        config: &plan.hierarchy,
        count: folds.len(),
        dim: e.observation.channels().len() + sim_mujoco::planar::ACTION_CHANNELS.len() + 1,
    };
    let methods = 2 + if e.python.is_some() { e.peers.len() } else { 0 };
    Ok(Cost {
        taught_bytes: maps.bytes(),
        traced_bytes: samples * methods as f64 * 16.0,
        teach_seconds: 0.0,
        reproduce_seconds: samples / POINT_STEPS_PER_SECOND,
        training_work: maps.work(),
    })
}
