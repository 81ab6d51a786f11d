//! Scenario files: what an experiment runs, as researchers edit it. Every key is documented
//! in `docs/scenarios.md`; unknown keys and invalid values are errors naming the file, the
//! line and the key.

use crate::config_file::{ConfigError, ConfigFile, Override, relative_to};
use crate::tools::load_hierarchy_config;
use anyhow::{Context, Result, bail};
use hsome_core::{HierarchyConfig, HistoricalMatch, SelectionWeights};
use serde::{Deserialize, Serialize};
use sim_mujoco::closed_loop::Push;
use sim_mujoco::demonstrator::{SwimTeacher, TapTeacher};
use std::path::{Path, PathBuf};

/// Which experiment a scenario file describes (its top-level `experiment` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExperimentKind {
    /// The tactile-gesture experiments (double tap, single tap, with or without a push).
    Tapping,
    /// The salamander's swimming.
    Swim,
}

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

/// Selection weights as written in a scenario (paper Eq. 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// λ: weight of the input match.
    pub lambda: f64,
    /// ψ: weight of the historical match.
    pub psi: f64,
    /// φ: weight of the discounted future reward.
    pub phi: f64,
}

/// The tapping world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TappingWorldSpec {
    /// MJCF file of the tapping pair, relative to the scenario file.
    pub model: String,
}

/// How each trial's reproduction runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TappingReproduction {
    /// Selection weights λ, ψ, φ.
    pub weights: Weights,
    /// Which reading of the historical match: `"span"` (the paper's, default), `"window"`
    /// or `"capacity"` (docs/algorithm.md §6).
    #[serde(default)]
    pub historical_match: HistoricalMatch,
    /// Perturbation-recovery blend weight (0 disables it).
    #[serde(default)]
    pub recovery: f64,
    /// Most decisions a trial may take; a trial ends earlier when a goal node wins.
    pub max_decisions: usize,
    /// Seconds simulated after the goal node has won, so the arm arrives where it sends it.
    #[serde(default = "default_settle")]
    pub settle: f64,
    /// Uniform jitter of the start pose around the demonstration's, rad per joint.
    #[serde(default)]
    pub start_jitter: f64,
    /// Standard deviation of the joint-angle readings' noise during reproduction, rad.
    #[serde(default)]
    pub angle_noise: f64,
    /// Standard deviation of the pressure readings' noise during reproduction, N.
    #[serde(default)]
    pub pressure_noise: f64,
    /// Pushes on the producer's arm during the reproduction.
    #[serde(default)]
    pub push: Vec<Push>,
}

fn default_settle() -> f64 {
    1.0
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

/// A tapping experiment: demonstrations by the scripted teacher, HSOME trained on them,
/// reproductions measured by their taps and final pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TappingScenario {
    /// Always `"tapping"`.
    pub experiment: ExperimentKind,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Seed of everything random (demonstrations, SOM training, start poses, noise).
    pub seed: u64,
    /// Number of trials (the paper: 20).
    pub trials: usize,
    /// Hierarchy configuration file, relative to the scenario file.
    pub hierarchy: String,
    /// `per-trial` (the paper's protocol) or `pooled`.
    #[serde(default)]
    pub training: Training,
    /// The world.
    pub world: TappingWorldSpec,
    /// The scripted teacher (every key of `TapTeacher`; omitted keys take its defaults).
    #[serde(default)]
    pub demonstrator: TapTeacher,
    /// The reproductions.
    pub reproduction: TappingReproduction,
    /// What counts as success.
    pub criteria: TappingCriteria,
}

/// The aquarium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimWorldSpec {
    /// MJCF file of the salamander aquarium, relative to the scenario file.
    pub model: String,
}

/// How the salamander's reproductions run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimReproduction {
    /// Selection weights λ, ψ, φ (the paper: 0.01, 0.99, 0).
    pub weights: Weights,
    /// Which reading of the historical match: `"span"` (the paper's, default), `"window"`
    /// or `"capacity"` (docs/algorithm.md §6).
    #[serde(default)]
    pub historical_match: HistoricalMatch,
    /// Simulated seconds of each swim (HSOME's and the CPG baseline's).
    pub duration: f64,
    /// Starting placements `[x, y, yaw]` (m, m, rad); each is one trial, swum by HSOME and by
    /// the CPG baseline alike.
    pub starts: Vec<[f64; 3]>,
}

/// What a swim trial must achieve relative to the CPG baseline from the same start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimCriteria {
    /// HSOME's pool coverage must be at least this fraction of the CPG's.
    pub coverage_ratio: f64,
    /// HSOME's mean speed must be at least this fraction of the CPG's.
    pub speed_ratio: f64,
    /// No stuck interval may last longer than this, s.
    pub max_stuck: f64,
    /// Trials that must meet all three.
    pub min_success: usize,
    /// Side of the square cells coverage counts, m.
    #[serde(default = "default_cell")]
    pub cell: f64,
    /// Stuck = staying within this radius of where the stretch began, m.
    #[serde(default = "default_stuck_radius")]
    pub stuck_radius: f64,
}

fn default_cell() -> f64 {
    0.5
}

fn default_stuck_radius() -> f64 {
    0.5
}

/// The salamander experiment (paper IV-B, V-B).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimScenario {
    /// Always `"swim"`.
    pub experiment: ExperimentKind,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Seed of everything random (demonstration swims, SOM training).
    pub seed: u64,
    /// Hierarchy configuration file, relative to the scenario file.
    pub hierarchy: String,
    /// The world.
    pub world: SwimWorldSpec,
    /// The CPG teacher and how its log is cut (every key of `SwimTeacher`).
    #[serde(default)]
    pub demonstrator: SwimTeacher,
    /// The reproductions.
    pub reproduction: SwimReproduction,
    /// What counts as success.
    pub criteria: SwimCriteria,
}

/// A scenario file, parsed and checked, with what it refers to resolved.
#[derive(Debug, Clone)]
pub struct Loaded<S> {
    /// The scenario's name (its file stem).
    pub name: String,
    /// The file and its resolved text (overrides applied).
    pub file: ConfigFile,
    /// The scenario.
    pub scenario: S,
    /// The hierarchy configuration it names.
    pub hierarchy: HierarchyConfig,
    /// Its hierarchy configuration's path.
    pub hierarchy_path: PathBuf,
}

/// A scenario of either experiment.
#[derive(Debug, Clone)]
pub enum AnyScenario {
    Tapping(Box<Loaded<TappingScenario>>),
    Swim(Box<Loaded<SwimScenario>>),
}

impl AnyScenario {
    /// The run's seed, overrides applied.
    pub fn seed(&self) -> u64 {
        match self {
            AnyScenario::Tapping(t) => t.scenario.seed,
            AnyScenario::Swim(s) => s.scenario.seed,
        }
    }
}

/// Finds a scenario: an existing path as it is, otherwise `scenarios/<name>.toml`.
pub fn locate(name_or_path: &str) -> Result<PathBuf> {
    let direct = PathBuf::from(name_or_path);
    if direct.is_file() || name_or_path.ends_with(".toml") {
        return Ok(direct);
    }
    let file = format!("{name_or_path}.toml");
    let candidates = [
        PathBuf::from("scenarios").join(&file),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(&file),
    ];
    match candidates.iter().find(|p| p.is_file()) {
        Some(found) => Ok(found.clone()),
        None => bail!(
            "no scenario named `{name_or_path}`: {} does not exist (give a scenario name from \
             scenarios/ or a path to a .toml file)",
            candidates[0].display()
        ),
    }
}

/// Reads, overrides and checks a scenario file.
pub fn load(path: &Path, overrides: &[Override]) -> Result<AnyScenario> {
    let file = ConfigFile::read(path, overrides)?;
    let name = path.file_stem().map_or_else(
        || "scenario".to_owned(),
        |s| s.to_string_lossy().into_owned(),
    );
    match file.top_level_str("experiment") {
        Some("tapping") => {
            let scenario: TappingScenario = file.deserialize()?;
            check_tapping(&file, &scenario)?;
            let (hierarchy_path, hierarchy) = hierarchy_of(path, &scenario.hierarchy)?;
            Ok(AnyScenario::Tapping(Box::new(Loaded {
                name,
                file,
                scenario,
                hierarchy,
                hierarchy_path,
            })))
        }
        Some("swim") => {
            let scenario: SwimScenario = file.deserialize()?;
            check_swim(&file, &scenario)?;
            let (hierarchy_path, hierarchy) = hierarchy_of(path, &scenario.hierarchy)?;
            Ok(AnyScenario::Swim(Box::new(Loaded {
                name,
                file,
                scenario,
                hierarchy,
                hierarchy_path,
            })))
        }
        Some(other) => Err(file
            .key_error(
                "experiment",
                format!("`{other}` is not an experiment; expected \"tapping\" or \"swim\""),
            )
            .into()),
        None => Err(file
            .key_error(
                "experiment",
                "missing: expected experiment = \"tapping\" or \"swim\"",
            )
            .into()),
    }
}

fn hierarchy_of(scenario: &Path, name: &str) -> Result<(PathBuf, HierarchyConfig)> {
    let path = relative_to(scenario, name);
    let config = load_hierarchy_config(&path, &[])
        .with_context(|| format!("{}: the hierarchy it names", scenario.display()))?;
    Ok((path, config))
}

fn check_swim(file: &ConfigFile, s: &SwimScenario) -> Result<(), ConfigError> {
    selection_weights(file, s.reproduction.weights)?;
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(file.key_error(key, format!("must be a finite number > 0, got {v}")))
        }
    };
    positive("reproduction.duration", s.reproduction.duration)?;
    positive("criteria.cell", s.criteria.cell)?;
    positive("criteria.stuck_radius", s.criteria.stuck_radius)?;
    positive("criteria.max_stuck", s.criteria.max_stuck)?;
    for key in ["coverage_ratio", "speed_ratio"] {
        let v = if key == "coverage_ratio" {
            s.criteria.coverage_ratio
        } else {
            s.criteria.speed_ratio
        };
        if !(v.is_finite() && v >= 0.0) {
            return Err(file.key_error(
                &format!("criteria.{key}"),
                format!("must be a finite number >= 0, got {v}"),
            ));
        }
    }
    if s.reproduction.starts.is_empty() {
        return Err(file.key_error(
            "reproduction.starts",
            "needs at least one start [x, y, yaw]",
        ));
    }
    if s.reproduction
        .starts
        .iter()
        .flatten()
        .any(|v| !v.is_finite())
    {
        return Err(file.key_error("reproduction.starts", "every start must be finite"));
    }
    if s.criteria.min_success > s.reproduction.starts.len() {
        return Err(file.key_error(
            "criteria.min_success",
            format!(
                "{} successes cannot happen in {} trials (starts)",
                s.criteria.min_success,
                s.reproduction.starts.len()
            ),
        ));
    }
    if s.demonstrator.chunk == 0 || s.demonstrator.count == 0 || s.demonstrator.swims == 0 {
        return Err(file.key_error("demonstrator", "chunk, count and swims must be at least 1"));
    }
    Ok(())
}

/// The selection weights, validated; errors point at `reproduction.weights`.
pub fn selection_weights(file: &ConfigFile, w: Weights) -> Result<SelectionWeights, ConfigError> {
    SelectionWeights::new(w.lambda, w.psi, w.phi)
        .map_err(|e| file.key_error("reproduction.weights", e.to_string()))
}

fn check_tapping(file: &ConfigFile, s: &TappingScenario) -> Result<(), ConfigError> {
    let positive = |key: &str, v: usize| {
        if v == 0 {
            Err(file.key_error(key, "must be at least 1"))
        } else {
            Ok(())
        }
    };
    let non_negative = |key: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(file.key_error(key, format!("must be a finite number >= 0, got {v}")))
        }
    };
    s.demonstrator
        .validate()
        .map_err(|e| file.key_error("demonstrator", e.to_string()))?;
    positive("trials", s.trials)?;
    positive("reproduction.max_decisions", s.reproduction.max_decisions)?;
    positive("demonstrator.taps", s.demonstrator.taps)?;
    positive("demonstrator.sample_every", s.demonstrator.sample_every)?;
    selection_weights(file, s.reproduction.weights)?;
    let r = &s.reproduction;
    if !(0.0..=1.0).contains(&r.recovery) {
        return Err(file.key_error(
            "reproduction.recovery",
            format!("must be in [0, 1], got {}", r.recovery),
        ));
    }
    non_negative("reproduction.settle", r.settle)?;
    non_negative("reproduction.start_jitter", r.start_jitter)?;
    non_negative("reproduction.angle_noise", r.angle_noise)?;
    non_negative("reproduction.pressure_noise", r.pressure_noise)?;
    non_negative("criteria.goal_tolerance", s.criteria.goal_tolerance)?;
    if s.criteria.min_success > s.trials {
        return Err(file.key_error(
            "criteria.min_success",
            format!(
                "{} successes cannot happen in {} trials",
                s.criteria.min_success, s.trials
            ),
        ));
    }
    for p in &r.push {
        if !(p.duration.is_finite() && p.duration >= 0.0) || p.force.iter().any(|f| !f.is_finite())
        {
            return Err(file.key_error(
                "reproduction.push",
                "force must be finite and duration >= 0",
            ));
        }
    }
    Ok(())
}
