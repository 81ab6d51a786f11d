//! `hsome view` (cargo feature `viewer`): one trial in MuJoCo's interactive viewer, with
//! HSOME's quantities of every step (IM, HM, DR, AP, the winning node) in a panel of its own.
//!
//! The trial is simulated by the video's own functions ([`crate::video`]), which run the
//! runner's per-trial code, so the viewer shows the very trial a run measures: from a run
//! folder, its saved hierarchies, checked against `summary.json` before the window opens;
//! from a scenario, hierarchies taught as the run would teach them. The trial is simulated
//! to its end first (faster than real time), then played, one recorded control period per
//! frame at its time; so the window cannot perturb it: a body dragged, the simulation reset
//! or a joint edited in the side panel changes only the picture, until the next frame poses
//! the recording again. That also makes pausing, stepping back and changing speed exact.

use crate::plan::{self, AnyPlan, Plan, SwimPlan, TappingPlan};
use crate::runner::progress::Progress;
use crate::runner::timing::Timing;
use crate::video::{self, at};
use anyhow::{Result, bail};
use sim_mujoco::World;
use sim_mujoco::render::Replay;
use sim_mujoco::tapping::TappingPose;
use sim_mujoco::view::{Framing, Panel, Viewer};
use std::path::Path;
use std::time::{Duration, Instant};

/// Playback speeds `--speed` and the +/- keys reach.
pub const SPEED: std::ops::RangeInclusive<f64> = 0.0625..=64.0;

/// What `hsome view` was asked to do.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    pub trial: usize,
    /// Simulated seconds per wall-clock second.
    pub speed: f64,
    /// Draw shadows (slow on software OpenGL).
    pub shadows: bool,
    /// Close the window after this many seconds (for unattended checks).
    pub quit_after: Option<f64>,
}

/// What the window showed.
#[derive(Debug, Clone)]
pub struct Shown {
    pub title: String,
    /// Frames drawn, and over how long, s.
    pub frames: usize,
    pub seconds: f64,
    /// The simulated time shown last, s, of the recording shown last.
    pub reached: f64,
    pub end: f64,
}

/// Checks `--speed`.
pub fn check_speed(speed: f64) -> Result<f64> {
    if SPEED.contains(&speed) {
        Ok(speed)
    } else {
        bail!(
            "--speed {speed}: expected simulated seconds per second from {} to {}",
            SPEED.start(),
            SPEED.end()
        )
    }
}

/// One recording the window can play: a pose per control period.
struct Recording {
    title: String,
    times: Vec<f64>,
    poses: Poses,
    /// Per pose, the panel's rows.
    rows: Vec<Vec<(String, String)>>,
    verdict: String,
}

enum Poses {
    /// The tapping arm's joints and the targets its actuators held.
    Arm(Vec<[f64; 5]>, Vec<[f64; 5]>),
    /// Whole simulation states.
    States(Vec<sim_mujoco::render::State>),
}

/// Shows trial `options.trial` of `target` (a run folder, a scenario name or a scenario
/// file) in the viewer until the window is closed.
pub fn view(target: &str, options: &ViewOptions) -> Result<Shown> {
    let folder = Path::new(target);
    let from_run = folder.is_dir();
    let (plan, source) = if from_run {
        (
            video::run_plan(folder)?,
            format!("run {}", folder.display()),
        )
    } else {
        let path = plan::locate(target)?;
        let plan = plan::load(&path, &[])?;
        (plan, format!("scenario {}", path.display()))
    };
    let trial = options.trial;
    match &plan {
        AnyPlan::Tapping(p) => {
            let (world, _) = crate::runner::tapping::load(p)?;
            plan::tapping::check_world(p, &world)?;
            check_trial(trial, p.experiment.trials, &source)?;
            displayed()?;
            let footage = if from_run {
                let summary = video::summary(folder)?;
                video::tapping::simulate(p, &world, folder, &summary, trial)?
            } else {
                let hierarchy = taught_tapping(p, &world, trial)?;
                video::tapping::simulate_with(p, &world, &hierarchy, trial)?.0
            };
            let title = format!("hsome view: {} trial {trial} ({source})", p.name);
            let framing = Framing {
                center: footage.contact,
                distance: video::tapping::DISTANCE * 1.6,
                azimuth: video::tapping::AZIMUTH,
                elevation: video::tapping::ELEVATION,
            };
            let recordings = tapping_recordings(footage);
            let mut viewer = Viewer::open(world.model(), &title, framing, options.shadows)?;
            let mut arms = [
                world.trial(TappingPose::Start),
                world.trial(TappingPose::Start),
            ];
            play(
                &mut viewer,
                &title,
                &recordings,
                from_run,
                options,
                &mut |viewer, which, i| {
                    let Poses::Arm(joints, targets) = &recordings[which].poses else {
                        bail!("a tapping recording holds arm poses");
                    };
                    let arm = &mut arms[which];
                    arm.command(&targets[i])?;
                    arm.set_joints(&joints[i])?;
                    Ok(viewer.show(arm.data())?)
                },
            )
        }
        AnyPlan::Swim(p) => {
            let (world, _) = crate::runner::swim::load(p)?;
            plan::swim::check_world(p, &world)?;
            let starts = crate::runner::swim::starts(p, &world)?;
            check_trial(trial, starts.len(), &source)?;
            displayed()?;
            let swimmers = if from_run {
                let summary = video::summary(folder)?;
                video::swim::simulate(p, &world, folder, &summary, trial)?
            } else {
                let hierarchy = taught_swim(p, &world)?;
                video::swim::simulate_with(p, &world, &hierarchy, trial)?.0
            };
            let title = format!("hsome view: {} trial {trial} ({source})", p.name);
            let [(x0, x1), (y0, y1)] = world.pool();
            let framing = Framing {
                center: [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0],
                distance: 1.35 * (x1 - x0).max(y1 - y0),
                azimuth: 0.0,
                elevation: -89.0,
            };
            let recordings = swim_recordings(swimmers);
            let mut viewer = Viewer::open(world.model(), &title, framing, options.shadows)?;
            let mut replay = Replay::new(world.model());
            play(
                &mut viewer,
                &title,
                &recordings,
                from_run,
                options,
                &mut |viewer, which, i| {
                    let Poses::States(states) = &recordings[which].poses else {
                        bail!("a swim recording holds states");
                    };
                    Ok(viewer.show(replay.show(&states[i])?)?)
                },
            )
        }
    }
}

/// Fails where no window can open, before the trial is simulated for nothing.
fn displayed() -> Result<()> {
    match sim_mujoco::view::no_display() {
        Some(why) => bail!("{why}"),
        None => Ok(()),
    }
}

fn check_trial(trial: usize, count: usize, source: &str) -> Result<()> {
    if trial < count {
        Ok(())
    } else {
        bail!(
            "--trial {trial}: the {source} has trials 0 to {}",
            count.saturating_sub(1)
        )
    }
}

/// The hierarchy trial `trial` of a tapping scenario reproduces with, taught as the run
/// teaches it (per-trial training needs only the trials up to this one: a trial's seeds
/// depend on its index alone).
fn taught_tapping(
    plan: &Plan<TappingPlan>,
    world: &sim_mujoco::tapping::TappingWorld,
    trial: usize,
) -> Result<hsome_core::Hierarchy> {
    let mut plan = plan.clone();
    if plan.experiment.training == plan::tapping::Training::PerTrial {
        plan.experiment.trials = trial + 1;
    }
    let taught =
        crate::runner::tapping::teach(&plan, world, &mut Timing::default(), &Progress::new(false))?;
    let mut hierarchies = taught.hierarchies;
    let i = if hierarchies.len() == 1 { 0 } else { trial };
    if i >= hierarchies.len() {
        bail!("trial {trial}: no hierarchy was taught for it");
    }
    Ok(hierarchies.swap_remove(i))
}

/// The swim scenario's one hierarchy, taught as the run teaches it.
fn taught_swim(
    plan: &Plan<SwimPlan>,
    world: &sim_mujoco::salamander::SalamanderWorld,
) -> Result<hsome_core::Hierarchy> {
    let (_, _, hierarchy) =
        crate::runner::swim::teach(plan, world, &mut Timing::default(), &Progress::new(false))?;
    Ok(hierarchy)
}

fn number(v: f64) -> String {
    format!("{v:.3}")
}

fn tapping_recordings(footage: video::tapping::Footage) -> [Recording; 2] {
    let video::tapping::Footage {
        demo,
        reproduction,
        trace,
        ..
    } = footage;
    let taps_by = |starts: &[f64], t: f64| starts.iter().filter(|&&s| s <= t + 1e-9).count();
    let demo_rows = demo
        .times
        .iter()
        .map(|&t| {
            vec![
                ("time".into(), format!("{t:.2} s")),
                ("taps felt".into(), taps_by(&demo.tap_starts, t).to_string()),
            ]
        })
        .collect();
    let repro_rows = trace
        .iter()
        .map(|r| {
            let winners: Vec<String> = r.level_winners.iter().map(|w| w.to_string()).collect();
            vec![
                ("time".into(), format!("{:.2} s", r.time)),
                ("decision".into(), r.decision.to_string()),
                ("winner (bottom node)".into(), r.node.to_string()),
                ("IM  input match".into(), number(r.im)),
                ("HM  historical match".into(), number(r.hm)),
                ("DR  discounted reward".into(), number(r.dr)),
                ("AP  activation potential".into(), number(r.ap)),
                ("HM of the runner-up".into(), number(r.hm_runner_up)),
                ("winners by level".into(), winners.join(" ")),
                (
                    "skin, fingertip (N)".into(),
                    format!("{:.2}, {:.2}", r.skin, r.fingertip),
                ),
                (
                    "taps felt".into(),
                    taps_by(&reproduction.tap_starts, r.time).to_string(),
                ),
            ]
        })
        .collect();
    [
        Recording {
            title: reproduction.title,
            times: reproduction.times,
            poses: Poses::Arm(reproduction.joints, reproduction.targets),
            rows: repro_rows,
            verdict: reproduction.verdict,
        },
        Recording {
            title: demo.title,
            times: demo.times,
            poses: Poses::Arm(demo.joints, demo.targets),
            rows: demo_rows,
            verdict: demo.verdict,
        },
    ]
}

fn swim_recordings(swimmers: [video::swim::Swimmer; 2]) -> [Recording; 2] {
    swimmers.map(|s| {
        // The states are the start and one after every control period; rows, one a period.
        let rows = s
            .states
            .iter()
            .enumerate()
            .map(|(i, state)| {
                let mut rows = vec![("time".to_owned(), format!("{:.2} s", state.time))];
                if let Some(r) = i.checked_sub(1).and_then(|k| s.rows.get(k)) {
                    rows.push((
                        "eyes left, right (m)".into(),
                        format!("{:.2}, {:.2}", r.eyes[0], r.eyes[1]),
                    ));
                    rows.push((
                        "touching a wall".into(),
                        if r.touching_wall { "yes" } else { "no" }.into(),
                    ));
                    if let Some(d) = &r.decision {
                        rows.push(("winner (bottom node)".into(), d.node.to_string()));
                        let step = if d.reprimed {
                            format!("{} (re-primed by the eyes)", d.period_step)
                        } else {
                            d.period_step.to_string()
                        };
                        rows.push(("step of its period".into(), step));
                        rows.push(("IM  input match".into(), number(d.im)));
                        rows.push(("HM  historical match".into(), number(d.hm)));
                        rows.push(("AP  activation potential".into(), number(d.ap)));
                    }
                }
                rows
            })
            .collect();
        Recording {
            title: s.title.to_owned(),
            times: s.states.iter().map(|x| x.time).collect(),
            poses: Poses::States(s.states),
            rows,
            verdict: s.summary,
        }
    })
}

/// Frames are drawn at most this often.
const FRAME: Duration = Duration::from_millis(16);

/// Plays `recordings` in `viewer` until the window closes (or `options.quit_after`);
/// `show(viewer, recording, index)` poses the world as it was and shows it.
fn play(
    viewer: &mut Viewer,
    title: &str,
    recordings: &[Recording; 2],
    checked: bool,
    options: &ViewOptions,
    show: &mut dyn FnMut(&mut Viewer, usize, usize) -> Result<()>,
) -> Result<Shown> {
    let started = Instant::now();
    let mut last = started;
    let (mut which, mut clock, mut speed, mut paused) = (0usize, 0.0f64, options.speed, false);
    let mut frames = 0usize;
    let mut index = 0usize;
    while viewer.running() {
        if options
            .quit_after
            .is_some_and(|q| started.elapsed().as_secs_f64() >= q)
        {
            break;
        }
        let now = Instant::now();
        let wall = now.duration_since(last).as_secs_f64();
        last = now;
        let input = viewer.take_input();
        let recording = &recordings[which];
        let end = recording.times.last().copied().unwrap_or(0.0);
        if input.toggle_pause {
            paused = !paused;
            if !paused && clock >= end {
                clock = 0.0;
            }
        }
        if input.restart {
            clock = 0.0;
        }
        if input.speed != 0 {
            speed = (speed * 2f64.powi(input.speed)).clamp(*SPEED.start(), *SPEED.end());
        }
        if input.step != 0 {
            paused = true;
            let i = at(&recording.times, clock) as i64 + i64::from(input.step);
            let i = i.clamp(0, recording.times.len().saturating_sub(1) as i64) as usize;
            clock = recording.times.get(i).copied().unwrap_or(0.0);
        }
        if input.switch {
            which = 1 - which;
            continue;
        }
        if !paused {
            clock += wall * speed;
            if clock >= end {
                clock = end;
                paused = true;
            }
        }
        index = at(&recording.times, clock).min(recording.times.len().saturating_sub(1));
        let mut rows = recording.rows.get(index).cloned().unwrap_or_default();
        rows.push((
            "speed".into(),
            format!("{speed}x{}", if paused { ", paused" } else { "" }),
        ));
        let other = &recordings[1 - which].title;
        let mut notes = vec![if clock >= end {
            format!("ended: {}", recording.verdict)
        } else {
            format!("at the end: {}", recording.verdict)
        }];
        notes.push(if checked {
            "simulated again, checked against summary.json".into()
        } else {
            "simulated from the scenario (no run folder to check it against)".into()
        });
        notes.push(format!(
            "Space pause · arrows step · +/- speed · Home restart · Tab: {other}"
        ));
        notes.push(
            "contact forces: side panel › Rendering › Elements › Contact force; dragging \
             moves only the picture"
                .into(),
        );
        viewer.set_panel(Panel {
            heading: recording.title.clone(),
            rows,
            notes,
        });
        show(viewer, which, index)?;
        frames += 1;
        let spent = now.elapsed();
        if spent < FRAME {
            std::thread::sleep(FRAME - spent);
        }
    }
    let recording = &recordings[which];
    Ok(Shown {
        title: format!("{title}: {}", recording.title),
        frames,
        seconds: started.elapsed().as_secs_f64(),
        reached: recording.times.get(index).copied().unwrap_or(0.0),
        end: recording.times.last().copied().unwrap_or(0.0),
    })
}
