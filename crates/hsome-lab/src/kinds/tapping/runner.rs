//! The tactile-gesture experiments (paper IV-A, V-A): per trial, one demonstration by the
//! scripted teacher and one HSOME reproduction from close to its initial pose, measured by
//! the taps the skin felt and the pose the arm ended in.

use super::task::{self, OBSERVATION};
use anyhow::{Context, Result};
use hsome_core::{Hierarchy, Recall, RecallConfig, StepView, TrainingSet};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use sim_mujoco::World;
use sim_mujoco::closed_loop::{LoopObserver, LoopOutcome, reproduce};
use sim_mujoco::demonstrator::TapDemonstration;
use sim_mujoco::noise::Noisy;
use sim_mujoco::tapping::{ACTION_CHANNELS, TappingPose, TappingTrial, TappingWorld};

use super::metrics::{TrialResult, measure};
use super::plan::{TappingPlan, Training};
use super::trace::TraceRow;
use crate::plan::Plan;
use crate::runner::progress::Progress;
use crate::runner::seeds::{Stream, derive};
use crate::runner::timing::Phase::{Demonstrate, Reproduce, Train};
use crate::runner::timing::Timing;
use crate::runner::{load_world, training_set};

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

/// Loads the plan's world; a missing or malformed model is an error naming the file.
pub fn load(plan: &Plan<TappingPlan>) -> Result<(TappingWorld, f64)> {
    load_world(plan, TappingWorld::load)
}

/// What a tapping run teaches before any reproduction: it does not depend on the selection
/// weights or any other reproduction setting, so a tuner teaches once per seed.
#[derive(Debug)]
pub struct Taught {
    pub demonstrations: Vec<TapDemonstration>,
    /// One per trial, or one shared by all (pooled training).
    pub hierarchies: Vec<Hierarchy>,
}

impl Taught {
    /// The hierarchy trial `i` reproduces with.
    fn hierarchy(&self, i: usize) -> &Hierarchy {
        &self.hierarchies[if self.hierarchies.len() == 1 { 0 } else { i }]
    }
}

/// Records the plan's demonstrations and trains its hierarchies, timing both phases.
pub fn teach(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    timing: &mut Timing,
    progress: &Progress,
) -> Result<Taught> {
    let t = &plan.experiment;
    let demonstrations: Vec<TapDemonstration> =
        timing.phase(Demonstrate, progress, ("demonstrate", t.trials), |bar| {
            (0..t.trials)
                .into_par_iter()
                .map(|i| {
                    let demo = t
                        .teacher
                        .demonstrate(world, derive(plan.seed, Stream::Demonstration, i));
                    bar.inc(1);
                    demo.with_context(|| format!("demonstration {i}"))
                })
                .collect()
        })?;
    let training: Vec<Vec<usize>> = match t.training {
        Training::PerTrial => (0..t.trials).map(|i| vec![i]).collect(),
        Training::Pooled => vec![(0..t.trials).collect()],
    };
    let hierarchies: Vec<Hierarchy> =
        timing.phase(Train, progress, ("train", training.len()), |bar| {
            training
                .par_iter()
                .enumerate()
                .map(|(h, members)| {
                    let set = training_set(
                        OBSERVATION,
                        &ACTION_CHANNELS,
                        members
                            .iter()
                            .map(|&i| demonstrations[i].demonstration.clone())
                            .collect(),
                    )?;
                    let mut config = plan.hierarchy.clone();
                    config.bottom.seed = derive(plan.seed, Stream::Som, h);
                    let trained = Hierarchy::train(&config, &set).with_context(|| {
                        format!(
                            "training the hierarchy of {}",
                            plan.hierarchy_path.display()
                        )
                    });
                    bar.inc(1);
                    trained
                })
                .collect()
        })?;
    Ok(Taught {
        demonstrations,
        hierarchies,
    })
}

/// Reproduces every trial of `taught` with the selection `recall` (the plan's own, or a
/// tuner's candidate), timing the phase.
pub fn reproduce_all(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    taught: &Taught,
    recall: RecallConfig,
    timing: &mut Timing,
    progress: &Progress,
) -> Result<Vec<Reproduction>> {
    let trials = plan.experiment.trials;
    timing.phase(Reproduce, progress, ("reproduce", trials), |bar| {
        (0..trials)
            .into_par_iter()
            .map(|i| {
                let demo = &taught.demonstrations[i];
                let out = reproduce_trial(plan, world, taught.hierarchy(i), recall, demo, i);
                bar.inc(1);
                out
            })
            .collect()
    })
}

/// Runs every phase of a tapping plan in `world`.
pub fn run(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    load_seconds: f64,
    progress: &Progress,
) -> Result<TappingRun> {
    let t = &plan.experiment;
    let mut timing = Timing {
        load: load_seconds,
        ..Timing::default()
    };
    let taught = teach(plan, world, &mut timing, progress)?;
    let reproductions = reproduce_all(plan, world, &taught, t.recall, &mut timing, progress)?;
    let Taught {
        demonstrations,
        hierarchies,
    } = taught;

    let mut traces = Vec::with_capacity(t.trials);
    let mut node_steps = Vec::with_capacity(t.trials);
    let mut results = Vec::with_capacity(t.trials);
    for r in reproductions {
        if let Some(o) = r.outcome {
            timing.hsome_decisions += o.decide_seconds;
            timing.physics += o.physics_seconds;
            timing.decisions += o.decisions;
        }
        traces.push(r.trace);
        node_steps.push(r.node_steps);
        results.push(r.result);
    }
    let training = training_set(
        OBSERVATION,
        &ACTION_CHANNELS,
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

/// One trial's reproduction, as the run collects it.
#[derive(Debug)]
pub struct Reproduction {
    pub trace: Vec<TraceRow>,
    /// For every bottom node, the steps of the trial's demonstration it encodes.
    pub node_steps: Vec<Vec<usize>>,
    pub result: TrialResult,
    /// The closed loop's own account (`None` when the trial diverged).
    pub outcome: Option<LoopOutcome>,
}

pub(crate) fn reproduce_trial(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    hierarchy: &Hierarchy,
    recall: RecallConfig,
    demo: &TapDemonstration,
    trial: usize,
) -> Result<Reproduction> {
    let t = &plan.experiment;
    let r = &t.reproduction;
    let mut rng = ChaCha8Rng::seed_from_u64(derive(plan.seed, Stream::Start, trial));
    let start: Vec<f64> = demo.recording[0]
        .joints
        .iter()
        .map(|q| q + r.start_jitter * rng.random_range(-1.0..=1.0))
        .collect();
    let mut arm = world.trial(TappingPose::Start);
    arm.set_joints(&start)?;
    let mut noisy = Noisy::new(
        arm,
        r.sensor_noise(),
        derive(plan.seed, Stream::SensorNoise, trial),
    )?;
    let mut recall = Recall::new(hierarchy, recall)?;
    let dt = noisy.control_period();
    let loop_plan = task::episode(t, dt);
    let mut log = TraceLog::default();
    let outcome = reproduce(&mut noisy, &mut recall, &loop_plan, &mut log);
    let (outcome, error) = match outcome {
        Ok(o) => (Some(o), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let node_steps = hierarchy.encoded_steps(&demo.demonstration)?;
    let result = measure(
        t,
        hierarchy,
        demo,
        &log.rows,
        &node_steps,
        trial,
        outcome,
        error,
    );
    Ok(Reproduction {
        trace: log.rows,
        node_steps,
        result,
        outcome,
    })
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
