//! `hsome experiment`: one scenario end to end. The plan is checked and the world loaded
//! before any folder exists; then the experiment's runner demonstrates, trains and
//! reproduces, its report writes the run folder, and the folder is renamed into place only
//! when everything is written.

pub use crate::runner::progress;

use crate::plan::{self, AnyPlan, Override, Plan};
use crate::report;
use crate::run_folder::RunFolder;
use crate::runner::{swim, tapping};
use anyhow::{Context, Result};
use progress::Progress;
use std::path::{Path, PathBuf};

/// What `hsome experiment` was asked to do.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// A scenario name (looked up in `scenarios/`) or a path.
    pub scenario: String,
    /// `--set` overrides, `--trials` and `--seed` included.
    pub overrides: Vec<Override>,
    /// The run folder; by default `<runs>/<scenario>/<timestamp>`.
    pub out: Option<PathBuf>,
    /// Where timestamped run folders go.
    pub runs: PathBuf,
    /// Worker threads for trials (default: rayon's choice, one per core).
    pub threads: Option<usize>,
    pub progress: Progress,
}

/// A finished run.
#[derive(Debug)]
pub struct Finished {
    pub folder: PathBuf,
    /// The outcome table printed at the end.
    pub table: String,
    /// Whether the scenario's `[criteria]` were met.
    pub criteria_met: bool,
}

/// A plan with its world loaded and checked against it.
enum Prepared<'a> {
    Tapping(
        &'a Plan<plan::TappingPlan>,
        Box<sim_mujoco::tapping::TappingWorld>,
        f64,
    ),
    Swim(
        &'a Plan<plan::SwimPlan>,
        Box<sim_mujoco::salamander::SalamanderWorld>,
        f64,
    ),
}

/// Loads the plan's world and makes the checks that need it.
fn prepare(plan: &AnyPlan) -> Result<Prepared<'_>> {
    Ok(match plan {
        AnyPlan::Tapping(t) => {
            let (w, secs) = tapping::load(t)?;
            plan::tapping::check_world(t, &w)?;
            Prepared::Tapping(t, Box::new(w), secs)
        }
        AnyPlan::Swim(s) => {
            let (w, secs) = swim::load(s)?;
            plan::swim::check_world(s, &w)?;
            Prepared::Swim(s, Box::new(w), secs)
        }
    })
}

/// Everything `run` checks before it creates a folder: the scenario with its overrides,
/// the hierarchy configuration, the world's model and what needs the world.
pub(crate) fn check(path: &Path, overrides: &[Override]) -> Result<()> {
    prepare(&plan::load(path, overrides)?).map(|_| ())
}

/// Runs a scenario and writes its run folder.
pub fn run(options: &RunOptions) -> Result<Finished> {
    if let Some(out) = &options.out {
        RunFolder::check(out)?;
    }
    let path = plan::locate(&options.scenario)?;
    // Everything that can be wrong with the input is found before a folder exists.
    let plan = plan::load(&path, &options.overrides)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("starting the worker threads")?;
    // The model is read and checked before any folder exists too.
    let prepared = prepare(&plan)?;
    let name = match &prepared {
        Prepared::Tapping(t, ..) => &t.name,
        Prepared::Swim(s, ..) => &s.name,
    };
    let folder = match &options.out {
        Some(out) => RunFolder::create(out)?,
        None => RunFolder::create_timestamped(&options.runs, name)?,
    };
    let threads = pool.current_num_threads();
    let result = pool.install(|| match &prepared {
        Prepared::Tapping(t, world, secs) => {
            let run = tapping::run(t, world, *secs, &options.progress)?;
            report::tapping::write(&folder, t, &run, threads)
        }
        Prepared::Swim(s, world, secs) => {
            let run = swim::run(s, world, *secs, &options.progress)?;
            report::swim::write(&folder, s, &run, threads)
        }
    });
    // Videos of the trials `[report] videos` names; where none can be made, report.md says
    // why and the run is complete without them.
    let result = result.and_then(|written| report::add_videos(&folder, &plan).map(|()| written));
    let (folder, written) = folder.conclude(result)?;
    Ok(Finished {
        folder,
        table: written.table,
        criteria_met: written.criteria_met,
    })
}
