//! A finished run folder (or a scenario) looked at again: `hsome plot` redraws its figures,
//! `hsome video` renders its trials, `hsome view` plays one in the viewer. Each reads the
//! run's own plan back through the registry and hands it to its kind.

use crate::{kinds, report};
use anyhow::{Result, bail};
use std::path::{Path, PathBuf};

/// `hsome plot`: redraws the run folder `folder`'s figures from its files into `out`
/// (default: the folder itself; another run's folder only with `force`); returns the
/// figures' files.
///
/// # Errors
/// If `folder` is not a run folder, or a file the figures need is missing or malformed.
pub fn plot(folder: &Path, out: Option<&Path>, force: bool) -> Result<Vec<PathBuf>> {
    crate::run_folder::check_finished(folder)?;
    let out = out.unwrap_or(folder);
    // Another run's figures would be replaced by this one's, under names that say nothing
    // of where they came from.
    let another_run = out.join("summary.json").is_file()
        && !crate::output::same_file(&out.join("summary.json"), &folder.join("summary.json"));
    if another_run && !force {
        bail!(
            "--out {}: another run's folder; its figures would be replaced by those of {} \
             (give --force to do so, or an --out of its own)",
            out.display(),
            folder.display()
        );
    }
    let mut files = report::save_report_figures(out, &kinds::figures(folder)?)?.1;
    // In place, report.html inlines the figures: it is written again with the new ones.
    if crate::output::same_file(out, folder) && folder.join("report.md").is_file() {
        report::html::write(folder)?;
        files.push(folder.join("report.html"));
    }
    Ok(files)
}

/// The plan of a run folder: its `scenario.toml` as run, which names the folder's own
/// copies of the hierarchy configuration and the model.
#[cfg(any(feature = "video", feature = "viewer"))]
fn run_plan(folder: &Path) -> Result<Box<dyn crate::kind::Scenario>> {
    crate::run_folder::check_finished(folder)?;
    let scenario = folder.join("scenario.toml");
    if !scenario.is_file() {
        bail!(
            "{} is not a finished run folder: it has no scenario.toml",
            folder.display()
        );
    }
    kinds::load(&scenario, &[])
}

/// Renders the chosen trials of the run in `folder` into `<folder>/videos/`.
#[cfg(feature = "video")]
pub fn render_run(
    folder: &Path,
    options: &crate::video::VideoOptions,
) -> Result<Vec<crate::video::Rendered>> {
    let plan = run_plan(folder)?;
    let count = kinds::summary(folder)?.trials();
    let trials: Vec<usize> = match options.trials {
        crate::video::Trials::All => (0..count).collect(),
        crate::video::Trials::One(n) if n < count => vec![n],
        crate::video::Trials::One(n) => bail!(
            "--trial {n}: the run in {} has trials 0 to {}",
            folder.display(),
            count.saturating_sub(1)
        ),
    };
    let out = folder.join("videos");
    anyhow::Context::with_context(std::fs::create_dir_all(&out), || {
        format!("creating {}", out.display())
    })?;
    plan.render(folder, &trials, options, &out)
}

/// Shows trial `options.trial` of `target` (a run folder, a scenario name or a scenario
/// file) in the viewer until the window is closed.
#[cfg(feature = "viewer")]
pub fn view(target: &str, options: &crate::view::ViewOptions) -> Result<crate::view::Shown> {
    let folder = Path::new(target);
    let from_run = folder.is_dir();
    let (plan, source) = if from_run {
        (run_plan(folder)?, format!("run {}", folder.display()))
    } else {
        let path = crate::plan::locate(target)?;
        let plan = kinds::load(&path, &[])?;
        (plan, format!("scenario {}", path.display()))
    };
    plan.view(from_run.then_some(folder), &source, options)
}
