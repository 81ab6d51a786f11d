//! The paper's two configurations on synthetic data: the reproduced sequence of bottom nodes
//! equals the sequence the demonstrations encoded.
#![allow(clippy::unwrap_used)]

use std::f64::consts::PI;

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights,
    TrainingSet,
};

fn shapes(s: &[usize]) -> Vec<LayerShape> {
    s.iter().map(|&n| LayerShape { rows: n, cols: n }).collect()
}

/// Five joints, the elbow approaching and retracting twice; fingertip and skin pressure in
/// contact. The action is the next joint configuration (position control).
fn joints(t: usize, n: usize) -> [f64; 5] {
    let s = t as f64 / (n - 1) as f64;
    let tap = (2.0 * PI * 2.0 * s).sin().max(0.0) * if s < 0.75 { 1.0 } else { 0.0 };
    [
        0.3 + 0.8 * s,
        -0.2 + 0.4 * (PI * s).sin(),
        tap,
        -0.5 + 0.9 * tap,
        0.1 * (3.0 * PI * s).cos(),
    ]
}

fn observe(q: &[f64]) -> Vec<f64> {
    let contact = (q[3] - 0.3).max(0.0);
    let mut o = q.to_vec();
    o.extend([contact, 0.8 * contact]);
    o
}

#[test]
fn tapping_hierarchy_reproduces_its_demonstration_in_closed_loop() {
    let n = 102;
    let obs: Vec<Vec<f64>> = (0..n).map(|t| observe(&joints(t, n))).collect();
    let act: Vec<Vec<f64>> = (0..n)
        .map(|t| joints((t + 1).min(n - 1), n).to_vec())
        .collect();
    let names: Vec<String> = ["sp", "sr", "ey", "er", "wy", "finger", "skin"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let set = TrainingSet::new(
        names.clone(),
        names[..5].to_vec(),
        vec![Demonstration::with_final_reward(obs.clone(), act.clone()).unwrap()],
    )
    .unwrap();
    let mut config = HierarchyConfig {
        layers: shapes(&[8, 5, 4, 4]),
        ..HierarchyConfig::default()
    };
    config.bottom.steps = 30_000;
    let h = Hierarchy::train(&config, &set).unwrap();
    assert_eq!(h.height(), 5, "102 samples with D = 4 need height 5");
    let encoded: Vec<usize> = (0..n)
        .map(|t| {
            h.bottom_winner(&obs[t], &act[t], if t + 1 == n { 1.0 } else { 0.0 })
                .unwrap()
        })
        .collect();

    let w = SelectionWeights::new(0.1, 0.9, 0.0).unwrap();
    let mut recall = Recall::new(&h, RecallConfig::new(w)).unwrap();
    let mut o = obs[0].clone();
    let mut reproduced = Vec::new();
    for _ in 0..n {
        let v = recall.step(&o).unwrap();
        reproduced.push(v.winner);
        // Ideal position control: the arm reaches the commanded configuration.
        o = observe(v.command);
    }
    assert_eq!(reproduced, encoded);
}

#[test]
fn salamander_hierarchy_replays_whole_swims_chosen_by_the_input() {
    let mut demos = Vec::new();
    for k in 0..10 {
        let offset = -0.7 + 1.4 * k as f64 / 9.0;
        let mut obs = Vec::new();
        let mut act = Vec::new();
        for t in 0..40 {
            let phase = 2.0 * PI * t as f64 / 40.0;
            obs.push(vec![offset, 1.0]);
            let mut a: Vec<f64> = (0..6)
                .map(|i| {
                    0.4 * (phase + i as f64 * PI / 3.0).sin() * ((i + 5) as f64 / 10.0)
                        + 0.2 * offset
                })
                .collect();
            a.extend([0.0; 4]);
            act.push(a);
        }
        demos.push(Demonstration::with_final_reward(obs, act).unwrap());
    }
    let set = TrainingSet::new(
        vec!["proximity_difference".into(), "swimming".into()],
        (0..10).map(|i| format!("joint{i}")).collect(),
        demos.clone(),
    )
    .unwrap();
    let mut config = HierarchyConfig {
        layers: shapes(&[10, 7, 5]),
        ..HierarchyConfig::default()
    };
    config.bottom.rows = 5;
    config.bottom.cols = 5;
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
