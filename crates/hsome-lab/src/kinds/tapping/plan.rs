//! The tapping scenario: its file's keys and the plan they make.

use crate::plan::{
    Checks, Common, ConfigFile, Override, Plan, ReportFile, Videos, Weights, WorldFile, assemble,
};
use anyhow::Result;
use hsome_core::{HistoricalMatch, RecallConfig, RewardScope};
use serde::{Deserialize, Serialize};
use sim_mujoco::closed_loop::Push;
use sim_mujoco::demonstrator::tapping::{MAX_SEGMENT_S, MAX_TAPS};
use sim_mujoco::demonstrator::{TapRewards, TapTeacher};
use sim_mujoco::noise::SensorNoise;
use sim_mujoco::tapping::TappingWorld;

/// How hierarchies are trained for the trials of a tapping scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Training {
    /// The paper's protocol: a trial is one demonstration and one reproduction, so each
    /// trial trains its own hierarchy on its own demonstration.
    #[default]
    PerTrial,
    /// One hierarchy trained on all demonstrations, shared by every trial.
    Pooled,
}

/// Where the discounted reward counts (`reproduction.reward`): the paper's `global`, or
/// this project's `successors` (docs/algorithm.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Reward {
    #[default]
    Global,
    Successors,
}

/// What a tapping trial must achieve to count as a success, and how many must.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TappingCriteria {
    /// Fingertip-on-skin contact episodes a successful trial has.
    pub taps: usize,
    /// How close (rad, every joint) the arm must end to the demonstration's rest pose.
    pub goal_tolerance: f64,
    /// Trials (of `trials`) that must succeed for the run to meet its criteria.
    pub min_success: usize,
    /// With `true`, successful trials must also reach the goal sooner than their
    /// demonstration did (the single tap's "reach a goal faster").
    #[serde(default)]
    pub sooner_than_demonstration: bool,
}

/// A tapping experiment, checked: demonstrations by the scripted teacher, HSOME trained on
/// them, reproductions measured by their taps and final pose.
#[derive(Debug, Clone)]
pub struct TappingPlan {
    /// Number of trials (the paper: 20).
    pub trials: usize,
    /// `per-trial` (the paper's protocol) or `pooled`.
    pub training: Training,
    /// The scripted teacher.
    pub teacher: TapTeacher,
    /// How HSOME selects (weights, recovery blend, historical match reading).
    pub recall: RecallConfig,
    /// How each reproduction runs in the world.
    pub reproduction: TapReproduction,
    /// What counts as success.
    pub criteria: TappingCriteria,
}

/// What a tapping reproduction does in the world, besides HSOME's own settings.
#[derive(Debug, Clone)]
pub struct TapReproduction {
    /// Most decisions a trial may take; a trial ends earlier when a goal node wins.
    pub max_decisions: usize,
    /// Seconds simulated after the goal node has won, so the arm arrives where it sends it.
    pub settle: f64,
    /// Uniform jitter of the start pose around the demonstration's, rad per joint.
    pub start_jitter: f64,
    /// Standard deviation of the joint-angle readings' noise, rad.
    pub angle_noise: f64,
    /// Standard deviation of the pressure readings' noise, N.
    pub pressure_noise: f64,
    /// Pushes on the producer's arm.
    pub push: Vec<Push>,
}

impl TapReproduction {
    /// The sensor noise a reproduction observes through (the eyes' range noise does not
    /// apply: the tapping pair has none).
    pub fn sensor_noise(&self) -> SensorNoise {
        SensorNoise {
            angle: self.angle_noise,
            pressure: self.pressure_noise,
            range: 0.0,
        }
    }
}

/// The file's keys (docs/scenarios.md, "Tapping").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TappingFile {
    #[allow(dead_code, reason = "read by `plan::load` to choose this file's shape")]
    experiment: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: String,
    seed: u64,
    #[serde(default)]
    allow_large_run: bool,
    trials: usize,
    hierarchy: String,
    #[serde(default)]
    training: Training,
    world: WorldFile,
    #[serde(default)]
    demonstrator: TapTeacher,
    #[serde(default)]
    reward: TapRewards,
    reproduction: ReproductionFile,
    criteria: TappingCriteria,
    #[serde(default)]
    report: ReportFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReproductionFile {
    weights: Weights,
    #[serde(default)]
    historical_match: HistoricalMatch,
    #[serde(default)]
    reward: Reward,
    #[serde(default)]
    connection_radius: f64,
    #[serde(default)]
    recovery: f64,
    max_decisions: usize,
    #[serde(default = "default_settle")]
    settle: f64,
    #[serde(default)]
    start_jitter: f64,
    #[serde(default)]
    angle_noise: f64,
    #[serde(default)]
    pressure_noise: f64,
    #[serde(default)]
    push: Vec<Push>,
}

fn default_settle() -> f64 {
    1.0
}

/// Most trials of a run.
const MAX_TRIALS: usize = 10_000;
/// Most decisions of one reproduction (about 3.3 h of simulated time at 8.3 Hz).
pub(crate) const MAX_DECISIONS: usize = 100_000;

/// Checks every key of a tapping file and builds its plan.
pub(crate) fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<TappingPlan>> {
    let f: TappingFile = file.deserialize()?;
    let check = Checks { file: &file };
    check.sim("reward", f.reward.validate())?;
    let mut teacher = f.demonstrator.clone();
    teacher.rewards = f.reward;
    let trials = check.count("trials", f.trials, 1, MAX_TRIALS)?;
    let r = &f.reproduction;
    let max_decisions = check.count(
        "reproduction.max_decisions",
        r.max_decisions,
        1,
        MAX_DECISIONS,
    )?;
    check.sim("demonstrator", teacher.validate())?;

    let weights = check.weights(r.weights)?;
    let reproduction = TapReproduction {
        max_decisions,
        settle: check.within("reproduction.settle", r.settle, (0.0, MAX_SEGMENT_S), " s")?,
        start_jitter: check.within(
            "reproduction.start_jitter",
            r.start_jitter,
            (0.0, 0.5),
            " rad",
        )?,
        angle_noise: check.within(
            "reproduction.angle_noise",
            r.angle_noise,
            (0.0, 0.5),
            " rad",
        )?,
        pressure_noise: check.within(
            "reproduction.pressure_noise",
            r.pressure_noise,
            (0.0, 100.0),
            " N",
        )?,
        push: r.push.clone(),
    };
    check.count("criteria.taps", f.criteria.taps, 0, MAX_TAPS)?;
    check.within(
        "criteria.goal_tolerance",
        f.criteria.goal_tolerance,
        (0.0, 3.2),
        " rad",
    )?;
    let written = file.written_count("trials").unwrap_or(trials);
    let (min_success, scaled_from) =
        check.min_success(f.criteria.min_success, trials, written, "trials")?;
    check.count("reproduction.push", r.push.len(), 0, 1000)?;
    for p in &r.push {
        let fine = p.duration.is_finite()
            && (0.0..=MAX_SEGMENT_S).contains(&p.duration)
            && p.force.iter().all(|f| f.is_finite() && f.abs() <= 10_000.0)
            && p.at_decision < max_decisions;
        if !fine {
            return Err(file
                .key_error(
                    "reproduction.push",
                    format!(
                        "each push needs a force of at most 10000 N per axis, a duration of \
                         0 to {MAX_SEGMENT_S} s and at_decision below max_decisions \
                         ({max_decisions}); got at_decision {}, force {:?}, duration {}",
                        p.at_decision, p.force, p.duration
                    ),
                )
                .into());
        }
    }
    let radius = r.connection_radius;
    let reward = match r.reward {
        Reward::Global if radius != 0.0 => {
            return Err(file
                .key_error(
                    "reproduction.connection_radius",
                    "connects nodes for reward = \"successors\" only; the global reward \
                     counts every node",
                )
                .into());
        }
        Reward::Global => RewardScope::Global,
        Reward::Successors => RewardScope::Successors { radius },
    };
    let recall = RecallConfig {
        recovery: r.recovery,
        historical_match: r.historical_match,
        reward,
        ..RecallConfig::new(weights)
    };
    check.core("reproduction", recall.check())?;
    let experiment = TappingPlan {
        trials,
        training: f.training,
        teacher,
        recall,
        reproduction,
        criteria: TappingCriteria {
            min_success,
            ..f.criteria.clone()
        },
    };
    let common = Common {
        name: f.name.as_deref(),
        description: &f.description,
        seed: f.seed,
        hierarchy: &f.hierarchy,
        model: &f.world.model,
        allow_large_run: f.allow_large_run,
        videos: f.report.videos.unwrap_or(Videos::First),
    };
    let mut plan = assemble(file, common, experiment, hierarchy)?;
    plan.scaled_from = scaled_from;
    Ok(plan)
}

/// The checks that need the world, made once it is loaded and before anything runs: every
/// push names a body of the model (else it would fail each trial as if the arm diverged),
/// and the hierarchy encodes the shortest demonstration the teacher can record.
pub(crate) fn check_world(plan: &Plan<TappingPlan>, world: &TappingWorld) -> Result<()> {
    plan.check_encodes(
        plan.experiment
            .teacher
            .shortest_samples(world.control_period()),
    )?;
    for (i, p) in plan.experiment.reproduction.push.iter().enumerate() {
        if let Err(e) = world.check_body(&p.body) {
            return Err(plan.key_error(
                "reproduction.push",
                format!("push {i} (at_decision {}): {e}", p.at_decision),
            ));
        }
    }
    Ok(())
}
