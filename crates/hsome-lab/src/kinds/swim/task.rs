//! The swimming task in one place: what the salamander observes, what its demonstrations
//! reward, when a swim ends, and what counts as a success. The rest of the kind measures a
//! swim (`metrics.rs`) and runs it (`runner.rs`) by these rules.
//!
//! The reward: every demonstration is one chunk-long period of the CPG's swimming, reward 0
//! on each sample and 1.0 on its last (the paper's convention, III-D3, where
//! `sim_mujoco::demonstrator::SwimTeacher` cuts the chunks). The swim is endogenous: every
//! period the input primes anew (`RecallConfig::period`), and no goal ends it.

use sim_mujoco::Channel;

use super::metrics::SwimMeasures;
use super::plan::{SwimCriteria, SwimPlan};

/// What the salamander observes each control step (`[world] observation`): the paper's
/// difference of its two rangefinder eyes and the swimming-mode flag, or also the eyes'
/// mean (`sim_mujoco::salamander::Observation`).
pub(crate) fn observation(plan: &SwimPlan) -> &'static [Channel] {
    plan.observation.channels()
}

/// When a swim ends: after `reproduction.duration` seconds, in control steps of
/// `control_period` seconds; HSOME, the CPG and the blind replays swim equally long.
pub(crate) fn steps(plan: &SwimPlan, control_period: f64) -> usize {
    (plan.duration / control_period).round() as usize
}

/// HSOME's swim beside the CPG's from the same start, and the better of the two blind
/// replays' wall contacts per minute.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Judged {
    pub coverage_ratio: f64,
    pub speed_ratio: f64,
    pub blind_contacts_per_minute: f64,
}

impl Judged {
    /// HSOME's `hsome` against the CPG's `baseline` and the blind replays' `blind`.
    pub(crate) fn of(
        hsome: &SwimMeasures,
        baseline: &SwimMeasures,
        blind: [&SwimMeasures; 2],
    ) -> Self {
        Judged {
            coverage_ratio: hsome.coverage / baseline.coverage.max(1e-12),
            speed_ratio: hsome.speed / baseline.speed.max(1e-12),
            blind_contacts_per_minute: blind[0]
                .contacts_per_minute
                .min(blind[1].contacts_per_minute),
        }
    }
}

/// Whether a trial succeeded: HSOME covered at least `criteria.coverage_ratio` of the
/// pool's cells the CPG covered and swam at least `criteria.speed_ratio` of its speed, was
/// never stuck longer than `criteria.max_stuck`, and (with `criteria.contact_ratio`) touched
/// the walls at most that share as often as the better blind replay. The run meets its
/// criteria when at least `criteria.min_success` trials do.
pub(crate) fn success(criteria: &SwimCriteria, hsome: &SwimMeasures, j: Judged) -> bool {
    let avoids = criteria
        .contact_ratio
        .is_none_or(|r| hsome.contacts_per_minute <= r * j.blind_contacts_per_minute);
    j.coverage_ratio >= criteria.coverage_ratio
        && j.speed_ratio >= criteria.speed_ratio
        && hsome.longest_stuck <= criteria.max_stuck
        && avoids
}
