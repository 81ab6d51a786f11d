//! One reproduction step of the paper's two hierarchies (section IV):
//! - tapping: bottom 12x12; layers 8x8, 5x5, 4x4, 4x4; D = 4; one demonstration of 102
//!   samples, 7-D observation, 5-D action;
//! - salamander: bottom 5x5; layers 10x10, 7x7, 5x5; D = 4; ten demonstrations of 40
//!   samples, 2-D observation, 10-D action.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use hsome_core::{Hierarchy, Recall, RecallConfig, SelectionWeights, TrainingSet};

#[path = "../tests/common/paper.rs"]
mod paper;

/// A trained hierarchy and every observation of its demonstrations, in order.
fn trained(set: &TrainingSet, config: &hsome_core::HierarchyConfig) -> (Hierarchy, Vec<Vec<f64>>) {
    let obs = set
        .demonstrations()
        .iter()
        .flat_map(|d| d.samples.iter().map(|s| s.observation.clone()))
        .collect();
    (Hierarchy::train(config, set).unwrap(), obs)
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
    let (tap, tap_obs) = trained(&paper::tapping_set(), &paper::tapping_config());
    bench_steps(
        c,
        "recall step tapping (12x12; 8x8 5x5 4x4 4x4; D=4)",
        &tap,
        &tap_obs,
        102,
        SelectionWeights::new(0.1, 0.9, 0.0).unwrap(),
    );
    let (sal, sal_obs) = trained(&paper::salamander_set(), &paper::salamander_config());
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
