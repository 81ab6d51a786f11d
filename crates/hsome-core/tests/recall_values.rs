//! What a reproduction step reports agrees with the full vectors it can be asked for: the
//! winner is the first largest AP of all candidates, and its IM and AP are those of the
//! vectors. (A step computes the IM and AP only of the candidates that may win.)
#![allow(clippy::unwrap_used)]

mod common;

use common::paper;
use hsome_core::{Hierarchy, Recall, RecallConfig, SelectionWeights};

#[test]
fn a_step_reports_the_first_largest_activation_potential_of_all_candidates() {
    let set = paper::tapping_set();
    let mut config = paper::tapping_config();
    config.bottom.steps = 20_000;
    let h = Hierarchy::train(&config, &set).unwrap();
    let obs: Vec<Vec<f64>> = set.demonstrations()[0]
        .samples
        .iter()
        .map(|s| s.observation.clone())
        .collect();
    for w in [
        (0.1, 0.9, 0.0),
        (1.0, 0.0, 0.0),
        (0.4, 0.3, 0.3),
        (0.0, 0.5, 0.5),
    ] {
        let weights = SelectionWeights::new(w.0, w.1, w.2).unwrap();
        let cfg = RecallConfig {
            period: Some(40),
            ..RecallConfig::new(weights)
        };
        let mut recall = Recall::new(&h, cfg).unwrap();
        for t in 0..250 {
            // The demonstration, then observations between its samples.
            let o: Vec<f64> = if t < 102 {
                obs[t].clone()
            } else {
                let (a, b) = (&obs[t % 101], &obs[t % 101 + 1]);
                a.iter().zip(b).map(|(x, y)| 0.3 * x + 0.7 * y).collect()
            };
            let (winner, im, ap) = {
                let v = recall.step(&o).unwrap();
                (v.winner, v.input_match, v.activation_potential)
            };
            let all_ap = recall.activation_potential();
            let all_im = recall.input_match();
            // The candidates in the order the step scores them.
            let candidates = h.occupied();
            let best = candidates
                .iter()
                .map(|&j| all_ap[j])
                .fold(f64::NEG_INFINITY, f64::max);
            let first = *candidates.iter().find(|&&j| all_ap[j] == best).unwrap();
            assert_eq!(winner, first, "{w:?} step {t}");
            assert_eq!(ap.to_bits(), all_ap[winner].to_bits(), "{w:?} step {t}");
            assert_eq!(im.to_bits(), all_im[winner].to_bits(), "{w:?} step {t}");
        }
    }
}
