//! Perturbation-recovery blend: command = (1 - w) * action + w * expected observation for
//! action channels with an observation channel of the same name; others untouched.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights,
    TrainingSet,
};

fn hierarchy() -> Hierarchy {
    // Observed joint angle q and contact c; actions are the target of q and a gripper.
    let q = [0.0, 0.2, 0.5, 0.9, 1.0, 0.7];
    let obs: Vec<Vec<f64>> = q
        .iter()
        .enumerate()
        .map(|(t, &q)| vec![q, (t % 2) as f64])
        .collect();
    let act: Vec<Vec<f64>> = (0..q.len())
        .map(|t| vec![q[(t + 1).min(q.len() - 1)], 0.1 * t as f64])
        .collect();
    let set = TrainingSet::new(
        vec!["q".into(), "contact".into()],
        vec!["gripper".into(), "q".into()],
        vec![
            Demonstration::with_final_reward(obs, act.iter().map(|a| vec![a[1], a[0]]).collect())
                .unwrap(),
        ],
    )
    .unwrap();
    let mut c = HierarchyConfig {
        layers: vec![LayerShape { rows: 3, cols: 3 }; 2],
        ..HierarchyConfig::default()
    };
    c.bottom.rows = 4;
    c.bottom.cols = 4;
    c.bottom.steps = 10_000;
    Hierarchy::train(&c, &set).unwrap()
}

#[test]
fn command_is_the_documented_blend() {
    let h = hierarchy();
    let weights = SelectionWeights::new(0.5, 0.5, 0.0).unwrap();
    for w in [0.0, 0.25, 1.0] {
        let mut recall = Recall::new(
            &h,
            RecallConfig {
                recovery: w,
                ..RecallConfig::new(weights)
            },
        )
        .unwrap();
        for o in [[0.0, 0.0], [0.5, 1.0], [0.9, 0.0], [0.3, 0.0]] {
            let v = recall.step(&o).unwrap();
            let (action, expected) = (h.node_action(v.winner), h.node_observation(v.winner));
            assert_eq!(v.action, action);
            assert_eq!(v.expected_observation, expected);
            // Action 0 ("gripper") has no observation of its name: untouched.
            assert_eq!(v.command[0], action[0]);
            // Action 1 ("q") is blended with observation 0 ("q").
            let blended = (1.0 - w) * action[1] + w * expected[0];
            assert!((v.command[1] - blended).abs() < 1e-15, "w = {w}");
            if w > 0.0 && (action[1] - expected[0]).abs() > 1e-6 {
                assert_ne!(v.command[1], action[1]);
            }
        }
    }
}
