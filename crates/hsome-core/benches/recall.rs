//! One reproduction step of the paper's two hierarchies (section IV):
//! - tapping: bottom 12x12; layers 8x8, 5x5, 4x4, 4x4; D = 4; one demonstration of 102
//!   samples, 7-D observation, 5-D action;
//! - salamander: bottom 5x5; layers 10x10, 7x7, 5x5; D = 4; ten demonstrations of 40
//!   samples, 2-D observation, 10-D action.
#![allow(missing_docs, clippy::unwrap_used)]

use std::f64::consts::PI;

use criterion::{Criterion, criterion_group, criterion_main};
use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights,
    TrainingSet,
};

fn shapes(s: &[usize]) -> Vec<LayerShape> {
    s.iter().map(|&n| LayerShape { rows: n, cols: n }).collect()
}

/// A synthetic double tap: five joints, the elbow approaching and retracting twice, with
/// fingertip and skin pressure while in contact; the action is the next joint target.
fn tapping() -> (Hierarchy, Vec<Vec<f64>>) {
    let n = 102;
    let joints = |t: usize| -> [f64; 5] {
        let s = t as f64 / (n - 1) as f64;
        let tap = (2.0 * PI * 2.0 * s).sin().max(0.0) * (s < 0.75) as u8 as f64;
        [
            0.3 + 0.8 * s,
            -0.2 + 0.4 * (PI * s).sin(),
            1.0 * tap,
            -0.5 + 0.9 * tap,
            0.1 * (3.0 * PI * s).cos(),
        ]
    };
    let mut obs = Vec::new();
    let mut act = Vec::new();
    for t in 0..n {
        let q = joints(t);
        let contact = (q[3] - 0.3).max(0.0);
        let mut o = q.to_vec();
        o.extend([contact, 0.8 * contact]);
        obs.push(o);
        act.push(joints((t + 1).min(n - 1)).to_vec());
    }
    let demo = Demonstration::with_final_reward(obs.clone(), act).unwrap();
    let obs_names = [
        "shoulder_pitch",
        "shoulder_roll",
        "elbow_yaw",
        "elbow_roll",
        "wrist_yaw",
        "fingertip",
        "skin",
    ];
    let set = TrainingSet::new(
        obs_names.iter().map(|s| s.to_string()).collect(),
        obs_names[..5].iter().map(|s| s.to_string()).collect(),
        vec![demo],
    )
    .unwrap();
    let config = HierarchyConfig {
        layers: shapes(&[8, 5, 4, 4]),
        ..HierarchyConfig::default()
    };
    (Hierarchy::train(&config, &set).unwrap(), obs)
}

/// Ten 40-step swimming periods (paper Eq. 5), one per value of the proximity difference.
fn salamander() -> (Hierarchy, Vec<Vec<f64>>) {
    let mut demos = Vec::new();
    let mut all_obs = Vec::new();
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
        all_obs.extend(obs.iter().cloned());
        demos.push(Demonstration::with_final_reward(obs, act).unwrap());
    }
    let set = TrainingSet::new(
        vec!["proximity_difference".into(), "swimming".into()],
        (0..10).map(|i| format!("joint{i}")).collect(),
        demos,
    )
    .unwrap();
    let mut config = HierarchyConfig {
        layers: shapes(&[10, 7, 5]),
        ..HierarchyConfig::default()
    };
    config.bottom.rows = 5;
    config.bottom.cols = 5;
    (Hierarchy::train(&config, &set).unwrap(), all_obs)
}

fn bench_steps(
    c: &mut Criterion,
    name: &str,
    h: &Hierarchy,
    obs: &[Vec<f64>],
    period: usize,
    w: SelectionWeights,
) {
    let cfg = RecallConfig {
        period: Some(period),
        ..RecallConfig::new(w)
    };
    let mut recall = Recall::new(h, cfg).unwrap();
    let mut t = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let view = recall.step(&obs[t % obs.len()]).unwrap();
            let winner = view.winner;
            t += 1;
            winner
        })
    });
}

fn recall_step(c: &mut Criterion) {
    let (tap, tap_obs) = tapping();
    bench_steps(
        c,
        "recall step tapping (12x12; 8x8 5x5 4x4 4x4; D=4)",
        &tap,
        &tap_obs,
        102,
        SelectionWeights::new(0.1, 0.9, 0.0).unwrap(),
    );
    let (sal, sal_obs) = salamander();
    bench_steps(
        c,
        "recall step salamander (5x5; 10x10 7x7 5x5; D=4)",
        &sal,
        &sal_obs,
        40,
        SelectionWeights::new(0.01, 0.99, 0.0).unwrap(),
    );
}

criterion_group!(benches, recall_step);
criterion_main!(benches);
