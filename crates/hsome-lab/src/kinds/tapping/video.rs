//! A tapping trial's video: its demonstration (left) and HSOME's reproduction (right) side
//! by side on one clock, both robots seen from the side of the producer's tapping arm, so a
//! contact force (drawn by MuJoCo, along the skin's normal) is seen across the frame. The
//! receiver's skin taxels are marked, and each pane's caption gives the time and the taps so
//! far, the reproduction's also the winning node and its historical match; once a pane ends
//! it gives the outcome, held on screen for a moment after the longer pane ends.

use super::metrics::TrialResult;
use super::plan::{TappingPlan, Training};
use super::summary::TappingSummary;
use super::trace::TraceRow;
use crate::plan::Plan;
use crate::runner::seeds::{Stream, derive};
use crate::video::overlay::{ink, pane_captions, path};
use crate::video::{Encoded, VideoOptions, at, blit, check_same, encode, stem};
use anyhow::{Context, Result};
use hsome_core::Hierarchy;
use sim_mujoco::World;
use sim_mujoco::demonstrator::TapDemonstration;
use sim_mujoco::render::{Aim, Camera, Decorations, Renderer};
use sim_mujoco::tapping::{TappingPose, TappingWorld};
use std::path::Path;

/// The camera: from the producer's right side (looking along +y, a little from above), 0.75 m
/// from a point between the producer's torso (x = 0) and the first contact, so both robots
/// are in view and a force along the skin's normal (x) is seen from the side.
pub(crate) const DISTANCE: f64 = 0.75;
pub(crate) const AZIMUTH: f64 = 90.0;
pub(crate) const ELEVATION: f64 = -20.0;
/// Height of the caption band, as a fraction of the frame height.
const CAPTION: f64 = 0.14;
/// The last frame is held this long, s, so the outcome can be read.
const HOLD_S: f64 = 1.5;
/// The taxels' marks: the figures' sky blue.
const SKIN: [u8; 3] = ink::SKIN;
/// The skin's push on the fingertip is drawn as an arrow this long per newton, m, from the
/// fingertip away from the skin (along -x, the skin's normal): MuJoCo's own force arrow lies
/// inside the forearm in any side view.
const ARROW_M_PER_N: f64 = 0.004;

/// One pane: a pose per control period, and when its taps began.
pub(crate) struct Pane {
    pub title: String,
    pub times: Vec<f64>,
    pub joints: Vec<[f64; 5]>,
    pub targets: Vec<[f64; 5]>,
    pub tap_starts: Vec<f64>,
    /// Per control period: the fingertip's position, m, and the skin's reading, N.
    pub touch: Vec<([f64; 3], f64)>,
    pub verdict: String,
}

/// A trial simulated again, checked against the run's summary.
pub(crate) struct Footage {
    pub demo: Pane,
    pub reproduction: Pane,
    /// Where the demonstration's fingertip first touched the skin (or was at mid-trial).
    pub contact: [f64; 3],
    /// The reproduction's trace: a row per control period, with HSOME's quantities.
    pub trace: Vec<TraceRow>,
}

/// The hierarchy trial `trial` reproduced with, as the run saved it.
fn hierarchy(plan: &Plan<TappingPlan>, folder: &Path, trial: usize) -> Result<Hierarchy> {
    let path = match plan.experiment.training {
        Training::PerTrial => folder.join(format!("hierarchies/trial-{trial:02}.json")),
        Training::Pooled => folder.join("hierarchy.json"),
    };
    crate::input::check_file(&path, "a saved hierarchy", crate::input::MAX_DATA_BYTES)?;
    Hierarchy::load(&path).with_context(|| format!("reading {}", path.display()))
}

/// Simulates trial `trial` again (demonstration and reproduction) and checks it against
/// `summary`'s account of it.
pub(crate) fn simulate(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    folder: &Path,
    summary: &TappingSummary,
    trial: usize,
) -> Result<Footage> {
    let hierarchy = hierarchy(plan, folder, trial)?;
    let (footage, again) = simulate_with(plan, world, &hierarchy, trial)?;
    let measured = summary
        .per_trial
        .get(trial)
        .with_context(|| format!("summary.json has no per_trial entry {trial}"))?;
    check_same(&format!("trial {trial}"), measured, &again)?;
    Ok(footage)
}

/// Simulates trial `trial` (demonstration and reproduction with `hierarchy`, as the runner
/// does); returns the footage and the trial's outcome as `summary.json` would hold it.
pub(crate) fn simulate_with(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    hierarchy: &Hierarchy,
    trial: usize,
) -> Result<(Footage, TrialResult)> {
    let t = &plan.experiment;
    let demo: TapDemonstration = t
        .teacher
        .demonstrate(world, derive(plan.seed, Stream::Demonstration, trial))
        .with_context(|| format!("trial {trial}: the demonstration"))?;
    let r = super::runner::reproduce_trial(plan, world, hierarchy, t.recall, &demo, trial)?;

    let d = &demo.recording;
    let demo_taps = demo.contacts.iter().map(|c| d[c.start].time).collect();
    let skin: Vec<f64> = r.trace.iter().map(|row| row.skin).collect();
    let repro_taps = t
        .teacher
        .episodes
        .episodes(&skin)
        .iter()
        .map(|c| r.trace[c.start].time)
        .collect();
    let contact = demo
        .contacts
        .first()
        .map_or(d[d.len() / 2].fingertip_position, |c| {
            d[c.start].fingertip_position
        });
    let result = &r.result;
    let footage = Footage {
        demo: Pane {
            title: "demonstration (scripted teacher)".into(),
            times: d.iter().map(|x| x.time).collect(),
            joints: d.iter().map(|x| x.joints).collect(),
            targets: d.iter().map(|x| x.target).collect(),
            tap_starts: demo_taps,
            touch: d.iter().map(|x| (x.fingertip_position, x.skin)).collect(),
            verdict: format!("{} taps demonstrated", demo.contacts.len()),
        },
        reproduction: Pane {
            title: "HSOME reproduction".into(),
            times: r.trace.iter().map(|x| x.time).collect(),
            joints: r.trace.iter().map(|x| x.joints).collect(),
            targets: r.trace.iter().map(|x| x.command).collect(),
            tap_starts: repro_taps,
            touch: r
                .trace
                .iter()
                .map(|x| (x.fingertip_position, x.skin))
                .collect(),
            verdict: format!(
                "{}, {}",
                result.outcome.name().replace('_', " "),
                if result.success {
                    "success"
                } else {
                    "not a success"
                }
            ),
        },
        contact,
        trace: r.trace,
    };
    Ok((footage, r.result))
}

/// The camera of a tapping video.
pub(crate) fn camera(contact: [f64; 3]) -> Camera {
    Camera {
        aim: Aim::Point([0.6 * contact[0], contact[1], contact[2]]),
        distance: DISTANCE,
        azimuth: AZIMUTH,
        elevation: ELEVATION,
    }
}

/// The pixel polyline of an arrow from the fingertip at `tip` along -x, [`ARROW_M_PER_N`]
/// metres a newton of `force`, with its head; empty where the camera does not see it.
fn force_arrow(
    camera: &Camera,
    fovy: f64,
    size: (u32, u32),
    tip: [f64; 3],
    force: f64,
) -> Vec<(f64, f64)> {
    let length = ARROW_M_PER_N * force;
    let end = [tip[0] - length, tip[1], tip[2]];
    let barb = 0.25 * length;
    let head = |dz: f64| [end[0] + barb, end[1], end[2] + dz];
    [tip, end, head(barb), end, head(-barb)]
        .into_iter()
        .map(|p| camera.project(fovy, size, p))
        .collect::<Option<Vec<_>>>()
        .unwrap_or_default()
}

/// Simulates, checks and renders trial `trial`; writes `<out>/trial-NN.{gif,mp4}`.
pub(crate) fn render(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    folder: &Path,
    summary: &TappingSummary,
    trial: usize,
    options: &VideoOptions,
    out: &Path,
) -> Result<Encoded> {
    let footage = simulate(plan, world, folder, summary, trial)?;
    let (w, h) = options.size;
    let pw = w / 2;
    let mut renderer = Renderer::new(world.model(), pw, h, Decorations { contacts: true })?;
    renderer.set_camera(camera(footage.contact));
    let end = [&footage.demo, &footage.reproduction]
        .iter()
        .filter_map(|p| p.times.last().copied())
        .fold(0.0, f64::max);
    let frames = (((end + HOLD_S) * f64::from(options.fps)).round() as usize).max(1);
    let camera = camera(footage.contact);
    let fovy = renderer.fovy();
    let taxels: Vec<(f64, f64)> = world
        .taxel_positions()
        .into_iter()
        .filter_map(|p| camera.project(fovy, (pw, h), p))
        .collect();
    let decision_times: Vec<f64> = footage.trace.iter().map(|r| r.time).collect();
    let mut video = encode::VideoWriter::create(&stem(out, trial), w, h, options.fps)?;
    let mut arms = [
        world.trial(TappingPose::Start),
        world.trial(TappingPose::Start),
    ];
    let mut frame = vec![0u8; (w * h * 3) as usize];
    let band = ((f64::from(h) * CAPTION) as u32).max(24);
    let font = (f64::from(band) / 3.8).round();
    for k in 0..frames {
        let time = k as f64 / f64::from(options.fps);
        for (p, (pane, arm)) in [&footage.demo, &footage.reproduction]
            .into_iter()
            .zip(arms.iter_mut())
            .enumerate()
        {
            let i = at(&pane.times, time);
            arm.command(&pane.targets[i])?;
            arm.set_joints(&pane.joints[i])?;
            let rgb = renderer.render(arm.data())?;
            blit(&mut frame, w as usize, rgb, pw as usize, p * pw as usize);
            // A dot per taxel: the patch is marked without hiding the contact.
            for &(x, y) in &taxels {
                path(
                    &mut frame,
                    (w, h),
                    (p as u32 * pw, pw),
                    &[(x, y), (x, y)],
                    SKIN,
                );
            }
            let (tip, force) = pane.touch[i.min(pane.touch.len().saturating_sub(1))];
            if force > 0.0 {
                let arrow = force_arrow(&camera, fovy, (pw, h), tip, force);
                path(&mut frame, (w, h), (p as u32 * pw, pw), &arrow, ink::FORCE);
            }
        }
        let lines: Vec<[String; 3]> = [&footage.demo, &footage.reproduction]
            .iter()
            .enumerate()
            .map(|(p, pane)| {
                let taps = pane.tap_starts.iter().filter(|&&s| s <= time).count();
                let ended = pane.times.last().is_some_and(|&e| time >= e);
                let shown = pane.times.last().map_or(time, |&e| time.min(e));
                let i = at(&pane.times, time);
                let force = pane.touch.get(i).map_or(0.0, |t| t.1);
                let clock = format!("t = {shown:.2} s   taps: {taps}   skin {force:.1} N");
                // The reproduction's winner and its historical match, as the viewer shows,
                // until the outcome takes their line.
                let winner = (p == 1)
                    .then(|| footage.trace.get(at(&decision_times, time)))
                    .flatten()
                    .map(|row| format!("winner node {}   HM {:.2}", row.node, row.hm));
                let third = if ended {
                    format!("ended: {}", pane.verdict)
                } else {
                    winner.unwrap_or_default()
                };
                [pane.title.clone(), clock, third]
            })
            .collect();
        pane_captions(&mut frame, (w, h), band, pw, font, &lines)?;
        video.push(&frame)?;
    }
    video.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_force_arrow_points_away_from_the_skin_and_grows_with_the_force() {
        let camera = camera([0.2, 0.1, 0.18]);
        let tip = [0.225, 0.1, 0.18];
        let (fovy, size) = (45.0, (320, 480));
        let arrow = |f: f64| force_arrow(&camera, fovy, size, tip, f);
        let (weak, strong) = (arrow(5.0), arrow(20.0));
        // Tip, end, one barb, end, the other barb.
        assert_eq!(weak.len(), 5);
        let length = |a: &[(f64, f64)]| (a[1].0 - a[0].0).hypot(a[1].1 - a[0].1);
        assert!((length(&strong) / length(&weak) - 4.0).abs() < 0.05);
        // Seen from the producer's right side, -x (towards the producer) is leftwards.
        assert!(strong[1].0 < strong[0].0, "{strong:?}");
        let tip_px = camera.project(fovy, size, tip).expect("the tip is in view");
        assert!((strong[0].0 - tip_px.0).abs() < 1e-9);
    }

    /// The frame at a tapping demonstration's first contact: not blank, and the red fingertip
    /// is seen where the camera projects it (needs an EGL device; Mesa's software one does).
    #[test]
    fn the_fingertip_is_in_view_at_the_first_contact() -> Result<()> {
        use sim_mujoco::World;
        use sim_mujoco::demonstrator::TapTeacher;
        use sim_mujoco::render::{Decorations, Renderer};
        use sim_mujoco::tapping::{TappingPose, TappingWorld, default_model_path};
        let world = TappingWorld::load(&default_model_path())?;
        let demo = TapTeacher::default().demonstrate(&world, 3)?;
        let first = demo
            .contacts
            .first()
            .context("the demonstration has taps")?;
        let record = &demo.recording[first.start];
        let mut arm = world.trial(TappingPose::Start);
        arm.command(&record.target)?;
        arm.set_joints(&record.joints)?;
        // One pane of the default 640x480 video.
        let (w, h) = (320u32, 480u32);
        let mut renderer = Renderer::new(world.model(), w, h, Decorations { contacts: true })?;
        let camera = camera(record.fingertip_position);
        renderer.set_camera(camera);
        let rgb = renderer.render(arm.data())?.to_vec();
        assert_eq!(rgb.len(), (w * h * 3) as usize);
        let colours: std::collections::HashSet<&[u8]> = rgb.chunks_exact(3).collect();
        assert!(
            colours.len() > 100,
            "a blank frame: {} colours",
            colours.len()
        );
        let (px, py) = camera
            .project(renderer.fovy(), (w, h), arm.fingertip_position())
            .context("the fingertip is in front of the camera")?;
        assert!(
            (8.0..f64::from(w) - 8.0).contains(&px) && (8.0..f64::from(h) - 8.0).contains(&py),
            "the fingertip projects to ({px}, {py}), outside the frame"
        );
        let red = (-4i32..=4)
            .flat_map(|dy| (-4i32..=4).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| {
                let (x, y) = (px as i32 + dx, py as i32 + dy);
                let i = ((y * w as i32 + x) * 3) as usize;
                let p = &rgb[i..i + 3];
                p[0] > 120
                    && u16::from(p[1]) * 2 < u16::from(p[0])
                    && u16::from(p[2]) * 2 < u16::from(p[0])
            })
            .count();
        assert!(
            red >= 3,
            "the fingertip (red) is hidden: {red} red pixels around ({px}, {py})"
        );
        Ok(())
    }
}
