//! What a tapping trial achieved, measured from its trace and its demonstration: the taps
//! the skin felt, the pose the arm ended in, how long it took, and whether the reproduction
//! kept pace with the demonstration. (Taps are counted by `sim_mujoco::contact::EpisodeRule`,
//! which the demonstrator uses too.)

use hsome_core::Hierarchy;
use serde::{Deserialize, Serialize};
use sim_mujoco::closed_loop::LoopOutcome;
use sim_mujoco::demonstrator::TapDemonstration;
use std::ops::Range;

use super::plan::TappingPlan;
use super::task::{self, Achieved};
use super::trace::TraceRow;

/// How a trial ended, in the paper's terms (V-A2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    DoubleTap,
    SingleTap,
    NoContact,
    Other,
    Diverged,
}

impl Outcome {
    pub const ALL: [Outcome; 5] = [
        Outcome::DoubleTap,
        Outcome::SingleTap,
        Outcome::NoContact,
        Outcome::Other,
        Outcome::Diverged,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Outcome::DoubleTap => "double_tap",
            Outcome::SingleTap => "single_tap",
            Outcome::NoContact => "no_contact",
            Outcome::Other => "other",
            Outcome::Diverged => "diverged",
        }
    }

    /// The class of a trial that made `taps` skin contacts and did not diverge.
    pub(crate) fn of(taps: usize) -> Outcome {
        match taps {
            0 => Outcome::NoContact,
            1 => Outcome::SingleTap,
            2 => Outcome::DoubleTap,
            _ => Outcome::Other,
        }
    }
}

/// The measured result of one trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialResult {
    pub trial: usize,
    pub taps: usize,
    pub outcome: Outcome,
    /// All joints ended within the goal tolerance of the demonstration's rest pose.
    pub reached_goal: bool,
    /// Largest joint distance to the rest pose at the end, rad.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub rest_error: f64,
    /// Time from the start until the arm came within tolerance of rest for good, s.
    pub time_to_goal: Option<f64>,
    /// The same measure on the trial's demonstration.
    pub demonstration_time_to_goal: Option<f64>,
    /// A goal node (one that won a rewarded sample) won during the reproduction.
    pub goal_node_won: bool,
    pub decisions: usize,
    /// Mean joint distance (rad) between the reproduction and its demonstration, both
    /// resampled to the same number of points.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub distance_to_demonstration: f64,
    /// Time the producer's arm spent touching anything but the skin (the receiver's torso,
    /// head or other arm, the floor), s. The demonstrations never do.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub stray_contact_time: f64,
    /// Fraction of decisions whose winner encodes a step of the demonstration within
    /// [`LOCKSTEP_TOLERANCE`] of the decision's own number: 1 for a reproduction that keeps
    /// pace with its demonstration, less for one that jumps (a single tap must).
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub lockstep: f64,
    /// Where each skin contact of the trial's demonstration begins, in its samples (the
    /// hierarchy's steps): their offsets modulo D, D², ... decide which of the two taps'
    /// contexts line up in the windows of the historical match.
    pub demonstration_tap_steps: Vec<usize>,
    /// The hierarchy's transitions (`Hierarchy::successors`) lead from a node the
    /// demonstration visits between its last two taps' onsets straight to one it visits only
    /// after the last contact has ended: one edge past the last tap, where a reward-driven
    /// reproduction can skip it. Known before the reproduction runs.
    pub graph_skips_a_tap: bool,
    pub success: bool,
    /// Why the trial stopped early, if it did.
    pub error: Option<String>,
}

/// Scores one trial against the plan's criteria.
#[allow(clippy::too_many_arguments, reason = "one trial's every input, named")]
pub(crate) fn measure(
    plan: &TappingPlan,
    hierarchy: &Hierarchy,
    demo: &TapDemonstration,
    rows: &[TraceRow],
    steps: &[Vec<usize>],
    trial: usize,
    outcome: Option<LoopOutcome>,
    error: Option<String>,
) -> TrialResult {
    let skin: Vec<f64> = rows.iter().map(|r| r.skin).collect();
    let every = plan.teacher.sample_every;
    let tap_ranges: Vec<Range<usize>> = demo
        .contacts
        .iter()
        .map(|c| c.start.div_ceil(every)..c.end.div_ceil(every))
        .collect();
    let taps = plan.teacher.episodes.episodes(&skin).len();
    let tolerance = plan.criteria.goal_tolerance;
    let rest_error = rows
        .last()
        .map_or(f64::INFINITY, |r| joint_distance(&r.joints, &demo.rest));
    let reached_goal = error.is_none() && rest_error <= tolerance;
    let time_to_goal = settled_time(
        rows.iter().map(|r| (r.time, r.joints)),
        &demo.rest,
        tolerance,
    );
    let demonstration_time_to_goal = settled_time(
        demo.recording.iter().map(|r| (r.time, r.joints)),
        &demo.rest,
        tolerance,
    );
    let outcome_class = if error.is_some() {
        Outcome::Diverged
    } else {
        Outcome::of(taps)
    };
    let success = task::success(
        &plan.criteria,
        Achieved {
            completed: error.is_none(),
            taps,
            reached_goal,
            time_to_goal,
            demonstration_time_to_goal,
        },
    );
    let repro: Vec<[f64; 5]> = rows.iter().map(|r| r.joints).collect();
    let shown: Vec<[f64; 5]> = demo.recording.iter().map(|r| r.joints).collect();
    TrialResult {
        trial,
        taps,
        outcome: outcome_class,
        reached_goal,
        rest_error,
        time_to_goal,
        demonstration_time_to_goal,
        goal_node_won: outcome.is_some_and(|o| o.goal.is_some()),
        decisions: outcome.map_or(0, |o| o.decisions),
        distance_to_demonstration: resampled_distance(&repro, &shown, 200),
        lockstep: lockstep(rows, steps),
        demonstration_tap_steps: tap_ranges.iter().map(|t| t.start).collect(),
        graph_skips_a_tap: skips_a_tap(hierarchy, steps, &tap_ranges),
        stray_contact_time: rows
            .windows(2)
            .filter(|w| w[1].stray_contact)
            .fold(0.0, |t, w| t + (w[1].time - w[0].time)),
        success,
        error,
    }
}

/// See [`TrialResult::graph_skips_a_tap`]; `steps[node]` lists the demonstration steps
/// `node` encodes, `taps` each contact's samples.
fn skips_a_tap(h: &Hierarchy, steps: &[Vec<usize>], taps: &[Range<usize>]) -> bool {
    let [.., before, last] = taps else {
        return false;
    };
    h.occupied().iter().any(|&j| {
        steps[j]
            .iter()
            .any(|t| (before.start..last.start).contains(t))
            && h.successors(j).iter().any(|&k| {
                steps[k as usize]
                    .iter()
                    .min()
                    .is_some_and(|&first| first >= last.end)
            })
    })
}

/// Steps a decision may run ahead of or behind its demonstration and still count as in
/// step: the teacher's timing varies by ±12 %.
pub(crate) const LOCKSTEP_TOLERANCE: usize = 2;

/// See [`TrialResult::lockstep`]; `steps[node]` lists the demonstration steps `node` encodes.
fn lockstep(rows: &[TraceRow], steps: &[Vec<usize>]) -> f64 {
    let mut decisions = 0usize;
    let mut in_step = 0usize;
    let mut last = None;
    for r in rows {
        if last == Some(r.decision) {
            continue;
        }
        last = Some(r.decision);
        decisions += 1;
        let near = steps.get(r.node).is_some_and(|s| {
            s.iter()
                .any(|&t| t.abs_diff(r.decision) <= LOCKSTEP_TOLERANCE)
        });
        in_step += usize::from(near);
    }
    if decisions == 0 {
        0.0
    } else {
        in_step as f64 / decisions as f64
    }
}

/// Largest absolute joint difference, rad.
pub(crate) fn joint_distance(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The first time after which every later sample is within `tolerance` of `goal`.
fn settled_time(
    samples: impl DoubleEndedIterator<Item = (f64, [f64; 5])>,
    goal: &[f64; 5],
    tolerance: f64,
) -> Option<f64> {
    let mut settled = None;
    for (t, q) in samples.rev() {
        if joint_distance(&q, goal) > tolerance {
            break;
        }
        settled = Some(t);
    }
    settled
}

/// Mean over `n` evenly spaced phases of the largest joint difference between two paths
/// resampled to the same length (so a slower or faster reproduction is compared by shape).
fn resampled_distance(a: &[[f64; 5]], b: &[[f64; 5]], n: usize) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    let at =
        |p: &[[f64; 5]], u: f64| p[((u * (p.len() - 1) as f64).round() as usize).min(p.len() - 1)];
    (0..n)
        .map(|k| k as f64 / (n - 1) as f64)
        .map(|u| joint_distance(&at(a, u), &at(b, u)))
        .sum::<f64>()
        / n as f64
}
