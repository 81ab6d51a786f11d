//! The training step's inner loops, register-blocked with explicit SIMD vectors.
//!
//! Weights are dimension-major (`k * n + node`). A block of nodes, [`BLOCK`] SIMD vectors
//! wide, keeps its gains and its distance sums in registers while it walks down all the
//! dimensions, so each weight is loaded and stored once and nothing else goes through
//! memory. (The per-dimension passes of [`super::fused_range`] load the gain and the sum
//! and store the sum again for every weight.) The arithmetic is exactly the scalar loops':
//! each weight goes through `w + g * (x - w)`, and each node's sum adds its dimensions'
//! terms in order, `k = 0, 1, ...`, starting from `+0`; Rust does not fuse a multiply and
//! an add or reorder a sum unless told to, so the results are bit for bit those of the
//! plain loops. The Gaussian and bubble neighbourhoods are told to
//! ([`super::DistanceWeights::FUSED`]): their update is `fma(g, x - w, w)` and their
//! terms `fma(e, e, sum)` (`fma(c e, e, sum)` weighted), here and in the plain loops alike
//! (`mul_add`, correctly rounded everywhere), so those too agree bit for bit.
//!
//! The vectors are `pulp`'s (`f64s`/`f32s` of the instruction set chosen at run time):
//! with them the accumulators are registers. An earlier version that kept 16 sums in a
//! plain array had LLVM put that array on the stack.

use pulp::Simd;

use super::{DistanceWeights, SomFloat, Tiny};

/// SIMD vectors the widest block of nodes spans: four independent chains of additions into
/// its sums (one chain would wait on the addition's latency) and the loop's bookkeeping
/// shared by four vectors. The end of a range runs a block of two, then of one, then the
/// plain loops node by node.
const BLOCK: usize = 4;

/// The `pulp` vector operations the kernels need, for `f64` and `f32`.
pub trait Lanes: Copy + Sized + 'static {
    /// A vector of this type for the instruction set `S`.
    type V<S: Simd>: Copy;
    /// A lane mask for `S`.
    type M<S: Simd>: Copy;
    /// Lanes of a vector.
    fn width<S: Simd>() -> usize;
    /// The first [`Lanes::width`] values of `src`.
    fn v_load<S: Simd>(src: &[Self]) -> Self::V<S>;
    /// Writes the vector into the first [`Lanes::width`] values of `dst`.
    fn v_store<S: Simd>(dst: &mut [Self], v: Self::V<S>);
    /// Every lane `v`.
    fn v_splat<S: Simd>(simd: S, v: Self) -> Self::V<S>;
    /// `a + b`.
    fn v_add<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S>;
    /// `a - b`.
    fn v_sub<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S>;
    /// `a * b`.
    fn v_mul<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S>;
    /// `a * b + c` rounded once (a fused multiply-add, correctly rounded on every
    /// instruction set: `pulp`'s scalar fallback calls a software `fma`).
    fn v_mul_add<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>, c: Self::V<S>) -> Self::V<S>;
    /// `sqrt(a)`, correctly rounded.
    fn v_sqrt<S: Simd>(simd: S, a: Self::V<S>) -> Self::V<S>;
    /// `|a|`.
    fn v_abs<S: Simd>(simd: S, a: Self::V<S>) -> Self::V<S>;
    /// The smaller of `a` and `b`, lane by lane.
    fn v_min<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S>;
    /// The smallest lane.
    fn v_reduce_min<S: Simd>(simd: S, a: Self::V<S>) -> Self;
    /// `a == b`.
    fn v_eq<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S>;
    /// `a < b`.
    fn v_lt<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S>;
    /// `a >= b`.
    fn v_ge<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S>;
    /// `a && b`, lane by lane.
    fn v_and<S: Simd>(simd: S, a: Self::M<S>, b: Self::M<S>) -> Self::M<S>;
    /// `a || b`, lane by lane.
    fn v_or<S: Simd>(simd: S, a: Self::M<S>, b: Self::M<S>) -> Self::M<S>;
    /// `if m { a } else { b }`, lane by lane.
    fn v_select<S: Simd>(simd: S, m: Self::M<S>, a: Self::V<S>, b: Self::V<S>) -> Self::V<S>;
    /// Whether any lane of `m` is set.
    fn v_any<S: Simd>(simd: S, m: Self::M<S>) -> bool;
}

macro_rules! lanes {
    ($t:ty, $v:ident, $m:ident, $lanes:ident, $split:ident, $split_mut:ident,
     $splat:ident, $add:ident, $sub:ident, $mul:ident, $mul_add:ident, $sqrt:ident,
     $abs:ident, $min:ident,
     $reduce_min:ident, $eq:ident, $lt:ident,
     $ge:ident, $and:ident, $or:ident, $select:ident, $first_true:ident) => {
        impl Lanes for $t {
            type V<S: Simd> = S::$v;
            type M<S: Simd> = S::$m;
            #[inline(always)]
            fn width<S: Simd>() -> usize {
                S::$lanes
            }
            #[inline(always)]
            fn v_load<S: Simd>(src: &[Self]) -> Self::V<S> {
                S::$split(&src[..S::$lanes]).0[0]
            }
            #[inline(always)]
            fn v_store<S: Simd>(dst: &mut [Self], v: Self::V<S>) {
                S::$split_mut(&mut dst[..S::$lanes]).0[0] = v;
            }
            #[inline(always)]
            fn v_splat<S: Simd>(simd: S, v: Self) -> Self::V<S> {
                simd.$splat(v)
            }
            #[inline(always)]
            fn v_add<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S> {
                simd.$add(a, b)
            }
            #[inline(always)]
            fn v_sub<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S> {
                simd.$sub(a, b)
            }
            #[inline(always)]
            fn v_mul<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S> {
                simd.$mul(a, b)
            }
            #[inline(always)]
            fn v_mul_add<S: Simd>(
                simd: S,
                a: Self::V<S>,
                b: Self::V<S>,
                c: Self::V<S>,
            ) -> Self::V<S> {
                simd.$mul_add(a, b, c)
            }
            #[inline(always)]
            fn v_sqrt<S: Simd>(simd: S, a: Self::V<S>) -> Self::V<S> {
                simd.$sqrt(a)
            }
            #[inline(always)]
            fn v_abs<S: Simd>(simd: S, a: Self::V<S>) -> Self::V<S> {
                simd.$abs(a)
            }
            #[inline(always)]
            fn v_min<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::V<S> {
                simd.$min(a, b)
            }
            #[inline(always)]
            fn v_reduce_min<S: Simd>(simd: S, a: Self::V<S>) -> Self {
                simd.$reduce_min(a)
            }
            #[inline(always)]
            fn v_eq<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S> {
                simd.$eq(a, b)
            }
            #[inline(always)]
            fn v_lt<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S> {
                simd.$lt(a, b)
            }
            #[inline(always)]
            fn v_ge<S: Simd>(simd: S, a: Self::V<S>, b: Self::V<S>) -> Self::M<S> {
                simd.$ge(a, b)
            }
            #[inline(always)]
            fn v_and<S: Simd>(simd: S, a: Self::M<S>, b: Self::M<S>) -> Self::M<S> {
                simd.$and(a, b)
            }
            #[inline(always)]
            fn v_or<S: Simd>(simd: S, a: Self::M<S>, b: Self::M<S>) -> Self::M<S> {
                simd.$or(a, b)
            }
            #[inline(always)]
            fn v_select<S: Simd>(
                simd: S,
                m: Self::M<S>,
                a: Self::V<S>,
                b: Self::V<S>,
            ) -> Self::V<S> {
                simd.$select(m, a, b)
            }
            #[inline(always)]
            fn v_any<S: Simd>(simd: S, m: Self::M<S>) -> bool {
                simd.$first_true(m) < S::$lanes
            }
        }
    };
}

lanes!(
    f64,
    f64s,
    m64s,
    F64_LANES,
    as_simd_f64s,
    as_mut_simd_f64s,
    splat_f64s,
    add_f64s,
    sub_f64s,
    mul_f64s,
    mul_add_f64s,
    sqrt_f64s,
    abs_f64s,
    min_f64s,
    reduce_min_f64s,
    equal_f64s,
    less_than_f64s,
    greater_than_or_equal_f64s,
    and_m64s,
    or_m64s,
    select_f64s,
    first_true_m64s
);
lanes!(
    f32,
    f32s,
    m32s,
    F32_LANES,
    as_simd_f32s,
    as_mut_simd_f32s,
    splat_f32s,
    add_f32s,
    sub_f32s,
    mul_f32s,
    mul_add_f32s,
    sqrt_f32s,
    abs_f32s,
    min_f32s,
    reduce_min_f32s,
    equal_f32s,
    less_than_f32s,
    greater_than_or_equal_f32s,
    and_m32s,
    or_m32s,
    select_f32s,
    first_true_m32s
);

/// Nodes a vector holds under `S` (1 where the plain loops run): the kernels' ranges are
/// best aligned to this, so that no node is left to the plain loops but at the map's end.
#[inline(always)]
pub(super) fn lanes<S: Simd, F: SomFloat>() -> usize {
    if S::IS_SCALAR { 1 } else { F::width::<S>() }
}

/// A kernel over blocks of `B` vectors of nodes from `start`, with or without the tiny-term
/// rule.
trait Blocks {
    fn block<const B: usize, const TINY: bool>(&mut self, start: usize);
}

/// Runs `op` over `range` in blocks of [`BLOCK`], then 2, then 1 vectors of `l` nodes;
/// returns where the blocks end (the rest is less than a vector).
#[inline(always)]
fn ladder<O: Blocks>(op: &mut O, range: std::ops::Range<usize>, l: usize, tiny: bool) -> usize {
    // Plain functions and loops throughout, no closures: a closure would not inherit the
    // instruction set the kernel is compiled for.
    #[inline(always)]
    fn one<O: Blocks, const B: usize>(op: &mut O, start: usize, tiny: bool) {
        if tiny {
            op.block::<B, true>(start);
        } else {
            op.block::<B, false>(start);
        }
    }
    let mut start = range.start;
    while start + BLOCK * l <= range.end {
        one::<O, BLOCK>(op, start, tiny);
        start += BLOCK * l;
    }
    if start + 2 * l <= range.end {
        one::<O, 2>(op, start, tiny);
        start += 2 * l;
    }
    if start + l <= range.end {
        one::<O, 1>(op, start, tiny);
        start += l;
    }
    start
}

/// [`Tiny::squash`], lane by lane, in fewer operations: `|e| < bound || (|e| < wide &&
/// sum >= floor)` is `|e| < threshold` with `threshold = wide` where `sum >= floor` and
/// `bound` elsewhere, because `bound <= wide`.
#[inline(always)]
fn squash<S: Simd, F: SomFloat>(simd: S, tiny: Tiny<F>, e: F::V<S>, sum: F::V<S>) -> F::V<S> {
    let threshold = F::v_select(
        simd,
        F::v_ge(simd, sum, F::v_splat(simd, tiny.floor)),
        F::v_splat(simd, tiny.wide),
        F::v_splat(simd, tiny.bound),
    );
    // Kept where `|e| >= threshold` (no NaN here) rather than cleared where `|e| <
    // threshold`: the select is then a zero-masked move with no negated mask.
    let kept = F::v_ge(simd, F::v_abs(simd, e), threshold);
    F::v_select(simd, kept, e, F::v_splat(simd, F::default()))
}

/// [`squash`] where every sum of the block is at least `floor`: the threshold is `wide`.
#[inline(always)]
fn squash_wide<S: Simd, F: SomFloat>(simd: S, tiny: Tiny<F>, e: F::V<S>) -> F::V<S> {
    let kept = F::v_ge(simd, F::v_abs(simd, e), F::v_splat(simd, tiny.wide));
    F::v_select(simd, kept, e, F::v_splat(simd, F::default()))
}

/// Whether every lane of the block's sums is at least the tiny-term rule's `floor`. A sum
/// only grows (its terms are `>= 0`), so once this holds it holds for the rest of the
/// block's dimensions, and [`squash_wide`] does: two operations a vector fewer than
/// [`squash`]. It almost always holds after the first dimension that is not exactly matched.
#[inline(always)]
fn sums_reach_floor<S: Simd, F: SomFloat, const B: usize>(
    simd: S,
    tiny: Tiny<F>,
    sum: &[F::V<S>; B],
) -> bool {
    let mut least = sum[0];
    for &s in &sum[1..] {
        least = F::v_min(simd, least, s);
    }
    F::v_reduce_min(simd, least) >= tiny.floor
}

/// One dimension of a block's loop: `c_k` and `y_k` as vectors, and whether `y_k` is small
/// enough for the tiny-term rule (only looked at when some dimension of `y` is).
#[derive(Clone, Copy)]
struct Dimension<V> {
    ck: V,
    yk: V,
    small: bool,
    /// Every sum of the block is at least the tiny-term rule's floor (see
    /// [`sums_reach_floor`]); only set where `small` is.
    floor_reached: bool,
}

impl<V: Copy> Dimension<V> {
    #[inline(always)]
    fn new<S: Simd, F: SomFloat<V<S> = V>, W: DistanceWeights<F>, const TINY: bool>(
        simd: S,
        c: W,
        k: usize,
        yk: F,
    ) -> Dimension<V> {
        Dimension {
            ck: F::v_splat(simd, c.get(k)),
            yk: F::v_splat(simd, yk),
            small: TINY && c.small(yk),
            floor_reached: false,
        }
    }
}

/// `sum + c_k (w - y_k)^2` (rounded as [`DistanceWeights::accumulate`] says), with the
/// tiny-term rule where `y_k` is small.
#[inline(always)]
fn add_term<S: Simd, F: SomFloat, W: DistanceWeights<F>>(
    simd: S,
    c: W,
    dim: Dimension<F::V<S>>,
    w: F::V<S>,
    sum: F::V<S>,
) -> F::V<S> {
    let mut e = F::v_sub(simd, w, dim.yk);
    if dim.small {
        e = if dim.floor_reached {
            squash_wide(simd, c.tiny(), e)
        } else {
            squash(simd, c.tiny(), e, sum)
        };
    }
    c.accumulate_v(simd, dim.ck, e, sum)
}

/// Whether any dimension of `y` needs the tiny-term rule. Most samples have none, and then
/// the blocks' loops are compiled without the check.
#[inline(always)]
pub(super) fn any_small<F: SomFloat, W: DistanceWeights<F>>(y: &[F], c: W) -> bool {
    c.tiny().on() && y.iter().fold(false, |any, &v| any | c.small(v))
}

/// [`super::distance_range`] for the nodes of `range`, blocked, for a search of the
/// smallest distance: `best` is a distance some node already has (`+inf` if none), and a
/// block whose every partial sum exceeds it stops early and leaves `dist` as it was for
/// its nodes (the winner is looked for only in the block [`Least`] names). A sum only grows (its terms are `>= 0`), so such a node's distance is above `best` and
/// it cannot be the first smallest; every other node gets its exact distance, so the
/// smallest value and its first position are those of the full distances. `best` is
/// lowered to the smallest distance of the nodes that got their full distance, so, if it
/// was no smaller than the smallest distance of `range`, it is that distance (with its
/// first block, [`Least`]). Without `PRUNE` every node gets its full distance. `small`
/// is [`any_small`] of `y`, computed once a sample by the caller.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn distance<S: Simd, F: SomFloat, W: DistanceWeights<F>, const PRUNE: bool>(
    simd: S,
    weights: &[F],
    n: usize,
    range: std::ops::Range<usize>,
    y: &[F],
    c: W,
    small: bool,
    dist: &mut [F],
    best: &mut Least<F>,
) {
    if S::IS_SCALAR {
        super::distance_range(weights, n, range.clone(), y, c, dist);
        best.offer_each(dist, range);
        return;
    }
    let end = range.end;
    let mut op = Distance::<S, F, W, PRUNE> {
        simd,
        weights,
        n,
        y,
        c,
        dist: &mut *dist,
        best: *best,
    };
    let start = ladder(&mut op, range, F::width::<S>(), small);
    *best = op.best;
    if start < end {
        super::distance_range(weights, n, start..end, y, c, dist);
        best.offer_each(dist, start..end);
    }
}

/// The smallest distance found so far and the first node of the earliest block (or lone
/// node) that holds it. The blocks are searched in any order (the box first), so a tie
/// goes to the lower start; a pruned block's partial sums exceed the smallest distance,
/// never equal it. The winner is then the first position of the value from `start`, a
/// scan of one block rather than of the whole map (about 6 % of a Moore step).
#[derive(Clone, Copy, Debug)]
pub(super) struct Least<F> {
    pub(super) value: F,
    start: usize,
}

impl<F: SomFloat> Least<F> {
    /// No distance yet.
    #[inline(always)]
    pub(super) fn none() -> Least<F> {
        Least {
            value: F::from_f64(f64::INFINITY),
            start: usize::MAX,
        }
    }

    /// `value`, the smallest distance of the block or node from `start`.
    #[inline(always)]
    pub(super) fn offer(&mut self, value: F, start: usize) {
        if value < self.value || (value == self.value && start < self.start) {
            *self = Least { value, start };
        }
    }

    /// Every node of `range` (the plain loops' nodes), one by one.
    #[inline(always)]
    fn offer_each(&mut self, dist: &[F], range: std::ops::Range<usize>) {
        for i in range {
            self.offer(dist[i], i);
        }
    }

    /// The first node whose distance is the smallest (`dist` as the kernels left it).
    #[inline(always)]
    pub(super) fn winner(&self, dist: &[F]) -> usize {
        if self.start < dist.len() {
            self.start + super::first_of(&dist[self.start..], self.value)
        } else {
            super::first_of(dist, self.value)
        }
    }
}

/// [`distance`]'s blocks.
struct Distance<'a, S, F, W, const PRUNE: bool> {
    simd: S,
    weights: &'a [F],
    n: usize,
    y: &'a [F],
    c: W,
    dist: &'a mut [F],
    best: Least<F>,
}

impl<S: Simd, F: SomFloat, W: DistanceWeights<F>, const PRUNE: bool> Blocks
    for Distance<'_, S, F, W, PRUNE>
{
    #[inline(always)]
    fn block<const B: usize, const TINY: bool>(&mut self, start: usize) {
        let Distance {
            simd,
            weights,
            n,
            y,
            c,
            best,
            ..
        } = *self;
        if let Some(least) = distance_block::<S, F, W, B, TINY, PRUNE>(
            simd, weights, n, start, y, c, self.dist, best.value,
        ) {
            self.best.offer(least, start);
        }
    }
}

/// The smallest lane of a block's sums.
#[inline(always)]
fn sums_min<S: Simd, F: SomFloat, const B: usize>(simd: S, sum: &[F::V<S>; B]) -> F {
    let mut least = sum[0];
    for &s in &sum[1..] {
        least = F::v_min(simd, least, s);
    }
    F::v_reduce_min(simd, least)
}

/// Whether any lane of a block's sums is at most `best`: the lanes' minimum compared as a
/// vector, one mask test, rather than reduced to one value first (a chain of shuffles and
/// minima the pruned search waits on at every look).
#[inline(always)]
fn any_at_most<S: Simd, F: SomFloat, const B: usize>(simd: S, sum: &[F::V<S>; B], best: F) -> bool {
    let mut least = sum[0];
    for &s in &sum[1..] {
        least = F::v_min(simd, least, s);
    }
    F::v_any(simd, F::v_ge(simd, F::v_splat(simd, best), least))
}

/// Dimensions between two looks at whether a block can stop early (see [`distance`]): a
/// look costs a reduction of the block's sums, about a dimension's arithmetic.
const PRUNE_EVERY: usize = 2;

/// The sums of the `B * width` nodes from `start`, over all dimensions, or partial sums that
/// all exceed `best` (see [`distance`]); returns the block's smallest distance, or `None`
/// where it stopped early.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn distance_block<
    S: Simd,
    F: SomFloat,
    W: DistanceWeights<F>,
    const B: usize,
    const TINY: bool,
    const PRUNE: bool,
>(
    simd: S,
    weights: &[F],
    n: usize,
    start: usize,
    y: &[F],
    c: W,
    dist: &mut [F],
    best: F,
) -> Option<F> {
    let l = F::width::<S>();
    let mut sum = [F::v_splat(simd, F::default()); B];
    let mut floor_reached = false;
    for (k, &yk) in y.iter().enumerate() {
        if PRUNE && k > 0 && k % PRUNE_EVERY == 0 && !any_at_most::<S, F, B>(simd, &sum, best) {
            // No node of the block can be the winner, and the winner is looked for only
            // in the block that holds the smallest distance (`Least`): its partial sums
            // need not be stored.
            return None;
        }
        let mut dim = Dimension::new::<S, F, W, TINY>(simd, c, k, yk);
        if dim.small && !floor_reached {
            floor_reached = sums_reach_floor(simd, c.tiny(), &sum);
        }
        dim.floor_reached = floor_reached;
        let row = &weights[k * n + start..k * n + start + B * l];
        for (i, s) in sum.iter_mut().enumerate() {
            let w = F::v_load::<S>(&row[i * l..]);
            *s = add_term(simd, c, dim, w, *s);
        }
    }
    for (i, s) in sum.into_iter().enumerate() {
        F::v_store::<S>(&mut dist[start + i * l..], s);
    }
    Some(sums_min::<S, F, B>(simd, &sum))
}

/// [`super::fused_range`] for the nodes of `range`, blocked; returns their smallest
/// distance and its first block ([`Least`]; `+inf` for no node), taken block by block from
/// the sums in registers: a pass over `dist` afterwards is a chain of dependent compares,
/// a tenth of a Moore step. `small` is [`any_small`] of `y`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn fused<S: Simd, F: SomFloat, W: DistanceWeights<F>, const SKIP_ZERO: bool>(
    simd: S,
    weights: &mut [F],
    n: usize,
    range: std::ops::Range<usize>,
    x: &[F],
    gain: &[F],
    y: &[F],
    c: W,
    small: bool,
    dist: &mut [F],
) -> Least<F> {
    let mut least = Least::none();
    if S::IS_SCALAR {
        super::fused_range::<F, W, SKIP_ZERO>(weights, n, range.clone(), x, gain, y, c, dist);
        least.offer_each(dist, range);
        return least;
    }
    let end = range.end;
    let mut op = Fused::<S, F, W, SKIP_ZERO> {
        simd,
        weights: &mut *weights,
        n,
        nodes: Nodes {
            start: 0,
            gain,
            x,
            y,
        },
        c,
        dist: &mut *dist,
        best: least,
    };
    let start = ladder(&mut op, range, F::width::<S>(), small);
    let mut best = op.best;
    if start < end {
        super::fused_range::<F, W, SKIP_ZERO>(weights, n, start..end, x, gain, y, c, dist);
        best.offer_each(dist, start..end);
    }
    best
}

/// [`fused`]'s blocks.
struct Fused<'a, S, F, W, const SKIP_ZERO: bool> {
    simd: S,
    weights: &'a mut [F],
    n: usize,
    nodes: Nodes<'a, F>,
    c: W,
    dist: &'a mut [F],
    /// The smallest distance of the blocks so far.
    best: Least<F>,
}

impl<S: Simd, F: SomFloat, W: DistanceWeights<F>, const SKIP_ZERO: bool> Blocks
    for Fused<'_, S, F, W, SKIP_ZERO>
{
    #[inline(always)]
    fn block<const B: usize, const TINY: bool>(&mut self, start: usize) {
        let nodes = Nodes {
            start,
            ..self.nodes
        };
        let (simd, n, c) = (self.simd, self.n, self.c);
        let least =
            fused_block::<S, F, W, SKIP_ZERO, B, TINY>(simd, self.weights, n, nodes, c, self.dist);
        self.best.offer(least, start);
    }
}

/// What a fused block reads: its first node, the gains, the sample `x` it moves towards and
/// the next sample `y` it measures against.
#[derive(Clone, Copy)]
struct Nodes<'a, F> {
    start: usize,
    gain: &'a [F],
    x: &'a [F],
    y: &'a [F],
}

/// Eq. 1 and the sums of the `B * width` nodes from `nodes.start`, over all dimensions;
/// returns the smallest sum.
#[inline(always)]
fn fused_block<
    S: Simd,
    F: SomFloat,
    W: DistanceWeights<F>,
    const SKIP_ZERO: bool,
    const B: usize,
    const TINY: bool,
>(
    simd: S,
    weights: &mut [F],
    n: usize,
    nodes: Nodes<'_, F>,
    c: W,
    dist: &mut [F],
) -> F {
    let l = F::width::<S>();
    let start = nodes.start;
    let zero = F::v_splat(simd, F::default());
    // Plain loops, not `array::from_fn`: a closure would not inherit the instruction set.
    let mut gain = [zero; B];
    for (i, g) in gain.iter_mut().enumerate() {
        *g = F::v_load::<S>(&nodes.gain[start + i * l..]);
    }
    // With SKIP_ZERO a node of gain 0 keeps its weight exactly (`w + 0` would turn -0 into
    // +0). Gains are never negative, so `g != 0` is `0 < g`: a mask of the nodes that move,
    // not of those that stay, leaves the loop no mask to negate.
    let mut moves = [F::v_eq(simd, zero, zero); B];
    for (m, &g) in moves.iter_mut().zip(&gain) {
        *m = F::v_lt(simd, zero, g);
    }
    let neg_zero = F::v_splat(simd, F::from_f64(-0.0));
    let neg_one = F::v_splat(simd, F::from_f64(-1.0));
    let mut sum = [zero; B];
    let mut floor_reached = false;
    for (k, (&xk, &yk)) in nodes.x.iter().zip(nodes.y).enumerate() {
        let mut dim = Dimension::new::<S, F, W, TINY>(simd, c, k, yk);
        if dim.small && !floor_reached {
            floor_reached = sums_reach_floor(simd, c.tiny(), &sum);
        }
        dim.floor_reached = floor_reached;
        let xv = F::v_splat(simd, xk);
        let row = &mut weights[k * n + start..k * n + start + B * l];
        for i in 0..B {
            let slot = &mut row[i * l..];
            let w = F::v_load::<S>(slot);
            let w = if W::FUSED {
                // `fma(g, x - w, w)`, one rounding (see `DistanceWeights::FUSED`). A node
                // that stays (gain +0) takes `fma(+0, -1, w)`, `w + (-0)`: exactly `w`.
                let d = F::v_sub(simd, xv, w);
                let d = if SKIP_ZERO {
                    F::v_select(simd, moves[i], d, neg_one)
                } else {
                    d
                };
                F::v_mul_add(simd, gain[i], d, w)
            } else {
                let step = F::v_mul(simd, gain[i], F::v_sub(simd, xv, w));
                // A node that stays adds -0, which leaves every weight exactly as it is (-0
                // included). Selecting between the moved and the old weight instead made
                // LLVM store through a mask (`vmaskmovpd`), which is slow on AMD processors
                // (Zen 1: a third of the tapping hierarchy's training).
                let step = if SKIP_ZERO {
                    F::v_select(simd, moves[i], step, neg_zero)
                } else {
                    step
                };
                F::v_add(simd, w, step)
            };
            F::v_store::<S>(slot, w);
            sum[i] = add_term(simd, c, dim, w, sum[i]);
        }
    }
    let least = sums_min::<S, F, B>(simd, &sum);
    for (i, s) in sum.into_iter().enumerate() {
        F::v_store::<S>(&mut dist[start + i * l..], s);
    }
    least
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::tests::{arches, awkward};
    use super::super::{DistanceWeights, Weighted, distance_range};

    /// [`super::distance`] under one instruction set, rounding twice or (`fused`) once.
    struct Distances<'a> {
        weights: &'a [f64],
        n: usize,
        y: &'a [f64],
        c: &'a [f64],
        fused: bool,
    }

    impl pulp::WithSimd for Distances<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<f64> {
            let mut dist = vec![f64::NAN; self.n];
            let c = Weighted::new(self.c);
            let mut best = super::Least::none();
            let (w, n, y) = (self.weights, self.n, self.y);
            let small = super::any_small(y, c);
            let d = &mut dist;
            if self.fused {
                let c = c.fused();
                super::distance::<S, f64, _, false>(simd, w, n, 0..n, y, c, small, d, &mut best);
            } else {
                super::distance::<S, f64, _, false>(simd, w, n, 0..n, y, c, small, d, &mut best);
            }
            dist
        }
    }

    /// [`super::distance`] under one instruction set, with a bound to stop at.
    struct Pruned<'a> {
        weights: &'a [f64],
        n: usize,
        y: &'a [f64],
        best: f64,
    }

    impl pulp::WithSimd for Pruned<'_> {
        type Output = (Vec<f64>, f64, usize);
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> (Vec<f64>, f64, usize) {
            let mut dist = vec![f64::NAN; self.n];
            // A bound some node beyond the map holds, as the hint's distance is.
            let mut best = super::Least::none();
            best.offer(self.best, self.n);
            let c = super::super::Unweighted::new();
            let (w, n, y) = (self.weights, self.n, self.y);
            let small = super::any_small(y, c);
            let d = &mut dist;
            super::distance::<S, f64, _, true>(simd, w, n, 0..n, y, c, small, d, &mut best);
            let winner = best.winner(&dist);
            (dist, best.value, winner)
        }
    }

    #[test]
    fn a_search_that_stops_early_finds_the_same_best_matching_unit() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (n, dim) = (59, 13);
        for round in 0..200 {
            let weights: Vec<f64> = (0..n * dim).map(|_| rng.random::<f64>()).collect();
            let y: Vec<f64> = (0..dim).map(|_| rng.random::<f64>()).collect();
            let mut plain = vec![0.0; n];
            let c = super::super::Unweighted::new();
            distance_range(&weights, n, 0..n, &y, c, &mut plain);
            let least = plain.iter().copied().fold(f64::INFINITY, f64::min);
            // Bounds from the nearest node's own distance (ties) to far above it.
            let given = [least, plain[round % n], 1.5 * least, f64::INFINITY][round % 4];
            for arch in arches() {
                let op = Pruned {
                    weights: &weights,
                    n,
                    y: &y,
                    best: given.max(least),
                };
                let (fast, best, winner) = arch.dispatch(op);
                assert!(least <= best && best <= given.max(least), "round {round}");
                assert_eq!(best, least, "round {round}");
                assert_eq!(winner, super::super::argmin(&plain), "round {round}");
                for (node, (&f, &p)) in fast.iter().zip(&plain).enumerate() {
                    // A block that stopped early leaves its nodes' values as they were.
                    assert!(
                        f.to_bits() == p.to_bits() || (f.is_nan() && p > least),
                        "round {round}, node {node}, {arch:?}: {f} against {p}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_vector_tiny_term_rule_gives_the_plain_sums_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        // 8 * 7 + 3 nodes: blocks of 4, 2 and 1 vectors of 8 and plain nodes under AVX-512.
        let (n, dim) = (59, 9);
        for round in 0..300 {
            let weights: Vec<f64> = (0..n * dim).map(|_| awkward(&mut rng)).collect();
            let y: Vec<f64> = (0..dim)
                .map(|k| {
                    if k % 2 == 0 {
                        0.0
                    } else {
                        awkward(&mut rng).abs()
                    }
                })
                .collect();
            let c: Vec<f64> = (0..dim)
                .map(|k| [1.0, 1e6, 0.0, 0.3][(round + k) % 4])
                .collect();
            let mut plain = vec![0.0; n];
            let mut plain_fused = vec![0.0; n];
            distance_range(&weights, n, 0..n, &y, Weighted::new(&c), &mut plain);
            let fused = Weighted::new(&c).fused();
            distance_range(&weights, n, 0..n, &y, fused, &mut plain_fused);
            for arch in arches() {
                for (fused, plain) in [(false, &plain), (true, &plain_fused)] {
                    let op = Distances {
                        weights: &weights,
                        n,
                        y: &y,
                        c: &c,
                        fused,
                    };
                    let fast = arch.dispatch(op);
                    let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                    let what = format!("round {round}, {arch:?}, fused {fused}");
                    assert_eq!(bits(&fast), bits(plain), "{what}");
                }
            }
        }
    }
}
