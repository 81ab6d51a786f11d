//! `hsome sweep`: one scenario run for every combination of selection weights, values of
//! any other keys (`--grid`) and seed, and a table of what each gave. The paper found its
//! weights "by trial and error" (V-A2); this makes the trial and error one command, and keeps
//! the calibration seed apart from the seeds that judge the choice.

use crate::experiment::{self, RunOptions, progress::Progress};
use crate::kind::{RunSummary, Worlds};
use crate::kinds;
use crate::plan::cost::Cost;
use crate::plan::{self, Override};
use crate::run_folder::RunFolder;
use crate::shard::{Shard, check_complete, read_shards};
use crate::stats::Share;

use anyhow::{Context, Result, bail};
use hsome_core::SelectionWeights;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What `hsome sweep` was asked to do.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// A scenario name (looked up in `scenarios/`) or a path.
    pub scenario: String,
    /// The selection weights to try, in order; empty means the scenario's own.
    pub weights: Vec<SelectionWeights>,
    /// Further keys to sweep, each over its values: every combination is a setting.
    pub grid: Vec<GridAxis>,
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

/// One key a sweep varies (`--grid key=v1,v2,...`), with the values as typed.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GridAxis {
    pub key: String,
    pub values: Vec<String>,
}

/// Most values of one grid key, and most points of a whole sweep.
const MAX_VALUES: usize = 1000;
const MAX_POINTS: usize = 100_000;

impl GridAxis {
    /// Parses `key=v1,v2,...`. Values are TOML as for `--set`; a comma inside brackets,
    /// braces or quotes belongs to its value (`--grid start=[0,0],[1,1]`).
    pub fn parse(text: &str) -> Result<GridAxis> {
        let Some((key, values)) = text.split_once('=') else {
            bail!("--grid {text}: expected key=v1,v2,...");
        };
        let key = key.trim().to_owned();
        let values = split_values(values)
            .with_context(|| format!("--grid {text}: unbalanced brackets or quotes"))?;
        if values.iter().any(String::is_empty) || values.len() > MAX_VALUES {
            bail!("--grid {text}: expected 1 to {MAX_VALUES} values, none of them empty");
        }
        // The key is checked like a --set key, so a malformed path fails here.
        Override::parse(&format!("{key}={}", values[0]))
            .map_err(|e| anyhow::anyhow!("{}", e.replacen("--set", "--grid", 1)))?;
        Ok(GridAxis { key, values })
    }
}

/// Splits at the commas outside brackets, braces and quotes.
fn split_values(text: &str) -> Option<Vec<String>> {
    let (mut values, mut current, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                values.push(current.trim().to_owned());
                current.clear();
                continue;
            }
            _ => {}
        }
        if depth < 0 {
            return None;
        }
        current.push(c);
    }
    values.push(current.trim().to_owned());
    (depth == 0 && quote.is_none()).then_some(values)
}

/// One point of a sweep: the weights (`None`: the scenario's), the grid's values in the
/// order of its keys, and the seed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Setting {
    weights: Option<[f64; 3]>,
    grid: Vec<(String, String)>,
    seed: u64,
}

/// What a shard folder records about the sweep it is part of (`shard.json`), so that
/// [`merge`] joins only the shards of one sweep, each exactly once.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct ShardRecord {
    shard: Shard,
    /// Every point of the whole sweep, in order, with its folder name.
    points: Vec<(Setting, PathBuf)>,
    /// The scenario file's resolved text, and the overrides, as run.
    scenario: String,
    overrides: Vec<String>,
}

/// One point of the sweep, as its run's `summary.json` reported it.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The weights the run used (its `summary.json`'s).
    pub weights: [f64; 3],
    /// The grid keys' values, as typed, in the order of the keys.
    pub grid: Vec<(String, String)>,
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

/// Runs the scenario at every point and writes the sweep folder: `sweep.csv`, `report.md`
/// and each point's complete run folder under `points/`.
pub fn run(options: &SweepOptions) -> Result<Swept> {
    if let Some(out) = &options.out {
        RunFolder::check(out)?;
    }
    check_keys(options)?;
    let path = plan::locate(&options.scenario)?;
    let seeds = if options.seeds.is_empty() {
        vec![scenario_seed(&path, &options.overrides)?]
    } else {
        options.seeds.clone()
    };
    let plan = settings(options, &seeds)?;
    let mine: Vec<usize> = (0..plan.len())
        .filter(|&k| options.shard.is_none_or(|s| s.owns(k)))
        .collect();
    // Every point's input is checked before the sweep folder exists, against its world
    // (each model loaded once), and so is the cost of this shard's points together.
    let mut worlds = Worlds::default();
    let mut costs = Vec::with_capacity(plan.len());
    let mut forced = true;
    for setting in &plan {
        let loaded = kinds::load(&path, &point_overrides(&options.overrides, setting)?)?;
        costs.push(
            loaded
                .check(&mut worlds)
                .with_context(|| describe(setting))?,
        );
        forced &= loaded.allow_large_run();
    }
    let total = Cost::in_turn(mine.iter().map(|&k| costs[k]));
    if let Some(problem) = total.problem().filter(|_| !forced) {
        bail!(
            "this sweep of {} points {problem}. Sweep fewer values or seeds at once (or \
             shard it with --shard), or give --force for a deliberate big sweep",
            mine.len()
        );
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
        .map(|(k, setting)| point_name(k, setting))
        .collect();
    let result = (|| {
        if let Some(shard) = options.shard {
            let record = ShardRecord {
                shard,
                points: plan.iter().cloned().zip(names.iter().cloned()).collect(),
                scenario: crate::input::read_text(
                    &path,
                    "the scenario",
                    crate::input::MAX_TEXT_BYTES,
                )?,
                overrides: options.overrides.iter().map(|o| o.raw.clone()).collect(),
            };
            folder.write("shard.json", serde_json::to_string_pretty(&record)? + "\n")?;
        }
        let points = run_points(options, &path, &plan, &mine, &folder)?;
        Ok((write_results(&folder, &options.grid, &points)?, points))
    })();
    let (folder, (table, points)) = folder.conclude(result)?;
    Ok(Swept {
        folder,
        points,
        table,
    })
}

/// The sweep sets the seed, the weights it is given and its grid keys itself: `--set` may
/// not, and a key may not be on the grid twice.
fn check_keys(options: &SweepOptions) -> Result<()> {
    let is_weights = |key: &str| key.starts_with("reproduction.weights");
    for o in &options.overrides {
        let key = o.key();
        if key == "seed" || (is_weights(&key) && !options.weights.is_empty()) {
            bail!(
                "--set {}: the sweep sets `{key}` itself (use --weights / --seeds)",
                o.raw
            );
        }
        if options.grid.iter().any(|a| a.key == key) {
            bail!("--set {}: `{key}` is on the --grid too", o.raw);
        }
    }
    check_distinct("--seeds", &options.seeds)?;
    for (i, axis) in options.grid.iter().enumerate() {
        if let Some(v) = first_repeat(&axis.values) {
            bail!("--grid {}: the value {v} is given twice", axis.key);
        }
        if axis.key == "seed" {
            bail!("--grid {}: sweep seeds with --seeds", axis.key);
        }
        if is_weights(&axis.key) && !options.weights.is_empty() {
            bail!(
                "--grid {}: the weights are swept by --weights; give one or the other",
                axis.key
            );
        }
        if options.grid[..i].iter().any(|a| a.key == axis.key) {
            bail!("--grid {}: the key is on the grid twice", axis.key);
        }
    }
    Ok(())
}

/// Refuses a list of seeds that names one twice: its runs would only repeat.
pub(crate) fn check_distinct(flag: &str, seeds: &[u64]) -> Result<()> {
    match first_repeat(seeds) {
        Some(s) => bail!("{flag}: seed {s} is named twice"),
        None => Ok(()),
    }
}

/// The first item that an earlier one equals.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items
        .iter()
        .enumerate()
        .find(|&(i, item)| items[..i].contains(item))
        .map(|(_, item)| item)
}

/// Every point in order: weights, then the grid's keys (the last fastest), then seeds.
fn settings(options: &SweepOptions, seeds: &[u64]) -> Result<Vec<Setting>> {
    let weights: Vec<Option<[f64; 3]>> = if options.weights.is_empty() {
        vec![None]
    } else {
        options
            .weights
            .iter()
            .map(|w| Some([w.lambda(), w.psi(), w.phi()]))
            .collect()
    };
    let combinations = options
        .grid
        .iter()
        .try_fold(weights.len() * seeds.len(), |n: usize, axis| {
            n.checked_mul(axis.values.len())
        });
    match combinations {
        Some(n) if n <= MAX_POINTS => {}
        _ => bail!("the sweep has more than {MAX_POINTS} points; sweep fewer values at once"),
    }
    let mut grids: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for axis in &options.grid {
        grids = grids
            .iter()
            .flat_map(|g| {
                axis.values.iter().map(move |v| {
                    let mut g = g.clone();
                    g.push((axis.key.clone(), v.clone()));
                    g
                })
            })
            .collect();
    }
    Ok(weights
        .iter()
        .flat_map(|w| {
            grids.iter().flat_map(move |g| {
                seeds.iter().map(move |&seed| Setting {
                    weights: *w,
                    grid: g.clone(),
                    seed,
                })
            })
        })
        .collect())
}

/// A point's folder, named by its place in the whole sweep (so shards agree), its weights,
/// grid values (as file-name characters) and seed.
fn point_name(k: usize, setting: &Setting) -> PathBuf {
    let mut name = format!("{k:02}");
    if let Some(w) = setting.weights {
        name.push_str(&format!("-l{}-p{}-f{}", w[0], w[1], w[2]));
    }
    for (_, value) in &setting.grid {
        let safe: String = value
            .chars()
            .filter(|c| !c.is_whitespace() && *c != '"')
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                    c
                } else {
                    '_'
                }
            })
            .take(24)
            .collect();
        name.push('-');
        name.push_str(&safe);
    }
    name.push_str(&format!("-s{}", setting.seed));
    PathBuf::from("points").join(name)
}

fn run_points(
    options: &SweepOptions,
    path: &Path,
    plan: &[Setting],
    mine: &[usize],
    folder: &RunFolder,
) -> Result<Vec<Point>> {
    let bar = options.progress.bar("sweep", mine.len());
    let mut points = Vec::with_capacity(mine.len());
    for &k in mine {
        let setting = &plan[k];
        let name = point_name(k, setting);
        let run = RunOptions {
            scenario: path.display().to_string(),
            overrides: point_overrides(&options.overrides, setting)?,
            out: Some(folder.path(&name.display().to_string())),
            runs: options.runs.clone(),
            threads: options.threads,
            progress: Progress::hidden(),
        };
        let finished = experiment::run(&run).with_context(|| describe(setting))?;
        let summary = kinds::summary(&finished.folder).context("reading a point's summary")?;
        points.push(point(summary.as_ref(), setting, name));
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(points)
}

/// A point as errors name it.
fn describe(setting: &Setting) -> String {
    let mut parts = Vec::new();
    if let Some(w) = setting.weights {
        parts.push(format!("weights {w:?}"));
    }
    parts.extend(setting.grid.iter().map(|(k, v)| format!("{k}={v}")));
    parts.push(format!("seed {}", setting.seed));
    parts.join(", ")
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
        for (k, (setting, name)) in first.points.iter().enumerate() {
            let dir = owner[k % count].context("every shard is present")?;
            let from = dir.join(name);
            copy_tree(&from, &folder.path(&name.display().to_string()))?;
            let summary = kinds::summary(&from)?;
            points.push(point(summary.as_ref(), setting, name.clone()));
        }
        let keys: Vec<GridAxis> = first.points.first().map_or_else(Vec::new, |(s, _)| {
            s.grid
                .iter()
                .map(|(key, _)| GridAxis {
                    key: key.clone(),
                    values: Vec::new(),
                })
                .collect()
        });
        Ok((write_results(&folder, &keys, &points)?, points))
    })();
    let (folder, (table, points)) = folder.conclude(result)?;
    Ok(Swept {
        folder,
        points,
        table,
    })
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
    let loaded = kinds::load(path, overrides)?;
    Ok(loaded.seed())
}

fn point_overrides(common: &[Override], setting: &Setting) -> Result<Vec<Override>> {
    let mut own = vec![format!("seed={}", setting.seed)];
    if let Some(w) = setting.weights {
        own.extend([
            format!("reproduction.weights.lambda={:?}", w[0]),
            format!("reproduction.weights.psi={:?}", w[1]),
            format!("reproduction.weights.phi={:?}", w[2]),
        ]);
    }
    own.extend(setting.grid.iter().map(|(k, v)| format!("{k}={v}")));
    // A sweep's points are tabulated, not watched.
    own.push("report.videos=\"none\"".to_owned());
    let mut all = common.to_vec();
    for text in &own {
        all.push(Override::parse(text).map_err(anyhow::Error::msg)?);
    }
    Ok(all)
}

fn point(summary: &dyn RunSummary, setting: &Setting, folder: PathBuf) -> Point {
    let w = summary.weights();
    Point {
        weights: [w.lambda, w.psi, w.phi],
        grid: setting.grid.clone(),
        seed: setting.seed,
        trials: summary.trials(),
        success: summary.success(),
        criteria_met: summary.criteria_met(),
        outcomes: summary.outcomes(),
        folder,
    }
}

/// Writes `sweep.csv` and `report.md`; returns the markdown table. `grid` names the grid's
/// keys, in order.
fn write_results(folder: &RunFolder, grid: &[GridAxis], points: &[Point]) -> Result<String> {
    let classes: BTreeSet<&str> = points
        .iter()
        .flat_map(|p| p.outcomes.iter().map(|(k, _)| k.as_str()))
        .collect();
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["lambda", "psi", "phi"];
    header.extend(grid.iter().map(|a| a.key.as_str()));
    header.extend(["seed", "trials", "success", "criteria_met"]);
    header.extend(classes.iter().copied());
    header.push("run");
    csv.write_record(&header)?;
    let keys: String = grid.iter().map(|a| format!(" {} |", a.key)).collect();
    let mut table = format!(
        "| λ | ψ | φ |{keys} seed | success (95 % CI) | criteria met |{}\n|---|---|---|{}---|---|---|{}\n",
        classes
            .iter()
            .map(|c| format!(" {c} |"))
            .collect::<String>(),
        "---|".repeat(grid.len()),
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
        ];
        row.extend(p.grid.iter().map(|(_, v)| v.clone()));
        row.extend([
            p.seed.to_string(),
            p.trials.to_string(),
            p.success.to_string(),
            p.criteria_met.to_string(),
        ]);
        row.extend(class_counts.iter().cloned());
        row.push(p.folder.display().to_string());
        csv.write_record(&row)?;
        table.push_str(&format!(
            "| {} | {} | {} |{} {} | {} of {} ({}) | {} |{}\n",
            p.weights[0],
            p.weights[1],
            p.weights[2],
            p.grid
                .iter()
                .map(|(_, v)| format!(" {v} |"))
                .collect::<String>(),
            p.seed,
            p.success,
            p.trials,
            Share::new(p.success.min(p.trials), p.trials).interval(),
            if p.criteria_met { "yes" } else { "no" },
            class_counts
                .iter()
                .map(|n| format!(" {n} |"))
                .collect::<String>()
        ));
    }
    table.push_str(&per_setting(grid, points));
    let csv = csv.into_inner().context("writing sweep.csv")?;
    folder.write("sweep.csv", csv)?;
    folder.write(
        "report.md",
        format!(
            "# Sweep\n\nOne run per row; each row's complete run folder is in \
             `points/` (column `run` of sweep.csv).\n\n{table}"
        ),
    )?;
    Ok(table)
}

/// With more than one seed: each setting's (weights and grid values) successes over all its
/// seeds.
fn per_setting(grid: &[GridAxis], points: &[Point]) -> String {
    type Group<'a> = (([f64; 3], &'a [(String, String)]), Vec<&'a Point>);
    let mut groups: Vec<Group<'_>> = Vec::new();
    for p in points {
        let key = (p.weights, p.grid.as_slice());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.push(p),
            None => groups.push((key, vec![p])),
        }
    }
    if groups.iter().all(|(_, g)| g.len() < 2) {
        return String::new();
    }
    let keys: String = grid.iter().map(|a| format!(" {} |", a.key)).collect();
    let mut out = format!(
        "\nOver the seeds:\n\n| λ | ψ | φ |{keys} success (95 % CI) | fewest | most |\n|---|---|---|{}---|---|---|\n",
        "---|".repeat(grid.len())
    );
    for ((w, values), g) in &groups {
        let success: usize = g.iter().map(|p| p.success).sum();
        let trials: usize = g.iter().map(|p| p.trials).sum();
        let fewest = g.iter().map(|p| p.success).min().unwrap_or(0);
        let most = g.iter().map(|p| p.success).max().unwrap_or(0);
        let values: String = values.iter().map(|(_, v)| format!(" {v} |")).collect();
        out.push_str(&format!(
            "| {} | {} | {} |{values} {success} of {trials} ({}) | {fewest} | {most} |\n",
            w[0],
            w[1],
            w[2],
            Share::new(success.min(trials), trials).interval()
        ));
    }
    out.push_str(
        "\nThe interval is Wilson's, of the share over all the setting's trials: settings whose \
         intervals overlap are not told apart by these seeds.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_values_split_at_the_commas_between_them() {
        let axis = GridAxis::parse("reproduction.starts=[[0,0,0]],[[1,1,0]]").unwrap();
        assert_eq!(axis.values, ["[[0,0,0]]", "[[1,1,0]]"]);
        let axis = GridAxis::parse("description=\"a,b\",c").unwrap();
        assert_eq!(axis.values, ["\"a,b\"", "c"]);
        assert_eq!(
            GridAxis::parse("hierarchy.bottom.rows=8, 12")
                .unwrap()
                .values,
            ["8", "12"]
        );
        for bad in [
            "rows",
            "rows=",
            "rows=1,,2",
            "rows=[1,2",
            "a..b=1",
            "rows=1]",
        ] {
            assert!(GridAxis::parse(bad).is_err(), "{bad}");
        }
    }
}
