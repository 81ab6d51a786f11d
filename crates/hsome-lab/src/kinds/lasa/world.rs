//! The LASA benchmark's world: the dataset's shapes the plan names, read once, and the
//! planar point's model, loaded per fold at that fold's sampling period; and the folds.

use anyhow::Result;
use sim_mujoco::planar::PlanarWorld;
use std::time::Instant;

use super::data::{self, Recorded, Shape};
use super::plan::LasaPlan;
use super::task;
use crate::plan::Plan;

/// The physics steps a world may take, s (MuJoCo's own limits for the loader).
const DT_RANGE: (f64, f64) = (1e-5, 0.1);

/// The loaded world: the dataset's shapes the plan names. The model (`plan.model`) is
/// checked here and loaded once per fold, at that fold's sampling period.
pub(crate) struct LasaWorld {
    pub shapes: Vec<Shape>,
}

/// Reads the plan's shapes and checks that the model loads; returns the seconds it took.
pub(crate) fn load(plan: &Plan<LasaPlan>) -> Result<(LasaWorld, f64)> {
    let started = Instant::now();
    let s = &plan.experiment;
    let shapes = s
        .shapes
        .iter()
        .map(|name| data::read_shape(&s.data, name, DT_RANGE))
        .collect::<Result<Vec<_>>>()
        .map_err(|e| plan.key_error("data.folder", format!("{e:#}")))?;
    let dt = shapes
        .first()
        .and_then(|shape| shape.demos.first())
        .map_or(0.001, |d| d.dt);
    crate::runner::load_world(plan, |path| PlanarWorld::load(path, dt, s.observation))?;
    let world = LasaWorld { shapes };
    Ok((world, started.elapsed().as_secs_f64()))
}

/// Every (shape, held-out demonstration), in order.
pub(crate) fn folds(world: &LasaWorld) -> Vec<(usize, usize)> {
    world
        .shapes
        .iter()
        .enumerate()
        .flat_map(|(i, shape)| (0..shape.demos.len()).map(move |k| (i, k)))
        .collect()
}

/// The training demonstrations of fold `k`: every other one.
pub(crate) fn training(shape: &Shape, k: usize) -> Vec<&Recorded> {
    shape
        .demos
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != k)
        .map(|(_, d)| d)
        .collect()
}

/// The checks that need the dataset: every fold's hierarchy can encode its training
/// demonstrations, and the floor is within the folds there are.
pub(crate) fn check(plan: &Plan<LasaPlan>, world: &LasaWorld) -> Result<()> {
    let e = &plan.experiment;
    let shortest = world
        .shapes
        .iter()
        .flat_map(|s| &s.demos)
        .map(|d| task::kept(d.positions.len(), e.decide_every).len())
        .min()
        .unwrap_or(1);
    plan.check_encodes(shortest)?;
    let folds = folds(world).len();
    if e.criteria.min_success > folds {
        return Err(plan.key_error(
            "criteria.min_success",
            format!(
                "{} folds cannot reach the goal in {folds} folds",
                e.criteria.min_success
            ),
        ));
    }
    Ok(())
}
