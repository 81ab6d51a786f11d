//! The LASA handwriting benchmark (Khansari-Zadeh & Billard): human demonstrations of 30
//! planar shapes, reproduced leave-one-out by HSOME driving a point in MuJoCo, and by the
//! peers on the same folds, every reproduction scored by one implementation. `task.rs` names
//! the task: what HSOME is taught, where a reproduction starts and ends, what succeeds.

mod cost;
pub(crate) mod data;
mod metrics;
mod peers;
mod plan;
mod report;
mod runner;
mod summary;
mod task;
#[cfg(feature = "video")]
mod video;
#[cfg(feature = "viewer")]
mod view;
mod world;

use crate::kind::Experiment;
use crate::plan::cost::Cost;
use crate::plan::{ConfigFile, Override, Plan};
use crate::report::{Drawn, Written};
use crate::run_folder::RunFolder;
use crate::runner::progress::Progress;
use anyhow::Result;
use std::path::Path;

/// The LASA experiment kind (`experiment = "lasa"`).
#[derive(Debug)]
pub(crate) struct Lasa;

impl Experiment for Lasa {
    const NAME: &'static str = "lasa";
    type Part = plan::LasaPlan;
    type World = world::LasaWorld;
    type Summary = summary::LasaSummary;
    type Run = runner::LasaRun;

    fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<Self::Part>> {
        plan::plan(file, hierarchy)
    }

    fn load(plan: &Plan<Self::Part>) -> Result<(Self::World, f64)> {
        world::load(plan)
    }

    fn check(plan: &Plan<Self::Part>, world: &Self::World) -> Result<Cost> {
        let cost = crate::plan::cost::check(plan, cost::estimate(plan, world)?)?;
        world::check(plan, world)?;
        Ok(cost)
    }

    fn run(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        load_seconds: f64,
        progress: &Progress,
    ) -> Result<Self::Run> {
        let mut run = runner::run(plan, world, load_seconds, progress)?;
        if let Some(python) = &plan.experiment.python {
            let started = std::time::Instant::now();
            peers::run(plan, python, &world.shapes, &mut run.folds, progress)?;
            run.seconds.peers = started.elapsed().as_secs_f64();
        }
        Ok(run)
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
        report::figures(folder)
    }

    #[cfg(feature = "video")]
    const PANES: &'static str = "Left: HSOME; right: the DMP if the peers ran, otherwise the \
                                 mean of the training demonstrations, from the same start.";

    #[cfg(feature = "video")]
    fn render(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        folder: &Path,
        summary: &Self::Summary,
        trial: usize,
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<crate::video::Encoded> {
        video::render(plan, world, folder, summary, trial, options, out)
    }

    #[cfg(feature = "viewer")]
    fn view(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown> {
        view::view(plan, world, run, source, options)
    }
}
