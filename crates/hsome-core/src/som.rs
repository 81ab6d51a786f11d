//! The Kohonen self-organising map of the bottom layer (paper Eq. 1-2), usable on its own.
//!
//! Weights live in one flat, row-major `Vec<f64>` (`node * dim + k`), so the best-matching
//! unit search and the update are straight passes over contiguous memory. One training step
//! is exactly MiniSom's `train_random` step: draw one sample, search the best-matching unit
//! over all nodes, update every node whose neighbourhood value is non-zero.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::HsomeError;

mod bounds;
mod kernel;

/// Shape of the neighbourhood function `h` of Eq. 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Neighbourhood {
    /// The paper's schedule (section IV): Moore (Chebyshev) neighbourhood of range 3 while the
    /// current learning rate is >= 0.5, range 1 while it is in [0.2, 0.5), the winner alone
    /// below 0.2; `h = 1` inside the range, 0 outside.
    Moore,
    /// `h = exp(-dr^2 / (2 sigma^2)) * exp(-dc^2 / (2 sigma^2))` on lattice coordinates, as in
    /// MiniSom. Non-zero everywhere, so every node is updated every step.
    Gaussian {
        /// Initial width in lattice units; decays with the schedule's [`Decay`].
        sigma: f64,
    },
    /// `h = 1` where `|dr| < sigma` and `|dc| < sigma` (MiniSom's bubble), 0 elsewhere; the
    /// winner itself is always updated, even once sigma has decayed below 1.
    Bubble {
        /// Initial half-width in lattice units; decays with the schedule's [`Decay`].
        sigma: f64,
    },
}

/// How the learning rate (and the Gaussian/bubble width) shrink over the `T` training steps.
///
/// Each variant is a factor `f(t)` with `f(0) = 1`; the learning rate at step `t` is
/// `learning_rate * f(t)` and the width is `sigma * f(t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Decay {
    /// `f(t) = 1 - t/T`: linear to zero (the paper's schedule).
    Linear,
    /// `f(t) = exp(-t / time_constant)`: paper Eq. 2 with `tau' = time_constant`.
    Exponential {
        /// `tau'` of Eq. 2, in steps.
        time_constant: f64,
    },
    /// `f(t) = 1 / (1 + t / (T/2))`: MiniSom's default `asymptotic_decay`.
    Asymptotic,
}

impl Decay {
    #[inline]
    fn factor(self, t: usize, total: usize) -> f64 {
        let t = t as f64;
        let total = total as f64;
        match self {
            Decay::Linear => 1.0 - t / total,
            Decay::Exponential { time_constant } => (-t / time_constant).exp(),
            Decay::Asymptotic => 1.0 / (1.0 + t / (total / 2.0)),
        }
    }
}

/// A complete SOM training schedule: initial learning rate, neighbourhood and decay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Initial learning rate `a(0)` of Eq. 1-2.
    pub learning_rate: f64,
    /// Neighbourhood function.
    pub neighbourhood: Neighbourhood,
    /// Decay of the learning rate and of the neighbourhood width.
    pub decay: Decay,
}

impl Schedule {
    /// The paper's schedule: learning rate linear from 0.9 to 0 with the Moore neighbourhood.
    pub fn paper() -> Schedule {
        Schedule {
            learning_rate: 0.9,
            neighbourhood: Neighbourhood::Moore,
            decay: Decay::Linear,
        }
    }

    /// MiniSom's defaults with a Gaussian of width `sigma`: asymptotic decay of both.
    pub fn minisom_gaussian(learning_rate: f64, sigma: f64) -> Schedule {
        Schedule {
            learning_rate,
            neighbourhood: Neighbourhood::Gaussian { sigma },
            decay: Decay::Asymptotic,
        }
    }

    /// Checks every value; `prefix` names the configuration section in error messages.
    pub fn validate(&self, prefix: &str) -> Result<(), HsomeError> {
        // Above 1 an update moves a node past its sample, further each time: the weights
        // run off to infinity.
        if !(self.learning_rate.is_finite()
            && self.learning_rate > 0.0
            && self.learning_rate <= 1.0)
        {
            return Err(HsomeError::config(
                format!("{prefix}learning_rate"),
                format!(
                    "must be a number > 0 and at most 1, got {}",
                    self.learning_rate
                ),
            ));
        }
        match self.neighbourhood {
            Neighbourhood::Moore => {}
            Neighbourhood::Gaussian { sigma } | Neighbourhood::Bubble { sigma } => {
                if !(sigma.is_finite() && sigma > 0.0) {
                    return Err(HsomeError::config(
                        format!("{prefix}neighbourhood.sigma"),
                        format!(
                            "must be a finite number > 0, got {}",
                            crate::readable(sigma)
                        ),
                    ));
                }
            }
        }
        if let Decay::Exponential { time_constant } = self.decay
            && !(time_constant.is_finite() && time_constant > 0.0)
        {
            return Err(HsomeError::config(
                format!("{prefix}decay.time_constant"),
                format!(
                    "must be a finite number of steps > 0, got {}",
                    crate::readable(time_constant)
                ),
            ));
        }
        Ok(())
    }
}

/// Floating-point type of a map's weights: `f64` (the default, used by the hierarchy) or
/// `f32` (half the memory traffic and twice the SIMD width for large stand-alone maps).
pub trait SomFloat:
    Copy
    + Default
    + PartialOrd
    + std::fmt::Debug
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::AddAssign
    + Send
    + Sync
    + 'static
    + kernel::Lanes
{
    /// Conversion from `f64` (rounding for `f32`).
    fn from_f64(v: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// `|self|`.
    fn abs(self) -> Self;
    /// `self * a + b` rounded once (correctly rounded: the processor's fused multiply-add
    /// where it has one, a software one where it has not).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// A sample value below this in magnitude may leave a distance term's difference tiny
    /// (see the tiny-term rule, `Tiny`); at or above it, a difference is 0 or far from the
    /// subnormal range.
    const SMALL: f64;
    /// `e` with `c e^2 < 2^-TINY_EXP` for every `c <= 1` rounds to +0: 2^-1076 is below
    /// half the smallest subnormal `f64` (2^-1075), 2^-151 the same for `f32`.
    const TINY_EXP: i32;
    /// The smallest positive normal number's exponent (-1022 for `f64`, -126 for `f32`).
    const MIN_EXP: i32;
    /// The largest finite value, as an `f64`.
    const MAX: f64;
    /// The unit roundoff, half the distance from 1 to the next number (2^-53, 2^-24).
    const ROUNDOFF: f64;
}

impl SomFloat for f64 {
    const SMALL: f64 = 1e-120;
    const TINY_EXP: i32 = 1076;
    const MIN_EXP: i32 = f64::MIN_EXP - 1;
    const MAX: f64 = f64::MAX;
    const ROUNDOFF: f64 = f64::EPSILON / 2.0;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
}

impl SomFloat for f32 {
    const SMALL: f64 = 1e-12;
    const TINY_EXP: i32 = 151;
    const MIN_EXP: i32 = f32::MIN_EXP - 1;
    const MAX: f64 = f32::MAX as f64;
    const ROUNDOFF: f64 = f32::EPSILON as f64 / 2.0;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
}

/// The vector instruction set the SOM's and the recall's kernels run on this processor,
/// chosen at run time: `"avx512"` (x86-64-v4), `"avx2"` (x86-64-v3: AVX2 and FMA) or
/// `"baseline"` (plain loops). Every set gives the same bits; only the speed differs, so a
/// timing is attributable to a machine only with it (`provenance.json`, `hsome bench som`).
pub fn instruction_set() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        match pulp::Arch::new() {
            pulp::Arch::V4(_) => "avx512",
            pulp::Arch::V3(_) => "avx2",
            _ => "baseline",
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        "baseline"
    }
}

/// A rectangular Kohonen map with `rows * cols` nodes of dimension `dim`.
///
/// Weights are stored dimension-major (`k * nodes + node`): a SIMD vector of weights is then
/// one dimension of consecutive nodes, and one training step runs, per block of such vectors,
/// down all the dimensions, updating the weights and accumulating every node's distance to
/// the next sample in registers, with no per-node reduction (the `kernel` module; see
/// docs/notebook/2026-12-16-perf-round-3-register-blocked-kernel.md). [`Som::node_weights`]
/// and [`Som::to_node_major`] give the usual view.
#[derive(Debug, Clone, PartialEq)]
pub struct Som<F: SomFloat = f64> {
    rows: usize,
    cols: usize,
    dim: usize,
    /// `weights.get()[k * nodes + node]`.
    weights: Lines<F>,
}

/// A fixed-length buffer whose values start on a 64-byte boundary, a cache line.
///
/// A map's rows of weights are then vectors that never straddle two cache lines (for
/// widths where a row is a whole number of lines, like 12x12): an AVX-512 load or store
/// across two lines costs about twice one within a line, and an ordinary `Vec` lands on
/// whatever 16-byte boundary the allocator gives, which changed a Gaussian step by 10 to
/// 15 % from one build to the next
/// (docs/notebook/2026-12-16-perf-round-3-register-blocked-kernel.md). The buffer holds
/// one line more than it needs and uses the part that starts on a line; the offset is
/// found from the address (a safe `align_offset`) each time, and a clone finds its own.
struct Lines<F> {
    buf: Vec<F>,
    len: usize,
}

impl<F: SomFloat> Lines<F> {
    const LINE: usize = 64;

    /// `len` zeros.
    fn zeros(len: usize) -> Lines<F> {
        let pad = Self::LINE / size_of::<F>();
        Lines {
            buf: vec![F::default(); len + pad],
            len,
        }
    }

    fn start(&self) -> usize {
        let pad = self.buf.len() - self.len;
        self.buf.as_ptr().align_offset(Self::LINE).min(pad)
    }

    fn get(&self) -> &[F] {
        let start = self.start();
        &self.buf[start..start + self.len]
    }

    fn get_mut(&mut self) -> &mut [F] {
        let start = self.start();
        &mut self.buf[start..start + self.len]
    }
}

impl<F: SomFloat> Clone for Lines<F> {
    fn clone(&self) -> Lines<F> {
        let mut copy = Lines::zeros(self.len);
        copy.get_mut().copy_from_slice(self.get());
        copy
    }
}

impl<F: SomFloat> PartialEq for Lines<F> {
    fn eq(&self, other: &Lines<F>) -> bool {
        self.get() == other.get()
    }
}

impl<F: SomFloat> std::fmt::Debug for Lines<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.get().fmt(f)
    }
}

/// Neighbourhood range below which the paper's Moore schedule shrinks (see [`Neighbourhood::Moore`]).
fn moore_range(lr: f64) -> usize {
    if lr >= 0.5 {
        3
    } else if lr >= 0.2 {
        1
    } else {
        0
    }
}

/// Where a step's update applies: every node with its own gain, or a box with one gain.
enum Region {
    All,
    Box {
        rows: (usize, usize),
        cols: (usize, usize),
    },
}

impl<F: SomFloat> Som<F> {
    /// A map with weights drawn uniformly from `[0, 1)` by ChaCha8 seeded with `seed`
    /// (the range the hierarchy scales its data to), node by node.
    pub fn new(rows: usize, cols: usize, dim: usize, seed: u64) -> Result<Som<F>, HsomeError> {
        Self::check_shape(rows, cols, dim)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let node_major: Vec<F> = (0..rows * cols * dim)
            .map(|_| F::from_f64(rng.random::<f64>()))
            .collect();
        Self::from_weights(rows, cols, dim, node_major)
    }

    /// A map with the given node-major weights (`node * dim + k`).
    pub fn from_weights(
        rows: usize,
        cols: usize,
        dim: usize,
        node_major: Vec<F>,
    ) -> Result<Som<F>, HsomeError> {
        Self::check_shape(rows, cols, dim)?;
        let n = rows * cols;
        if node_major.len() != n * dim {
            return Err(HsomeError::Som(format!(
                "{rows}x{cols} map of dimension {dim} needs {} weights, got {}",
                n * dim,
                node_major.len()
            )));
        }
        if let Some(i) = node_major.iter().position(|w| !w.to_f64().is_finite()) {
            return Err(HsomeError::Som(format!(
                "weight {} of node {} is not finite",
                i % dim,
                i / dim
            )));
        }
        let mut weights = Lines::zeros(n * dim);
        let dimension_major = weights.get_mut();
        for (node, w) in node_major.chunks_exact(dim).enumerate() {
            for (k, &v) in w.iter().enumerate() {
                dimension_major[k * n + node] = v;
            }
        }
        Ok(Som {
            rows,
            cols,
            dim,
            weights,
        })
    }

    fn check_shape(rows: usize, cols: usize, dim: usize) -> Result<(), HsomeError> {
        if rows == 0 || cols == 0 {
            return Err(HsomeError::Som(format!(
                "a map needs at least one row and one column, got {rows}x{cols}"
            )));
        }
        if rows.checked_mul(cols).is_none_or(|n| n > u32::MAX as usize) {
            return Err(HsomeError::Som(format!("{rows}x{cols} map is too large")));
        }
        if dim == 0 {
            return Err(HsomeError::Som("dimension must be at least 1".into()));
        }
        Ok(())
    }

    /// Number of rows of the lattice.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns of the lattice.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of nodes, `rows * cols`. Node `i` sits at row `i / cols`, column `i % cols`.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Always false: a map has at least one node.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Dimension of the weight vectors.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Weight `k` of node `node`.
    pub fn weight(&self, node: usize, k: usize) -> F {
        self.weights.get()[k * self.len() + node]
    }

    /// The weight vector of one node.
    pub fn node_weights(&self, node: usize) -> Vec<F> {
        (0..self.dim).map(|k| self.weight(node, k)).collect()
    }

    /// All weights, node-major (`node * dim + k`).
    pub fn to_node_major(&self) -> Vec<F> {
        let n = self.len();
        let mut out = vec![F::default(); n * self.dim];
        for k in 0..self.dim {
            for node in 0..n {
                out[node * self.dim + k] = self.weights.get()[k * n + node];
            }
        }
        out
    }

    /// Best-matching unit of `x` by Euclidean distance; ties go to the lowest index.
    ///
    /// # Panics
    /// If `x.len() != self.dim()`.
    pub fn winner(&self, x: &[F]) -> usize {
        assert_eq!(x.len(), self.dim, "sample dimension must match the map");
        let mut dist = vec![F::default(); self.len()];
        self.distances(x, Unweighted::new().tuned(), &mut dist);
        argmin(&dist)
    }

    /// Best-matching unit under the weighted distance `sum_k c_k (x_k - w_k)^2`.
    ///
    /// # Panics
    /// If `x` or `c` does not have length `self.dim()`.
    pub fn winner_weighted(&self, x: &[F], c: &[F]) -> usize {
        assert_eq!(x.len(), self.dim, "sample dimension must match the map");
        assert_eq!(c.len(), self.dim, "distance weights must match the map");
        let mut dist = vec![F::default(); self.len()];
        if all_ones(c) {
            self.distances(x, Unweighted::new().tuned(), &mut dist);
        } else {
            self.distances(x, Weighted::new(c).tuned(), &mut dist);
        }
        argmin(&dist)
    }

    /// `dist[node] = sum_k c_k (w[node][k] - x_k)^2` for every node.
    fn distances<W: DistanceWeights<F>>(&self, x: &[F], c: W, dist: &mut [F]) {
        distance_range(self.weights.get(), self.len(), 0..self.len(), x, c, dist);
    }

    /// MiniSom's `train_random`: `steps` times, draw one row of `data` (flat, `n * dim`)
    /// uniformly at random (ChaCha8 seeded with `seed`), find its best-matching unit and apply
    /// Eq. 1 to every node with a non-zero neighbourhood value.
    pub fn train_random(
        &mut self,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
    ) -> Result<(), HsomeError> {
        self.train_random_weighted(data, steps, schedule, seed, None)
    }

    /// [`Som::train_random`] with the best-matching unit chosen under per-dimension distance
    /// weights `c` (the update of Eq. 1 still moves every dimension).
    pub fn train_random_weighted(
        &mut self,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
        distance_weights: Option<&[F]>,
    ) -> Result<(), HsomeError> {
        schedule
            .validate("schedule.")
            .map_err(|e| HsomeError::Som(e.to_string()))?;
        let dim = self.dim;
        if data.is_empty() || !data.len().is_multiple_of(dim) {
            return Err(HsomeError::Som(format!(
                "data must hold a positive whole number of samples of dimension {dim}, got {} values",
                data.len()
            )));
        }
        if data.iter().any(|v| !v.to_f64().is_finite()) {
            return Err(HsomeError::Som("data contains a non-finite value".into()));
        }
        if let Some(c) = distance_weights
            && (c.len() != dim
                || c.iter()
                    .any(|w| !(w.to_f64().is_finite() && w.to_f64() >= 0.0)))
        {
            return Err(HsomeError::Som(format!(
                "distance weights must be {dim} finite values >= 0"
            )));
        }
        let arch = pulp::Arch::new();
        match distance_weights {
            Some(c) if !all_ones(c) => {
                self.train_with(arch, data, steps, schedule, seed, Weighted::new(c).tuned())
            }
            _ => self.train_with(arch, data, steps, schedule, seed, Unweighted::new().tuned()),
        }
        Ok(())
    }

    /// [`Som::run`] with `c` rounding as the schedule's neighbourhood does: the box step of
    /// the Moore schedule (the hierarchy's training) rounds twice, the Gaussian and bubble
    /// updates once ([`DistanceWeights::FUSED`]).
    fn train_with<W: DistanceWeights<F>>(
        &mut self,
        arch: pulp::Arch,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
        c: W,
    ) {
        match schedule.neighbourhood {
            Neighbourhood::Moore => self.run(arch, data, steps, schedule, seed, c, true),
            Neighbourhood::Gaussian { .. } | Neighbourhood::Bubble { .. } => {
                self.run(arch, data, steps, schedule, seed, c.fused(), true)
            }
        }
    }

    /// The training loop, compiled for AVX-512, AVX2 and the baseline and run with `arch`
    /// (the best this processor has, but for tests); the numbers are the same on all three.
    ///
    /// The best-matching unit of the next sample is found in the same pass that updates the
    /// weights for the current one: each weight's contribution to the distance is taken
    /// right after its update. The numbers are exactly those of a search after the update.
    ///
    /// With `bounded`, the search of the Moore schedule's last phase (the winner alone moves)
    /// skips the nodes that cached bounds prove farther than the best found so far
    /// ([`bounds::Bounds`]); the winner is the same, so the numbers are too (tested against
    /// `bounded = false`).
    #[allow(clippy::too_many_arguments)]
    fn run<W: DistanceWeights<F>>(
        &mut self,
        arch: pulp::Arch,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
        c: W,
        bounded: bool,
    ) {
        let op = Training {
            som: self,
            data,
            steps,
            schedule,
            seed,
            c,
            bounded,
        };
        arch.dispatch(op);
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run_inline<S: pulp::Simd, W: DistanceWeights<F>>(
        &mut self,
        simd: S,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
        c: W,
        bounded: bool,
    ) {
        if steps == 0 {
            return;
        }
        let dim = self.dim;
        let n = self.len();
        let n_samples = data.len() / dim;
        let sample = |s: usize| &data[s * dim..(s + 1) * dim];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut hr = vec![0.0f64; self.rows];
        let mut hc = vec![0.0f64; self.cols];
        let mut gain = vec![F::default(); n];
        let mut dist = vec![F::default(); n];
        let mut current = rng.random_range(0..n_samples);
        let adds_zero = adding_zero_keeps_weights(self.weights.get(), data, steps);
        let weights = self.weights.get();
        // Whether a sample needs the tiny-term rule, once a sample rather than once a
        // kernel call (three a box step, about 5 % of it).
        let small: Vec<bool> = (0..n_samples)
            .map(|s| kernel::any_small(sample(s), c))
            .collect();
        let mut best = kernel::Least::none();
        kernel::distance::<S, F, W, false>(
            simd,
            weights,
            n,
            0..n,
            sample(current),
            c,
            small[current],
            &mut dist,
            &mut best,
        );
        let mut win = argmin(&dist);
        // The winner's distance to its sample, before the step moves it.
        let mut win_dist = dist[win];
        // Each sample's last best-matching unit: the map changes little between two draws
        // of a sample, so that node's distance is a close bound for the search to stop at.
        let mut last_win = vec![usize::MAX; n_samples];
        last_win[current] = win;
        let moore = schedule.neighbourhood == Neighbourhood::Moore;
        // The bounds pay where each sample is drawn many times in the last phase.
        let mut bounds = if bounded && moore && steps >= 8 * n_samples {
            let (c_sum, c_max) = c.factors(dim);
            let largest = weights
                .iter()
                .chain(data)
                .fold(0.0f64, |m, v| m.max(v.to_f64().abs()));
            // Every weight stays at most `largest (1 + 7u)^steps` in magnitude (see
            // `adding_zero_keeps_weights`); doubled.
            let r = 2.0 * largest * (7.0 * F::ROUNDOFF * steps as f64).exp();
            let group = kernel::lanes::<S, F>();
            bounds::Bounds::new::<F>(n_samples, n, group, dim, c_sum, c_max, r)
        } else {
            None
        };
        // Whether the bounds describe the map's moves since they were last reset.
        let mut live = false;
        for t in 0..steps {
            let x = sample(current);
            // The last step searches its own sample again: a harmless extra pass.
            let next = if t + 1 < steps {
                rng.random_range(0..n_samples)
            } else {
                current
            };
            let f = schedule.decay.factor(t, steps);
            let lr = schedule.learning_rate * f;
            let least = match bounds.as_mut() {
                Some(b) if moore_range(lr) == 0 => {
                    if !live {
                        b.reset();
                        live = true;
                    }
                    self.update_and_search_bounded(
                        simd,
                        x,
                        lr,
                        win,
                        win_dist,
                        &mut gain,
                        next,
                        sample(next),
                        small[next],
                        last_win[next],
                        adds_zero,
                        c,
                        &mut dist,
                        b,
                    )
                }
                _ => {
                    live = false;
                    let region =
                        self.neighbourhood(win, f, lr, schedule.neighbourhood, &mut hr, &mut hc);
                    self.update_and_search(
                        simd,
                        x,
                        lr,
                        &region,
                        &hr,
                        &hc,
                        &mut gain,
                        sample(next),
                        small[next],
                        last_win[next],
                        adds_zero,
                        c,
                        &mut dist,
                    )
                }
            };
            win = least.winner(&dist);
            win_dist = least.value;
            last_win[next] = win;
            current = next;
        }
    }

    /// Fills the separable neighbourhood factors around `win`, `h(r, c) = hr[r] * hc[c]`, or
    /// returns the box outside which `h = 0` (Moore and bubble, `h = 1` inside).
    #[inline(always)]
    fn neighbourhood(
        &self,
        win: usize,
        width_factor: f64,
        lr: f64,
        shape: Neighbourhood,
        hr: &mut [f64],
        hc: &mut [f64],
    ) -> Region {
        let (wr, wc) = (win / self.cols, win % self.cols);
        let boxed = |reach: usize| Region::Box {
            rows: (wr.saturating_sub(reach), (wr + reach).min(self.rows - 1)),
            cols: (wc.saturating_sub(reach), (wc + reach).min(self.cols - 1)),
        };
        match shape {
            Neighbourhood::Moore => boxed(moore_range(lr)),
            Neighbourhood::Bubble { sigma } => {
                // |d| < sigma on an integer lattice means |d| <= ceil(sigma) - 1; the winner
                // always stays inside.
                let s = sigma * width_factor;
                boxed(if s > 1.0 { s.ceil() as usize - 1 } else { 0 })
            }
            Neighbourhood::Gaussian { sigma } => {
                let s = sigma * width_factor;
                if s <= 1e-12 {
                    return boxed(0);
                }
                // exp(-d^2 a) for d = 0, 1, 2, ... by the recurrence
                // exp(-(d+1)^2 a) = exp(-d^2 a) * exp(-a) * exp(-2a)^d: two exp() calls a
                // step instead of rows + cols.
                let a = 1.0 / (2.0 * s * s);
                let (e1, q) = ((-a).exp(), (-2.0 * a).exp());
                let (mut value, mut ratio) = (1.0f64, e1);
                for d in 0..self.rows.max(self.cols) {
                    if d < hr.len() {
                        if wr + d < hr.len() {
                            hr[wr + d] = value;
                        }
                        if d <= wr {
                            hr[wr - d] = value;
                        }
                    }
                    if d < hc.len() {
                        if wc + d < hc.len() {
                            hc[wc + d] = value;
                        }
                        if d <= wc {
                            hc[wc - d] = value;
                        }
                    }
                    value *= ratio;
                    ratio *= q;
                }
                Region::All
            }
        }
    }

    /// Eq. 1 on `region`, then the (weighted) squared distance of every node to `next`;
    /// returns the smallest and where it is ([`kernel::Least`]). A node that cannot be the
    /// nearest may be left with any value (see `kernel::distance`).
    ///
    /// The two are fused over the nodes that move: per block of nodes and per dimension, the
    /// weights are updated and their distance terms added at once. A box (Moore, bubble) is
    /// updated over its whole rows, with gain 0 outside its columns (those weights are left
    /// as they are, not recomputed); the other rows are only searched.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_and_search<S: pulp::Simd, W: DistanceWeights<F>>(
        &mut self,
        simd: S,
        x: &[F],
        lr: f64,
        region: &Region,
        hr: &[f64],
        hc: &[f64],
        gain: &mut [F],
        next: &[F],
        small: bool,
        hint: usize,
        adds_zero: bool,
        c: W,
        dist: &mut [F],
    ) -> kernel::Least<F> {
        let (n, ncols) = (self.len(), self.cols);
        match region {
            Region::All => {
                for (row, &h) in gain.chunks_exact_mut(ncols).zip(hr) {
                    let g_row = lr * h;
                    for (g, &hcol) in row.iter_mut().zip(hc) {
                        *g = F::from_f64(g_row * hcol);
                    }
                }
                kernel::fused::<S, F, W, false>(
                    simd,
                    self.weights.get_mut(),
                    n,
                    0..n,
                    x,
                    gain,
                    next,
                    c,
                    small,
                    dist,
                )
            }
            Region::Box { rows, cols } => {
                // The box's distances first: the nearest of them lets the searched-only
                // blocks stop as soon as they cannot hold the best-matching unit.
                let (lo, hi, mut best) = self.update_box(
                    simd, x, lr, *rows, *cols, gain, next, small, adds_zero, c, dist,
                );
                let (w, y, s) = (self.weights.get_mut(), next, small);
                // The hint's exact distance (the plain loop gives the kernel's bits); a node
                // in the box has its distance above already, after its update.
                if hint < n && !(lo..hi).contains(&hint) {
                    distance_range(w, n, hint..hint + 1, next, c, dist);
                    best.offer(dist[hint], hint);
                }
                let b = &mut best;
                kernel::distance::<S, F, W, true>(simd, w, n, 0..lo, y, c, s, dist, b);
                kernel::distance::<S, F, W, true>(simd, w, n, hi..n, y, c, s, dist, b);
                best
            }
        }
    }

    /// Eq. 1 on the box `rows` x `cols` (inclusive), fused with the distances to `next` of
    /// the nodes it updates: the range from the box's first node to its last, widened to
    /// whole SIMD vectors (gain 0 where the box is not), so the searched-only ranges are
    /// whole vectors too, save at the map's end. It leaves out the vectors of the box's
    /// first and last rows before and after the box: at range 0 two of a 12-node row's
    /// three. (Leaving out those between the box's rows too made the blocks short and the
    /// step slower.) Returns the range and the smallest of its distances.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_box<S: pulp::Simd, W: DistanceWeights<F>>(
        &mut self,
        simd: S,
        x: &[F],
        lr: f64,
        rows: (usize, usize),
        cols: (usize, usize),
        gain: &mut [F],
        next: &[F],
        small: bool,
        adds_zero: bool,
        c: W,
        dist: &mut [F],
    ) -> (usize, usize, kernel::Least<F>) {
        let (n, ncols) = (self.len(), self.cols);
        let lanes = kernel::lanes::<S, F>();
        let lo = (rows.0 * ncols + cols.0) / lanes * lanes;
        let hi = (rows.1 * ncols + cols.1 + 1).div_ceil(lanes) * lanes;
        let hi = hi.min(n);
        let lr = F::from_f64(lr);
        gain[lo..hi].fill(F::default());
        for r in rows.0..=rows.1 {
            gain[r * ncols + cols.0..=r * ncols + cols.1].fill(lr);
        }
        let w = self.weights.get_mut();
        let (y, s) = (next, small);
        let best = if adds_zero {
            kernel::fused::<S, F, W, false>(simd, w, n, lo..hi, x, gain, y, c, s, dist)
        } else {
            kernel::fused::<S, F, W, true>(simd, w, n, lo..hi, x, gain, y, c, s, dist)
        };
        (lo, hi, best)
    }

    /// [`Som::update_and_search`] for a step of the Moore schedule's last phase, where the
    /// winner `win` alone moves (by `lr` towards `x`, from the squared distance `win_dist`),
    /// with the search of sample `s` (`next`) cut short by `bounds` ([`bounded_search`]).
    /// The same weights, and the same smallest distance at the same first node.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_and_search_bounded<S: pulp::Simd, W: DistanceWeights<F>>(
        &mut self,
        simd: S,
        x: &[F],
        lr: f64,
        win: usize,
        win_dist: F,
        gain: &mut [F],
        s: usize,
        next: &[F],
        small: bool,
        hint: usize,
        adds_zero: bool,
        c: W,
        dist: &mut [F],
        bounds: &mut bounds::Bounds,
    ) -> kernel::Least<F> {
        let n = self.len();
        // The box of range 0, as `update_and_search` runs it: the winner's vector.
        let rc = (win / self.cols, win % self.cols);
        let (rows, cols) = ((rc.0, rc.0), (rc.1, rc.1));
        let (lo, hi, best) = self.update_box(
            simd, x, lr, rows, cols, gain, next, small, adds_zero, c, dist,
        );
        let (w, y, sm, g) = (self.weights.get_mut(), next, small, F::from_f64(lr));
        // The other nodes of the vector keep their weights (gain 0): only the winner moved.
        bounds.moved(win, g.to_f64(), win_dist.to_f64());
        bounded_search(simd, w, n, lo..hi, s, y, c, sm, hint, dist, best, bounds)
    }
}

/// [`Som::run`]'s body as a [`pulp::WithSimd`]: `with_simd` is compiled once per
/// instruction set, with everything it calls inlined into it.
struct Training<'a, F: SomFloat, W> {
    som: &'a mut Som<F>,
    data: &'a [F],
    steps: usize,
    schedule: &'a Schedule,
    seed: u64,
    c: W,
    bounded: bool,
}

impl<F: SomFloat, W: DistanceWeights<F>> pulp::WithSimd for Training<'_, F, W> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Training {
            som,
            data,
            steps,
            schedule,
            seed,
            c,
            bounded,
        } = self;
        som.run_inline(simd, data, steps, schedule, seed, c, bounded);
    }
}

/// The search of sample `s` (`y`) after a step whose fused range `done` already holds its
/// distances (after the step's update) and whose smallest is `best`: the hint's vector is
/// computed next, then every other vector of nodes that `bounds` does not prove farther than
/// the best so far, consecutive ones together; `bounds` learns every distance computed.
///
/// Every node left out has a computed squared distance above the best (strictly: see
/// [`bounds::Bounds::threshold`]), so it is neither the smallest nor tied with it; every
/// node computed gets the kernels' exact distance (without early stops), and [`kernel::Least`]
/// keeps the lowest start on ties, so the smallest distance and its first node are those
/// of the full search.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn bounded_search<S: pulp::Simd, F: SomFloat, W: DistanceWeights<F>>(
    simd: S,
    w: &[F],
    n: usize,
    done: std::ops::Range<usize>,
    s: usize,
    y: &[F],
    c: W,
    small: bool,
    hint: usize,
    dist: &mut [F],
    mut best: kernel::Least<F>,
    bounds: &mut bounds::Bounds,
) -> kernel::Least<F> {
    // `done` and the groups are whole vectors of nodes (but at the map's end).
    let lanes = bounds.group();
    let groups = n.div_ceil(lanes);
    let nodes = |g: std::ops::Range<usize>| g.start * lanes..(g.end * lanes).min(n);
    let done = done.start / lanes..done.end.div_ceil(lanes);
    bounds.refresh(simd, s, done.clone(), dist);
    // The hint (the sample's last winner) is likely the winner again: its vector first,
    // for the bound to start from.
    let mut hinted = 0..0;
    if hint < n && !done.contains(&(hint / lanes)) {
        hinted = hint / lanes..hint / lanes + 1;
        let r = nodes(hinted.clone());
        kernel::distance::<S, F, W, false>(simd, w, n, r, y, c, small, dist, &mut best);
        bounds.refresh(simd, s, hinted.clone(), dist);
    }
    let mut t = bounds.threshold(best.value.to_f64());
    // Groups already computed, as a mask of a window of 64 groups from `base`.
    let known = |base: usize| {
        let bits = |r: &std::ops::Range<usize>| {
            (r.start.max(base)..r.end.min(base + 64)).fold(0u64, |b, g| b | 1 << (g - base))
        };
        bits(&done) | bits(&hinted)
    };
    for base in (0..groups).step_by(64) {
        let window = base..(base + 64).min(groups);
        let mut left = bounds.near(simd, s, window.clone(), t) & !known(base);
        while left != 0 {
            // The first run of consecutive groups that may win, computed together.
            let first = left.trailing_zeros() as usize;
            let len = (!(left >> first)).trailing_zeros() as usize;
            let run = base + first..base + first + len;
            let r = nodes(run.clone());
            let before = best.value;
            kernel::distance::<S, F, W, false>(simd, w, n, r, y, c, small, dist, &mut best);
            bounds.refresh(simd, s, run.clone(), dist);
            // The groups after the run, again with the lower bound if it fell.
            let after = if first + len < 64 {
                !0u64 << (first + len)
            } else {
                0
            };
            left &= after;
            if best.value < before && left != 0 {
                t = bounds.threshold(best.value.to_f64());
                left &= bounds.near(simd, s, window.clone(), t);
            }
        }
    }
    best
}

/// `dist[node] = sum_k c_k (w[k][node] - y_k)^2` for the nodes of `range`: per dimension,
/// in order, one straight loop over the nodes that adds its term to each node's sum. The
/// plain loop: the baseline instruction set runs it, and the blocked kernels (`kernel`)
/// leave it the nodes after their last whole vector; they give the same bits.
#[inline(always)]
fn distance_range<F: SomFloat, W: DistanceWeights<F>>(
    weights: &[F],
    n: usize,
    range: std::ops::Range<usize>,
    y: &[F],
    c: W,
    dist: &mut [F],
) {
    let dist = &mut dist[range.clone()];
    dist.fill(F::default());
    for (k, &yk) in y.iter().enumerate() {
        let ck = c.get(k);
        let w = &weights[k * n + range.start..k * n + range.end];
        if c.small(yk) {
            let tiny = c.tiny();
            for (d, &w) in dist.iter_mut().zip(w) {
                *d = c.accumulate(ck, tiny.squash(w - yk, *d), *d);
            }
        } else {
            for (d, &w) in dist.iter_mut().zip(w) {
                *d = c.accumulate(ck, w - yk, *d);
            }
        }
    }
}

/// Eq. 1, `w += gain * (x - w)`, then `dist[node]` to `y` as in [`distance_range`], for the
/// nodes of `range`. With `SKIP_ZERO`, a node whose gain is 0 keeps its weights exactly
/// (rather than `w + 0`, which turns a weight of -0 into +0). The plain loop, like
/// [`distance_range`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn fused_range<F: SomFloat, W: DistanceWeights<F>, const SKIP_ZERO: bool>(
    weights: &mut [F],
    n: usize,
    range: std::ops::Range<usize>,
    x: &[F],
    gain: &[F],
    y: &[F],
    c: W,
    dist: &mut [F],
) {
    let gain = &gain[range.clone()];
    let dist = &mut dist[range.clone()];
    dist.fill(F::default());
    for (k, (&xk, &yk)) in x.iter().zip(y).enumerate() {
        let ck = c.get(k);
        let w = &mut weights[k * n + range.start..k * n + range.end];
        if c.small(yk) {
            let tiny = c.tiny();
            for ((d, w), &g) in dist.iter_mut().zip(w).zip(gain) {
                let moved = update::<F, W>(*w, g, xk);
                if !(SKIP_ZERO && g == F::default()) {
                    *w = moved;
                }
                *d = c.accumulate(ck, tiny.squash(*w - yk, *d), *d);
            }
        } else {
            for ((d, w), &g) in dist.iter_mut().zip(w).zip(gain) {
                let moved = update::<F, W>(*w, g, xk);
                if !(SKIP_ZERO && g == F::default()) {
                    *w = moved;
                }
                *d = c.accumulate(ck, *w - yk, *d);
            }
        }
    }
}

/// Eq. 1 for one weight: `w + g (x - w)`, rounded twice, or with [`DistanceWeights::FUSED`]
/// once, `fma(g, x - w, w)`.
#[inline(always)]
fn update<F: SomFloat, W: DistanceWeights<F>>(w: F, g: F, x: F) -> F {
    if W::FUSED {
        g.mul_add(x - w, w)
    } else {
        w + g * (x - w)
    }
}

/// Whether `w + 0 (x - w)` leaves every weight exactly as it is throughout a training run
/// of `steps` steps from `weights` on `data`, so that a box step may add the update of
/// gain 0 to the nodes outside the box instead of selecting their old weights (a blend a
/// vector and four mask registers, which the 4-vector block spilled: about 5 % of the
/// tapping hierarchy's training on Zen 1,
/// docs/notebook/2026-12-16-perf-round-5-box-registers-recall-passes.md).
///
/// `0 (x - w)` is `+0` or `-0`, and `w + (+-0)` is `w` unless `w` is -0 (`-0 + +0` is
/// `+0`) or `x - w` overflows (`0 inf` is NaN); the same holds for the fused update
/// `fma(0, x - w, w)`, whose product is exact. Neither happens here:
/// - No weight is -0 at the start, and an update never makes one: a sum is -0 only when
///   both its terms are -0 (an exact 0 rounds to +0 otherwise, and a sum of two numbers
///   that is not exactly 0 never rounds to 0), so `w + s` with `w` not -0 is not -0.
/// - Every weight and sample is at most `MAX 2^-16` in magnitude. With `0 <= g <= 1`,
///   `fl(w + fl(g fl(x - w)))` is `w + g' (x - w)` rounded, `0 <= g' <= (1 + u)^2` (the
///   fused `fl(w + g fl(x - w))` likewise, with one rounding fewer), so
///   its magnitude is at most `max(|w|, |x|) (1 + 7u)`. After `steps` steps with
///   `7 u steps <= 10` every weight is below `MAX 2^-16 e^10 < MAX / 3`, and `x - w`
///   is finite.
fn adding_zero_keeps_weights<F: SomFloat>(weights: &[F], data: &[F], steps: usize) -> bool {
    let bound = F::MAX * 2f64.powi(-16);
    let small = |v: &F| v.to_f64().abs() <= bound;
    7.0 * F::ROUNDOFF * steps as f64 <= 10.0
        && weights
            .iter()
            .all(|&w| small(&w) && !(w.to_f64() == 0.0 && w.to_f64().is_sign_negative()))
        && data.iter().all(small)
}

/// The differences too small to change a distance. A term `c e^2` is left out when it
/// rounds to +0 (`|e| < bound`), or when it is below the smallest normal number and the
/// node's sum so far is at least `floor`, so less than half a unit in the sum's last place
/// (`|e| < wide`): either way adding it leaves the sum exactly as it is.
///
/// Why it matters: a multiplication with a subnormal operand or result costs about a
/// hundred times a normal one on x86 (a microcode assist; measured in
/// docs/notebook/2026-12-16-perf-round-2-subnormals.md).
/// Min-max scaling puts each dimension's smallest sample at exactly 0, nodes that learn
/// such samples decay towards 0 through the subnormal range and stay there, and then
/// `(w - 0)^2` is a subnormal multiplication every step. Replacing such an `e` by 0 before
/// multiplying gives the same bits without the assist.
///
/// The fused terms of the Gaussian and bubble training ([`DistanceWeights::FUSED`]),
/// `fma(c e, e, sum)`, add the exact product `p = fl(c e) e` to the sum with one rounding.
/// The same bounds hold for `p` (`+ 1` in [`Tiny::new`] covers `fl(c e)`): below `bound`,
/// `p` is under half the smallest subnormal, so `sum + p` rounds to `sum` (+0 stays +0);
/// below `wide` with `sum >= floor`, `p` is under half a unit in the sum's last place.
/// Leaving such a term out gives the fused sums bit for bit too (tested).
///
/// Where such a multiplication is not slow (AMD's Zen 1 takes 2 to 4 times a normal one,
/// not 100), the rule costs more than it saves, and [`Tiny::tuned`] turns it off: the
/// sums are the same either way.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tiny<F> {
    bound: F,
    wide: F,
    floor: F,
    /// Whether the rule is applied at all.
    on: bool,
}

/// Whether a multiplication with a subnormal result takes much longer than one with a
/// normal result on this processor (a microcode assist), measured once a process: the
/// best of 5 timings of 2,048 products of each kind. The tiny-term rule pays only there.
pub(crate) fn subnormal_products_are_slow() -> bool {
    static SLOW: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *SLOW.get_or_init(|| {
        use std::hint::black_box;
        let time = |x: f64| {
            let xs = [x; 256];
            let scale = black_box(1e-160);
            let mut out = [0.0f64; 256];
            let mut best = std::time::Duration::MAX;
            for _ in 0..5 {
                let start = std::time::Instant::now();
                for _ in 0..8 {
                    for (o, &x) in out.iter_mut().zip(black_box(&xs)) {
                        *o = x * scale;
                    }
                    black_box(&mut out);
                }
                best = best.min(start.elapsed());
            }
            best
        };
        // 1e-160 * 1e-160 is subnormal, 1.5 * 1e-160 normal. About a hundred times slower
        // on the Intel processor measured, 1.7 times on Zen 1 (docs/performance.md, "What
        // limits it").
        time(1e-160) > 8 * time(1.5)
    })
}

/// `2^-t` as an `f64`, or 0 where that is not a normal number of `F`.
fn power_of_two<F: SomFloat>(t: i32) -> F {
    if (1..-F::MIN_EXP).contains(&t) {
        F::from_f64(f64::from_bits(((1023 - t) as u64) << 52))
    } else {
        F::default()
    }
}

impl<F: SomFloat> Tiny<F> {
    /// The bounds for distance weights up to `c_max` (1 for the plain distance). With
    /// `c_max <= 2^E`: `|e| < 2^-t` gives `c e^2 <= 2^(E - 2t) <= 2^-(TINY_EXP + 2)`, which
    /// rounds to 0; `|e| < 2^-u` gives `c e^2 <= 2^(E + 1 - 2u) < 2^MIN_EXP`, less than half
    /// an ulp of any sum of at least `2^(MIN_EXP + 60)`. The `+ 1`s cover the rounding of
    /// `c e` and of the logarithm.
    pub(crate) fn new(c_max: f64) -> Tiny<F> {
        let e = if c_max > 1.0 {
            c_max.log2().ceil() as i32 + 1
        } else {
            0
        };
        let t = (F::TINY_EXP + e + 1) / 2 + 1;
        let u = (e + 1 - F::MIN_EXP + 1) / 2 + 1;
        Tiny {
            bound: power_of_two(t),
            wide: power_of_two(u),
            floor: F::from_f64(f64::from_bits(((1023 + F::MIN_EXP + 60) as u64) << 52)),
            on: true,
        }
    }

    /// The rule only where subnormal products are slow ([`subnormal_products_are_slow`]).
    pub(crate) fn tuned(self) -> Tiny<F> {
        Tiny {
            on: subnormal_products_are_slow(),
            ..self
        }
    }

    /// Whether the rule is applied at all.
    #[inline(always)]
    pub(crate) fn on(self) -> bool {
        self.on
    }

    /// `e`, or 0 where its term cannot change `sum`.
    #[inline(always)]
    pub(crate) fn squash(self, e: F, sum: F) -> F {
        let a = e.abs();
        if a < self.bound || (a < self.wide && sum >= self.floor) {
            F::default()
        } else {
            e
        }
    }
}

/// Whether every distance weight is exactly 1 (the hierarchy's default). Then `c e e` is
/// `e e` bit for bit (`1 e` is `e`, signed zeros included) and the tiny-term bounds are the
/// unweighted ones, so the unweighted loops give the same sums with a multiplication a term
/// fewer.
fn all_ones<F: SomFloat>(c: &[F]) -> bool {
    c.iter().all(|&v| v.to_f64() == 1.0)
}

/// Per-dimension factors of the squared distance, resolved at compile time so the plain
/// Euclidean case does not multiply by 1, and how training rounds.
trait DistanceWeights<F: SomFloat>: Copy {
    /// Whether a training step rounds the update and each distance term once: Eq. 1 as
    /// `fma(g, x - w, w)` and the sum as `fma(e, e, sum)` (`fma(c e, e, sum)` weighted),
    /// instead of `w + fl(g fl(x - w))` and `sum + fl(e e)`. The Gaussian and bubble
    /// neighbourhoods train so (two floating-point operations a weight fewer, and each
    /// result closer to the exact one); the box step of the Moore schedule, which trains
    /// every hierarchy and on whose bits every recorded result stands, does not.
    /// `mul_add` is correctly rounded on every instruction set (a software `fma` on the
    /// baseline), so every set still gives the same bits.
    const FUSED: bool;
    /// The same weights, rounding once.
    type Fused: DistanceWeights<F>;
    /// The same weights and tiny-term rule, rounding once.
    fn fused(self) -> Self::Fused;
    fn get(&self, k: usize) -> F;
    /// `sum + c_k e^2`, each operation rounded, or with [`DistanceWeights::FUSED`] the last
    /// multiplication and the addition rounded once.
    fn accumulate(&self, ck: F, e: F, sum: F) -> F;
    /// [`DistanceWeights::accumulate`] lane by lane.
    fn accumulate_v<S: pulp::Simd>(
        &self,
        simd: S,
        ck: F::V<S>,
        e: F::V<S>,
        sum: F::V<S>,
    ) -> F::V<S>;
    fn tiny(&self) -> Tiny<F>;
    /// The sum and the largest of the factors `c_k` of the first `dim` dimensions (1 each
    /// for the plain distance), for the bounds of [`bounds::Bounds`].
    fn factors(&self, dim: usize) -> (f64, f64);
    /// Whether the sample value `y` can leave a difference `w - y` tiny: only then is a
    /// dimension's loop run with [`Tiny::squash`] (an extra compare a term, which a map
    /// whose samples are never near 0 need not pay).
    #[inline(always)]
    fn small(&self, y: F) -> bool {
        self.tiny().on && y.abs().to_f64() < F::SMALL
    }
}

/// The plain squared distance; `FUSED` as [`DistanceWeights::FUSED`].
#[derive(Clone, Copy)]
struct Unweighted<F, const FUSED: bool = false>(Tiny<F>);

impl<F: SomFloat> Unweighted<F> {
    /// With the tiny-term rule on, rounding twice.
    fn new() -> Unweighted<F> {
        Unweighted(Tiny::new(1.0))
    }
}

impl<F: SomFloat, const FUSED: bool> Unweighted<F, FUSED> {
    /// With the rule where it pays ([`Tiny::tuned`]).
    fn tuned(self) -> Unweighted<F, FUSED> {
        Unweighted(self.0.tuned())
    }
}

impl<F: SomFloat, const FUSED: bool> DistanceWeights<F> for Unweighted<F, FUSED> {
    const FUSED: bool = FUSED;
    type Fused = Unweighted<F, true>;
    #[inline(always)]
    fn fused(self) -> Unweighted<F, true> {
        Unweighted(self.0)
    }
    #[inline(always)]
    fn get(&self, _k: usize) -> F {
        F::default()
    }
    #[inline(always)]
    fn accumulate(&self, _ck: F, e: F, sum: F) -> F {
        if FUSED {
            e.mul_add(e, sum)
        } else {
            sum + e * e
        }
    }
    #[inline(always)]
    fn accumulate_v<S: pulp::Simd>(
        &self,
        simd: S,
        _ck: F::V<S>,
        e: F::V<S>,
        sum: F::V<S>,
    ) -> F::V<S> {
        if FUSED {
            F::v_mul_add(simd, e, e, sum)
        } else {
            F::v_add(simd, sum, F::v_mul(simd, e, e))
        }
    }
    #[inline(always)]
    fn tiny(&self) -> Tiny<F> {
        self.0
    }
    fn factors(&self, dim: usize) -> (f64, f64) {
        (dim as f64, 1.0)
    }
}

/// The weighted squared distance `sum_k c_k e_k^2`; `FUSED` as [`DistanceWeights::FUSED`].
#[derive(Clone, Copy)]
struct Weighted<'a, F, const FUSED: bool = false>(&'a [F], Tiny<F>);

impl<'a, F: SomFloat> Weighted<'a, F> {
    /// With the tiny-term rule on, rounding twice.
    fn new(c: &'a [F]) -> Weighted<'a, F> {
        let c_max = c.iter().fold(0.0f64, |m, v| m.max(v.to_f64()));
        Weighted(c, Tiny::new(c_max))
    }
}

impl<'a, F: SomFloat, const FUSED: bool> Weighted<'a, F, FUSED> {
    /// With the rule where it pays ([`Tiny::tuned`]).
    fn tuned(self) -> Weighted<'a, F, FUSED> {
        Weighted(self.0, self.1.tuned())
    }
}

impl<'a, F: SomFloat, const FUSED: bool> DistanceWeights<F> for Weighted<'a, F, FUSED> {
    const FUSED: bool = FUSED;
    type Fused = Weighted<'a, F, true>;
    #[inline(always)]
    fn fused(self) -> Weighted<'a, F, true> {
        Weighted(self.0, self.1)
    }
    #[inline(always)]
    fn get(&self, k: usize) -> F {
        self.0[k]
    }
    #[inline(always)]
    fn accumulate(&self, ck: F, e: F, sum: F) -> F {
        if FUSED {
            (ck * e).mul_add(e, sum)
        } else {
            sum + ck * e * e
        }
    }
    #[inline(always)]
    fn accumulate_v<S: pulp::Simd>(
        &self,
        simd: S,
        ck: F::V<S>,
        e: F::V<S>,
        sum: F::V<S>,
    ) -> F::V<S> {
        let ce = F::v_mul(simd, ck, e);
        if FUSED {
            F::v_mul_add(simd, ce, e, sum)
        } else {
            F::v_add(simd, sum, F::v_mul(simd, ce, e))
        }
    }
    #[inline(always)]
    fn tiny(&self) -> Tiny<F> {
        self.1
    }
    fn factors(&self, dim: usize) -> (f64, f64) {
        let c = self.0[..dim].iter().map(|c| c.to_f64());
        (c.clone().sum(), c.fold(0.0, f64::max))
    }
}

/// Index of the smallest value (lowest index on ties). The minimum is found lane by lane
/// (a loop that vectorises), then its first position; `values` holds no NaN.
#[inline(always)]
fn argmin<F: SomFloat>(values: &[F]) -> usize {
    const LANES: usize = 16;
    let (chunks, tail) = values.as_chunks::<LANES>();
    let mut lanes = [values[0]; LANES];
    for chunk in chunks {
        for i in 0..LANES {
            lanes[i] = if chunk[i] < lanes[i] {
                chunk[i]
            } else {
                lanes[i]
            };
        }
    }
    // The lanes' minimum by halving, which vectorises (a scalar pass over the 16 lanes was
    // a chain of dependent compares, a tenth of a Moore step). A minimum is exact, so any
    // order gives the same value.
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            lanes[i] = if lanes[i + width] < lanes[i] {
                lanes[i + width]
            } else {
                lanes[i]
            };
        }
    }
    let mut min = lanes[0];
    for &v in tail {
        if v < min {
            min = v;
        }
    }
    first_of(values, min)
}

/// The first position of `min` in `values`, which holds it (also the recall step's first
/// largest AP bound).
#[inline(always)]
pub(crate) fn first_of<F: SomFloat>(values: &[F], min: F) -> usize {
    const LANES: usize = 16;
    let chunks = values.as_chunks::<LANES>().0;
    // The first position, a whole chunk compared at once (one vector compare, not a
    // branch a node) before the one that holds it is searched.
    let first = chunks
        .iter()
        .position(|chunk| chunk.iter().fold(false, |hit, &v| hit | (v == min)))
        .unwrap_or(chunks.len());
    values[first * LANES..]
        .iter()
        .position(|&v| v == min)
        .map_or(0, |i| first * LANES + i)
}

/// Squared Euclidean distance with four independent accumulators, so the sum vectorises
/// without reassociating a single chain.
#[inline(always)]
pub(crate) fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            let d = x[k] - y[k];
            acc[k] += d * d;
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        let d = x - y;
        tail += d * d;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_reported_instruction_set_is_one_the_processor_has() {
        let set = instruction_set();
        match set {
            "avx512" => assert!(std::arch::is_x86_feature_detected!("avx512f")),
            "avx2" => {
                assert!(std::arch::is_x86_feature_detected!("avx2"));
                assert!(std::arch::is_x86_feature_detected!("fma"));
            }
            // Which features a wider set needs is pulp's detection, not asserted here.
            "baseline" => {}
            other => panic!("unknown instruction set {other}"),
        }
    }

    #[test]
    fn winner_is_nearest_node_with_lowest_index_on_ties() {
        let som = Som::from_weights(1, 3, 2, vec![0.0, 0.0, 1.0, 1.0, 1.0, 1.0]).unwrap();
        assert_eq!(som.winner(&[0.9, 0.9]), 1);
        assert_eq!(som.winner(&[0.1, 0.0]), 0);
    }

    #[test]
    fn moore_schedule_shrinks_with_learning_rate() {
        assert_eq!(moore_range(0.9), 3);
        assert_eq!(moore_range(0.5), 3);
        assert_eq!(moore_range(0.49), 1);
        assert_eq!(moore_range(0.2), 1);
        assert_eq!(moore_range(0.19), 0);
    }

    /// One step of Eq. 1 around `win` (what one training step does after the search).
    fn one_update(som: &mut Som, x: &[f64], win: usize, lr: f64, shape: Neighbourhood) {
        let mut hr = vec![0.0; som.rows()];
        let mut hc = vec![0.0; som.cols()];
        let region = som.neighbourhood(win, 1.0, lr, shape, &mut hr, &mut hc);
        let mut gain = vec![0.0; som.len()];
        let mut dist = vec![0.0; som.len()];
        som.update_and_search(
            pulp::Scalar::new(),
            x,
            lr,
            &region,
            &hr,
            &hc,
            &mut gain,
            x,
            kernel::any_small(x, Unweighted::new()),
            usize::MAX,
            false,
            Unweighted::new(),
            &mut dist,
        );
    }

    #[test]
    fn moore_update_touches_only_the_box() {
        // 7x7 map, all weights 0, one sample at 1: with lr 0.9 (range 3) from the corner
        // winner, nodes within Chebyshev distance 3 move, others stay.
        let mut som = Som::from_weights(7, 7, 1, vec![0.0; 49]).unwrap();
        one_update(&mut som, &[1.0], 0, 0.9, Neighbourhood::Moore);
        for r in 0..7 {
            for c in 0..7 {
                let w = som.weight(r * 7 + c, 0);
                if r <= 3 && c <= 3 {
                    assert!(w > 0.8, "({r},{c}) should have moved: {w}");
                } else {
                    assert_eq!(w, 0.0, "({r},{c}) should not move");
                }
            }
        }
    }

    #[test]
    fn gaussian_update_matches_the_separable_formula() {
        let mut som = Som::from_weights(3, 4, 1, vec![0.0; 12]).unwrap();
        let sigma = 1.5;
        one_update(&mut som, &[1.0], 5, 0.5, Neighbourhood::Gaussian { sigma });
        for i in 0..12 {
            let (r, c) = ((i / 4) as f64, (i % 4) as f64);
            let d2 = (r - 1.0).powi(2) + (c - 1.0).powi(2);
            let expected = 0.5 * (-d2 / (2.0 * sigma * sigma)).exp();
            assert!((som.weight(i, 0) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn training_is_deterministic_and_learns_the_data() {
        let data: Vec<f64> = vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let mut a: Som = Som::new(3, 3, 2, 7).unwrap();
        let mut b: Som = Som::new(3, 3, 2, 7).unwrap();
        a.train_random(&data, 5000, &Schedule::paper(), 1).unwrap();
        b.train_random(&data, 5000, &Schedule::paper(), 1).unwrap();
        assert_eq!(a, b);
        for x in data.chunks(2) {
            let w = a.node_weights(a.winner(x));
            assert!(squared_distance(&w, x) < 1e-6, "{x:?} not learned: {w:?}");
        }
    }

    /// The straightforward algorithm: draw, search, update; two passes per step, node by
    /// node, each distance summed over the dimensions in order from +0. It rounds as the
    /// kernels must: the Moore schedule's box step twice (`w + g (x - w)`, `d + e e`), the
    /// Gaussian and bubble updates and distance terms once (`mul_add`), and it forms the
    /// Gaussian's factors by the recurrence `Som::neighbourhood` documents, so a trained
    /// map has the kernels' bits under every schedule.
    fn reference_training<F: SomFloat>(
        som: &mut Som<F>,
        data: &[F],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
    ) {
        let fused = !matches!(schedule.neighbourhood, Neighbourhood::Moore);
        let dim = som.dim();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (rows, cols) = (som.rows(), som.cols());
        let n = rows * cols;
        for t in 0..steps {
            let s = rng.random_range(0..data.len() / dim);
            let x = &data[s * dim..(s + 1) * dim];
            let (mut win, mut best) = (0, F::from_f64(f64::INFINITY));
            for node in 0..n {
                let mut d = F::default();
                for (k, &xk) in x.iter().enumerate() {
                    let e = som.weight(node, k) - xk;
                    d = if fused { e.mul_add(e, d) } else { d + e * e };
                }
                if d < best {
                    (win, best) = (node, d);
                }
            }
            let (wr, wc) = (win / cols, win % cols);
            let f = schedule.decay.factor(t, steps);
            let lr = schedule.learning_rate * f;
            // exp(-d^2 / (2 s^2)) for d = 0, 1, ..., by exp(-(d+1)^2 a) = exp(-d^2 a)
            // exp(-a) exp(-2a)^d; none once the width is at most 1e-12 (the winner alone).
            let factors = match schedule.neighbourhood {
                Neighbourhood::Gaussian { sigma } if sigma * f > 1e-12 => {
                    let s = sigma * f;
                    let a = 1.0 / (2.0 * s * s);
                    let (e1, q) = ((-a).exp(), (-2.0 * a).exp());
                    let (mut value, mut ratio, mut out) = (1.0, e1, vec![]);
                    for _ in 0..rows.max(cols) {
                        out.push(value);
                        value *= ratio;
                        ratio *= q;
                    }
                    out
                }
                _ => vec![],
            };
            for node in 0..n {
                let (dr, dc) = ((node / cols).abs_diff(wr), (node % cols).abs_diff(wc));
                let inside = |reach: usize| f64::from(u8::from(dr <= reach && dc <= reach));
                // (lr h_r) h_c, the kernels' order; lr inside a box.
                let g = F::from_f64(match schedule.neighbourhood {
                    Neighbourhood::Moore => lr * inside(moore_range(lr)),
                    Neighbourhood::Bubble { sigma } => {
                        let s = sigma * f;
                        let near = |d: usize| d == 0 || (d as f64) < s;
                        lr * f64::from(u8::from(near(dr) && near(dc)))
                    }
                    Neighbourhood::Gaussian { .. } if factors.is_empty() => lr * inside(0),
                    Neighbourhood::Gaussian { .. } => lr * factors[dr] * factors[dc],
                });
                if g != F::default() {
                    for (k, &xk) in x.iter().enumerate() {
                        let w = &mut som.weights.get_mut()[k * n + node];
                        *w = if fused {
                            g.mul_add(xk - *w, *w)
                        } else {
                            *w + g * (xk - *w)
                        };
                    }
                }
            }
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn fused_training_equals_the_reference_algorithm_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let data: Vec<f64> = (0..50 * 5).map(|_| rng.random::<f64>()).collect();
        let data32: Vec<f32> = data.iter().map(|&v| v as f32).collect();
        for schedule in [
            Schedule::paper(),
            Schedule::minisom_gaussian(0.5, 2.0),
            Schedule {
                learning_rate: 0.7,
                neighbourhood: Neighbourhood::Bubble { sigma: 2.5 },
                decay: Decay::Linear,
            },
            Schedule {
                learning_rate: 0.7,
                neighbourhood: Neighbourhood::Gaussian { sigma: 1.5 },
                decay: Decay::Exponential {
                    time_constant: 300.0,
                },
            },
            // The width decays below 1e-12: the winner alone, a box step that rounds once.
            Schedule {
                learning_rate: 0.7,
                neighbourhood: Neighbourhood::Gaussian { sigma: 1.5 },
                decay: Decay::Exponential {
                    time_constant: 30.0,
                },
            },
        ] {
            let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
            let bits32 = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
            let mut slow: Som = Som::new(4, 5, 5, 9).unwrap();
            reference_training(&mut slow, &data, 1000, &schedule, 11);
            let mut slow32: Som<f32> = Som::new(4, 5, 5, 9).unwrap();
            reference_training(&mut slow32, &data32, 1000, &schedule, 11);
            for arch in arches() {
                let mut fast: Som = Som::new(4, 5, 5, 9).unwrap();
                fast.train_with(arch, &data, 1000, &schedule, 11, Unweighted::new());
                let what = format!("{schedule:?} {arch:?}");
                assert_eq!(
                    bits(fast.to_node_major()),
                    bits(slow.to_node_major()),
                    "{what}"
                );
                let mut fast: Som<f32> = Som::new(4, 5, 5, 9).unwrap();
                fast.train_with(arch, &data32, 1000, &schedule, 11, Unweighted::new());
                let (a, b) = (fast.to_node_major(), slow32.to_node_major());
                assert_eq!(bits32(a), bits32(b), "f32 {what}");
            }
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn a_box_step_keeps_weights_of_minus_zero_bit_for_bit() {
        // A map with weights of -0 keeps selecting the old weight outside the box; one
        // without adds 0 there (`adding_zero_keeps_weights`). Both give the reference's
        // bits. Small boxes and few steps, so that many -0 weights lie beside a box.
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let (rows, cols, dim, steps) = (9, 13, 3, 40);
        let data: Vec<f64> = (0..40 * dim).map(|_| rng.random::<f64>()).collect();
        let signed: Vec<f64> = (0..rows * cols * dim)
            .map(|i| {
                if i % 2 == 0 {
                    -0.0
                } else {
                    rng.random::<f64>()
                }
            })
            .collect();
        let unsigned: Vec<f64> = signed.iter().map(|&w| w + 0.0).collect();
        assert!(!adding_zero_keeps_weights(&signed, &data, steps));
        assert!(adding_zero_keeps_weights(&unsigned, &data, steps));
        let bubble = |learning_rate| Schedule {
            learning_rate,
            neighbourhood: Neighbourhood::Bubble { sigma: 1.5 },
            decay: Decay::Linear,
        };
        let minus_zero = |v: &f64| v.to_bits() == (-0.0f64).to_bits();
        for schedule in [Schedule::paper(), bubble(0.7), bubble(0.3)] {
            for start in [&signed, &unsigned] {
                let mut slow = Som::from_weights(rows, cols, dim, start.clone()).unwrap();
                reference_training(&mut slow, &data, steps, &schedule, 4);
                let kept = slow
                    .to_node_major()
                    .iter()
                    .filter(|v| minus_zero(v))
                    .count();
                assert!(start == &unsigned || kept > 20, "{kept} weights of -0 kept");
                let bits = |s: &Som| {
                    let weights = s.to_node_major();
                    weights.iter().map(|w| w.to_bits()).collect::<Vec<_>>()
                };
                for arch in arches() {
                    let mut fast = Som::from_weights(rows, cols, dim, start.clone()).unwrap();
                    fast.train_with(arch, &data, steps, &schedule, 4, Unweighted::new());
                    assert_eq!(bits(&fast), bits(&slow), "{schedule:?}, {arch:?}");
                }
            }
        }
    }

    #[test]
    fn adding_zero_is_trusted_only_within_its_bounds() {
        assert!(adding_zero_keeps_weights(&[0.0, 1.0], &[-1e300], 1000));
        assert!(!adding_zero_keeps_weights(&[0.0, 1.0], &[-1e305], 1000));
        assert!(!adding_zero_keeps_weights(&[1e305], &[0.0], 1000));
        assert!(adding_zero_keeps_weights(&[0.5f32], &[0.0], 1_000_000));
        assert!(!adding_zero_keeps_weights(&[0.5f32], &[0.0], 100_000_000));
        assert!(!adding_zero_keeps_weights(&[-0.0f32], &[0.0], 10));
    }

    /// Values across the whole exponent range, subnormals, zeros of both signs included.
    pub(super) fn awkward(rng: &mut ChaCha8Rng) -> f64 {
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        match rng.random_range(0..6) {
            0 => sign * 0.0,
            1 => sign * f64::from_bits(rng.random_range(1..1u64 << 52)),
            2 => sign * f64::from_bits(rng.random_range(1u64 << 52..300u64 << 52)),
            3 => sign * f64::from_bits(rng.random_range(300u64 << 52..600u64 << 52)),
            _ => rng.random::<f64>(),
        }
    }

    #[test]
    fn leaving_out_tiny_terms_gives_the_same_distances_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (n, dim) = (37, 9);
        for round in 0..400 {
            let weights: Vec<f64> = (0..n * dim).map(|_| awkward(&mut rng)).collect();
            let y: Vec<f64> = (0..dim).map(|_| awkward(&mut rng).abs()).collect();
            let c: Vec<f64> = (0..dim)
                .map(|k| match (round + k) % 4 {
                    0 => 1.0,
                    1 => 1e6,
                    2 => 0.0,
                    _ => rng.random::<f64>() * 10.0,
                })
                .collect();
            let mut fast = vec![0.0; n];
            let mut plain = vec![0.0; n];
            distance_range(&weights, n, 0..n, &y, Weighted::new(&c), &mut fast);
            for (node, d) in plain.iter_mut().enumerate() {
                for k in 0..dim {
                    let e = weights[k * n + node] - y[k];
                    *d += c[k] * e * e;
                }
            }
            let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fast), bits(&plain), "weighted, round {round}");
            distance_range(&weights, n, 0..n, &y, Unweighted::new(), &mut fast);
            for (node, d) in plain.iter_mut().enumerate() {
                *d = 0.0;
                for k in 0..dim {
                    let e = weights[k * n + node] - y[k];
                    *d += e * e;
                }
            }
            assert_eq!(bits(&fast), bits(&plain), "plain, round {round}");
            // The fused terms of the Gaussian and bubble training: `fma(c e, e, sum)`.
            let fused = Weighted::new(&c).fused();
            distance_range(&weights, n, 0..n, &y, fused, &mut fast);
            for (node, d) in plain.iter_mut().enumerate() {
                *d = 0.0;
                for k in 0..dim {
                    let e = weights[k * n + node] - y[k];
                    *d = (c[k] * e).mul_add(e, *d);
                }
            }
            assert_eq!(bits(&fast), bits(&plain), "weighted fused, round {round}");
            distance_range(&weights, n, 0..n, &y, Unweighted::new().fused(), &mut fast);
            for (node, d) in plain.iter_mut().enumerate() {
                *d = 0.0;
                for k in 0..dim {
                    let e = weights[k * n + node] - y[k];
                    *d = e.mul_add(e, *d);
                }
            }
            assert_eq!(bits(&fast), bits(&plain), "plain fused, round {round}");
        }
    }

    /// Every instruction set this processor has, the baseline (the plain loops) first.
    #[cfg(target_arch = "x86_64")]
    pub(super) fn arches() -> Vec<pulp::Arch> {
        let mut all = vec![pulp::Arch::Scalar];
        all.extend(pulp::x86::V3::try_new().map(pulp::Arch::V3));
        all.extend(pulp::x86::V4::try_new().map(pulp::Arch::V4));
        all
    }

    /// Samples with many exact zeros and values near the subnormal range in half of the
    /// dimensions, so nodes decay towards 0 and the tiny-term rule is exercised.
    #[cfg(target_arch = "x86_64")]
    fn sparse_data<F: SomFloat>(samples: usize, dim: usize, seed: u64) -> Vec<F> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..samples * dim)
            .map(|i| {
                let v: f64 = rng.random();
                F::from_f64(match (i % dim) % 2 {
                    0 => v,
                    _ if v < 0.7 => 0.0,
                    _ => v * 1e-30,
                })
            })
            .collect()
    }

    /// The bits of maps trained under every instruction set, with the tiny-term rule and
    /// without, for one case.
    #[cfg(target_arch = "x86_64")]
    fn bits_per_arch<F: SomFloat>(
        (rows, cols, dim): (usize, usize, usize),
        steps: usize,
        schedule: &Schedule,
        weighted: bool,
    ) -> Vec<Vec<u64>> {
        let data = sparse_data::<F>(60, dim, 4);
        let c: Vec<F> = (0..dim)
            .map(|k| F::from_f64(0.5 + 0.25 * k as f64))
            .collect();
        let off = |t: Tiny<F>| Tiny { on: false, ..t };
        arches()
            .into_iter()
            .flat_map(|arch| [(arch, true), (arch, false)])
            .map(|(arch, rule)| {
                let mut som = Som::<F>::new(rows, cols, dim, 3).unwrap();
                let (w, u) = (Weighted::new(&c), Unweighted::new());
                match (weighted, rule) {
                    (true, true) => som.train_with(arch, &data, steps, schedule, 5, w),
                    (true, false) => {
                        let w: Weighted<F> = Weighted(&c, off(w.1));
                        som.train_with(arch, &data, steps, schedule, 5, w)
                    }
                    (false, true) => som.train_with(arch, &data, steps, schedule, 5, u),
                    (false, false) => {
                        let u: Unweighted<F> = Unweighted(off(u.0));
                        som.train_with(arch, &data, steps, schedule, 5, u)
                    }
                }
                som.to_node_major()
                    .iter()
                    .map(|w| w.to_f64().to_bits())
                    .collect()
            })
            .collect()
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn every_instruction_set_trains_the_same_bits() {
        let bubble = Schedule {
            learning_rate: 0.7,
            neighbourhood: Neighbourhood::Bubble { sigma: 2.5 },
            decay: Decay::Linear,
        };
        let gaussian = Schedule::minisom_gaussian(0.5, 3.0);
        // Map sizes that leave every kind of remainder: blocks of 4, 2 and 1 vectors, and
        // nodes for the plain loops; 1x1 has no vector at all.
        for shape in [(12, 12, 30), (5, 7, 13), (3, 11, 5), (1, 1, 3), (9, 13, 4)] {
            for (schedule, weighted) in [
                (Schedule::paper(), true),
                (Schedule::paper(), false),
                (gaussian, false),
                (bubble, true),
            ] {
                let what = format!("{shape:?} {schedule:?} weighted {weighted}");
                let all = bits_per_arch::<f64>(shape, 400, &schedule, weighted);
                assert!(all.iter().all(|b| *b == all[0]), "f64 {what}");
                let all = bits_per_arch::<f32>(shape, 400, &schedule, weighted);
                assert!(all.iter().all(|b| *b == all[0]), "f32 {what}");
            }
        }
    }

    /// The bits of a Moore training with the bounded search of the last phase and without,
    /// under every instruction set.
    #[cfg(target_arch = "x86_64")]
    fn bounded_and_plain_bits<F: SomFloat>(
        som: &Som<F>,
        data: &[F],
        steps: usize,
        c: Option<&[F]>,
    ) -> Vec<Vec<u64>> {
        arches()
            .into_iter()
            .flat_map(|arch| [(arch, true), (arch, false)])
            .map(|(arch, bounded)| {
                let mut som = som.clone();
                let schedule = Schedule::paper();
                match c {
                    Some(c) => {
                        let w = Weighted::new(c).tuned();
                        som.run(arch, data, steps, &schedule, 5, w, bounded);
                    }
                    None => {
                        let u = Unweighted::new().tuned();
                        som.run(arch, data, steps, &schedule, 5, u, bounded);
                    }
                }
                som.to_node_major()
                    .iter()
                    .map(|w| w.to_f64().to_bits())
                    .collect()
            })
            .collect()
    }

    /// Samples and maps made for ties: values on a coarse dyadic grid (distances are then
    /// exact and often equal), repeated samples and nodes that are copies of one another.
    #[cfg(target_arch = "x86_64")]
    fn tied<F: SomFloat>(rng: &mut ChaCha8Rng, len: usize, dim: usize, copies: usize) -> Vec<F> {
        let base: Vec<F> = (0..len.div_ceil(copies) * dim)
            .map(|_| F::from_f64(rng.random_range(0..4) as f64 / 4.0))
            .collect();
        (0..len * dim)
            .map(|i| base[(i / dim / copies) * dim + i % dim])
            .collect()
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_bounded_search_trains_the_same_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        for (rows, cols, dim, samples) in [(6, 7, 5, 40), (4, 4, 3, 12), (3, 11, 13, 30)] {
            let n = rows * cols;
            let steps = 12 * samples;
            let c: Vec<f64> = (0..dim).map(|k| [1.0, 0.5, 2.0, 0.0][k % 4]).collect();
            let c32: Vec<f32> = c.iter().map(|&v| v as f32).collect();
            let cases: Vec<(Som<f64>, Vec<f64>)> = vec![
                (
                    Som::new(rows, cols, dim, 3).unwrap(),
                    sparse_data(samples, dim, 4),
                ),
                (
                    Som::from_weights(rows, cols, dim, tied(&mut rng, n, dim, 3)).unwrap(),
                    tied(&mut rng, samples, dim, 2),
                ),
                (
                    Som::from_weights(rows, cols, dim, tied(&mut rng, n, dim, 1)).unwrap(),
                    tied(&mut rng, samples, dim, 1),
                ),
            ];
            for (case, (som, data)) in cases.iter().enumerate() {
                let what = format!("{rows}x{cols}x{dim}, case {case}");
                for weights in [None, Some(&c[..])] {
                    let all = bounded_and_plain_bits(som, data, steps, weights);
                    assert!(all.iter().all(|b| *b == all[0]), "f64 {what} {weights:?}");
                }
                let som32 = Som::<f32>::from_weights(
                    rows,
                    cols,
                    dim,
                    som.to_node_major().iter().map(|&w| w as f32).collect(),
                )
                .unwrap();
                let data32: Vec<f32> = data.iter().map(|&v| v as f32).collect();
                for weights in [None, Some(&c32[..])] {
                    let all = bounded_and_plain_bits(&som32, &data32, steps, weights);
                    assert!(all.iter().all(|b| *b == all[0]), "f32 {what} {weights:?}");
                }
            }
        }
    }

    /// [`bounded_search`] under one instruction set, against the plain distances, over a
    /// script of searches and moves.
    #[cfg(target_arch = "x86_64")]
    struct Script<'a> {
        /// Node-major.
        nodes: &'a [f64],
        n: usize,
        dim: usize,
        samples: &'a [f64],
        c: &'a [f64],
        seed: u64,
        /// Gains to move by, drawn from.
        gains: &'a [f64],
    }

    #[cfg(target_arch = "x86_64")]
    impl pulp::WithSimd for Script<'_> {
        /// Steps whose winner or smallest distance differed, out of the searches.
        type Output = (usize, usize);
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> (usize, usize) {
            let (n, dim) = (self.n, self.dim);
            let mut w = vec![0.0; n * dim];
            for (j, node) in self.nodes.chunks_exact(dim).enumerate() {
                for (k, &v) in node.iter().enumerate() {
                    w[k * n + j] = v;
                }
            }
            let count = self.samples.len() / dim;
            let sample = |s: usize| &self.samples[s * dim..(s + 1) * dim];
            let c = Weighted::new(self.c);
            let (c_sum, c_max) = c.factors(dim);
            let largest = w
                .iter()
                .chain(self.samples)
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let group = kernel::lanes::<S, f64>();
            let mut bounds =
                bounds::Bounds::new::<f64>(count, n, group, dim, c_sum, c_max, 2.0 * largest)
                    .unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
            let mut last = vec![usize::MAX; count];
            let (mut plain, mut dist) = (vec![0.0; n], vec![0.0; n]);
            let mut wrong = 0;
            let searches = 400;
            for _ in 0..searches {
                let s = rng.random_range(0..count);
                distance_range(&w, n, 0..n, sample(s), c, &mut plain);
                let small = kernel::any_small(sample(s), c);
                dist.fill(f64::NAN);
                let best = kernel::Least::none();
                let least = bounded_search(
                    simd,
                    &w,
                    n,
                    0..0,
                    s,
                    sample(s),
                    c,
                    small,
                    last[s],
                    &mut dist,
                    best,
                    &mut bounds,
                );
                let winner = least.winner(&dist);
                let min = plain.iter().copied().fold(f64::INFINITY, f64::min);
                if winner != argmin(&plain) || least.value.to_bits() != min.to_bits() {
                    wrong += 1;
                }
                last[s] = winner;
                // Move the winner, or another node, towards a sample, as a training step
                // does; `bounds` is told from the squared distance before the move.
                let j = if rng.random::<bool>() {
                    winner
                } else {
                    rng.random_range(0..n)
                };
                let x = sample(rng.random_range(0..count));
                let g = self.gains[rng.random_range(0..self.gains.len())];
                let mut d = vec![0.0; n];
                distance_range(&w, n, j..j + 1, x, c, &mut d);
                bounds.moved(j, g, d[j]);
                for (k, &xk) in x.iter().enumerate() {
                    let v = &mut w[k * n + j];
                    *v = update::<f64, Weighted<f64>>(*v, g, xk);
                }
            }
            (wrong, searches)
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_bounded_search_finds_the_plain_winner() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let gains = [0.0, 1e-12, 1e-6, 0.01, 0.15, 0.5, 1.0];
        for round in 0..60 {
            let (n, dim) = [(29, 5), (16, 13), (7, 2), (40, 1)][round % 4];
            let count = 1 + round % 9;
            let c: Vec<f64> = (0..dim)
                .map(|k| [1.0, 1e6, 0.0, 0.3, 1.0][(round + k) % 5])
                .collect();
            let (nodes, samples): (Vec<f64>, Vec<f64>) = match round % 3 {
                // Exact ties: grid values, copied nodes and samples.
                0 => (
                    tied(&mut rng, n, dim, 1 + round % 4),
                    tied(&mut rng, count, dim, 1),
                ),
                // Near ties: copies a few units in the last place apart, samples among them.
                1 => {
                    let base: Vec<f64> = (0..dim).map(|_| rng.random()).collect();
                    let near = |rng: &mut ChaCha8Rng| -> Vec<f64> {
                        base.iter()
                            .map(|&v| {
                                let ulps = rng.random_range(-3i64..=3);
                                f64::from_bits((v.to_bits() as i64 + ulps) as u64)
                            })
                            .collect()
                    };
                    let nodes = (0..n).flat_map(|_| near(&mut rng)).collect();
                    let samples = (0..count).flat_map(|_| near(&mut rng)).collect();
                    (nodes, samples)
                }
                // Values across the exponent range, subnormals included.
                _ => (
                    (0..n * dim).map(|_| awkward(&mut rng) * 0.5).collect(),
                    (0..count * dim).map(|_| awkward(&mut rng) * 0.5).collect(),
                ),
            };
            for arch in arches() {
                let op = Script {
                    nodes: &nodes,
                    n,
                    dim,
                    samples: &samples,
                    c: &c,
                    seed: round as u64,
                    gains: &gains,
                };
                let (wrong, searches) = arch.dispatch(op);
                assert_eq!(
                    wrong, 0,
                    "round {round}, {arch:?}: {wrong} of {searches} searches"
                );
            }
        }
    }

    #[test]
    fn f32_maps_train_like_f64_maps() {
        let data: Vec<f64> = vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let data32: Vec<f32> = data.iter().map(|&v| v as f32).collect();
        let mut a: Som<f64> = Som::new(3, 3, 2, 7).unwrap();
        let mut b: Som<f32> = Som::new(3, 3, 2, 7).unwrap();
        a.train_random(&data, 3000, &Schedule::paper(), 1).unwrap();
        b.train_random(&data32, 3000, &Schedule::paper(), 1)
            .unwrap();
        for (x, y) in a.to_node_major().iter().zip(b.to_node_major()) {
            assert!((x - y as f64).abs() < 1e-4);
        }
    }

    #[test]
    fn bad_training_input_is_an_error() {
        let mut som: Som = Som::new(2, 2, 3, 0).unwrap();
        assert!(
            som.train_random(&[1.0, 2.0], 10, &Schedule::paper(), 0)
                .is_err()
        );
        assert!(
            som.train_random(&[1.0, f64::NAN, 0.0], 10, &Schedule::paper(), 0)
                .is_err()
        );
        let bad = Schedule::minisom_gaussian(0.5, -1.0);
        assert!(som.train_random(&[0.0; 3], 10, &bad, 0).is_err());
        assert!(Som::<f64>::new(0, 3, 1, 0).is_err());
    }
}
