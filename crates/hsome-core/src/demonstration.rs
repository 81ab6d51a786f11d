//! Demonstrations and the training set that carries their channel names.

use serde::{Deserialize, Serialize};

use crate::error::HsomeError;

/// One `<observation, action, reward>` triplet (paper III-C1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// What the robot observes at this step.
    pub observation: Vec<f64>,
    /// What it commands at this step.
    pub action: Vec<f64>,
    /// The reward it receives at this step.
    pub reward: f64,
}

/// A temporally ordered sequence of samples.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Demonstration {
    /// The samples, oldest first.
    pub samples: Vec<Sample>,
}

impl Demonstration {
    /// A demonstration of the given samples.
    pub fn new(samples: Vec<Sample>) -> Demonstration {
        Demonstration { samples }
    }

    /// A demonstration with the paper's reward convention: reward 0 on every step and 1.0 on
    /// the last (III-D3). `observations` and `actions` must have the same length.
    pub fn with_final_reward(
        observations: Vec<Vec<f64>>,
        actions: Vec<Vec<f64>>,
    ) -> Result<Demonstration, HsomeError> {
        if observations.len() != actions.len() {
            return Err(HsomeError::TrainingSet(format!(
                "{} observations but {} actions",
                observations.len(),
                actions.len()
            )));
        }
        let n = observations.len();
        Ok(Demonstration {
            samples: observations
                .into_iter()
                .zip(actions)
                .enumerate()
                .map(|(t, (observation, action))| Sample {
                    observation,
                    action,
                    reward: if t + 1 == n { 1.0 } else { 0.0 },
                })
                .collect(),
        })
    }

    /// Appends one sample.
    pub fn push(&mut self, observation: Vec<f64>, action: Vec<f64>, reward: f64) {
        self.samples.push(Sample {
            observation,
            action,
            reward,
        });
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}

/// Demonstrations plus the names of their observation and action channels, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingSet {
    observation_names: Vec<String>,
    action_names: Vec<String>,
    demonstrations: Vec<Demonstration>,
}

impl TrainingSet {
    /// Checks that there is at least one demonstration, none is empty, every sample has one
    /// value per named channel and every value is finite; channel names must be non-empty
    /// and unique within observations and within actions.
    pub fn new(
        observation_names: Vec<String>,
        action_names: Vec<String>,
        demonstrations: Vec<Demonstration>,
    ) -> Result<TrainingSet, HsomeError> {
        check_names("observation", &observation_names)?;
        check_names("action", &action_names)?;
        if observation_names.is_empty() {
            return Err(HsomeError::TrainingSet(
                "at least one observation channel is needed (the input match compares observations)"
                    .into(),
            ));
        }
        if demonstrations.is_empty() {
            return Err(HsomeError::TrainingSet(
                "at least one demonstration is needed".into(),
            ));
        }
        let (no, na) = (observation_names.len(), action_names.len());
        for (i, demo) in demonstrations.iter().enumerate() {
            if demo.is_empty() {
                return Err(HsomeError::Demonstration {
                    demo: i,
                    step: None,
                    message: "is empty".into(),
                });
            }
            for (t, s) in demo.samples.iter().enumerate() {
                let bad = |message: String| HsomeError::Demonstration {
                    demo: i,
                    step: Some(t),
                    message,
                };
                if s.observation.len() != no {
                    return Err(bad(format!(
                        "has {} observation values, but {no} observation channels are named",
                        s.observation.len()
                    )));
                }
                if s.action.len() != na {
                    return Err(bad(format!(
                        "has {} action values, but {na} action channels are named",
                        s.action.len()
                    )));
                }
                if let Some(k) = s.observation.iter().position(|v| !v.is_finite()) {
                    return Err(bad(format!(
                        "observation `{}` is not finite ({})",
                        observation_names[k], s.observation[k]
                    )));
                }
                if let Some(k) = s.action.iter().position(|v| !v.is_finite()) {
                    return Err(bad(format!(
                        "action `{}` is not finite ({})",
                        action_names[k], s.action[k]
                    )));
                }
                if !s.reward.is_finite() {
                    return Err(bad(format!("reward is not finite ({})", s.reward)));
                }
            }
        }
        Ok(TrainingSet {
            observation_names,
            action_names,
            demonstrations,
        })
    }

    /// Names of the observation channels.
    pub fn observation_names(&self) -> &[String] {
        &self.observation_names
    }

    /// Names of the action channels.
    pub fn action_names(&self) -> &[String] {
        &self.action_names
    }

    /// The demonstrations.
    pub fn demonstrations(&self) -> &[Demonstration] {
        &self.demonstrations
    }

    /// Length of the longest demonstration.
    pub fn longest(&self) -> usize {
        self.demonstrations
            .iter()
            .map(Demonstration::len)
            .max()
            .unwrap_or(0)
    }
}

pub(crate) fn check_names(kind: &str, names: &[String]) -> Result<(), HsomeError> {
    // A set, not a scan of the names before: linear in the channels, however many a file has.
    let mut seen = std::collections::HashSet::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        if name.trim().is_empty() {
            return Err(HsomeError::TrainingSet(format!(
                "{kind} channel {i} has an empty name"
            )));
        }
        if !seen.insert(name.as_str()) {
            return Err(HsomeError::TrainingSet(format!(
                "{kind} channel name `{name}` is used twice"
            )));
        }
    }
    Ok(())
}
