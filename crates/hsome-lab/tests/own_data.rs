//! HSOME on a researcher's own data, through the `hsome` binary: `train` then `recall`.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

mod common;
use common::hsome;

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
const DEMONSTRATED: [f64; 6] = [1.0, 1.0, -1.0, -1.0, 2.0, 0.0];

/// Writes the chain and trains `configs/abstract.toml` on it; returns (demos, model).
fn trained(dir: &Path) -> (PathBuf, PathBuf) {
    let demos = dir.join("chain.csv");
    std::fs::write(&demos, CHAIN).unwrap();
    let model = dir.join("model.json");
    let out = hsome(&[
        "train",
        "--config",
        &abstract_config(),
        "--demos",
        demos.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (demos, model)
}

/// Replays `model` under the chain's observations; returns the (rounded) actions.
fn replay(dir: &Path, model: &Path, observations: &Path, weights: &str) -> Vec<f64> {
    let replay = dir.join("replay.csv");
    let out = hsome(&[
        "recall",
        "--model",
        model.to_str().unwrap(),
        "--observations",
        observations.to_str().unwrap(),
        "--weights",
        weights,
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&replay).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    // A `demo` column in the observations is carried into the replay, first.
    let with_demo = std::fs::read_to_string(observations)
        .unwrap()
        .starts_with("demo,");
    let want = if with_demo {
        "demo,step,node,act.dx,im,hm,dr,ap"
    } else {
        "step,node,act.dx,im,hm,dr,ap"
    };
    assert_eq!(header, want);
    let column = header.split(',').position(|h| h == "act.dx").unwrap();
    lines
        .map(|l| {
            l.split(',')
                .nth(column)
                .unwrap()
                .parse::<f64>()
                .unwrap()
                .round()
        })
        .collect()
}

#[test]
fn each_episode_of_the_observations_starts_with_an_empty_memory() {
    // Two episodes of the chain in one file: each new `demo` value is a new reproduction,
    // so the second gives back the demonstration as the first does.
    let tmp = tempfile::tempdir().unwrap();
    let (_, model) = trained(tmp.path());
    let second = CHAIN.lines().skip(1).map(|l| format!("1{}\n", &l[1..]));
    let two: String = CHAIN
        .lines()
        .map(|l| format!("{l}\n"))
        .chain(second)
        .collect();
    let episodes = tmp.path().join("two.csv");
    std::fs::write(&episodes, &two).unwrap();
    let twice: Vec<f64> = DEMONSTRATED.iter().chain(&DEMONSTRATED).copied().collect();
    assert_eq!(replay(tmp.path(), &model, &episodes, "0.1,0.9,0"), twice);
    // Ablation: the same rows as one episode (no `demo` column) carry the first half's
    // history into the second, and the second half goes wrong.
    let one: String = two
        .lines()
        .map(|l| format!("{}\n", l.split_once(',').unwrap().1))
        .collect();
    let single = tmp.path().join("one.csv");
    std::fs::write(&single, one).unwrap();
    assert_ne!(replay(tmp.path(), &model, &single, "0.1,0.9,0"), twice);
}

#[test]
fn train_then_recall_gives_back_the_demonstrated_actions() {
    let tmp = tempfile::tempdir().unwrap();
    let (demos, model) = trained(tmp.path());
    assert_eq!(
        replay(tmp.path(), &model, &demos, "0.1,0.9,0"),
        DEMONSTRATED
    );
}

#[test]
fn recall_without_history_cannot_tell_the_aliased_steps_apart() {
    // The ablation of the test above: with the input match alone, observation 1 (and 0)
    // always gets the same action, so the replay must differ from the demonstration.
    let tmp = tempfile::tempdir().unwrap();
    let (demos, model) = trained(tmp.path());
    assert_ne!(replay(tmp.path(), &model, &demos, "1,0,0"), DEMONSTRATED);
}

#[test]
fn mismatched_observation_columns_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, model) = trained(tmp.path());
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

#[test]
fn observations_far_outside_the_demonstrated_range_are_warned_of_by_channel() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, model) = trained(tmp.path());
    let recall = |rows: &str| {
        let obs = tmp.path().join("obs.csv");
        std::fs::write(&obs, format!("obs.x\n{rows}")).unwrap();
        hsome(&[
            "recall",
            "--model",
            model.to_str().unwrap(),
            "--observations",
            obs.to_str().unwrap(),
            "--weights",
            "0.1,0.9,0",
            "--out",
            tmp.path().join("r.csv").to_str().unwrap(),
        ])
    };
    // The chain's x covered [0, 2]: 2.5 is within half a range of it, 9 and -3 are not.
    let inside = recall("0\n2.5\n1\n");
    assert!(inside.status.success());
    assert!(
        !String::from_utf8_lossy(&inside.stderr).contains("warning"),
        "{}",
        String::from_utf8_lossy(&inside.stderr)
    );
    let outside = recall("0\n9\n-3\n1\n");
    assert!(outside.status.success(), "a warning, not an error");
    let err = String::from_utf8_lossy(&outside.stderr);
    assert!(
        err.contains("warning: observation `x`: 2 of 4 rows")
            && err.contains("[0, 2]")
            && err.contains("row 2, 3.5 ranges beyond"),
        "{err}"
    );
}
