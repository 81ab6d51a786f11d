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
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(HsomeError::config(
                format!("{prefix}learning_rate"),
                format!("must be a finite number > 0, got {}", self.learning_rate),
            ));
        }
        match self.neighbourhood {
            Neighbourhood::Moore => {}
            Neighbourhood::Gaussian { sigma } | Neighbourhood::Bubble { sigma } => {
                if !(sigma.is_finite() && sigma > 0.0) {
                    return Err(HsomeError::config(
                        format!("{prefix}neighbourhood.sigma"),
                        format!("must be a finite number > 0, got {sigma}"),
                    ));
                }
            }
        }
        if let Decay::Exponential { time_constant } = self.decay
            && !(time_constant.is_finite() && time_constant > 0.0)
        {
            return Err(HsomeError::config(
                format!("{prefix}decay.time_constant"),
                format!("must be a finite number of steps > 0, got {time_constant}"),
            ));
        }
        Ok(())
    }
}

/// A rectangular Kohonen map with `rows * cols` nodes of dimension `dim`.
#[derive(Debug, Clone, PartialEq)]
pub struct Som {
    rows: usize,
    cols: usize,
    dim: usize,
    weights: Vec<f64>,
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

impl Som {
    /// A map with weights drawn uniformly from `[0, 1)` by ChaCha8 seeded with `seed`
    /// (the range the hierarchy scales its data to).
    pub fn new(rows: usize, cols: usize, dim: usize, seed: u64) -> Result<Som, HsomeError> {
        Self::check_shape(rows, cols, dim)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let weights = (0..rows * cols * dim)
            .map(|_| rng.random::<f64>())
            .collect();
        Ok(Som {
            rows,
            cols,
            dim,
            weights,
        })
    }

    /// A map with the given flat row-major weights (`node * dim + k`).
    pub fn from_weights(
        rows: usize,
        cols: usize,
        dim: usize,
        weights: Vec<f64>,
    ) -> Result<Som, HsomeError> {
        Self::check_shape(rows, cols, dim)?;
        if weights.len() != rows * cols * dim {
            return Err(HsomeError::Som(format!(
                "{rows}x{cols} map of dimension {dim} needs {} weights, got {}",
                rows * cols * dim,
                weights.len()
            )));
        }
        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
            return Err(HsomeError::Som(format!(
                "weight {} of node {} is not finite",
                i % dim,
                i / dim
            )));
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

    /// All weights, flat and row-major (`node * dim + k`).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The weight vector of one node.
    pub fn node(&self, node: usize) -> &[f64] {
        &self.weights[node * self.dim..(node + 1) * self.dim]
    }

    /// Best-matching unit of `x` by Euclidean distance; ties go to the lowest index.
    ///
    /// # Panics
    /// If `x.len() != self.dim()`.
    pub fn winner(&self, x: &[f64]) -> usize {
        assert_eq!(x.len(), self.dim, "sample dimension must match the map");
        bmu(&self.weights, self.dim, x, None)
    }

    /// Best-matching unit under the weighted distance `sum_k c_k (x_k - w_k)^2`.
    ///
    /// # Panics
    /// If `x` or `c` does not have length `self.dim()`.
    pub fn winner_weighted(&self, x: &[f64], c: &[f64]) -> usize {
        assert_eq!(x.len(), self.dim, "sample dimension must match the map");
        assert_eq!(c.len(), self.dim, "distance weights must match the map");
        bmu(&self.weights, self.dim, x, Some(c))
    }

    /// MiniSom's `train_random`: `steps` times, draw one row of `data` (flat, `n * dim`)
    /// uniformly at random (ChaCha8 seeded with `seed`), find its best-matching unit and apply
    /// Eq. 1 to every node with a non-zero neighbourhood value.
    pub fn train_random(
        &mut self,
        data: &[f64],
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
        data: &[f64],
        steps: usize,
        schedule: &Schedule,
        seed: u64,
        distance_weights: Option<&[f64]>,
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
        if data.iter().any(|v| !v.is_finite()) {
            return Err(HsomeError::Som("data contains a non-finite value".into()));
        }
        if let Some(c) = distance_weights
            && (c.len() != dim || c.iter().any(|w| !w.is_finite() || *w < 0.0))
        {
            return Err(HsomeError::Som(format!(
                "distance weights must be {dim} finite values >= 0"
            )));
        }
        let n_samples = data.len() / dim;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Separable neighbourhood factors, reused every step.
        let mut hr = vec![0.0; self.rows];
        let mut hc = vec![0.0; self.cols];
        for t in 0..steps {
            let s = rng.random_range(0..n_samples);
            let x = &data[s * dim..(s + 1) * dim];
            let win = bmu(&self.weights, dim, x, distance_weights);
            let f = schedule.decay.factor(t, steps);
            let lr = schedule.learning_rate * f;
            self.update(x, win, lr, f, schedule.neighbourhood, &mut hr, &mut hc);
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn update(
        &mut self,
        x: &[f64],
        win: usize,
        lr: f64,
        width_factor: f64,
        neighbourhood: Neighbourhood,
        hr: &mut [f64],
        hc: &mut [f64],
    ) {
        let (wr, wc) = (win / self.cols, win % self.cols);
        match neighbourhood {
            Neighbourhood::Moore => {
                let r = moore_range(lr);
                self.update_box(x, wr, wc, r, r, lr);
            }
            Neighbourhood::Bubble { sigma } => {
                // |d| < sigma on an integer lattice means |d| <= ceil(sigma) - 1; the winner
                // always stays inside.
                let s = sigma * width_factor;
                let reach = if s > 1.0 { s.ceil() as usize - 1 } else { 0 };
                self.update_box(x, wr, wc, reach, reach, lr);
            }
            Neighbourhood::Gaussian { sigma } => {
                let s = sigma * width_factor;
                if s <= 1e-12 {
                    self.update_box(x, wr, wc, 0, 0, lr);
                    return;
                }
                let inv = -1.0 / (2.0 * s * s);
                for (r, h) in hr.iter_mut().enumerate() {
                    let d = r as f64 - wr as f64;
                    *h = (d * d * inv).exp();
                }
                for (c, h) in hc.iter_mut().enumerate() {
                    let d = c as f64 - wc as f64;
                    *h = (d * d * inv).exp();
                }
                let dim = self.dim;
                let cols = self.cols;
                for (r, &hrow) in hr.iter().enumerate() {
                    let g_row = lr * hrow;
                    let row = &mut self.weights[r * cols * dim..(r + 1) * cols * dim];
                    for (node, &hcol) in row.chunks_exact_mut(dim).zip(hc.iter()) {
                        let g = g_row * hcol;
                        if g != 0.0 {
                            move_towards(node, x, g);
                        }
                    }
                }
            }
        }
    }

    /// Eq. 1 with `h = 1` on the box of half-extent `(rr, rc)` around `(wr, wc)`.
    fn update_box(&mut self, x: &[f64], wr: usize, wc: usize, rr: usize, rc: usize, lr: f64) {
        if lr == 0.0 {
            return;
        }
        let dim = self.dim;
        let r0 = wr.saturating_sub(rr);
        let r1 = (wr + rr).min(self.rows - 1);
        let c0 = wc.saturating_sub(rc);
        let c1 = (wc + rc).min(self.cols - 1);
        for r in r0..=r1 {
            let start = (r * self.cols + c0) * dim;
            let end = (r * self.cols + c1 + 1) * dim;
            for node in self.weights[start..end].chunks_exact_mut(dim) {
                move_towards(node, x, lr);
            }
        }
    }
}

/// `w += g (x - w)`.
#[inline(always)]
fn move_towards(w: &mut [f64], x: &[f64], g: f64) {
    for (wk, &xk) in w.iter_mut().zip(x) {
        *wk += g * (xk - *wk);
    }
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

#[inline(always)]
fn weighted_squared_distance(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(c)
        .map(|((x, y), w)| {
            let d = x - y;
            w * d * d
        })
        .sum()
}

/// Index of the node nearest to `x` (lowest index on ties).
#[inline]
fn bmu(weights: &[f64], dim: usize, x: &[f64], c: Option<&[f64]>) -> usize {
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    match c {
        None => {
            for (i, w) in weights.chunks_exact(dim).enumerate() {
                let d = squared_distance(w, x);
                if d < best_d {
                    best_d = d;
                    best = i;
                }
            }
        }
        Some(c) => {
            for (i, w) in weights.chunks_exact(dim).enumerate() {
                let d = weighted_squared_distance(w, x, c);
                if d < best_d {
                    best_d = d;
                    best = i;
                }
            }
        }
    }
    best
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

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

    #[test]
    fn moore_update_touches_only_the_box() {
        // 7x7 map, all weights 0, one sample at 1: with lr 0.9 (range 3) from the corner
        // winner, nodes within Chebyshev distance 3 move, others stay.
        let mut som = Som::from_weights(7, 7, 1, vec![0.0; 49]).unwrap();
        som.weights[0] = 0.5; // make node 0 the winner
        let mut hr = vec![0.0; 7];
        let mut hc = vec![0.0; 7];
        som.update(&[1.0], 0, 0.9, 1.0, Neighbourhood::Moore, &mut hr, &mut hc);
        for r in 0..7 {
            for c in 0..7 {
                let w = som.node(r * 7 + c)[0];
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
        let mut hr = vec![0.0; 3];
        let mut hc = vec![0.0; 4];
        let sigma = 1.5;
        som.update(
            &[1.0],
            5,
            0.5,
            1.0,
            Neighbourhood::Gaussian { sigma },
            &mut hr,
            &mut hc,
        );
        for i in 0..12 {
            let (r, c) = ((i / 4) as f64, (i % 4) as f64);
            let d2 = (r - 1.0).powi(2) + (c - 1.0).powi(2);
            let expected = 0.5 * (-d2 / (2.0 * sigma * sigma)).exp();
            assert!((som.node(i)[0] - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn training_is_deterministic_and_learns_the_data() {
        let data: Vec<f64> = vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let mut a = Som::new(3, 3, 2, 7).unwrap();
        let mut b = Som::new(3, 3, 2, 7).unwrap();
        a.train_random(&data, 5000, &Schedule::paper(), 1).unwrap();
        b.train_random(&data, 5000, &Schedule::paper(), 1).unwrap();
        assert_eq!(a, b);
        for x in data.chunks(2) {
            let w = a.node(a.winner(x));
            assert!(squared_distance(w, x) < 1e-6, "{x:?} not learned: {w:?}");
        }
    }

    #[test]
    fn bad_training_input_is_an_error() {
        let mut som = Som::new(2, 2, 3, 0).unwrap();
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
        assert!(Som::new(0, 3, 1, 0).is_err());
    }
}
