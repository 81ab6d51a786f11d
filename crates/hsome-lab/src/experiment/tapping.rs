//! The tactile-gesture experiments (paper IV-A, V-A): per trial, one demonstration by the
//! scripted teacher and one HSOME reproduction from close to its initial pose, measured by
//! the taps the skin felt and the pose the arm ended in.

use anyhow::{Context, Result, anyhow};
use hsome_core::{Hierarchy, Recall, RecallConfig, StepView, TrainingSet};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use sim_mujoco::World;
use sim_mujoco::closed_loop::{LoopObserver, LoopOutcome, LoopPlan, reproduce};
use sim_mujoco::demonstrator::TapDemonstration;
use sim_mujoco::noise::{ChannelNoise, Noisy};
use sim_mujoco::tapping::{
    ACTION_CHANNELS, OBSERVATION_CHANNELS, TappingPose, TappingTrial, TappingWorld,
};
use std::time::Instant;

use super::output::{Timing, load_model, training_set};
use super::progress::Progress;
use super::seeds::{Stream, derive};
use crate::scenario::{Loaded, TappingScenario, Training, selection_weights};

/// One control period of a reproduction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceRow {
    pub time: f64,
    /// The decision whose command is in force.
    pub decision: usize,
    /// What HSOME observed when it took that decision (with sensor noise).
    pub observation: Vec<f64>,
    pub command: [f64; 5],
    pub joints: [f64; 5],
    pub fingertip: f64,
    pub skin: f64,
    pub fingertip_position: [f64; 3],
    /// The producer's arm touched something other than the skin (`stray` in the trace).
    pub stray_contact: bool,
    pub node: usize,
    pub im: f64,
    pub hm: f64,
    pub dr: f64,
    pub ap: f64,
    /// The highest HM of any other candidate: the margin by which history chose the winner.
    pub hm_runner_up: f64,
    /// Winning node per level after the decision (-1 where a level has none yet).
    pub level_winners: Vec<i64>,
}

/// How a trial ended, in the paper's terms (V-A2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, PartialOrd, Ord)]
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

    fn of(taps: usize) -> Outcome {
        match taps {
            0 => Outcome::NoContact,
            1 => Outcome::SingleTap,
            2 => Outcome::DoubleTap,
            _ => Outcome::Other,
        }
    }
}

/// The measured result of one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialResult {
    pub trial: usize,
    pub taps: usize,
    pub outcome: Outcome,
    /// All joints ended within the goal tolerance of the demonstration's rest pose.
    pub reached_goal: bool,
    /// Largest joint distance to the rest pose at the end, rad.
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
    pub distance_to_demonstration: f64,
    /// Time the producer's arm spent touching anything but the skin (the receiver's torso,
    /// head or other arm, the floor), s. The demonstrations never do.
    pub stray_contact_time: f64,
    /// Fraction of decisions whose winner encodes a step of the demonstration within
    /// [`LOCKSTEP_TOLERANCE`] of the decision's own number: 1 for a reproduction that keeps
    /// pace with its demonstration, less for one that jumps (a single tap must).
    pub lockstep: f64,
    /// Where each skin contact of the trial's demonstration begins, in its samples (the
    /// hierarchy's steps): their offsets modulo D, D², ... decide which of the two taps'
    /// contexts line up in the windows of the historical match.
    pub demonstration_tap_steps: Vec<usize>,
    pub success: bool,
    /// Why the trial stopped early, if it did.
    pub error: Option<String>,
}

/// Everything a tapping run produced.
#[derive(Debug)]
pub struct TappingRun {
    pub demonstrations: Vec<TapDemonstration>,
    pub hierarchies: Vec<Hierarchy>,
    pub traces: Vec<Vec<TraceRow>>,
    /// Per trial, for every bottom node: the steps of the trial's demonstration it encodes.
    pub node_steps: Vec<Vec<Vec<usize>>>,
    pub results: Vec<TrialResult>,
    /// Every demonstration, as one training set (what `demonstrations.csv` holds).
    pub training: TrainingSet,
    pub timing: Timing,
}

/// Loads the scenario's world; a missing or malformed model is an error naming the file.
pub fn load_world(loaded: &Loaded<TappingScenario>) -> Result<(TappingWorld, f64)> {
    load_model(loaded, &loaded.scenario.world.model, TappingWorld::load)
}

/// Runs every phase of a tapping scenario in `world`.
pub fn run(
    loaded: &Loaded<TappingScenario>,
    world: &TappingWorld,
    load_seconds: f64,
    progress: &Progress,
) -> Result<TappingRun> {
    let s = &loaded.scenario;
    let mut timing = Timing {
        load: load_seconds,
        ..Timing::default()
    };

    let phase = Instant::now();
    let bar = progress.bar("demonstrate", s.trials);
    let demonstrations: Vec<TapDemonstration> = (0..s.trials)
        .into_par_iter()
        .map(|i| {
            let demo = s
                .demonstrator
                .demonstrate(world, derive(s.seed, Stream::Demonstration, i));
            bar.inc(1);
            demo.with_context(|| format!("demonstration {i}"))
        })
        .collect::<Result<_>>()?;
    bar.finish();
    timing.demonstrate = phase.elapsed().as_secs_f64();

    let phase = Instant::now();
    let set_of = |demos: Vec<hsome_core::Demonstration>| {
        training_set(&OBSERVATION_CHANNELS, &ACTION_CHANNELS, demos)
    };
    let training: Vec<Vec<usize>> = match s.training {
        Training::PerTrial => (0..s.trials).map(|i| vec![i]).collect(),
        Training::Pooled => vec![(0..s.trials).collect()],
    };
    let bar = progress.bar("train", training.len());
    let hierarchies: Vec<Hierarchy> = training
        .par_iter()
        .enumerate()
        .map(|(h, members)| {
            let set = set_of(
                members
                    .iter()
                    .map(|&i| demonstrations[i].demonstration.clone())
                    .collect(),
            )?;
            let mut config = loaded.hierarchy.clone();
            config.bottom.seed = derive(s.seed, Stream::Som, h);
            let trained = Hierarchy::train(&config, &set).with_context(|| {
                format!(
                    "training the hierarchy of {}",
                    loaded.hierarchy_path.display()
                )
            });
            bar.inc(1);
            trained
        })
        .collect::<Result<_>>()?;
    bar.finish();
    timing.train = phase.elapsed().as_secs_f64();

    let phase = Instant::now();
    let bar = progress.bar("reproduce", s.trials);
    let weights = selection_weights(&loaded.file, s.reproduction.weights)?;
    let reproductions: Vec<Reproduction> = (0..s.trials)
        .into_par_iter()
        .map(|i| {
            let hierarchy = &hierarchies[if s.training == Training::Pooled { 0 } else { i }];
            let out = reproduce_trial(s, world, hierarchy, weights, &demonstrations[i], i);
            bar.inc(1);
            out
        })
        .collect::<Result<_>>()?;
    bar.finish();
    timing.reproduce = phase.elapsed().as_secs_f64();

    let mut traces = Vec::with_capacity(s.trials);
    let mut node_steps = Vec::with_capacity(s.trials);
    let mut results = Vec::with_capacity(s.trials);
    for (trace, steps, result, outcome) in reproductions {
        if let Some(o) = outcome {
            timing.hsome_decisions += o.decide_seconds;
            timing.physics += o.physics_seconds;
            timing.decisions += o.decisions;
        }
        traces.push(trace);
        node_steps.push(steps);
        results.push(result);
    }
    let training = set_of(
        demonstrations
            .iter()
            .map(|d| d.demonstration.clone())
            .collect(),
    )?;
    Ok(TappingRun {
        demonstrations,
        hierarchies,
        traces,
        node_steps,
        results,
        training,
        timing,
    })
}

/// One trial's trace, its node-to-demonstration-steps map, result and loop timing.
type Reproduction = (
    Vec<TraceRow>,
    Vec<Vec<usize>>,
    TrialResult,
    Option<LoopOutcome>,
);

fn reproduce_trial(
    s: &TappingScenario,
    world: &TappingWorld,
    hierarchy: &Hierarchy,
    weights: hsome_core::SelectionWeights,
    demo: &TapDemonstration,
    trial: usize,
) -> Result<Reproduction> {
    let r = &s.reproduction;
    let mut rng = ChaCha8Rng::seed_from_u64(derive(s.seed, Stream::Start, trial));
    let start: Vec<f64> = demo.recording[0]
        .joints
        .iter()
        .map(|q| q + r.start_jitter * rng.random_range(-1.0..=1.0))
        .collect();
    let mut arm = world.trial(TappingPose::Start);
    arm.set_joints(&start)?;
    let noise: Vec<ChannelNoise> = (0..OBSERVATION_CHANNELS.len())
        .map(|c| {
            let pressure = c >= ACTION_CHANNELS.len();
            ChannelNoise {
                sd: if pressure {
                    r.pressure_noise
                } else {
                    r.angle_noise
                },
                non_negative: pressure,
            }
        })
        .collect();
    let mut noisy = Noisy::new(arm, &noise, derive(s.seed, Stream::SensorNoise, trial))?;
    let config = RecallConfig {
        recovery: r.recovery,
        historical_match: r.historical_match,
        ..RecallConfig::new(weights)
    };
    let mut recall = Recall::new(hierarchy, config)?;
    let dt = noisy.control_period();
    let plan = LoopPlan {
        decisions: r.max_decisions,
        hold: s.demonstrator.sample_every,
        pushes: r.push.clone(),
        stop_at_goal: true,
        settle: (r.settle / dt).round() as usize,
    };
    let mut log = TraceLog::default();
    let outcome = reproduce(&mut noisy, &mut recall, &plan, &mut log);
    let (outcome, error) = match outcome {
        Ok(o) => (Some(o), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let steps = hierarchy.encoded_steps(&demo.demonstration)?;
    let result = measure(s, demo, &log.rows, &steps, trial, outcome, error);
    Ok((log.rows, steps, result, outcome))
}

/// Records a reproduction, one row per control period.
#[derive(Debug, Default)]
struct TraceLog {
    rows: Vec<TraceRow>,
    decision: Option<TraceRow>,
    decisions: usize,
}

impl LoopObserver<Noisy<TappingTrial<'_>>> for TraceLog {
    fn decided(&mut self, _: &Noisy<TappingTrial<'_>>, observation: &[f64], step: &StepView<'_>) {
        let mut command = [0.0; 5];
        command.copy_from_slice(step.command);
        self.decision = Some(TraceRow {
            time: 0.0,
            decision: self.decisions,
            observation: observation.to_vec(),
            command,
            joints: [0.0; 5],
            fingertip: 0.0,
            skin: 0.0,
            fingertip_position: [0.0; 3],
            stray_contact: false,
            node: step.winner,
            im: step.input_match,
            hm: step.historical_match,
            dr: step.discounted_reward,
            ap: step.activation_potential,
            hm_runner_up: 0.0,
            level_winners: step
                .level_winners
                .iter()
                .map(|w| w.map_or(-1, |n| n as i64))
                .collect(),
        });
        self.decisions += 1;
    }

    fn recalled(&mut self, recall: &Recall<'_>) {
        if let (Some(row), Some(step)) = (self.decision.as_mut(), recall.last_step()) {
            let hm = recall.historical_match();
            row.hm_runner_up = recall
                .hierarchy()
                .occupied()
                .iter()
                .filter(|&&j| j != step.winner)
                .map(|&j| hm[j])
                .fold(0.0, f64::max);
        }
    }

    fn advanced(&mut self, world: &Noisy<TappingTrial<'_>>) {
        let Some(template) = &self.decision else {
            return;
        };
        let arm = world.inner();
        let mut row = template.clone();
        row.time = arm.time();
        row.joints = arm.joint_angles();
        row.fingertip = arm.fingertip_pressure();
        row.skin = arm.skin_pressure();
        row.fingertip_position = arm.fingertip_position();
        row.stray_contact = arm.stray_contact().is_some();
        self.rows.push(row);
    }
}

fn measure(
    s: &TappingScenario,
    demo: &TapDemonstration,
    rows: &[TraceRow],
    steps: &[Vec<usize>],
    trial: usize,
    outcome: Option<LoopOutcome>,
    error: Option<String>,
) -> TrialResult {
    let skin: Vec<f64> = rows.iter().map(|r| r.skin).collect();
    let taps = s.demonstrator.episodes.episodes(&skin).len();
    let tolerance = s.criteria.goal_tolerance;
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
    let sooner = !s.criteria.sooner_than_demonstration
        || matches!((time_to_goal, demonstration_time_to_goal), (Some(a), Some(b)) if a < b);
    let success = error.is_none() && taps == s.criteria.taps && reached_goal && sooner;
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
        demonstration_tap_steps: demo
            .contacts
            .iter()
            .map(|c| c.start.div_ceil(s.demonstrator.sample_every))
            .collect(),
        stray_contact_time: rows
            .windows(2)
            .filter(|w| w[1].stray_contact)
            .fold(0.0, |t, w| t + (w[1].time - w[0].time)),
        success,
        error,
    }
}

/// Steps a decision may run ahead of or behind its demonstration and still count as in
/// step: the teacher's timing varies by ±12 %.
pub const LOCKSTEP_TOLERANCE: usize = 2;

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
pub fn joint_distance(a: &[f64; 5], b: &[f64; 5]) -> f64 {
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

/// Checks that a run's trials could be scored (used by the summary).
pub fn success_count(results: &[TrialResult]) -> usize {
    results.iter().filter(|r| r.success).count()
}

/// The error of the first diverged trial, for messages.
pub fn first_error(results: &[TrialResult]) -> Option<anyhow::Error> {
    results
        .iter()
        .find_map(|r| r.error.as_ref().map(|e| anyhow!("trial {}: {e}", r.trial)))
}
