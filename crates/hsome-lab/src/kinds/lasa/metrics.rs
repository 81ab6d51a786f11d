//! How a reproduction is scored against the held-out demonstration: one implementation for
//! every method, HSOME's and the peers' alike. Both paths are sampled at the demonstration's
//! own instants, so they have the same length.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

/// The scores of one reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Scores {
    /// Time-aligned root mean square error: the square root of the mean, over samples, of
    /// the squared distance between the two paths at the same instant.
    pub rmse: f64,
    /// Dynamic time warping distance: the sum of Euclidean distances along the optimal
    /// warping path (steps (1,0), (0,1), (1,1), no window), the learning-from-demonstration
    /// convention; libraries that take the square root of a sum of squares report less.
    pub dtw: f64,
    /// Swept error area (Khansari-Zadeh & Billard): the sum over consecutive instants t, t+1
    /// of the area of the quadrilateral reproduction(t), reproduction(t+1),
    /// demonstration(t+1), demonstration(t).
    pub sea: f64,
    /// The reproduction's final distance to the goal.
    pub goal_error: f64,
    /// Whether that is within the tolerance.
    pub reached: bool,
}

/// Scores `path` against `demo` for the goal `goal` within `tolerance`.
pub(crate) fn score(
    path: &[[f64; 2]],
    demo: &[[f64; 2]],
    goal: [f64; 2],
    tolerance: f64,
) -> Result<Scores> {
    if path.len() != demo.len() || path.is_empty() {
        bail!(
            "a reproduction of {} samples cannot be scored against a demonstration of {}",
            path.len(),
            demo.len()
        );
    }
    if let Some(t) = path
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        bail!("the reproduction's sample {t} is not finite: {:?}", path[t]);
    }
    let goal_error = path.last().map_or(f64::NAN, |p| distance(*p, goal));
    Ok(Scores {
        rmse: rmse(path, demo),
        dtw: dtw(path, demo),
        sea: sea(path, demo),
        goal_error,
        reached: goal_error <= tolerance,
    })
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Time-aligned RMSE of two paths of the same length.
pub(crate) fn rmse(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(p, q)| distance(*p, *q).powi(2)).sum();
    (sum / a.len().max(1) as f64).sqrt()
}

/// DTW distance, in time proportional to the product of the lengths and memory to one of
/// them.
pub(crate) fn dtw(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let m = b.len();
    let mut previous = vec![f64::INFINITY; m + 1];
    let mut current = vec![f64::INFINITY; m + 1];
    previous[0] = 0.0;
    for p in a {
        current[0] = f64::INFINITY;
        for (j, q) in b.iter().enumerate() {
            let best = previous[j + 1].min(current[j]).min(previous[j]);
            current[j + 1] = distance(*p, *q) + best;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[m]
}

/// Swept error area of two paths of the same length: each quadrilateral's area by the
/// shoelace formula, its vertices in order around it. (Some implementations pass them as
/// r(t), r(t+1), d(t), d(t+1), a self-crossing figure whose shoelace area nearly cancels
/// where the paths run side by side.)
pub(crate) fn sea(r: &[[f64; 2]], d: &[[f64; 2]]) -> f64 {
    r.windows(2)
        .zip(d.windows(2))
        .map(|(r, d)| quadrilateral([r[0], r[1], d[1], d[0]]))
        .sum()
}

fn quadrilateral(v: [[f64; 2]; 4]) -> f64 {
    let twice: f64 = (0..4)
        .map(|i| {
            let (p, q) = (v[i], v[(i + 1) % 4]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    0.5 * twice.abs()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn line(n: usize, length: f64, y: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| [length * i as f64 / (n - 1) as f64, y])
            .collect()
    }

    #[test]
    fn a_perfect_reproduction_scores_zero() {
        let d = line(50, 10.0, 0.0);
        let s = score(&d, &d, [10.0, 0.0], 0.1).unwrap();
        assert_eq!((s.rmse, s.dtw, s.sea, s.goal_error), (0.0, 0.0, 0.0, 0.0));
        assert!(s.reached);
    }

    #[test]
    fn a_parallel_offset_gives_its_distance_and_the_area_between() {
        let d = line(101, 10.0, 0.0);
        let r = line(101, 10.0, 0.5);
        let s = score(&r, &d, [10.0, 0.0], 0.4).unwrap();
        assert!((s.rmse - 0.5).abs() < 1e-12);
        // The area between two parallel segments 10 long and 0.5 apart.
        assert!((s.sea - 5.0).abs() < 1e-9, "{}", s.sea);
        // No warp brings points closer than 0.5: 101 pairs at least.
        assert!((s.dtw - 50.5).abs() < 1e-9, "{}", s.dtw);
        assert!((s.goal_error - 0.5).abs() < 1e-12);
        assert!(!s.reached);
        // The crossed vertex order would have given nearly nothing here.
        let crossed: f64 = r
            .windows(2)
            .zip(d.windows(2))
            .map(|(r, d)| quadrilateral([r[0], r[1], d[0], d[1]]))
            .sum();
        assert!(crossed < 1e-9, "{crossed}");
    }

    #[test]
    fn dtw_forgives_a_delay_that_rmse_does_not() {
        // The same path, late: it stays at the start for three samples, then jumps to
        // where the demonstration is.
        let d = line(20, 19.0, 0.0);
        let mut r = vec![d[0]; 3];
        r.extend(&d[3..]);
        assert_eq!(r.len(), 20);
        let s = score(&r, &d, [19.0, 0.0], 0.1).unwrap();
        // Off by 1 and 2 at two instants.
        assert!(
            (s.rmse - (5.0f64 / 20.0).sqrt()).abs() < 1e-12,
            "{}",
            s.rmse
        );
        // Warped, only the two skipped samples cost: each 1 from its nearest point.
        assert_eq!(s.dtw, 2.0);
        assert_eq!(dtw(&d, &r), 2.0);
    }

    #[test]
    fn dtw_is_the_minimal_warping_sum_by_hand() {
        // a = (0, 1, 2), b = (0, 2) on the x axis: pairs (0,0), (1,0) or (1,2), (2,2).
        let a = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        let b = [[0.0, 0.0], [2.0, 0.0]];
        assert_eq!(dtw(&a, &b), 1.0);
        assert_eq!(dtw(&b, &a), 1.0);
    }

    #[test]
    fn unscorable_reproductions_are_refused() {
        let d = line(10, 1.0, 0.0);
        assert!(score(&d[..9], &d, [1.0, 0.0], 0.1).is_err());
        let mut r = d.clone();
        r[4][1] = f64::NAN;
        let e = score(&r, &d, [1.0, 0.0], 0.1).unwrap_err().to_string();
        assert!(e.contains("sample 4"), "{e}");
    }
}
