//! The paper's tactile-gesture results, held by CI. Thresholds come from each scenario's
//! `[criteria]` (read back from summary.json), never from this file.
#![allow(clippy::unwrap_used)]

use regressions::run;

#[test]
fn double_tap_is_reproduced() {
    let r = run("double-tap", &[], 2);
    assert!(
        r.count("success") >= r.criterion("min_success") as usize,
        "{} of {} trials tapped {} times and reached rest; the scenario asks for {}\n{}",
        r.count("success"),
        r.count("trials"),
        r.criterion("taps"),
        r.criterion("min_success"),
        r.table
    );
    assert_eq!(r.summary["criteria_met"], true);
}

#[test]
fn double_tap_fails_without_the_historical_match() {
    // Ablation: the input match alone cannot tell approach from retract at equal joint
    // angles (no velocities are observed), so most trials must fail.
    let r = run(
        "double-tap",
        &[
            "reproduction.weights.lambda=1",
            "reproduction.weights.psi=0",
        ],
        2,
    );
    assert!(
        r.count("success") * 2 < r.count("trials"),
        "with ψ = 0, {} of {} trials still succeeded\n{}",
        r.count("success"),
        r.count("trials"),
        r.table
    );
}

#[test]
fn a_push_mid_gesture_is_recovered() {
    let r = run("double-tap-push", &[], 2);
    assert!(
        r.count("success") >= r.criterion("min_success") as usize,
        "{} of {} pushed trials succeeded; the scenario asks for {}\n{}",
        r.count("success"),
        r.count("trials"),
        r.criterion("min_success"),
        r.table
    );
}

#[test]
fn a_triple_tap_can_be_taught_too() {
    let r = run(
        "double-tap",
        &[
            "trials=4",
            "demonstrator.taps=3",
            "criteria.taps=3",
            "criteria.min_success=4",
        ],
        2,
    );
    assert_eq!(
        r.summary["tap_counts"],
        serde_json::json!([3, 3, 3, 3]),
        "{}",
        r.table
    );
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let sets = ["trials=6", "criteria.min_success=6"];
    let one = run("double-tap", &sets, 1);
    let two = run("double-tap", &sets, 2);
    assert_eq!(one.text("summary.json"), two.text("summary.json"));
    assert_eq!(
        one.text("traces/trial-03.csv"),
        two.text("traces/trial-03.csv")
    );
}

#[test]
fn pooled_training_shares_one_hierarchy() {
    let r = run(
        "double-tap",
        &["trials=2", "training=\"pooled\"", "criteria.min_success=2"],
        2,
    );
    assert!(r.folder.join("hierarchy.json").is_file());
    assert!(!r.folder.join("hierarchies").exists());
    assert_eq!(r.summary["training"], "pooled");
    assert_eq!(r.count("trials"), 2);
}
