//! `hsome tune`: the grid search's points agree with what a complete run gives, the chosen
//! scenario runs as it is, judging seeds never choose, and bad requests are refused before
//! anything is written.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Output;

mod common;

fn hsome(args: &[&str]) -> Output {
    common::command(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .output()
        .unwrap()
}

/// A weight triple as a key, whatever the text's number format.
fn key(l: &str, p: &str, f: &str) -> String {
    let n = |t: &str| t.parse::<f64>().unwrap();
    format!("{:.4},{:.4},{:.4}", n(l), n(p), n(f))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_tune_chooses_the_best_worst_seed_and_its_scenario_runs_as_it_is() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tune");
    // Fewer trials than the scenario was written for: its success criterion (16 of 20) is
    // scaled to 2 of 2 for choosing, and tuned.toml must say so to load at the end.
    let small = ["--set", "trials=2"];
    let mut args = vec![
        "tune",
        "single-tap",
        "--seeds",
        "7,11",
        "--judge-seeds",
        "5",
        "--rounds",
        "1",
        "--keep",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(small);
    let o = hsome(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Every point on both choosing seeds; the first grid is the simplex at a step of 0.1.
    let mut rows = csv::Reader::from_path(out.join("tune.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    let first: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[col("round")] == "0").collect();
    assert_eq!(first.len(), 66 * 2);
    assert!(rows.len() > first.len(), "the refinement added points");
    // The choice is a point with the best worst seed.
    let mut worst: std::collections::BTreeMap<String, usize> = Default::default();
    for r in &rows {
        let k = key(&r[col("lambda")], &r[col("psi")], &r[col("phi")]);
        let s: usize = r[col("success")].parse().unwrap();
        let w = worst.entry(k).or_insert(usize::MAX);
        *w = (*w).min(s);
    }
    let best = worst.values().max().copied().unwrap();

    // tuned.toml runs as it is, from anywhere, and reproduces the search's numbers for a
    // choosing seed: the search reuses the taught hierarchies but decides the same.
    let tuned = out.join("tuned.toml");
    let text = std::fs::read_to_string(&tuned).unwrap();
    assert!(text.starts_with("# Tuned by `hsome tune"), "{text}");
    assert!(text.contains("min_success = 2"), "{text}");
    let run = tmp.path().join("rerun");
    let o = hsome(&[
        "experiment",
        "--scenario",
        tuned.to_str().unwrap(),
        "--seed",
        "7",
        "--out",
        run.to_str().unwrap(),
        "--quiet",
        "--no-criteria-exit",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = json(&run.join("summary.json"));
    let w = &summary["weights"];
    let chosen = key(
        &w["lambda"].to_string(),
        &w["psi"].to_string(),
        &w["phi"].to_string(),
    );
    let on_seed_7: usize = rows
        .iter()
        .find(|r| {
            key(&r[col("lambda")], &r[col("psi")], &r[col("phi")]) == chosen
                && &r[col("seed")] == "7"
        })
        .map(|r| r[col("success")].parse().unwrap())
        .unwrap_or_else(|| panic!("{chosen} is not in tune.csv"));
    assert_eq!(summary["success"].as_u64().unwrap() as usize, on_seed_7);
    assert_eq!(
        worst[&chosen], best,
        "the chosen point has the best worst seed"
    );

    // The judging seed ran the tuned scenario completely, apart from the choice.
    let judged = json(&out.join("judge/seed-5/summary.json"));
    assert_eq!(judged["seed"], 5);
    assert_eq!(judged["weights"], summary["weights"]);
    assert!(!rows.iter().any(|r| &r[col("seed")] == "5"));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("judges (never chose)"), "{report}");
    assert!(out.join("simplex.png").is_file());
}

#[test]
fn a_tune_refuses_bad_requests_before_writing_anything() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tune");
    let eighty: Vec<String> = (1..=80).map(|s| s.to_string()).collect();
    let eighty = eighty.join(",");
    for (args, expected) in [
        (
            vec!["--seeds", "7", "--judge-seeds", "7"],
            "both chooses and judges",
        ),
        (
            vec!["--seeds", "7", "--set", "seed=3"],
            "sets `seed` itself",
        ),
        (
            vec!["--seeds", "7", "--set", "reproduction.weights.phi=0.5"],
            "itself",
        ),
        (vec!["--seeds", "7", "--rounds", "9"], "at most 3"),
        (vec!["--seeds", "7", "--keep", "0"], "at least one point"),
        (vec!["--seeds", "7,11,7"], "seed 7 is named twice"),
        (
            vec!["--seeds", "7", "--judge-seeds", "5,5"],
            "--judge-seeds: seed 5 is named twice",
        ),
        // Every seed alone is a short run; eighty choosing seeds reproduced at up to 180
        // points are days of physics.
        (
            vec!["--seeds", &eighty],
            "this tune of 80 seeds at up to 180 weight points would simulate for about",
        ),
    ] {
        let mut all = vec!["tune", "single-tap", "--out", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = hsome(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(expected),
            "{args:?}: {err}"
        );
        assert!(!out.exists() && !tmp.path().join("tune.partial").exists());
    }
    let o = hsome(&[
        "tune",
        "swim",
        "--seeds",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("tapping scenarios"),
        "{err}"
    );
}

#[test]
fn tune_shards_merge_into_what_one_process_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    let tune = |out: &str, shard: Option<&str>| {
        let mut args = vec![
            "tune",
            "single-tap",
            "--seeds",
            "7",
            "--judge-seeds",
            "5",
            "--rounds",
            "1",
            "--keep",
            "1",
            "--set",
            "trials=1",
            "--set",
            "criteria.min_success=1",
            "--out",
            out,
            "--quiet",
        ];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        let o = hsome(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (whole, one, two, merged) = (dir("whole"), dir("one"), dir("two"), dir("merged"));
    tune(&whole, None);
    std::thread::scope(|s| {
        s.spawn(|| tune(&one, Some("1/2")));
        s.spawn(|| tune(&two, Some("2/2")));
    });
    assert!(
        !Path::new(&one).join("tuned.toml").exists(),
        "a shard only evaluates"
    );
    let o = hsome(&["tune", "merge", &one, &two, "--out", &merged, "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |d: &str, f: &str| std::fs::read(Path::new(d).join(f)).unwrap();
    for f in ["tune.csv", "tuned.toml", "judge/seed-5/summary.json"] {
        assert_eq!(read(&whole, f), read(&merged, f), "{f}");
    }
    let o = hsome(&["tune", "merge", &one, "--out", &dir("again")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("missing"), "{err}");

    // A forged or corrupt shard: its evaluations are checked against their own counts.
    let record = Path::new(&two).join("shard.json");
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    type Forge = fn(&mut serde_json::Value);
    let forgeries: [(Forge, &str); 3] = [
        (
            |v| v["evaluations"][0]["per_seed"][0]["success"] = 5.into(),
            "claims 5 successes",
        ),
        (
            |v| v["evaluations"][0]["per_seed"][0]["trials"] = 4.into(),
            "ran 4 trials",
        ),
        (
            |v| {
                v["evaluations"][0]["per_seed"][0]["outcomes"]
                    .as_object_mut()
                    .unwrap()
                    .remove("other");
            },
            "outcome classes count",
        ),
    ];
    for (k, (forge, expected)) in forgeries.iter().enumerate() {
        let mut forged = original.clone();
        forge(&mut forged);
        std::fs::write(&record, forged.to_string()).unwrap();
        let out = dir(&format!("forged-{k}"));
        let o = hsome(&["tune", "merge", &one, &two, "--out", &out, "--quiet"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "a forged shard was merged");
        assert!(
            err.contains(expected) && err.contains("shard.json"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!Path::new(&out).exists());
    }
}
