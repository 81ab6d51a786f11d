//! Where the `hsome` binary writes: a run folder is one run's alone, an earlier run's
//! evidence is never removed, a bad `--out` is refused before any work, and an output that
//! is one of the command's inputs is refused.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::{command as hsome, repo, stderr};

/// A two-trial double tap into `out`: a few seconds of work.
fn double_tap(out: &Path) -> Command {
    let scenario = repo("scenarios/double-tap.toml");
    common::double_tap(&scenario, out, &["--set", "criteria.min_success=1"])
}

#[test]
fn of_two_runs_on_one_out_exactly_one_completes_and_the_other_stops_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let started = Instant::now();
    let mut runs = [double_tap(&out), double_tap(&out)].map(|mut c| {
        c.stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped());
        c.spawn().unwrap()
    });
    // When each process ended, to show that the one refused did not run the experiment.
    let mut ended = [None, None];
    while ended.iter().any(Option::is_none) {
        for (run, end) in runs.iter_mut().zip(&mut ended) {
            if end.is_none() && run.try_wait().unwrap().is_some() {
                *end = Some(started.elapsed());
            }
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "the runs hang"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let [first, second] = runs.map(|r| r.wait_with_output().unwrap());
    let ([first_end, second_end], [first_ok, second_ok]) = (
        ended.map(Option::unwrap),
        [first.status.success(), second.status.success()],
    );
    let (won, lost, won_end, lost_end) = match (first_ok, second_ok) {
        (true, false) => (first, second, first_end, second_end),
        (false, true) => (second, first, second_end, first_end),
        _ => panic!(
            "exactly one run must complete:\n{}\n{}",
            stderr(&first),
            stderr(&second)
        ),
    };
    assert!(
        lost_end < won_end,
        "the refused run stopped at {lost_end:?}, after the winner's whole run ({won_end:?})"
    );
    assert!(stderr(&won).is_empty(), "{}", stderr(&won));
    let message = stderr(&lost);
    assert!(
        (message.contains("run.partial exists") && message.contains("still running"))
            || message.contains("already exists"),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
    // The loser learnt at once: the folder is the winner's, whole.
    assert!(out.join("summary.json").is_file());
    assert!(
        !tmp.path().join("run.partial").exists(),
        "nothing mixed is left"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["trials"], 2);
    let traces = std::fs::read_dir(out.join("traces")).unwrap().count();
    assert_eq!(traces, 2, "one trace per trial of one run");
}

#[test]
fn a_failed_runs_partial_folder_and_its_error_are_kept_and_named() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let partial = tmp.path().join("run.partial");
    std::fs::create_dir(&partial).unwrap();
    std::fs::write(partial.join("error.txt"), "the earlier run's error\n").unwrap();
    let result = double_tap(&out).output().unwrap();
    assert!(!result.status.success());
    let message = stderr(&result);
    assert!(
        message.contains(&partial.display().to_string()) && message.contains("error.txt"),
        "{message}"
    );
    assert_eq!(
        std::fs::read_to_string(partial.join("error.txt")).unwrap(),
        "the earlier run's error\n"
    );
    assert!(!out.exists());
}

#[test]
fn an_out_that_cannot_be_a_new_folder_is_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("file");
    std::fs::write(&file, "").unwrap();
    std::fs::create_dir(tmp.path().join("done")).unwrap();
    for (out, expected) in [
        (tmp.path().join("newdir/.."), "`..`"),
        (tmp.path().join("file/run"), "is a file"),
        (tmp.path().join("done"), "already exists"),
    ] {
        let started = Instant::now();
        let result = double_tap(&out).output().unwrap();
        let message = stderr(&result);
        assert!(!result.status.success(), "{}", out.display());
        assert!(
            message.contains("--out") && message.contains(expected),
            "{}: {message}",
            out.display()
        );
        assert!(started.elapsed() < Duration::from_secs(5), "{message}");
    }
    assert!(!tmp.path().join("newdir").exists());
    assert_eq!(
        std::fs::read_dir(tmp.path().join("done")).unwrap().count(),
        0
    );
}

const DEMOS: &str = "demo,step,obs.x,act.dx,reward\n0,0,0,1,0\n0,1,1,1,0\n0,2,2,0,1\n";

fn train(demos: &Path, out: &Path) -> Output {
    hsome(&[
        "train",
        "--config",
        repo("configs/abstract.toml").to_str().unwrap(),
        "--demos",
        demos.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output()
    .unwrap()
}

#[test]
fn train_and_recall_refuse_to_write_over_their_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("demos.csv");
    std::fs::write(&demos, DEMOS).unwrap();
    // The same file by another name is the same file.
    let result = train(&demos, &tmp.path().join(".").join("demos.csv"));
    assert!(!result.status.success());
    assert!(stderr(&result).contains("--demos"), "{}", stderr(&result));
    assert_eq!(std::fs::read_to_string(&demos).unwrap(), DEMOS);

    let model = tmp.path().join("model.json");
    let trained = train(&demos, &model);
    assert!(trained.status.success(), "{}", stderr(&trained));
    let json = std::fs::read_to_string(&model).unwrap();
    for (out, input) in [(&model, "--model"), (&demos, "--observations")] {
        let result = hsome(&[
            "recall",
            "--model",
            model.to_str().unwrap(),
            "--observations",
            demos.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
        assert!(!result.status.success());
        assert!(stderr(&result).contains(input), "{}", stderr(&result));
    }
    assert_eq!(std::fs::read_to_string(&model).unwrap(), json);
    assert_eq!(std::fs::read_to_string(&demos).unwrap(), DEMOS);
    // Outputs are written through a temporary file that never stays behind.
    let names: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
}

#[test]
fn a_model_written_through_a_link_replaces_the_file_it_points_to() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("demos.csv");
    std::fs::write(&demos, DEMOS).unwrap();
    let real = tmp.path().join("real.json");
    std::fs::write(&real, "an older model").unwrap();
    let link = tmp.path().join("link.json");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let trained = train(&demos, &link);
    assert!(trained.status.success(), "{}", stderr(&trained));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&real)
            .unwrap()
            .contains("format_version")
    );
}

#[test]
fn sweeps_tunes_and_their_merges_claim_their_folders_the_same_way() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("folder");
    let partial = tmp.path().join("folder.partial");
    std::fs::create_dir(&partial).unwrap();
    std::fs::write(partial.join("error.txt"), "kept\n").unwrap();
    let scenario = repo("scenarios/single-tap.toml");
    let (scenario, out_text) = (scenario.to_str().unwrap(), out.to_str().unwrap());
    let shard = tmp.path().to_str().unwrap();
    for args in [
        vec![
            "sweep",
            scenario,
            "--weights",
            "0.45,0.25,0.3",
            "--out",
            out_text,
        ],
        vec!["sweep", "merge", shard, "--out", out_text],
        vec!["tune", scenario, "--seeds", "7", "--out", out_text],
        vec!["tune", "merge", shard, "--out", out_text],
    ] {
        let started = Instant::now();
        let result = hsome(&args).output().unwrap();
        let message = stderr(&result);
        assert!(!result.status.success(), "{args:?}");
        assert!(
            message.contains("folder.partial exists") && message.contains("error.txt"),
            "{args:?}: {message}"
        );
        assert!(started.elapsed() < Duration::from_secs(5), "{args:?}");
    }
    assert_eq!(
        std::fs::read_to_string(partial.join("error.txt")).unwrap(),
        "kept\n"
    );
}

/// Copies the files at the top of `from` into a new folder `to`.
fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

#[test]
fn a_run_folder_read_back_is_finished_its_links_are_replaced_and_another_runs_is_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let made = double_tap(&run).output().unwrap();
    assert!(made.status.success(), "{}", stderr(&made));
    let run_arg = run.to_str().unwrap();

    // A folder a killed run left, with a summary.json but not the rest, is refused by
    // every command that reads a run back.
    let partial = tmp.path().join("killed.partial");
    copy_files(&run, &partial);
    let partial_arg = partial.to_str().unwrap();
    for args in [
        vec!["compare", run_arg, partial_arg],
        vec!["rerun", partial_arg],
        vec!["plot", partial_arg],
    ] {
        let out = hsome(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} accepted a .partial folder");
        let message = stderr(&out);
        assert!(message.contains("did not finish"), "{args:?}: {message}");
        assert!(!message.contains("panicked"), "{message}");
    }

    // A figure that is a link to a file outside the folder: redrawing replaces the link,
    // and the file it pointed to is untouched.
    let outside = tmp.path().join("precious.svg");
    std::fs::write(&outside, "not a figure of this run").unwrap();
    let figure = run.join("profiles.svg");
    std::fs::remove_file(&figure).unwrap();
    std::os::unix::fs::symlink(&outside, &figure).unwrap();
    let plotted = hsome(&["plot", run_arg]).output().unwrap();
    assert!(plotted.status.success(), "{}", stderr(&plotted));
    assert_eq!(
        std::fs::read_to_string(&outside).unwrap(),
        "not a figure of this run"
    );
    assert!(!std::fs::symlink_metadata(&figure).unwrap().is_symlink());
    assert!(std::fs::read_to_string(&figure).unwrap().contains("<svg"));
    let names: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");

    // Another run's folder as --out: refused, its figures kept, unless --force.
    let other = tmp.path().join("other");
    copy_files(&run, &other);
    std::fs::write(other.join("summary.json"), "{}\n").unwrap();
    std::fs::write(other.join("profiles.svg"), "the other run's figure").unwrap();
    let other_arg = other.to_str().unwrap();
    let refused = hsome(&["plot", run_arg, "--out", other_arg])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(
        stderr(&refused).contains("another run's folder"),
        "{}",
        stderr(&refused)
    );
    assert_eq!(
        std::fs::read_to_string(other.join("profiles.svg")).unwrap(),
        "the other run's figure"
    );
    let forced = hsome(&["plot", run_arg, "--out", other_arg, "--force"])
        .output()
        .unwrap();
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert!(
        std::fs::read_to_string(other.join("profiles.svg"))
            .unwrap()
            .contains("<svg")
    );
}
