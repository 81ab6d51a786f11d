//! `hsome experiment`: one scenario end to end. The plan is checked and the world loaded
//! before any folder exists; then the experiment's runner demonstrates, trains and
//! reproduces, its report writes the run folder, and the folder is renamed into place only
//! when everything is written.

pub use crate::runner::progress;

use crate::kind::Scenario;
use crate::kinds;
use crate::plan::{self, Override};
use crate::provenance::Provenance;
use crate::run_folder::RunFolder;
use anyhow::{Context, Result};
use progress::Progress;
use std::path::{Path, PathBuf};

/// What `hsome experiment` was asked to do.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// A scenario name (looked up in `scenarios/`) or a path.
    pub scenario: String,
    /// `--set` overrides, `--trials` and `--seed` included.
    pub overrides: Vec<Override>,
    /// The run folder; by default `<runs>/<scenario>/<timestamp>`.
    pub out: Option<PathBuf>,
    /// Where timestamped run folders go.
    pub runs: PathBuf,
    /// Worker threads for trials (default: rayon's choice, one per core).
    pub threads: Option<usize>,
    pub progress: Progress,
}

/// A finished run.
#[derive(Debug)]
pub struct Finished {
    pub folder: PathBuf,
    /// The outcome table printed at the end.
    pub table: String,
    /// Whether the scenario's `[criteria]` were met.
    pub criteria_met: bool,
}

/// Runs a scenario and writes its run folder.
pub fn run(options: &RunOptions) -> Result<Finished> {
    if let Some(out) = &options.out {
        RunFolder::check(out)?;
    }
    let path = plan::locate(&options.scenario)?;
    // Everything that can be wrong with the input is found before a folder exists.
    let plan = kinds::load(&path, &options.overrides)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("starting the worker threads")?;
    // The model is read and checked before any folder exists too.
    let prepared = plan.prepare()?;
    let folder = match &options.out {
        Some(out) => RunFolder::create(out)?,
        None => RunFolder::create_timestamped(&options.runs, plan.name())?,
    };
    let threads = pool.current_num_threads();
    let result = write_provenance(&folder, threads)
        .and_then(|()| pool.install(|| prepared.run(&folder, &options.progress, threads)));
    // Videos of the trials `[report] videos` names; where none can be made, report.md says
    // why and the run is complete without them.
    let result = result.and_then(|written| add_videos(&folder, &*plan).map(|()| written));
    // The report as one page a browser opens offline, once report.md is complete.
    let result =
        result.and_then(|written| crate::report::html::write(&folder.path("")).map(|()| written));
    let (folder, written) = folder.conclude(result)?;
    Ok(Finished {
        folder,
        table: written.table,
        criteria_met: written.criteria_met,
    })
}

/// Appends the videos `[report] videos` asks for to `report.md` (a section saying why there
/// are none where they cannot be made; nothing else of the run depends on them).
fn add_videos(folder: &RunFolder, plan: &dyn Scenario) -> Result<()> {
    let section = videos_section(plan, &folder.path(""))?;
    if section.is_empty() {
        return Ok(());
    }
    let path = folder.path("report.md");
    let mut report =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    report.push('\n');
    report.push_str(&section);
    folder.write("report.md", report)?;
    Ok(())
}

#[cfg(not(feature = "video"))]
fn videos_section(plan: &dyn Scenario, _: &Path) -> Result<String> {
    Ok(match plan.videos() {
        plan::Videos::None => String::new(),
        _ => {
            "## Videos\n\nNo video: this hsome was built without its `video` feature.\n".to_owned()
        }
    })
}

/// The `report.md` section of the videos `plan`'s `[report] videos` asks for, rendered into
/// `<folder>/videos/` (the run just written there); empty for none. Where this machine
/// cannot render (no OpenGL context), the section says why, the same paragraph goes to the
/// standard error, and the run is complete without videos; any other failure (a file that
/// cannot be written, a trial that does not simulate again as measured) is the run's error.
#[cfg(feature = "video")]
fn videos_section(plan: &dyn Scenario, folder: &Path) -> Result<String> {
    use crate::video::{REPORT_FPS, VideoOptions, cannot_render, no_video};
    let count = kinds::summary(folder)?.trials();
    let trials: Vec<usize> = match plan.videos() {
        plan::Videos::None => return Ok(String::new()),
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
        .and_then(|()| plan.render(folder, &trials, &options, &out));
    let rendered = match rendered {
        Ok(r) => r,
        Err(e) if cannot_render(&e) => return Ok(no_video(&e)),
        Err(e) => return Err(e.context("making the videos `[report] videos` asks for")),
    };
    let panes = plan.panes();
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
    Ok(md)
}

fn write_provenance(folder: &RunFolder, threads: usize) -> Result<()> {
    let text = serde_json::to_string_pretty(&Provenance::now(threads))
        .context("writing provenance.json")?;
    folder.write("provenance.json", text + "\n").map(|_| ())
}

/// What `hsome rerun` found: the new run, and whether its `summary.json` equals the
/// original's byte for byte.
#[derive(Debug)]
pub struct Rerun {
    pub finished: Finished,
    /// The first line where the two `summary.json` differ (line number, original, rerun),
    /// or `None` when they are identical.
    pub difference: Option<(usize, String, String)>,
}

/// Runs a finished run folder's own `scenario.toml` again, into `options.out` (or a new
/// timestamped folder), and compares the two `summary.json`.
pub fn rerun(folder: &Path, options: &RunOptions) -> Result<Rerun> {
    crate::run_folder::check_finished(folder)?;
    let scenario = folder.join("scenario.toml");
    let summary = folder.join("summary.json");
    for (file, what) in [(&scenario, "its scenario"), (&summary, "its summary")] {
        if !file.is_file() {
            anyhow::bail!(
                "{}: not a finished run folder ({} {} is missing)",
                folder.display(),
                what,
                file.display()
            );
        }
    }
    let original = crate::input::read_text(&summary, "its summary", crate::input::MAX_TEXT_BYTES)?;
    let finished = run(&RunOptions {
        scenario: scenario.display().to_string(),
        ..options.clone()
    })?;
    let again_path = finished.folder.join("summary.json");
    let again = std::fs::read_to_string(&again_path)
        .with_context(|| format!("reading {}", again_path.display()))?;
    Ok(Rerun {
        difference: first_difference(&original, &again),
        finished,
    })
}

/// The first line (1-based) where two texts differ, with both lines; a missing line is "".
fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    if a == b {
        return None;
    }
    let (mut left, mut right) = (a.lines(), b.lines());
    (1..).find_map(|n| match (left.next(), right.next()) {
        (None, None) => Some((n, String::new(), "(only line endings differ)".to_owned())),
        (l, r) if l != r => Some((
            n,
            l.unwrap_or_default().to_owned(),
            r.unwrap_or_default().to_owned(),
        )),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::first_difference;

    #[test]
    fn the_first_differing_line_is_found() {
        assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
        assert_eq!(
            first_difference("a\nb\nc", "a\nx\nc"),
            Some((2, "b".into(), "x".into()))
        );
        assert_eq!(
            first_difference("a\n", "a\nb\n"),
            Some((2, String::new(), "b".into()))
        );
    }
}
