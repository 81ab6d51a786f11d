//! Bottom SOM training, the same work as MiniSom's `train_random`: 12x12 map, dimension 30,
//! Gaussian neighbourhood sigma 3, learning rate 0.5 (asymptotic decay), 100,000 steps.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hsome_core::{Schedule, Som};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STEPS: usize = 100_000;
const DIM: usize = 30;

fn som_training(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let data: Vec<f64> = (0..1000 * DIM).map(|_| rng.random::<f64>()).collect();
    let schedule = Schedule::minisom_gaussian(0.5, 3.0);
    let mut group = c.benchmark_group("som");
    group.sample_size(10);
    group.throughput(Throughput::Elements(STEPS as u64));
    group.bench_function(
        "train_random f64 12x12 dim30 gaussian sigma3 lr0.5 100k steps",
        |b| {
            b.iter(|| {
                let mut som: Som<f64> = Som::new(12, 12, DIM, 1).unwrap();
                som.train_random(&data, STEPS, &schedule, 2).unwrap();
                som
            })
        },
    );
    let data32: Vec<f32> = data.iter().map(|&v| v as f32).collect();
    group.bench_function(
        "train_random f32 12x12 dim30 gaussian sigma3 lr0.5 100k steps",
        |b| {
            b.iter(|| {
                let mut som: Som<f32> = Som::new(12, 12, DIM, 1).unwrap();
                som.train_random(&data32, STEPS, &schedule, 2).unwrap();
                som
            })
        },
    );
    group.finish();
}

criterion_group!(benches, som_training);
criterion_main!(benches);
