//! A reading outside the range the demonstrations covered, with and without
//! `clamp_observation`: min-max scaling stretches a narrow channel, so unclamped the reading's
//! distance in that channel alone picks the node at that channel's edge; clamped, the reading
//! counts as the edge and the other channel decides.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, Recall, RecallConfig, SelectionWeights, TrainingSet,
};

/// Three demonstrations of two steps, one per (wide, narrow) observation, each holding its
/// own action: A = (-1, 0.93) → +1, B = (+1, 0.90) → −1, C = (0, 1.00) → 0. The wide
/// channel spans [-1, 1], the narrow one [0.90, 1.00].
fn hierarchy() -> Hierarchy {
    let demos = [([-1.0, 0.93], 1.0), ([1.0, 0.90], -1.0), ([0.0, 1.0], 0.0)]
        .iter()
        .map(|&(o, a)| {
            Demonstration::with_final_reward(vec![o.to_vec(); 2], vec![vec![a]; 2]).unwrap()
        })
        .collect();
    let set = TrainingSet::new(
        vec!["wide".into(), "narrow".into()],
        vec!["act".into()],
        demos,
    )
    .unwrap();
    let mut config = HierarchyConfig::default();
    config.bottom.rows = 7;
    config.bottom.cols = 7;
    config.bottom.steps = 20_000;
    Hierarchy::train(&config, &set).unwrap()
}

/// The command chosen by the input match alone for `observation`.
fn command(h: &Hierarchy, clamp: bool, observation: [f64; 2]) -> f64 {
    let cfg = RecallConfig {
        clamp_observation: clamp,
        ..RecallConfig::new(SelectionWeights::new(1.0, 0.0, 0.0).unwrap())
    };
    let mut recall = Recall::new(h, cfg).unwrap();
    recall.step(&observation).unwrap().command[0].round()
}

#[test]
fn a_reading_beyond_a_narrow_channel_is_decided_by_the_other_channel_when_clamped() {
    let h = hierarchy();
    // Inside the range both agree, and A's own reading picks A.
    for clamp in [false, true] {
        assert_eq!(command(&h, clamp, [-1.0, 0.93]), 1.0);
        assert_eq!(command(&h, clamp, [1.0, 0.9]), -1.0);
        assert_eq!(command(&h, clamp, [0.0, 1.0]), 0.0);
    }
    // The wide channel reads A's value, the narrow one 0: nine of its ranges below B's 0.90,
    // 9.3 below A's. Unclamped that 0.3-range difference outweighs the wide channel's whole
    // range (B is 1 range away there), and B wins.
    assert_eq!(command(&h, false, [-1.0, 0.0]), -1.0);
    // Clamped, 0 counts as 0.90: A is 0.3 of a range away in the narrow channel and B a whole
    // range in the wide one, so A wins, as its wide value says.
    assert_eq!(command(&h, true, [-1.0, 0.0]), 1.0);
}
