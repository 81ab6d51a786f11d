//! Synthetic data at the paper's two scales (section IV), shared by the paper-scale tests and
//! the recall benchmark:
//! - tapping: one demonstration of 102 samples, 7-D observation, 5-D action, for a bottom
//!   12x12 map and layers 8x8, 5x5, 4x4, 4x4 (D = 4);
//! - salamander: ten demonstrations of 40 samples, 2-D observation, 10-D action, for a
//!   bottom 5x5 map and layers 10x10, 7x7, 5x5 (D = 4).
#![allow(dead_code, clippy::unwrap_used)]

use std::f64::consts::PI;

use hsome_core::{Demonstration, HierarchyConfig, LayerShape, TrainingSet};

/// Samples in the tapping demonstration (the paper's 102).
pub const TAPPING_SAMPLES: usize = 102;

fn shapes(s: &[usize]) -> Vec<LayerShape> {
    s.iter().map(|&n| LayerShape { rows: n, cols: n }).collect()
}

/// Five joints, the elbow approaching and retracting twice; the action at `t` is the joint
/// configuration at `t + 1` (position control).
pub fn joints(t: usize) -> [f64; 5] {
    let s = t as f64 / (TAPPING_SAMPLES - 1) as f64;
    let tap = (2.0 * PI * 2.0 * s).sin().max(0.0) * if s < 0.75 { 1.0 } else { 0.0 };
    [
        0.3 + 0.8 * s,
        -0.2 + 0.4 * (PI * s).sin(),
        tap,
        -0.5 + 0.9 * tap,
        0.1 * (3.0 * PI * s).cos(),
    ]
}

/// The joints plus fingertip and skin pressure while in contact.
pub fn observe(q: &[f64]) -> Vec<f64> {
    let contact = (q[3] - 0.3).max(0.0);
    let mut o = q.to_vec();
    o.extend([contact, 0.8 * contact]);
    o
}

/// The synthetic double tap as a training set.
pub fn tapping_set() -> TrainingSet {
    let n = TAPPING_SAMPLES;
    let obs: Vec<Vec<f64>> = (0..n).map(|t| observe(&joints(t))).collect();
    let act: Vec<Vec<f64>> = (0..n)
        .map(|t| joints((t + 1).min(n - 1)).to_vec())
        .collect();
    let names: Vec<String> = ["sp", "sr", "ey", "er", "wy", "finger", "skin"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let demo = Demonstration::with_final_reward(obs, act).unwrap();
    TrainingSet::new(names.clone(), names[..5].to_vec(), vec![demo]).unwrap()
}

/// The paper's tapping hierarchy (default bottom map: 12x12, Moore schedule).
pub fn tapping_config() -> HierarchyConfig {
    HierarchyConfig {
        layers: shapes(&[8, 5, 4, 4]),
        ..HierarchyConfig::default()
    }
}

/// Ten 40-step swimming periods (paper Eq. 5), one per value of the proximity difference.
pub fn salamander_set() -> TrainingSet {
    let demos = (0..10)
        .map(|k| {
            let offset = -0.7 + 1.4 * k as f64 / 9.0;
            let (obs, act) = (0..40)
                .map(|t| {
                    let phase = 2.0 * PI * t as f64 / 40.0;
                    let mut a: Vec<f64> = (0..6)
                        .map(|i| {
                            0.4 * (phase + i as f64 * PI / 3.0).sin() * ((i + 5) as f64 / 10.0)
                                + 0.2 * offset
                        })
                        .collect();
                    a.extend([0.0; 4]);
                    (vec![offset, 1.0], a)
                })
                .unzip();
            Demonstration::with_final_reward(obs, act).unwrap()
        })
        .collect();
    TrainingSet::new(
        vec!["proximity_difference".into(), "swimming".into()],
        (0..10).map(|i| format!("joint{i}")).collect(),
        demos,
    )
    .unwrap()
}

/// The paper's salamander hierarchy.
pub fn salamander_config() -> HierarchyConfig {
    let mut config = HierarchyConfig {
        layers: shapes(&[10, 7, 5]),
        ..HierarchyConfig::default()
    };
    config.bottom.rows = 5;
    config.bottom.cols = 5;
    config
}
