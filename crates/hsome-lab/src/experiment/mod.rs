//! `hsome experiment`: scenario file -> demonstrate -> train -> reproduce in parallel ->
//! measure -> a run folder that is renamed into place only when everything is written.

mod output;
pub mod progress;
pub mod seeds;
pub mod swim;
mod swim_report;
pub mod tapping;
mod tapping_report;

use crate::config_file::Override;
use crate::run_folder::RunFolder;
use crate::scenario::{self, AnyScenario, Loaded, SwimScenario, TappingScenario};
use anyhow::{Context, Result};
use progress::Progress;
use sim_mujoco::salamander::SalamanderWorld;
use sim_mujoco::tapping::TappingWorld;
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
    // A scenario with its world loaded: the model is read before any folder exists too.
    enum Prepared<'a> {
        Tapping(&'a Loaded<TappingScenario>, Box<TappingWorld>, f64),
        Swim(&'a Loaded<SwimScenario>, Box<SalamanderWorld>, f64),
    }
    let prepared = match &loaded {
        AnyScenario::Tapping(t) => {
            let (w, secs) = tapping::load_world(t)?;
            Prepared::Tapping(t, Box::new(w), secs)
        }
        AnyScenario::Swim(s) => {
            let (w, secs) = swim::load_world(s)?;
            Prepared::Swim(s, Box::new(w), secs)
        }
    };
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
            tapping_report::write(&folder, t, &run, threads)
        }
        Prepared::Swim(s, world, secs) => {
            let run = swim::run(s, world, *secs, &options.progress)?;
            swim_report::write(&folder, s, &run, threads)
        }
    });
    let (folder, (table, criteria_met)) = folder.conclude(result)?;
    Ok(Finished {
        folder,
        table,
        criteria_met,
    })
}
