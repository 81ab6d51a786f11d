//! HSOME on a researcher's own data: train a hierarchy from demonstration CSVs (`hsome
//! train`) and replay it under a sequence of observations (`hsome recall`).

use crate::demo_csv;
use crate::output;
use crate::plan::{cost, load_hierarchy_config};
use anyhow::{Context, Result, bail};
use hsome_core::readable;
use hsome_core::{Hierarchy, HierarchyConfig, Recall, RecallConfig, SelectionWeights, TrainingSet};
use std::path::Path;

/// `hsome train`: demonstrations (a CSV file or a folder of them) to a saved hierarchy.
/// The model is written whole or not at all, and never over one of the inputs. A training
/// estimated at more than a day (`cost::MAX_TRAINING_WORK`) is refused unless `force`.
pub fn train(config_path: &Path, demos: &Path, out: &Path, force: bool) -> Result<Hierarchy> {
    let file = output::check_output_file(
        "--out",
        out,
        &[("--config", config_path), ("--demos", demos)],
    )?;
    let config = load_hierarchy_config(config_path, &[])?;
    let set = demo_csv::read(demos)?;
    let name = config_path.display().to_string();
    let force = Force {
        forced: force,
        config: &name,
        how: "give --force",
    };
    let hierarchy = train_checked(&config, &set, force)
        .with_context(|| format!("training on {}", demos.display()))?;
    create_parent(&file)?;
    output::write_atomically(&file, hierarchy.to_json_string().as_bytes())?;
    Ok(hierarchy)
}

/// How the caller asks for a training beyond the cost check, and how it names the
/// configuration: the refusal's words.
#[derive(Debug, Clone, Copy)]
pub struct Force<'a> {
    pub forced: bool,
    /// The configuration, as the caller gave it (a file, `the config dict`).
    pub config: &'a str,
    /// How to force it (`give --force`, `pass force=True`).
    pub how: &'a str,
}

/// Trains `config` on `set`, refusing a training estimated at more than a day
/// (`cost::MAX_TRAINING_WORK`) unless forced.
pub fn train_checked(
    config: &HierarchyConfig,
    set: &TrainingSet,
    force: Force<'_>,
) -> Result<Hierarchy> {
    let maps = cost::Maps {
        config,
        count: 1,
        dim: set.observation_names().len() + set.action_names().len() + 1,
    };
    if let Some(problem) = cost::training_problem(maps.work()).filter(|_| !force.forced) {
        bail!(
            "{}: the bottom map {problem}; check its rows, cols and steps, or {} for a \
             deliberate big one",
            force.config,
            force.how
        );
    }
    Ok(Hierarchy::train(config, set)?)
}

/// Reads a hierarchy written by `hsome train` (or [`Hierarchy::save`]); `what` names the
/// argument in errors (`--model`).
pub fn load_model(path: &Path, what: &str) -> Result<Hierarchy> {
    let json = crate::input::read_text(path, what, crate::input::MAX_DATA_BYTES)?;
    Hierarchy::from_json_str(&json).with_context(|| format!("{what} {}", path.display()))
}

fn create_parent(out: &Path) -> Result<()> {
    match out.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display())),
        _ => Ok(()),
    }
}

/// Parses `λ,ψ,φ` selection weights.
pub fn parse_weights(text: &str) -> Result<SelectionWeights> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Vec<f64> = parts
        .iter()
        .map(|p| {
            p.parse::<f64>()
                .with_context(|| format!("--weights {text}: `{p}` is not a number"))
        })
        .collect::<Result<_>>()?;
    let [lambda, psi, phi] = values[..] else {
        bail!("--weights {text}: expected three numbers λ,ψ,φ (e.g. 0.1,0.9,0)");
    };
    SelectionWeights::new(lambda, psi, phi).with_context(|| format!("--weights {text}"))
}

/// What `hsome recall` did: the steps replayed, and a warning per observation channel that
/// left the range the demonstrations covered.
#[derive(Debug)]
pub struct Recalled {
    pub steps: usize,
    pub warnings: Vec<String>,
}

/// How far beyond its demonstrated range, in ranges, a reading is worth a warning.
const FAR_OUTSIDE: f64 = 0.5;

/// `hsome recall`: one reproduction step per observation row; writes the chosen node, the
/// command, and the four selection terms of the winner.
pub fn recall(
    model: &Path,
    observations: &Path,
    config: RecallConfig,
    out: &Path,
) -> Result<Recalled> {
    let file = output::check_output_file(
        "--out",
        out,
        &[("--model", model), ("--observations", observations)],
    )?;
    let hierarchy = load_model(model, "--model")?;
    let rows = demo_csv::read_observations(observations, hierarchy.observation_names())
        .with_context(|| format!("the observations for {}", model.display()))?;
    let warnings = outside_the_demonstrations(&hierarchy, &rows);
    let mut recall = Recall::new(&hierarchy, config)?;
    let mut table = csv::Writer::from_writer(Vec::new());
    let episodes = rows.iter().any(|r| r.episode.is_some());
    let mut header = Vec::new();
    if episodes {
        header.push("demo".to_owned());
    }
    header.extend(["step".to_owned(), "node".to_owned()]);
    header.extend(hierarchy.action_names().iter().map(|n| format!("act.{n}")));
    header.extend(["im", "hm", "dr", "ap"].map(String::from));
    table.write_record(&header)?;
    for (t, observation) in rows.iter().enumerate() {
        // Each episode (a new value of the `demo` column) is its own reproduction: the
        // short-term memory starts empty, as in the experiments' trials.
        if t > 0 && observation.episode != rows[t - 1].episode {
            recall.reset();
        }
        let step = recall
            .step(&observation.values)
            .with_context(|| format!("{}: observation row {}", observations.display(), t + 1))?;
        let mut row = Vec::new();
        if let Some(e) = &observation.episode {
            row.push(e.clone());
        }
        row.extend([step.step.to_string(), step.winner.to_string()]);
        row.extend(step.command.iter().copied().map(readable));
        row.extend(
            [
                step.input_match,
                step.historical_match,
                step.discounted_reward,
                step.activation_potential,
            ]
            .map(readable),
        );
        table.write_record(&row)?;
    }
    // The whole table is in memory (a row per observation row, which is already there), so
    // the file is written at once, whole or not at all.
    let bytes = table.into_inner().context("assembling the replay table")?;
    create_parent(&file)?;
    output::write_atomically(&file, &bytes)?;
    Ok(Recalled {
        steps: rows.len(),
        warnings,
    })
}

/// A sentence per observation channel whose readings lie more than [`FAR_OUTSIDE`] of its
/// demonstrated range outside it: the hierarchy was never shown such an input, and its
/// choice there says little.
fn outside_the_demonstrations(
    hierarchy: &Hierarchy,
    rows: &[demo_csv::ObservationRow],
) -> Vec<String> {
    let names = hierarchy.observation_names();
    (0..names.len())
        .filter_map(|k| {
            let (lo, hi) = hierarchy.observation_range(k);
            let span = hi - lo;
            let beyond = |v: f64| ((lo - v).max(v - hi) / span).max(0.0);
            let far: Vec<(usize, f64)> = rows
                .iter()
                .enumerate()
                .map(|(i, r)| (i, beyond(r.values[k])))
                .filter(|(_, b)| *b > FAR_OUTSIDE)
                .collect();
            let (row, most) = far.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1))?;
            Some(format!(
                "observation `{}`: {} of {} rows lie more than {FAR_OUTSIDE} of its demonstrated \
                 range [{}, {}] outside it (farthest: row {}, {} ranges beyond)",
                names[k],
                far.len(),
                rows.len(),
                readable(lo),
                readable(hi),
                row + 1,
                readable(most)
            ))
        })
        .collect()
}
