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
    // The map's own quantisation error: its training distance over the scaled samples.
    let quantisation_error = |h: &Hierarchy| {
        h.bottom_diagnostics(set.demonstrations())
            .unwrap()
            .quantisation_error
    };
    let (q64, q32) = (quantisation_error(&h64), quantisation_error(&h32));
    assert!(q32 < 1.5 * q64 && q64 < 1.5 * q32, "f64 {q64}, f32 {q32}");
}
