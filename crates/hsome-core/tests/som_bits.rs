//! A fixed seed gives the same map to the last bit: hashes of trained weights, pinned when
//! the SOM's inner loops were rewritten for speed (the hashes were computed by the code
//! before that rewrite). A change here means the arithmetic changed: explain it in a dated
//! file of docs/notebook/ and show the quantisation error is no worse before updating a hash.
//!
//! The Gaussian and bubble hashes were re-pinned once, when those updates and their
//! distance terms became fused multiply-adds (one rounding instead of two;
//! docs/notebook/2026-12-16-perf-round-6-fma-gaussian-bubble.md). The Moore hashes and the
//! tapping hierarchy's are the original ones: the box step of the paper's schedule, which
//! trains every hierarchy, still rounds twice.
#![allow(clippy::unwrap_used)]

mod common;

use common::paper;
use hsome_core::{Decay, Hierarchy, Neighbourhood, Schedule, Som, SomFloat};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// FNV-1a over the bits of every weight, node-major.
fn hash<F: SomFloat>(som: &Som<F>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in som.to_node_major() {
        for byte in w.to_f64().to_bits().to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

fn data<F: SomFloat>(samples: usize, dim: usize, seed: u64) -> Vec<F> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..samples * dim)
        .map(|_| F::from_f64(rng.random::<f64>()))
        .collect()
}

fn trained<F: SomFloat>(
    (rows, cols, dim): (usize, usize, usize),
    steps: usize,
    schedule: &Schedule,
    weights: Option<&[F]>,
) -> u64 {
    let x = data::<F>(200, dim, 5);
    let mut som = Som::<F>::new(rows, cols, dim, 1).unwrap();
    som.train_random_weighted(&x, steps, schedule, 2, weights)
        .unwrap();
    hash(&som)
}

fn bubble() -> Schedule {
    Schedule {
        learning_rate: 0.7,
        neighbourhood: Neighbourhood::Bubble { sigma: 2.5 },
        decay: Decay::Linear,
    }
}

fn exponential() -> Schedule {
    Schedule {
        learning_rate: 0.6,
        neighbourhood: Neighbourhood::Gaussian { sigma: 2.0 },
        decay: Decay::Exponential {
            time_constant: 2000.0,
        },
    }
}

/// (what, hash) of every case, in a fixed order.
fn cases() -> Vec<(&'static str, u64)> {
    let anchor = Schedule::minisom_gaussian(0.5, 3.0);
    let c13: Vec<f64> = (0..13).map(|k| 0.5 + 0.1 * k as f64).collect();
    let c13f: Vec<f32> = c13.iter().map(|&c| c as f32).collect();
    let tapping = Hierarchy::train(&paper::tapping_config(), &paper::tapping_set()).unwrap();
    let bottom: Vec<u64> = (0..tapping.level_sizes()[0])
        .flat_map(|n| {
            let o = tapping.node_observation(n).iter();
            o.chain(tapping.node_action(n)).map(|v| v.to_bits())
        })
        .collect();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bottom {
        h ^= b;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    vec![
        (
            "f64 12x12 dim 30 gaussian",
            trained::<f64>((12, 12, 30), 5000, &anchor, None),
        ),
        (
            "f32 12x12 dim 30 gaussian",
            trained::<f32>((12, 12, 30), 5000, &anchor, None),
        ),
        (
            "f64 5x7 dim 3 gaussian exponential",
            trained::<f64>((5, 7, 3), 3000, &exponential(), None),
        ),
        (
            "f64 12x12 dim 13 moore weighted",
            trained::<f64>((12, 12, 13), 5000, &Schedule::paper(), Some(&c13)),
        ),
        (
            "f32 12x12 dim 13 moore weighted",
            trained::<f32>((12, 12, 13), 5000, &Schedule::paper(), Some(&c13f)),
        ),
        (
            "f64 9x11 dim 13 gaussian weighted",
            trained::<f64>((9, 11, 13), 3000, &anchor, Some(&c13)),
        ),
        (
            "f64 6x6 dim 4 bubble",
            trained::<f64>((6, 6, 4), 3000, &bubble(), None),
        ),
        (
            "f64 33x17 dim 5 moore",
            trained::<f64>((33, 17, 5), 2000, &Schedule::paper(), None),
        ),
        ("tapping hierarchy bottom weights", h),
    ]
}

const PINNED: &[u64] = &[
    // Fused (sixth round); before: 0x779b_322e_7603_036d, 0x4442_961d_2b1d_1dbd,
    // 0xf824_669b_a554_d01a.
    0x8b32_eacd_0419_dfc9,
    0xb93b_096a_7c3a_5c5e,
    0xacfe_e6c9_6ba6_b039,
    0x882a_ca93_8f8f_eb99,
    0x2f67_1645_e513_d45b,
    // Fused (sixth round); before: 0x22a4_0b8c_417c_f432, 0xbe70_f35c_60fd_b427.
    0xa614_50c3_3cef_0130,
    0x0fba_b794_2bc0_2416,
    0xa738_d65d_f3d4_7395,
    0x3707_9ea9_995c_fb76,
];

#[test]
fn fixed_seeds_give_the_same_maps_to_the_last_bit() {
    let got = cases();
    for (what, h) in &got {
        println!("{what}: {h:#018x}");
    }
    let hashes: Vec<u64> = got.iter().map(|c| c.1).collect();
    assert_eq!(hashes, PINNED);
}
