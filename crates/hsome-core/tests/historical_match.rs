//! The historical match, property by property (docs/algorithm.md §6, "Historical match"):
//! each test is one statement of the paper about how the HM behaves, checked on the
//! span-weighted, prospective reading (the default) and, where they differ, against the
//! two other readings.
//!
//! Most tests drive the winners through the input match alone (λ = 1, ψ = 0) so that the
//! history is exactly the one the test writes; the HM of every node is still computed at
//! every step and is what is checked.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{
    Demonstration, Hierarchy, HistoricalMatch, Recall, RecallConfig, SelectionWeights, TrainingSet,
};

/// `D = 4` and a 64-step demonstration: the height is `L = 4` (`D^(L-1) = 64`), so the
/// span-weighted sum of a chain that agrees everywhere is `D * (1 + 4 + 16) = 84`.
const D: usize = 4;
const STEPS: usize = 64;
const FULL: f64 = 84.0;

/// One demonstration that visits `STEPS` distinct observations, laid out on an 8x8 grid so
/// the bottom map gives each its own node: a node names a step, and observation `x` is
/// step `x`'s.
fn walk_hierarchy() -> (Hierarchy, Vec<usize>) {
    let demo = Demonstration::with_final_reward(
        (0..STEPS as i64).map(grid).collect(),
        (0..STEPS).map(|_| vec![0.0]).collect(),
    )
    .unwrap();
    let set = TrainingSet::new(vec!["x".into(), "y".into()], vec!["a".into()], vec![demo]).unwrap();
    let mut c = common::config(D, 12);
    c.bottom.steps = 50_000;
    let h = Hierarchy::train(&c, &set).unwrap();
    let nodes = encoded(&h, &set.demonstrations()[0]);
    let mut distinct = nodes.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), STEPS, "the fixture needs one node per step");
    assert_eq!(h.height(), 4);
    (h, nodes)
}

/// The observation of step `t` of the walk.
fn grid(t: i64) -> Vec<f64> {
    vec![(t % 8) as f64, (t / 8) as f64]
}

fn encoded(h: &Hierarchy, demo: &Demonstration) -> Vec<usize> {
    demo.samples
        .iter()
        .map(|s| {
            h.bottom_winner(&s.observation, &s.action, s.reward)
                .unwrap()
        })
        .collect()
}

fn config(reading: HistoricalMatch, lambda: f64, psi: f64, phi: f64) -> RecallConfig {
    RecallConfig {
        historical_match: reading,
        ..RecallConfig::new(SelectionWeights::new(lambda, psi, phi).unwrap())
    }
}

/// Drives the winners through the walk's steps `xs` (input match alone) and returns, for
/// every step, the HM of every bottom node as the step saw it (before its winner was
/// activated).
fn driven(h: &Hierarchy, reading: HistoricalMatch, xs: &[i64]) -> Vec<Vec<f64>> {
    let mut recall = Recall::new(h, config(reading, 1.0, 0.0, 0.0)).unwrap();
    xs.iter()
        .map(|&x| {
            recall.step(&grid(x)).unwrap();
            recall.historical_match().to_vec()
        })
        .collect()
}

/// The span-weighted HM along a followed path after `t` steps: `(t + 21) / 84`.
fn followed(t: usize) -> f64 {
    (t as f64 + 21.0) / FULL
}

#[test]
fn along_a_followed_demonstration_the_hm_grows_with_every_step_and_reaches_1_at_its_end() {
    // Paper V-A1, Fig. 7(a): "the progressive increase of the historical match".
    let (h, nodes) = walk_hierarchy();
    let xs: Vec<i64> = (0..STEPS as i64).collect();
    let hm = driven(&h, HistoricalMatch::Span, &xs);
    for (t, step) in hm.iter().enumerate() {
        let winner = step[nodes[t]];
        assert!(
            (winner - followed(t)).abs() < 1e-12,
            "step {t}: HM {winner}, expected {}",
            followed(t)
        );
        // The followed node is the best-supported candidate.
        assert!(step.iter().all(|&v| v <= winner), "step {t}");
    }
    // Across window boundaries too (t = 4, 16, 32, 48 start new windows): no sawtooth.
    assert!(
        hm.windows(2)
            .enumerate()
            .all(|(t, w)| w[1][nodes[t + 1]] > w[0][nodes[t]])
    );
    assert_eq!(hm[0][nodes[0]], 1.0 / D as f64);
    assert!((hm[STEPS - 1][nodes[STEPS - 1]] - 1.0).abs() < 1e-12);

    // With the double tap's weights the followed node wins every step.
    let mut recall = Recall::new(&h, config(HistoricalMatch::Span, 0.1, 0.9, 0.0)).unwrap();
    for (t, &x) in xs.iter().enumerate() {
        assert_eq!(recall.step(&grid(x)).unwrap().winner, nodes[t], "step {t}");
    }
}

#[test]
fn the_other_readings_do_not_grow_like_the_paper() {
    let (h, nodes) = walk_hierarchy();
    let xs: Vec<i64> = (0..STEPS as i64).collect();
    let winners = |reading| -> Vec<f64> {
        driven(&h, reading, &xs)
            .iter()
            .enumerate()
            .map(|(t, step)| step[nodes[t]])
            .collect()
    };
    // `window`: 1 from the first step on, so there is nothing to grow.
    assert!(winners(HistoricalMatch::Window).iter().all(|&v| v == 1.0));
    // `capacity`: 0 at the first step and a sawtooth that falls at every window start.
    let capacity = winners(HistoricalMatch::Capacity);
    assert_eq!(capacity[0], 0.0);
    assert!(
        capacity[4] < capacity[3] && capacity[16] < capacity[15],
        "{capacity:?}"
    );
}

#[test]
fn at_a_reset_every_stored_start_has_the_same_hm_and_the_input_picks_one() {
    // Paper III-F: "in the first step all trajectories may have an equal historical match
    // value, however, the small contribution of the input match helps the selection".
    let starts = [0i64, 100, 200];
    let demos: Vec<_> = starts
        .iter()
        .map(|&s| {
            let obs: Vec<i64> = (0..10).map(|t| s + t).collect();
            demo(s, &actions_through(&obs))
        })
        .collect();
    let h = train(D, 12, demos.clone());
    let first: Vec<usize> = demos.iter().map(|d| encoded(&h, d)[0]).collect();
    let mut recall = Recall::new(&h, config(HistoricalMatch::Span, 0.01, 0.99, 0.0)).unwrap();
    let v = recall.step(&[100.0]).unwrap();
    assert_eq!(
        v.winner, first[1],
        "the input match picks the start it observes"
    );
    let hm = recall.historical_match();
    for &j in &first {
        assert_eq!(hm[j], 1.0 / D as f64, "a stored start scores 1/D");
    }
    for &j in h.occupied().iter().filter(|j| !first.contains(j)) {
        assert!(
            hm[j] < 1.0 / D as f64,
            "node {j} is no start but scores {}",
            hm[j]
        );
    }
}

#[test]
fn one_wrong_winner_costs_only_its_own_window_and_does_not_propagate_above() {
    // Paper V-A1: "the successful selection of higher nodes does not allow the miss-matches
    // on one layer to propagate above". Step 41 is replaced by an unrelated node (step 10's).
    let (h, nodes) = walk_hierarchy();
    let mut xs: Vec<i64> = (0..STEPS as i64).collect();
    xs[41] = 10;
    let hm = driven(&h, HistoricalMatch::Span, &xs);
    let winner = |t: usize| hm[t][nodes[t]];
    for t in 0..=41 {
        assert!((winner(t) - followed(t)).abs() < 1e-12, "step {t}");
    }
    // Steps 42 and 43 lose exactly the one level-1 agreement of step 41, ...
    for t in [42, 43] {
        assert!(
            (winner(t) - (followed(t) - 1.0 / FULL)).abs() < 1e-12,
            "step {t}: {}",
            winner(t)
        );
    }
    // ... and once the window completes, its best match is the demonstrated node (three of
    // four elements agree), so every level above is as if nothing had happened.
    for t in 44..STEPS {
        assert!((winner(t) - followed(t)).abs() < 1e-12, "step {t}");
    }
}

#[test]
fn a_history_that_matches_no_stored_context_drops_the_hm_of_every_node() {
    // Paper IV-A2: with mismatches "the absolute value of the historical match will drop
    // drastically". The first 40 steps are visited in a scrambled order.
    let (h, nodes) = walk_hierarchy();
    let mut xs: Vec<i64> = (0..40).map(|t| (t * 17 + 5) % 40).collect();
    xs.extend(40..STEPS as i64);
    let mut seen = xs[..40].to_vec();
    seen.sort_unstable();
    assert_eq!(
        seen,
        (0..40).collect::<Vec<_>>(),
        "a permutation of the first 40 steps"
    );
    let hm = driven(&h, HistoricalMatch::Span, &xs);
    // What is left is the clock's prior: a node that sits where the windows are now scores
    // 1/D from its chain alone (the prospective count), the same as at a reset.
    for (t, share) in [(20, 0.55), (30, 0.45), (39, 0.4)] {
        let best = hm[t].iter().cloned().fold(0.0, f64::max);
        assert!(
            best < share * followed(t) && best <= 1.0 / D as f64 + 1e-12,
            "step {t}: the best node has HM {best}, the followed path {}",
            followed(t)
        );
    }
    // Once the demonstration is followed again, the evidence builds up anew, from below.
    let later: Vec<f64> = (40..STEPS).map(|t| hm[t][nodes[t]]).collect();
    assert!(later.windows(2).all(|w| w[1] >= w[0]), "{later:?}");
    assert!(later[later.len() - 1] < followed(STEPS - 1));
}

#[test]
fn after_a_jump_into_another_context_the_hm_is_a_fraction_of_the_followed_path() {
    // Paper V-A2: a single tap jumps, at the first contact, into the demonstration's final
    // retract; its HM is then "almost half" of the followed double tap's. Here the
    // abstract double tap (approach 0-3, retract, approach again, retract to -1) is walked
    // to the first touch and then jumps to the final retract, whose steps (8-11) share
    // the bottom node of step 4 and sit at the same positions of their windows.
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, -1];
    let actions = actions_through(&obs);
    let h = train(D, 8, vec![demo(obs[0], &actions)]);
    let nodes = encoded(&h, &demo(obs[0], &actions));
    assert_eq!(nodes[4], nodes[8], "both retracts begin at the same node");
    let hm_of = |path: &[usize]| -> Vec<f64> {
        // Drive exactly these winners: the candidates tie on the input (equal
        // observations), so a reward-free recall is stepped and the winner checked.
        let mut out = Vec::new();
        let mut recall = Recall::new(&h, config(HistoricalMatch::Span, 1.0, 0.0, 0.0)).unwrap();
        for &t in path {
            let _ = recall.step(&[obs[t] as f64]).unwrap();
            out.push(recall.historical_match()[nodes[t]]);
        }
        out
    };
    let followed_path: Vec<usize> = (0..12).collect();
    let single_tap: Vec<usize> = vec![0, 1, 2, 3, 8, 9, 10, 11];
    let a = hm_of(&followed_path);
    let b = hm_of(&single_tap);
    // Up to the jump both are the demonstration.
    assert_eq!(a[..5], b[..5]);
    // After it the single tap's own chain still supports it, with less evidence.
    for k in 5..single_tap.len() {
        let ratio = b[k] / a[k];
        assert!(
            (0.2..0.75).contains(&ratio),
            "step {k}: {} vs {} ({ratio})",
            b[k],
            a[k]
        );
    }
}

#[test]
fn capacity_normalised_hm_can_lose_a_hidden_state_at_a_window_start() {
    // The reading that counts over the capacity scores every node 0 when all windows
    // start, so the input alone decides there and a hidden state is lost; the default
    // reading keeps it.
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, -1];
    let actions = actions_through(&obs);
    let h = train(4, 8, vec![demo(obs[0], &actions)]);
    let n = actions.len();
    for reading in [HistoricalMatch::Span, HistoricalMatch::Window] {
        assert_eq!(
            reproduce(&h, config(reading, 0.1, 0.9, 0.0), obs[0], n),
            actions
        );
    }
    let capacity = reproduce(
        &h,
        config(HistoricalMatch::Capacity, 0.1, 0.9, 0.0),
        obs[0],
        n,
    );
    assert_ne!(capacity, actions);
}
