//! A swim run's `summary.json`: one type that the run writes and that `hsome compare`,
//! `sweep`, `video`, `view` and the figures read back, so a key has one spelling.

use serde::{Deserialize, Serialize};

use super::Swim;
use super::metrics::SwimTrialResult;
use super::plan::{SwimCriteria, SwimPlan};
use crate::kind::{Experiment, RunSummary, Tally};
use crate::plan::{Plan, Weights};
use hsome_core::HistoricalMatch;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SwimSummary {
    pub scenario: String,
    pub experiment: String,
    pub seed: u64,
    pub trials: usize,
    pub weights: Weights,
    pub historical_match: HistoricalMatch,
    pub duration: f64,
    pub criteria: SwimCriteria,
    pub success: usize,
    pub criteria_met: bool,
    /// Initial observation of each selected chunk, sorted.
    pub chunk_observations: Vec<f64>,
    /// The bottom node each chunk's first sample wins, in the same order. Chunks that share
    /// a start node are one choice when a period begins: the input cannot pick between them.
    pub chunk_start_nodes: Vec<usize>,
    /// The pool floor, `[[x0, x1], [y0, y1]]`, m: where coverage is measured.
    pub pool: [[f64; 2]; 2],
    pub per_trial: Vec<SwimTrialResult>,
}

impl SwimSummary {
    /// The summary of `results`, the trials of `plan`, with what the training showed.
    pub(crate) fn of(
        plan: &Plan<SwimPlan>,
        results: &[SwimTrialResult],
        chunk_observations: Vec<f64>,
        chunk_start_nodes: Vec<usize>,
        pool: [[f64; 2]; 2],
    ) -> Self {
        let s = &plan.experiment;
        let success = results.iter().filter(|r| r.success).count();
        SwimSummary {
            scenario: plan.name.clone(),
            experiment: Swim::NAME.to_owned(),
            seed: plan.seed,
            trials: results.len(),
            weights: s.recall.weights.into(),
            historical_match: s.recall.historical_match,
            duration: s.duration,
            criteria: s.criteria.clone(),
            success,
            criteria_met: success >= s.criteria.min_success,
            chunk_observations,
            chunk_start_nodes,
            pool,
            per_trial: results.to_vec(),
        }
    }
}

impl RunSummary for SwimSummary {
    fn experiment(&self) -> &str {
        &self.experiment
    }

    fn trials(&self) -> usize {
        self.trials
    }

    fn success(&self) -> usize {
        self.success
    }

    fn criteria_met(&self) -> bool {
        self.criteria_met
    }

    fn weights(&self) -> Weights {
        self.weights
    }

    /// A swim has no outcome classes: a trial succeeds or does not.
    fn outcomes(&self) -> Vec<(String, usize)> {
        Vec::new()
    }

    fn tallies(&self) -> Vec<Tally> {
        Vec::new()
    }

    fn to_json(&self) -> serde_json::Result<serde_json::Value> {
        serde_json::to_value(self)
    }
}
