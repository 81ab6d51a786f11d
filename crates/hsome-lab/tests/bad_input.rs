//! Bad input through the `hsome` binary: each case exits non-zero with a short error that
//! names the problem, never panics, and never leaves a run folder that looks complete.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// Runs hsome and returns its stderr, asserting a clean failure.
fn fails(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_hsome"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "hsome {args:?} succeeded");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{stderr}"
    );
    assert!(
        stderr.lines().count() <= 4,
        "the error should be short:\n{stderr}"
    );
    stderr
}

/// A scenario copied next to the repository's configs so its relative paths still work.
fn scenario_with(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo("scenarios/double-tap.toml")).unwrap();
    let text = text
        .replace(
            "\"../configs/",
            &format!("\"{}/", repo("configs").display()),
        )
        .replace("\"../models/", &format!("\"{}/", repo("models").display()));
    let path = dir.join("scenario.toml");
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// Runs an experiment that must fail and checks no complete run folder was left.
fn experiment_fails(dir: &Path, scenario: &Path, sets: &[&str]) -> String {
    let out = dir.join("run");
    let mut args = vec![
        "experiment",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let err = fails(&args);
    assert!(
        !out.exists(),
        "a failed run must not leave {}",
        out.display()
    );
    err
}

#[test]
fn toml_syntax_error_names_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario_with(tmp.path(), |t| t.replace("trials = 20", "trials = = 20"));
    let err = experiment_fails(tmp.path(), &s, &[]);
    assert!(err.contains("scenario.toml:9:10: invalid TOML"), "{err}");
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario_with(tmp.path(), |t| {
        t.replace("[criteria]\n", "[criteria]\ntapz = 2\n")
    });
    let text = std::fs::read_to_string(&s).unwrap();
    let line = text.lines().position(|l| l.starts_with("tapz")).unwrap() + 1;
    let err = experiment_fails(tmp.path(), &s, &[]);
    let expected = format!("scenario.toml:{line}:1: unknown field `tapz`");
    assert!(err.contains(&expected), "{err}");
}

#[test]
fn weights_must_sum_to_one() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario_with(tmp.path(), |t| t);
    let err = experiment_fails(tmp.path(), &s, &["reproduction.weights.psi=0.5"]);
    assert!(
        err.contains("reproduction.weights") && err.contains("sum"),
        "{err}"
    );
}

#[test]
fn rewards_and_their_scope_are_checked_by_key() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario_with(tmp.path(), |t| t);
    for (sets, key) in [
        (vec!["reward.contact_end=1.5"], "reward.contact_end"),
        (vec!["reward.terminal=0"], "reward.terminal"),
        (
            vec!["reproduction.connection_radius=0.1"],
            "reproduction.connection_radius",
        ),
        (
            vec![
                "reproduction.reward=\"successors\"",
                "reproduction.connection_radius=-1",
            ],
            "reproduction.connection_radius",
        ),
        (
            vec!["reproduction.reward=\"nearby\""],
            "reproduction.reward",
        ),
    ] {
        let err = experiment_fails(tmp.path(), &s, &sets);
        assert!(err.contains(key), "{sets:?}: {err}");
    }
}

#[test]
fn stm_capacity_must_be_between_1_and_16() {
    let tmp = tempfile::tempdir().unwrap();
    for d in ["0", "17"] {
        let config = std::fs::read_to_string(repo("configs/tapping.toml"))
            .unwrap()
            .replace("stm_capacity = 4", &format!("stm_capacity = {d}"));
        let config_path = tmp.path().join(format!("d{d}.toml"));
        std::fs::write(&config_path, config).unwrap();
        let s = scenario_with(tmp.path(), |t| {
            t.replace(
                &format!("\"{}/tapping.toml\"", repo("configs").display()),
                &format!("\"{}\"", config_path.display()),
            )
        });
        let err = experiment_fails(tmp.path(), &s, &[]);
        assert!(
            err.contains(&format!("d{d}.toml:7:16: key `stm_capacity`")),
            "{err}"
        );
    }
}

#[test]
fn a_layer_too_small_is_named_and_the_run_left_partial() {
    let tmp = tempfile::tempdir().unwrap();
    let config = std::fs::read_to_string(repo("configs/tapping.toml"))
        .unwrap()
        .replacen("rows = 8\ncols = 8", "rows = 2\ncols = 2", 1);
    let config_path = tmp.path().join("small.toml");
    std::fs::write(&config_path, config).unwrap();
    let s = scenario_with(tmp.path(), |t| {
        t.replace(
            &format!("\"{}/tapping.toml\"", repo("configs").display()),
            &format!("\"{}\"", config_path.display()),
        )
    });
    let err = experiment_fails(tmp.path(), &s, &["trials=2", "criteria.min_success=2"]);
    assert!(
        err.contains("level 1") && err.contains("too small"),
        "{err}"
    );
    assert!(
        tmp.path().join("run.partial/error.txt").is_file(),
        "the failed run is kept, marked partial"
    );
}

#[test]
fn a_missing_or_malformed_model_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario_with(tmp.path(), |t| t);
    let err = experiment_fails(tmp.path(), &s, &["world.model=/nonexistent/tapping.xml"]);
    assert!(err.contains("/nonexistent/tapping.xml"), "{err}");
    let bad = tmp.path().join("bad.xml");
    std::fs::write(&bad, "<mujoco><worldbody><body></mujoco>").unwrap();
    let err = experiment_fails(tmp.path(), &s, &[&format!("world.model={}", bad.display())]);
    assert!(err.contains("bad.xml"), "{err}");
}

#[test]
fn a_demonstration_csv_with_a_missing_column_or_a_nan_is_located() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m.json");
    let config = repo("configs/abstract.toml");
    let cases = [
        (
            "demo,step,obs.x,act.dx\n0,0,0,1\n",
            "missing column `reward`",
        ),
        (
            "demo,step,obs.x,act.dx,reward\n0,0,0,1,0\n0,1,nan,1,1\n",
            "line 3: column `obs.x`",
        ),
    ];
    for (i, (csv, expected)) in cases.iter().enumerate() {
        let demos = tmp.path().join(format!("d{i}.csv"));
        std::fs::write(&demos, csv).unwrap();
        let err = fails(&[
            "train",
            "--config",
            config.to_str().unwrap(),
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{err}");
    }
}

#[test]
fn a_hierarchy_json_of_another_version_or_with_a_bad_index_is_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("d.csv");
    std::fs::write(
        &demos,
        "demo,step,obs.x,act.dx,reward\n0,0,0,1,0\n0,1,1,1,0\n0,2,2,0,1\n",
    )
    .unwrap();
    let model = tmp.path().join("m.json");
    let config = repo("configs/abstract.toml");
    let ok = Command::new(env!("CARGO_BIN_EXE_hsome"))
        .args([
            "train",
            "--config",
            config.to_str().unwrap(),
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let json = std::fs::read_to_string(&model).unwrap();
    let replay = tmp.path().join("r.csv");
    let recall = |path: &Path| {
        fails(&[
            "recall",
            "--model",
            path.to_str().unwrap(),
            "--observations",
            demos.to_str().unwrap(),
            "--out",
            replay.to_str().unwrap(),
        ])
    };
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["format_version"] = 99.into();
    let other_version = tmp.path().join("v.json");
    std::fs::write(&other_version, value.to_string()).unwrap();
    let err = recall(&other_version);
    assert!(err.contains("format_version 99"), "{err}");

    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["levels"][0]["nodes"][0][0][0] = 100_000.into();
    let bad_index = tmp.path().join("i.json");
    std::fs::write(&bad_index, value.to_string()).unwrap();
    let err = recall(&bad_index);
    assert!(
        err.contains("hierarchy file") && err.contains("100000"),
        "{err}"
    );
}

/// A scenario next to the repository's configs, for any of the shipped scenario files.
fn shipped(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo(&format!("scenarios/{name}.toml")))
        .unwrap()
        .replace(
            "\"../configs/",
            &format!("\"{}/", repo("configs").display()),
        )
        .replace("\"../models/", &format!("\"{}/", repo("models").display()));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_typo_in_a_size_count_or_duration_is_refused_at_once_naming_its_key() {
    // Each of these once crashed, exhausted memory or ran for hours. Now every one fails
    // before anything is simulated, in well under a second, naming the key.
    let tmp = tempfile::tempdir().unwrap();
    let tapping = shipped(tmp.path(), "double-tap");
    let swim = shipped(tmp.path(), "swim");
    let cases: [(&Path, &str, &str); 24] = [
        (&tapping, "trials=1000000000000", "trials"),
        (
            &tapping,
            "reproduction.max_decisions=1000000000",
            "reproduction.max_decisions",
        ),
        (&tapping, "reproduction.settle=1e9", "reproduction.settle"),
        (
            &tapping,
            "reproduction.start_jitter=100",
            "reproduction.start_jitter",
        ),
        (
            &tapping,
            "reproduction.angle_noise=1e6",
            "reproduction.angle_noise",
        ),
        (&tapping, "demonstrator.dwell=1e9", "demonstrator.dwell"),
        (&tapping, "demonstrator.dwell=1e5", "demonstrator.dwell"),
        (
            &tapping,
            "demonstrator.hold_rest=1e7",
            "demonstrator.hold_rest",
        ),
        (&tapping, "demonstrator.settle=1e9", "demonstrator.settle"),
        (
            &tapping,
            "demonstrator.sample_every=100000",
            "demonstrator.sample_every",
        ),
        (&tapping, "demonstrator.taps=1000000", "demonstrator.taps"),
        (
            &tapping,
            "demonstrator.timing_jitter=nan",
            "demonstrator.timing_jitter",
        ),
        (
            &tapping,
            "demonstrator.episodes.threshold=nan",
            "demonstrator.episodes.threshold",
        ),
        (&tapping, "criteria.taps=250", "criteria.taps"),
        (&tapping, "reward.terminal=1e300", "reward.terminal"),
        (&swim, "demonstrator.duration=1e9", "demonstrator.duration"),
        (&swim, "demonstrator.duration=-1", "demonstrator.duration"),
        (&swim, "demonstrator.swims=1000000000", "demonstrator.swims"),
        (&swim, "demonstrator.chunk=100000", "demonstrator.chunk"),
        (
            &swim,
            "demonstrator.phase_offset=100000",
            "demonstrator.phase_offset",
        ),
        (&swim, "reproduction.duration=1e9", "reproduction.duration"),
        (&swim, "criteria.cell=1e-9", "criteria.cell"),
        (
            &swim,
            "criteria.stuck_radius=1e300",
            "criteria.stuck_radius",
        ),
        (&swim, "demonstrator.count=100000", "demonstrator.count"),
    ];
    for (scenario, set, key) in cases {
        let started = std::time::Instant::now();
        let err = experiment_fails(tmp.path(), scenario, &[set]);
        assert!(
            err.contains(key) && err.contains("(in --set"),
            "{set}: {err}"
        );
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{set} took {:?}",
            started.elapsed()
        );
    }
    // A push after the last decision would never fire; the thread count has a ceiling.
    let err = experiment_fails(
        tmp.path(),
        &shipped(tmp.path(), "double-tap-push"),
        &["reproduction.max_decisions=10"],
    );
    assert!(
        err.contains("reproduction.push") && err.contains("at_decision"),
        "{err}"
    );
    let err = fails(&[
        "experiment",
        "--scenario",
        tapping.to_str().unwrap(),
        "--threads",
        "100000",
        "--quiet",
    ]);
    assert!(err.contains("--threads 100000"), "{err}");
}

#[test]
fn an_oversized_map_or_training_is_refused_naming_its_key() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&[(&str, &str)], &str); 2] = [
        (
            &[("rows = 12", "rows = 4096"), ("cols = 12", "cols = 4096")],
            "bottom",
        ),
        (
            &[("steps = 100000", "steps = 10000000000000")],
            "bottom.steps",
        ),
    ];
    for (edits, key) in cases {
        let mut config = std::fs::read_to_string(repo("configs/tapping.toml")).unwrap();
        for (from, to) in edits {
            assert!(
                config.contains(from),
                "configs/tapping.toml has no `{from}`"
            );
            config = config.replacen(from, to, 1);
        }
        let path = tmp.path().join("big.toml");
        std::fs::write(&path, config).unwrap();
        let s = scenario_with(tmp.path(), |t| {
            t.replace(
                &format!("\"{}/tapping.toml\"", repo("configs").display()),
                &format!("\"{}\"", path.display()),
            )
        });
        let err = experiment_fails(tmp.path(), &s, &[]);
        assert!(err.contains(key), "{edits:?}: {err}");
    }
}
