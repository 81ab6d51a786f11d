//! `hsome.run_experiment`: a scenario end to end, as `hsome experiment` runs it.

use crate::errors::{argument, lab};
use crate::toml_value::to_toml;
use hsome_lab::experiment::{self, RunOptions, progress::Progress};
use hsome_lab::plan::Override;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// `{"key.path": value}` as the `--set` overrides (None: `--unset`).
pub fn overrides_of(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let mut sets = Vec::new();
    for (key, value) in overrides.into_iter().flat_map(|d| d.iter()) {
        let key: String = key
            .extract()
            .map_err(|_| argument("overrides", "every key must be a str"))?;
        let parsed = if value.is_none() {
            Override::unset(&key)
        } else {
            let value = to_toml(&value, &format!("overrides[{key:?}]"))?;
            Override::parse(&format!("{key}={value}"))
        };
        sets.push(parsed.map_err(|e| argument("overrides", e))?);
    }
    Ok(sets)
}

/// Runs a scenario (a name from `scenarios/`, such as "double-tap", or the path of a
/// scenario TOML file) and writes its run folder, as `hsome experiment` does. `overrides`
/// maps scenario keys to values (`{"trials": 5, "hierarchy.bottom.rows": 16}`; None removes
/// a key so its default applies), as `--set`. Returns the run's `summary.json` as a dict,
/// with `run_folder` (the folder written) and `criteria_met` added. The GIL is released
/// while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, overrides=None, *, seed=None, trials=None, out=None, runs=None, threads=None, progress=false))]
#[allow(clippy::too_many_arguments)]
pub fn run_experiment<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    overrides: Option<&Bound<'py, PyDict>>,
    seed: Option<u64>,
    trials: Option<usize>,
    out: Option<PathBuf>,
    runs: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let mut sets = overrides_of(overrides)?;
    if let Some(n) = trials {
        sets.push(Override::parse(&format!("trials={n}")).map_err(|e| argument("trials", e))?);
    }
    if let Some(seed) = seed {
        sets.push(Override::parse(&format!("seed={seed}")).map_err(|e| argument("seed", e))?);
    }
    if threads == Some(0) {
        return Err(argument("threads", "at least 1 (None: one per core)"));
    }
    let options = RunOptions {
        scenario: scenario.display().to_string(),
        overrides: sets,
        out,
        runs: runs.unwrap_or_else(|| PathBuf::from("runs")),
        threads,
        progress: Progress::new(!progress),
    };
    let finished = py
        .detach(|| experiment::run(&options))
        .map_err(|e| lab(&e))?;
    let summary = std::fs::read_to_string(finished.folder.join("summary.json"))
        .map_err(|e| lab(&anyhow::Error::new(e).context("reading the run's summary.json")))?;
    let dict = py.import("json")?.call_method1("loads", (summary,))?;
    dict.set_item("run_folder", finished.folder.display().to_string())?;
    dict.set_item("criteria_met", finished.criteria_met)?;
    Ok(dict)
}
