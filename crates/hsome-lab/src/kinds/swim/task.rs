//! The swimming task in one place: what the salamander observes, what its demonstrations
//! reward, when a swim ends, and what counts as a success. The rest of the kind measures a
//! swim (`metrics.rs`) and runs it (`runner.rs`) by these rules.
//!
//! The reward: every demonstration is one chunk-long period of the CPG's swimming, reward 0
//! on each sample and 1.0 on its last (the paper's convention, III-D3, where
//! `sim_mujoco::demonstrator::SwimTeacher` cuts the chunks). The swim is endogenous: every
//! period the input primes anew (`RecallConfig::period`), and no goal ends it.

use sim_mujoco::Channel;

use super::metrics::{SwimMeasures, SwimTrialResult};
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

/// One trial judged: HSOME's swim against the CPG's from the same start, and against the
/// blind replays. It succeeds when HSOME covered at least `criteria.coverage_ratio` of the
/// pool's cells the CPG covered and swam at least `criteria.speed_ratio` of its speed, was
/// never stuck longer than `criteria.max_stuck`, and (with `criteria.contact_ratio`) touched
/// the walls at most that share as often as the better blind replay. The run meets its
/// criteria when at least `criteria.min_success` trials do.
pub(crate) fn judge(
    trial: usize,
    start: [f64; 3],
    [hsome, baseline, blind_clear, blind_random]: [SwimMeasures; 4],
    criteria: &SwimCriteria,
) -> SwimTrialResult {
    let coverage_ratio = hsome.coverage / baseline.coverage.max(1e-12);
    let speed_ratio = hsome.speed / baseline.speed.max(1e-12);
    let blind = blind_clear
        .contacts_per_minute
        .min(blind_random.contacts_per_minute);
    let avoids = criteria
        .contact_ratio
        .is_none_or(|r| hsome.contacts_per_minute <= r * blind);
    let success = coverage_ratio >= criteria.coverage_ratio
        && speed_ratio >= criteria.speed_ratio
        && hsome.longest_stuck <= criteria.max_stuck
        && avoids;
    SwimTrialResult {
        trial,
        start,
        hsome,
        baseline,
        blind_clear,
        blind_random,
        coverage_ratio,
        speed_ratio,
        success,
    }
}
