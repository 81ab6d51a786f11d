//! Expected discounted future reward: phi > 0 takes the shorter way to the reward.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;

/// Touch 3, retract to 1, touch 3 again, then go on to the goal at 5 (reward on arrival).
/// At the first touch the demonstration retracts; the same observation later continues to
/// the goal, which a reward-seeking agent can take at once: a single tap.
const DOUBLE_TAP: [i64; 10] = [0, 1, 2, 3, 2, 1, 2, 3, 4, 5];

#[test]
fn reward_seeking_takes_the_shortcut_memory_does_not() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);

    let faithful = reproduce(&h, weights(0.1, 0.9, 0.0), 0, actions.len());
    assert_eq!(
        walk(0, &faithful),
        DOUBLE_TAP,
        "phi = 0 follows the demonstration"
    );

    // As in the paper's single tap, the input match keeps the agent on observed states and
    // the reward decides where the memory would have retracted.
    let greedy = reproduce(&h, weights(0.6, 0.1, 0.3), 0, 6);
    assert_eq!(
        walk(0, &greedy),
        [0, 1, 2, 3, 4, 5],
        "phi = 0.3 taps once and leaves"
    );
}

#[test]
fn shared_prefix_short_and_long_route() {
    // Both start 0 1 2; the long one walks on in steps of 1, the short one in steps of 2.
    let long = [0, 1, 2, 3, 4, 5, 6];
    let short = [0, 1, 2, 4, 6];
    let h = train(
        4,
        8,
        vec![
            demo(0, &actions_through(&long)),
            demo(0, &actions_through(&short)),
        ],
    );

    let greedy = reproduce(&h, weights(0.1, 0.8, 0.1), 0, short.len());
    assert_eq!(walk(0, &greedy), short, "phi > 0 takes the short route");

    // Without reward the two are indistinguishable at the branch, but whichever is taken
    // is followed faithfully: no mixing of the routes.
    let faithful = reproduce(&h, weights(0.1, 0.9, 0.0), 0, long.len());
    let visited = walk(0, &faithful);
    assert!(
        visited == long || visited[..short.len()] == short,
        "phi = 0 must follow one demonstration, got {visited:?}"
    );
}

#[test]
fn discounted_reward_grows_towards_the_goal() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);
    let gamma = h.config().discount;
    let obs = walk(0, &actions);
    // V of the node that reproduces step t is the best return over its occurrences.
    let value_at = |t: usize| {
        let j = h
            .bottom_winner(
                &[obs[t] as f64],
                &[actions[t] as f64],
                if t == 9 { 1.0 } else { 0.0 },
            )
            .unwrap();
        (j, h.expected_return(j), h.discounted_reward(j))
    };
    let (_, v_goal, dr_goal) = value_at(9);
    assert!((v_goal - 1.0).abs() < 1e-12);
    assert!((dr_goal - 1.0).abs() < 1e-12, "the goal has the highest DR");
    let (_, v_first_touch, _) = value_at(3); // (3, -1): 6 steps to go
    let (_, v_second_touch, _) = value_at(7); // (3, +1): 2 steps to go
    assert!((v_first_touch - gamma.powi(6)).abs() < 1e-12);
    assert!((v_second_touch - gamma.powi(2)).abs() < 1e-12);
    let (_, v_start, dr_start) = value_at(0);
    assert!((v_start - gamma.powi(9)).abs() < 1e-12);
    assert_eq!(dr_start, 0.0, "the start has the lowest DR");
}
