//! The peers on the same folds: `xtask/peers/lasa_peers.py` (movement_primitives' DMP and
//! ProMP, gmr's GMR) run by the Python the scenario names. hsome writes the demonstrations
//! and the folds, the script writes trajectories and wall times only, and hsome checks them
//! and scores them with `metrics.rs`, as it scores its own.

use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::collections::HashMap;
use std::io::BufRead as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::data::Shape;
use super::metrics::score;
use super::plan::{LasaPlan, PeerSettings};
use super::runner::{Fold, Reproduced};
use super::task;
use crate::plan::Plan;
use crate::report::stored::Table;
use crate::runner::progress::Progress;

/// The project's own peer script.
pub(crate) fn default_script() -> PathBuf {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    crate_dir
        .ancestors()
        .nth(2)
        .unwrap_or(crate_dir)
        .join("xtask/peers/lasa_peers.py")
}

#[derive(Serialize)]
struct Request<'a> {
    data: PathBuf,
    /// Folds the script runs side by side: the run's threads.
    workers: usize,
    methods: &'a [String],
    settings: Settings,
    folds: Vec<FoldRequest<'a>>,
}

#[derive(Serialize)]
struct Settings {
    dmp: Weights,
    promp: Weights,
    gmr: Components,
}

#[derive(Serialize)]
struct Weights {
    n_weights_per_dim: usize,
}

#[derive(Serialize)]
struct Components {
    n_components: usize,
    seed: u64,
}

#[derive(Serialize)]
struct FoldRequest<'a> {
    shape: &'a str,
    fold: usize,
    dt: f64,
    samples: usize,
    start: [f64; 2],
    goal: [f64; 2],
}

/// Runs the plan's peers on `folds` (their shapes in `shapes`) and adds their
/// reproductions, scored, to each fold.
pub(crate) fn run(
    plan: &Plan<LasaPlan>,
    python: &Path,
    shapes: &[Shape],
    folds: &mut [Fold],
    progress: &Progress,
) -> Result<()> {
    let s = &plan.experiment;
    let exchange = tempfile::tempdir().context("creating a folder for the peers' files")?;
    let data = exchange.path().join("data.csv");
    super::data::write_csv(&data, shapes)?;
    let by_name: HashMap<&str, &Shape> = shapes.iter().map(|x| (x.name.as_str(), x)).collect();
    let held_out = |f: &Fold| -> Result<&super::data::Recorded> {
        by_name
            .get(f.shape.as_str())
            .and_then(|shape| shape.demos.get(f.fold))
            .with_context(|| format!("{} has no demonstration {}", f.shape, f.fold))
    };
    let requests = folds
        .iter()
        .map(|f| {
            let demo = held_out(f)?;
            Ok(FoldRequest {
                shape: &f.shape,
                fold: f.fold,
                dt: demo.dt,
                samples: task::samples(demo),
                start: f.start,
                goal: task::GOAL,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let PeerSettings {
        dmp_weights,
        promp_weights,
        gmr_components,
    } = s.peer_settings;
    let request = Request {
        data,
        workers: rayon::current_num_threads(),
        methods: &s.peers,
        settings: Settings {
            dmp: Weights {
                n_weights_per_dim: dmp_weights,
            },
            promp: Weights {
                n_weights_per_dim: promp_weights,
            },
            gmr: Components {
                n_components: gmr_components,
                seed: plan.seed,
            },
        },
        folds: requests,
    };
    let request_path = exchange.path().join("request.json");
    std::fs::write(&request_path, serde_json::to_string(&request)?)
        .with_context(|| format!("writing {}", request_path.display()))?;
    let script = s.script.clone().unwrap_or_else(default_script);
    call(
        python,
        &script,
        &request_path,
        exchange.path(),
        folds.len(),
        progress,
    )?;
    let found = read_trajectories(&exchange.path().join("trajectories.csv"))?;
    let times = read_times(&exchange.path().join("timing.csv"))?;
    let tolerance = s.criteria.goal_tolerance;
    for f in folds.iter_mut() {
        let demo = held_out(f)?;
        for method in &s.peers {
            let key = (method.clone(), f.shape.clone(), f.fold);
            let path = found.get(&key).with_context(|| {
                format!(
                    "the peers wrote no {method} reproduction of {} fold {}",
                    f.shape, f.fold
                )
            })?;
            let scores =
                score(path, &demo.positions, task::GOAL, tolerance).with_context(|| {
                    format!("{method}'s reproduction of {} fold {}", f.shape, f.fold)
                })?;
            let (fit_s, reproduce_s) = times.get(&key).copied().unwrap_or((f64::NAN, f64::NAN));
            f.methods.push(Reproduced {
                method: method.clone(),
                path: path.clone(),
                scores,
                fit_s,
                reproduce_s,
            });
        }
    }
    Ok(())
}

/// Runs the script, a progress tick per fold it prints; its error output is the error.
fn call(
    python: &Path,
    script: &Path,
    request: &Path,
    out: &Path,
    folds: usize,
    progress: &Progress,
) -> Result<()> {
    crate::input::check_file(script, "the peers' script", crate::input::MAX_TEXT_BYTES)?;
    let mut child = Command::new(python)
        .arg(script)
        .arg(request)
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| {
            format!(
                "cannot run the peers' Python {} (`cargo xtask bench-peers lasa` installs one)",
                python.display()
            )
        })?;
    let bar = progress.bar("peers", folds);
    if let Some(stdout) = child.stdout.take() {
        for _ in std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
        {
            bar.inc(1);
        }
    }
    let output = child.wait_with_output().context("waiting for the peers")?;
    bar.finish();
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(12).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        bail!(
            "the peers ({} {}) failed ({}):\n{}",
            python.display(),
            script.display(),
            output.status,
            tail.join("\n")
        );
    }
    Ok(())
}

type Key = (String, String, usize);

/// Each (method, shape, fold)'s path, its samples in order from 0 with none missing.
fn read_trajectories(path: &Path) -> Result<HashMap<Key, Vec<[f64; 2]>>> {
    let table = Table::read(path)?;
    let methods = table.text_column("method")?;
    let shapes = table.text_column("shape")?;
    let folds = table.column("fold")?;
    let samples = table.column("sample")?;
    let (x, y) = (table.column("x")?, table.column("y")?);
    let mut paths: HashMap<Key, Vec<[f64; 2]>> = HashMap::new();
    for r in 0..methods.len() {
        let line = r + 2;
        let fold = whole(folds[r]).with_context(|| {
            format!(
                "{}: line {line}: fold {} is not a count",
                path.display(),
                folds[r]
            )
        })?;
        let key = (methods[r].to_owned(), shapes[r].to_owned(), fold);
        let so_far = paths.entry(key).or_default();
        if samples[r] != so_far.len() as f64 {
            bail!(
                "{}: line {line}: sample {} of {} {} fold {fold}, expected {}",
                path.display(),
                samples[r],
                methods[r],
                shapes[r],
                so_far.len()
            );
        }
        so_far.push([x[r], y[r]]);
    }
    Ok(paths)
}

/// A whole non-negative number, as a count.
fn whole(v: f64) -> Option<usize> {
    (v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 1e9).then_some(v as usize)
}

fn read_times(path: &Path) -> Result<HashMap<Key, (f64, f64)>> {
    let table = Table::read(path)?;
    let methods = table.text_column("method")?;
    let shapes = table.text_column("shape")?;
    let folds = table.column("fold")?;
    let (fit, reproduce) = (table.column("fit_s")?, table.column("reproduce_s")?);
    (0..methods.len())
        .map(|r| {
            let fold = whole(folds[r]).with_context(|| {
                format!(
                    "{}: line {}: fold {} is not a count",
                    path.display(),
                    r + 2,
                    folds[r]
                )
            })?;
            let key = (methods[r].to_owned(), shapes[r].to_owned(), fold);
            Ok((key, (fit[r], reproduce[r])))
        })
        .collect()
}
