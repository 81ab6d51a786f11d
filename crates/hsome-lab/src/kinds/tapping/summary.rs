//! A tapping run's `summary.json`: one type that the run writes and that `hsome compare`,
//! `sweep`, `tune`, `video`, `view` and the figures read back, so a key has one spelling.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::Tapping;
use super::metrics::{Outcome, TrialResult};
use super::plan::{Reward, TappingCriteria, TappingPlan, Training};
use crate::kind::{Experiment, RunSummary, Tally};
use crate::plan::{Plan, Weights};
use hsome_core::{HistoricalMatch, RewardScope};
use sim_mujoco::demonstrator::TapRewards;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct TappingSummary {
    pub scenario: String,
    pub experiment: String,
    pub seed: u64,
    pub trials: usize,
    pub training: Training,
    pub weights: Weights,
    pub historical_match: HistoricalMatch,
    pub reward: Reward,
    pub connection_radius: f64,
    /// The rewards the demonstrations' samples carried (`[reward]`).
    pub demonstration_rewards: TapRewards,
    pub criteria: TappingCriteria,
    /// Trials that met the criteria.
    pub success: usize,
    pub criteria_met: bool,
    pub tap_counts: Vec<usize>,
    pub outcomes: BTreeMap<String, usize>,
    /// Trials by the number of taps they made (`"0"`, `"1"`, ... up to the most any trial
    /// or the criteria name), and `"diverged"`: in tap order, whatever the scenario asks for.
    pub outcomes_by_taps: ByTaps,
    /// Trials that tapped once and reached the rest pose, however long they took: the
    /// paper's count of single taps (V-A2), beside the criteria's stricter one.
    pub single_taps_reaching_rest: usize,
    /// Trials whose hierarchy's transitions offer a way past the demonstration's last tap
    /// (`graph_skips_a_tap`): where a reward-driven single tap can happen at all.
    pub graphs_skipping_a_tap: usize,
    /// Over the trials that reached the goal.
    pub mean_time_to_goal: Option<f64>,
    pub mean_demonstration_time_to_goal: Option<f64>,
    pub mean_distance_to_demonstration: Option<f64>,
    pub per_trial: Vec<TrialResult>,
}

impl TappingSummary {
    /// The summary of `results`, the trials of `plan`.
    pub(crate) fn of(plan: &Plan<TappingPlan>, results: &[TrialResult]) -> Self {
        let s = &plan.experiment;
        let success = results.iter().filter(|r| r.success).count();
        let mut outcomes: BTreeMap<String, usize> = Outcome::ALL
            .iter()
            .map(|o| (o.name().to_owned(), 0))
            .collect();
        for r in results {
            *outcomes.entry(r.outcome.name().to_owned()).or_default() += 1;
        }
        let reached: Vec<&TrialResult> = results.iter().filter(|r| r.reached_goal).collect();
        TappingSummary {
            scenario: plan.name.clone(),
            experiment: Tapping::NAME.to_owned(),
            seed: plan.seed,
            trials: s.trials,
            training: s.training,
            weights: s.recall.weights.into(),
            historical_match: s.recall.historical_match,
            reward: match s.recall.reward {
                RewardScope::Global => Reward::Global,
                RewardScope::Successors { .. } => Reward::Successors,
            },
            demonstration_rewards: super::task::rewards(s),
            connection_radius: match s.recall.reward {
                RewardScope::Global => 0.0,
                RewardScope::Successors { radius } => radius,
            },
            criteria: s.criteria.clone(),
            success,
            criteria_met: success >= s.criteria.min_success,
            tap_counts: results.iter().map(|r| r.taps).collect(),
            outcomes,
            outcomes_by_taps: ByTaps::count(results, s.criteria.taps),
            single_taps_reaching_rest: results
                .iter()
                .filter(|r| r.taps == 1 && r.reached_goal)
                .count(),
            graphs_skipping_a_tap: results.iter().filter(|r| r.graph_skips_a_tap).count(),
            mean_time_to_goal: mean(reached.iter().filter_map(|r| r.time_to_goal)),
            mean_demonstration_time_to_goal: mean(
                reached.iter().filter_map(|r| r.demonstration_time_to_goal),
            ),
            mean_distance_to_demonstration: mean(
                results.iter().map(|r| r.distance_to_demonstration),
            ),
            per_trial: results.to_vec(),
        }
    }
}

impl RunSummary for TappingSummary {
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

    fn outcomes(&self) -> Vec<(String, usize)> {
        self.outcomes.iter().map(|(k, &n)| (k.clone(), n)).collect()
    }

    fn tallies(&self) -> Vec<Tally> {
        let by = &self.outcomes_by_taps;
        let mut out: Vec<Tally> = by
            .by_taps
            .iter()
            .enumerate()
            .map(|(taps, &count)| Tally {
                order: taps,
                label: match taps {
                    1 => "trials with 1 tap".to_owned(),
                    n => format!("trials with {n} taps"),
                },
                count,
            })
            .collect();
        out.push(Tally {
            order: usize::MAX,
            label: "trials diverged".to_owned(),
            count: by.diverged,
        });
        out
    }

    fn to_json(&self) -> serde_json::Result<serde_json::Value> {
        serde_json::to_value(self)
    }
}

/// Trials counted by tap number, then the diverged ones; one JSON object whose keys keep
/// that order (`{"0": 0, "1": 3, "2": 17, "diverged": 0}`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ByTaps {
    /// `by_taps[n]`: trials that ended without diverging after `n` taps.
    pub by_taps: Vec<usize>,
    pub diverged: usize,
}

impl ByTaps {
    /// Every tap number from 0 to the most any trial made or `criteria_taps` has a row.
    fn count(results: &[TrialResult], criteria_taps: usize) -> Self {
        let most = results
            .iter()
            .map(|r| r.taps)
            .fold(criteria_taps, usize::max);
        let mut counts = Self {
            by_taps: vec![0; most + 1],
            diverged: 0,
        };
        for r in results {
            if r.outcome == Outcome::Diverged {
                counts.diverged += 1;
            } else {
                counts.by_taps[r.taps] += 1;
            }
        }
        counts
    }
}

impl Serialize for ByTaps {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap as _;
        let mut map = serializer.serialize_map(Some(self.by_taps.len() + 1))?;
        for (taps, n) in self.by_taps.iter().enumerate() {
            map.serialize_entry(&taps.to_string(), n)?;
        }
        map.serialize_entry("diverged", &self.diverged)?;
        map.end()
    }
}

impl<'de> Deserialize<'de> for ByTaps {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let map = BTreeMap::<String, usize>::deserialize(d)?;
        let mut by_taps = Vec::new();
        let mut diverged = None;
        for (key, n) in map {
            if key == "diverged" {
                diverged = Some(n);
                continue;
            }
            let taps: usize = key.parse().map_err(|_| {
                D::Error::custom(format!(
                    "`{key}` is not a number of taps (expected \"0\", \"1\", ... or \"diverged\")"
                ))
            })?;
            // A trial taps at most once per decision.
            if taps > super::plan::MAX_DECISIONS {
                return Err(D::Error::custom(format!(
                    "{taps} taps: more than a trial's decisions"
                )));
            }
            if by_taps.len() <= taps {
                by_taps.resize(taps + 1, 0);
            }
            by_taps[taps] = n;
        }
        Ok(ByTaps {
            by_taps,
            diverged: diverged.ok_or_else(|| D::Error::missing_field("diverged"))?,
        })
    }
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn tap_counts_read_back_in_tap_order() {
        let by = ByTaps {
            by_taps: vec![1, 0, 17, 0, 0, 0, 0, 0, 0, 0, 2],
            diverged: 1,
        };
        let text = serde_json::to_string(&by).unwrap();
        assert!(text.starts_with(r#"{"0":1,"1":0,"2":17"#), "{text}");
        assert!(text.ends_with(r#""10":2,"diverged":1}"#), "{text}");
        assert_eq!(serde_json::from_str::<ByTaps>(&text).unwrap(), by);
        let err = serde_json::from_str::<ByTaps>(r#"{"x":1,"diverged":0}"#).unwrap_err();
        assert!(err.to_string().contains("not a number of taps"), "{err}");
        let err = serde_json::from_str::<ByTaps>(r#"{"99999999999":1,"diverged":0}"#);
        assert!(err.is_err());
    }
}
