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
mod overlay;
pub(crate) mod swim;
pub(crate) mod tapping;

use crate::plan::{self, AnyPlan};
use anyhow::{Context, Result, bail};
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

/// The plan of a run folder: its `scenario.toml` as run, which names the folder's own
/// copies of the hierarchy configuration and the model.
pub(crate) fn run_plan(folder: &Path) -> Result<AnyPlan> {
    let scenario = folder.join("scenario.toml");
    if !scenario.is_file() {
        bail!(
            "{} is not a finished run folder: it has no scenario.toml",
            folder.display()
        );
    }
    plan::load(&scenario, &[])
}

/// The run's `summary.json`.
pub(crate) fn summary(folder: &Path) -> Result<serde_json::Value> {
    let path = folder.join("summary.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("reading {}", path.display()))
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

/// Refuses a re-simulation whose outcome differs from what the run measured.
fn check_same(what: &str, measured: &serde_json::Value, again: &serde_json::Value) -> Result<()> {
    let diff = differences(measured, again);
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

/// Renders the chosen trials of the run in `folder` into `<folder>/videos/`.
pub fn render_run(folder: &Path, options: &VideoOptions) -> Result<Vec<Rendered>> {
    let plan = run_plan(folder)?;
    let summary = summary(folder)?;
    let count = summary
        .get("per_trial")
        .and_then(serde_json::Value::as_array)
        .map_or(0, Vec::len);
    let trials: Vec<usize> = match options.trials {
        Trials::All => (0..count).collect(),
        Trials::One(n) if n < count => vec![n],
        Trials::One(n) => bail!(
            "--trial {n}: the run in {} has trials 0 to {}",
            folder.display(),
            count.saturating_sub(1)
        ),
    };
    let out = folder.join("videos");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    render_trials(&plan, folder, &summary, &trials, options, &out)
}

/// Renders `trials` of a run whose plan and summary are given; videos go to `out`.
pub(crate) fn render_trials(
    plan: &AnyPlan,
    folder: &Path,
    summary: &serde_json::Value,
    trials: &[usize],
    options: &VideoOptions,
    out: &Path,
) -> Result<Vec<Rendered>> {
    match plan {
        AnyPlan::Tapping(p) => {
            let (world, _) = crate::runner::tapping::load(p)?;
            timed(trials, |trial| {
                tapping::render(p, &world, folder, summary, trial, options, out)
            })
        }
        AnyPlan::Swim(p) => {
            let (world, _) = crate::runner::swim::load(p)?;
            timed(trials, |trial| {
                swim::render(p, &world, folder, summary, trial, options, out)
            })
        }
    }
}

/// Renders each of `trials` with `render`, in order, timing each.
fn timed(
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

/// The `report.md` section of the videos `plan`'s `[report] videos` asks for, rendered into
/// `<folder>/videos/` (the run just written there); empty for none. Where rendering is not
/// available, the section says why, the same paragraph goes to the standard error, and
/// nothing else changes.
pub(crate) fn report_section(plan: &AnyPlan, folder: &Path) -> String {
    let summary = match summary(folder) {
        Ok(s) => s,
        Err(e) => return no_video(&e),
    };
    let count = summary
        .get("per_trial")
        .and_then(serde_json::Value::as_array)
        .map_or(0, Vec::len);
    let trials: Vec<usize> = match plan.videos() {
        plan::Videos::None => return String::new(),
        plan::Videos::First => (0..count.min(1)).collect(),
        plan::Videos::All => (0..count).collect(),
    };
    let options = VideoOptions {
        fps: REPORT_FPS,
        ..VideoOptions::default()
    };
    let out = folder.join("videos");
    let rendered = std::fs::create_dir_all(&out)
        .with_context(|| format!("creating {}", out.display()))
        .and_then(|()| render_trials(plan, folder, &summary, &trials, &options, &out));
    let rendered = match rendered {
        Ok(r) => r,
        Err(e) => return no_video(&e),
    };
    let panes = match plan {
        AnyPlan::Tapping(_) => {
            "Left: the demonstration; right: HSOME's reproduction, on one clock."
        }
        AnyPlan::Swim(_) => "Left: HSOME; right: the CPG baseline from the same start.",
    };
    let mut md = format!(
        "## Videos\n\n{panes} Each trial was simulated again from this folder and checked \
         against summary.json; `hsome video <run-folder> --trial N` renders any other.\n\n"
    );
    for r in rendered {
        let name = |p: &Path| {
            p.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        };
        md.push_str(&format!(
            "### Trial {t}\n\n![trial {t}](videos/{gif})\n\n([MP4](videos/{mp4}), {s:.1} s, \
             {fps} frames/s; rendered in {took:.1} s)\n\n",
            t = r.trial,
            gif = name(&r.video.gif),
            mp4 = name(&r.video.mp4),
            s = r.video.seconds(),
            fps = r.video.fps,
            took = r.seconds,
        ));
    }
    md
}

/// The section, and the paragraph on the standard error, of a run without its video.
fn no_video(err: &anyhow::Error) -> String {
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
fn stem(out: &Path, trial: usize) -> PathBuf {
    out.join(format!("trial-{trial:02}"))
}

/// The sample of `times` in force at `t`: the last one at or before it (the first before
/// any).
pub(crate) fn at(times: &[f64], t: f64) -> usize {
    times.partition_point(|&s| s <= t + 1e-9).saturating_sub(1)
}

/// Copies an RGB pane of `pw` x `ph` into a frame `fw` wide at column `x0`.
fn blit(frame: &mut [u8], fw: usize, pane: &[u8], pw: usize, x0: usize) {
    for (y, row) in pane.chunks_exact(pw * 3).enumerate() {
        let start = (y * fw + x0) * 3;
        frame[start..start + pw * 3].copy_from_slice(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let (w, h) = (160u32, 120u32);
        let mut renderer = Renderer::new(world.model(), w, h, Decorations { contacts: true })?;
        let camera = tapping::camera(record.fingertip_position);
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
