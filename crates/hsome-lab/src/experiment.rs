//! `hsome experiment`: one scenario end to end. The plan is checked and the world loaded
//! before any folder exists; then the experiment's runner demonstrates, trains and
//! reproduces, its report writes the run folder, and the folder is renamed into place only
//! when everything is written.

pub use crate::runner::progress;

use crate::plan::cost::Cost;
use crate::plan::{self, AnyPlan, Override, Plan};
use crate::provenance::Provenance;
use crate::report;
use crate::run_folder::RunFolder;
use crate::runner::{swim, tapping};
use anyhow::{Context, Result};
use progress::Progress;
use sim_mujoco::salamander::SalamanderWorld;
use sim_mujoco::tapping::TappingWorld;
use std::collections::HashMap;
use std::collections::hash_map::Entry;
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
    Tapping(&'a Plan<plan::TappingPlan>, Box<TappingWorld>, f64),
    Swim(&'a Plan<plan::SwimPlan>, Box<SalamanderWorld>, f64),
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

/// Worlds loaded to check plans against, one per model file: a sweep checks every point
/// and loads each model it names once.
#[derive(Default)]
pub(crate) struct Worlds {
    tapping: HashMap<PathBuf, TappingWorld>,
    swim: HashMap<PathBuf, SalamanderWorld>,
}

impl Worlds {
    /// Everything `run` checks before it creates a folder, for a plan already loaded: the
    /// world's model and what needs the world. Returns the run's cost estimate.
    pub(crate) fn check(&mut self, plan: &AnyPlan) -> Result<Cost> {
        match plan {
            AnyPlan::Tapping(t) => {
                plan::tapping::check_world(t, loaded(&mut self.tapping, t, tapping::load)?)
            }
            AnyPlan::Swim(s) => plan::swim::check_world(s, loaded(&mut self.swim, s, swim::load)?),
        }
    }
}

/// The plan's world from `worlds`, loaded with `load` the first time its model is asked for.
fn loaded<'a, E, W>(
    worlds: &'a mut HashMap<PathBuf, W>,
    plan: &Plan<E>,
    load: fn(&Plan<E>) -> Result<(W, f64)>,
) -> Result<&'a W> {
    Ok(match worlds.entry(plan.model.clone()) {
        Entry::Occupied(o) => o.into_mut(),
        Entry::Vacant(v) => v.insert(load(plan)?.0),
    })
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
    let result = write_provenance(&folder, threads).and_then(|()| {
        pool.install(|| match &prepared {
            Prepared::Tapping(t, world, secs) => {
                let run = tapping::run(t, world, *secs, &options.progress)?;
                report::tapping::write(&folder, t, &run, threads)
            }
            Prepared::Swim(s, world, secs) => {
                let run = swim::run(s, world, *secs, &options.progress)?;
                report::swim::write(&folder, s, &run, threads)
            }
        })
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

fn write_provenance(folder: &RunFolder, threads: usize) -> Result<()> {
    let text = serde_json::to_string_pretty(&Provenance::now(threads))
        .context("writing provenance.json")?;
    folder.write("provenance.json", text + "\n").map(|_| ())
}

/// What `hsome rerun` found: the new run, and whether its `summary.json` equals the
/// original's byte for byte.
#[derive(Debug)]
pub struct Rerun {
    pub finished: Finished,
    /// The first line where the two `summary.json` differ (line number, original, rerun),
    /// or `None` when they are identical.
    pub difference: Option<(usize, String, String)>,
}

/// Runs a finished run folder's own `scenario.toml` again, into `options.out` (or a new
/// timestamped folder), and compares the two `summary.json`.
pub fn rerun(folder: &Path, options: &RunOptions) -> Result<Rerun> {
    let scenario = folder.join("scenario.toml");
    let summary = folder.join("summary.json");
    for (file, what) in [(&scenario, "its scenario"), (&summary, "its summary")] {
        if !file.is_file() {
            anyhow::bail!(
                "{}: not a finished run folder ({} {} is missing)",
                folder.display(),
                what,
                file.display()
            );
        }
    }
    let original = std::fs::read_to_string(&summary)
        .with_context(|| format!("reading {}", summary.display()))?;
    let finished = run(&RunOptions {
        scenario: scenario.display().to_string(),
        ..options.clone()
    })?;
    let again_path = finished.folder.join("summary.json");
    let again = std::fs::read_to_string(&again_path)
        .with_context(|| format!("reading {}", again_path.display()))?;
    Ok(Rerun {
        difference: first_difference(&original, &again),
        finished,
    })
}

/// The first line (1-based) where two texts differ, with both lines; a missing line is "".
fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    if a == b {
        return None;
    }
    let (mut left, mut right) = (a.lines(), b.lines());
    (1..).find_map(|n| match (left.next(), right.next()) {
        (None, None) => Some((n, String::new(), "(only line endings differ)".to_owned())),
        (l, r) if l != r => Some((
            n,
            l.unwrap_or_default().to_owned(),
            r.unwrap_or_default().to_owned(),
        )),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::first_difference;

    #[test]
    fn the_first_differing_line_is_found() {
        assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
        assert_eq!(
            first_difference("a\nb\nc", "a\nx\nc"),
            Some((2, "b".into(), "x".into()))
        );
        assert_eq!(
            first_difference("a\n", "a\nb\n"),
            Some((2, String::new(), "b".into()))
        );
    }
}
