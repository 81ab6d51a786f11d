//! HSOME on a researcher's own data: train a hierarchy from demonstration CSVs (`hsome
//! train`) and replay it under a sequence of observations (`hsome recall`).

use crate::demo_csv;
use crate::plan::load_hierarchy_config;
use anyhow::{Context, Result, bail};
use hsome_core::{Hierarchy, Recall, RecallConfig, SelectionWeights};
use std::path::Path;

/// `hsome train`: demonstrations (a CSV file or a folder of them) to a saved hierarchy.
pub fn train(config: &Path, demos: &Path, out: &Path) -> Result<Hierarchy> {
    let config = load_hierarchy_config(config, &[])?;
    let set = demo_csv::read(demos)?;
    let hierarchy = Hierarchy::train(&config, &set)
        .with_context(|| format!("training on {}", demos.display()))?;
    hierarchy.save(out)?;
    Ok(hierarchy)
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

/// `hsome recall`: one reproduction step per observation row; writes the chosen node, the
/// command, and the four selection terms of the winner.
pub fn recall(
    model: &Path,
    observations: &Path,
    config: RecallConfig,
    out: &Path,
) -> Result<usize> {
    let hierarchy = Hierarchy::load(model)?;
    let rows = demo_csv::read_observations(observations, hierarchy.observation_names())
        .with_context(|| format!("the observations for {}", model.display()))?;
    let mut recall = Recall::new(&hierarchy, config)?;
    let mut writer =
        csv::Writer::from_path(out).with_context(|| format!("creating {}", out.display()))?;
    let mut header = vec!["step".to_owned(), "node".to_owned()];
    header.extend(hierarchy.action_names().iter().map(|n| format!("act.{n}")));
    header.extend(["im", "hm", "dr", "ap"].map(String::from));
    writer.write_record(&header)?;
    for (t, observation) in rows.iter().enumerate() {
        let step = recall.step(observation)?;
        let mut row = vec![t.to_string(), step.winner.to_string()];
        row.extend(step.command.iter().map(f64::to_string));
        row.extend(
            [
                step.input_match,
                step.historical_match,
                step.discounted_reward,
                step.activation_potential,
            ]
            .map(|v| v.to_string()),
        );
        writer.write_record(&row)?;
    }
    writer
        .flush()
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(rows.len())
}
