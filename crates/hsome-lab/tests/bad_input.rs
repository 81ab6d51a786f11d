//! Bad input through the `hsome` binary: each case exits non-zero with a short error that
//! names the problem, never panics, and never leaves a run folder that looks complete.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::repo;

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

/// A hierarchy configuration beside the repository's, with `from` replaced by `to`.
fn config_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("configs/abstract.toml")).unwrap();
    assert!(text.contains(from), "configs/abstract.toml has no `{from}`");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// The tapping model with `from` replaced by `to`, beside the repository's.
fn model_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("models/tapping/tapping.xml")).unwrap();
    assert!(text.contains(from), "tapping.xml has no `{from}`");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// One bad input: the command's arguments, and what its error must name.
struct Case {
    args: Vec<String>,
    names: Vec<String>,
}

impl Case {
    /// The error must name `what` too.
    fn naming(mut self, what: &str) -> Case {
        self.names.push(what.to_owned());
        self
    }
}

fn case(args: &[&str], names: &[&str]) -> Case {
    Case {
        args: args.iter().map(|a| (*a).to_owned()).collect(),
        names: names.iter().map(|n| (*n).to_owned()).collect(),
    }
}

#[test]
fn every_bad_input_in_the_catalogue_is_refused_at_once_naming_where_it_is() {
    // Each of these once crashed, exhausted memory, ran for hours, failed late or exited 0
    // with every trial lost. Now every one fails before anything is simulated, in well under
    // a second, naming the file and the key (or the line and column, or the flag).
    let tmp = tempfile::tempdir().unwrap();
    let tapping = shipped(tmp.path(), "double-tap");
    let push = shipped(tmp.path(), "double-tap-push");
    let swim = shipped(tmp.path(), "swim");
    let with_set = |scenario: &Path, set: &str, key: &str| -> Case {
        Case {
            args: vec![
                "--scenario".into(),
                scenario.display().to_string(),
                "--set".into(),
                set.into(),
            ],
            names: vec![key.into(), format!("(in --set {set}")],
        }
    };
    let folder_model = tmp.path().join("a-folder.xml");
    std::fs::create_dir(&folder_model).unwrap();
    let timestep_0 = model_with(
        tmp.path(),
        "dt0.xml",
        "timestep=\"0.002\"",
        "timestep=\"0\"",
    );
    let timestep_1e9 = model_with(
        tmp.path(),
        "dt-huge.xml",
        "timestep=\"0.002\"",
        "timestep=\"1e9\"",
    );
    let mut experiments: Vec<Case> = vec![
        with_set(&tapping, "trials=1000000000000", "trials"),
        with_set(
            &tapping,
            "reproduction.max_decisions=1000000000",
            "reproduction.max_decisions",
        ),
        with_set(&tapping, "reproduction.settle=1e9", "reproduction.settle"),
        with_set(
            &tapping,
            "reproduction.start_jitter=100",
            "reproduction.start_jitter",
        ),
        with_set(
            &tapping,
            "reproduction.angle_noise=1e6",
            "reproduction.angle_noise",
        ),
        with_set(
            &tapping,
            "reproduction.recovery=nan",
            "reproduction.recovery",
        ),
        with_set(&tapping, "demonstrator.dwell=1e9", "demonstrator.dwell"),
        with_set(&tapping, "demonstrator.dwell=1e5", "demonstrator.dwell"),
        with_set(
            &tapping,
            "demonstrator.hold_rest=1e7",
            "demonstrator.hold_rest",
        ),
        with_set(&tapping, "demonstrator.settle=1e9", "demonstrator.settle"),
        with_set(&tapping, "demonstrator.approach=0", "demonstrator.approach"),
        with_set(&tapping, "demonstrator.to_rest=0", "demonstrator.to_rest"),
        with_set(
            &tapping,
            "demonstrator.sample_every=100000",
            "demonstrator.sample_every",
        ),
        with_set(&tapping, "demonstrator.taps=1000000", "demonstrator.taps"),
        with_set(
            &tapping,
            "demonstrator.timing_jitter=nan",
            "demonstrator.timing_jitter",
        ),
        with_set(
            &tapping,
            "demonstrator.episodes.threshold=nan",
            "demonstrator.episodes.threshold",
        ),
        with_set(&tapping, "criteria.taps=250", "criteria.taps"),
        with_set(&tapping, "reward.terminal=1e300", "reward.terminal"),
        // A push on a body the model lacks once ran, and lost every trial as "diverged".
        with_set(
            &push,
            "reproduction.push=[{at_decision = 3, body = \"l_forarm\", force = [0.0, 0.0, 1.0], \
             duration = 0.1}]",
            "reproduction.push",
        ),
        // A push after the last decision would never fire.
        case(
            &[
                "--scenario",
                push.to_str().unwrap(),
                "--set",
                "reproduction.max_decisions=10",
            ],
            &[
                "double-tap-push.toml:40:1: key `reproduction.push`",
                "at_decision",
            ],
        ),
        // MuJoCo's own words for a folder were "file size over 2GB" and "empty file".
        with_set(
            &tapping,
            &format!("world.model={}", folder_model.display()),
            "world.model",
        )
        .naming("the model is a folder, not a regular file"),
        // A physics step of 0 never ended a control period.
        with_set(
            &tapping,
            &format!("world.model={}", timestep_0.display()),
            "world.model",
        )
        .naming("timestep=\"0\""),
        with_set(
            &tapping,
            &format!("world.model={}", timestep_1e9.display()),
            "world.model",
        )
        .naming("timestep"),
        with_set(&swim, "demonstrator.duration=1e9", "demonstrator.duration"),
        with_set(&swim, "demonstrator.duration=-1", "demonstrator.duration"),
        with_set(&swim, "demonstrator.swims=1000000000", "demonstrator.swims"),
        with_set(
            &swim,
            "demonstrator.max_swims=1000000000",
            "demonstrator.max_swims",
        ),
        // Fewer than the swims always made.
        with_set(&swim, "demonstrator.max_swims=2", "demonstrator.max_swims"),
        with_set(&swim, "demonstrator.chunk=100000", "demonstrator.chunk"),
        // Not a whole number of CPG periods: found once the world is loaded.
        with_set(&swim, "demonstrator.chunk=41", "demonstrator.chunk"),
        with_set(
            &swim,
            "demonstrator.phase_offset=100000",
            "demonstrator.phase_offset",
        ),
        with_set(
            &swim,
            "demonstrator.warmup_periods=100000",
            "demonstrator.warmup_periods",
        ),
        with_set(&swim, "demonstrator.count=100000", "demonstrator.count"),
        with_set(&swim, "reproduction.duration=1e9", "reproduction.duration"),
        // Outside the pool: once found after the demonstrations had been swum.
        with_set(
            &swim,
            "reproduction.starts=[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [100.0, 0.0, 0.0]]",
            "reproduction.starts",
        ),
        // Every key within its range, but together beyond the machine: refused with the
        // estimate before anything is swum.
        case(
            &[
                "--scenario",
                swim.to_str().unwrap(),
                "--set",
                "reproduction.random_starts=1000",
                "--set",
                "reproduction.duration=3600",
            ],
            &["swim.toml", "key `allow_large_run`", "GiB", "--force"],
        ),
        case(
            &[
                "--scenario",
                tapping.to_str().unwrap(),
                "--set",
                "trials=10000",
                "--set",
                "demonstrator.taps=20",
                "--set",
                "demonstrator.dwell=60",
                "--set",
                "demonstrator.pause=60",
            ],
            &["double-tap.toml", "key `allow_large_run`", "--force"],
        ),
        // Every key within its range, but 20 maps of 1024x1024 trained for 10^6 steps
        // would take days.
        case(
            &[
                "--scenario",
                tapping.to_str().unwrap(),
                "--set",
                "hierarchy.bottom.rows=1024",
                "--set",
                "hierarchy.bottom.cols=1024",
                "--set",
                "hierarchy.bottom.steps=1000000",
            ],
            &[
                "double-tap.toml",
                "key `allow_large_run`",
                "weight-steps of training",
                "--force",
            ],
        ),
        with_set(&swim, "criteria.cell=1e-9", "criteria.cell"),
        with_set(
            &swim,
            "criteria.stuck_radius=1e300",
            "criteria.stuck_radius",
        ),
        with_set(&swim, "criteria.max_stuck=1e9", "criteria.max_stuck"),
        with_set(&swim, "world.eye_window=1000000000", "world.eye_window")
            .naming("between 1 and 1000"),
        with_set(&swim, "world.eye_window=0", "world.eye_window"),
        // The swim's trials are its starts, then its random starts: 15 in the shipped file.
        with_set(&swim, "trials=16", "trials").naming("between 1 and 15"),
        with_set(&swim, "trials=0", "trials"),
        with_set(
            &swim,
            "reproduction.reprime_entry=\"phase\"",
            "reproduction.reprime_entry",
        )
        .naming("reprime_threshold"),
        with_set(
            &swim,
            "criteria.coverage_ratio=1e300",
            "criteria.coverage_ratio",
        ),
        // Found once the world is loaded, and blamed on the key that asks for it.
        case(
            &[
                "--scenario",
                swim.to_str().unwrap(),
                "--set",
                "demonstrator.spread=\"observation\"",
                "--set",
                "demonstrator.typical=\"commanded_turn\"",
            ],
            &[
                "swim.toml",
                "key `demonstrator.typical`",
                "spread = \"difference\"",
            ],
        ),
        case(
            &[
                "--scenario",
                swim.to_str().unwrap(),
                "--set",
                "demonstrator.include_clear=false",
                "--set",
                "demonstrator.clear_grid=\"anchored\"",
            ],
            &[
                "swim.toml",
                "key `demonstrator.clear_grid`",
                "include_clear",
            ],
        ),
        with_set(
            &swim,
            "demonstrator.clear_grid=\"even\"",
            "demonstrator.clear_grid",
        )
        .naming("anchored"),
        with_set(&swim, "world.eye_summary=\"nearest\"", "world.eye_summary").naming("eye_window"),
    ];
    let thread_cap = case(
        &[
            "--scenario",
            tapping.to_str().unwrap(),
            "--threads",
            "100000",
        ],
        &["--threads 100000"],
    );
    experiments.push(thread_cap);
    let n_experiments = experiments.len();
    for (i, c) in experiments.iter().enumerate() {
        let out = tmp.path().join(format!("run-{i}"));
        let mut args: Vec<&str> = vec!["experiment"];
        args.extend(c.args.iter().map(String::as_str));
        let out_text = out.display().to_string();
        args.extend(["--out", &out_text, "--quiet"]);
        let started = std::time::Instant::now();
        let err = fails(&args);
        for name in &c.names {
            assert!(err.contains(name.as_str()), "{args:?}: `{name}` in {err}");
        }
        assert!(
            !c.args.iter().any(|a| a.contains("--set")) || err.contains(".toml"),
            "{args:?}: the file is named: {err}"
        );
        assert!(!out.exists(), "{args:?} left {}", out.display());
        assert!(
            !tmp.path().join(format!("run-{i}.partial")).exists(),
            "{args:?}: refused before any folder"
        );
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{args:?} took {:?}",
            started.elapsed()
        );
    }

    // The other commands: hierarchy configurations, demonstration CSVs, models, benches.
    let demos = tmp.path().join("demos.csv");
    std::fs::write(
        &demos,
        "demo,step,obs.x,act.dx,reward\n0,0,0,1,0\n0,1,1,1,0\n0,2,2,0,1\n",
    )
    .unwrap();
    let csv = |name: &str, text: &str| {
        let path = tmp.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let tiny = csv(
        "tiny.csv",
        "demo,step,obs.x,act.dx,reward\n0,0,0,1,0\n0,1,-1e308,1,1\n",
    );
    let both = csv(
        "both.csv",
        "demo,step,obs.x,act.dx,reward\n0,0,1e308,1,0\n0,1,-1e308,1,1\n",
    );
    let huge_lr = config_with(
        tmp.path(),
        "lr.toml",
        "learning_rate = 0.9",
        "learning_rate = 1e300",
    );
    let huge_weight = config_with(
        tmp.path(),
        "cw.toml",
        "[bottom]",
        "[bottom.channel_weights]\nobservation = 1e308\n\n[bottom]",
    );
    let big_map = config_with(
        tmp.path(),
        "big.toml",
        "rows = 8\ncols = 8\nsteps = 20000",
        "rows = 1000\ncols = 1000\nsteps = 100000000",
    );
    let model = tmp.path().join("m.json");
    let not_json = csv("not-json.json", "{\"format_version\": 1, \"config\": ");
    let abstract_config = repo("configs/abstract.toml");
    let missing = tmp.path().join("missing.csv");
    let train = |config: &Path, demos: &Path| -> Vec<String> {
        [
            "train",
            "--config",
            config.to_str().unwrap(),
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let recall = |model: &Path| -> Vec<String> {
        [
            "recall",
            "--model",
            model.to_str().unwrap(),
            "--observations",
            demos.to_str().unwrap(),
            "--out",
            tmp.path().join("replay.csv").to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let shown = |p: &Path| p.display().to_string();
    let others: Vec<(Vec<String>, Vec<String>)> = vec![
        (
            train(&abstract_config, &tiny),
            vec![shown(&tiny), "line 3".into(), "column `obs.x`".into()],
        ),
        (
            train(&abstract_config, &both),
            vec![shown(&both), "line 2".into(), "column `obs.x`".into()],
        ),
        (
            train(&huge_lr, &demos),
            vec![shown(&huge_lr), "key `bottom.learning_rate`".into()],
        ),
        (
            train(&huge_weight, &demos),
            vec![
                shown(&huge_weight),
                "key `bottom.channel_weights.observation`".into(),
            ],
        ),
        (
            train(&abstract_config, &demos)
                .into_iter()
                .map(|a| if a == shown(&model) { shown(&demos) } else { a })
                .collect(),
            vec!["--out".into(), "--demos".into(), shown(&demos)],
        ),
        (
            train(&big_map, &demos),
            vec![
                shown(&big_map),
                "weight-steps of training".into(),
                "--force".into(),
            ],
        ),
        (
            train(&abstract_config, &missing),
            vec![shown(&missing), "no such file".into()],
        ),
        (
            recall(&not_json),
            vec!["--model".into(), shown(&not_json), "line 1".into()],
        ),
        (
            recall(tmp.path()),
            vec!["--model".into(), shown(tmp.path())],
        ),
        (
            train(&abstract_config, &demos)
                .into_iter()
                .map(|a| {
                    if a == shown(&model) {
                        shown(tmp.path())
                    } else {
                        a
                    }
                })
                .collect(),
            vec!["--out".into(), shown(tmp.path()), "a folder".into()],
        ),
        (
            ["bench", "sim", "--seconds", "1e9"]
                .map(String::from)
                .to_vec(),
            vec!["--seconds 1000000000".into()],
        ),
        (
            ["bench", "som", "--steps", "0"].map(String::from).to_vec(),
            vec!["--steps 0".into()],
        ),
        (
            ["bench", "scale", "--repeats", "1000000000"]
                .map(String::from)
                .to_vec(),
            vec!["--repeats 1000000000: expected 1 to 20".into()],
        ),
        (
            ["bench", "som", "--map", "4096x4096"]
                .map(String::from)
                .to_vec(),
            vec!["--map 4096x4096".into()],
        ),
        (
            ["bench", "som", "--map", "1000x1000", "--steps", "100000000"]
                .map(String::from)
                .to_vec(),
            vec![
                "--steps 100000000".into(),
                "weight-steps of training".into(),
            ],
        ),
    ];
    for (args, names) in &others {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = fails(&args);
        for name in names {
            assert!(err.contains(name.as_str()), "{args:?}: `{name}` in {err}");
        }
        // The operating system's reason, where there is one, is said once.
        assert!(err.matches("os error").count() <= 1, "{err}");
        assert!(!err.contains("inf µs"), "{err}");
    }
    assert!(!model.exists(), "no model from a refused training");
    assert!(
        n_experiments + others.len() >= 40,
        "the catalogue has {} cases",
        n_experiments + others.len()
    );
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

/// Runs hsome, which must fail within a minute (a read that blocks is the failure this
/// guards against), and returns its stderr, asserting a clean failure.
fn fails_within_a_minute(args: &[&str]) -> String {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hsome"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("hsome {args:?} did not finish within a minute");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "hsome {args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn an_input_that_is_not_a_regular_file_is_named_for_what_it_is_and_never_opened() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("pipe.xml");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success(), "mkfifo is part of coreutils");
    let a = tmp.path().join("loop-a.xml");
    let b = tmp.path().join("loop-b.xml");
    std::os::unix::fs::symlink(&b, &a).unwrap();
    std::os::unix::fs::symlink(&a, &b).unwrap();
    let s = scenario_with(tmp.path(), |t| t);
    let out = tmp.path().join("run");
    for (model, expected) in [
        (fifo.as_path(), "a named pipe (FIFO)"),
        (a.as_path(), "a symbolic link that leads back to itself"),
        (Path::new("/dev/null"), "a character device"),
    ] {
        let set = format!("world.model={}", model.display());
        let err = fails_within_a_minute(&[
            "experiment",
            "--scenario",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            &set,
        ]);
        assert!(err.contains(expected), "{model:?}: {err}");
        assert!(err.contains("world.model"), "{err}");
        assert!(!out.exists() && !tmp.path().join("run.partial").exists());
    }
    // The demonstrations, a scenario and a hierarchy configuration.
    let demos_fifo = tmp.path().join("demos.csv");
    assert!(
        Command::new("mkfifo")
            .arg(&demos_fifo)
            .status()
            .unwrap()
            .success()
    );
    let model_out = tmp.path().join("model.json");
    for (demos, expected) in [
        (demos_fifo.as_path(), "a named pipe (FIFO)"),
        (Path::new("/dev/null"), "a character device"),
        (a.as_path(), "leads back to itself"),
    ] {
        let err = fails_within_a_minute(&[
            "train",
            "--config",
            repo("configs/abstract.toml").to_str().unwrap(),
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            model_out.to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{demos:?}: {err}");
    }
    let err = fails_within_a_minute(&[
        "train",
        "--config",
        fifo.to_str().unwrap(),
        "--demos",
        repo("configs/abstract.toml").to_str().unwrap(),
        "--out",
        model_out.to_str().unwrap(),
    ]);
    assert!(err.contains("a named pipe (FIFO)"), "{err}");
    assert!(!model_out.exists());
}

#[test]
fn a_sweep_point_whose_hierarchy_cannot_encode_the_demonstrations_is_refused_before_any_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    // configs/tapping.toml's height 5 with D = 3 encodes 81 steps; every double tap has more.
    let err = fails(&[
        "sweep",
        repo("scenarios/double-tap.toml").to_str().unwrap(),
        "--grid",
        "hierarchy.stm_capacity=4,3",
        "--seeds",
        "7",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(err.contains("hierarchy.stm_capacity=3"), "{err}");
    assert!(err.contains("tapping.toml: key `height`"), "{err}");
    assert!(err.contains("at most 81 steps"), "{err}");
    assert!(!out.exists() && !tmp.path().join("sweep.partial").exists());
}
