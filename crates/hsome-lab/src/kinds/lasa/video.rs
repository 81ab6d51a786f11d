//! A fold's video: HSOME's reproduction (left) beside another method's (right: the DMP if
//! the peers ran, otherwise the mean of the training demonstrations), the point seen from
//! above with the shape's demonstrations drawn grey, the held-out one green and the path so
//! far orange, in real time.

use super::plan::LasaPlan;
use super::report::Trajectories;
use super::runner;
use super::summary::LasaSummary;
use super::task;
use super::world::{self, LasaWorld};
use crate::plan::Plan;
use crate::video::overlay::{ink, pane_captions, path};
use crate::video::{Encoded, VideoOptions, at, blit, check_same, encode, stem};
use anyhow::{Context, Result, bail};
use sim_mujoco::planar::PlanarWorld;
use sim_mujoco::render::{Aim, Camera, Decorations, Renderer, Replay, State};
use std::path::Path;

/// The caption band's share of the frame's height: three lines.
const CAPTION: f64 = 0.15;

/// One method's reproduction of a fold, as states of the planar model.
pub(crate) struct Shown {
    pub title: String,
    pub states: Vec<State>,
    pub path: Vec<[f64; 2]>,
    /// Its outcome, in words: two lines.
    pub verdict: [String; 2],
}

/// Everything a fold's video or viewer shows.
pub(crate) struct FoldShown {
    pub shape: String,
    pub fold: usize,
    pub world: PlanarWorld,
    pub demos: Vec<Vec<[f64; 2]>>,
    pub shown: [Shown; 2],
}

/// States of the planar model along `path`, one a sample of `dt` s (for a method whose
/// reproduction is a path, not a simulation).
fn states_along(path: &[[f64; 2]], dt: f64, world: &PlanarWorld) -> Vec<State> {
    let trial = world.trial();
    let blank = State::of(trial.data());
    path.iter()
        .enumerate()
        .map(|(t, p)| {
            let mut s = blank.clone();
            s.time = t as f64 * dt;
            s.qpos[0] = p[0];
            s.qpos[1] = p[1];
            s
        })
        .collect()
}

/// Simulates HSOME's reproduction of fold `index` (in the run's order) again, checked
/// against `summary` when one is given, and takes the other method's from the run folder
/// (`folder`) or computes the mean.
pub(crate) fn simulate(
    plan: &Plan<LasaPlan>,
    world: &LasaWorld,
    folder: Option<&Path>,
    summary: Option<&LasaSummary>,
    index: usize,
) -> Result<FoldShown> {
    let folds = world::folds(world);
    let &(i, k) = folds
        .get(index)
        .with_context(|| format!("the scenario has {} folds, not {}", folds.len(), index + 1))?;
    let s = &plan.experiment;
    let shape = &world.shapes[i];
    let held_out = &shape.demos[k];
    let start = task::start(s, plan.seed, &shape.name, k, held_out);
    let hierarchy = runner::train(plan, shape, k)?;
    let planar = PlanarWorld::load(&plan.model, held_out.dt, s.observation)?;
    let mut states = Vec::new();
    let hsome = runner::reproduce_hsome_watched(
        plan,
        &planar,
        &hierarchy,
        start,
        task::samples(held_out),
        &mut |trial| states.push(State::of(trial.data())),
    )?;
    let tolerance = s.criteria.goal_tolerance;
    let scores = super::metrics::score(&hsome, &held_out.positions, task::GOAL, tolerance)?;
    if let Some(summary) = summary {
        let Some(measured) = summary.per_fold.get(index) else {
            bail!("summary.json has no per_fold entry {index}");
        };
        if measured.shape != shape.name || measured.fold != k {
            bail!(
                "summary.json's fold {index} is {} fold {}, the scenario's {} fold {k}",
                measured.shape,
                measured.fold,
                shape.name
            );
        }
        if let Some(before) = measured.scores.get("hsome") {
            check_same(&format!("{} fold {k} (HSOME)", shape.name), before, &scores)?;
        }
    }
    let (other, other_path) = match folder.map(|f| other_method(f, &shape.name, k)) {
        Some(Ok(Some(found))) => found,
        Some(Err(e)) => return Err(e),
        _ => (
            "mean".to_owned(),
            runner::mean(&world::training(shape, k), task::samples(held_out)),
        ),
    };
    let other_scores =
        super::metrics::score(&other_path, &held_out.positions, task::GOAL, tolerance)?;
    let verdict = |s: &super::metrics::Scores| {
        [
            format!("DTW {:.0}, SEA {:.0}", s.dtw, s.sea),
            format!(
                "{:.2} from the goal: {}",
                s.goal_error,
                if s.reached { "reached" } else { "not reached" }
            ),
        ]
    };
    let shown = [
        Shown {
            title: "HSOME".into(),
            verdict: verdict(&scores),
            states,
            path: hsome,
        },
        Shown {
            title: other.to_uppercase(),
            verdict: verdict(&other_scores),
            states: states_along(&other_path, held_out.dt, &planar),
            path: other_path,
        },
    ];
    Ok(FoldShown {
        shape: shape.name.clone(),
        fold: k,
        demos: shape.demos.iter().map(|d| d.positions.clone()).collect(),
        world: planar,
        shown,
    })
}

/// The DMP's reproduction of the fold from `trajectories.csv`, if the peers ran.
fn other_method(
    folder: &Path,
    shape: &str,
    fold: usize,
) -> Result<Option<(String, Vec<[f64; 2]>)>> {
    let trajectories = Trajectories::read(&folder.join("trajectories.csv"))?;
    Ok(trajectories
        .path("dmp", shape, fold)
        .map(|path| ("dmp".to_owned(), path.to_vec())))
}

/// Renders fold `index`; writes `<out>/trial-NN.{gif,mp4}`.
pub(crate) fn render(
    plan: &Plan<LasaPlan>,
    world: &LasaWorld,
    folder: &Path,
    summary: &LasaSummary,
    index: usize,
    options: &VideoOptions,
    out: &Path,
) -> Result<Encoded> {
    let fold = simulate(plan, world, Some(folder), Some(summary), index)?;
    let (w, h) = options.size;
    let pw = w / 2;
    let model = fold.world.model();
    let mut renderer = Renderer::new(model, pw, h, Decorations::default())?;
    let fovy = renderer.fovy();
    let mut replay = Replay::new(model);
    // Frame the shape: its demonstrations' bounding box, the goal and the starts.
    let all = fold
        .demos
        .iter()
        .flatten()
        .chain(fold.shown.iter().flat_map(|s| &s.path));
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in all {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let band = ((f64::from(h) * CAPTION) as u32).max(20);
    // Everything in view below the caption band, with a margin: the distance at which the
    // taller of the box's height and its width (over the pane's aspect) fills the picture.
    let below = f64::from(h - band);
    let margin = 1.15;
    let half_height = 0.5 * margin * (hi[1] - lo[1]).max(1.0) * f64::from(h) / below;
    let half_width = 0.5 * margin * (hi[0] - lo[0]).max(1.0) * f64::from(h) / f64::from(pw);
    let tan = (0.5 * fovy.to_radians()).tan();
    let distance = half_height.max(half_width) / tan;
    // The caption covers the top: shift the view up so the box sits in what is left.
    let shift = f64::from(band) / f64::from(h) * distance * tan;
    let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]) + shift, 0.0];
    let camera = Camera {
        aim: Aim::Point(centre),
        distance,
        azimuth: 90.0,
        elevation: -90.0,
    };
    renderer.set_camera(camera);
    let end = fold
        .shown
        .iter()
        .filter_map(|s| s.states.last().map(|x| x.time))
        .fold(0.0, f64::max);
    let frames = ((end * f64::from(options.fps)).round() as usize).max(1) + options.fps as usize;
    let mut video = encode::VideoWriter::create(&stem(out, index), w, h, options.fps)?;
    let mut frame = vec![0u8; (w * h * 3) as usize];
    let font = f64::from(band) / 3.8;
    let project = |points: &[[f64; 2]]| -> Vec<(f64, f64)> {
        points
            .iter()
            .filter_map(|p| camera.project(fovy, (pw, h), [p[0], p[1], -1.3]))
            .collect()
    };
    let demos: Vec<Vec<(f64, f64)>> = fold.demos.iter().map(|d| project(d)).collect();
    for f in 0..frames {
        let time = f as f64 / f64::from(options.fps);
        let mut lines = Vec::new();
        for (p, shown) in fold.shown.iter().enumerate() {
            let times: Vec<f64> = shown.states.iter().map(|s| s.time).collect();
            let i = at(&times, time);
            let data = replay.show(&shown.states[i])?;
            blit(
                &mut frame,
                w as usize,
                renderer.render(data)?,
                pw as usize,
                p * pw as usize,
            );
            let x0 = p as u32 * pw;
            for (j, d) in demos.iter().enumerate() {
                let colour = if j == fold.fold {
                    ink::DEMONSTRATION
                } else {
                    ink::GREY
                };
                path(&mut frame, (w, h), (x0, pw), d, colour);
            }
            path(
                &mut frame,
                (w, h),
                (x0, pw),
                &project(&shown.path[..=i.min(shown.path.len() - 1)]),
                ink::REPRODUCTION,
            );
            let done = i + 1 >= shown.states.len();
            let [first, second] = if done {
                shown.verdict.clone()
            } else {
                [
                    "reproducing from the".to_owned(),
                    "held-out start".to_owned(),
                ]
            };
            lines.push([
                format!(
                    "{}: {} fold {}, {time:4.2} s",
                    shown.title, fold.shape, fold.fold
                ),
                first,
                second,
            ]);
        }
        pane_captions(&mut frame, (w, h), band, pw, font, &lines)?;
        video.push(&frame)?;
    }
    video.finish()
}
