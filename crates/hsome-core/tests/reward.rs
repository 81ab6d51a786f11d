//! Expected discounted future reward: phi > 0 takes the shorter way to the reward.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{Recall, RecallConfig, RewardScope};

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

fn scoped(lambda: f64, psi: f64, phi: f64, reward: RewardScope) -> RecallConfig {
    RecallConfig {
        reward,
        ..weights(lambda, psi, phi)
    }
}

const SUCCESSORS: RewardScope = RewardScope::Successors { radius: 0.0 };

#[test]
fn the_successors_of_a_node_are_what_follows_it_in_the_demonstrations() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);
    let nodes: Vec<usize> = walk(0, &actions)
        .iter()
        .zip(&actions)
        .enumerate()
        .map(|(t, (&o, &a))| {
            let r = if t == 9 { 1.0 } else { 0.0 };
            h.bottom_winner(&[o as f64], &[a as f64], r).unwrap()
        })
        .collect();
    // (2, +1) is followed by the first touch (3, -1) at step 3 and by the second (3, +1) at
    // step 7: the branch where a single tap can leave the demonstration.
    assert_eq!(nodes[2], nodes[6]);
    let mut branch = vec![nodes[3] as u32, nodes[7] as u32];
    branch.sort_unstable();
    assert_eq!(h.successors(nodes[2]), branch.as_slice());
    // Across window boundaries too (steps 3 -> 4 and 7 -> 8 end level-1 windows), and the
    // demonstration's last node has none.
    assert_eq!(h.successors(nodes[3]), &[nodes[4] as u32]);
    assert_eq!(h.successors(nodes[7]), &[nodes[8] as u32]);
    assert!(h.successors(nodes[9]).is_empty());
}

#[test]
fn a_reward_scoped_to_the_successors_spans_the_branch_and_takes_the_shortcut() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);
    // Where the global DR keeps the memory's double tap, the DR scaled over the branch's
    // candidates (1 for the second touch, 0 for the first) leaves after one tap.
    let global = reproduce(&h, weights(0.2, 0.6, 0.2), 0, actions.len());
    assert_eq!(
        walk(0, &global),
        DOUBLE_TAP,
        "the global DR keeps the double tap"
    );
    let scoped_walk = reproduce(&h, scoped(0.2, 0.6, 0.2, SUCCESSORS), 0, 6);
    assert_eq!(walk(0, &scoped_walk), [0, 1, 2, 3, 4, 5]);

    // At the branch the candidates' DR is the whole [0, 1] range; every other node has 0.
    let mut recall = Recall::new(&h, scoped(0.2, 0.6, 0.2, SUCCESSORS)).unwrap();
    let mut o = 0i64;
    for _ in 0..3 {
        o += recall.step(&[o as f64]).unwrap().command[0].round() as i64;
    }
    recall.step(&[o as f64]).unwrap();
    let dr = recall.discounted_reward();
    let nonzero: Vec<f64> = dr.iter().copied().filter(|&v| v > 0.0).collect();
    assert!(nonzero.contains(&1.0), "{dr:?}");
    assert!(nonzero.len() <= 2, "only the candidates count: {dr:?}");
}

#[test]
fn without_reward_the_scope_changes_no_decision() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);
    for (lambda, psi) in [(0.1, 0.9), (0.5, 0.5), (1.0, 0.0)] {
        let global = reproduce(&h, weights(lambda, psi, 0.0), 0, 14);
        let successors = reproduce(&h, scoped(lambda, psi, 0.0, SUCCESSORS), 0, 14);
        assert_eq!(global, successors, "λ {lambda}, ψ {psi}");
    }
}

#[test]
fn a_connection_radius_connects_the_nodes_near_the_last_winner() {
    let actions = actions_through(&DOUBLE_TAP);
    let h = train(4, 8, vec![demo(0, &actions)]);
    let count = |radius: f64| {
        let mut recall = Recall::new(
            &h,
            scoped(0.2, 0.6, 0.2, RewardScope::Successors { radius }),
        )
        .unwrap();
        recall.step(&[0.0]).unwrap();
        recall.step(&[1.0]).unwrap();
        recall
            .discounted_reward()
            .iter()
            .filter(|&&v| v > 0.0)
            .count()
    };
    // Observations 0..5 scale to steps of 0.2: a radius of 0.25 reaches the neighbours.
    assert!(
        count(0.25) > count(0.0),
        "{} vs {}",
        count(0.25),
        count(0.0)
    );
    let bad = Recall::new(
        &h,
        scoped(0.2, 0.6, 0.2, RewardScope::Successors { radius: -1.0 }),
    );
    assert!(bad.is_err());
}
