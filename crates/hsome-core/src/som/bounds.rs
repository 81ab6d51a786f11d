//! Cached lower bounds on the distances of the training samples to the nodes, for an exact
//! best-matching-unit search that skips nodes which cannot win
//! (docs/notebook/2026-12-17-perf-round-9-cached-bounds.md).
//!
//! In the last phase of the Moore schedule only the winner moves, by a small fraction of
//! its distance to the sample, and each of the few hundred samples is drawn again a few
//! hundred steps later: by then the map has barely moved. So for every sample `s` and node
//! `j` we keep `A[s][j] = L + M_j(then)`, where `L` is a lower bound on the distance (a
//! norm: the square root of the weighted squared distance the search uses) of `s` to `j`
//! when it was last computed exactly, and `M_j` is an upper bound on the sum of the norms
//! of node `j`'s moves since the cache was reset. By the triangle inequality
//! (`||x||_c = sqrt(sum_k c_k x_k^2)` is a seminorm for `c_k >= 0`),
//! `dist_now(s, j) >= dist_then(s, j) - ||w_j(now) - w_j(then)|| >= A[s][j] - M_j(now)`.
//! A node with `A[s][j] - M_j(now) > T`, where `T` is at least the norm that the best
//! squared distance found so far stands for, has a computed squared distance above that
//! best, so it is neither the smallest nor tied with it, and need not be computed.
//!
//! The search computes whole SIMD vectors of nodes (a group of `group` consecutive
//! nodes), so the table keeps one bound a group and sample, and the moves are counted a
//! group: `M_g` bounds the sum of the norms of all the moves of the group's nodes, and
//! `G[s][g] = min_j L_j + M_g(then)` over the group's nodes. A node's own moves since then
//! are at most `M_g(now) - M_g(then)`, so `dist_now(s, j) >= L_j - (M_g(now) - M_g(then))
//! >= G[s][g] - M_g(now)` for each of them. (In the last phase one node moves a step, so
//! the group's count is about its nodes' own.) A quarter of the table (a row of a 12x12 map
//! in `f64` under AVX2 is 36 values, 5 cache lines), and a check a group, not a node.
//!
//! **Rounding.** Every bound here is rounded so that it stays a bound. With `u` the unit
//! roundoff of the map's type `F` and `dim` dimensions, a squared distance `D` computed by
//! the kernels (each `e = w - y` rounded, `c e e` or `e e` rounded once or twice, the terms
//! added in order to a sum of non-negative numbers, each addition rounded; the tiny-term
//! rule gives the same bits) is `sum_k c_k e_k^2 (1 + t_k)` with `|t_k| <= (dim + 3) u /
//! (1 - (dim + 3) u) =: g`, plus, where a product underflows, at most `2 dim` absolute
//! errors of at most `(1 + c_max e_max) eta` each (`eta`: half the smallest subnormal of
//! `F`), which `alpha` bounds from above. So with `d` the exact norm,
//! `(1 - g) d^2 - alpha <= D <= (1 + g) d^2 + alpha`.
//! The bookkeeping itself is in `f64` (unit roundoff `v = 2^-53`), with every operation's
//! result kept normal (tiny values are replaced by a floor or by 0, whichever is safe) so
//! that each rounding is a relative error of at most `v`. The margin `rho` is at least
//! `4 (dim + 8) u + 2^-40`, far above `g` plus the dozen `v` of any formula below, and each
//! formula multiplies by `K = 1 + rho` (up) or `1 - rho` (down) where it must; the comments
//! at each say which way and why that suffices.

use pulp::Simd;

use super::SomFloat;
use super::kernel::Lanes;

/// Below this a bound is replaced by a safe value (0 for a lower bound, this for an upper
/// one), so that the formulas never see a subnormal number and every rounding is relative.
const FLOOR: f64 = 1e-150;

/// The cached lower bounds of a training run (allocated once a run, reset at the start of
/// each phase that uses them).
pub(super) struct Bounds {
    /// Nodes of a group (the search's SIMD vector).
    group: usize,
    /// Groups, `ceil(n / group)`.
    groups: usize,
    /// Nodes of the map.
    n: usize,
    /// `a[s * groups + g]`: the lower bound `G[s][g]` of the module's description (0: none
    /// yet).
    a: Vec<f64>,
    /// `m[g]`: `M_g`, the bound on the moves of group `g`'s nodes since the reset.
    m: Vec<f64>,
    /// `1 + rho`.
    up: f64,
    /// `1 - rho`.
    down: f64,
    /// The absolute error bound `alpha` of a computed squared distance.
    alpha: f64,
    /// An upper bound on the norm of a move's rounding errors (see [`Bounds::moved`]).
    slack: f64,
}

impl Bounds {
    /// Bounds for `samples` samples and `n` nodes of dimension `dim` in groups of `group`,
    /// with distance weights summing to at most `c_sum` and at most `c_max` each, and every
    /// weight and sample value at most `r` in magnitude throughout the run. `None` where
    /// the table would be too large for the caches to pay (more than 2^20 values, 8 MB).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new<F: SomFloat>(
        samples: usize,
        n: usize,
        group: usize,
        dim: usize,
        c_sum: f64,
        c_max: f64,
        r: f64,
    ) -> Option<Bounds> {
        let groups = n.div_ceil(group);
        let len = samples.checked_mul(groups)?;
        if len > 1 << 20 {
            return None;
        }
        let u = F::ROUNDOFF;
        let rho = 4.0 * (dim as f64 + 8.0) * u + 2f64.powi(-40);
        if rho > 1e-3 || !r.is_finite() {
            return None;
        }
        // Half the smallest subnormal of `F`: the absolute error of one underflowing
        // product (an addition whose result is subnormal is exact).
        let eta = 2f64.powi(F::MIN_EXP) * F::ROUNDOFF;
        // Each term `c e e` (two products) errs by at most `eta` in `c e` (then multiplied
        // by `|e| <= 2 r`) and `eta` in the last product: `(1 + 2 r) eta`, a `c_max` too
        // where `c e` is rounded before. Doubled, and `dim` terms.
        let alpha =
            (4.0 * dim as f64 * (1.0 + 2.0 * r) * (1.0 + c_max) * eta * (1.0 + rho)).max(FLOOR);
        // A move `w' = fl(w + fl(g fl(x - w)))` errs from `w + g (x - w)` by at most
        // `2 u |g (x - w)| + u |w'| + eta` in each dimension (`g <= 1`): the first part is
        // in [`Bounds::moved`]'s relative margin, the rest is at most `u r + eta`, a norm
        // of at most `sqrt(c_sum) (u r + eta)`.
        let slack = (c_sum.sqrt() * (u * r + eta) * (1.0 + rho) * (1.0 + rho)).max(FLOOR);
        Some(Bounds {
            group,
            groups,
            n,
            a: vec![0.0; len],
            m: vec![0.0; groups],
            up: 1.0 + rho,
            down: 1.0 - rho,
            alpha,
            slack,
        })
    }

    /// Forgets every bound and every move: from now on a node's moves are counted from 0.
    pub(super) fn reset(&mut self) {
        self.a.fill(0.0);
        self.m.fill(0.0);
    }

    /// Node `j` moved towards a sample with gain `g` (`0 <= g <= 1`, the gain as the map's
    /// type holds it), from a squared distance `d` (as the kernels computed it) to that
    /// sample: its group's `M_g` grows by at least the norm of the move.
    ///
    /// The move is `g (x - w)` rounded: its norm is at most `g (1 + u)^2 ||x - w|| +
    /// slack` (see [`Bounds::new`]), and `||x - w|| <= sqrt((d + alpha) / (1 - g_D))`.
    /// Each factor `up` covers one of `(1 + u)^2`, `1 / (1 - g_D)` (under the square root,
    /// hence twice), and the `f64` roundings of the products and the square root; the
    /// sum is rounded up with `next_up` (a sum rounded to nearest is below the next
    /// number up from it), so `M_g` never falls short of the moves' norms.
    #[inline(always)]
    pub(super) fn moved(&mut self, j: usize, g: f64, d: f64) {
        let norm = ((d + self.alpha) * self.up * self.up).sqrt() * self.up;
        let step = (g * norm * self.up + self.slack) * self.up;
        let m = &mut self.m[j / self.group];
        *m = (*m + step).next_up();
    }

    /// The norm `T` that a squared distance `best` stands for, rounded up: a node whose
    /// exact norm exceeds `T` has a computed squared distance `D >= (1 - g_D) T^2 - alpha >
    /// best`. `T >= sqrt((best + alpha) / (1 - g_D))`: `up` twice under the square root
    /// covers `1 / (1 - g_D)` and the roundings of the sum and the product, the last `up`
    /// the square root's and its own.
    #[inline(always)]
    pub(super) fn threshold(&self, best: f64) -> f64 {
        (((best + self.alpha) * self.up * self.up).sqrt() * self.up).max(FLOOR)
    }

    /// Nodes of a group.
    #[inline(always)]
    pub(super) fn group(&self) -> usize {
        self.group
    }

    /// Which groups of `range` (at most 64) may hold a node as near to sample `s` as `t`
    /// (a [`Bounds::threshold`]), that is, are not proven to be farther: bit `i` for group
    /// `range.start + i`. `G[s][g] > fl(fl(M_g + t) K)` proves `G[s][g] - M_g > t` (the sum
    /// `M_g + t` is at least `FLOOR`, so normal, and the two roundings lose at most `(1 -
    /// v)^2`, which `K = 1 + rho` more than makes up), and then `dist_now(s, j) >= G[s][g] -
    /// M_g > t` for every node `j` of the group. Infinite bounds prove nothing (and there is no NaN). A vector
    /// of groups at a time, and one by one only in a vector that has one.
    #[inline(always)]
    pub(super) fn near<S: Simd>(
        &self,
        simd: S,
        s: usize,
        range: std::ops::Range<usize>,
        t: f64,
    ) -> u64 {
        debug_assert!(range.len() <= 64);
        let row = s * self.groups;
        let a = &self.a[row + range.start..row + range.end];
        let m = &self.m[range];
        let up = self.up;
        let near = |i: usize| (m[i] + t) * up >= a[i];
        let l = lanes::<S>();
        let (tv, upv) = (f64::v_splat(simd, t), f64::v_splat(simd, up));
        let mut bits = 0u64;
        let mut i = 0;
        while i + l <= a.len() {
            let bound = f64::v_mul(simd, f64::v_add(simd, f64::v_load::<S>(&m[i..]), tv), upv);
            if f64::v_any(simd, f64::v_ge(simd, bound, f64::v_load::<S>(&a[i..]))) {
                for k in i..i + l {
                    bits |= u64::from(near(k)) << k;
                }
            }
            i += l;
        }
        for k in i..a.len() {
            bits |= u64::from(near(k)) << k;
        }
        bits
    }

    /// Sample `s`'s distances to the nodes of the groups `range` were computed exactly just
    /// now (the squared distances `dist`, indexed by node): each group's bound becomes `G =
    /// min_j L_j + M_g(now)`, rounded down.
    ///
    /// `L_j = fl(fl(sqrt(fl(fl(D_j - alpha) down))) down) <= sqrt((D_j - alpha) / (1 +
    /// g_D))`, the lower bound of the node's norm: each of the four roundings gains at most
    /// `(1 + v)`, and `down^{3/2} (1 + v)^3 <= (1 + g_D)^{-1/2}` since `3 rho >= g_D + 6 v`.
    /// Where `D_j - alpha` is below `FLOOR`, `L_j = 0`. The sum `L + M_g` rounded is at
    /// most `(L + M_g)(1 + v)`, times `down` rounded at most `(L + M_g)(1 + v)^2 down < L +
    /// M_g` (0 where it is below `FLOOR`, a sum that may have been exact and subnormal).
    /// Vectors of `f64` under `S`, then the rest one by one, the same operations.
    #[inline(always)]
    pub(super) fn refresh<S: Simd, F: SomFloat>(
        &mut self,
        simd: S,
        s: usize,
        range: std::ops::Range<usize>,
        dist: &[F],
    ) {
        let (alpha, down) = (self.alpha, self.down);
        let l = lanes::<S>();
        let zero = f64::v_splat(simd, 0.0);
        let (alpha_v, down_v) = (f64::v_splat(simd, alpha), f64::v_splat(simd, down));
        let floor = f64::v_splat(simd, FLOOR);
        for g in range {
            let dist = &dist[g * self.group..((g + 1) * self.group).min(self.n)];
            let mut least = f64::v_splat(simd, f64::INFINITY);
            let mut i = 0;
            while i + l <= dist.len() {
                let mut d = [0.0f64; MAX_LANES];
                for (o, &v) in d.iter_mut().zip(&dist[i..i + l]) {
                    *o = v.to_f64();
                }
                let e = f64::v_sub(simd, f64::v_load::<S>(&d), alpha_v);
                let root = f64::v_sqrt(simd, f64::v_mul(simd, e, down_v));
                let low = f64::v_mul(simd, root, down_v);
                let low = f64::v_select(simd, f64::v_ge(simd, e, floor), low, zero);
                least = f64::v_min(simd, least, low);
                i += l;
            }
            let mut least = f64::v_reduce_min(simd, least);
            for &d in &dist[i..] {
                let e = d.to_f64() - alpha;
                let low = if e >= FLOOR {
                    (e * down).sqrt() * down
                } else {
                    0.0
                };
                least = least.min(low);
            }
            let sum = least + self.m[g];
            self.a[s * self.groups + g] = if sum >= FLOOR { sum * down } else { 0.0 };
        }
    }
}

/// The most `f64` lanes of a vector (AVX-512).
const MAX_LANES: usize = 8;

/// `f64` lanes of a vector under `S`.
#[inline(always)]
fn lanes<S: Simd>() -> usize {
    f64::width::<S>().min(MAX_LANES)
}
