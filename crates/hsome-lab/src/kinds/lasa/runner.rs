//! Runs HSOME and the mean on the LASA benchmark: for every fold (a shape, one held-out
//! demonstration) teaches HSOME the other demonstrations and reproduces the held-out one in
//! the planar world from its start, beside the plain mean of the training demonstrations.
//! The peers run after, on the same folds (`peers.rs`). Every reproduction is scored by
//! `metrics.rs`.

use anyhow::{Context, Result};
use hsome_core::{Hierarchy, MapDiagnostics, Recall, TrainingSet};
use rayon::prelude::*;
use sim_mujoco::World;
use sim_mujoco::planar::{ACTION_CHANNELS, PlanarTrial, PlanarWorld};
use std::time::Instant;

use super::data::{Recorded, Shape};
use super::metrics::{Scores, score};
use super::plan::LasaPlan;
use super::task;
use super::world::{LasaWorld, folds, training};
use crate::plan::Plan;
use crate::runner::progress::Progress;
use crate::runner::timing::{Phase, Timing};

/// One method's reproduction of one fold.
#[derive(Debug, Clone)]
pub(crate) struct Reproduced {
    pub method: String,
    /// A position per sample of the held-out demonstration.
    pub path: Vec<[f64; 2]>,
    pub scores: Scores,
    /// Wall time to fit and to reproduce, s.
    pub fit_s: f64,
    pub reproduce_s: f64,
}

/// One fold: shape `shape`, demonstration `fold` held out.
#[derive(Debug, Clone)]
pub(crate) struct Fold {
    pub shape: String,
    pub fold: usize,
    pub start: [f64; 2],
    pub methods: Vec<Reproduced>,
    /// HSOME's bottom map on its training samples.
    pub diagnostics: Option<MapDiagnostics>,
}

/// What a run produced.
pub(crate) struct LasaRun {
    /// The dataset's shapes as read.
    pub shapes: Vec<Shape>,
    pub folds: Vec<Fold>,
    pub seconds: Seconds,
}

/// Wall time of the run's phases, s.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub(crate) struct Seconds {
    /// Reading the dataset and loading the model.
    pub load: f64,
    /// HSOME and the mean on every fold, side by side.
    pub folds: f64,
    /// The peers' script, start to end.
    pub peers: f64,
}

/// Teaches, reproduces and scores every fold.
pub(crate) fn run(
    plan: &Plan<LasaPlan>,
    world: &LasaWorld,
    load_seconds: f64,
    progress: &Progress,
) -> Result<LasaRun> {
    let mut timing = Timing::default();
    let jobs = folds(world);
    let folds: Vec<Fold> =
        timing.phase(Phase::Reproduce, progress, ("folds", jobs.len()), |bar| {
            jobs.par_iter()
                .map(|&(i, k)| {
                    let shape = &world.shapes[i];
                    let fold = run_fold(plan, shape, k)
                        .with_context(|| format!("{} fold {k}", shape.name));
                    bar.inc(1);
                    fold
                })
                .collect::<Result<Vec<_>>>()
        })?;
    Ok(LasaRun {
        shapes: world.shapes.clone(),
        folds,
        seconds: Seconds {
            load: load_seconds,
            folds: timing.reproduce,
            peers: 0.0,
        },
    })
}

fn run_fold(plan: &Plan<LasaPlan>, shape: &Shape, k: usize) -> Result<Fold> {
    let s = &plan.experiment;
    let held_out = &shape.demos[k];
    let start = task::start(s, plan.seed, &shape.name, k, held_out);
    let tolerance = s.criteria.goal_tolerance;
    let fit = Instant::now();
    let (hierarchy, taught) = train_on(plan, shape, k)?;
    let fit_s = fit.elapsed().as_secs_f64();
    let diagnostics = Some(hierarchy.bottom_diagnostics(taught.demonstrations())?);
    let planar = PlanarWorld::load(&plan.model, held_out.dt, s.observation)?;
    let reproduce = Instant::now();
    let path = reproduce_hsome(plan, &planar, &hierarchy, start, task::samples(held_out))?;
    let reproduce_s = reproduce.elapsed().as_secs_f64();
    let hsome = Reproduced {
        method: "hsome".to_owned(),
        scores: score(&path, &held_out.positions, task::GOAL, tolerance)?,
        path,
        fit_s,
        reproduce_s,
    };
    let fit = Instant::now();
    let path = mean(&training(shape, k), task::samples(held_out));
    let fit_s = fit.elapsed().as_secs_f64();
    let mean = Reproduced {
        method: "mean".to_owned(),
        scores: score(&path, &held_out.positions, task::GOAL, tolerance)?,
        path,
        fit_s,
        reproduce_s: 0.0,
    };
    Ok(Fold {
        shape: shape.name.clone(),
        fold: k,
        start,
        methods: vec![hsome, mean],
        diagnostics,
    })
}

/// HSOME's hierarchy for fold `k` of `shape` (the videos and the viewer teach it again).
#[cfg(feature = "video")]
pub(crate) fn train(plan: &Plan<LasaPlan>, shape: &Shape, k: usize) -> Result<Hierarchy> {
    Ok(train_on(plan, shape, k)?.0)
}

/// [`train`], with the training set it was taught.
fn train_on(plan: &Plan<LasaPlan>, shape: &Shape, k: usize) -> Result<(Hierarchy, TrainingSet)> {
    let s = &plan.experiment;
    let demos = training(shape, k)
        .into_iter()
        .map(|d| task::teach(d, s))
        .collect::<Result<Vec<_>>>()?;
    let set = crate::runner::training_set(task::observation(s), &ACTION_CHANNELS, demos)?;
    let hierarchy = Hierarchy::train(&plan.hierarchy, &set)?;
    Ok((hierarchy, set))
}

/// HSOME drives the point from `start` for `samples` samples: it decides every
/// `decide_every` samples from what the point observes, and the servos hold its command in
/// between. Returns the position at every sample, the start first.
pub(crate) fn reproduce_hsome(
    plan: &Plan<LasaPlan>,
    world: &PlanarWorld,
    hierarchy: &Hierarchy,
    start: [f64; 2],
    samples: usize,
) -> Result<Vec<[f64; 2]>> {
    reproduce_hsome_watched(plan, world, hierarchy, start, samples, &mut |_| {})
}

/// [`reproduce_hsome`], calling `watch` at the start and after every sample.
pub(crate) fn reproduce_hsome_watched(
    plan: &Plan<LasaPlan>,
    world: &PlanarWorld,
    hierarchy: &Hierarchy,
    start: [f64; 2],
    samples: usize,
    watch: &mut dyn FnMut(&PlanarTrial<'_>),
) -> Result<Vec<[f64; 2]>> {
    let s = &plan.experiment;
    let mut trial = world.trial();
    trial.place(start)?;
    let mut recall = Recall::new(hierarchy, s.recall)?;
    let mut path = Vec::with_capacity(samples);
    path.push(trial.position());
    watch(&trial);
    for t in 0..samples.saturating_sub(1) {
        if t % s.decide_every == 0 {
            let step = recall.step(&trial.observe())?;
            let command = step.command.to_vec();
            trial.command(&command)?;
        }
        trial.advance()?;
        path.push(trial.position());
        watch(&trial);
    }
    Ok(path)
}

/// The plain mean of `demos` at each instant of `samples` samples (each demonstration
/// resampled to that many by linear interpolation over its own duration): the floor any
/// method should beat from the demonstrated starts.
pub(crate) fn mean(demos: &[&Recorded], samples: usize) -> Vec<[f64; 2]> {
    let resampled: Vec<Vec<[f64; 2]>> = demos
        .iter()
        .map(|d| resample(&d.positions, samples))
        .collect();
    (0..samples)
        .map(|t| {
            let n = resampled.len().max(1) as f64;
            let sum = resampled
                .iter()
                .fold([0.0, 0.0], |acc, r| [acc[0] + r[t][0], acc[1] + r[t][1]]);
            [sum[0] / n, sum[1] / n]
        })
        .collect()
}

/// `path` at `n` evenly spaced instants from its first sample to its last.
pub(crate) fn resample(path: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    if path.len() == n {
        return path.to_vec();
    }
    let last = path.len().saturating_sub(1);
    (0..n)
        .map(|i| {
            let u = if n > 1 {
                i as f64 * last as f64 / (n - 1) as f64
            } else {
                0.0
            };
            let j = (u.floor() as usize).min(last.saturating_sub(1));
            let f = u - j as f64;
            let (a, b) = (path[j], path[(j + 1).min(last)]);
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
        })
        .collect()
}
