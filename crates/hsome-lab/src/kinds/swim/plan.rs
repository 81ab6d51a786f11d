//! The swimming scenario: its file's keys and the plan they make.

use crate::plan::{
    Checks, Common, ConfigFile, Override, Plan, ReportFile, Videos, Weights, assemble,
};
use anyhow::Result;
use hsome_core::{HistoricalMatch, RecallConfig, ReprimeEntry};
use serde::{Deserialize, Serialize};
use sim_mujoco::SimError;
use sim_mujoco::demonstrator::SwimTeacher;
use sim_mujoco::demonstrator::swimming::MAX_SWIM_S;
use sim_mujoco::salamander::{EYE_RAYS, EyeSummary, MAX_EYE_WINDOW, Observation, SalamanderWorld};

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
    /// If set, HSOME's wall-contact episodes per minute must also be at most this fraction
    /// of the better (fewer contacts) blind baseline's from the same start: avoidance, not
    /// only coverage.
    #[serde(default)]
    pub contact_ratio: Option<f64>,
}

fn default_cell() -> f64 {
    0.5
}

fn default_stuck_radius() -> f64 {
    0.5
}

/// The salamander experiment (paper IV-B, V-B), checked.
#[derive(Debug, Clone)]
pub struct SwimPlan {
    /// The CPG teacher and how its log is cut into chunks.
    pub teacher: SwimTeacher,
    /// How HSOME selects: the weights, the historical match reading, and the endogenous
    /// period (one chunk: paper III-F).
    pub recall: RecallConfig,
    /// Simulated seconds of each swim (HSOME's and the CPG baseline's).
    pub duration: f64,
    /// Starting placements `[x, y, yaw]` (m, m, rad); each is one trial, swum by HSOME and by
    /// the CPG baseline alike.
    pub starts: Vec<[f64; 3]>,
    /// Further trials from seeded random placements anywhere in the pool, the straight body
    /// at least [`RANDOM_START_CLEARANCE`] m from every wall, any heading.
    pub random_starts: usize,
    /// Rays per eye: 1 (the axis) or 6 (Webots's cone, weighted as Webots does).
    pub eye_rays: usize,
    /// Control steps over which the observation averages each eye (1: the present reading).
    pub eye_window: usize,
    /// How each eye is summarised over the window: the mean or the nearest reading.
    pub eye_summary: EyeSummary,
    /// What the salamander observes: the paper's eyes' difference, or also their mean.
    pub observation: Observation,
    /// What counts as success.
    pub criteria: SwimCriteria,
}

/// The file's keys (docs/scenarios.md, "Swim").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SwimFile {
    #[allow(dead_code, reason = "read by `plan::load` to choose this file's shape")]
    experiment: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: String,
    seed: u64,
    #[serde(default)]
    allow_large_run: bool,
    /// Runs only the first this many trials: the starts, then the random starts.
    #[serde(default)]
    trials: Option<usize>,
    hierarchy: String,
    world: SwimWorldFile,
    #[serde(default)]
    demonstrator: SwimTeacher,
    reproduction: ReproductionFile,
    criteria: SwimCriteria,
    #[serde(default)]
    report: ReportFile,
}

/// The aquarium's `[world]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SwimWorldFile {
    /// The MJCF file, relative to the scenario file.
    model: String,
    #[serde(default = "default_eye_rays")]
    eye_rays: usize,
    #[serde(default = "default_eye_window")]
    eye_window: usize,
    #[serde(default)]
    eye_summary: EyeSummary,
    #[serde(default)]
    observation: Observation,
}

fn default_eye_window() -> usize {
    1
}

fn default_eye_rays() -> usize {
    EYE_RAYS
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReproductionFile {
    weights: Weights,
    #[serde(default)]
    historical_match: HistoricalMatch,
    duration: f64,
    starts: Vec<[f64; 3]>,
    #[serde(default)]
    random_starts: usize,
    #[serde(default)]
    reprime_threshold: Option<f64>,
    #[serde(default)]
    reprime_entry: Option<ReprimeEntry>,
    #[serde(default)]
    clamp_observation: bool,
}

/// How far from every wall a random start's straight body lies at least, m.
pub const RANDOM_START_CLEARANCE: f64 = 0.5;

/// Checks every key of a swim file and builds its plan.
pub(crate) fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<SwimPlan>> {
    let f: SwimFile = file.deserialize()?;
    let check = Checks { file: &file };
    let r = &f.reproduction;
    let c = &f.criteria;
    let weights = check.weights(r.weights)?;
    let duration = check.positive_within("reproduction.duration", r.duration, MAX_SWIM_S, " s")?;
    check.within("criteria.cell", c.cell, (0.01, 100.0), " m")?;
    check.positive_within("criteria.stuck_radius", c.stuck_radius, 100.0, " m")?;
    check.positive_within("criteria.max_stuck", c.max_stuck, MAX_SWIM_S, " s")?;
    check.within(
        "criteria.coverage_ratio",
        c.coverage_ratio,
        (0.0, 100.0),
        "",
    )?;
    check.within("criteria.speed_ratio", c.speed_ratio, (0.0, 100.0), "")?;
    if let Some(r) = c.contact_ratio {
        check.within("criteria.contact_ratio", r, (0.0, 1.0), "")?;
    }
    check.count("reproduction.starts", r.starts.len(), 0, 1000)?;
    check.count("reproduction.random_starts", r.random_starts, 0, 1000)?;
    if r.starts.is_empty() && r.random_starts == 0 {
        return Err(file
            .key_error(
                "reproduction.starts",
                "needs at least one start [x, y, yaw] (or reproduction.random_starts > 0)",
            )
            .into());
    }
    if r.reprime_entry.is_some() && r.reprime_threshold.is_none() {
        return Err(file
            .key_error(
                "reproduction.reprime_entry",
                "needs reproduction.reprime_threshold: without it no period is re-primed",
            )
            .into());
    }
    if !matches!(f.world.eye_rays, 1 | EYE_RAYS) {
        return Err(file
            .key_error(
                "world.eye_rays",
                format!(
                    "rays per eye: 1 (the eye's axis) or {EYE_RAYS} (Webots's cone), got {}",
                    f.world.eye_rays
                ),
            )
            .into());
    }
    check.count("world.eye_window", f.world.eye_window, 1, MAX_EYE_WINDOW)?;
    if f.world.eye_summary == EyeSummary::Nearest && f.world.eye_window == 1 {
        return Err(file
            .key_error(
                "world.eye_summary",
                "\"nearest\" summarises each eye over the eye window: it needs eye_window \
                 above 1 (with 1 it is the present reading)",
            )
            .into());
    }
    if r.starts.iter().flatten().any(|v| !v.is_finite()) {
        return Err(file
            .key_error("reproduction.starts", "every start must be finite")
            .into());
    }
    let written_trials = r.starts.len() + r.random_starts;
    let trials = match f.trials {
        Some(n) => check.count("trials", n, 1, written_trials)?,
        None => written_trials,
    };
    // The first `trials` of the starts, then of the random starts: random start k depends on
    // the seed and k only, so a shorter run is the longer one's first trials.
    let starts = r.starts[..trials.min(r.starts.len())].to_vec();
    let random_starts = trials - starts.len();
    // The trials the file was written for, before any override.
    let written = file.written_count("trials").unwrap_or_else(|| {
        match (
            file.written_count("reproduction.starts"),
            file.written_count("reproduction.random_starts"),
        ) {
            (Some(starts), random) => starts + random.unwrap_or(0),
            (None, _) => written_trials,
        }
    });
    let (min_success, scaled_from) = check.min_success(
        c.min_success,
        trials,
        written,
        "trials (starts and random starts)",
    )?;
    let t = &f.demonstrator;
    check.sim("demonstrator", t.validate())?;
    // Endogenous rhythm (paper III-F): every chunk-long period is primed anew by the input.
    let recall = RecallConfig {
        period: Some(t.chunk),
        reprime_threshold: r.reprime_threshold,
        reprime_entry: r.reprime_entry.unwrap_or_default(),
        historical_match: r.historical_match,
        clamp_observation: r.clamp_observation,
        ..RecallConfig::new(weights)
    };
    check.core("reproduction", recall.check())?;
    let experiment = SwimPlan {
        teacher: t.clone(),
        recall,
        duration,
        starts,
        random_starts,
        eye_rays: f.world.eye_rays,
        eye_window: f.world.eye_window,
        eye_summary: f.world.eye_summary,
        observation: f.world.observation,
        criteria: SwimCriteria {
            min_success,
            ..c.clone()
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

/// The checks that need the world, made once it is loaded and before anything is swum: the
/// teacher's chunk against the CPG's period at the world's control period, and every start
/// inside the pool by the world's own placement rule.
pub(crate) fn check_world(plan: &Plan<SwimPlan>, world: &SalamanderWorld) -> Result<()> {
    // Every demonstration is one chunk.
    plan.check_encodes(plan.experiment.teacher.chunk)?;
    if let Err(e) = plan.experiment.teacher.check(world) {
        let (key, message) = match e {
            // The CPG is fixed; what it disagrees with is the model's control period.
            SimError::InvalidParameter { field, reason } if field.starts_with("cpg.") => {
                ("world.model".to_owned(), format!("{field}: {reason}"))
            }
            SimError::InvalidParameter { field, reason } => {
                (format!("demonstrator.{field}"), reason)
            }
            other => ("world.model".to_owned(), other.to_string()),
        };
        return Err(plan.key_error(&key, message));
    }
    let mut trial = world.trial()?;
    for (i, &[x, y, yaw]) in plan.experiment.starts.iter().enumerate() {
        if let Err(e) = trial.place(x, y, yaw) {
            return Err(plan.key_error("reproduction.starts", format!("start {i}: {e}")));
        }
    }
    Ok(())
}
