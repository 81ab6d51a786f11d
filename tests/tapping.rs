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
    // The hand meets nothing but the skin, as in the demonstrations.
    for t in r.summary["per_trial"].as_array().unwrap() {
        assert_eq!(t["stray_contact_time"].as_f64(), Some(0.0), "{t}");
    }
    // Paper Fig. 7(a): the winner's historical match grows progressively along the
    // reproduction (one value per decision, from the trace).
    let hm = winner_hm_per_decision(&r.text("traces/trial-00.csv"));
    assert!(hm.len() > 90, "{} decisions", hm.len());
    assert!(hm[0] < 0.3 && hm[hm.len() - 1] > 0.5, "{hm:?}");
    let rising = hm.windows(2).filter(|w| w[1] > w[0]).count();
    assert!(rising * 10 >= (hm.len() - 1) * 9, "{hm:?}");
}

/// The `hm` column of a trace, once per decision.
fn winner_hm_per_decision(trace: &str) -> Vec<f64> {
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (decision, hm) = (col("decision"), col("hm"));
    let mut out = Vec::new();
    let mut last = None;
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if last != Some(fields[decision]) {
            last = Some(fields[decision]);
            out.push(fields[hm].parse().unwrap());
        }
    }
    out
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
fn a_single_tap_emerges_from_the_discounted_reward() {
    // Never demonstrated: trials tap once and reach rest sooner than their double-tap
    // demonstration, as many as the scenario asks for, and every trial falls in one of the
    // paper's classes.
    let r = run("single-tap", &[], 2);
    let outcomes = r.summary["outcomes"].as_object().unwrap();
    let classified: u64 = outcomes.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(classified as usize, r.count("trials"), "{outcomes:?}");
    assert!(
        r.count("success") >= r.criterion("min_success") as usize,
        "{} of {} trials tapped once and reached rest sooner; the scenario asks for {}\n{}",
        r.count("success"),
        r.count("trials"),
        r.criterion("min_success"),
        r.table
    );
    assert_eq!(r.summary["criteria_met"], true);
    // A single tap leaves the demonstrated sequence: its winners stop encoding the steps of
    // the demonstration they are taken at.
    for t in r.summary["per_trial"].as_array().unwrap() {
        if t["success"] == true {
            assert!(t["lockstep"].as_f64().unwrap() < 1.0, "{t}");
            assert_eq!(t["graph_skips_a_tap"], true, "{t}");
        }
    }
    // Ablation: the same selection with φ's weight given to the historical match never
    // leaves the demonstrated double tap.
    let a = run(
        "single-tap",
        &[
            "reproduction.weights.psi=0.725",
            "reproduction.weights.phi=0",
        ],
        2,
    );
    assert_eq!(a.count("success"), 0, "{}", a.table);
    // Ablation: with the paper's global reward the same weights give fewer single taps.
    let g = run("single-tap", &["reproduction.reward=\"global\""], 2);
    assert!(
        g.count("success") < r.count("success"),
        "global {} vs successors {}\n{}",
        g.count("success"),
        r.count("success"),
        g.table
    );
}

#[test]
fn the_papers_weights_give_the_papers_mix_under_the_capacity_reading() {
    // docs/notebook/2026-12-15-three-historical-match-readings.md: with the match counted
    // over the STM capacity, the paper's own weights give single taps, double taps and
    // trials without contact, as the paper reports; under the default (span) reading they
    // give none.
    // The paper's own definitions throughout: its weights and its global reward.
    let paper = [
        "reproduction.weights.lambda=0.45",
        "reproduction.weights.psi=0.495",
        "reproduction.weights.phi=0.055",
    ];
    let capacity = run(
        "single-tap",
        &[
            &paper[..],
            &[
                "reproduction.historical_match=\"capacity\"",
                "reproduction.reward=\"global\"",
            ],
        ]
        .concat(),
        2,
    );
    let outcomes = &capacity.summary["outcomes"];
    for class in ["single_tap", "double_tap", "no_contact"] {
        assert!(outcomes[class].as_u64().unwrap() > 0, "{}", capacity.table);
    }
    assert!(capacity.count("success") > 0, "{}", capacity.table);
    let default = run(
        "single-tap",
        &[&paper[..], &["reproduction.reward=\"global\""]].concat(),
        2,
    );
    assert_eq!(default.count("success"), 0, "{}", default.table);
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
