//! `hsome compare`: two run folders side by side: which inputs differ (the keys of their
//! `scenario.toml` and `hierarchy.toml`), their outcomes and their measures, from the files
//! each folder stores.

use anyhow::{Context, Result, bail};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::kind::Tally;
use crate::kinds;
use crate::report::stored;
use crate::stats::{self, Share};

/// The comparison of run folders `a` and `b`, as Markdown tables.
///
/// # Errors
/// If either folder lacks a readable `summary.json`, `scenario.toml` or `hierarchy.toml`, or
/// the two ran different experiments.
pub fn compare(a: &Path, b: &Path) -> Result<String> {
    for folder in [a, b] {
        crate::run_folder::check_finished(folder)?;
    }
    let (sa, sb) = (kinds::summary(a)?, kinds::summary(b)?);
    if sa.experiment() != sb.experiment() {
        bail!(
            "{} is a {} run and {} a {} run: only runs of one experiment compare",
            a.display(),
            sa.experiment(),
            b.display(),
            sb.experiment()
        );
    }
    let mut out = String::new();
    let _ = writeln!(out, "a: {}\nb: {}\n", a.display(), b.display());
    let _ = writeln!(out, "## Inputs that differ\n");
    let mut differ = Vec::new();
    for file in ["scenario.toml", "hierarchy.toml"] {
        let (ka, kb) = (toml_keys(&a.join(file))?, toml_keys(&b.join(file))?);
        let keys: std::collections::BTreeSet<&String> = ka.keys().chain(kb.keys()).collect();
        for key in keys {
            let (va, vb) = (ka.get(key), kb.get(key));
            if va != vb {
                // A `|` inside a value would end its table cell.
                let show =
                    |v: Option<&String>| v.map_or("(absent)".to_owned(), |v| v.replace('|', "\\|"));
                differ.push(format!("| {file} | {key} | {} | {} |", show(va), show(vb)));
            }
        }
    }
    // The world's model is compared whole: its keys are MuJoCo's, not this project's.
    let model = |folder: &Path| std::fs::read(folder.join("model.xml")).ok();
    if model(a) != model(b) {
        differ.push("| model.xml | (the whole file) | | differs |".to_owned());
    }
    if differ.is_empty() {
        let _ = writeln!(
            out,
            "none: both ran the same scenario and hierarchy configuration"
        );
    } else {
        let _ = writeln!(out, "| file | key | a | b |\n|---|---|---|---|");
        for row in &differ {
            let _ = writeln!(out, "{row}");
        }
    }
    let _ = writeln!(out, "\n## Outcomes\n");
    let _ = writeln!(out, "| | a | b | b − a | p |\n|---|---|---|---|---|");
    let (na, nb) = (sa.trials(), sb.trials());
    let _ = writeln!(
        out,
        "| trials | {na} | {nb} | {} | |",
        short(nb as f64 - na as f64)
    );
    let _ = writeln!(
        out,
        "| criteria_met | {} | {} | {} | |",
        sa.criteria_met(),
        sb.criteria_met(),
        if sa.criteria_met() == sb.criteria_met() {
            "same"
        } else {
            "differs"
        }
    );
    let mut counts = vec![("success".to_owned(), sa.success(), sb.success())];
    // Each side's counts, in their kind's order; one missing on a side counts 0 there.
    let (ta, tb) = (sa.tallies(), sb.tallies());
    let mut tallies: Vec<(usize, &str)> = ta
        .iter()
        .chain(&tb)
        .map(|t| (t.order, t.label.as_str()))
        .collect();
    tallies.sort_unstable();
    tallies.dedup();
    for (_, label) in tallies {
        let get = |side: &[Tally]| {
            side.iter()
                .find(|t| t.label == label)
                .map_or(0, |t| t.count)
        };
        counts.push((label.to_owned(), get(&ta), get(&tb)));
    }
    for (name, ka, kb) in counts {
        let (a, b) = (Share::new(ka.min(na), na), Share::new(kb.min(nb), nb));
        let p = stats::fisher(a, b).map_or("—".to_owned(), stats::p_value);
        let _ = writeln!(
            out,
            "| {name} | {ka} ({}) | {kb} ({}) | {} | {p} |",
            a.interval(),
            b.interval(),
            short(kb as f64 - ka as f64)
        );
    }
    let _ = writeln!(
        out,
        "\nEach count is of trials, with Wilson's 95 % interval of its share; *p*: Fisher's exact \
         test (two-sided) that a and b share one rate, so a small p says the difference is \
         unlikely to be the seeds' luck alone."
    );
    let ((ja, left_out), (jb, _)) = (sa.compared()?, sb.compared()?);
    let _ = writeln!(
        out,
        "\n## Measures\n\nNumbers of summary.json (per-trial ones as the mean over trials, \
         `per_trial.*`) and the bottom maps' medians of som.json (`som.*`).{}{left_out}\n",
        if left_out.is_empty() { "" } else { " " }
    );
    let _ = writeln!(out, "| measure | a | b | b − a |\n|---|---|---|---|");
    let (ma, mb) = (measures(a, &ja)?, measures(b, &jb)?);
    let keys: std::collections::BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
    for key in keys {
        let (va, vb) = (ma.get(key), mb.get(key));
        let show = |v: Option<&f64>| v.map_or("—".to_owned(), |v| short(*v));
        let d = match (va, vb) {
            (Some(x), Some(y)) => short(y - x),
            _ => "—".to_owned(),
        };
        let _ = writeln!(out, "| {key} | {} | {} | {d} |", show(va), show(vb));
    }
    Ok(out)
}

/// A number in at most 4 significant decimals, without trailing zeros.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    if v.fract() == 0.0 && v.abs() < 1e12 {
        return format!("{v:.0}");
    }
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// Every key of a TOML file, dotted (`reproduction.weights.lambda`), with its value as TOML
/// writes it.
fn toml_keys(path: &Path) -> Result<BTreeMap<String, String>> {
    let text = crate::input::read_text(path, "a run's inputs", crate::input::MAX_TEXT_BYTES)?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not valid TOML", path.display()))?;
    let mut keys = BTreeMap::new();
    flatten_toml("", &toml::Value::Table(table), &mut keys);
    Ok(keys)
}

fn flatten_toml(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_toml(&key, v, out);
            }
        }
        other => {
            out.insert(prefix.to_owned(), other.to_string());
        }
    }
}

/// The numbers of a summary, dotted, per-trial ones averaged over the trials; and the
/// medians of `som.json` if the folder has one.
fn measures(folder: &Path, summary: &Value) -> Result<BTreeMap<String, f64>> {
    let mut out = BTreeMap::new();
    if let Value::Object(fields) = summary {
        for (k, v) in fields {
            match k.as_str() {
                "per_trial" | "criteria" | "seed" | "trials" | "success" | "criteria_met"
                | "tap_counts" => {}
                _ => flatten_numbers(k, v, &mut out),
            }
        }
    }
    let mut sums: BTreeMap<String, (f64, usize)> = BTreeMap::new();
    for t in summary["per_trial"]
        .as_array()
        .map_or(&[][..], Vec::as_slice)
    {
        let mut one = BTreeMap::new();
        flatten_numbers("per_trial", t, &mut one);
        for (k, v) in one {
            let e = sums.entry(k).or_default();
            e.0 += v;
            e.1 += 1;
        }
    }
    for (k, (sum, n)) in sums {
        if k != "per_trial.trial" && k != "per_trial.start" {
            out.insert(k, sum / n as f64);
        }
    }
    if folder.join("som.json").is_file() {
        let som = stored::json(folder, "som.json")?;
        flatten_numbers("som", &som["median"], &mut out);
    }
    Ok(out)
}

/// Numeric leaves of `value` under dotted keys; booleans count as 0 or 1, lists of numbers
/// by index.
fn flatten_numbers(prefix: &str, value: &Value, out: &mut BTreeMap<String, f64>) {
    match value {
        Value::Number(n) => {
            if let Some(v) = n.as_f64() {
                out.insert(prefix.to_owned(), v);
            }
        }
        Value::Bool(b) => {
            out.insert(prefix.to_owned(), f64::from(u8::from(*b)));
        }
        Value::Object(fields) => {
            for (k, v) in fields {
                flatten_numbers(&format!("{prefix}.{k}"), v, out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                flatten_numbers(&format!("{prefix}.{i}"), v, out);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_keys_are_dotted() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, "seed = 3\n[reproduction.weights]\nlambda = 0.1\n").unwrap();
        let keys = toml_keys(&path).unwrap();
        assert_eq!(keys["seed"], "3");
        assert_eq!(keys["reproduction.weights.lambda"], "0.1");
    }

    #[test]
    fn a_folder_without_a_summary_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let err = format!("{:#}", compare(dir.path(), dir.path()).unwrap_err());
        assert!(err.contains("not a finished run folder"), "{err}");
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(short(2.0), "2");
        assert_eq!(short(0.123456), "0.1235");
        assert_eq!(short(-0.5), "-0.5");
    }
}
