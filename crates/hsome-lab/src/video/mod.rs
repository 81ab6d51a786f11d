//! `hsome video`: watch the trials of a finished run. Each trial is simulated again from the
//! run folder's own scenario, seed and saved hierarchies; the runs are deterministic, so the
//! video shows the trial that was measured, and the re-simulated outcome is compared with
//! `summary.json` before a frame is drawn (a mismatch is refused). Re-simulating needs no
//! recorded state trajectory, which would be most of a run folder's size (a swim trial holds
//! 5600 states of its free-floating body), and checks the run's reproducibility on the way.
//!
//! The frames are rendered offscreen (EGL; Mesa's software device works headless) and
//! written twice by `encode`: an animated GIF that markdown viewers show inline, and an
//! MP4 (H.264) for browsers and players.

pub(crate) mod encode;
pub(crate) mod overlay;

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use encode::{Encoded, mp4_frames};

/// Frame rates `--fps` accepts.
pub const FPS: std::ops::RangeInclusive<u32> = 1..=120;
/// Frame sides `--size` accepts, pixels (each even).
pub const SIDE: std::ops::RangeInclusive<u32> = 64..=1920;

/// Which trials of a run to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trials {
    One(usize),
    All,
}

/// What `hsome video` was asked to do.
#[derive(Debug, Clone)]
pub struct VideoOptions {
    pub trials: Trials,
    pub fps: u32,
    /// The whole frame, pixels (even).
    pub size: (u32, u32),
}

impl Default for VideoOptions {
    fn default() -> Self {
        Self {
            trials: Trials::One(0),
            fps: 30,
            size: (640, 480),
        }
    }
}

/// Parses `--size WIDTHxHEIGHT`.
pub fn parse_size(text: &str) -> Result<(u32, u32)> {
    let bad = || {
        anyhow::anyhow!(
            "--size {text}: expected WIDTHxHEIGHT, each an even number of pixels from {} to {}, \
             e.g. 640x480",
            SIDE.start(),
            SIDE.end()
        )
    };
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| SIDE.contains(v) && v.is_multiple_of(2))
    };
    match (side(w), side(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(bad()),
    }
}

/// Checks `--fps`.
pub fn check_fps(fps: u32) -> Result<u32> {
    if FPS.contains(&fps) {
        Ok(fps)
    } else {
        bail!(
            "--fps {fps}: expected a frame rate from {} to {}",
            FPS.start(),
            FPS.end()
        )
    }
}

/// One rendered trial.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub trial: usize,
    pub video: Encoded,
    /// Wall time of re-simulating, rendering and encoding, s.
    pub seconds: f64,
}

/// The fields of `measured` (the summary's) that `again` (the re-simulation's) does not
/// reproduce, named by their paths.
fn differences(measured: &serde_json::Value, again: &serde_json::Value) -> Vec<String> {
    use serde_json::Value;
    let mut out = Vec::new();
    fn walk(a: &Value, b: &Value, path: String, out: &mut Vec<String>) {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                for (k, v) in x {
                    let p = format!("{path}.{k}");
                    match y.get(k) {
                        Some(w) => walk(v, w, p, out),
                        None => out.push(p),
                    }
                }
            }
            _ if a != b => out.push(format!("{path} (measured {a}, now {b})")),
            _ => {}
        }
    }
    walk(measured, again, String::new(), &mut out);
    out
}

/// Refuses a re-simulation whose outcome differs from what the run measured, compared as
/// `summary.json` holds them (a NaN is `null` in both).
pub(crate) fn check_same<T: serde::Serialize>(what: &str, measured: &T, again: &T) -> Result<()> {
    let diff = differences(
        &serde_json::to_value(measured)?,
        &serde_json::to_value(again)?,
    );
    if diff.is_empty() {
        return Ok(());
    }
    bail!(
        "{what}: simulated again, it does not give the outcome summary.json holds, so it \
         would not be the measured trial (was the run made by another version of hsome, or \
         edited?); differs in {}",
        diff.iter().take(5).cloned().collect::<Vec<_>>().join(", ")
    )
}

/// Renders each of `trials` with `render`, in order, timing each.
pub(crate) fn timed(
    trials: &[usize],
    mut render: impl FnMut(usize) -> Result<Encoded>,
) -> Result<Vec<Rendered>> {
    trials
        .iter()
        .map(|&trial| {
            let started = Instant::now();
            let video = render(trial)?;
            Ok(Rendered {
                trial,
                video,
                seconds: started.elapsed().as_secs_f64(),
            })
        })
        .collect()
}

/// The frame rate of the report's videos (half the default: half the rendering time).
pub const REPORT_FPS: u32 = 15;

/// The section, and the paragraph on the standard error, of a run without its video.
/// Whether `err` says this machine cannot render at all (no offscreen OpenGL context), as
/// opposed to a failure of one video.
pub(crate) fn cannot_render(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<sim_mujoco::SimError>(),
            Some(sim_mujoco::SimError::NoRenderer { .. })
        )
    })
}

/// The `report.md` section, and the message, of a run this machine cannot render.
pub(crate) fn no_video(err: &anyhow::Error) -> String {
    let why = crate::error_text(err);
    eprintln!(
        "hsome: no video of this run: {why}. The run is complete without it. Rendering needs \
         an OpenGL context from EGL (on Debian, Mesa's libegl-mesa0 and libgl1-mesa-dri give \
         one without a display); `hsome video <run-folder>` makes the video later, and \
         `--set report.videos=\"none\"` skips it."
    );
    format!("## Videos\n\nNo video: {why}.\n")
}

/// The file stem of trial `n`'s video.
pub(crate) fn stem(out: &Path, trial: usize) -> PathBuf {
    out.join(format!("trial-{trial:02}"))
}

/// The sample of `times` in force at `t`: the last one at or before it (the first before
/// any).
pub(crate) fn at(times: &[f64], t: f64) -> usize {
    times.partition_point(|&s| s <= t + 1e-9).saturating_sub(1)
}

/// Copies an RGB pane of `pw` x `ph` into a frame `fw` wide at column `x0`.
pub(crate) fn blit(frame: &mut [u8], fw: usize, pane: &[u8], pw: usize, x0: usize) {
    for (y, row) in pane.chunks_exact(pw * 3).enumerate() {
        let start = (y * fw + x0) * 3;
        frame[start..start + pw * 3].copy_from_slice(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_machine_without_opengl_makes_a_run_without_videos() {
        use sim_mujoco::SimError;
        let none = anyhow::Error::new(SimError::NoRenderer {
            message: "EGL_NOT_INITIALIZED".into(),
        })
        .context("trial 0");
        assert!(cannot_render(&none));
        let full = anyhow::Error::new(SimError::Render {
            message: "videos/trial-00.png: No space left on device".into(),
        })
        .context("trial 0");
        assert!(!cannot_render(&full));
        let io = anyhow::Error::new(std::io::Error::from(std::io::ErrorKind::StorageFull));
        assert!(!cannot_render(&io));
    }

    #[test]
    fn sizes_and_rates_are_checked() {
        assert_eq!(parse_size("640x480").ok(), Some((640, 480)));
        assert!(parse_size("641x480").is_err());
        assert!(parse_size("640").is_err());
        assert!(parse_size("0x0").is_err());
        assert!(parse_size("100000x480").is_err());
        assert!(check_fps(0).is_err());
        assert!(check_fps(121).is_err());
        assert_eq!(check_fps(30).ok(), Some(30));
    }

    #[test]
    fn differences_name_the_field() {
        let a = serde_json::json!({"taps": 2, "outcome": "double_tap"});
        let b = serde_json::json!({"taps": 1, "outcome": "double_tap"});
        let d = differences(&a, &b);
        assert_eq!(d.len(), 1);
        assert!(d[0].starts_with(".taps"));
        assert!(check_same("trial 0", &a, &a).is_ok());
        assert!(check_same("trial 0", &a, &b).is_err());
    }
}
