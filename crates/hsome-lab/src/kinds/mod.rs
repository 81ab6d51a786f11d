//! The registry of experiment kinds: a scenario's `experiment = "<name>"` names one of
//! [`KINDS`]. A new kind is a folder here with an `impl Experiment`, and one line in each
//! of the two lists below.

pub(crate) mod lasa;
pub(crate) mod swim;
pub(crate) mod tapping;

use crate::kind::{Kind, RunSummary, Scenario};
use crate::plan::{self, Override, ScenarioFile};
use anyhow::Result;
use std::path::Path;

/// Every experiment kind, by the name its scenarios give.
pub(crate) static KINDS: &[&dyn Kind] = &[&tapping::Tapping, &swim::Swim, &lasa::Lasa];

/// The kind named `name`.
pub(crate) fn find(name: &str) -> Option<&'static dyn Kind> {
    KINDS.iter().copied().find(|k| k.name() == name)
}

/// The kinds' names, as an error message lists them (`"tapping" or "swim"`).
fn names() -> String {
    let quoted: Vec<String> = KINDS.iter().map(|k| format!("\"{}\"", k.name())).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// Reads, overrides and checks a scenario file of any kind. Overrides of
/// `hierarchy.<key>` apply to the hierarchy configuration the scenario names; the rest to
/// the scenario.
pub(crate) fn load(path: &Path, overrides: &[Override]) -> Result<Box<dyn Scenario>> {
    from_file(ScenarioFile::read(path, overrides)?)
}

/// Checks a scenario's text as if read from `path` (paths in it resolve against `path`'s
/// folder).
#[cfg(test)]
pub(crate) fn load_text(path: &Path, text: &str) -> Result<Box<dyn Scenario>> {
    from_file(ScenarioFile::from_text(path, text)?)
}

fn from_file(file: ScenarioFile) -> Result<Box<dyn Scenario>> {
    let kind = match file.experiment() {
        Some(name) => find(name).ok_or_else(|| {
            file.key_error(
                "experiment",
                format!("`{name}` is not an experiment; expected {}", names()),
            )
        })?,
        None => {
            return Err(file.key_error(
                "experiment",
                format!("missing: expected experiment = {}", names()),
            ));
        }
    };
    let (file, hierarchy) = file.into_parts();
    kind.plan(file, &hierarchy).map_err(plan::hint_misplaced)
}

/// The kind of the run folder `folder`, as its `summary.json` names it.
fn kind_of(folder: &Path) -> Result<&'static dyn Kind> {
    /// The one key every kind's summary has.
    #[derive(serde::Deserialize)]
    struct Named {
        experiment: String,
    }
    let named: Named = crate::report::stored::summary(folder)?;
    find(&named.experiment).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: `experiment` is \"{}\", expected {}",
            folder.join("summary.json").display(),
            named.experiment,
            names()
        )
    })
}

/// The figures of the run folder `folder`, drawn by the kind its `summary.json` names.
pub(crate) fn figures(folder: &Path) -> Result<Vec<crate::report::Drawn>> {
    kind_of(folder)?.figures(folder)
}

/// The `summary.json` of the run folder `folder`, read by the kind it names.
pub(crate) fn summary(folder: &Path) -> Result<Box<dyn RunSummary>> {
    kind_of(folder)?.summary(folder)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::plan::{HIERARCHY_KEYS, SCENARIO_KEYS, Videos, project_scenarios};

    fn error(scenario: &str, set: &str) -> String {
        let path = project_scenarios().join(scenario);
        let err = load(&path, &[Override::parse(set).unwrap()]).err().unwrap();
        format!("{err:#}")
    }

    /// The keys a file's own "unknown field" error lists as expected.
    fn expected(message: &str) -> Vec<String> {
        let list = message.split("expected one of ").nth(1).unwrap();
        let list = list.split(". ").next().unwrap();
        list.split(", ")
            .map(|k| k.trim_matches('`').to_owned())
            .collect()
    }

    #[test]
    fn the_tapping_and_swim_reports_show_their_first_trial_and_lasa_none() {
        let videos = |scenario: &str| {
            let path = project_scenarios().join(scenario);
            load(&path, &[]).unwrap().videos()
        };
        for scenario in ["double-tap.toml", "single-tap.toml", "swim.toml"] {
            assert_eq!(videos(scenario), Videos::First, "{scenario}");
        }
        assert_eq!(videos("lasa.toml"), Videos::None);
    }

    #[test]
    fn a_misplaced_key_is_named_on_its_side() {
        let tapping = error("double-tap.toml", "zzz=1");
        let swim = error("swim.toml", "zzz=1");
        let lasa = error("lasa.toml", "zzz=1");
        let hierarchy = error("double-tap.toml", "hierarchy.zzz=1");
        // The lists above are the files' own.
        let mut scenario = expected(&tapping);
        scenario.extend(expected(&swim));
        scenario.extend(expected(&lasa));
        scenario.sort();
        scenario.dedup();
        let mut ours = SCENARIO_KEYS.map(String::from).to_vec();
        ours.sort();
        assert_eq!(scenario, ours);
        assert_eq!(expected(&hierarchy), HIERARCHY_KEYS.map(String::from));
        // A typo gets no hint.
        for e in [&tapping, &swim, &lasa, &hierarchy] {
            assert!(!e.contains("is a key of"), "{e}");
        }
        let e = error("double-tap.toml", "bottom.rows=8");
        assert!(
            e.ends_with(
                "`bottom` is a key of the hierarchy configuration, set as hierarchy.bottom.rows=8"
            ),
            "{e}"
        );
        let e = error("swim.toml", "hierarchy.reproduction.duration=5");
        assert!(
            e.ends_with(
                "`reproduction` is a key of the scenario, not of its hierarchy configuration, \
                 set as reproduction.duration=5"
            ),
            "{e}"
        );
    }
}
