//! `hsome experiment`: scenario file -> demonstrate -> train -> reproduce in parallel ->
//! measure -> a run folder that is renamed into place only when everything is written.

pub mod progress;
pub mod seeds;
pub mod tapping;
mod tapping_report;

use crate::config_file::Override;
use crate::run_folder::RunFolder;
use crate::scenario::{self, AnyScenario};
use anyhow::{Context, Result};
use progress::Progress;
use std::path::PathBuf;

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

/// Runs a scenario and writes its run folder.
pub fn run(options: &RunOptions) -> Result<Finished> {
    let path = scenario::locate(&options.scenario)?;
    // Everything that can be wrong with the input is found before a folder exists.
    let loaded = scenario::load(&path, &options.overrides)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("starting the worker threads")?;
    let (name, world) = match &loaded {
        AnyScenario::Tapping(t) => (t.name.clone(), tapping::load_world(t)?),
    };
    let folder = match &options.out {
        Some(out) => RunFolder::create(out)?,
        None => RunFolder::create_timestamped(&options.runs, &name)?,
    };
    let result = pool.install(|| match &loaded {
        AnyScenario::Tapping(t) => {
            let run = tapping::run(t, &world.0, world.1, &options.progress)?;
            tapping_report::write(&folder, t, &run, pool.current_num_threads())
        }
    });
    match result {
        Ok((table, criteria_met)) => {
            let folder = folder.finish()?;
            Ok(Finished {
                folder,
                table,
                criteria_met,
            })
        }
        Err(err) => {
            let left = folder.fail(&err);
            Err(err.context(format!(
                "the run stopped; its partial results are in {}",
                left.display()
            )))
        }
    }
}
