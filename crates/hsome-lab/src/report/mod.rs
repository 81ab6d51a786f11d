//! What a run folder holds besides its numbers: the inputs as run, the figures, and
//! `report.md`. One file per experiment writes its summary, traces and report.

pub(crate) mod plots;
pub(crate) mod swim;
pub(crate) mod tapping;

use anyhow::{Context, Result};
use hsome_core::TrainingSet;
use std::fmt::Write as _;

use crate::demo_csv;
use crate::plan::Plan;
use crate::run_folder::RunFolder;
use plots::Figure;

/// The run folder's copy of the hierarchy configuration as run.
const HIERARCHY_FILE: &str = "hierarchy.toml";
/// The run folder's copy of the world's model.
const MODEL_FILE: &str = "model.xml";

/// The inputs as run, so that the folder runs again as it is (`hsome rerun`): the
/// scenario, naming the folder's copies of the hierarchy configuration (overrides applied)
/// and of the model; and the demonstrations.
pub(crate) fn write_inputs<E>(
    folder: &RunFolder,
    plan: &Plan<E>,
    demonstrations: &TrainingSet,
) -> Result<()> {
    folder.write(
        "scenario.toml",
        plan.self_contained(HIERARCHY_FILE, MODEL_FILE)?,
    )?;
    let hierarchy =
        toml::to_string_pretty(&plan.hierarchy).context("writing the hierarchy configuration")?;
    folder.write(HIERARCHY_FILE, hierarchy)?;
    let model = folder.path(MODEL_FILE);
    std::fs::copy(&plan.model, &model)
        .with_context(|| format!("copying {} to {}", plan.model.display(), model.display()))?;
    demo_csv::write(&folder.path("demonstrations.csv"), demonstrations)
}

/// Saves each figure as SVG and PNG and returns its section of `report.md`.
pub(crate) fn save_figures(folder: &RunFolder, figures: &[(String, Figure)]) -> Result<String> {
    let mut md = String::from("## Figures\n\n");
    for (stem, figure) in figures {
        figure.save(&folder.path(stem))?;
        let _ = writeln!(
            md,
            "### {}\n\n![{}]({stem}.png)\n\n([SVG]({stem}.svg))\n",
            figure.title, figure.title
        );
    }
    Ok(md)
}

/// Appends the videos `[report] videos` asks for to `report.md` (a section saying why there
/// are none where they cannot be made; nothing else of the run depends on them).
pub(crate) fn add_videos(folder: &RunFolder, plan: &crate::plan::AnyPlan) -> Result<()> {
    #[cfg(feature = "video")]
    let section = crate::video::report_section(plan, &folder.path(""));
    #[cfg(not(feature = "video"))]
    let section = match plan.videos() {
        crate::plan::Videos::None => return Ok(()),
        _ => {
            "## Videos\n\nNo video: this hsome was built without its `video` feature.\n".to_owned()
        }
    };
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

/// What a report writer hands back to the command that ran the experiment.
pub(crate) struct Written {
    /// The outcome table printed at the end (also in `report.md`).
    pub table: String,
    /// Whether the scenario's `[criteria]` were met.
    pub criteria_met: bool,
}
