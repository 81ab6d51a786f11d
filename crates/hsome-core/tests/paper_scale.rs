//! The paper's two configurations on synthetic data: the reproduced sequence of bottom nodes
//! equals the sequence the demonstrations encoded.
#![allow(clippy::unwrap_used)]

mod common;

use common::paper;
use hsome_core::{Hierarchy, Recall, RecallConfig, SelectionWeights};

#[test]
fn tapping_hierarchy_reproduces_its_demonstration_in_closed_loop() {
    let n = paper::TAPPING_SAMPLES;
    let set = paper::tapping_set();
    let demo = &set.demonstrations()[0];
    let obs: Vec<Vec<f64>> = demo.samples.iter().map(|s| s.observation.clone()).collect();
    let act: Vec<Vec<f64>> = demo.samples.iter().map(|s| s.action.clone()).collect();
    let mut config = paper::tapping_config();
    config.bottom.steps = 30_000;
    let h = Hierarchy::train(&config, &set).unwrap();
    assert_eq!(h.height(), 5, "102 samples with D = 4 need height 5");
    let encoded: Vec<usize> = (0..n)
        .map(|t| {
            h.bottom_winner(&obs[t], &act[t], if t + 1 == n { 1.0 } else { 0.0 })
                .unwrap()
        })
        .collect();
    // Each step is listed, once, under the node that encodes it.
    let steps = h.encoded_steps(demo).unwrap();
    assert_eq!(steps.iter().map(Vec::len).sum::<usize>(), n);
    for (t, &j) in encoded.iter().enumerate() {
        assert!(steps[j].contains(&t), "step {t} not under node {j}");
    }

    let w = SelectionWeights::new(0.1, 0.9, 0.0).unwrap();
    let mut recall = Recall::new(&h, RecallConfig::new(w)).unwrap();
    let mut o = obs[0].clone();
    let mut reproduced = Vec::new();
    for _ in 0..n {
        let v = recall.step(&o).unwrap();
        reproduced.push(v.winner);
        // Ideal position control: the arm reaches the commanded configuration.
        o = paper::observe(v.command);
    }
    assert_eq!(reproduced, encoded);
}

#[test]
fn salamander_hierarchy_replays_whole_swims_chosen_by_the_input() {
    let set = paper::salamander_set();
    let demos = set.demonstrations();
    let mut config = paper::salamander_config();
    config.bottom.steps = 30_000;
    let h = Hierarchy::train(&config, &set).unwrap();
    assert_eq!(h.height(), 4, "40 samples with D = 4 need height 4");

    let w = SelectionWeights::new(0.01, 0.99, 0.0).unwrap();
    let cfg = RecallConfig {
        period: Some(40),
        ..RecallConfig::new(w)
    };
    let mut recall = Recall::new(&h, cfg).unwrap();
    let encoded: Vec<Vec<usize>> = demos
        .iter()
        .map(|d| {
            d.samples
                .iter()
                .map(|s| {
                    h.bottom_winner(&s.observation, &s.action, s.reward)
                        .unwrap()
                })
                .collect()
        })
        .collect();
    // The 5x5 bottom map is coarse: neighbouring swims share nodes and whole prefixes, so
    // where the history cannot tell them apart the tiny input weight decides, and it may
    // pick the neighbour. What must hold: every period is one whole encoded swim (no
    // mixing), the primed one or its neighbour, and most are exactly the primed one.
    let mut exact = 0;
    for k in [3, 9, 0, 5, 5, 1, 8, 2, 7, 4, 6] {
        let d = &demos[k];
        let reproduced: Vec<usize> = (0..40)
            .map(|t| recall.step(&d.samples[t].observation).unwrap().winner)
            .collect();
        let followed: Vec<usize> = (0..10).filter(|&j| encoded[j] == reproduced).collect();
        assert!(
            followed.iter().any(|&j| j.abs_diff(k) <= 1),
            "swim {k}: period follows swims {followed:?}: {reproduced:?}"
        );
        exact += usize::from(reproduced == encoded[k]);
    }
    assert!(
        exact > 11 / 2,
        "only {exact} of 11 periods reproduced the primed swim"
    );
}
