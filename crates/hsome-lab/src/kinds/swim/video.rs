//! A swim trial's video: HSOME (left) and the CPG baseline (right) from the same start, each
//! seen from straight above by a camera that follows its head, with the head's path drawn
//! and the eyes' rangefinder rays visible, played faster than real time. Each pane's
//! caption counts the coverage and the wall contacts so far, and a minimap in its corner
//! shows the whole pool with the path so far, since the following camera shows only a part.

use super::metrics::{Area, SwimMeasures, coverage, episodes, measure};
use super::plan::SwimPlan;
use super::runner::{cpg_swim_watched, hsome_swim_watched, starts};
use super::summary::SwimSummary;
use super::trace::SwimRow;
use crate::plan::Plan;
use crate::video::overlay::{ink, pane_captions, path};
use crate::video::{Encoded, VideoOptions, at, blit, check_same, encode, stem};
use anyhow::{Context, Result};
use hsome_core::Hierarchy;
use sim_mujoco::render::{Aim, Camera, Decorations, Renderer, Replay, State};
use sim_mujoco::salamander::SalamanderWorld;
use std::path::Path;

/// A swim video plays this many times faster than the swim.
pub(crate) const SPEED: f64 = 6.0;
/// The camera's height above the head, m.
const HEIGHT: f64 = 3.5;
/// The camera follows the head's mean position over this long, s (the head sways).
const FOLLOW_S: f64 = 2.0;
const CAPTION: f64 = 0.1;
/// The head's path.
const PATH: [u8; 3] = ink::SWIM_PATH;
/// The minimap's side, as a share of the pane's height.
const MINIMAP: f64 = 0.3;

/// One swim of a trial, every state recorded.
pub(crate) struct Swimmer {
    pub title: &'static str,
    /// The state at the start and after every control period.
    pub states: Vec<State>,
    /// A row per control period (HSOME's with its decision).
    pub rows: Vec<SwimRow>,
    /// Its coverage and wall contacts at the end, in words ([`so_far`] of every row): the
    /// viewer's verdict.
    #[cfg_attr(not(feature = "viewer"), allow(dead_code))]
    pub summary: String,
}

/// Simulates both swims of trial `trial` again, recording every state, and checks them
/// against `summary`.
pub(crate) fn simulate(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    folder: &Path,
    summary: &SwimSummary,
    trial: usize,
) -> Result<[Swimmer; 2]> {
    let path = folder.join("hierarchy.json");
    crate::input::check_file(&path, "a saved hierarchy", crate::input::MAX_DATA_BYTES)?;
    let hierarchy =
        Hierarchy::load(&path).with_context(|| format!("reading {}", path.display()))?;
    let (swimmers, again) = simulate_with(plan, world, &hierarchy, trial)?;
    let measured = summary
        .per_trial
        .get(trial)
        .with_context(|| format!("summary.json has no per_trial entry {trial}"))?;
    let [hsome, baseline] = &again;
    for (swimmer, (before, again)) in swimmers
        .iter()
        .zip([(&measured.hsome, hsome), (&measured.baseline, baseline)])
    {
        check_same(&format!("trial {trial} ({})", swimmer.title), before, again)?;
    }
    Ok(swimmers)
}

/// The measures of HSOME's swim and of the CPG baseline's.
pub(crate) type Measures = [SwimMeasures; 2];

/// Simulates both swims of trial `trial` (HSOME with `hierarchy`, and the CPG baseline) as
/// the runner does, recording every state; returns them with their measures.
pub(crate) fn simulate_with(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    hierarchy: &Hierarchy,
    trial: usize,
) -> Result<([Swimmer; 2], Measures)> {
    let s = &plan.experiment;
    let starts = starts(plan, world)?;
    let start = *starts
        .get(trial)
        .with_context(|| format!("the scenario has no start {trial}"))?;
    let dt = world.control_period();
    let steps = super::task::steps(s, dt);
    let mut hsome_states = Vec::with_capacity(steps + 1);
    let hsome = hsome_swim_watched(world, hierarchy, s.recall, start, steps, &mut |t| {
        hsome_states.push(State::of(t.data()));
    })
    .with_context(|| format!("trial {trial} (HSOME)"))?;
    let mut cpg_states = Vec::with_capacity(steps + 1);
    let cpg = cpg_swim_watched(world, s, start, steps, &mut |t| {
        cpg_states.push(State::of(t.data()));
    })
    .with_context(|| format!("trial {trial} (CPG)"))?;
    let [x, y] = world.pool();
    let area = Area { x, y };
    let mut out = Vec::new();
    let mut measures = Vec::new();
    for (title, swim, states) in [
        ("HSOME", hsome, hsome_states),
        ("CPG baseline", cpg, cpg_states),
    ] {
        let m = measure(&swim.rows, area, &s.criteria, dt);
        let summary = so_far(&swim.rows, area, s.criteria.cell);
        out.push(Swimmer {
            title,
            states,
            rows: swim.rows,
            summary,
        });
        measures.push(m);
    }
    let two = || anyhow::anyhow!("two swims were expected");
    let swimmers: [Swimmer; 2] = out.try_into().map_err(|_| two())?;
    let measures: Measures = measures.try_into().map_err(|_| two())?;
    Ok((swimmers, measures))
}

/// The coverage and the wall contacts of `rows`, in words, measured as the summary measures
/// a whole swim: a caption that counts up to the summary's totals.
fn so_far(rows: &[SwimRow], area: Area, cell: f64) -> String {
    let path: Vec<[f64; 2]> = rows.iter().map(|r| [r.head[0], r.head[1]]).collect();
    let touching: Vec<bool> = rows.iter().map(|r| r.touching_wall).collect();
    format!(
        "coverage {:.0} %, wall contacts {}",
        100.0 * coverage(&path, area, cell),
        episodes(&touching)
    )
}

/// Draws the pool's outline and the head's path so far into the bottom right corner of the
/// pane `x0..x0 + pane_width` of a frame.
fn minimap(
    frame: &mut [u8],
    (w, h): (u32, u32),
    (x0, pane_width): (u32, u32),
    area: Area,
    rows: &[SwimRow],
) {
    let ((ax0, ax1), (ay0, ay1)) = (area.x, area.y);
    let side = f64::from(h) * MINIMAP;
    let scale = side / (ax1 - ax0).max(ay1 - ay0);
    let width = (ax1 - ax0) * scale;
    let (left, bottom) = (f64::from(pane_width) - width - 8.0, f64::from(h) - 8.0);
    // Pool x to the right, y up: north is up, as the camera above sees it.
    let at = |x: f64, y: f64| (left + (x - ax0) * scale, bottom - (y - ay0) * scale);
    let outline = [
        at(ax0, ay0),
        at(ax1, ay0),
        at(ax1, ay1),
        at(ax0, ay1),
        at(ax0, ay0),
    ];
    path(frame, (w, h), (x0, pane_width), &outline, ink::WHITE);
    let points: Vec<(f64, f64)> = rows.iter().map(|r| at(r.head[0], r.head[1])).collect();
    path(frame, (w, h), (x0, pane_width), &points, PATH);
    if let Some(&(x, y)) = points.last() {
        let dot = [
            (x - 2.0, y),
            (x + 2.0, y),
            (x, y - 2.0),
            (x, y + 2.0),
            (x - 2.0, y),
        ];
        path(frame, (w, h), (x0, pane_width), &dot, ink::WHITE);
    }
}

/// Simulates, checks and renders trial `trial`; writes `<out>/trial-NN.{gif,mp4}`.
pub(crate) fn render(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    folder: &Path,
    summary: &SwimSummary,
    trial: usize,
    options: &VideoOptions,
    out: &Path,
) -> Result<Encoded> {
    let swimmers = simulate(plan, world, folder, summary, trial)?;
    let (w, h) = options.size;
    let pw = w / 2;
    let mut renderer = Renderer::new(world.model(), pw, h, Decorations::default())?;
    let fovy = renderer.fovy();
    let mut replay = Replay::new(world.model());
    let end = swimmers
        .iter()
        .filter_map(|s| s.states.last().map(|x| x.time))
        .fold(0.0, f64::max);
    let frames = ((end / SPEED * f64::from(options.fps)).round() as usize).max(1);
    let mut video = encode::VideoWriter::create(&stem(out, trial), w, h, options.fps)?;
    let mut frame = vec![0u8; (w * h * 3) as usize];
    let band = ((f64::from(h) * CAPTION) as u32).max(20);
    // A whole pixel size: fractional sizes space some glyph pairs apart.
    let font = (f64::from(band) / 2.6).round();
    let [x, y] = world.pool();
    let area = Area { x, y };
    let cell = plan.experiment.criteria.cell;
    let times: Vec<Vec<f64>> = swimmers
        .iter()
        .map(|s| s.states.iter().map(|x| x.time).collect())
        .collect();
    let row_times: Vec<Vec<f64>> = swimmers
        .iter()
        .map(|s| s.rows.iter().map(|r| r.time).collect())
        .collect();
    let window = (FOLLOW_S / world.control_period()).round().max(1.0) as usize;
    for k in 0..frames {
        let time = k as f64 * SPEED / f64::from(options.fps);
        let mut lines = Vec::new();
        for (p, s) in swimmers.iter().enumerate() {
            let i = at(&times[p], time);
            let j = at(&row_times[p], time).min(s.rows.len().saturating_sub(1));
            let seen = &s.rows[..=j.min(s.rows.len().saturating_sub(1))];
            let recent = &seen[seen.len().saturating_sub(window)..];
            let n = recent.len().max(1) as f64;
            let lookat = [
                recent.iter().map(|r| r.head[0]).sum::<f64>() / n,
                recent.iter().map(|r| r.head[1]).sum::<f64>() / n,
                0.0,
            ];
            let camera = Camera {
                aim: Aim::Point(lookat),
                distance: HEIGHT,
                azimuth: 90.0,
                elevation: -90.0,
            };
            renderer.set_camera(camera);
            let data = replay.show(&s.states[i])?;
            let rgb = renderer.render(data)?;
            blit(&mut frame, w as usize, rgb, pw as usize, p * pw as usize);
            // The path up to a second ago, so that it does not hide the body.
            let points: Vec<(f64, f64)> = seen[..seen.len().saturating_sub(window / 2)]
                .iter()
                .filter_map(|r| camera.project(fovy, (pw, h), [r.head[0], r.head[1], r.head[2]]))
                .collect();
            path(&mut frame, (w, h), (p as u32 * pw, pw), &points, PATH);
            minimap(&mut frame, (w, h), (p as u32 * pw, pw), area, seen);
            lines.push([
                format!("{}   t = {time:.1} s ({SPEED}x)", s.title),
                so_far(seen, area, cell),
            ]);
        }
        pane_captions(&mut frame, (w, h), band, pw, font, &lines)?;
        video.push(&frame)?;
    }
    video.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(x: f64, touching: bool) -> SwimRow {
        SwimRow {
            time: 0.0,
            observation: Vec::new(),
            command: [0.0; 10],
            joints: [0.0; 10],
            head: [x, 0.5, 0.0],
            root: [0.0; 6],
            eyes: [0.0; 2],
            touching_wall: touching,
            decision: None,
        }
    }

    #[test]
    fn the_caption_counts_up_to_the_swims_totals() {
        let area = Area {
            x: (0.0, 4.0),
            y: (0.0, 1.0),
        };
        // Four 1 m cells; the head crosses three, touching a wall twice.
        let rows: Vec<SwimRow> = [
            (0.5, false),
            (1.5, true),
            (1.6, true),
            (2.5, false),
            (2.6, true),
        ]
        .into_iter()
        .map(|(x, t)| row(x, t))
        .collect();
        let captions: Vec<String> = (1..=rows.len())
            .map(|n| so_far(&rows[..n], area, 1.0))
            .collect();
        assert_eq!(captions[0], "coverage 25 %, wall contacts 0");
        assert_eq!(captions[2], "coverage 50 %, wall contacts 1");
        assert_eq!(captions[4], "coverage 75 %, wall contacts 2");
    }

    #[test]
    fn the_minimap_draws_the_pool_and_the_path_in_the_panes_corner() {
        let (w, h) = (200, 100);
        let mut frame = vec![0u8; (w * h * 3) as usize];
        let area = Area {
            x: (0.0, 4.0),
            y: (0.0, 2.0),
        };
        let rows = vec![row(0.5, false), row(3.5, false)];
        minimap(&mut frame, (w, h), (100, 100), area, &rows);
        let pixel = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            [frame[i], frame[i + 1], frame[i + 2]]
        };
        let drawn: Vec<(u32, u32)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| pixel(x, y) != [0, 0, 0])
            .collect();
        // Only in the second pane's bottom right corner, and the path in its colour.
        assert!(drawn.iter().all(|&(x, y)| x >= 150 && y >= 60), "{drawn:?}");
        assert!(drawn.iter().any(|&(x, y)| pixel(x, y) == PATH));
        assert!(drawn.iter().any(|&(x, y)| pixel(x, y) == ink::WHITE));
    }
}
