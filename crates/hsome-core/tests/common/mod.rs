//! Integer-domain helpers shared by the behaviour tests: the closed loop is `o' = o + a`.
#![allow(dead_code, clippy::unwrap_used)]

pub mod paper;

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights,
    TrainingSet,
};

/// Observations visited by a walk from `start` taking `actions`, one per step.
pub fn walk(start: i64, actions: &[i64]) -> Vec<i64> {
    let mut o = start;
    actions
        .iter()
        .map(|a| {
            let here = o;
            o += a;
            here
        })
        .collect()
}

/// A demonstration of the walk, with reward 1 on its last step (the paper's convention).
pub fn demo(start: i64, actions: &[i64]) -> Demonstration {
    let obs = walk(start, actions);
    Demonstration::with_final_reward(
        obs.iter().map(|&o| vec![o as f64]).collect(),
        actions.iter().map(|&a| vec![a as f64]).collect(),
    )
    .unwrap()
}

/// Actions that visit `observations` in order and then stay (action 0 on the last step).
pub fn actions_through(observations: &[i64]) -> Vec<i64> {
    let mut a: Vec<i64> = observations.windows(2).map(|w| w[1] - w[0]).collect();
    a.push(0);
    a
}

pub fn set(demos: Vec<Demonstration>) -> TrainingSet {
    TrainingSet::new(vec!["x".into()], vec!["dx".into()], demos).unwrap()
}

/// A small hierarchy with room to spare in every layer.
pub fn config(d: usize, bottom: usize) -> HierarchyConfig {
    let mut c = HierarchyConfig {
        stm_capacity: d,
        layers: vec![LayerShape { rows: 8, cols: 8 }; 8],
        ..HierarchyConfig::default()
    };
    c.bottom.rows = bottom;
    c.bottom.cols = bottom;
    c.bottom.steps = 20_000;
    c
}

pub fn train(d: usize, bottom: usize, demos: Vec<Demonstration>) -> Hierarchy {
    Hierarchy::train(&config(d, bottom), &set(demos)).unwrap()
}

pub fn weights(lambda: f64, psi: f64, phi: f64) -> RecallConfig {
    RecallConfig::new(SelectionWeights::new(lambda, psi, phi).unwrap())
}

/// Closed-loop reproduction for `steps` steps from `start`: returns the commanded actions,
/// rounded to the integer domain.
pub fn reproduce(h: &Hierarchy, cfg: RecallConfig, start: i64, steps: usize) -> Vec<i64> {
    let mut recall = Recall::new(h, cfg).unwrap();
    let mut o = start;
    (0..steps)
        .map(|_| {
            let a = recall.step(&[o as f64]).unwrap().command[0].round() as i64;
            o += a;
            a
        })
        .collect()
}
