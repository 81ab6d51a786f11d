//! HSOME on a researcher's own data, through the `hsome` binary: `train` then `recall`.

use std::path::Path;
use std::process::{Command, Output};

fn hsome(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hsome"))
        .args(args)
        .output()
        .expect("hsome runs")
}

fn abstract_config() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/abstract.toml")
        .display()
        .to_string()
}

/// Observations 0 1 2 1 0 2 with actions +1 +1 -1 -1 +2 0: observation 1 needs +1 the
/// first time and -1 the second, and observation 0 needs +1 then +2.
const CHAIN: &str = "demo,step,obs.x,act.dx,reward
0,0,0,1,0
0,1,1,1,0
0,2,2,-1,0
0,3,1,-1,0
0,4,0,2,0
0,5,2,0,1
";

#[test]
fn train_then_recall_gives_back_the_demonstrated_actions() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("chain.csv");
    std::fs::write(&demos, CHAIN).unwrap();
    let model = tmp.path().join("model.json");
    let trained = hsome(&[
        "train",
        "--config",
        &abstract_config(),
        "--demos",
        demos.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );

    let replay = tmp.path().join("replay.csv");
    let recalled = hsome(&[
        "recall",
        "--model",
        model.to_str().unwrap(),
        "--observations",
        demos.to_str().unwrap(),
        "--weights",
        "0.1,0.9,0",
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(
        recalled.status.success(),
        "{}",
        String::from_utf8_lossy(&recalled.stderr)
    );
    let text = std::fs::read_to_string(&replay).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,node,act.dx,im,hm,dr,ap"));
    let actions: Vec<f64> = lines
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap().round())
        .collect();
    assert_eq!(actions, vec![1.0, 1.0, -1.0, -1.0, 2.0, 0.0]);
}

#[test]
fn recall_without_history_cannot_tell_the_aliased_steps_apart() {
    // The ablation of the test above: with the input match alone, observation 1 (and 0)
    // always gets the same action, so the replay must differ from the demonstration.
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("chain.csv");
    std::fs::write(&demos, CHAIN).unwrap();
    let model = tmp.path().join("model.json");
    let out = hsome(&[
        "train",
        "--config",
        &abstract_config(),
        "--demos",
        demos.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let replay = tmp.path().join("replay.csv");
    let out = hsome(&[
        "recall",
        "--model",
        model.to_str().unwrap(),
        "--observations",
        demos.to_str().unwrap(),
        "--weights",
        "1,0,0",
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&replay).unwrap();
    let actions: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap().round())
        .collect();
    assert_ne!(actions, vec![1.0, 1.0, -1.0, -1.0, 2.0, 0.0]);
}

#[test]
fn mismatched_observation_columns_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("chain.csv");
    std::fs::write(&demos, CHAIN).unwrap();
    let model = tmp.path().join("model.json");
    assert!(
        hsome(&[
            "train",
            "--config",
            &abstract_config(),
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            model.to_str().unwrap()
        ])
        .status
        .success()
    );
    let obs = tmp.path().join("obs.csv");
    std::fs::write(&obs, "obs.y\n0\n").unwrap();
    let out = hsome(&[
        "recall",
        "--model",
        model.to_str().unwrap(),
        "--observations",
        obs.to_str().unwrap(),
        "--out",
        tmp.path().join("r.csv").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing column `obs.x`"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_bad_configuration_names_file_line_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("chain.csv");
    std::fs::write(&demos, CHAIN).unwrap();
    let config = tmp.path().join("bad.toml");
    std::fs::write(
        &config,
        "stm_capacity = 17\n[[layers]]\nrows = 2\ncols = 2\n",
    )
    .unwrap();
    let out = hsome(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--demos",
        demos.to_str().unwrap(),
        "--out",
        tmp.path().join("m.json").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:1:16: key `stm_capacity`"), "{err}");
}
