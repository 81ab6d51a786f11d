//! Trains the paper's tapping hierarchy (its bottom map: 12x12, 100,000 Moore steps, the
//! weighted distance over 13 dimensions) `runs` times, as a whole process (for profilers
//! and paired timings): `train_speed [runs] [f32]` (`f32`: the bottom map trained in single
//! precision, `bottom.precision = "f32"`).
#![allow(clippy::unwrap_used)]

use std::time::Instant;

use hsome_core::Hierarchy;

#[path = "../tests/common/paper.rs"]
mod paper;

fn main() -> Result<(), hsome_core::HsomeError> {
    let runs: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let set = paper::tapping_set();
    let mut config = paper::tapping_config();
    if std::env::args().nth(2).as_deref() == Some("f32") {
        config.bottom.precision = hsome_core::Precision::F32;
    }
    let start = Instant::now();
    let mut checksum = 0u64;
    for seed in 0..runs {
        config.bottom.seed = seed;
        let h = Hierarchy::train(&config, &set)?;
        for j in 0..h.level_shape(0).nodes() {
            for v in h.node_observation(j).iter().chain(h.node_action(j)) {
                checksum = checksum.rotate_left(5) ^ v.to_bits();
            }
        }
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{runs} hierarchies in {secs:.3} s: {:.1} ms each, checksum {checksum:016x}",
        secs * 1e3 / runs as f64
    );
    Ok(())
}
