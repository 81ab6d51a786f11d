//! Scenario files, as researchers edit them, become checked plans. `load` reads a file,
//! applies the `--set` overrides, checks every key once (errors name the file, the line and
//! the key), resolves the paths it names, and returns a `Plan` that the runners consume:
//! they never see TOML. Every key is documented in `docs/scenarios.md`.

pub(crate) mod cost;
mod file;
mod hierarchy;

pub(crate) use file::ConfigFile;
pub use file::Override;
use file::{ConfigError, Origin};
pub use hierarchy::{hierarchy_config_from_text, load_hierarchy_config};

use anyhow::{Context, Result, bail};
use file::relative_to;
use hsome_core::{HierarchyConfig, HsomeError, SelectionWeights, range};
use serde::{Deserialize, Serialize};
use sim_mujoco::SimError;
use std::path::{Path, PathBuf};

/// Selection weights as a scenario writes them (paper Eq. 4), and as `summary.json` reports
/// them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Weights {
    /// λ: weight of the input match.
    pub lambda: f64,
    /// ψ: weight of the historical match.
    pub psi: f64,
    /// φ: weight of the discounted future reward.
    pub phi: f64,
}

impl From<SelectionWeights> for Weights {
    fn from(w: SelectionWeights) -> Weights {
        Weights {
            lambda: w.lambda(),
            psi: w.psi(),
            phi: w.phi(),
        }
    }
}

/// A scenario, checked, with everything it names resolved; `E` is what only one experiment
/// has ([`TappingPlan`] or [`SwimPlan`]).
#[derive(Debug, Clone)]
pub(crate) struct Plan<E> {
    /// The scenario's name (its file stem).
    pub name: String,
    /// Its text with the overrides applied: what the run folder stores as `scenario.toml`.
    pub resolved: String,
    /// One line saying what the scenario shows.
    pub description: String,
    /// Seed of everything random in the run.
    pub seed: u64,
    /// The hierarchy configuration the scenario names, checked.
    pub hierarchy: HierarchyConfig,
    /// Where that configuration was read from.
    pub hierarchy_path: PathBuf,
    /// The world's MJCF file (`world.model`, resolved against the scenario's folder).
    pub model: PathBuf,
    /// The experiment's own part.
    pub experiment: E,
    /// Run even when the cost estimate exceeds the machine ([`cost::check`]).
    pub allow_large_run: bool,
    /// How the success criterion was scaled to fewer trials than written for, if it was.
    pub scaled_from: Option<ScaledFrom>,
    /// Which trials the report shows as videos (`[report] videos`).
    pub videos: Videos,
    /// The file as read, so that the checks that need the world ([`Plan::key_error`]) name
    /// the line and key as the load-time checks do.
    file: ConfigFile,
}

impl<E> Plan<E> {
    /// The scenario as a run folder stores it beside copies of its hierarchy configuration
    /// and model: the resolved text, with its `name`, its success criterion as run, and
    /// `hierarchy` and `world.model` naming those copies (paths relative to the folder), so
    /// the folder runs again as it is.
    ///
    /// `paths` (`(key, path)`) are the kind's own keys that name files outside the folder,
    /// written as the absolute paths they resolved to, so that the folder's scenario finds
    /// them from wherever it is.
    pub(crate) fn self_contained(
        &self,
        hierarchy: &str,
        model: &str,
        paths: &[(&str, &Path)],
    ) -> Result<String> {
        let quoted = |s: &str| toml_edit::Value::from(s).to_string();
        let mut sets = vec![
            format!("name={}", quoted(&self.name)),
            format!("{HIERARCHY_KEY}={}", quoted(hierarchy)),
            format!("world.model={}", quoted(model)),
        ];
        for (key, path) in paths {
            let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
            sets.push(format!("{key}={}", quoted(&absolute.to_string_lossy())));
        }
        // The criterion as run, which the folder's own trial count no longer scales.
        if let Some(scaled) = self.scaled_from {
            sets.push(format!("criteria.min_success={}", scaled.scaled));
        }
        let overrides = sets
            .iter()
            .map(|text| Override::parse(text).map_err(anyhow::Error::msg))
            .collect::<Result<Vec<_>>>()?;
        Ok(ConfigFile::from_text(&self.file.path, &self.resolved, &overrides)?.text)
    }

    /// Checks, before anything is recorded, that the hierarchy can encode demonstrations of
    /// `samples` samples, the fewest the scenario's teacher can record: a height too low for
    /// them (or D = 1) fails every trial's training, and a sweep's point after hours.
    pub(crate) fn check_encodes(&self, samples: usize) -> Result<()> {
        self.hierarchy
            .resolve_height(samples)
            .map(|_| ())
            .map_err(|e| match e {
                HsomeError::Config { field, message } => anyhow::anyhow!(
                    "{}: key `{field}`: {message} (every demonstration of this scenario has at \
                     least {samples} samples)",
                    self.hierarchy_path.display()
                ),
                other => other.into(),
            })
    }

    /// An error about `key` of the scenario, located like every load-time error: for the
    /// checks that need the loaded world (a push's body, a swim start inside the pool).
    pub(crate) fn key_error(&self, key: &str, message: impl Into<String>) -> anyhow::Error {
        self.file.key_error(key, message).into()
    }
}

/// Which trials a run's report shows as videos (`[report] videos`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Videos {
    None,
    First,
    All,
}

/// A scenario's `[report]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ReportFile {
    /// Default: each experiment's (`"first"` for tapping and the swim, `"none"` for LASA).
    pub videos: Option<Videos>,
}

/// A scenario's `[world]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WorldFile {
    /// The MJCF file, relative to the scenario file.
    pub model: String,
}

/// The keys every scenario has, as the file writes them.
pub(crate) struct Common<'a> {
    pub name: Option<&'a str>,
    pub description: &'a str,
    pub seed: u64,
    pub hierarchy: &'a str,
    pub model: &'a str,
    pub allow_large_run: bool,
    pub videos: Videos,
}

/// Finds a scenario: an existing path as it is, otherwise `scenarios/<name>.toml`.
pub(crate) fn locate(name_or_path: &str) -> Result<PathBuf> {
    let direct = PathBuf::from(name_or_path);
    if direct.is_file() || name_or_path.ends_with(".toml") {
        return Ok(direct);
    }
    let file = format!("{name_or_path}.toml");
    let candidates = [
        PathBuf::from("scenarios").join(&file),
        project_scenarios().join(&file),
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

/// The project's own `scenarios/` folder (where the binary was built), two folders above
/// this crate's, named without `..` so that messages and run folders show a plain path.
pub(crate) fn project_scenarios() -> PathBuf {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    crate_dir
        .ancestors()
        .nth(2)
        .unwrap_or(crate_dir)
        .join("scenarios")
}

/// A scenario file as read, with the `--set` overrides of the scenario applied and those
/// of the hierarchy configuration it names (`hierarchy.<key>`) kept apart, prefix removed,
/// before the kind its `experiment` key names checks the rest.
pub(crate) struct ScenarioFile {
    file: ConfigFile,
    hierarchy: Vec<Override>,
}

impl ScenarioFile {
    /// Reads `path` and applies `overrides`.
    pub(crate) fn read(path: &Path, overrides: &[Override]) -> Result<ScenarioFile> {
        let (nested, own): (Vec<_>, Vec<_>) = overrides
            .iter()
            .cloned()
            .partition(|o| o.within(HIERARCHY_KEY).is_some());
        let hierarchy = nested
            .iter()
            .filter_map(|o| o.within(HIERARCHY_KEY))
            .collect();
        Ok(ScenarioFile {
            file: ConfigFile::read(path, &own)?,
            hierarchy,
        })
    }

    /// A scenario's text as if read from `path`.
    #[cfg(test)]
    pub(crate) fn from_text(path: &Path, text: &str) -> Result<ScenarioFile> {
        Ok(ScenarioFile {
            file: ConfigFile::from_text(path, text, &[])?,
            hierarchy: Vec::new(),
        })
    }

    /// The value of its `experiment` key, if it is a string.
    pub(crate) fn experiment(&self) -> Option<&str> {
        self.file.top_level_str("experiment")
    }

    /// An error about `key`, located like every load-time error.
    pub(crate) fn key_error(&self, key: &str, message: impl Into<String>) -> anyhow::Error {
        self.file.key_error(key, message).into()
    }

    /// The file, and the overrides of its hierarchy configuration.
    pub(crate) fn into_parts(self) -> (ConfigFile, Vec<Override>) {
        (self.file, self.hierarchy)
    }
}

/// The top-level keys of every kind's scenario files, and of a hierarchy configuration
/// (`a_misplaced_key_is_named_on_its_side` keeps them in step with the files' own lists).
pub(crate) const SCENARIO_KEYS: [&str; 19] = [
    "experiment",
    "name",
    "description",
    "seed",
    "allow_large_run",
    "trials",
    "hierarchy",
    "training",
    "world",
    "demonstrator",
    "reward",
    "reproduction",
    "criteria",
    "report",
    "shapes",
    "multi_models",
    "choosing",
    "data",
    "peers",
];
pub(crate) const HIERARCHY_KEYS: [&str; 5] =
    ["stm_capacity", "height", "bottom", "layers", "discount"];

/// An override refused as an unknown field that is a key of the other file, the scenario's
/// or its hierarchy configuration's, says how to reach it (`--set bottom.rows=8` is
/// `--set hierarchy.bottom.rows=8`; the same for a sweep's `--grid`).
pub(crate) fn hint_misplaced(mut err: anyhow::Error) -> anyhow::Error {
    if let Some(e) = err.downcast_mut::<ConfigError>()
        && let Origin::Override(raw) = &e.origin
        && let Some(field) = e
            .message
            .strip_prefix("unknown field `")
            .and_then(|m| m.split('`').next())
    {
        let prefix = format!("{HIERARCHY_KEY}.");
        let hint = match raw.strip_prefix(&prefix) {
            Some(rest) if SCENARIO_KEYS.contains(&field) => Some(format!(
                "`{field}` is a key of the scenario, not of its hierarchy configuration, set \
                 as {rest}"
            )),
            None if HIERARCHY_KEYS.contains(&field) => Some(format!(
                "`{field}` is a key of the hierarchy configuration, set as {prefix}{raw}"
            )),
            _ => None,
        };
        if let Some(hint) = hint {
            e.message = format!("{}. {hint}", e.message);
        }
    }
    err
}

/// The scenario key naming the hierarchy configuration; `--set hierarchy.<key>=…` reaches
/// into that file.
const HIERARCHY_KEY: &str = "hierarchy";

/// The plan's common part around the experiment's own, with the hierarchy configuration
/// read (with `hierarchy_sets` applied to it) and the model's path resolved.
pub(crate) fn assemble<E>(
    file: ConfigFile,
    common: Common<'_>,
    experiment: E,
    hierarchy_sets: &[Override],
) -> Result<Plan<E>> {
    let path = file.path.clone();
    let name = match common.name {
        Some(name) => check_name(&file, name)?.to_owned(),
        None => path.file_stem().map_or_else(
            || "scenario".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        ),
    };
    let hierarchy_path = resolve_path(&file, HIERARCHY_KEY, common.hierarchy)?;
    let hierarchy = load_hierarchy_config(&hierarchy_path, hierarchy_sets)
        .with_context(|| format!("{}: the hierarchy it names", path.display()))?;
    Ok(Plan {
        name,
        description: common.description.to_owned(),
        seed: common.seed,
        hierarchy,
        hierarchy_path,
        model: resolve_path(&file, "world.model", common.model)?,
        experiment,
        allow_large_run: common.allow_large_run,
        scaled_from: None,
        videos: common.videos,
        resolved: file.text.clone(),
        file,
    })
}

/// Longest scenario name.
const MAX_NAME: usize = 100;

/// A scenario's `name` becomes a folder name under `runs/`: letters, digits, `-`, `_` and
/// `.`, not starting with a `.`.
fn check_name<'a>(file: &ConfigFile, name: &'a str) -> Result<&'a str, ConfigError> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    if !name.is_empty()
        && name.len() <= MAX_NAME
        && !name.starts_with('.')
        && name.chars().all(allowed)
    {
        Ok(name)
    } else {
        Err(file.key_error(
            "name",
            format!(
                "`{name}`: expected 1 to {MAX_NAME} letters, digits, `-`, `_` or `.`, not \
                 starting with `.` (it names the run's folder)"
            ),
        ))
    }
}

/// Resolves a path that key `key` of a scenario names: beside the scenario file, or, when
/// nothing is there, beside the project's own scenarios, so that a copy of one of them
/// runs from any folder.
pub(crate) fn resolve_path(
    file: &ConfigFile,
    key: &str,
    written: &str,
) -> Result<PathBuf, ConfigError> {
    let beside = relative_to(&file.path, written);
    if beside.exists() || Path::new(written).is_absolute() {
        return Ok(beside);
    }
    let scenarios = project_scenarios();
    let project = file::tidy(
        &std::fs::canonicalize(&scenarios)
            .unwrap_or(scenarios)
            .join(written),
    );
    if project.exists() {
        return Ok(project);
    }
    Err(file.key_error(
        key,
        format!(
            "`{written}` does not exist: looked for {} (beside the scenario) and {} (beside \
             the project's scenarios)",
            beside.display(),
            project.display()
        ),
    ))
}

/// The checks a plan's keys share; each error names the key and what was expected.
pub(crate) struct Checks<'a> {
    pub file: &'a ConfigFile,
}

impl Checks<'_> {
    /// A count or size in `lo..=hi`: every count has a range, so a typo (1e9 for 1) is an
    /// error at load time, never a run that exhausts the machine.
    pub fn count(&self, key: &str, v: usize, lo: usize, hi: usize) -> Result<usize, ConfigError> {
        range::count(key, v, lo, hi).map_err(|e| self.out_of_range(e))
    }

    /// A finite number in `[lo, hi]`, in `unit`.
    pub fn within(
        &self,
        key: &str,
        v: f64,
        bounds: (f64, f64),
        unit: &str,
    ) -> Result<f64, ConfigError> {
        range::within(key, v, bounds, unit).map_err(|e| self.out_of_range(e))
    }

    /// A finite number in `(0, hi]`, in `unit`.
    pub fn positive_within(
        &self,
        key: &str,
        v: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, ConfigError> {
        range::positive_within(key, v, hi, unit).map_err(|e| self.out_of_range(e))
    }

    fn out_of_range(&self, e: range::OutOfRange) -> ConfigError {
        self.file.key_error(&e.field, e.message)
    }

    /// The selection weights of Eq. 4 (`reproduction.weights`).
    pub fn weights(&self, w: Weights) -> Result<SelectionWeights, ConfigError> {
        self.core(
            "reproduction",
            SelectionWeights::new(w.lambda, w.psi, w.phi),
        )
    }

    /// A value `hsome_core` built and checked, whose fields sit at `table` in the file: its
    /// error at the key it names.
    pub fn core<T>(&self, table: &str, built: Result<T, HsomeError>) -> Result<T, ConfigError> {
        built.map_err(|e| match e {
            HsomeError::Config { field, message } => {
                self.file.key_error(&format!("{table}.{field}"), message)
            }
            other => self.file.key_error(table, other.to_string()),
        })
    }

    /// A value `sim_mujoco` checked, whose fields sit at `table` in the file: its error at
    /// the key it names.
    pub fn sim<T>(&self, table: &str, checked: Result<T, SimError>) -> Result<T, ConfigError> {
        checked.map_err(|e| match e {
            SimError::InvalidParameter { field, reason } => {
                self.file.key_error(&format!("{table}.{field}"), reason)
            }
            other => self.file.key_error(table, other.to_string()),
        })
    }

    /// `criteria.min_success` for the `trials` run. When the overrides run fewer trials
    /// than the file was written for (`written`) and leave `criteria.min_success` alone, it
    /// is scaled in proportion, rounded up, and the scaling is reported: a quick look with
    /// `--trials 2` needs no second override. Otherwise it cannot exceed the trials there
    /// are.
    pub fn min_success(
        &self,
        min: usize,
        trials: usize,
        written: usize,
        what: &str,
    ) -> Result<(usize, Option<ScaledFrom>), ConfigError> {
        if trials < written && !self.file.overridden("criteria.min_success") {
            let scaled = (min * trials).div_ceil(written);
            let from = (scaled != min).then_some(ScaledFrom {
                min_success: min,
                trials: written,
                scaled,
            });
            return Ok((scaled, from));
        }
        if min > trials {
            Err(self.file.key_error(
                "criteria.min_success",
                format!("{min} successes cannot happen in {trials} {what}"),
            ))
        } else {
            Ok((min, None))
        }
    }
}

/// The success criterion as the scenario wrote it, when fewer trials were run than it was
/// written for and it was scaled to them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ScaledFrom {
    /// `criteria.min_success` as written.
    pub min_success: usize,
    /// The trials the scenario was written for.
    pub trials: usize,
    /// What `criteria.min_success` became.
    pub scaled: usize,
}

impl ScaledFrom {
    /// What the report says of it.
    pub(crate) fn note(this: Option<&ScaledFrom>) -> String {
        this.map_or_else(String::new, |s| {
            format!(
                " (scaled from {} of {}: fewer trials were run than the scenario was written \
                 for)",
                s.min_success, s.trials
            )
        })
    }
}
