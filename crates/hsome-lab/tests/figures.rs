//! What a run folder offers a researcher after the run: outcomes by tap number, the bottom
//! maps' diagnostics, figures that `hsome plot` redraws from the folder's own files exactly
//! as the run drew them, and `hsome compare` of two runs.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{hsome, repo};

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A two-trial double tap (a few seconds), with `sets` overrides.
fn double_tap(out: &Path, sets: &[&str]) -> Value {
    let mut extra = vec!["--set", "criteria.min_success=0"];
    for s in sets {
        extra.extend(["--set", s]);
    }
    let scenario = repo("scenarios/double-tap.toml");
    ok(&common::double_tap(&scenario, out, &extra).output().unwrap());
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn figures(folder: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg" || e == "png"))
        .collect();
    files.sort();
    files
}

#[test]
fn a_triple_tap_is_counted_by_tap_number_and_its_maps_are_diagnosed() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let s = double_tap(&run, &["demonstrator.taps=3", "criteria.taps=3"]);
    // Keys in tap order, then diverged; they count every trial, as `outcomes` does.
    let by_taps = s["outcomes_by_taps"].as_object().unwrap();
    let keys: Vec<&str> = by_taps.keys().map(String::as_str).collect();
    assert_eq!(keys, ["0", "1", "2", "3", "diverged"], "{by_taps:?}");
    let counted: u64 = by_taps.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(counted, 2);
    for t in s["per_trial"].as_array().unwrap() {
        if t["outcome"] != "diverged" {
            let key = t["taps"].to_string();
            assert!(by_taps[&key].as_u64().unwrap() > 0, "{t}");
        }
    }
    let outcomes: u64 = s["outcomes"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(outcomes, 2);
    let report = std::fs::read_to_string(run.join("report.md")).unwrap();
    assert!(report.contains("| 3 | other |"), "{report}");
    assert!(
        report.contains(" of 2 trials (95 % CI ") && report.contains(") met the criteria (3 taps"),
        "{report}"
    );
    // Every class's share with its interval; 2 of 2 cannot be narrower than 34-100 %.
    assert!(
        report.contains("| trials (of 2) | share (95 % CI) |"),
        "{report}"
    );
    assert!(report.contains("*taps*:") && report.contains("*in step*:"));

    // One bottom map per trial, each diagnosed against its own demonstration.
    let som: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("som.json")).unwrap()).unwrap();
    let maps = som["maps"].as_array().unwrap();
    assert_eq!(maps.len(), 2);
    for m in maps {
        let nodes = (m["rows"].as_u64().unwrap() * m["cols"].as_u64().unwrap()) as usize;
        let hits: u64 = m["hits"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h.as_u64().unwrap())
            .sum();
        assert_eq!(hits, m["samples"].as_u64().unwrap());
        assert_eq!(m["u_matrix"].as_array().unwrap().len(), nodes);
        let te = m["topographic_error"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&te), "{te}");
        assert!(m["quantisation_error"].as_f64().unwrap() > 0.0);
    }
    assert!(som["median"]["quantisation_error"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(run.join("som.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.starts_with("map,rows,cols,samples,quantisation_error,topographic_error"));
}

#[test]
fn plot_redraws_a_runs_figures_and_compare_shows_what_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    double_tap(&a, &["seed=1"]);
    double_tap(&b, &["seed=2"]);
    let drawn = figures(&a);
    let stems: Vec<String> = drawn
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for stem in ["profiles", "historical-match", "task-space", "som"] {
        for ext in ["svg", "png"] {
            assert!(stems.contains(&format!("{stem}.{ext}")), "{stems:?}");
        }
    }

    // Redrawn elsewhere from the folder's files: every SVG byte for byte the run's.
    let redraw = tmp.path().join("redraw");
    let printed = ok(&hsome(&[
        "plot",
        a.to_str().unwrap(),
        "--out",
        redraw.to_str().unwrap(),
    ]));
    assert!(printed.contains("profiles.svg"), "{printed}");
    let redrawn = figures(&redraw);
    assert_eq!(redrawn.len(), drawn.len());
    for (x, y) in drawn.iter().zip(&redrawn) {
        assert_eq!(x.file_name(), y.file_name());
        if x.extension().is_some_and(|e| e == "svg") {
            assert!(
                std::fs::read(x).unwrap() == std::fs::read(y).unwrap(),
                "{} differs from the run's",
                y.display()
            );
        }
    }
    // And in place, by default.
    ok(&hsome(&["plot", a.to_str().unwrap()]));
    assert_eq!(
        std::fs::read(a.join("profiles.svg")).unwrap(),
        std::fs::read(redraw.join("profiles.svg")).unwrap()
    );
    // A folder that is no run folder is named.
    let err = hsome(&["plot", tmp.path().to_str().unwrap()]);
    assert!(!err.status.success());
    assert!(
        String::from_utf8_lossy(&err.stderr).contains("not a finished run folder"),
        "{}",
        String::from_utf8_lossy(&err.stderr)
    );

    let table = ok(&hsome(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]));
    assert!(
        table.contains("| scenario.toml | seed | 1 | 2 |"),
        "{table}"
    );
    assert!(!table.contains("hierarchy.toml |"), "{table}");
    assert!(table.contains("| trials | 2 | 2 | 0 |"), "{table}");
    assert!(table.contains("| trials with 2 taps |"), "{table}");
    assert!(table.contains("| per_trial.rest_error |"), "{table}");
    assert!(table.contains("| som.quantisation_error |"), "{table}");
    let same = ok(&hsome(&[
        "compare",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
    ]));
    assert!(same.contains("none: both ran the same"), "{same}");
    // One run against itself: every count the same, and Fisher's test finds no difference.
    let success = same.lines().find(|l| l.starts_with("| success |")).unwrap();
    assert!(success.ends_with("| 0 | 1.00 |"), "{same}");
    assert!(
        success.contains(" %) | "),
        "each count with its interval: {success}"
    );
    assert!(!table.contains("model.xml"), "same model: {table}");
    // The model is compared too, as a whole file.
    let model = b.join("model.xml");
    let xml = std::fs::read_to_string(&model).unwrap();
    std::fs::write(&model, xml.replace("timestep=", "timestep= ")).unwrap();
    let table = ok(&hsome(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]));
    assert!(
        table.contains("| model.xml | (the whole file) | | differs |"),
        "{table}"
    );
}
