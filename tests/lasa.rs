//! The LASA handwriting benchmark end to end on shapes the settings were not chosen on:
//! HSOME drives the point from every held-out start along the shape towards the goal, the
//! scores are what the run folder's files say, a perturbed start moves every method's start
//! alike, the peers' files are checked before they are scored, and the threads change
//! nothing.
#![allow(clippy::unwrap_used)]

use regressions::{Run, run};
use std::collections::HashMap;

/// Two judging shapes: 14 folds, about a second.
const SHAPES: &str = "shapes=[\"Sine\", \"Worm\"]";

/// `(shape, index) -> positions` of a run folder's CSV (`data.csv` by demo,
/// `trajectories.csv` by fold, one method).
fn paths(
    r: &Run,
    file: &str,
    index: &str,
    method: Option<&str>,
) -> HashMap<(String, usize), Vec<[f64; 2]>> {
    let mut reader = csv::Reader::from_path(r.folder.join(file)).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (shape, k, x, y) = (col("shape"), col(index), col("x"), col("y"));
    let m = header.iter().position(|h| h == "method");
    let mut out: HashMap<(String, usize), Vec<[f64; 2]>> = HashMap::new();
    for row in reader.records() {
        let row = row.unwrap();
        if let (Some(m), Some(method)) = (m, method)
            && &row[m] != method
        {
            continue;
        }
        out.entry((row[shape].to_owned(), row[k].parse().unwrap()))
            .or_default()
            .push([row[x].parse().unwrap(), row[y].parse().unwrap()]);
    }
    out
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn hsome_follows_each_held_out_shape_from_its_start_towards_the_goal() {
    let r = run("lasa", &[SHAPES], 2);
    assert_eq!(r.count("trials"), 14);
    // The scenario's floor, scaled to 14 folds: 2 reach the goal (measured: 2).
    assert_eq!(r.summary["criteria_met"], true, "{}", r.table);
    let methods = &r.summary["methods"];
    assert_eq!(methods["hsome"]["folds"], 14);
    assert_eq!(methods["hsome"]["judging"]["folds"], 14);
    assert_eq!(methods["hsome"]["choosing"]["folds"], 0);
    let demos = paths(&r, "data.csv", "demo", None);
    let hsome = paths(&r, "trajectories.csv", "fold", Some("hsome"));
    assert_eq!(hsome.len(), 14);
    let mut rmse_still = 0.0;
    let mut rmse_hsome = 0.0;
    let mut ratios = Vec::new();
    for ((shape, k), path) in &hsome {
        let demo = &demos[&(shape.clone(), *k)];
        assert_eq!(path.len(), demo.len());
        // It starts where the held-out demonstration starts, ...
        assert!(distance(path[0], demo[0]) < 1e-9, "{shape} {k}");
        // ... and ends nearer the goal than it began.
        let end = distance(*path.last().unwrap(), [0.0, 0.0]);
        let ratio = end / distance(demo[0], [0.0, 0.0]);
        eprintln!("{shape} {k}: ends {end:.2} from the goal, {ratio:.3} of its start's distance");
        assert!(ratio < 0.5, "{shape} {k}: {end}");
        ratios.push(ratio);
        let rmse = |p: &[[f64; 2]]| {
            (p.iter()
                .zip(demo)
                .map(|(a, b)| distance(*a, *b).powi(2))
                .sum::<f64>()
                / p.len() as f64)
                .sqrt()
        };
        rmse_hsome += rmse(path);
        rmse_still += rmse(&vec![demo[0]; demo.len()]);
    }
    let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(mean_ratio < 0.15, "{mean_ratio}");
    // Along the shape, not merely towards the goal: far closer than standing at the start.
    assert!(
        rmse_hsome < 0.3 * rmse_still,
        "{rmse_hsome} vs {rmse_still}"
    );
    // The summary's RMSE is the mean of the folds' as the files hold them.
    let mean_rmse = methods["hsome"]["rmse"].as_f64().unwrap();
    assert!(
        (mean_rmse - rmse_hsome / 14.0).abs() < 1e-6 * mean_rmse,
        "{mean_rmse}"
    );
    for file in [
        "lasa-hsome.png",
        "lasa-mean.png",
        "lasa-scores.png",
        "report.md",
        "folds.csv",
    ] {
        assert!(r.folder.join(file).is_file(), "{file}");
    }
}

#[test]
fn a_perturbed_start_moves_every_fold_by_the_offset_and_the_threads_change_nothing() {
    let base = run("lasa", &[SHAPES], 1);
    let moved = run("lasa", &[SHAPES, "reproduction.start_offset=5.0"], 2);
    let again = run("lasa", &[SHAPES, "reproduction.start_offset=5.0"], 1);
    assert_eq!(moved.text("summary.json"), again.text("summary.json"));
    assert_eq!(
        moved.text("trajectories.csv"),
        again.text("trajectories.csv")
    );
    let folds = |r: &Run| r.summary["per_fold"].as_array().unwrap().clone();
    for (a, b) in folds(&base).iter().zip(folds(&moved)) {
        let start = |f: &serde_json::Value| {
            let s = f["start"].as_array().unwrap();
            [s[0].as_f64().unwrap(), s[1].as_f64().unwrap()]
        };
        assert!((distance(start(a), start(&b)) - 5.0).abs() < 1e-9);
        // The mean of the training demonstrations ignores the start: scored the same.
        assert_eq!(a["scores"]["mean"], b["scores"]["mean"]);
    }
    let hsome = |r: &Run| r.summary["methods"]["hsome"]["dtw"].as_f64().unwrap();
    assert_ne!(hsome(&base), hsome(&moved));

    // `hsome compare` puts the offset and the methods' means side by side, not each fold's
    // or each shape's scores.
    let table = hsome_lab::compare::compare(&base.folder, &moved.folder).unwrap();
    assert!(
        table.contains("| scenario.toml | reproduction.start_offset | 0.0 | 5.0 |"),
        "{table}"
    );
    assert!(table.contains("| methods.hsome.dtw | "), "{table}");
    assert!(table.contains("| methods.hsome.judging.dtw | "), "{table}");
    assert!(
        !table.contains("per_fold.") && !table.contains(".per_shape."),
        "{table}"
    );
    assert!(
        table.contains("Each fold's and each shape's scores are left out"),
        "{table}"
    );
}

/// A stand-in for the peers' script (Python's standard library only): a straight line from
/// the start to the goal as `dmp`, and, when asked, one sample short.
const FAKE_PEERS: &str = r#"
import csv, json, sys
request = json.load(open(sys.argv[1]))
out = sys.argv[2]
short = request["settings"]["dmp"]["n_weights_per_dim"] == 99
with open(out + "/trajectories.csv", "w", newline="") as f, open(out + "/timing.csv", "w", newline="") as t:
    w, tw = csv.writer(f), csv.writer(t)
    w.writerow(["method", "shape", "fold", "sample", "x", "y"])
    tw.writerow(["method", "shape", "fold", "fit_s", "reproduce_s"])
    for fold in request["folds"]:
        n = fold["samples"] - (1 if short else 0)
        (x0, y0), (x1, y1) = fold["start"], fold["goal"]
        for i in range(n):
            u = i / (fold["samples"] - 1)
            w.writerow(["dmp", fold["shape"], fold["fold"], i, x0 + u * (x1 - x0), y0 + u * (y1 - y0)])
        tw.writerow(["dmp", fold["shape"], fold["fold"], 0.001, 0.002])
        print(fold["shape"], fold["fold"], flush=True)
"#;

#[test]
fn the_peers_files_are_checked_and_scored_by_the_same_code() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("fake_peers.py");
    std::fs::write(&script, FAKE_PEERS).unwrap();
    let python = format!("peers.python=\"{}\"", which_python());
    let script_key = format!("peers.script=\"{}\"", script.display());
    let sets = [SHAPES, &python, &script_key, "peers.methods=[\"dmp\"]"];
    let r = run("lasa", &sets, 2);
    let dmp = &r.summary["methods"]["dmp"];
    assert_eq!(dmp["folds"], 14);
    // A straight line ends at the goal: every fold reached it.
    assert_eq!(dmp["reached"], 1.0);
    assert_eq!(dmp["goal_error"], 0.0);
    let timing: serde_json::Value = serde_json::from_str(&r.text("timing.json")).unwrap();
    let fit = timing["methods"]["dmp"]["fit_s"].as_f64().unwrap();
    assert!((fit - 0.001).abs() < 1e-12, "{fit}");
    // One sample short: refused, naming the file and the fold.
    let short: Vec<&str> = sets
        .iter()
        .copied()
        .chain(["peers.dmp_weights=99"])
        .collect();
    let e = regressions::run_error("lasa", &short);
    assert!(
        e.contains("wrote no dmp reproduction") || e.contains("cannot be scored"),
        "{e}"
    );
}

fn which_python() -> String {
    for candidate in ["/usr/bin/python3", "/usr/local/bin/python3"] {
        if std::path::Path::new(candidate).exists() {
            return candidate.to_owned();
        }
    }
    let out = std::process::Command::new("sh")
        .args(["-c", "command -v python3"])
        .output()
        .unwrap();
    String::from_utf8(out.stdout).unwrap().trim().to_owned()
}

#[test]
fn without_the_historical_match_hsome_loses_the_shapes_timing() {
    let dtw = |r: &Run| r.summary["methods"]["hsome"]["dtw"].as_f64().unwrap();
    let with = run("lasa", &[SHAPES], 2);
    let input_only = run(
        "lasa",
        &[
            SHAPES,
            "reproduction.weights={ lambda = 1.0, psi = 0.0, phi = 0.0 }",
        ],
        2,
    );
    // Measured: 1797 with the scenario's weights, 3252 on the input match alone.
    assert!(
        dtw(&input_only) > 1.4 * dtw(&with),
        "{} vs {}",
        dtw(&input_only),
        dtw(&with)
    );
}
