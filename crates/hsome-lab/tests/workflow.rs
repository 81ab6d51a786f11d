//! A researcher's workflow around a run, through the `hsome` binary: a scenario copied
//! anywhere runs, a run folder runs again by itself and reproduces its summary, hierarchy
//! keys are set from the command line, and the exit code says whether the criteria held.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{hsome, repo, stderr};

/// `scenarios/double-tap.toml` copied, unchanged, into a folder of its own.
fn copied_double_tap(dir: &Path) -> PathBuf {
    let mine = dir.join("mine");
    std::fs::create_dir(&mine).unwrap();
    let copy = mine.join("my-double-tap.toml");
    std::fs::copy(repo("scenarios/double-tap.toml"), &copy).unwrap();
    copy
}

/// Runs a short double tap and returns its output; `extra` are more arguments.
fn double_tap(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    common::double_tap(scenario, out, extra)
        .output()
        .expect("the hsome binary starts")
}

#[test]
fn a_copied_scenario_runs_and_its_run_folder_reproduces_itself() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = copied_double_tap(tmp.path());
    let first = tmp.path().join("first");
    let ran = double_tap(&scenario, &first, &[]);
    assert!(ran.status.success(), "{}", stderr(&ran));
    let stored = std::fs::read_to_string(first.join("scenario.toml")).unwrap();
    assert!(
        stored.contains("hierarchy = \"hierarchy.toml\"") && stored.contains("\"model.xml\""),
        "the run folder's scenario names its own copies:\n{stored}"
    );
    assert!(first.join("model.xml").is_file());
    let provenance: serde_json::Value =
        serde_json::from_slice(&std::fs::read(first.join("provenance.json")).unwrap()).unwrap();
    assert_eq!(provenance["mujoco"], "3.17.0", "{provenance}");
    assert_eq!(provenance["command_line"][1], "experiment", "{provenance}");
    assert!(provenance["threads"].as_u64().unwrap() >= 1, "{provenance}");
    assert!(
        ["avx512", "avx2", "baseline"].contains(&provenance["host"]["simd"].as_str().unwrap()),
        "{provenance}"
    );
    let commit = &provenance["git_commit"];
    assert!(
        commit.is_null() || commit.as_str().unwrap().len() == 40,
        "{provenance}"
    );

    // Moved elsewhere, the folder still runs: it needs nothing outside itself.
    let moved = tmp.path().join("elsewhere/first");
    std::fs::create_dir_all(moved.parent().unwrap()).unwrap();
    std::fs::rename(&first, &moved).unwrap();
    let again = tmp.path().join("again");
    let rerun = hsome(&[
        "rerun",
        moved.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--quiet",
    ]);
    let out = String::from_utf8_lossy(&rerun.stdout);
    assert!(
        rerun.status.success() && out.contains("reproduced"),
        "{out}{}",
        stderr(&rerun)
    );
    assert_eq!(
        std::fs::read(moved.join("summary.json")).unwrap(),
        std::fs::read(again.join("summary.json")).unwrap()
    );
    // The scenario's name survives the copy, so the summaries agree on it too.
    let summary = std::fs::read_to_string(again.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"scenario\": \"my-double-tap\""),
        "{summary}"
    );

    // The check is not trivial: a folder whose inputs were changed is not reproduced.
    let hierarchy = moved.join("hierarchy.toml");
    let text = std::fs::read_to_string(&hierarchy).unwrap();
    let changed = text.replace("learning_rate = 0.9", "learning_rate = 0.5");
    assert_ne!(text, changed);
    std::fs::write(&hierarchy, changed).unwrap();
    let rerun = hsome(&[
        "rerun",
        moved.to_str().unwrap(),
        "--out",
        tmp.path().join("changed").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(rerun.status.code(), Some(4), "{}", stderr(&rerun));
    assert!(
        stderr(&rerun).contains("not reproduced"),
        "{}",
        stderr(&rerun)
    );
}

#[test]
fn rerun_refuses_a_folder_that_is_not_a_finished_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = hsome(&["rerun", tmp.path().to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("not a finished run folder")
            && stderr(&out).contains("scenario.toml"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_path_that_resolves_nowhere_names_both_places_looked() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = copied_double_tap(tmp.path());
    let out = double_tap(
        &scenario,
        &tmp.path().join("run"),
        &["--set", "hierarchy=\"../configs/nowhere.toml\""],
    );
    let err = stderr(&out);
    assert!(!out.status.success());
    // Both named without `folder/..`: beside the copy in `mine/`, and beside the project's
    // `scenarios/`.
    let beside = tmp.path().join("configs/nowhere.toml");
    assert!(
        err.contains("key `hierarchy`")
            && err.contains(&format!("{} (beside the scenario)", beside.display()))
            && err.contains("/configs/nowhere.toml (beside the project's scenarios)")
            && !err.contains("/../"),
        "{err}"
    );
}

#[test]
fn hierarchy_keys_are_set_from_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = repo("scenarios/double-tap.toml");
    let run = tmp.path().join("run");
    let out = double_tap(
        &scenario,
        &run,
        &[
            "--set",
            "criteria.min_success=0",
            "--set",
            "hierarchy.stm_capacity=5",
            "--set",
            "reproduction.weights={ lambda = 0.2, psi = 0.8, phi = 0.0 }",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let hierarchy = std::fs::read_to_string(run.join("hierarchy.toml")).unwrap();
    assert!(hierarchy.contains("stm_capacity = 5"), "{hierarchy}");
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    assert!(summary.contains("\"lambda\": 0.2"), "{summary}");

    let typo = double_tap(
        &scenario,
        &tmp.path().join("typo"),
        &["--set", "hierarchy.bottom.rowz=10"],
    );
    let err = stderr(&typo);
    assert!(
        !typo.status.success()
            && err.contains("tapping.toml (in --set hierarchy.bottom.rowz=10)")
            && err.contains("rowz"),
        "{err}"
    );
}

#[test]
fn fewer_trials_than_written_for_scale_the_success_criterion_and_say_so() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let out = double_tap(&repo("scenarios/double-tap.toml"), &run, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("summary.json")).unwrap()).unwrap();
    // 19 of 20 as written: 2 of 2 (rounded up), and the run says so.
    assert_eq!(summary["criteria"]["min_success"], 2, "{summary}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("2 needed (scaled from 19 of 20"),
        "{stdout}"
    );
    let report = std::fs::read_to_string(run.join("report.md")).unwrap();
    assert!(report.contains("scaled from 19 of 20"), "{report}");
    // A criterion set on the command line is taken as it is, and checked.
    let explicit = double_tap(
        &repo("scenarios/double-tap.toml"),
        &tmp.path().join("explicit"),
        &["--set", "criteria.min_success=3"],
    );
    assert!(
        stderr(&explicit).contains("3 successes cannot happen in 2 trials"),
        "{}",
        stderr(&explicit)
    );
}

#[test]
fn unmet_criteria_exit_with_their_own_code_unless_asked_not_to() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = repo("scenarios/double-tap.toml");
    // Seven taps are never demonstrated, so no trial can meet them.
    let impossible = [
        "--set",
        "criteria.taps=7",
        "--set",
        "criteria.min_success=1",
    ];
    let out = double_tap(&scenario, &tmp.path().join("a"), &impossible);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        tmp.path().join("a/summary.json").is_file(),
        "the data is kept"
    );
    let mut data_only = impossible.to_vec();
    data_only.push("--no-criteria-exit");
    let out = double_tap(&scenario, &tmp.path().join("b"), &data_only);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn progress_shows_as_lines_when_stderr_is_not_a_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let out = hsome(&[
        "experiment",
        "double-tap",
        "--trials",
        "1",
        "--out",
        tmp.path().join("run").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    for phase in ["demonstrate", "train", "reproduce"] {
        assert!(err.contains(&format!("hsome: {phase}: 1/1 after")), "{err}");
    }
    assert!(
        !err.contains('\r') && !err.contains('\u{1b}'),
        "no bar drawing: {err}"
    );
}

#[test]
fn the_binary_finds_mujoco_without_ld_library_path() {
    // The run path baked in at build time names MuJoCo's folder, so a job script can copy
    // the binary and run it as it is.
    let out = Command::new(env!("CARGO_BIN_EXE_hsome"))
        .args(["bench", "sim", "--seconds", "0.05"])
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("real time"));
}
