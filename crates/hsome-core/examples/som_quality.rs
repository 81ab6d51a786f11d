//! The quantisation error of the anchor work's maps: `som_quality [seeds] [steps]`.
//!
//! For each seed `0..seeds` (default 5): the work of `hsome bench som` with that `--seed`
//! (1000 uniform samples of dimension 30 drawn by ChaCha8 from the seed, a 12x12 map
//! initialised from it, `steps` MiniSom `train_random` steps, default 100,000, Gaussian
//! sigma 3, learning rate 0.5, asymptotic decay), in f64 and in f32; then the map's
//! quantisation error, MiniSom's `quantization_error`: the mean Euclidean distance of the
//! samples to their best-matching units, computed in f64. Prints one line per seed and
//! precision and the means.

use hsome_core::{Schedule, Som, SomFloat};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn quantisation_error<F: SomFloat>(seed: u64, steps: usize) -> Result<f64, hsome_core::HsomeError> {
    let dim = 30;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let data: Vec<F> = (0..1000 * dim)
        .map(|_| F::from_f64(rng.random::<f64>()))
        .collect();
    let mut som: Som<F> = Som::new(12, 12, dim, seed)?;
    som.train_random(&data, steps, &Schedule::minisom_gaussian(0.5, 3.0), seed)?;
    let mut total = 0.0;
    for x in data.chunks_exact(dim) {
        let w = som.node_weights(som.winner(x));
        let d2: f64 = x
            .iter()
            .zip(&w)
            .map(|(a, b)| (a.to_f64() - b.to_f64()).powi(2))
            .sum();
        total += d2.sqrt();
    }
    Ok(total / (data.len() / dim) as f64)
}

fn main() -> Result<(), hsome_core::HsomeError> {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let steps = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let (mut sum64, mut sum32) = (0.0, 0.0);
    for seed in 0..seeds {
        let q64 = quantisation_error::<f64>(seed, steps)?;
        let q32 = quantisation_error::<f32>(seed, steps)?;
        println!("seed {seed}: f64 {q64:.9}, f32 {q32:.9}");
        sum64 += q64;
        sum32 += q32;
    }
    let n = seeds.max(1) as f64;
    println!(
        "mean of {seeds} seeds, {steps} steps: f64 {:.9}, f32 {:.9}",
        sum64 / n,
        sum32 / n
    );
    Ok(())
}
