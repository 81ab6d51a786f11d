//! What every run folder holds, whichever the experiment: its inputs as run, the timing of
//! its phases, and its figures with their section of `report.md`.

use anyhow::{Context, Result};
use hsome_core::{Demonstration, TrainingSet};
use serde::Serialize;
use std::fmt::Write as _;

use crate::config_file::relative_to;
use crate::demo_csv;
use crate::plots::Figure;
use crate::run_folder::RunFolder;
use crate::scenario::Loaded;
use sim_mujoco::SimError;
use std::path::Path;
use std::time::Instant;

/// Loads the MJCF file `model` (relative to the scenario file) with `load`, timing it.
pub fn load_model<S, W>(
    loaded: &Loaded<S>,
    model: &str,
    load: impl Fn(&Path) -> Result<W, SimError>,
) -> Result<(W, f64)> {
    let started = Instant::now();
    let path = relative_to(&loaded.file.path, model);
    let world = load(&path)
        .with_context(|| format!("{}: key `world.model`", loaded.file.path.display()))?;
    Ok((world, started.elapsed().as_secs_f64()))
}

/// A training set on a world's channel names.
pub fn training_set(
    observations: &[&str],
    actions: &[&str],
    demos: Vec<Demonstration>,
) -> Result<TrainingSet> {
    let names = |c: &[&str]| c.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>();
    Ok(TrainingSet::new(
        names(observations),
        names(actions),
        demos,
    )?)
}

/// The scenario and hierarchy configuration as run, and the demonstrations.
pub fn write_inputs<S>(
    folder: &RunFolder,
    loaded: &Loaded<S>,
    demonstrations: &TrainingSet,
) -> Result<()> {
    folder.write("scenario.toml", &loaded.file.text)?;
    let hierarchy =
        toml::to_string_pretty(&loaded.hierarchy).context("writing the hierarchy configuration")?;
    folder.write("hierarchy.toml", hierarchy)?;
    demo_csv::write(&folder.path("demonstrations.csv"), demonstrations)
}

/// Wall time per phase, s.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timing {
    pub load: f64,
    pub demonstrate: f64,
    pub train: f64,
    pub reproduce: f64,
    /// Summed over trials (so it can exceed `reproduce` with several threads).
    pub hsome_decisions: f64,
    pub physics: f64,
    pub decisions: usize,
}

impl Timing {
    /// HSOME's mean decision time, µs.
    pub fn mean_decision_us(&self) -> f64 {
        1e6 * self.hsome_decisions / self.decisions.max(1) as f64
    }

    /// HSOME's share of the time spent in the closed loops.
    pub fn decision_share(&self) -> f64 {
        self.hsome_decisions / (self.hsome_decisions + self.physics).max(1e-12)
    }

    /// `timing.json`.
    pub fn write(&self, folder: &RunFolder, threads: usize, simulated_seconds: f64) -> Result<()> {
        #[derive(Serialize)]
        struct File<'a> {
            threads: usize,
            seconds: &'a Timing,
            mean_decision_us: f64,
            decision_share: f64,
            /// Simulated seconds of reproduction per wall-clock second of that phase.
            real_time_factor: f64,
        }
        let file = File {
            threads,
            seconds: self,
            mean_decision_us: self.mean_decision_us(),
            decision_share: self.decision_share(),
            real_time_factor: simulated_seconds / self.reproduce.max(1e-12),
        };
        folder.write("timing.json", serde_json::to_string_pretty(&file)? + "\n")?;
        Ok(())
    }

    /// The timing paragraph of `report.md`.
    pub fn markdown(&self, threads: usize) -> String {
        format!(
            "## Timing\n\nload {:.2} s, demonstrate {:.2} s, train {:.2} s, reproduce {:.2} s on {threads} threads; \
             HSOME decisions took {:.1} µs each on average, {:.1} % of the closed loops' time (the rest is physics).\n",
            self.load,
            self.demonstrate,
            self.train,
            self.reproduce,
            self.mean_decision_us(),
            100.0 * self.decision_share()
        )
    }
}

/// Saves each figure as SVG and PNG and returns its section of `report.md`.
pub fn save_figures(folder: &RunFolder, figures: &[(String, Figure)]) -> Result<String> {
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
