//! Several demonstrations in one hierarchy, each recalled from its first observation alone.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::Recall;

/// Three demonstrations that share samples and windows with each other (`(2, +1)`,
/// `(3, -1)`, ...), so nodes are reused across them.
fn demos() -> Vec<(i64, Vec<i64>)> {
    vec![
        (0, actions_through(&[0, 1, 2, 3, 2, 1, 2, 3, 4])),
        (5, actions_through(&[5, 4, 3, 2, 3, 4, 4, 4, 3, 2])),
        (9, actions_through(&[9, 8, 8, 7, 6, 5, 6, 7, 8, 9, 10, 9])),
    ]
}

#[test]
fn each_demonstration_is_recalled_from_its_first_observation_only() {
    let h = train(4, 9, demos().iter().map(|(s, a)| demo(*s, a)).collect());
    for (start, actions) in demos() {
        let mut recall = Recall::new(&h, weights(0.01, 0.99, 0.0)).unwrap();
        // Only the first observation is real; afterwards the input is a constant that
        // matches none of the demonstrations' states, so the input cannot steer.
        let mut got = Vec::new();
        for t in 0..actions.len() {
            let o = if t == 0 { start as f64 } else { 100.0 };
            got.push(recall.step(&[o]).unwrap().command[0].round() as i64);
        }
        assert_eq!(got, actions, "demonstration starting at {start}");
    }
}

#[test]
fn each_demonstration_is_reproduced_in_closed_loop() {
    let h = train(2, 9, demos().iter().map(|(s, a)| demo(*s, a)).collect());
    for (start, actions) in demos() {
        let got = reproduce(&h, weights(0.01, 0.99, 0.0), start, actions.len());
        assert_eq!(got, actions, "demonstration starting at {start}, D = 2");
    }
}

#[test]
fn without_memory_the_demonstrations_interfere() {
    let h = train(4, 9, demos().iter().map(|(s, a)| demo(*s, a)).collect());
    let failures = demos()
        .into_iter()
        .filter(|(start, actions)| {
            reproduce(&h, weights(1.0, 0.0, 0.0), *start, actions.len()) != *actions
        })
        .count();
    assert!(
        failures > 0,
        "psi = 0 should not reproduce every demonstration"
    );
}
