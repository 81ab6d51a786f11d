//! Property tests: the STM is exactly Eq. 3, and non-conflicting demonstration sets are
//! reproduced after training.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::Stm;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// The activation map equals Eq. 3 computed naively over all nodes, and decodes to the
    /// last D winners in order.
    #[test]
    fn stm_holds_exactly_the_last_d_winners(
        d in 1usize..=16,
        nodes in 1usize..12,
        raw in proptest::collection::vec(0usize..1000, 0..60),
    ) {
        let winners: Vec<usize> = raw.iter().map(|w| w % nodes).collect();
        let mut stm = Stm::new(nodes, d).unwrap();
        let mut naive = vec![0u32; nodes];
        for (t, &w) in winners.iter().enumerate() {
            stm.activate(w).unwrap();
            for a in naive.iter_mut() {
                *a /= 2;
            }
            naive[w] += 1 << (d - 1);
            let got: Vec<u32> = stm.activations().iter().map(|&a| a as u32).collect();
            prop_assert_eq!(&got, &naive);
            let from = (t + 1).saturating_sub(d);
            prop_assert_eq!(stm.decode(), winners[from..=t].to_vec());
            for k in 0..d {
                prop_assert_eq!(stm.winner_ago(k), (k <= t).then(|| winners[t - k]));
            }
        }
        stm.reset();
        prop_assert!(stm.activations().iter().all(|&a| a == 0));
        prop_assert_eq!(stm.decode(), Vec::<usize>::new());
    }
}

/// Up to three demonstrations with distinct starting observations (so no two share a
/// prefix, the meaning of non-conflicting here), each a random walk of steps -1, 0, +1.
fn demo_sets() -> impl Strategy<Value = (usize, Vec<(i64, Vec<i64>)>)> {
    (
        prop_oneof![Just(2usize), Just(3), Just(4)],
        proptest::collection::vec(proptest::collection::vec(-1i64..=1, 2..10), 1..=3),
    )
        .prop_map(|(d, walks)| {
            let demos = walks
                .into_iter()
                .enumerate()
                .map(|(i, actions)| (4 * i as i64, actions))
                .collect();
            (d, demos)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn non_conflicting_demonstrations_are_reproduced((d, demos) in demo_sets()) {
        let h = train(d, 10, demos.iter().map(|(s, a)| demo(*s, a)).collect());
        // The property is about the memory, given a bottom layer that tells every distinct
        // sample apart (the SOM's job, tested elsewhere).
        let mut samples = Vec::new();
        for (start, actions) in &demos {
            let obs = walk(*start, actions);
            for (t, (o, a)) in obs.iter().zip(actions).enumerate() {
                let r = if t + 1 == actions.len() { 1.0 } else { 0.0 };
                samples.push(((*o, *a, r as i64), h.bottom_winner(&[*o as f64], &[*a as f64], r).unwrap()));
            }
        }
        for (x, jx) in &samples {
            for (y, jy) in &samples {
                prop_assume!(x == y || jx != jy);
            }
        }
        for (start, actions) in &demos {
            let got = reproduce(&h, weights(0.01, 0.99, 0.0), *start, actions.len());
            prop_assert_eq!(&got, actions, "D = {}, start {}", d, start);
        }
    }
}
