//! What a swim achieved, measured from its trace: pool coverage, speed, stuck intervals,
//! wall contacts and the body's oscillation, and how HSOME's swim compares with the CPG's
//! from the same start. The signal measures are pure functions of the recorded signals.

use serde::Serialize;

use crate::plan::swim::SwimCriteria;
use crate::trace::SwimRow;

/// The first seconds, from a straight body at rest, are left out of the oscillation measure.
const START_UP_S: f64 = 2.0;
/// Speed is measured over 1-s windows so the head's sway averages out.
const SPEED_WINDOW_S: f64 = 1.0;

/// The measures of one swim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimMeasures {
    /// Fraction of the pool's cells the head visited.
    pub coverage: f64,
    /// Mean speed over 1-s windows, m/s.
    pub speed: f64,
    /// Longest stretch spent within the stuck radius, s.
    pub longest_stuck: f64,
    /// Separate episodes of touching a wall.
    pub wall_contacts: usize,
    /// Control periods spent touching a wall.
    pub periods_touching_wall: usize,
    /// Standard deviation of the tail joint after the start-up, rad: the oscillation.
    pub tail_oscillation: f64,
}

/// One trial: HSOME and the CPG from the same start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimTrialResult {
    pub trial: usize,
    pub start: [f64; 3],
    pub hsome: SwimMeasures,
    pub baseline: SwimMeasures,
    pub coverage_ratio: f64,
    pub speed_ratio: f64,
    pub success: bool,
}

/// Measures one swim of `dt`-second control periods in the pool `area`.
pub(crate) fn measure(
    rows: &[SwimRow],
    area: Area,
    criteria: &SwimCriteria,
    dt: f64,
) -> SwimMeasures {
    let path: Vec<[f64; 2]> = rows.iter().map(|r| [r.head[0], r.head[1]]).collect();
    let touching: Vec<bool> = rows.iter().map(|r| r.touching_wall).collect();
    let skip = ((START_UP_S / dt).round() as usize).min(rows.len());
    let tail: Vec<f64> = rows[skip..].iter().map(|r| r.joints[5]).collect();
    SwimMeasures {
        coverage: coverage(&path, area, criteria.cell),
        speed: mean_speed(&path, dt, (SPEED_WINDOW_S / dt).round() as usize),
        longest_stuck: longest_stuck(&path, dt, criteria.stuck_radius),
        wall_contacts: episodes(&touching),
        periods_touching_wall: touching.iter().filter(|&&t| t).count(),
        tail_oscillation: oscillation(&tail).0,
    }
}

/// One trial: HSOME's swim judged against the CPG's from the same start.
pub(crate) fn compare(
    trial: usize,
    start: [f64; 3],
    hsome: SwimMeasures,
    baseline: SwimMeasures,
    criteria: &SwimCriteria,
) -> SwimTrialResult {
    let coverage_ratio = hsome.coverage / baseline.coverage.max(1e-12);
    let speed_ratio = hsome.speed / baseline.speed.max(1e-12);
    let success = coverage_ratio >= criteria.coverage_ratio
        && speed_ratio >= criteria.speed_ratio
        && hsome.longest_stuck <= criteria.max_stuck;
    SwimTrialResult {
        trial,
        start,
        hsome,
        baseline,
        coverage_ratio,
        speed_ratio,
        success,
    }
}

/// An axis-aligned rectangle of the pool floor, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Area {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Area {
    fn cells(&self, cell: f64) -> (usize, usize) {
        let n = |(lo, hi): (f64, f64)| (((hi - lo) / cell).ceil().max(1.0)) as usize;
        (n(self.x), n(self.y))
    }
}

/// The fraction of the area's `cell`-sized squares that the path visits.
pub fn coverage(path: &[[f64; 2]], area: Area, cell: f64) -> f64 {
    let (nx, ny) = area.cells(cell);
    let mut visited = vec![false; nx * ny];
    let index =
        |v: f64, lo: f64, n: usize| (((v - lo) / cell).floor().max(0.0) as usize).min(n - 1);
    for p in path {
        let inside = (area.x.0..=area.x.1).contains(&p[0]) && (area.y.0..=area.y.1).contains(&p[1]);
        if inside {
            visited[index(p[1], area.y.0, ny) * nx + index(p[0], area.x.0, nx)] = true;
        }
    }
    visited.iter().filter(|&&v| v).count() as f64 / visited.len() as f64
}

/// Mean speed over consecutive windows of `window` samples: the straight-line distance
/// between window ends divided by the window's duration. Averaging over windows of about a
/// second removes the head's side-to-side swing from the forward speed.
pub fn mean_speed(path: &[[f64; 2]], dt: f64, window: usize) -> f64 {
    let window = window.max(1);
    let ends: Vec<&[f64; 2]> = path.iter().step_by(window).collect();
    if ends.len() < 2 {
        return 0.0;
    }
    let total: f64 = ends.windows(2).map(|w| distance(w[0], w[1])).sum();
    total / ((ends.len() - 1) as f64 * window as f64 * dt)
}

/// The longest time (in seconds) that the path stays within `radius` of the point where such
/// a stretch began. The path is cut into stretches greedily: a stretch ends at the first
/// sample farther than `radius` from its first sample, and the next stretch starts there.
pub fn longest_stuck(path: &[[f64; 2]], dt: f64, radius: f64) -> f64 {
    let mut longest = 0usize;
    let mut start = 0usize;
    for (i, p) in path.iter().enumerate() {
        if distance(p, &path[start]) > radius {
            longest = longest.max(i - 1 - start);
            start = i;
        }
    }
    if !path.is_empty() {
        longest = longest.max(path.len() - 1 - start);
    }
    longest as f64 * dt
}

/// Separate episodes of a boolean signal (e.g. touching a wall): rising edges.
pub fn episodes(signal: &[bool]) -> usize {
    signal
        .iter()
        .zip(std::iter::once(&false).chain(signal))
        .filter(|(now, before)| **now && !**before)
        .count()
}

/// Standard deviation and peak-to-peak of a signal: how much a joint oscillates.
pub fn oscillation(signal: &[f64]) -> (f64, f64) {
    if signal.is_empty() {
        return (0.0, 0.0);
    }
    let n = signal.len() as f64;
    let mean = signal.iter().sum::<f64>() / n;
    let sd = (signal.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = signal.iter().copied().fold(f64::MIN, f64::max);
    let min = signal.iter().copied().fold(f64::MAX, f64::min);
    (sd, max - min)
}

fn distance(a: &[f64; 2], b: &[f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_counts_visited_cells() {
        let area = Area {
            x: (0.0, 2.0),
            y: (0.0, 1.0),
        };
        // 4 x 2 cells of 0.5 m; the path visits two of them.
        let path = [[0.1, 0.1], [0.2, 0.3], [1.6, 0.9]];
        assert_eq!(coverage(&path, area, 0.5), 2.0 / 8.0);
        assert_eq!(coverage(&[[5.0, 5.0]], area, 0.5), 0.0);
    }

    #[test]
    fn speed_ignores_side_to_side_swing_within_a_window() {
        // Forward at 0.2 m/s, swinging 0.05 m sideways with a period of 10 samples.
        let dt = 0.1;
        let path: Vec<[f64; 2]> = (0..101)
            .map(|i| {
                let t = i as f64 * dt;
                [0.05 * (2.0 * std::f64::consts::PI * t).sin(), 0.2 * t]
            })
            .collect();
        assert!((mean_speed(&path, dt, 10) - 0.2).abs() < 1e-9);
    }

    #[test]
    fn episodes_count_rising_edges() {
        assert_eq!(episodes(&[true, true, false, true, false, false, true]), 3);
        assert_eq!(episodes(&[false; 4]), 0);
    }

    #[test]
    fn oscillation_of_a_sine_and_of_a_constant() {
        let sine: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.0628).sin()).collect();
        let (sd, p2p) = oscillation(&sine);
        assert!((sd - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01 && (p2p - 2.0).abs() < 0.01);
        let (sd, p2p) = oscillation(&[0.3; 10]);
        assert!(sd < 1e-12 && p2p == 0.0);
    }

    #[test]
    fn stuck_measures_the_longest_stay_in_place() {
        let dt = 0.5;
        let mut path = vec![[0.0, 0.0]; 5]; // 2 s in place
        path.extend((1..=4).map(|i| [i as f64, 0.0])); // moving
        path.extend(vec![[4.0, 0.05]; 9]); // 4.5 s in place (joined by the last moving sample)
        assert_eq!(longest_stuck(&path, dt, 0.2), 4.5);
    }
}
