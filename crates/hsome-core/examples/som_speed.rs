//! Times MiniSom-equivalent `train_random` work: `som_speed [steps] [f32|f64]`.
//! 12x12 map, dimension 30, Gaussian sigma 3, learning rate 0.5, asymptotic decay.

use std::time::Instant;

use hsome_core::{Schedule, Som, SomFloat};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn run<F: SomFloat>(steps: usize) -> Result<f64, hsome_core::HsomeError> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let data: Vec<F> = (0..1000 * 30)
        .map(|_| F::from_f64(rng.random::<f64>()))
        .collect();
    let mut som: Som<F> = Som::new(12, 12, 30, 1)?;
    let start = Instant::now();
    som.train_random(&data, steps, &Schedule::minisom_gaussian(0.5, 3.0), 2)?;
    let elapsed = start.elapsed().as_secs_f64();
    // Keep the result observable so the work cannot be optimised away.
    let checksum: f64 = som.to_node_major().iter().map(|w| w.to_f64()).sum();
    eprintln!("checksum {checksum:.6}");
    Ok(elapsed)
}

fn main() -> Result<(), hsome_core::HsomeError> {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let f32 = args.get(2).is_some_and(|s| s == "f32");
    let secs = if f32 {
        run::<f32>(steps)?
    } else {
        run::<f64>(steps)?
    };
    println!(
        "{steps} steps in {secs:.3} s: {:.0} steps/s, {:.3} us/step ({})",
        steps as f64 / secs,
        secs * 1e6 / steps as f64,
        if f32 { "f32" } else { "f64" }
    );
    Ok(())
}
