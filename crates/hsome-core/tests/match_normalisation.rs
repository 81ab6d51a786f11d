//! The two readings of the window match (docs/algorithm.md, "Historical match"). Along a
//! demonstration followed exactly, the window-normalised HM of the winner is 1 at once, and
//! the capacity-normalised HM starts at 0 and accumulates as the windows fill (the paper's
//! Fig. 7a). The price of the second: at a window start nothing supports any node, so the
//! input match alone decides there, and hidden states can be lost.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{Hierarchy, MatchNormalisation, Recall, RecallConfig, SelectionWeights};

fn with(normalisation: MatchNormalisation) -> RecallConfig {
    RecallConfig {
        match_normalisation: normalisation,
        ..RecallConfig::new(SelectionWeights::new(0.1, 0.9, 0.0).unwrap())
    }
}

#[test]
fn capacity_normalised_hm_grows_along_a_followed_demonstration() {
    let n = paper::TAPPING_SAMPLES;
    let set = paper::tapping_set();
    let demo = &set.demonstrations()[0];
    let mut config = paper::tapping_config();
    config.bottom.steps = 30_000;
    let h = Hierarchy::train(&config, &set).unwrap();
    let d = h.stm_capacity();
    let encoded: Vec<usize> = demo
        .samples
        .iter()
        .map(|s| {
            h.bottom_winner(&s.observation, &s.action, s.reward)
                .unwrap()
        })
        .collect();
    let replay = |normalisation| {
        let mut recall = Recall::new(&h, with(normalisation)).unwrap();
        let mut o = demo.samples[0].observation.clone();
        let mut steps = Vec::new();
        for _ in 0..n {
            let v = recall.step(&o).unwrap();
            steps.push((v.winner, v.historical_match));
            o = paper::observe(v.command);
        }
        steps
    };

    let window = replay(MatchNormalisation::Window);
    let capacity = replay(MatchNormalisation::Capacity);
    for steps in [&window, &capacity] {
        assert_eq!(steps.iter().map(|s| s.0).collect::<Vec<_>>(), encoded);
    }
    assert!(window.iter().all(|s| s.1 == 1.0));
    let hm: Vec<f64> = capacity.iter().map(|s| s.1).collect();
    assert_eq!(
        hm[0], 0.0,
        "nothing supports any node before the first step"
    );
    assert!(hm.iter().all(|&v| v < 1.0), "{hm:?}");
    for window in hm.chunks_exact(d) {
        assert!(window.windows(2).all(|w| w[1] > w[0]), "{window:?}");
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(mean(&hm[n / 2..]) > mean(&hm[..n / 2]), "{hm:?}");
}

#[test]
fn capacity_normalised_hm_can_lose_a_hidden_state_at_a_window_start() {
    // Approach, retract, approach again, then rest: every state on the way is seen twice.
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, -1];
    let actions = actions_through(&obs);
    let h = train(4, 8, vec![demo(obs[0], &actions)]);
    let n = actions.len();
    let window = reproduce(&h, with(MatchNormalisation::Window), obs[0], n);
    let capacity = reproduce(&h, with(MatchNormalisation::Capacity), obs[0], n);
    assert_eq!(window, actions);
    assert_ne!(capacity, actions);
}
