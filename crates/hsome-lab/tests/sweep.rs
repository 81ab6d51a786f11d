//! `hsome sweep`: one complete run per weight triple and seed, tabulated from the runs' own
//! summaries, and bad sweep input refused before anything is written.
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

#[test]
fn a_sweep_runs_each_weight_triple_with_each_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = hsome(&[
        "sweep",
        "double-tap",
        "--weights",
        "0.1,0.9,0",
        "--weights",
        "1,0,0",
        "--seeds",
        "2026,7",
        "--set",
        "trials=2",
        "--set",
        "criteria.min_success=2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut rows = csv::Reader::from_path(out.join("sweep.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4);
    let mut with_history = 0;
    let mut without = 0;
    for r in &rows {
        // Each row is its own complete run, and the table says what that run measured.
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(&r[col("run")]).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["seed"].to_string(), r[col("seed")]);
        assert_eq!(
            summary["weights"]["psi"].as_f64().unwrap().to_string(),
            r[col("psi")]
        );
        let success: usize = r[col("success")].parse().unwrap();
        assert_eq!(summary["success"].as_u64().unwrap() as usize, success);
        let classes: usize = [
            "single_tap",
            "double_tap",
            "no_contact",
            "other",
            "diverged",
        ]
        .iter()
        .map(|c| r[col(c)].parse::<usize>().unwrap())
        .sum();
        assert_eq!(classes, 2, "every trial is classified once");
        match &r[col("psi")] {
            "0.9" => with_history += success,
            _ => without += success,
        }
    }
    // The double tap needs the historical match (tests/tapping.rs has the 20-trial version).
    assert_eq!(with_history, 4);
    assert!(without < with_history, "ψ = 0 succeeded {without} times");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Over the seeds"), "{report}");
}

#[test]
fn a_grid_sweeps_any_key_hierarchy_keys_included() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = hsome(&[
        "sweep",
        "double-tap",
        "--grid",
        "hierarchy.bottom.rows=6,12",
        "--grid",
        "reproduction.recovery=0,0.5",
        "--set",
        "trials=1",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut rows = csv::Reader::from_path(out.join("sweep.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    let settings: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| {
            (
                &r[col("hierarchy.bottom.rows")],
                &r[col("reproduction.recovery")],
            )
        })
        .collect();
    // Every combination, the last key fastest.
    assert_eq!(
        settings,
        [("6", "0"), ("6", "0.5"), ("12", "0"), ("12", "0.5")]
    );
    for r in &rows {
        // Each point ran with its values: the hierarchy it trained and the scenario it ran.
        let run = out.join(&r[col("run")]);
        let hierarchy = std::fs::read_to_string(run.join("hierarchy.toml")).unwrap();
        let rows_line = format!("rows = {}", &r[col("hierarchy.bottom.rows")]);
        assert!(hierarchy.contains(&rows_line), "{hierarchy}");
        let scenario = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
        let recovery = format!("recovery = {}", &r[col("reproduction.recovery")]);
        assert!(scenario.contains(&recovery), "{scenario}");
    }
}

#[test]
fn a_sweep_refuses_bad_weights_and_keys_it_sets_itself() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let forty: Vec<String> = (1..=40).map(|s| s.to_string()).collect();
    let forty = forty.join(",");
    let cases: [(&[&str], &str); 11] = [
        (&["--weights", "0.5,0.5,0.5"], "sum"),
        (&["--seeds", "3,4,3"], "seed 3 is named twice"),
        (&["--grid", "trials=1,2,1"], "the value 1 is given twice"),
        // Each point alone is within the limits (10,000 trials: about an hour of physics),
        // forty of them are not.
        (
            &["--set", "trials=10000", "--seeds", &forty],
            "this sweep of 40 points would simulate for about",
        ),
        // Every point is checked against its world before the first runs, not only the
        // first: the second's map of a million nodes would train for days.
        (
            &[
                "--grid",
                "hierarchy.bottom.cols=12,10000",
                "--set",
                "hierarchy.bottom.rows=100",
                "--set",
                "hierarchy.bottom.steps=1000000",
            ],
            "hierarchy.bottom.cols=10000, seed 2026: ",
        ),
        (&["--weights", "0.5,0.5"], "three numbers"),
        (
            &["--weights", "0.1,0.9,0", "--set", "seed=3"],
            "sets `seed` itself",
        ),
        (&["--grid", "seed=1,2"], "--seeds"),
        (
            &[
                "--weights",
                "0.1,0.9,0",
                "--grid",
                "reproduction.weights.psi=0.5",
            ],
            "one or the other",
        ),
        (&["--grid", "hierarchy.bottom.rowz=6,8"], "rowz"),
        (&["--grid", "trials=1,[2"], "unbalanced"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["sweep", "double-tap", "--out", out.to_str().unwrap()];
        args.extend(extra);
        let o = hsome(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        if expected.starts_with("this sweep") {
            assert!(stderr.contains("--force"), "{stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

#[test]
fn shards_run_as_separate_processes_merge_into_what_one_process_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    let sweep = |out: &str, shard: Option<&str>| {
        let mut args = vec![
            "sweep",
            "double-tap",
            "--weights",
            "0.1,0.9,0",
            "--weights",
            "1,0,0",
            "--weights",
            "0.5,0.5,0",
            "--seeds",
            "2026,7",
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
    sweep(&whole, None);
    // Two processes at the same time, as a job array would run them.
    std::thread::scope(|s| {
        s.spawn(|| sweep(&one, Some("1/2")));
        s.spawn(|| sweep(&two, Some("2/2")));
    });
    let o = hsome(&["sweep", "merge", &one, &two, "--out", &merged]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |d: &str, f: &str| std::fs::read(Path::new(d).join(f)).unwrap();
    assert_eq!(read(&whole, "sweep.csv"), read(&merged, "sweep.csv"));
    assert_eq!(read(&whole, "report.md"), read(&merged, "report.md"));
    for entry in std::fs::read_dir(Path::new(&whole).join("points")).unwrap() {
        let name = entry.unwrap().file_name();
        let point = Path::new("points").join(&name).join("summary.json");
        let point = point.to_str().unwrap();
        assert_eq!(read(&whole, point), read(&merged, point), "{name:?}");
    }
    // A shard given twice, or one missing, is refused.
    for shards in [vec![&one, &one], vec![&one]] {
        let mut args = vec!["sweep", "merge"];
        args.extend(shards.iter().map(|s| s.as_str()));
        let again = dir("again");
        args.extend(["--out", &again]);
        let o = hsome(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && (err.contains("twice") || err.contains("missing")),
            "{err}"
        );
        assert!(!Path::new(&again).exists());
    }
}
