//! The runners: each takes a checked plan and its loaded world, records the demonstrations,
//! trains the hierarchies and reproduces every trial in parallel, and returns what the run
//! produced for the report to write.

pub mod progress;
pub(crate) mod seeds;
pub(crate) mod timing;

use crate::plan::Plan;
use anyhow::Result;
use hsome_core::{Demonstration, TrainingSet};
use sim_mujoco::{Channel, SimError, channel_names};
use std::path::Path;
use std::time::Instant;

/// Loads the plan's MJCF file with `load`, timing it; an error names the scenario's key.
pub(crate) fn load_world<E, W>(
    plan: &Plan<E>,
    load: impl Fn(&Path) -> Result<W, SimError>,
) -> Result<(W, f64)> {
    let started = Instant::now();
    // MuJoCo's loader would wait for ever on a named pipe.
    crate::input::check_file(&plan.model, "the model", crate::input::MAX_DATA_BYTES)
        .map_err(|e| plan.key_error("world.model", format!("{e:#}")))?;
    let world = load(&plan.model).map_err(|e| plan.key_error("world.model", e.to_string()))?;
    Ok((world, started.elapsed().as_secs_f64()))
}

/// A training set on a world's channels.
pub(crate) fn training_set(
    observations: &[Channel],
    actions: &[&str],
    demos: Vec<Demonstration>,
) -> Result<TrainingSet> {
    let actions = actions.iter().map(|n| (*n).to_owned()).collect();
    Ok(TrainingSet::new(
        channel_names(observations),
        actions,
        demos,
    )?)
}
