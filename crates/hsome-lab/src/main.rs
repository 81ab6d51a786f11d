//! `hsome`: run the paper's experiments, train HSOME on recorded demonstrations, replay a
//! trained hierarchy, and measure speed.

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use hsome_lab::experiment::{self, RunOptions, progress::Progress};
use hsome_lab::plan::Override;
use hsome_lab::{bench, compare, own_data, replay, sweep, tune};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "hsome",
    version,
    about = "HSOME on MuJoCo: learning robot control by demonstration"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one of the paper's experiments from a scenario file (double-tap, single-tap, swim).
    Experiment(ExperimentArgs),
    /// Run a finished run folder's own scenario again and check that its summary.json is
    /// reproduced byte for byte.
    Rerun(RerunArgs),
    /// Run a scenario for several selection weights, values of any keys and seeds; tabulate
    /// what each gave.
    Sweep(SweepArgs),
    /// Search a tapping scenario's selection weights for the best worst-seed success, and
    /// judge the choice on seeds that did not make it.
    Tune(TuneArgs),
    /// Train a hierarchy on demonstrations (CSV: demo, step, obs.*, act.*, reward).
    Train {
        /// Hierarchy configuration (TOML), e.g. configs/abstract.toml.
        #[arg(long)]
        config: PathBuf,
        /// A demonstration CSV file, or a folder of them (loaded as one training set).
        #[arg(long)]
        demos: PathBuf,
        /// Where to write the trained hierarchy (JSON).
        #[arg(long)]
        out: PathBuf,
        /// Train even if the bottom map's training is estimated at more than a day on one
        /// core (steps x nodes x sample values above 1e14).
        #[arg(long)]
        force: bool,
    },
    /// Replay a trained hierarchy: one reproduction step per row of `obs.<name>` columns.
    Recall {
        /// A hierarchy written by `hsome train` (JSON).
        #[arg(long)]
        model: PathBuf,
        /// CSV with one `obs.<name>` column per observation channel of the model.
        #[arg(long)]
        observations: PathBuf,
        /// Selection weights λ,ψ,φ (input match, historical match, discounted reward).
        #[arg(long, default_value = "0.1,0.9,0")]
        weights: String,
        /// Which reading of the historical match: span (the paper's, default), window or
        /// capacity (docs/algorithm.md §6).
        #[arg(long, value_name = "READING", default_value = "span")]
        historical_match: hsome_core::HistoricalMatch,
        /// Where to write the chosen nodes, commands and IM, HM, DR, AP (CSV).
        #[arg(long)]
        out: PathBuf,
    },
    /// Redraw a run folder's figures from its own files (traces, summary.json, som.json).
    Plot {
        /// A run folder written by `hsome experiment`.
        folder: PathBuf,
        /// Where to write the figures (default: the run folder itself).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into another run's folder, replacing its figures.
        #[arg(long)]
        force: bool,
    },
    /// Two run folders side by side: which inputs differ, their outcomes and measures.
    Compare {
        /// The first run folder.
        a: PathBuf,
        /// The second run folder.
        b: PathBuf,
    },
    /// Measure speed.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Render trials of a finished run as videos (GIF and MP4) into <RUN>/videos/,
    /// simulating each trial again and checking it against the run's summary.json.
    Video(VideoArgs),
    /// Show one trial in MuJoCo's interactive viewer, with HSOME's IM, HM, DR and winner of
    /// every step: from a run folder (simulated again and checked against its summary.json)
    /// or from a scenario. Needs a display, and an hsome built with `--features viewer`.
    View(ViewArgs),
}

#[derive(Debug, Args)]
struct ViewArgs {
    /// A run folder written by `hsome experiment`, a scenario name from scenarios/, or a
    /// path to a scenario TOML file.
    target: String,
    /// The trial to show (default 0).
    #[arg(long, default_value_t = 0)]
    trial: usize,
    /// Simulated seconds per second, 1/16 to 64 (+ and - change it in the window).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Draw shadows (several times slower on software OpenGL).
    #[arg(long)]
    shadows: bool,
    /// Close the window after this many seconds (for unattended checks).
    #[arg(long, value_name = "SECONDS")]
    quit_after: Option<f64>,
}

#[derive(Debug, Args)]
struct VideoArgs {
    /// A run folder written by `hsome experiment`.
    run: PathBuf,
    /// The trial to render (default 0).
    #[arg(long, conflicts_with = "all")]
    trial: Option<usize>,
    /// Render every trial.
    #[arg(long)]
    all: bool,
    /// Frames per second, 1 to 120.
    #[arg(long, default_value_t = 30)]
    fps: u32,
    /// Frame size WIDTHxHEIGHT, each even, 64 to 1920 (two panes side by side).
    #[arg(long, default_value = "640x480")]
    size: String,
}

#[derive(Debug, Args)]
struct ExperimentArgs {
    /// A scenario name from scenarios/ (double-tap, single-tap, double-tap-push, swim) or a
    /// path to a scenario TOML file.
    #[arg(required_unless_present = "scenario_path")]
    scenario: Option<String>,
    /// A scenario file (instead of the positional name).
    #[arg(long = "scenario", value_name = "PATH", conflicts_with = "scenario")]
    scenario_path: Option<PathBuf>,
    /// Number of trials (same as --set trials=N; a swim runs its first N starts).
    #[arg(long)]
    trials: Option<usize>,
    /// Seed of the run (same as --set seed=S).
    #[arg(long)]
    seed: Option<u64>,
    /// Run even if the run's estimated memory, physics time or training work exceed this
    /// machine (same as --set allow_large_run=true).
    #[arg(long)]
    force: bool,
    /// Exit with 0 even when the scenario's [criteria] are not met (default: exit code 3).
    #[arg(long)]
    no_criteria_exit: bool,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, Args)]
struct RerunArgs {
    /// A finished run folder (it holds scenario.toml and summary.json).
    folder: PathBuf,
    /// The new run's folder (must not exist); default a new timestamped folder under runs/.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads for the trials (default: one per core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

/// What every command that runs scenarios takes.
#[derive(Debug, Args)]
struct RunArgs {
    /// The output folder (must not exist); default a new timestamped folder under runs/.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads for the trials (default: one per core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Override any scenario key, e.g. --set demonstrator.taps=3 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Remove a key the scenario (or, as hierarchy.KEY, its hierarchy configuration) sets,
    /// so its default applies, e.g. --unset hierarchy.height (repeatable; after the sets).
    #[arg(long = "unset", value_name = "KEY")]
    unset: Vec<String>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

impl RunArgs {
    fn overrides(&self, extra: &[String]) -> Result<Vec<Override>> {
        check_threads(self.threads)?;
        self.set
            .iter()
            .chain(extra)
            .map(|s| Override::parse(s))
            .chain(self.unset.iter().map(|k| Override::unset(k)))
            .map(|o| o.map_err(anyhow::Error::msg))
            .collect()
    }
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// A scenario name from scenarios/ or a path to a scenario TOML file.
    #[arg(required = true)]
    scenario: Option<String>,
    /// Selection weights λ,ψ,φ to try (repeatable), e.g. --weights 0.45,0.25,0.3; default
    /// the scenario's.
    #[arg(long = "weights", value_name = "λ,ψ,φ")]
    weights: Vec<String>,
    /// Any scenario key (or hierarchy.<key>) and the values to try (repeatable; every
    /// combination is run), e.g. --grid hierarchy.bottom.rows=8,12,16.
    #[arg(long = "grid", value_name = "KEY=V1,V2,...")]
    grid: Vec<String>,
    /// Seeds to run each weight triple with (comma-separated; default: the scenario's).
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// Run only shard K of N of the points (default: all, or the Slurm job array task's
    /// share when SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are set).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Run even if the points together would exceed this machine's memory or a day of
    /// physics or training (same as --set allow_large_run=true for every point).
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Join the folders of every shard of one sweep into the folder one process would write.
    Merge {
        /// The shard folders (each has a shard.json).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged sweep folder (must not exist).
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct TuneArgs {
    #[command(subcommand)]
    command: Option<TuneCommand>,
    /// A tapping scenario name from scenarios/ or a path to a scenario TOML file.
    #[arg(required = true)]
    scenario: Option<String>,
    /// Seeds whose worst success count chooses the weights (comma-separated).
    #[arg(long, value_delimiter = ',', required = true)]
    seeds: Vec<u64>,
    /// Seeds the choice is judged on, never used to choose (comma-separated).
    #[arg(long, value_delimiter = ',')]
    judge_seeds: Vec<u64>,
    /// Refinements of the 0.1 grid, each halving the step (0 to 3).
    #[arg(long, default_value_t = 2)]
    rounds: usize,
    /// How many of the best points each refinement searches around.
    #[arg(long, default_value_t = 3)]
    keep: usize,
    /// Evaluate only shard K of N of the first grid, for `hsome tune merge` to finish
    /// (default: the whole search, or the Slurm job array task's share when
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are set).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Run even if the seeds and points together would exceed this machine's memory or a
    /// day of physics or training (same as --set allow_large_run=true).
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, Subcommand)]
enum TuneCommand {
    /// Join every shard of one tune, finish its refinements and judgement.
    Merge {
        /// The shard folders (each has a shard.json).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The tune folder (must not exist).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Bottom-SOM training on random data: the work of MiniSom's `train_random`.
    Som(SomArgs),
    /// How training and recall time grow with map size, sample dimension, demonstrations,
    /// D and height: a table with fitted growth (see docs/performance.md).
    Scale {
        /// SOM training steps per point (100 to 200000).
        #[arg(long, default_value_t = 20_000)]
        steps: usize,
        /// Reproduction steps timed per hierarchy (10 to 100000).
        #[arg(long, default_value_t = 20_000)]
        recall_steps: usize,
        /// Runs per point (1 to 20): the table gives the median, the figure the range.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Also draw the figures to PLOT.svg and PLOT.png.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Each world's simulation speed (steps per second, real-time factor), single-threaded.
    Sim {
        /// Simulated seconds per world.
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
    },
}

#[derive(Debug, Args)]
struct SomArgs {
    /// Lattice size ROWSxCOLS.
    #[arg(long, default_value = "12x12")]
    map: String,
    /// Training steps (one random sample each).
    #[arg(long, default_value_t = 100_000)]
    steps: usize,
    /// Sample dimension.
    #[arg(long, default_value_t = 30)]
    dim: usize,
    /// Number of random samples to draw from.
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// gaussian, bubble (MiniSom-style, asymptotic decay) or moore (the paper's schedule).
    #[arg(long, default_value = "gaussian")]
    neighbourhood: String,
    /// Initial neighbourhood width (gaussian, bubble).
    #[arg(long, default_value_t = 3.0)]
    sigma: f64,
    /// Initial learning rate.
    #[arg(long, default_value_t = 0.5)]
    lr: f64,
    /// Seed of the data, the initial weights and the sample draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// f64 (the hierarchy's) or f32 weights.
    #[arg(long, default_value = "f64", value_parser = ["f64", "f32"])]
    precision: String,
}

/// The run finished and wrote its folder, but the scenario's `[criteria]` were not met.
const CRITERIA_NOT_MET: u8 = 3;
/// `hsome rerun` finished, but its `summary.json` differs from the original's.
const NOT_REPRODUCED: u8 = 4;

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("hsome: error: {}", hsome_lab::error_text(&err));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let done = match cli.command {
        Command::Experiment(args) => return experiment(args),
        Command::Rerun(args) => return rerun(args),
        Command::Sweep(args) => sweep(args),
        Command::Tune(args) => tune(args),
        Command::Train {
            config,
            demos,
            out,
            force,
        } => {
            let hierarchy = own_data::train(&config, &demos, &out, force)?;
            println!(
                "trained a hierarchy of height {} (occupied nodes per level: {:?}); wrote {}",
                hierarchy.height(),
                hierarchy.occupied_counts(),
                out.display()
            );
            Ok(())
        }
        Command::Recall {
            model,
            observations,
            weights,
            historical_match,
            out,
        } => {
            let weights = own_data::parse_weights(&weights)?;
            let config = hsome_core::RecallConfig {
                historical_match,
                ..hsome_core::RecallConfig::new(weights)
            };
            let recalled = own_data::recall(&model, &observations, config, &out)?;
            for warning in &recalled.warnings {
                eprintln!("hsome: warning: {warning}");
            }
            println!("replayed {} steps; wrote {}", recalled.steps, out.display());
            Ok(())
        }
        Command::Plot { folder, out, force } => {
            for file in replay::plot(&folder, out.as_deref(), force)? {
                println!("wrote {}", file.display());
            }
            Ok(())
        }
        Command::Compare { a, b } => {
            print!("{}", compare::compare(&a, &b)?);
            Ok(())
        }
        Command::Video(args) => video(&args),
        Command::View(args) => view(&args),
        Command::Bench(BenchCommand::Som(args)) => {
            let (rows, cols) = bench::parse_map(&args.map)?;
            let run = bench::SomBench {
                rows,
                cols,
                steps: args.steps,
                dim: args.dim,
                samples: args.samples,
                neighbourhood: args.neighbourhood,
                sigma: args.sigma,
                learning_rate: args.lr,
                seed: args.seed,
                single_precision: args.precision == "f32",
            };
            let speed = run.run()?;
            println!(
                "{:.0} steps/s ({:.3} µs/step; {} steps of a {rows}x{cols} map, dim {}, in {:.3} s)",
                speed.steps_per_second,
                1e6 / speed.steps_per_second,
                run.steps,
                run.dim,
                speed.seconds
            );
            println!("kernels: {}", bench::kernels());
            Ok(())
        }
        Command::Bench(BenchCommand::Scale {
            steps,
            recall_steps,
            repeats,
            plot,
        }) => {
            let scale = bench::scale::Scale {
                steps,
                recall_steps,
                repeats,
            };
            let points = scale.run()?;
            print!("{}", bench::scale::table(&points));
            if let Some(stem) = plot {
                bench::scale::plot(&points, &stem)?;
                println!("figures: {}.svg, {}.png", stem.display(), stem.display());
            }
            Ok(())
        }
        Command::Bench(BenchCommand::Sim { seconds }) => {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
                anyhow::bail!(
                    "--seconds {seconds}: expected simulated seconds above 0 and at most 3600"
                );
            }
            for s in bench::sim(seconds)? {
                println!(
                    "{}: {:.0} physics steps/s (timestep {} s), {:.1}x real time",
                    s.world, s.steps_per_second, s.timestep, s.realtime_factor
                );
            }
            Ok(())
        }
    };
    done.map(|()| ExitCode::SUCCESS)
}

fn experiment(args: ExperimentArgs) -> Result<ExitCode> {
    let scenario = match (args.scenario, args.scenario_path) {
        (_, Some(path)) => path.display().to_string(),
        (Some(name), None) => name,
        (None, None) => anyhow::bail!("name a scenario, e.g. `hsome experiment double-tap`"),
    };
    let mut sets = Vec::new();
    if let Some(n) = args.trials {
        sets.push(format!("trials={n}"));
    }
    if let Some(seed) = args.seed {
        sets.push(format!("seed={seed}"));
    }
    sets.extend(forced(args.force));
    let options = RunOptions {
        scenario,
        overrides: args.run.overrides(&sets)?,
        out: args.run.out,
        runs: PathBuf::from("runs"),
        threads: args.run.threads,
        progress: Progress::new(args.run.quiet),
    };
    let finished = experiment::run(&options)?;
    println!("{}", finished.table);
    println!("run folder: {}", finished.folder.display());
    if finished.criteria_met || args.no_criteria_exit {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "hsome: the scenario's [criteria] were not met (exit code {CRITERIA_NOT_MET}; \
             --no-criteria-exit exits with 0)"
        );
        Ok(ExitCode::from(CRITERIA_NOT_MET))
    }
}

fn rerun(args: RerunArgs) -> Result<ExitCode> {
    check_threads(args.threads)?;
    let options = RunOptions {
        scenario: String::new(),
        overrides: Vec::new(),
        out: args.out,
        runs: PathBuf::from("runs"),
        threads: args.threads,
        progress: Progress::new(args.quiet),
    };
    let rerun = experiment::rerun(&args.folder, &options)?;
    println!("{}", rerun.finished.table);
    println!("run folder: {}", rerun.finished.folder.display());
    match rerun.difference {
        None => {
            println!(
                "reproduced: summary.json is identical to {}'s",
                args.folder.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Some((line, original, again)) => {
            eprintln!(
                "hsome: not reproduced: summary.json differs from {}'s at line {line}:\n  \
                 original: {original}\n  rerun:    {again}",
                args.folder.display()
            );
            Ok(ExitCode::from(NOT_REPRODUCED))
        }
    }
}

#[cfg(feature = "video")]
fn video(args: &VideoArgs) -> Result<()> {
    use hsome_lab::video;
    let options = video::VideoOptions {
        trials: if args.all {
            video::Trials::All
        } else {
            video::Trials::One(args.trial.unwrap_or(0))
        },
        fps: video::check_fps(args.fps)?,
        size: video::parse_size(&args.size)?,
    };
    for r in replay::render_run(&args.run, &options)? {
        println!(
            "trial {}: {} and {} ({} frames, {:.1} s; GIF {:.1} MB, MP4 {:.1} MB; took {:.1} s)",
            r.trial,
            r.video.gif.display(),
            r.video.mp4.display(),
            r.video.frames,
            r.video.seconds(),
            r.video.gif_bytes as f64 / 1e6,
            r.video.mp4_bytes as f64 / 1e6,
            r.seconds
        );
    }
    Ok(())
}

#[cfg(not(feature = "video"))]
fn video(_: &VideoArgs) -> Result<()> {
    anyhow::bail!("this hsome was built without the `video` feature (cargo build --features video)")
}

#[cfg(feature = "viewer")]
fn view(args: &ViewArgs) -> Result<()> {
    use hsome_lab::view;
    if let Some(q) = args.quit_after
        && !(q.is_finite() && q > 0.0)
    {
        anyhow::bail!("--quit-after {q}: expected seconds above 0");
    }
    let options = view::ViewOptions {
        trial: args.trial,
        speed: view::check_speed(args.speed)?,
        shadows: args.shadows,
        quit_after: args.quit_after,
    };
    let shown = replay::view(&args.target, &options)?;
    println!(
        "{}: {} frames in {:.1} s ({:.1} frames/s), up to {:.2} s of {:.2} s",
        shown.title,
        shown.frames,
        shown.seconds,
        shown.frames as f64 / shown.seconds.max(1e-9),
        shown.reached,
        shown.end
    );
    Ok(())
}

#[cfg(not(feature = "viewer"))]
fn view(_: &ViewArgs) -> Result<()> {
    anyhow::bail!(
        "this hsome was built without the `viewer` feature, which `hsome view` needs (MuJoCo's \
         interactive viewer: a window, so it is off by default). Build it with \
         `cargo build --release -p hsome-lab --features viewer` (then run target/release/hsome \
         view ...), or run `cargo xtask hsome view ...`, which enables it; it needs a display \
         at run time (or `xvfb-run`), and nothing beyond Rust at build time (docs/videos.md, \
         \"Viewer\")"
    )
}

fn tune(args: TuneArgs) -> Result<()> {
    if let Some(TuneCommand::Merge {
        shards,
        out,
        threads,
        quiet,
    }) = args.command
    {
        check_threads(threads)?;
        let tuned = tune::merge(&shards, &out, threads, Progress::new(quiet))?;
        println!("{}", tuned.table);
        println!("tune folder: {}", tuned.folder.display());
        return Ok(());
    }
    let shard = shard(args.shard.as_deref())?;
    let options = tune::TuneOptions {
        scenario: args
            .scenario
            .ok_or_else(|| anyhow::anyhow!("name a scenario, e.g. `hsome tune single-tap`"))?,
        seeds: args.seeds,
        judge_seeds: args.judge_seeds,
        rounds: args.rounds,
        keep: args.keep,
        overrides: args.run.overrides(&forced(args.force))?,
        out: args.run.out,
        runs: PathBuf::from("runs"),
        threads: args.run.threads,
        progress: Progress::new(args.run.quiet),
        shard,
    };
    let tuned = tune::run(&options)?;
    println!("{}", tuned.table);
    println!("tune folder: {}", tuned.folder.display());
    Ok(())
}

/// What `--force` sets.
fn forced(force: bool) -> Vec<String> {
    if force {
        vec!["allow_large_run=true".to_owned()]
    } else {
        Vec::new()
    }
}

/// `--threads`: at least 1 and at most 8 per core (more only adds scheduling).
fn check_threads(threads: Option<usize>) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    match threads {
        Some(0) => anyhow::bail!("--threads 0: at least one thread is needed"),
        Some(n) if n > 8 * cores => anyhow::bail!(
            "--threads {n}: at most {} on this machine's {cores} cores (8 per core)",
            8 * cores
        ),
        _ => Ok(()),
    }
}

/// `--shard K/N`, or else the Slurm job array task's share, or else none.
fn shard(arg: Option<&str>) -> Result<Option<hsome_lab::shard::Shard>> {
    match arg {
        Some(text) => hsome_lab::shard::Shard::parse(text).map(Some),
        None => hsome_lab::shard::Shard::from_slurm(|name| std::env::var(name).ok()),
    }
}

fn sweep(args: SweepArgs) -> Result<()> {
    if let Some(SweepCommand::Merge { shards, out }) = args.command {
        let merged = sweep::merge(&shards, &out)?;
        println!("{}", merged.table);
        println!("sweep folder: {}", merged.folder.display());
        return Ok(());
    }
    let shard = shard(args.shard.as_deref())?;
    let options = sweep::SweepOptions {
        scenario: args
            .scenario
            .ok_or_else(|| anyhow::anyhow!("name a scenario, e.g. `hsome sweep single-tap`"))?,
        weights: args
            .weights
            .iter()
            .map(|w| own_data::parse_weights(w))
            .collect::<Result<_>>()?,
        grid: args
            .grid
            .iter()
            .map(|g| sweep::GridAxis::parse(g))
            .collect::<Result<_>>()?,
        seeds: args.seeds,
        overrides: args.run.overrides(&forced(args.force))?,
        out: args.run.out,
        runs: PathBuf::from("runs"),
        threads: args.run.threads,
        progress: Progress::new(args.run.quiet),
        shard,
    };
    let swept = sweep::run(&options)?;
    println!("{}", swept.table);
    println!("sweep folder: {}", swept.folder.display());
    Ok(())
}
