//! `hsome bench`: whole-process speed figures that can be compared with other tools
//! (e.g. MiniSom's `train_random`). Criterion benchmarks live beside each crate.

pub mod scale;

use anyhow::{Result, bail};
use hsome_core::{Decay, Neighbourhood, Schedule, Som, SomFloat};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// What `hsome bench som` trains.
#[derive(Debug, Clone)]
pub struct SomBench {
    pub rows: usize,
    pub cols: usize,
    pub steps: usize,
    pub dim: usize,
    pub samples: usize,
    pub neighbourhood: String,
    pub sigma: f64,
    pub learning_rate: f64,
    pub seed: u64,
    /// Train an `f32` map instead of the hierarchy's `f64` one.
    pub single_precision: bool,
}

/// The measured speed of one SOM training run.
#[derive(Debug, Clone, Copy)]
pub struct SomSpeed {
    pub seconds: f64,
    pub steps_per_second: f64,
}

/// Parses `12x12`.
pub fn parse_map(text: &str) -> Result<(usize, usize)> {
    let parsed = text
        .split_once(['x', 'X'])
        .and_then(|(r, c)| Some((r.trim().parse().ok()?, c.trim().parse().ok()?)));
    match parsed {
        Some((r, c)) if r > 0 && c > 0 => Ok((r, c)),
        _ => bail!("--map {text}: expected ROWSxCOLS with both at least 1, e.g. 12x12"),
    }
}

impl SomBench {
    fn schedule(&self) -> Result<Schedule> {
        // Gaussian and bubble use MiniSom's defaults (asymptotic decay); Moore is the paper's.
        let (neighbourhood, decay) = match self.neighbourhood.as_str() {
            "gaussian" => (
                Neighbourhood::Gaussian { sigma: self.sigma },
                Decay::Asymptotic,
            ),
            "bubble" => (
                Neighbourhood::Bubble { sigma: self.sigma },
                Decay::Asymptotic,
            ),
            "moore" => (Neighbourhood::Moore, Decay::Linear),
            other => bail!("--neighbourhood {other}: expected gaussian, bubble or moore"),
        };
        Ok(Schedule {
            learning_rate: self.learning_rate,
            neighbourhood,
            decay,
        })
    }

    /// Trains a map on uniform random data and times the training alone.
    pub fn run(&self) -> Result<SomSpeed> {
        self.check()?;
        if self.single_precision {
            self.run_as::<f32>()
        } else {
            self.run_as::<f64>()
        }
    }

    /// Every flag in a range, so that a typo is an error naming it, never a division by
    /// zero steps or a machine out of memory.
    fn check(&self) -> Result<()> {
        let within = |flag: &str, v: usize, hi: usize| {
            if (1..=hi).contains(&v) {
                Ok(())
            } else {
                Err(anyhow::anyhow!("{flag} {v}: expected 1 to {hi}"))
            }
        };
        within("--steps", self.steps, hsome_core::MAX_BOTTOM_STEPS)?;
        within("--dim", self.dim, 10_000)?;
        within("--samples", self.samples, 10_000_000)?;
        if self.samples.saturating_mul(self.dim) > 100_000_000 {
            bail!(
                "--samples {} x --dim {}: at most 100,000,000 random values",
                self.samples,
                self.dim
            );
        }
        let nodes = self.rows.saturating_mul(self.cols);
        if nodes > hsome_core::MAX_LAYER_NODES {
            bail!(
                "--map {}x{}: at most {} nodes",
                self.rows,
                self.cols,
                hsome_core::MAX_LAYER_NODES
            );
        }
        if nodes.saturating_mul(self.dim) > 100_000_000 {
            bail!(
                "--map {}x{} with --dim {}: at most 100,000,000 weights",
                self.rows,
                self.cols,
                self.dim
            );
        }
        let work = self.steps as f64 * nodes as f64 * self.dim as f64;
        if let Some(problem) = crate::plan::cost::training_problem(work) {
            bail!(
                "--steps {} on --map {}x{} with --dim {}: the training {problem}",
                self.steps,
                self.rows,
                self.cols,
                self.dim
            );
        }
        Ok(())
    }

    fn run_as<F: SomFloat>(&self) -> Result<SomSpeed> {
        let schedule = self.schedule()?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let data: Vec<F> = (0..self.samples * self.dim)
            .map(|_| F::from_f64(rng.random::<f64>()))
            .collect();
        let mut som = Som::<F>::new(self.rows, self.cols, self.dim, self.seed)?;
        let start = Instant::now();
        som.train_random(&data, self.steps, &schedule, self.seed)?;
        let seconds = start.elapsed().as_secs_f64();
        Ok(SomSpeed {
            seconds,
            steps_per_second: self.steps as f64 / seconds.max(1e-12),
        })
    }
}

/// The instruction set HSOME's kernels run here and the processor, for a figure's reader:
/// `avx2 on AMD EPYC`.
pub fn kernels() -> String {
    format!(
        "{} on {}",
        hsome_core::instruction_set(),
        crate::provenance::cpu_model()
            .as_deref()
            .unwrap_or("an unnamed processor")
    )
}

/// `hsome bench sim`: each world's simulation speed, single-threaded, under its typical load.
pub fn sim(seconds: f64) -> Result<Vec<sim_mujoco::speed::SimSpeed>> {
    let tapping =
        sim_mujoco::tapping::TappingWorld::load(&sim_mujoco::tapping::default_model_path())?;
    let salamander = sim_mujoco::salamander::SalamanderWorld::load(
        &sim_mujoco::salamander::default_model_path(),
    )?;
    Ok(vec![
        sim_mujoco::speed::measure_tapping(&tapping, seconds)?,
        sim_mujoco::speed::measure_salamander(&salamander, seconds)?,
    ])
}
