//! A LASA run's `summary.json`: one type that the run writes and that `hsome compare` and
//! the figures read back. Every number in it is a result of the run, the same whatever the
//! threads; the wall times of fitting and reproducing are in `timing.json`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::Lasa;
use super::metrics::Scores;
use super::plan::{LasaCriteria, LasaPlan};
use super::runner::Fold;
use super::task;
use crate::kind::{Experiment, RunSummary, Tally};
use crate::plan::{Plan, Weights};
use crate::report::stored::nan_if_null;
use hsome_core::HistoricalMatch;
use sim_mujoco::planar::Observation;

/// Means of one method's scores over a set of folds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Means {
    pub folds: usize,
    // Means over no folds are NaN, which JSON writes as null.
    #[serde(deserialize_with = "nan_if_null")]
    pub rmse: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub dtw: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub sea: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub goal_error: f64,
    /// The share of the folds that reached the goal.
    #[serde(deserialize_with = "nan_if_null")]
    pub reached: f64,
}

impl Means {
    fn of<'a>(scores: impl Iterator<Item = &'a Scores>) -> Means {
        let scores: Vec<&Scores> = scores.collect();
        let n = scores.len();
        let mean = |f: fn(&Scores) -> f64| {
            if n == 0 {
                f64::NAN
            } else {
                scores.iter().map(|s| f(s)).sum::<f64>() / n as f64
            }
        };
        Means {
            folds: n,
            rmse: mean(|s| s.rmse),
            dtw: mean(|s| s.dtw),
            sea: mean(|s| s.sea),
            goal_error: mean(|s| s.goal_error),
            reached: mean(|s| f64::from(u8::from(s.reached))),
        }
    }
}

/// One method's results: the means over every fold, over the judging shapes' and the
/// choosing shapes' apart, and per shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct MethodSummary {
    #[serde(flatten)]
    pub all: Means,
    pub judging: Means,
    pub choosing: Means,
    pub per_shape: BTreeMap<String, Means>,
}

/// One fold's scores, by method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FoldScores {
    pub shape: String,
    pub fold: usize,
    pub start: [f64; 2],
    pub scores: BTreeMap<String, Scores>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct LasaSummary {
    pub scenario: String,
    pub experiment: String,
    pub seed: u64,
    /// Folds: one per demonstration of every shape.
    pub trials: usize,
    pub weights: Weights,
    pub historical_match: HistoricalMatch,
    pub observation: Observation,
    pub decide_every: usize,
    pub start_offset: f64,
    pub criteria: LasaCriteria,
    /// Folds in which HSOME reached the goal.
    pub success: usize,
    pub criteria_met: bool,
    pub shapes: Vec<String>,
    /// The shapes the settings were chosen on; the others judge.
    pub choosing: Vec<String>,
    /// By method: `hsome`, `mean`, and the peers that ran.
    pub methods: BTreeMap<String, MethodSummary>,
    pub per_fold: Vec<FoldScores>,
}

impl LasaSummary {
    pub(crate) fn of(plan: &Plan<LasaPlan>, folds: &[Fold]) -> LasaSummary {
        let s = &plan.experiment;
        let per_fold: Vec<FoldScores> = folds
            .iter()
            .map(|f| FoldScores {
                shape: f.shape.clone(),
                fold: f.fold,
                start: f.start,
                scores: f
                    .methods
                    .iter()
                    .map(|m| (m.method.clone(), m.scores))
                    .collect(),
            })
            .collect();
        let names: std::collections::BTreeSet<&String> =
            per_fold.iter().flat_map(|f| f.scores.keys()).collect();
        let methods = names
            .into_iter()
            .map(|name| {
                let of = |keep: &dyn Fn(&FoldScores) -> bool| {
                    Means::of(
                        per_fold
                            .iter()
                            .filter(|f| keep(f))
                            .filter_map(|f| f.scores.get(name)),
                    )
                };
                let choosing = |f: &FoldScores| s.choosing.contains(&f.shape);
                let summary = MethodSummary {
                    all: of(&|_| true),
                    judging: of(&|f| !choosing(f)),
                    choosing: of(&choosing),
                    per_shape: s
                        .shapes
                        .iter()
                        .map(|shape| (shape.clone(), of(&|f| &f.shape == shape)))
                        .collect(),
                };
                (name.clone(), summary)
            })
            .collect();
        let success = per_fold
            .iter()
            .filter(|f| f.scores.get("hsome").is_some_and(|s| s.reached))
            .count();
        LasaSummary {
            scenario: plan.name.clone(),
            experiment: Lasa::NAME.to_owned(),
            seed: plan.seed,
            trials: per_fold.len(),
            weights: s.recall.weights.into(),
            historical_match: s.recall.historical_match,
            observation: s.observation,
            decide_every: s.decide_every,
            start_offset: s.start_offset,
            criteria: s.criteria.clone(),
            success,
            criteria_met: task::criteria_met(s, success),
            shapes: s.shapes.clone(),
            choosing: s.choosing.clone(),
            methods,
            per_fold,
        }
    }
}

impl RunSummary for LasaSummary {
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

    /// A fold reaches the goal or does not.
    fn outcomes(&self) -> Vec<(String, usize)> {
        Vec::new()
    }

    /// The folds every method reached the goal in, HSOME's being `success`.
    fn tallies(&self) -> Vec<Tally> {
        self.methods
            .iter()
            .filter(|(name, _)| name.as_str() != "hsome")
            .enumerate()
            .map(|(order, (name, m))| Tally {
                order,
                label: format!("{name} reached"),
                count: (m.all.reached * m.all.folds as f64).round() as usize,
            })
            .collect()
    }

    fn to_json(&self) -> serde_json::Result<serde_json::Value> {
        serde_json::to_value(self)
    }

    /// The methods' means over all, judging and choosing folds; not each fold's scores
    /// (182 folds of five methods: thousands of rows) nor each shape's.
    fn compared(&self) -> serde_json::Result<(serde_json::Value, &'static str)> {
        let mut json = self.to_json()?;
        if let Some(fields) = json.as_object_mut() {
            fields.remove("per_fold");
        }
        if let Some(methods) = json["methods"].as_object_mut() {
            for method in methods.values_mut() {
                if let Some(fields) = method.as_object_mut() {
                    fields.remove("per_shape");
                }
            }
        }
        Ok((
            json,
            "Each fold's and each shape's scores are left out (summary.json's `per_fold` and \
             `methods.<method>.per_shape`); the means over the folds are here.",
        ))
    }
}
