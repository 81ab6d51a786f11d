//! Outcome measures of swimming computed from simulated traces: pool coverage, speed and
//! stuck intervals. Pure functions of the recorded signals. (Taps are counted by
//! `sim_mujoco::contact::EpisodeRule`, which the demonstrators use too.)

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
