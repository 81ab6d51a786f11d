//! Wall time per phase of a run, with HSOME's share of the closed loops: `timing.json` and
//! the timing paragraph of `report.md`. Never part of `summary.json`, which holds only
//! results and is deterministic.

use anyhow::Result;
use serde::Serialize;
use std::time::Instant;

use super::progress::{Bar, Progress};
use crate::run_folder::RunFolder;

/// The timed phases of a run, in order (loading the world is timed where it happens).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Phase {
    Demonstrate,
    Train,
    Reproduce,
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
    /// Runs `work` as `phase` under a progress bar labelled `label` of `len` steps (the work
    /// ticks it), and records its wall time.
    pub(crate) fn phase<T>(
        &mut self,
        phase: Phase,
        progress: &Progress,
        (label, len): (&str, usize),
        work: impl FnOnce(&Bar) -> Result<T>,
    ) -> Result<T> {
        let started = Instant::now();
        let bar = progress.bar(label, len);
        let out = work(&bar)?;
        bar.finish();
        let slot = match phase {
            Phase::Demonstrate => &mut self.demonstrate,
            Phase::Train => &mut self.train,
            Phase::Reproduce => &mut self.reproduce,
        };
        *slot = started.elapsed().as_secs_f64();
        Ok(out)
    }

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
