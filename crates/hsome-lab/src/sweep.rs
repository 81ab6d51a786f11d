//! `hsome sweep`: one scenario run for every pair of selection weights and seed, and a table
//! of what each gave. The paper found its weights "by trial and error" (V-A2); this makes the
//! trial and error one command, and keeps the weights' calibration seed apart from the seeds
//! that judge them.

use crate::experiment::{self, RunOptions, progress::Progress};
use crate::plan::{self, Override};
use crate::run_folder::RunFolder;

use anyhow::{Context, Result, bail};
use hsome_core::SelectionWeights;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What `hsome sweep` was asked to do.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// A scenario name (looked up in `scenarios/`) or a path.
    pub scenario: String,
    /// The selection weights to try, in order.
    pub weights: Vec<SelectionWeights>,
    /// The seeds to run each weight triple with; empty means the scenario's own seed.
    pub seeds: Vec<u64>,
    /// `--set` overrides applied to every point (they may not set the weights or the seed).
    pub overrides: Vec<Override>,
    /// The sweep folder; by default `<runs>/<scenario>-sweep/<timestamp>`.
    pub out: Option<PathBuf>,
    /// Where timestamped folders go.
    pub runs: PathBuf,
    /// Worker threads for each point's trials. Results do not depend on it.
    pub threads: Option<usize>,
    pub progress: Progress,
    /// Run only this shard's points (`--shard K/N`); `None` runs them all.
    pub shard: Option<Shard>,
}

/// One of `count` deterministic parts of a sweep: point `k` (in the order weights x seeds)
/// belongs to shard `k % count`. Shards run anywhere (a Slurm job array, GNU parallel) and
/// [`merge`] joins their folders into what one process would have written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based, as `--shard K/N` writes it.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Most shards a sweep can be cut into.
    pub const MAX: usize = 100_000;

    /// Parses `K/N` with `1 <= K <= N <= MAX`.
    pub fn parse(text: &str) -> Result<Shard> {
        let parsed = text.split_once('/').and_then(|(k, n)| {
            Some(Shard {
                index: k.trim().parse().ok()?,
                count: n.trim().parse().ok()?,
            })
        });
        match parsed {
            Some(s) if s.index >= 1 && s.index <= s.count && s.count <= Shard::MAX => Ok(s),
            _ => bail!(
                "--shard {text}: expected K/N with 1 <= K <= N <= {} (e.g. --shard 2/8)",
                Shard::MAX
            ),
        }
    }

    /// The shard a Slurm job array task is (`SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN`, of `SLURM_ARRAY_TASK_COUNT`), if the variables are set.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let number = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .with_context(|| format!("{name}={v} is not a whole number"))
        };
        let id = number("SLURM_ARRAY_TASK_ID", &id)?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        let count = number("SLURM_ARRAY_TASK_COUNT", &count)?;
        let index = id.checked_sub(min).with_context(|| {
            format!("SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")
        })?;
        Shard::parse(&format!("{}/{count}", index + 1)).map(Some)
    }

    fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
}

/// What a shard folder records about the sweep it is part of (`shard.json`), so that
/// [`merge`] joins only the shards of one sweep, each exactly once.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct ShardRecord {
    shard: Shard,
    /// Every point of the whole sweep, in order: weights, seed and folder name.
    points: Vec<([f64; 3], u64, PathBuf)>,
    /// The scenario file's resolved text, and the overrides, as run.
    scenario: String,
    overrides: Vec<String>,
}

/// One point of the sweep, as its run's `summary.json` reported it.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub weights: [f64; 3],
    pub seed: u64,
    pub trials: usize,
    pub success: usize,
    pub criteria_met: bool,
    /// The run's outcome classes (`outcomes` in summary.json), name and count, sorted.
    pub outcomes: Vec<(String, usize)>,
    /// The point's run folder, relative to the sweep folder.
    pub folder: PathBuf,
}

/// A finished sweep.
#[derive(Debug)]
pub struct Swept {
    pub folder: PathBuf,
    pub points: Vec<Point>,
    /// The markdown table printed at the end (also in `report.md`).
    pub table: String,
}

/// Keys a sweep sets itself on every point.
const OWN_KEYS: [&str; 4] = [
    "seed",
    "reproduction.weights.lambda",
    "reproduction.weights.psi",
    "reproduction.weights.phi",
];

/// Runs the scenario at every point and writes the sweep folder: `sweep.csv`, `report.md`
/// and each point's complete run folder under `points/`.
pub fn run(options: &SweepOptions) -> Result<Swept> {
    if options.weights.is_empty() {
        bail!("name at least one weight triple, e.g. --weights 0.45,0.25,0.3");
    }
    if let Some(out) = &options.out {
        RunFolder::check(out)?;
    }
    for o in &options.overrides {
        let key = o.key();
        if OWN_KEYS.contains(&key.as_str()) || key == "reproduction.weights" {
            bail!(
                "--set {}: the sweep sets `{key}` itself (use --weights / --seeds)",
                o.raw
            );
        }
    }
    let path = plan::locate(&options.scenario)?;
    let seeds = if options.seeds.is_empty() {
        vec![scenario_seed(&path, &options.overrides)?]
    } else {
        options.seeds.clone()
    };
    let plan: Vec<([f64; 3], u64)> = options
        .weights
        .iter()
        .flat_map(|w| {
            let w = [w.lambda_im(), w.psi_hm(), w.phi_dr()];
            seeds.iter().map(move |&s| (w, s))
        })
        .collect();
    // Every point's input is checked before the sweep folder exists; the points differ
    // only in seed and weights, so the world is loaded and checked for the first alone.
    for (k, (w, seed)) in plan.iter().enumerate() {
        let overrides = point_overrides(&options.overrides, *w, *seed)?;
        if k == 0 {
            experiment::check(&path, &overrides)?;
        } else {
            plan::load(&path, &overrides)?;
        }
    }
    let stem = path
        .file_stem()
        .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    let folder = match &options.out {
        Some(out) => RunFolder::create(out)?,
        None => {
            let name = match options.shard {
                Some(s) => format!("{stem}-sweep-shard-{}-of-{}", s.index, s.count),
                None => format!("{stem}-sweep"),
            };
            RunFolder::create_timestamped(&options.runs, &name)?
        }
    };
    let names: Vec<PathBuf> = plan
        .iter()
        .enumerate()
        .map(|(k, (w, seed))| point_name(k, *w, *seed))
        .collect();
    let mine: Vec<usize> = (0..plan.len())
        .filter(|&k| options.shard.is_none_or(|s| s.owns(k)))
        .collect();
    let result = (|| {
        if let Some(shard) = options.shard {
            let record = ShardRecord {
                shard,
                points: plan
                    .iter()
                    .zip(&names)
                    .map(|((w, s), n)| (*w, *s, n.clone()))
                    .collect(),
                scenario: std::fs::read_to_string(&path)
                    .with_context(|| format!("reading {}", path.display()))?,
                overrides: options.overrides.iter().map(|o| o.raw.clone()).collect(),
            };
            folder.write("shard.json", serde_json::to_string_pretty(&record)? + "\n")?;
        }
        let points = run_points(options, &path, &plan, &mine, &folder)?;
        Ok((write_results(&folder, &points)?, points))
    })();
    let (folder, (table, points)) = folder.conclude(result)?;
    Ok(Swept {
        folder,
        points,
        table,
    })
}

/// A point's folder, named by its place in the whole sweep (so shards agree).
fn point_name(k: usize, w: [f64; 3], seed: u64) -> PathBuf {
    PathBuf::from("points").join(format!("{k:02}-l{}-p{}-f{}-s{seed}", w[0], w[1], w[2]))
}

fn run_points(
    options: &SweepOptions,
    path: &Path,
    plan: &[([f64; 3], u64)],
    mine: &[usize],
    folder: &RunFolder,
) -> Result<Vec<Point>> {
    let bar = options.progress.bar("sweep", mine.len());
    let mut points = Vec::with_capacity(mine.len());
    for &k in mine {
        let (w, seed) = plan[k];
        let name = point_name(k, w, seed);
        let run = RunOptions {
            scenario: path.display().to_string(),
            overrides: point_overrides(&options.overrides, w, seed)?,
            out: Some(folder.path(&name.display().to_string())),
            runs: options.runs.clone(),
            threads: options.threads,
            progress: Progress::hidden(),
        };
        let finished =
            experiment::run(&run).with_context(|| format!("weights {w:?}, seed {seed}"))?;
        let summary = std::fs::read_to_string(finished.folder.join("summary.json"))
            .context("reading a point's summary.json")?;
        let summary: Value = serde_json::from_str(&summary).context("a point's summary.json")?;
        points.push(point(&summary, w, seed, name)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(points)
}

/// Joins the folders of every shard of one sweep into `out`: the points' run folders
/// copied, and `sweep.csv` and `report.md` as one process running all of them writes them.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Swept> {
    RunFolder::check(out)?;
    let records: Vec<ShardRecord> = read_shards(shards, "sweep")?;
    let first = &records[0];
    let count = first.shard.count;
    for (dir, r) in shards.iter().zip(&records) {
        if (&r.points, &r.scenario, &r.overrides, r.shard.count)
            != (&first.points, &first.scenario, &first.overrides, count)
        {
            bail!(
                "{} is a shard of another sweep than {} (its points, scenario or overrides differ)",
                dir.display(),
                shards[0].display()
            );
        }
    }
    check_complete(records.iter().map(|r| r.shard), count)?;
    let mut owner: Vec<Option<&Path>> = vec![None; count];
    for (dir, r) in shards.iter().zip(&records) {
        owner[r.shard.index - 1] = Some(dir);
    }
    let folder = RunFolder::create(out)?;
    let result = (|| {
        let mut points = Vec::with_capacity(first.points.len());
        for (k, (w, seed, name)) in first.points.iter().enumerate() {
            let dir = owner[k % count].context("every shard is present")?;
            let from = dir.join(name);
            copy_tree(&from, &folder.path(&name.display().to_string()))?;
            let summary = std::fs::read_to_string(from.join("summary.json"))
                .with_context(|| format!("reading {}", from.join("summary.json").display()))?;
            let summary: Value = serde_json::from_str(&summary)
                .with_context(|| format!("{}: summary.json", from.display()))?;
            points.push(point(&summary, *w, *seed, name.clone())?);
        }
        Ok((write_results(&folder, &points)?, points))
    })();
    let (folder, (table, points)) = folder.conclude(result)?;
    Ok(Swept {
        folder,
        points,
        table,
    })
}

/// Every shard folder's `shard.json`, as a `what` (`sweep` or `tune`) shard record.
pub(crate) fn read_shards<T: serde::de::DeserializeOwned>(
    shards: &[PathBuf],
    what: &str,
) -> Result<Vec<T>> {
    if shards.is_empty() {
        bail!("name the shard folders to merge");
    }
    shards
        .iter()
        .map(|dir| {
            let file = dir.join("shard.json");
            let text = std::fs::read_to_string(&file).with_context(|| {
                format!(
                    "{}: not a {what} shard folder (no shard.json; run `hsome {what} ... --shard K/N`)",
                    dir.display()
                )
            })?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not a {what} shard record", file.display()))
        })
        .collect()
}

/// Each of the `count` shards exactly once.
pub(crate) fn check_complete(shards: impl Iterator<Item = Shard>, count: usize) -> Result<()> {
    let mut seen = vec![false; count];
    for s in shards {
        if std::mem::replace(&mut seen[s.index - 1], true) {
            bail!("shard {}/{count} is given twice", s.index);
        }
    }
    match seen.iter().position(|s| !s) {
        Some(missing) => bail!("shard {}/{count} is missing", missing + 1),
        None => Ok(()),
    }
}

/// Copies a folder and everything in it.
fn copy_tree(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("creating {}", to.display()))?;
    for entry in std::fs::read_dir(from).with_context(|| format!("reading {}", from.display()))? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)
                .with_context(|| format!("copying {}", entry.path().display()))?;
        }
    }
    Ok(())
}

/// The scenario's seed after the overrides (the seed a plain `hsome experiment` would use).
fn scenario_seed(path: &Path, overrides: &[Override]) -> Result<u64> {
    let loaded = plan::load(path, overrides)?;
    Ok(loaded.seed())
}

fn point_overrides(common: &[Override], w: [f64; 3], seed: u64) -> Result<Vec<Override>> {
    let own = [
        format!("seed={seed}"),
        format!("reproduction.weights.lambda={:?}", w[0]),
        format!("reproduction.weights.psi={:?}", w[1]),
        format!("reproduction.weights.phi={:?}", w[2]),
        // A sweep's points are tabulated, not watched.
        "report.videos=\"none\"".to_owned(),
    ];
    let mut all = common.to_vec();
    for text in &own {
        all.push(Override::parse(text).map_err(anyhow::Error::msg)?);
    }
    Ok(all)
}

fn point(summary: &Value, weights: [f64; 3], seed: u64, folder: PathBuf) -> Result<Point> {
    let count = |key: &str| {
        summary[key]
            .as_u64()
            .map(|n| n as usize)
            .with_context(|| format!("summary.json has no count `{key}`"))
    };
    let outcomes = summary["outcomes"]
        .as_object()
        .map(|o| {
            o.iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_u64()? as usize)))
                .collect()
        })
        .unwrap_or_default();
    Ok(Point {
        weights,
        seed,
        trials: count("trials")?,
        success: count("success")?,
        criteria_met: summary["criteria_met"].as_bool().unwrap_or(false),
        outcomes,
        folder,
    })
}

/// Writes `sweep.csv` and `report.md`; returns the markdown table.
fn write_results(folder: &RunFolder, points: &[Point]) -> Result<String> {
    let classes: BTreeSet<&str> = points
        .iter()
        .flat_map(|p| p.outcomes.iter().map(|(k, _)| k.as_str()))
        .collect();
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "lambda",
        "psi",
        "phi",
        "seed",
        "trials",
        "success",
        "criteria_met",
    ];
    header.extend(classes.iter().copied());
    header.push("run");
    csv.write_record(&header)?;
    let mut table = format!(
        "| λ | ψ | φ | seed | success | criteria met |{}\n|---|---|---|---|---|---|{}\n",
        classes
            .iter()
            .map(|c| format!(" {c} |"))
            .collect::<String>(),
        "---|".repeat(classes.len())
    );
    for p in points {
        let class_counts: Vec<String> = classes
            .iter()
            .map(|c| {
                let n = p
                    .outcomes
                    .iter()
                    .find(|(k, _)| k == c)
                    .map_or(0, |(_, n)| *n);
                n.to_string()
            })
            .collect();
        let mut row = vec![
            p.weights[0].to_string(),
            p.weights[1].to_string(),
            p.weights[2].to_string(),
            p.seed.to_string(),
            p.trials.to_string(),
            p.success.to_string(),
            p.criteria_met.to_string(),
        ];
        row.extend(class_counts.iter().cloned());
        row.push(p.folder.display().to_string());
        csv.write_record(&row)?;
        table.push_str(&format!(
            "| {} | {} | {} | {} | {} of {} | {} |{}\n",
            p.weights[0],
            p.weights[1],
            p.weights[2],
            p.seed,
            p.success,
            p.trials,
            if p.criteria_met { "yes" } else { "no" },
            class_counts
                .iter()
                .map(|n| format!(" {n} |"))
                .collect::<String>()
        ));
    }
    table.push_str(&per_weights(points));
    let csv = csv.into_inner().context("writing sweep.csv")?;
    folder.write("sweep.csv", csv)?;
    folder.write(
        "report.md",
        format!(
            "# Weight sweep\n\nOne run per row; each row's complete run folder is in \
             `points/` (column `run` of sweep.csv).\n\n{table}"
        ),
    )?;
    Ok(table)
}

/// With more than one seed: each weight triple's successes over all its seeds.
fn per_weights(points: &[Point]) -> String {
    let mut groups: Vec<([f64; 3], Vec<&Point>)> = Vec::new();
    for p in points {
        match groups.iter_mut().find(|(w, _)| *w == p.weights) {
            Some((_, g)) => g.push(p),
            None => groups.push((p.weights, vec![p])),
        }
    }
    if groups.iter().all(|(_, g)| g.len() < 2) {
        return String::new();
    }
    let mut out = String::from(
        "\nOver the seeds:\n\n| λ | ψ | φ | success | fewest | most |\n|---|---|---|---|---|---|\n",
    );
    for (w, g) in &groups {
        let success: usize = g.iter().map(|p| p.success).sum();
        let trials: usize = g.iter().map(|p| p.trials).sum();
        let fewest = g.iter().map(|p| p.success).min().unwrap_or(0);
        let most = g.iter().map(|p| p.success).max().unwrap_or(0);
        out.push_str(&format!(
            "| {} | {} | {} | {success} of {trials} | {fewest} | {most} |\n",
            w[0], w[1], w[2]
        ));
    }
    out
}

#[cfg(test)]
mod shard_tests {
    use super::*;

    #[test]
    fn a_shard_is_k_of_n_and_owns_every_nth_point() {
        let s = Shard::parse("2/3").unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!((0..9).filter(|&k| s.owns(k)).collect::<Vec<_>>(), [1, 4, 7]);
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "1/1000000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_slurm_array_task_is_a_shard() {
        fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| (*v).to_owned())
            }
        }
        let none: &[(&str, &str)] = &[];
        assert_eq!(Shard::from_slurm(env(none)).unwrap(), None);
        let zero_based = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_slurm(env(&zero_based)).unwrap(),
            Some(Shard { index: 1, count: 4 })
        );
        let one_based = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_slurm(env(&one_based)).unwrap(),
            Some(Shard { index: 4, count: 4 })
        );
        let broken = [
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert!(Shard::from_slurm(env(&broken)).is_err());
    }
}
