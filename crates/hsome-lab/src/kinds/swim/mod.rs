//! The salamander's swim (paper IV-B, V-B): the CPG with wall-avoidance feedback swims long
//! demonstrations, one-period chunks of them are kept, one hierarchy is trained on them, and
//! HSOME swims endogenously from each start beside the CPG and two blind replays. `task.rs`
//! names the task: what the salamander observes, what the demonstrations reward, when a swim
//! ends and what counts as a success.

mod cost;
mod figures;
pub(crate) mod metrics;
pub(crate) mod plan;
mod report;
pub(crate) mod runner;
mod summary;
pub(crate) mod task;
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
use sim_mujoco::salamander::SalamanderWorld;
use std::path::Path;

/// The swim plan of `scenario`, if it is a swim scenario: for the swim environment.
pub(crate) fn plan_of(scenario: &dyn Scenario) -> Option<&Plan<plan::SwimPlan>> {
    scenario
        .as_any()
        .downcast_ref::<Planned<Swim>>()
        .map(|p| &p.0)
}

/// The swimming experiment kind (`experiment = "swim"`).
#[derive(Debug)]
pub(crate) struct Swim;

impl Experiment for Swim {
    const NAME: &'static str = "swim";
    type Part = plan::SwimPlan;
    type World = SalamanderWorld;
    type Summary = summary::SwimSummary;
    type Run = runner::SwimRun;

    fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<Self::Part>> {
        plan::plan(file, hierarchy)
    }

    fn load(plan: &Plan<Self::Part>) -> Result<(SalamanderWorld, f64)> {
        runner::load(plan)
    }

    fn check(plan: &Plan<Self::Part>, world: &SalamanderWorld) -> Result<Cost> {
        // The cost first: a run too large for the machine is refused before anything else.
        let cost = crate::plan::cost::check(plan, cost::estimate(plan, world)?)?;
        plan::check_world(plan, world)?;
        Ok(cost)
    }

    fn run(
        plan: &Plan<Self::Part>,
        world: &SalamanderWorld,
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
    const PANES: &'static str = "Left: HSOME; right: the CPG baseline from the same start.";

    #[cfg(feature = "video")]
    fn render(
        plan: &Plan<Self::Part>,
        world: &SalamanderWorld,
        folder: &Path,
        summary: &summary::SwimSummary,
        trial: usize,
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<crate::video::Encoded> {
        video::render(plan, world, folder, summary, trial, options, out)
    }

    #[cfg(feature = "viewer")]
    fn view(
        plan: &Plan<Self::Part>,
        world: &SalamanderWorld,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown> {
        view::view(plan, world, run, source, options)
    }
}
