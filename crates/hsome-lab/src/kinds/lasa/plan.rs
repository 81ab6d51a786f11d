//! The LASA benchmark's scenario: its file's keys and the plan they make.

use super::data::{MULTI_MODELS, SINGLE_SHAPES, is_shape};
use crate::plan::{
    Checks, Common, ConfigFile, Override, Plan, ReportFile, Videos, Weights, assemble, resolve_path,
};
use anyhow::Result;
use hsome_core::{HistoricalMatch, RecallConfig};
use serde::{Deserialize, Serialize};
use sim_mujoco::planar::Observation;
use std::path::PathBuf;

/// The shapes the settings were chosen on, by the protocol written before any run
/// (`docs/notebook/2026-12-25-lasa-protocol.md`): every fifth of the 26, from the first.
pub(crate) const CHOOSING: [&str; 6] = ["Angle", "heee", "Leaf_2", "RShape", "Spoon", "Zshape"];

/// The peers the benchmark can run beside HSOME (the mean of the training demonstrations,
/// the floor, is computed here and always runs).
pub(crate) const PEERS: [&str; 3] = ["dmp", "promp", "gmr"];

/// What a reproduction must achieve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LasaCriteria {
    /// A reproduction reached the goal when it ends this close to it, in the data's units
    /// (the shapes span about 30 to 100 of them).
    pub goal_tolerance: f64,
    /// Folds HSOME must reach the goal in: the run's regression floor.
    pub min_success: usize,
}

/// The LASA benchmark, checked.
#[derive(Debug, Clone)]
pub struct LasaPlan {
    /// The folder of the dataset's MAT files.
    pub data: PathBuf,
    /// The shapes run, in order.
    pub shapes: Vec<String>,
    /// The shapes among them that the settings were chosen on; the rest judge.
    pub choosing: Vec<String>,
    /// What the point observes.
    pub observation: Observation,
    /// HSOME decides every this many samples and holds its command in between; its
    /// training demonstrations keep every this many samples.
    pub decide_every: usize,
    /// How HSOME selects.
    pub recall: RecallConfig,
    /// Each fold's start is the held-out demonstration's, moved this far (data units) in a
    /// seeded random direction.
    pub start_offset: f64,
    /// The Python that runs the peers, if any.
    pub python: Option<PathBuf>,
    /// The peers' script, if not the project's own.
    pub script: Option<PathBuf>,
    /// The peers it runs.
    pub peers: Vec<String>,
    /// Their settings.
    pub peer_settings: PeerSettings,
    pub criteria: LasaCriteria,
}

/// The file's keys (docs/scenarios.md, "LASA").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LasaFile {
    #[allow(dead_code, reason = "read by `plan::load` to choose this file's shape")]
    experiment: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: String,
    seed: u64,
    #[serde(default)]
    allow_large_run: bool,
    hierarchy: String,
    /// Default: the 26 single-pattern shapes.
    #[serde(default)]
    shapes: Option<Vec<String>>,
    /// Also the four `Multi_Models` shapes.
    #[serde(default)]
    multi_models: bool,
    #[serde(default)]
    choosing: Option<Vec<String>>,
    data: DataFile,
    world: LasaWorldFile,
    reproduction: ReproductionFile,
    #[serde(default = "no_peers")]
    peers: PeersFile,
    criteria: LasaCriteria,
    #[serde(default)]
    report: ReportFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DataFile {
    folder: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LasaWorldFile {
    model: String,
    #[serde(default)]
    observation: Observation,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReproductionFile {
    weights: Weights,
    #[serde(default)]
    historical_match: HistoricalMatch,
    decide_every: usize,
    #[serde(default)]
    start_offset: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PeersFile {
    #[serde(default)]
    python: Option<String>,
    #[serde(default)]
    script: Option<String>,
    #[serde(default)]
    methods: Option<Vec<String>>,
    #[serde(default = "default_weights")]
    dmp_weights: usize,
    #[serde(default = "default_weights")]
    promp_weights: usize,
    #[serde(default = "default_components")]
    gmr_components: usize,
}

/// The peers' settings (`[peers]`), chosen on the choosing shapes as HSOME's were.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PeerSettings {
    /// Basis functions per dimension of the DMP's forcing term.
    pub dmp_weights: usize,
    /// Basis functions per dimension of the ProMP.
    pub promp_weights: usize,
    /// Gaussians of the GMR's mixture.
    pub gmr_components: usize,
}

fn no_peers() -> PeersFile {
    PeersFile {
        python: None,
        script: None,
        methods: None,
        dmp_weights: default_weights(),
        promp_weights: default_weights(),
        gmr_components: default_components(),
    }
}

/// The libraries' own defaults.
fn default_weights() -> usize {
    10
}

fn default_components() -> usize {
    8
}

/// Most samples between two decisions.
const MAX_DECIDE_EVERY: usize = 1000;
/// Largest start offset, data units (the shapes span about 100).
const MAX_START_OFFSET: f64 = 1000.0;

/// Checks every key of a LASA file and builds its plan.
pub(crate) fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<LasaPlan>> {
    let f: LasaFile = file.deserialize()?;
    let check = Checks { file: &file };
    let r = &f.reproduction;
    let weights = check.weights(r.weights)?;
    let decide_every = check.count(
        "reproduction.decide_every",
        r.decide_every,
        1,
        MAX_DECIDE_EVERY,
    )?;
    check.within(
        "reproduction.start_offset",
        r.start_offset,
        (0.0, MAX_START_OFFSET),
        " (data units)",
    )?;
    check.positive_within(
        "criteria.goal_tolerance",
        f.criteria.goal_tolerance,
        MAX_START_OFFSET,
        " (data units)",
    )?;
    let mut shapes: Vec<String> = match &f.shapes {
        Some(list) => list.clone(),
        None => SINGLE_SHAPES.map(String::from).to_vec(),
    };
    if f.multi_models {
        shapes.extend(MULTI_MODELS.map(String::from));
    }
    check_shapes(&file, "shapes", &shapes)?;
    if shapes.is_empty() {
        return Err(file.key_error("shapes", "needs at least one shape").into());
    }
    let choosing_written = f
        .choosing
        .clone()
        .unwrap_or_else(|| CHOOSING.map(String::from).to_vec());
    check_shapes(&file, "choosing", &choosing_written)?;
    // Only those of the run's shapes: a subset run may judge only.
    let choosing = choosing_written
        .into_iter()
        .filter(|c| shapes.contains(c))
        .collect();
    let folds = 7 * shapes.len();
    // The folds the file was written for, before any override of its shapes.
    let written_shapes = file.written_count("shapes").unwrap_or(SINGLE_SHAPES.len());
    let written = 7
        * (written_shapes
            + if f.multi_models {
                MULTI_MODELS.len()
            } else {
                0
            });
    let (min_success, scaled_from) = check.min_success(
        f.criteria.min_success,
        folds,
        written,
        "folds (7 per shape)",
    )?;
    let recall = RecallConfig {
        historical_match: r.historical_match,
        ..RecallConfig::new(weights)
    };
    check.core("reproduction", recall.check())?;
    let fetch = "`cargo xtask setup` fetches the LASA handwriting dataset";
    let data = resolve_path(&file, "data.folder", &f.data.folder)
        .map_err(|e| anyhow::anyhow!("{e} ({fetch})"))?;
    if !data.is_dir() {
        return Err(file
            .key_error(
                "data.folder",
                format!(
                    "{} is not a folder of the dataset's MAT files ({fetch})",
                    data.display()
                ),
            )
            .into());
    }
    let python = match &f.peers.python {
        Some(p) => Some(resolve_path(&file, "peers.python", p)?),
        None => None,
    };
    let script = match &f.peers.script {
        Some(p) => Some(resolve_path(&file, "peers.script", p)?),
        None => None,
    };
    let settings = PeerSettings {
        dmp_weights: f.peers.dmp_weights,
        promp_weights: f.peers.promp_weights,
        gmr_components: f.peers.gmr_components,
    };
    check.count("peers.dmp_weights", settings.dmp_weights, 1, 1000)?;
    check.count("peers.promp_weights", settings.promp_weights, 1, 1000)?;
    check.count("peers.gmr_components", settings.gmr_components, 1, 100)?;
    let peers = f
        .peers
        .methods
        .clone()
        .unwrap_or_else(|| PEERS.map(String::from).to_vec());
    if let Some(bad) = peers.iter().find(|m| !PEERS.contains(&m.as_str())) {
        return Err(file
            .key_error(
                "peers.methods",
                format!(
                    "`{bad}` is not a peer; expected some of {}",
                    PEERS.join(", ")
                ),
            )
            .into());
    }
    let experiment = LasaPlan {
        data,
        shapes,
        choosing,
        observation: f.world.observation,
        decide_every,
        recall,
        start_offset: r.start_offset,
        python,
        script,
        peers,
        peer_settings: settings,
        criteria: LasaCriteria {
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
        videos: f.report.videos.unwrap_or(Videos::None),
    };
    let mut plan = assemble(file, common, experiment, hierarchy)?;
    plan.scaled_from = scaled_from;
    Ok(plan)
}

/// Every name a shape of the dataset, none twice.
fn check_shapes(file: &ConfigFile, key: &str, names: &[String]) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    for name in names {
        if !is_shape(name) {
            return Err(file
                .key_error(
                    key,
                    format!(
                        "`{name}` is not a LASA shape; expected one of {}, {}",
                        SINGLE_SHAPES.join(", "),
                        MULTI_MODELS.join(", ")
                    ),
                )
                .into());
        }
        if !seen.insert(name) {
            return Err(file
                .key_error(key, format!("`{name}` is named twice"))
                .into());
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::{LasaPlan, plan};
    use crate::plan::{ConfigFile, Override, Plan, project_scenarios};

    fn load(sets: &[&str]) -> anyhow::Result<Plan<LasaPlan>> {
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let file = ConfigFile::read(&project_scenarios().join("lasa.toml"), &overrides)?;
        plan(file, &[])
    }

    fn error(sets: &[&str]) -> String {
        format!("{:#}", load(sets).err().unwrap())
    }

    #[test]
    fn bad_keys_are_named_with_what_was_expected() {
        let e = error(&["shapes=[\"Angle\", \"Circle\"]"]);
        assert!(
            e.contains("`Circle` is not a LASA shape") && e.contains("Sshape"),
            "{e}"
        );
        let e = error(&["shapes=[\"Angle\", \"Angle\"]"]);
        assert!(e.contains("`Angle` is named twice"), "{e}");
        let e = error(&["reproduction.decide_every=0"]);
        assert!(e.contains("reproduction.decide_every"), "{e}");
        let e = error(&["reproduction.decide_every=1e9"]);
        assert!(e.contains("reproduction.decide_every"), "{e}");
        let e = error(&["criteria.goal_tolerance=1e9"]);
        assert!(e.contains("criteria.goal_tolerance"), "{e}");
        let e = error(&["reproduction.start_offset=-1"]);
        assert!(e.contains("reproduction.start_offset"), "{e}");
        let e = error(&["peers.methods=[\"dmp\", \"lstm\"]"]);
        assert!(e.contains("`lstm` is not a peer"), "{e}");
        let e = error(&["peers.gmr_components=100000"]);
        assert!(e.contains("peers.gmr_components"), "{e}");
        let e = error(&["data.folder=\"/nowhere/DataSet\""]);
        assert!(e.contains("cargo xtask setup"), "{e}");
        let e = error(&["criteria.min_success=183"]);
        assert!(
            e.contains("183 successes cannot happen in 182 folds"),
            "{e}"
        );
    }

    #[test]
    fn a_run_of_fewer_shapes_scales_its_floor_and_judges_on_what_is_left() {
        // An explicit floor is not scaled, and cannot exceed the folds.
        let e = error(&["shapes=[\"Angle\", \"Sine\"]", "criteria.min_success=130"]);
        assert!(e.contains("130 successes cannot happen in 14 folds"), "{e}");
        let plan = load(&["shapes=[\"Angle\", \"Sine\"]"]).unwrap();
        assert_eq!(plan.experiment.shapes, ["Angle", "Sine"]);
        assert_eq!(plan.experiment.choosing, ["Angle"]);
        // The scenario's 15 of 182, scaled to 14 folds and rounded up.
        assert_eq!(plan.experiment.criteria.min_success, 2);
    }
}
