//! Times reproduction steps of the paper's tapping hierarchy, as `benches/recall.rs` runs
//! them, as a whole process (for profilers and paired timings): `recall_speed [steps]`.
#![allow(clippy::unwrap_used)]

use std::time::Instant;

use hsome_core::{Hierarchy, Recall, RecallConfig, SelectionWeights};

#[path = "../tests/common/paper.rs"]
mod paper;

fn main() -> Result<(), hsome_core::HsomeError> {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let set = paper::tapping_set();
    let h = Hierarchy::train(&paper::tapping_config(), &set)?;
    let obs: Vec<Vec<f64>> = set
        .demonstrations()
        .iter()
        .flat_map(|d| d.samples.iter().map(|s| s.observation.clone()))
        .collect();
    let cfg = RecallConfig {
        period: Some(102),
        ..RecallConfig::new(SelectionWeights::new(0.1, 0.9, 0.0)?)
    };
    let mut recall = Recall::new(&h, cfg)?;
    let start = Instant::now();
    // Keep every decision observable so none of the work can be optimised away.
    let mut checksum = 0u64;
    for t in 0..steps {
        let v = recall.step(&obs[t % obs.len()])?;
        checksum = checksum.wrapping_mul(31).wrapping_add(v.winner as u64)
            ^ v.activation_potential.to_bits();
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{steps} steps in {secs:.3} s: {:.3} us/step, checksum {checksum:016x}",
        secs * 1e6 / steps as f64
    );
    Ok(())
}
