//! The bottom map trained in single precision (`bottom.precision = "f32"`, off by default):
//! a different map from the same seeds, the same one every time, and as close to the data.
#![allow(clippy::unwrap_used)]

mod common;

use common::paper;
use hsome_core::{Hierarchy, Precision};

/// The bottom nodes' observation and action values, in node order.
fn bottom(h: &Hierarchy) -> Vec<f64> {
    (0..h.level_shape(0).nodes())
        .flat_map(|j| {
            let mut v = h.node_observation(j).to_vec();
            v.extend_from_slice(h.node_action(j));
            v
        })
        .collect()
}

/// The mean distance of the demonstration's observations to their nearest node's.
fn quantisation_error(h: &Hierarchy) -> f64 {
    let set = paper::tapping_set();
    let samples = &set.demonstrations()[0].samples;
    let total: f64 = samples
        .iter()
        .map(|s| {
            (0..h.level_shape(0).nodes())
                .map(|j| {
                    let d: f64 = (h.node_observation(j).iter().zip(&s.observation))
                        .map(|(w, x)| (w - x) * (w - x))
                        .sum();
                    d.sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    total / samples.len() as f64
}

#[test]
fn a_single_precision_bottom_map_is_reproducible_and_as_close_to_the_data() {
    let set = paper::tapping_set();
    let wide = paper::tapping_config();
    let mut narrow = wide.clone();
    narrow.bottom.precision = Precision::F32;
    let h64 = Hierarchy::train(&wide, &set).unwrap();
    let h32 = Hierarchy::train(&narrow, &set).unwrap();
    assert_eq!(
        bottom(&h32),
        bottom(&Hierarchy::train(&narrow, &set).unwrap())
    );
    assert_ne!(bottom(&h32), bottom(&h64));
    let (q64, q32) = (quantisation_error(&h64), quantisation_error(&h32));
    assert!(q32 < 1.5 * q64 && q64 < 1.5 * q32, "f64 {q64}, f32 {q32}");
}
