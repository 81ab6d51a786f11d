//! `hsome tune`: searches the selection weights of a tapping scenario (λ, ψ, φ on the simplex)
//! for the best **worst-seed** success count, on seeds that choose, and judges the choice on
//! seeds that did not. The paper found its weights "by trial and error" (V-A3); this is the
//! trial and error, done the same way every time.
//!
//! The objective is piecewise constant (a count of successful trials), so the search is a
//! grid: every point of the simplex at step 0.1, then, for each of `rounds` refinements, the
//! points at half the step around the best few points so far. Training does not depend on
//! the weights, so each choosing seed's demonstrations and hierarchies are made once and
//! every point only reproduces.

use crate::experiment::{self, RunOptions, progress::Progress};
use crate::kinds::tapping::metrics::Outcome;
use crate::kinds::tapping::plan::TappingPlan;
use crate::kinds::tapping::runner::{self, Taught};
use crate::kinds::{self, tapping};
use crate::plan::cost::Cost;
use crate::plan::{self, Override, Plan};
use crate::plots::{Dot, Figure, Line, Marker, Note, Panel, Shape, colour};
use crate::report::save_figures;
use crate::run_folder::RunFolder;
use crate::runner::timing::Timing;
use crate::shard::{Shard, check_complete, read_shards};
use crate::stats::Share;
use crate::sweep::check_distinct;
use anyhow::{Context, Result, bail};
use hsome_core::{RecallConfig, SelectionWeights};
use sim_mujoco::tapping::TappingWorld;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Weights are multiples of `1 / DENOM`: the 0.1 grid refined up to three times.
const DENOM: u32 = 80;
/// The first grid's step, in units of `1 / DENOM` (0.1).
const FIRST_STEP: u32 = 8;
/// Most refinements: each halves the step, down to `1 / DENOM`.
pub const MAX_ROUNDS: usize = 3;
/// A point of the search: numerators of λ, ψ, φ over `DENOM`, summing to `DENOM`.
type Grid = [u32; 3];

/// What `hsome tune` was asked to do.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// A tapping scenario name (looked up in `scenarios/`) or a path.
    pub scenario: String,
    /// The seeds whose worst success count chooses the weights.
    pub seeds: Vec<u64>,
    /// Seeds the chosen weights are judged on, apart from the choice.
    pub judge_seeds: Vec<u64>,
    /// Refinements of the 0.1 grid (0 to [`MAX_ROUNDS`]).
    pub rounds: usize,
    /// How many of the best points each refinement searches around (at least 1).
    pub keep: usize,
    /// `--set` overrides applied to every run (not the seed or the weights).
    pub overrides: Vec<Override>,
    /// The tune folder; by default `<runs>/<scenario>-tune/<timestamp>`.
    pub out: Option<PathBuf>,
    pub runs: PathBuf,
    pub threads: Option<usize>,
    pub progress: Progress,
    /// Evaluate only this shard's part of the first grid (`--shard K/N`), for
    /// [`merge`] to finish; `None` runs the whole search.
    pub shard: Option<Shard>,
}

/// What a shard of a tune records (`shard.json`): the search it is part of and its part of
/// the first grid's evaluations.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct TuneShard {
    shard: Shard,
    /// The scenario as named, and its text when the shard ran.
    scenario: String,
    scenario_text: String,
    seeds: Vec<u64>,
    judge_seeds: Vec<u64>,
    rounds: usize,
    keep: usize,
    overrides: Vec<String>,
    evaluations: Vec<Evaluation>,
}

/// A finished tune.
#[derive(Debug)]
pub struct Tuned {
    pub folder: PathBuf,
    /// The chosen λ, ψ, φ.
    pub best: [f64; 3],
    /// The summary printed at the end (also in `report.md`).
    pub table: String,
}

/// One point's result on every choosing seed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Evaluation {
    point: Grid,
    /// The refinement that evaluated it (0 = the first grid).
    round: usize,
    /// Per choosing seed: successes and the count of each outcome class.
    per_seed: Vec<SeedResult>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct SeedResult {
    trials: usize,
    success: usize,
    outcomes: BTreeMap<String, usize>,
}

impl Evaluation {
    fn worst(&self) -> usize {
        self.per_seed.iter().map(|s| s.success).min().unwrap_or(0)
    }

    fn total(&self) -> usize {
        self.per_seed.iter().map(|s| s.success).sum()
    }

    /// Higher is better: the worst seed first, then the total, then (for a deterministic
    /// choice among equals) the larger λ, then the larger ψ.
    fn rank(&self) -> (usize, usize, u32, u32) {
        (self.worst(), self.total(), self.point[0], self.point[1])
    }
}

fn weights_of(p: Grid) -> [f64; 3] {
    p.map(|n| f64::from(n) / f64::from(DENOM))
}

/// Every simplex point on the grid of `step`.
fn grid(step: u32) -> Vec<Grid> {
    let mut out = Vec::new();
    for l in (0..=DENOM).step_by(step as usize) {
        for p in (0..=DENOM - l).step_by(step as usize) {
            out.push([l, p, DENOM - l - p]);
        }
    }
    out
}

/// The simplex points of the grid of `step` within `reach` (per weight) of `centre`.
fn around(centre: Grid, step: u32, reach: u32) -> Vec<Grid> {
    grid(step)
        .into_iter()
        .filter(|q| (0..3).all(|k| q[k].abs_diff(centre[k]) <= reach))
        .collect()
}

/// Keys the tuner sets itself.
const OWN_KEYS: [&str; 5] = [
    "seed",
    "reproduction.weights",
    "reproduction.weights.lambda",
    "reproduction.weights.psi",
    "reproduction.weights.phi",
];

/// Runs the search and the judgement and writes the tune folder; with a shard, only that
/// shard's part of the first grid.
pub fn run(options: &TuneOptions) -> Result<Tuned> {
    if let Some(out) = &options.out {
        RunFolder::check(out)?;
    }
    let (path, plans, world, costs) = prepare(options)?;
    match options.shard {
        Some(shard) => {
            let share = (0..grid(FIRST_STEP).len())
                .filter(|&k| shard.owns(k))
                .count();
            check_cost(options, &plans, &costs, share, false)?;
        }
        None => check_cost(
            options,
            &plans,
            &costs,
            most_points(options.rounds, options.keep),
            true,
        )?,
    }
    let pool = pool(options.threads)?;
    let stem = path
        .file_stem()
        .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    let folder = match (&options.out, options.shard) {
        (Some(out), _) => RunFolder::create(out)?,
        (None, Some(s)) => RunFolder::create_timestamped(
            &options.runs,
            &format!("{stem}-tune-shard-{}-of-{}", s.index, s.count),
        )?,
        (None, None) => RunFolder::create_timestamped(&options.runs, &format!("{stem}-tune"))?,
    };
    let choosing = &plans[..options.seeds.len()];
    let result = pool.install(|| match options.shard {
        Some(shard) => search_shard(options, shard, &path, choosing, &world, &folder),
        None => search(options, &path, choosing, &world, &folder, Vec::new()),
    });
    let (folder, (table, best)) = folder.conclude(result)?;
    Ok(Tuned {
        folder,
        best,
        table,
    })
}

/// Joins the folders of every shard of one tune, finishes the search (the refinements,
/// which need every earlier result) and the judgement, and writes the tune folder one
/// process would have written (`tune.csv` and `tuned.toml` byte for byte; `report.md`'s
/// timing differs).
pub fn merge(
    shards: &[PathBuf],
    out: &Path,
    threads: Option<usize>,
    progress: Progress,
) -> Result<Tuned> {
    RunFolder::check(out)?;
    let records: Vec<TuneShard> = read_shards(shards, "tune")?;
    let first = &records[0];
    let count = first.shard.count;
    let same = |r: &TuneShard| {
        (&r.scenario, &r.scenario_text, &r.seeds, &r.judge_seeds)
            == (
                &first.scenario,
                &first.scenario_text,
                &first.seeds,
                &first.judge_seeds,
            )
            && (r.rounds, r.keep, &r.overrides, r.shard.count)
                == (first.rounds, first.keep, &first.overrides, count)
    };
    if let Some((dir, _)) = shards.iter().zip(&records).find(|(_, r)| !same(r)) {
        bail!(
            "{} is a shard of another tune than {} (its scenario, seeds or settings differ)",
            dir.display(),
            shards[0].display()
        );
    }
    check_complete(records.iter().map(|r| r.shard), count)?;
    let options = TuneOptions {
        scenario: first.scenario.clone(),
        seeds: first.seeds.clone(),
        judge_seeds: first.judge_seeds.clone(),
        rounds: first.rounds,
        keep: first.keep,
        overrides: first
            .overrides
            .iter()
            .map(|o| Override::parse(o).map_err(anyhow::Error::msg))
            .collect::<Result<_>>()?,
        out: Some(out.to_path_buf()),
        runs: PathBuf::from("runs"),
        threads,
        progress,
        shard: None,
    };
    let (path, plans, world, costs) = prepare(&options)?;
    let refinements =
        most_points(options.rounds, options.keep).saturating_sub(grid(FIRST_STEP).len());
    check_cost(&options, &plans, &costs, refinements, true)?;
    let text = crate::input::read_text(&path, "the scenario", crate::input::MAX_TEXT_BYTES)?;
    if text != first.scenario_text {
        bail!(
            "{} has changed since the shards ran; merge with the scenario they ran",
            path.display()
        );
    }
    for (dir, r) in shards.iter().zip(&records) {
        for e in &r.evaluations {
            check_evaluation(e, &plans[..options.seeds.len()])
                .with_context(|| format!("{}: shard.json", dir.display()))?;
        }
    }
    // The first grid, in the order one process evaluates it.
    let mut evaluated: Vec<Evaluation> = records
        .iter()
        .flat_map(|r| r.evaluations.iter().cloned())
        .collect();
    let order = grid(FIRST_STEP);
    evaluated.sort_by_key(|e| order.iter().position(|p| *p == e.point));
    if evaluated.iter().map(|e| e.point).collect::<Vec<_>>() != order {
        bail!("the shards do not hold exactly the first grid's points");
    }
    let pool = pool(threads)?;
    let folder = RunFolder::create(out)?;
    let choosing = &plans[..options.seeds.len()];
    let result = pool.install(|| search(&options, &path, choosing, &world, &folder, evaluated));
    let (folder, (table, best)) = folder.conclude(result)?;
    Ok(Tuned {
        folder,
        best,
        table,
    })
}

/// Checks a shard's evaluation against what a search can have measured on `plans` (the
/// choosing seeds'): a point of the first grid, one result per seed, each of the plan's
/// trials counted once among the outcome classes, and no more successes than trials that
/// made the taps the criteria ask for.
fn check_evaluation(e: &Evaluation, plans: &[Plan<TappingPlan>]) -> Result<()> {
    let [l, p, f] = weights_of(e.point);
    let at = format!("the evaluation at λ {l}, ψ {p}, φ {f}");
    if e.round != 0 || !grid(FIRST_STEP).contains(&e.point) {
        bail!("{at} (round {}) is not a point of the first grid", e.round);
    }
    if e.per_seed.len() != plans.len() {
        bail!(
            "{at} has {} results, for {} choosing seeds",
            e.per_seed.len(),
            plans.len()
        );
    }
    for (plan, s) in plans.iter().zip(&e.per_seed) {
        let seed = plan.seed;
        let trials = plan.experiment.trials;
        if s.trials != trials {
            bail!(
                "{at}: seed {seed} ran {} trials, not the plan's {trials}",
                s.trials
            );
        }
        let names: Vec<&str> = Outcome::ALL.iter().map(|o| o.name()).collect();
        if let Some(k) = s.outcomes.keys().find(|k| !names.contains(&k.as_str())) {
            bail!("{at}: seed {seed}: `{k}` is not an outcome class (expected {names:?})");
        }
        let counted: usize = names
            .iter()
            .map(|n| s.outcomes.get(*n).copied().unwrap_or(0))
            .try_fold(0usize, usize::checked_add)
            .unwrap_or(usize::MAX);
        if names.iter().any(|n| !s.outcomes.contains_key(*n)) || counted != trials {
            bail!(
                "{at}: seed {seed}: its outcome classes count {counted} trials of {trials} \
                 (every class once, the trials once)"
            );
        }
        let tapped = s
            .outcomes
            .get(Outcome::of(plan.experiment.criteria.taps).name())
            .copied()
            .unwrap_or(0);
        if s.success > tapped {
            bail!(
                "{at}: seed {seed} claims {} successes, but only {tapped} of its {trials} \
                 trials made the {} taps a success needs",
                s.success,
                plan.experiment.criteria.taps
            );
        }
    }
    Ok(())
}

/// A tune's scenario, its plans (the choosing seeds', then the judging seeds'), their world
/// and each plan's cost estimate.
type Prepared = (PathBuf, Vec<Plan<TappingPlan>>, TappingWorld, Vec<Cost>);

/// Checks the request and loads every plan and the world, before any folder exists.
fn prepare(options: &TuneOptions) -> Result<Prepared> {
    if options.seeds.is_empty() {
        bail!("name the seeds that choose, e.g. --seeds 7,11,99");
    }
    check_distinct("--seeds", &options.seeds)?;
    check_distinct("--judge-seeds", &options.judge_seeds)?;
    if options.rounds > MAX_ROUNDS {
        bail!(
            "--rounds {}: at most {MAX_ROUNDS} refinements of the 0.1 grid (down to a step of \
             1/{DENOM})",
            options.rounds
        );
    }
    if options.keep == 0 {
        bail!("--keep 0: each refinement searches around at least one point");
    }
    if let Some(s) = options
        .seeds
        .iter()
        .find(|s| options.judge_seeds.contains(s))
    {
        bail!("seed {s} both chooses and judges; a judging seed must not choose");
    }
    for o in &options.overrides {
        if OWN_KEYS.contains(&o.key().as_str()) {
            bail!(
                "--set {}: the tuner sets `{}` itself (use --seeds / --judge-seeds)",
                o.raw,
                o.key()
            );
        }
    }
    let path = plan::locate(&options.scenario)?;
    let plans = options
        .seeds
        .iter()
        .chain(&options.judge_seeds)
        .map(|&seed| tapping_plan(&path, &options.overrides, seed))
        .collect::<Result<Vec<_>>>()?;
    let (world, _) = runner::load(&plans[0])?;
    let costs = plans
        .iter()
        .map(|p| <tapping::Tapping as crate::kind::Experiment>::check(p, &world))
        .collect::<Result<Vec<_>>>()?;
    Ok((path, plans, world, costs))
}

/// Most points a search evaluates: the first grid, then at most 19 around each point a
/// refinement keeps (the finer grid's points within the coarser step of it in each of λ, ψ
/// and φ: a hexagon two steps across each way), never more than the finest grid holds.
fn most_points(rounds: usize, keep: usize) -> usize {
    let mut step = FIRST_STEP;
    let mut points = grid(step).len();
    for _ in 0..rounds {
        step /= 2;
        points = points.saturating_add(keep.saturating_mul(19));
    }
    points.min(grid(step).len())
}

/// Refuses a tune whose runs together would exceed the machine (each alone was checked
/// with its plan): the choosing seeds taught once and reproduced at up to `points` weights,
/// then, if `judged`, every judging seed run once.
fn check_cost(
    options: &TuneOptions,
    plans: &[Plan<TappingPlan>],
    costs: &[Cost],
    points: usize,
    judged: bool,
) -> Result<()> {
    let (choosing, judging) = costs.split_at(options.seeds.len());
    let judging = if judged { judging } else { &[] };
    let forced = plans.iter().all(|p| p.allow_large_run);
    match Cost::tune(choosing, points, judging).problem() {
        Some(problem) if !forced => bail!(
            "this tune of {} seeds at up to {points} weight points {problem}. Choose and judge \
             on fewer seeds, search fewer points (--rounds, --keep) or shard it (--shard), or \
             give --force for a deliberate big tune",
            choosing.len() + judging.len()
        ),
        _ => Ok(()),
    }
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        pool = pool.num_threads(n);
    }
    pool.build().context("starting the worker threads")
}

/// Every choosing seed's demonstrations and hierarchies, made once for every point.
fn teach_all(plans: &[Plan<TappingPlan>], world: &TappingWorld) -> Result<Vec<Taught>> {
    let mut timing = Timing::default();
    plans
        .iter()
        .map(|p| runner::teach(p, world, &mut timing, &Progress::hidden()))
        .collect()
}

/// A shard's part of the first grid: every `count`-th point, evaluated and recorded.
fn search_shard(
    options: &TuneOptions,
    shard: Shard,
    path: &Path,
    plans: &[Plan<TappingPlan>],
    world: &TappingWorld,
    folder: &RunFolder,
) -> Result<(String, [f64; 3])> {
    let taught = teach_all(plans, world)?;
    let mine: Vec<Grid> = grid(FIRST_STEP)
        .into_iter()
        .enumerate()
        .filter(|&(k, _)| shard.owns(k))
        .map(|(_, p)| p)
        .collect();
    let bar = options.progress.bar("tune", mine.len());
    let mut evaluations = Vec::with_capacity(mine.len());
    for point in mine {
        evaluations.push(evaluate(point, 0, plans, world, &taught)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    write_csv(folder, options, &evaluations)?;
    let record = TuneShard {
        shard,
        scenario: options.scenario.clone(),
        scenario_text: crate::input::read_text(path, "the scenario", crate::input::MAX_TEXT_BYTES)?,
        seeds: options.seeds.clone(),
        judge_seeds: options.judge_seeds.clone(),
        rounds: options.rounds,
        keep: options.keep,
        overrides: options.overrides.iter().map(|o| o.raw.clone()).collect(),
        evaluations,
    };
    folder.write("shard.json", serde_json::to_string_pretty(&record)? + "\n")?;
    let best = record
        .evaluations
        .iter()
        .max_by_key(|e| e.rank())
        .map_or([0.0; 3], |e| weights_of(e.point));
    Ok((
        format!(
            "shard {}/{}: {} of the first grid's {} points evaluated; join every shard with \
             `hsome tune merge`",
            shard.index,
            shard.count,
            record.evaluations.len(),
            grid(FIRST_STEP).len()
        ),
        best,
    ))
}

fn tapping_plan(path: &Path, common: &[Override], seed: u64) -> Result<Plan<TappingPlan>> {
    let mut overrides = common.to_vec();
    overrides.push(Override::parse(&format!("seed={seed}")).map_err(anyhow::Error::msg)?);
    let loaded = kinds::load(path, &overrides)?;
    match tapping::plan_of(&*loaded) {
        Some(p) => Ok(p.clone()),
        None => bail!(
            "{}: `hsome tune` searches tapping scenarios, and this is a {} scenario; compare \
             its weights with `hsome sweep`",
            path.display(),
            loaded.kind()
        ),
    }
}

/// The search from the first grid (or from its `evaluated` points, when shards made them),
/// the files and the judgement; returns the summary table and the choice.
fn search(
    options: &TuneOptions,
    path: &Path,
    plans: &[Plan<TappingPlan>],
    world: &TappingWorld,
    folder: &RunFolder,
    mut evaluated: Vec<Evaluation>,
) -> Result<(String, [f64; 3])> {
    // What the end writes, checked before hours of search: the tuned scenario must load (its
    // weights are the only thing the search changes).
    tuned_scenario(path, options, plans, weights_of(grid(FIRST_STEP)[0]))
        .context("checking the tuned scenario the search will write")?;
    let started = Instant::now();
    let taught = teach_all(plans, world)?;
    let teach_seconds = started.elapsed().as_secs_f64();

    let mut step = FIRST_STEP;
    let mut todo = if evaluated.is_empty() {
        grid(step)
    } else {
        Vec::new()
    };
    let bar = options.progress.bar("tune", todo.len());
    let search_started = Instant::now();
    for round in 0..=options.rounds {
        if round > 0 {
            let reach = step;
            step /= 2;
            let mut best: Vec<&Evaluation> = evaluated.iter().collect();
            best.sort_by_key(|e| std::cmp::Reverse(e.rank()));
            todo = best
                .iter()
                .take(options.keep)
                .flat_map(|e| around(e.point, step, reach))
                .collect();
            todo.sort_unstable();
            todo.dedup();
            todo.retain(|q| !evaluated.iter().any(|e| e.point == *q));
            bar.inc_length(todo.len() as u64);
        }
        for &point in &todo {
            evaluated.push(evaluate(point, round, plans, world, &taught)?);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let search_seconds = search_started.elapsed().as_secs_f64();
    let best = evaluated
        .iter()
        .max_by_key(|e| e.rank())
        .context("no point was evaluated")?
        .clone();

    // The results first: a failure while judging keeps them, the figure and the report.
    write_csv(folder, options, &evaluated)?;
    let weights = weights_of(best.point);
    let tuned_text = tuned_scenario(path, options, plans, weights)?;
    let tuned_path = folder.write("tuned.toml", &tuned_text)?;
    let figures = save_figures(
        folder,
        vec![(
            "simplex".to_owned(),
            simplex_figure(
                &evaluated,
                &best,
                plans.first().map_or(0, |p| p.experiment.criteria.taps),
            ),
        )],
    )?;
    let timing = format!(
        "## Timing\n\nTeaching (demonstrations and training) took {teach_seconds:.1} s for {} seeds, \
         once; the {} points' reproductions took {search_seconds:.1} s. Teaching anew for every \
         point would have added {:.0} s.\n",
        plans.len(),
        evaluated.len(),
        teach_seconds * (evaluated.len().saturating_sub(1)) as f64
    );
    let write_report = |judged: &[Judged]| -> Result<String> {
        let table = summary_table(options, &evaluated, &best, judged, plans);
        folder.write(
            "report.md",
            format!(
                "# Weight tune: {}\n\n{}\n{timing}\n{figures}",
                plans[0].name, table
            ),
        )?;
        Ok(table)
    };
    write_report(&[])?;
    let judged = judge(options, &tuned_path, folder)?;
    let table = write_report(&judged)?;
    Ok((table, weights))
}

fn evaluate(
    point: Grid,
    round: usize,
    plans: &[Plan<TappingPlan>],
    world: &TappingWorld,
    taught: &[Taught],
) -> Result<Evaluation> {
    let [l, p, f] = weights_of(point);
    let weights = SelectionWeights::new(l, p, f)?;
    let mut per_seed = Vec::with_capacity(plans.len());
    for (plan, taught) in plans.iter().zip(taught) {
        let recall = RecallConfig {
            weights,
            ..plan.experiment.recall
        };
        let mut timing = Timing::default();
        let runs = runner::reproduce_all(
            plan,
            world,
            taught,
            recall,
            &mut timing,
            &Progress::hidden(),
        )
        .with_context(|| format!("weights {l}, {p}, {f}, seed {}", plan.seed))?;
        let mut outcomes: BTreeMap<String, usize> = Outcome::ALL
            .iter()
            .map(|o| (o.name().to_owned(), 0))
            .collect();
        for r in &runs {
            *outcomes
                .entry(r.result.outcome.name().to_owned())
                .or_default() += 1;
        }
        per_seed.push(SeedResult {
            trials: runs.len(),
            success: runs.iter().filter(|r| r.result.success).count(),
            outcomes,
        });
    }
    Ok(Evaluation {
        point,
        round,
        per_seed,
    })
}

/// `tune.csv`: every point and seed.
fn write_csv(folder: &RunFolder, options: &TuneOptions, evaluated: &[Evaluation]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "round".to_owned(),
        "lambda".into(),
        "psi".into(),
        "phi".into(),
        "seed".into(),
        "trials".into(),
        "success".into(),
    ];
    header.extend(Outcome::ALL.iter().map(|o| o.name().to_owned()));
    csv.write_record(&header)?;
    for e in evaluated {
        let w = weights_of(e.point);
        for (seed, s) in options.seeds.iter().zip(&e.per_seed) {
            let mut row = vec![
                e.round.to_string(),
                w[0].to_string(),
                w[1].to_string(),
                w[2].to_string(),
                seed.to_string(),
                s.trials.to_string(),
                s.success.to_string(),
            ];
            row.extend(
                Outcome::ALL
                    .iter()
                    .map(|o| s.outcomes[o.name()].to_string()),
            );
            csv.write_record(&row)?;
        }
    }
    let csv = csv.into_inner().context("writing tune.csv")?;
    folder.write("tune.csv", csv)?;
    Ok(())
}

/// The scenario with the chosen weights and its paths made absolute, so it runs from the
/// tune folder as it is; its comments say how it was chosen.
fn tuned_scenario(
    path: &Path,
    options: &TuneOptions,
    plans: &[Plan<TappingPlan>],
    weights: [f64; 3],
) -> Result<String> {
    let absolute = |p: &Path| -> Result<String> {
        let full =
            std::fs::canonicalize(p).with_context(|| format!("resolving {}", p.display()))?;
        Ok(toml_edit::Value::from(full.display().to_string()).to_string())
    };
    let plan = &plans[0];
    let mut overrides = options.overrides.clone();
    for text in [
        format!("reproduction.weights.lambda={:?}", weights[0]),
        format!("reproduction.weights.psi={:?}", weights[1]),
        format!("reproduction.weights.phi={:?}", weights[2]),
        format!("hierarchy={}", absolute(&plan.hierarchy_path)?),
        format!("world.model={}", absolute(&plan.model)?),
    ]
    .into_iter()
    // The criterion as chosen by: with fewer trials than the scenario was written for it
    // was scaled, and the file's own trial count would no longer scale it.
    .chain(
        plan.scaled_from
            .map(|s| format!("criteria.min_success={}", s.scaled)),
    ) {
        overrides.push(Override::parse(&text).map_err(anyhow::Error::msg)?);
    }
    let loaded = kinds::load(path, &overrides)?;
    let Some(tuned) = tapping::plan_of(&*loaded) else {
        bail!("{}: not a tapping scenario", path.display());
    };
    let seeds = |s: &[u64]| s.iter().map(u64::to_string).collect::<Vec<_>>().join(",");
    let sets: String = options
        .overrides
        .iter()
        .map(|o| format!(" --set '{}'", o.raw))
        .collect();
    Ok(format!(
        "# Tuned by `hsome tune {} --seeds {} --rounds {} --keep {}{sets}`: the selection weights\n\
         # with the best worst-seed success over seeds {}. Judged on seeds {} (report.md).\n\
         # Paths are absolute so this file runs from anywhere.\n\n{}",
        path.display(),
        seeds(&options.seeds),
        options.rounds,
        options.keep,
        seeds(&options.seeds),
        if options.judge_seeds.is_empty() {
            "none".to_owned()
        } else {
            seeds(&options.judge_seeds)
        },
        tuned.resolved
    ))
}

/// A judging seed's complete run of the tuned scenario.
struct Judged {
    seed: u64,
    success: usize,
    trials: usize,
    outcomes: BTreeMap<String, usize>,
}

fn judge(options: &TuneOptions, tuned: &Path, folder: &RunFolder) -> Result<Vec<Judged>> {
    let bar = options.progress.bar("judge", options.judge_seeds.len());
    let judged = options
        .judge_seeds
        .iter()
        .map(|&seed| {
            let run = RunOptions {
                scenario: tuned.display().to_string(),
                overrides: vec![
                    Override::parse(&format!("seed={seed}")).map_err(anyhow::Error::msg)?,
                    // Judging runs are tabulated, not watched.
                    Override::parse("report.videos=\"none\"").map_err(anyhow::Error::msg)?,
                ],
                out: Some(folder.path(&format!("judge/seed-{seed}"))),
                runs: options.runs.clone(),
                threads: options.threads,
                progress: Progress::hidden(),
            };
            let finished = experiment::run(&run).with_context(|| format!("judging seed {seed}"))?;
            let summary =
                kinds::summary(&finished.folder).context("reading a judged run's summary.json")?;
            bar.inc(1);
            Ok(Judged {
                seed,
                success: summary.success(),
                trials: summary.trials(),
                outcomes: summary.outcomes().into_iter().collect(),
            })
        })
        .collect();
    bar.finish_and_clear();
    judged
}

/// The nearest evaluated point (per-weight distance) whose worst seed falls more than one
/// trial below the best's: how wide the best point's plateau is.
fn plateau(evaluated: &[Evaluation], best: &Evaluation) -> (usize, Option<f64>) {
    let floor = best.worst().saturating_sub(1);
    let within = evaluated.iter().filter(|e| e.worst() >= floor).count();
    let distance = |e: &Evaluation| {
        (0..3)
            .map(|k| e.point[k].abs_diff(best.point[k]))
            .max()
            .unwrap_or(0)
    };
    let cliff = evaluated
        .iter()
        .filter(|e| e.worst() < floor)
        .map(distance)
        .min()
        .map(|d| f64::from(d) / f64::from(DENOM));
    (within, cliff)
}

fn summary_table(
    options: &TuneOptions,
    evaluated: &[Evaluation],
    best: &Evaluation,
    judged: &[Judged],
    plans: &[Plan<TappingPlan>],
) -> String {
    let w = weights_of(best.point);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Searched {} weight triples: the 0.1 grid of the simplex, then {} refinement(s) around \
         the {} best. Chosen on seeds {:?} by the worst seed's successes (then the total).\n",
        evaluated.len(),
        options.rounds,
        options.keep,
        options.seeds
    );
    let _ = writeln!(
        t,
        "**Chosen: λ {}, ψ {}, φ {}** (`tuned.toml`), worst seed {} of {}.\n",
        w[0],
        w[1],
        w[2],
        best.worst(),
        best.per_seed.first().map_or(0, |s| s.trials)
    );
    let classes: Vec<&str> = Outcome::ALL.iter().map(|o| o.name()).collect();
    let _ = writeln!(
        t,
        "| seed | role | success (95 % CI) |{}\n|---|---|---|{}",
        classes
            .iter()
            .map(|c| format!(" {c} |"))
            .collect::<String>(),
        "---|".repeat(classes.len())
    );
    for (plan, s) in plans.iter().zip(&best.per_seed) {
        let _ = writeln!(
            t,
            "| {} | chooses | {} of {} ({}) |{}",
            plan.seed,
            s.success,
            s.trials,
            Share::new(s.success.min(s.trials), s.trials).interval(),
            classes
                .iter()
                .map(|c| format!(" {} |", s.outcomes[*c]))
                .collect::<String>()
        );
    }
    for j in judged {
        let _ = writeln!(
            t,
            "| {} | judges (never chose) | {} of {} ({}) |{}",
            j.seed,
            j.success,
            j.trials,
            Share::new(j.success.min(j.trials), j.trials).interval(),
            classes
                .iter()
                .map(|c| format!(" {} |", j.outcomes.get(*c).copied().unwrap_or(0)))
                .collect::<String>()
        );
    }
    let (within, cliff) = plateau(evaluated, best);
    let _ = writeln!(
        t,
        "\nPlateau: {within} of the {} points keep the worst seed within one trial of the best; {}",
        evaluated.len(),
        match cliff {
            Some(d) => format!(
                "the nearest that does not is {d} away in some weight (a narrow plateau means a \
                 lucky point)."
            ),
            None => "every point evaluated does.".to_owned(),
        }
    );
    let mut ranked: Vec<&Evaluation> = evaluated.iter().collect();
    ranked.sort_by_key(|e| std::cmp::Reverse(e.rank()));
    let _ = writeln!(
        t,
        "\nThe ten best points (the total's share with Wilson's 95 % interval: points whose \
         intervals overlap are a plateau these seeds do not tell apart):\n\n\
         | λ | ψ | φ | worst | total (95 % CI) | per seed |\n|---|---|---|---|---|---|"
    );
    for e in ranked.iter().take(10) {
        let w = weights_of(e.point);
        let all: usize = e.per_seed.iter().map(|s| s.trials).sum();
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} of {} ({}) | {:?} |",
            w[0],
            w[1],
            w[2],
            e.worst(),
            e.total(),
            all,
            Share::new(e.total().min(all), all).interval(),
            e.per_seed.iter().map(|s| s.success).collect::<Vec<_>>()
        );
    }
    t
}

/// The weights the paper reproduced its experiment with: (0.1, 0.9, 0) for the double tap
/// (Experiment A), (0.45, 0.495, 0.055) for the single tap (Experiment B).
fn papers_weights(taps: usize) -> Option<[f64; 3]> {
    match taps {
        2 => Some([0.1, 0.9, 0.0]),
        1 => Some([0.45, 0.495, 0.055]),
        _ => None,
    }
}

/// Where weights `[λ, ψ, φ]` lie in the ternary plot: λ = 1 bottom left, ψ = 1 bottom
/// right, φ = 1 at the top.
fn ternary([_, psi, phi]: [f64; 3]) -> [f64; 2] {
    [psi + phi / 2.0, phi * 3f64.sqrt() / 2.0]
}

/// The ternary plot's frame: the triangle, a gridline every 0.1 of each weight and its
/// value at the side it is read on (λ along the bottom, ψ along the right, φ along the
/// left), and each weight's name beside its side.
fn ternary_frame() -> (Vec<Line>, Vec<Note>) {
    let grid = |points: Vec<[f64; 2]>| Line {
        points,
        color: colour::GREY,
        width: 1,
        ..Line::default()
    };
    let mut lines = vec![Line {
        points: [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ]
        .map(ternary)
        .to_vec(),
        color: colour::BLACK,
        ..Line::default()
    }];
    let mut notes = Vec::new();
    for k in 1..10 {
        let v = f64::from(k) / 10.0;
        let u = 1.0 - v;
        let (lambda, psi, phi) = (
            [[v, u, 0.0], [v, 0.0, u]].map(ternary),
            [[0.0, v, u], [u, v, 0.0]].map(ternary),
            [[u, 0.0, v], [0.0, u, v]].map(ternary),
        );
        lines.extend([
            grid(lambda.to_vec()),
            grid(psi.to_vec()),
            grid(phi.to_vec()),
        ]);
        let text = format!("{v:.1}");
        notes.push(Note {
            at: [lambda[0][0] - 0.02, lambda[0][1] - 0.04],
            text: text.clone(),
            title: false,
        });
        notes.push(Note {
            at: [psi[0][0] + 0.045, psi[0][1] + 0.02],
            text: text.clone(),
            title: false,
        });
        notes.push(Note {
            at: [phi[0][0] - 0.045, phi[0][1] + 0.02],
            text,
            title: false,
        });
    }
    let h = 3f64.sqrt() / 2.0;
    for (at, text) in [
        ([0.5, -0.12], "λ (input match), grows to the left"),
        ([0.9, 0.78 * h], "ψ (historical match)"),
        ([0.1, 0.78 * h], "φ (reward)"),
    ] {
        notes.push(Note {
            at,
            text: text.to_owned(),
            title: true,
        });
    }
    (lines, notes)
}

/// The selection weights' simplex as a ternary plot, a dot per evaluated point coloured by
/// its worst seed's successes, the choice circled, the paper's weights for the experiment
/// marked.
fn simplex_figure(evaluated: &[Evaluation], best: &Evaluation, taps: usize) -> Figure {
    let at = |p: Grid| ternary(weights_of(p));
    let trials = best.per_seed.first().map_or(1, |s| s.trials) as f64;
    let (lines, notes) = ternary_frame();
    let mut markers = vec![Marker {
        label: "chosen".into(),
        at: at(best.point),
        shape: Shape::Circle,
        color: colour::HIGHLIGHT,
        size: 22.0,
        hollow: true,
    }];
    if let Some(w) = papers_weights(taps) {
        markers.push(Marker {
            label: format!("the paper's weights ({}, {}, {})", w[0], w[1], w[2]),
            at: ternary(w),
            shape: Shape::Square,
            color: colour::BLACK,
            size: 16.0,
            hollow: true,
        });
    }
    let h = 3f64.sqrt() / 2.0;
    Figure {
        title: "Worst-seed successes over the selection weights (λ + ψ + φ = 1)".into(),
        panels: vec![Panel {
            title: "a point's weights are read along the gridlines to each side; bright = more"
                .into(),
            lines,
            notes,
            no_axes: true,
            markers,
            dots: evaluated
                .iter()
                .map(|e| Dot {
                    at: at(e.point),
                    value: e.worst() as f64,
                })
                .collect(),
            dot_range: (0.0, trials),
            scale_label: "the worst seed's successes".into(),
            x_range: Some((-0.12, 1.12)),
            y_range: Some((-0.17, h + 0.05)),
            equal_aspect: true,
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (760, 720),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_simplex_is_a_ternary_plot_with_the_choice_and_the_papers_weights_marked() {
        let evaluation = |point: Grid, success: usize| Evaluation {
            point,
            round: 0,
            per_seed: vec![SeedResult {
                trials: 20,
                success,
                outcomes: BTreeMap::new(),
            }],
        };
        let evaluated: Vec<Evaluation> = grid(FIRST_STEP)
            .into_iter()
            .map(|p| evaluation(p, (p[1] / 20) as usize))
            .collect();
        let best = evaluated.iter().max_by_key(|e| e.rank()).unwrap().clone();
        let figure = simplex_figure(&evaluated, &best, 2);
        let panel = &figure.panels[0];
        assert!(panel.no_axes, "a ternary plot draws its own axes");
        // The triangle, and nine gridlines of each weight each with its value.
        assert_eq!(panel.lines.len(), 1 + 27);
        let ticks = panel.notes.iter().filter(|n| !n.title).count();
        assert_eq!(ticks, 27);
        let names: Vec<&str> = panel
            .notes
            .iter()
            .filter(|n| n.title)
            .map(|n| n.text.as_str())
            .collect();
        assert!(
            names[0].starts_with('λ') && names[1].starts_with('ψ') && names[2].starts_with('φ')
        );
        assert_eq!(panel.dots.len(), 66);
        // The choice (ψ = 1, where this landscape is highest) and the paper's (0.1, 0.9, 0).
        let chosen = &panel.markers[0];
        assert_eq!(chosen.label, "chosen");
        assert_eq!(chosen.at, ternary([0.0, 1.0, 0.0]));
        assert!(
            panel.markers[1]
                .label
                .starts_with("the paper's weights (0.1, 0.9, 0)")
        );
        let paper = panel.markers[1].at;
        assert!((paper[0] - 0.9).abs() < 1e-12 && paper[1].abs() < 1e-12);
        // No paper's point for a tap count the paper did not reproduce.
        assert_eq!(
            simplex_figure(&evaluated, &best, 3).panels[0].markers.len(),
            1
        );
        // The corners: λ bottom left, ψ bottom right, φ on top.
        assert_eq!(ternary([1.0, 0.0, 0.0]), [0.0, 0.0]);
        assert_eq!(ternary([0.0, 1.0, 0.0]), [1.0, 0.0]);
        assert_eq!(ternary([0.0, 0.0, 1.0])[0], 0.5);
    }

    #[test]
    fn the_first_grid_covers_the_simplex_at_a_step_of_a_tenth() {
        let g = grid(FIRST_STEP);
        assert_eq!(g.len(), 66);
        assert!(g.iter().all(|p| p.iter().sum::<u32>() == DENOM));
        assert!(g.contains(&[DENOM, 0, 0]) && g.contains(&[0, 0, DENOM]));
    }

    #[test]
    fn the_cost_check_counts_every_point_a_search_can_evaluate() {
        // A refinement adds at most 19 points around each kept point, wherever it is.
        let mut step = FIRST_STEP;
        for _ in 0..MAX_ROUNDS {
            let reach = step;
            let coarse = grid(step);
            step /= 2;
            let most = coarse.iter().map(|&c| around(c, step, reach).len()).max();
            assert_eq!(most, Some(19));
        }
        assert_eq!(most_points(0, 3), 66);
        assert_eq!(most_points(2, 3), 66 + 57 + 57);
        // Never more than the finest grid: 41 x 42 / 2 at a step of 1/40.
        assert_eq!(most_points(2, 1000), 861);
    }

    #[test]
    fn a_refinement_stays_on_the_simplex_and_near_its_centre() {
        let centre = [48, 16, 16];
        let near = around(centre, 4, 8);
        assert!(near.contains(&centre));
        assert!(near.contains(&[44, 20, 16]) && near.contains(&[56, 8, 16]));
        assert!(!near.contains(&[60, 4, 16]), "12 away in λ");
        assert!(near.iter().all(|p| p.iter().sum::<u32>() == DENOM));
    }
}
