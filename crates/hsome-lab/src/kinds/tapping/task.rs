//! The tapping task in one place: what the producer observes, what its demonstrations
//! reward, when a reproduction ends, and what counts as a success. The rest of the kind
//! measures a trial (`metrics.rs`) and runs it (`runner.rs`) by these rules.

use sim_mujoco::Channel;
use sim_mujoco::closed_loop::LoopPlan;
use sim_mujoco::demonstrator::TapRewards;

use super::plan::{TappingCriteria, TappingPlan};

/// What the producer observes each control period: its five arm joints' angles, the
/// fingertip's touch reading and the receiver's skin (`sim_mujoco::tapping`'s observation).
pub(crate) const OBSERVATION: &[Channel] = &sim_mujoco::tapping::OBSERVATION;

/// The rewards the demonstrations' samples carry: the scenario's `[reward]`, `terminal` on a
/// demonstration's last sample (its goal) and `contact_end` on the first sample after each
/// skin contact ends (0, none, by default).
pub(crate) fn rewards(plan: &TappingPlan) -> TapRewards {
    plan.teacher.rewards
}

/// When a reproduction ends: once a goal node (one that won a sample carrying the terminal
/// reward) wins, after `reproduction.settle` more seconds so the arm arrives where it sends
/// it; otherwise after `reproduction.max_decisions` decisions, each held for `sample_every`
/// control periods of `control_period` seconds, the demonstrations' sampling.
pub(crate) fn episode(plan: &TappingPlan, control_period: f64) -> LoopPlan {
    let r = &plan.reproduction;
    LoopPlan {
        decisions: r.max_decisions,
        hold: plan.teacher.sample_every,
        pushes: r.push.clone(),
        goal: Some(rewards(plan).terminal),
        settle: (r.settle / control_period).round() as usize,
    }
}

/// What a trial achieved, as far as success depends on it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Achieved {
    /// The trial ran to its end (the simulation did not diverge).
    pub completed: bool,
    /// Skin contacts made, counted as the teacher counts its own.
    pub taps: usize,
    /// Every joint ended within `criteria.goal_tolerance` of the demonstration's rest pose.
    pub reached_goal: bool,
    /// When the arm came within that tolerance of rest for good, s; and its demonstration.
    pub time_to_goal: Option<f64>,
    pub demonstration_time_to_goal: Option<f64>,
}

/// Whether a trial succeeded: it ran to its end, made exactly `criteria.taps` skin
/// contacts, ended at rest, and (with `criteria.sooner_than_demonstration`, the single
/// tap's "reach a goal faster") got there sooner than its demonstration. The run meets its
/// criteria when at least `criteria.min_success` trials do.
pub(crate) fn success(criteria: &TappingCriteria, a: Achieved) -> bool {
    let sooner = !criteria.sooner_than_demonstration
        || matches!((a.time_to_goal, a.demonstration_time_to_goal), (Some(t), Some(d)) if t < d);
    a.completed && a.taps == criteria.taps && a.reached_goal && sooner
}
