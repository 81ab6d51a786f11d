//! Hidden-state problems in the integer domain (closed loop `o' = o + a`): the same
//! observation needs different actions depending on the history. With a high psi the
//! hierarchy reproduces them exactly; with psi = 0 (ablation) it cannot.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;

fn check(observations: &[i64], d: usize) {
    let actions = actions_through(observations);
    let h = train(d, 8, vec![demo(observations[0], &actions)]);
    let n = actions.len();

    let with_memory = reproduce(&h, weights(0.1, 0.9, 0.0), observations[0], n);
    assert_eq!(
        with_memory, actions,
        "psi = 0.9 must reproduce {observations:?} (D = {d})"
    );
    assert_eq!(walk(observations[0], &with_memory), observations);

    let ablated = reproduce(&h, weights(1.0, 0.0, 0.0), observations[0], n);
    assert_ne!(
        ablated, actions,
        "without the historical match {observations:?} must not be reproducible (D = {d})"
    );
}

#[test]
fn up_and_down_again() {
    for d in [2, 3, 4] {
        check(&[0, 1, 2, 1, 0], d);
    }
}

#[test]
fn long_chain_with_several_aliased_states() {
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 4, 3, 2, 1, 0, 1, 0];
    for d in [2, 4] {
        check(&obs, d);
    }
}

#[test]
fn double_tap() {
    // Approach, retract, approach again, then rest: every state on the way is seen twice.
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, -1];
    for d in [2, 3, 4] {
        check(&obs, d);
    }
}

#[test]
fn null_velocities_with_varying_durations() {
    // Observation 1 is held for 3 steps, later 2 for 1 step, 3 for 5 steps: the action 0
    // has to stop after a number of repetitions only the memory knows.
    let obs = [0, 1, 1, 1, 2, 3, 3, 3, 3, 3, 2, 2, 1, 0];
    for d in [2, 3, 4] {
        check(&obs, d);
    }
}

#[test]
fn repeated_observation_longer_than_the_stm() {
    // Held for 7 steps with D = 2 and D = 4: the count spans several windows and levels.
    let obs = [0, 1, 1, 1, 1, 1, 1, 1, 2, 1, 0];
    for d in [2, 4] {
        check(&obs, d);
    }
}
