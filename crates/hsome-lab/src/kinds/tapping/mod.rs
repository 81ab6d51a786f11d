//! The tactile-gesture experiments (paper IV-A, V-A: the double tap, the push, the single
//! tap): per trial, one scripted kinesthetic demonstration, one hierarchy trained on it and
//! one HSOME reproduction, measured by the taps the receiver's skin felt and the pose the
//! producer's arm ended in. `task.rs` names the task: what the producer observes, what the
//! demonstrations reward, when a reproduction ends and what counts as a success.

pub(crate) mod cost;
mod figures;
pub(crate) mod metrics;
pub(crate) mod plan;
mod report;
pub(crate) mod runner;
mod summary;
mod task;
mod trace;
#[cfg(feature = "video")]
mod video;
#[cfg(feature = "viewer")]
mod view;

use crate::kind::{Experiment, Planned, Scenario};
use crate::plan::cost::Cost;
use crate::plan::{ConfigFile, Override, Plan};
use crate::report::{Drawn, Written};
use crate::run_folder::RunFolder;
use crate::runner::progress::Progress;
use anyhow::Result;
use sim_mujoco::tapping::TappingWorld;
use std::path::Path;

/// The tapping plan of `scenario`, if it is a tapping scenario: for `hsome tune`, which
/// searches tapping scenarios only.
pub(crate) fn plan_of(scenario: &dyn Scenario) -> Option<&Plan<plan::TappingPlan>> {
    scenario
        .as_any()
        .downcast_ref::<Planned<Tapping>>()
        .map(|p| &p.0)
}

/// The tapping experiment kind (`experiment = "tapping"`).
#[derive(Debug)]
pub(crate) struct Tapping;

impl Experiment for Tapping {
    const NAME: &'static str = "tapping";
    type Part = plan::TappingPlan;
    type World = TappingWorld;
    type Summary = summary::TappingSummary;
    type Run = runner::TappingRun;

    fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<Self::Part>> {
        plan::plan(file, hierarchy)
    }

    fn load(plan: &Plan<Self::Part>) -> Result<(TappingWorld, f64)> {
        runner::load(plan)
    }

    fn check(plan: &Plan<Self::Part>, world: &TappingWorld) -> Result<Cost> {
        // The cost first: a run too large for the machine is refused before anything else.
        let cost = crate::plan::cost::check(plan, cost::estimate(plan, world)?)?;
        plan::check_world(plan, world)?;
        Ok(cost)
    }

    fn run(
        plan: &Plan<Self::Part>,
        world: &TappingWorld,
        load_seconds: f64,
        progress: &Progress,
    ) -> Result<Self::Run> {
        runner::run(plan, world, load_seconds, progress)
    }

    fn write(
        folder: &RunFolder,
        plan: &Plan<Self::Part>,
        run: &Self::Run,
        threads: usize,
    ) -> Result<Written> {
        report::write(folder, plan, run, threads)
    }

    fn figures(folder: &Path) -> Result<Vec<Drawn>> {
        figures::figures(folder)
    }

    #[cfg(feature = "video")]
    const PANES: &'static str =
        "Left: the demonstration; right: HSOME's reproduction, on one clock.";

    #[cfg(feature = "video")]
    fn render(
        plan: &Plan<Self::Part>,
        world: &TappingWorld,
        folder: &Path,
        summary: &summary::TappingSummary,
        trial: usize,
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<crate::video::Encoded> {
        video::render(plan, world, folder, summary, trial, options, out)
    }

    #[cfg(feature = "viewer")]
    fn view(
        plan: &Plan<Self::Part>,
        world: &TappingWorld,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown> {
        view::view(plan, world, run, source, options)
    }
}
