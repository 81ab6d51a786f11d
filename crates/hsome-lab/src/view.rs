//! `hsome view` (cargo feature `viewer`): one trial in MuJoCo's interactive viewer, with
//! HSOME's quantities of every step (IM, HM, DR, AP, the winning node) in a panel of its own.
//! This is the player every kind's `view.rs` hands its recordings to.
//!
//! A kind simulates the trial with its video's own functions, which run the runner's
//! per-trial code, so the viewer shows the very trial a run measures: from a run
//! folder, its saved hierarchies, checked against `summary.json` before the window opens;
//! from a scenario, hierarchies taught as the run would teach them. The trial is simulated
//! to its end first (faster than real time), then played, one recorded control period per
//! frame at its time; so the window cannot perturb it: a body dragged, the simulation reset
//! or a joint edited in the side panel changes only the picture, until the next frame poses
//! the recording again. That also makes pausing, stepping back and changing speed exact.

use crate::video::at;
use anyhow::{Result, bail};
use sim_mujoco::view::{Panel, Viewer};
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

/// One recording the window can play: a pose per control period (`P`: what a kind needs to
/// pose its world again).
pub(crate) struct Recording<P> {
    pub title: String,
    pub times: Vec<f64>,
    pub poses: Vec<P>,
    /// Per pose, the panel's rows.
    pub rows: Vec<Vec<(String, String)>>,
    pub verdict: String,
}

/// Fails where no window can open, before the trial is simulated for nothing.
pub(crate) fn displayed() -> Result<()> {
    match sim_mujoco::view::no_display() {
        Some(why) => bail!("{why}"),
        None => Ok(()),
    }
}

pub(crate) fn check_trial(trial: usize, count: usize, source: &str) -> Result<()> {
    if trial < count {
        Ok(())
    } else {
        bail!(
            "--trial {trial}: the {source} has trials 0 to {}",
            count.saturating_sub(1)
        )
    }
}

pub(crate) fn number(v: f64) -> String {
    format!("{v:.3}")
}

/// Frames are drawn at most this often.
const FRAME: Duration = Duration::from_millis(16);

/// Plays `recordings` in `viewer` until the window closes (or `options.quit_after`);
/// `show(viewer, recording, pose)` poses the world as it was and shows it.
pub(crate) fn play<P>(
    viewer: &mut Viewer,
    title: &str,
    recordings: &[Recording<P>; 2],
    checked: bool,
    options: &ViewOptions,
    show: &mut dyn FnMut(&mut Viewer, usize, &P) -> Result<()>,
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
        if let Some(pose) = recording.poses.get(index) {
            show(viewer, which, pose)?;
        }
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
