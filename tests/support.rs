//! Runs a scenario of `scenarios/` through the same code as `hsome experiment` and reads
//! back what it wrote, so the regressions check the run folder a researcher gets.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use hsome_lab::experiment::{self, RunOptions, progress::Progress};
use hsome_lab::plan::Override;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A finished run: its folder (kept until dropped) and its `summary.json`.
#[derive(Debug)]
pub struct Run {
    _dir: tempfile::TempDir,
    pub folder: PathBuf,
    pub summary: Value,
    pub table: String,
}

impl Run {
    pub fn number(&self, key: &str) -> f64 {
        self.summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("summary.json has no number `{key}`"))
    }

    pub fn count(&self, key: &str) -> usize {
        self.number(key) as usize
    }

    /// `criteria.<key>` as the scenario file states it.
    pub fn criterion(&self, key: &str) -> f64 {
        self.summary["criteria"][key]
            .as_f64()
            .unwrap_or_else(|| panic!("no criterion `{key}`"))
    }

    pub fn text(&self, name: &str) -> String {
        std::fs::read_to_string(self.folder.join(name)).unwrap()
    }
}

pub fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

/// Runs `scenarios/<name>.toml` with `--set` overrides on `threads` threads.
pub fn run(name: &str, sets: &[&str], threads: usize) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let options = options(name, sets, dir.path(), threads);
    let finished = experiment::run(&options).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    eprintln!("{name} {sets:?}:\n{}", finished.table);
    let summary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    Run {
        _dir: dir,
        folder: finished.folder,
        summary,
        table: finished.table,
    }
}

/// Runs `scenarios/<name>.toml` with `--set` overrides, expecting it to fail; returns the
/// error as `hsome` prints it.
pub fn run_error(name: &str, sets: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    match experiment::run(&options(name, sets, dir.path(), 1)) {
        Ok(_) => panic!("{name} {sets:?} ran"),
        Err(e) => format!("{e:#}"),
    }
}

/// The options of a run of `scenarios/<name>.toml` into `dir/run`.
fn options(name: &str, sets: &[&str], dir: &Path, threads: usize) -> RunOptions {
    RunOptions {
        scenario: scenario(name),
        // These runs are measured, not watched (the videos have tests of their own).
        overrides: sets
            .iter()
            .copied()
            .chain(["report.videos=\"none\""])
            .map(|s| Override::parse(s).unwrap())
            .collect(),
        out: Some(dir.join("run")),
        runs: dir.to_path_buf(),
        threads: Some(threads),
        progress: Progress::hidden(),
    }
}
