//! What a swim achieved, measured from its trace: pool coverage, speed, stuck intervals,
//! wall contacts and the body's oscillation, and how HSOME's swim compares with the CPG's
//! from the same start. The signal measures are pure functions of the recorded signals.

use serde::{Deserialize, Serialize};

use super::plan::SwimCriteria;
use super::trace::SwimRow;
use sim_mujoco::salamander::CPG_FREQUENCY;

/// The first seconds, from a straight body at rest, are left out of the oscillation measure.
const START_UP_S: f64 = 2.0;
/// Speed is measured over 1-s windows so the head's sway averages out.
const SPEED_WINDOW_S: f64 = 1.0;
/// "Near a wall": the head within this distance of one, m.
pub(crate) const NEAR_WALL_M: f64 = 0.3;
/// "Open water": both ends of a speed window at least this far from every wall, m.
const OPEN_WATER_M: f64 = 1.0;
/// The direction of travel is taken over windows of this many CPG periods: whole body waves,
/// so that both ends of a window see the head at the same phase of its sway and the sway
/// leaves the direction alone.
const TURN_WINDOW_PERIODS: f64 = 2.0;
/// An eye reads this when nothing is within its range (Webots's lookup table).
const EYE_CLEAR: f64 = 0.7;
/// "Turned away": the direction of travel has turned this far away from the side of the eye
/// that saw the wall, rad.
const TURN_AWAY_RAD: f64 = 0.3;
/// A turn that has not come this long after the sighting does not count as a reaction, s.
const REACTION_LIMIT_S: f64 = 5.0;
/// A sighting is an eye seeing a wall after it has seen nothing for this long, s (the head's
/// sway makes a reading near the edge of the range flicker).
const CLEAR_BEFORE_S: f64 = 1.0;

/// The measures of one swim.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SwimMeasures {
    /// Fraction of the pool's cells the head visited.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub coverage: f64,
    /// Mean speed over 1-s windows, m/s.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub speed: f64,
    /// Longest stretch spent within the stuck radius, s.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub longest_stuck: f64,
    /// Separate episodes of touching a wall.
    pub wall_contacts: usize,
    /// Control periods spent touching a wall.
    pub periods_touching_wall: usize,
    /// Standard deviation of the tail joint after the start-up, rad: the oscillation.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub tail_oscillation: f64,
    /// Wall-contact episodes per minute of swimming.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub contacts_per_minute: f64,
    /// Share of the control periods spent touching a wall.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub share_touching: f64,
    /// Share of the control periods with the head within [`NEAR_WALL_M`] of a wall.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub share_near_wall: f64,
    /// The head's smallest distance to a wall, m.
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub min_clearance: f64,
    /// Mean speed over the 1-s windows that stay at least 1 m from every wall, m/s
    /// (`None` when no window does).
    pub open_water_speed: Option<f64>,
    /// How fast the direction of travel turns in open water, rad/s: the mean change of
    /// direction between consecutive two-period windows that stay at least 1 m from every wall
    /// (`None` when no two do). About 0 for a swimmer that goes straight where nothing is
    /// in sight; a swimmer that circles in open water avoids walls without reacting to them.
    pub open_water_turn_rate: Option<f64>,
    /// Times an eye saw a wall after it had seen nothing for a second.
    pub sightings: usize,
    /// Sightings after which the direction of travel turned away from that eye's side by
    /// 0.3 rad within 5 s.
    pub turned_away: usize,
    /// Median time from a sighting to that turn, s (`None` without any).
    pub reaction_delay: Option<f64>,
    /// Per joint (action order): the dominant oscillation frequency after the start-up, Hz,
    /// from the spectrum of the measured angle.
    #[serde(deserialize_with = "crate::report::stored::nans_if_null")]
    pub joint_frequency: Vec<f64>,
    /// Per joint: the amplitude of that frequency's component, rad.
    #[serde(deserialize_with = "crate::report::stored::nans_if_null")]
    pub joint_amplitude: Vec<f64>,
    /// HSOME's periods re-primed early by the input (`[reproduction] reprime_threshold`);
    /// `None` for a controller without decisions.
    pub reprimings: Option<usize>,
}

/// One trial: HSOME and the CPG from the same start.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SwimTrialResult {
    pub trial: usize,
    pub start: [f64; 3],
    pub hsome: SwimMeasures,
    pub baseline: SwimMeasures,
    /// A blind controller that replays the clear-water chunk for ever.
    pub blind_clear: SwimMeasures,
    /// A blind controller that replays the chunks in a seeded random order.
    pub blind_random: SwimMeasures,
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
    pub coverage_ratio: f64,
    #[serde(deserialize_with = "crate::report::stored::nan_if_null")]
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
    let window = (SPEED_WINDOW_S / dt).round() as usize;
    let clearance: Vec<f64> = path.iter().map(|p| area.clearance(*p)).collect();
    let n = rows.len().max(1) as f64;
    let wall_contacts = episodes(&touching);
    let periods_touching_wall = touching.iter().filter(|&&t| t).count();
    let (sightings, delays) = reactions(rows, &path, dt);
    let (joint_frequency, joint_amplitude) = (0..rows.first().map_or(0, |r| r.joints.len()))
        .map(|j| {
            let angle: Vec<f64> = rows[skip..].iter().map(|r| r.joints[j]).collect();
            dominant(&angle, dt)
        })
        .unzip();
    SwimMeasures {
        coverage: coverage(&path, area, criteria.cell),
        speed: mean_speed(&path, dt, window),
        longest_stuck: longest_stuck(&path, dt, criteria.stuck_radius),
        wall_contacts,
        periods_touching_wall,
        tail_oscillation: oscillation(&tail).0,
        contacts_per_minute: wall_contacts as f64 / (n * dt / 60.0).max(1e-12),
        share_touching: periods_touching_wall as f64 / n,
        share_near_wall: clearance.iter().filter(|&&c| c < NEAR_WALL_M).count() as f64 / n,
        min_clearance: clearance.iter().copied().fold(f64::INFINITY, f64::min),
        open_water_speed: open_water_speed(&path, &clearance, dt, window),
        open_water_turn_rate: open_water_turn_rate(
            &path,
            &clearance,
            dt,
            (TURN_WINDOW_PERIODS / (CPG_FREQUENCY * dt)).round() as usize,
        ),
        sightings,
        turned_away: delays.len(),
        reaction_delay: median(delays),
        joint_frequency,
        joint_amplitude,
        reprimings: rows.iter().any(|r| r.decision.is_some()).then(|| {
            rows.iter()
                .filter(|r| r.decision.is_some_and(|d| d.reprimed))
                .count()
        }),
    }
}

/// Sightings, and the delays of those followed by a turn away from the seen side.
fn reactions(rows: &[SwimRow], path: &[[f64; 2]], dt: f64) -> (usize, Vec<f64>) {
    let window = ((SPEED_WINDOW_S / dt).round() as usize).max(1);
    // Direction of travel over the next second, so the head's sway averages out.
    let travel = |t: usize| travel(path, t, window);
    let limit = (REACTION_LIMIT_S / dt).round() as usize;
    let before = ((CLEAR_BEFORE_S / dt).round() as usize).max(1);
    let mut sightings = 0;
    let mut delays = Vec::new();
    for t in before..rows.len() {
        // Left eye seeing a wall: it is on the left, and away is clockwise (negative).
        for (eye, away) in [(0usize, -1.0), (1, 1.0)] {
            let clear = |r: &SwimRow| r.eyes[eye] >= EYE_CLEAR - 1e-9;
            if clear(&rows[t]) || !rows[t - before..t].iter().all(clear) {
                continue;
            }
            sightings += 1;
            let Some(from) = travel(t) else { continue };
            let turned = (t + 1..(t + limit).min(rows.len()))
                .find(|&u| travel(u).is_some_and(|d| turn(from, d) * away >= TURN_AWAY_RAD));
            if let Some(u) = turned {
                delays.push((u - t) as f64 * dt);
            }
        }
    }
    (sightings, delays)
}

/// Mean speed over the 1-s windows whose ends both lie in open water.
fn open_water_speed(path: &[[f64; 2]], clearance: &[f64], dt: f64, window: usize) -> Option<f64> {
    let window = window.max(1);
    let speeds: Vec<f64> = (0..path.len().saturating_sub(window))
        .step_by(window)
        .filter(|&t| clearance[t] >= OPEN_WATER_M && clearance[t + window] >= OPEN_WATER_M)
        .map(|t| distance(&path[t], &path[t + window]) / (window as f64 * dt))
        .collect();
    mean(&speeds)
}

/// Mean absolute change of the direction of travel between consecutive `window`-step
/// windows whose three ends lie in open water, rad/s.
fn open_water_turn_rate(
    path: &[[f64; 2]],
    clearance: &[f64],
    dt: f64,
    window: usize,
) -> Option<f64> {
    let window = window.max(1);
    let open = |t: usize| clearance[t] >= OPEN_WATER_M;
    let rates: Vec<f64> = (0..path.len().saturating_sub(2 * window))
        .step_by(window)
        .filter(|&t| open(t) && open(t + window) && open(t + 2 * window))
        .filter_map(|t| {
            let (from, to) = (travel(path, t, window)?, travel(path, t + window, window)?);
            Some(turn(from, to).abs() / (window as f64 * dt))
        })
        .collect();
    mean(&rates)
}

/// The direction of travel from `path[t]` to `path[t + window]`, rad (`None` past the end).
fn travel(path: &[[f64; 2]], t: usize, window: usize) -> Option<f64> {
    let (a, b) = (path.get(t)?, path.get(t + window)?);
    Some((b[1] - a[1]).atan2(b[0] - a[0]))
}

/// The turn from direction `from` to `to`, the shorter way round, in [-pi, pi] rad
/// (positive anticlockwise).
fn turn(from: f64, to: f64) -> f64 {
    (to - from).sin().atan2((to - from).cos())
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The strongest non-constant frequency of `signal` (Hz) and its amplitude, from its
/// discrete Fourier transform; (0, 0) for a signal too short or without oscillation.
fn dominant(signal: &[f64], dt: f64) -> (f64, f64) {
    let n = signal.len();
    if n < 4 {
        return (0.0, 0.0);
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let mut buffer: Vec<rustfft::num_complex::Complex<f64>> = signal
        .iter()
        .map(|v| rustfft::num_complex::Complex::new(v - mean, 0.0))
        .collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(n)
        .process(&mut buffer);
    let (k, magnitude) = buffer[1..n / 2]
        .iter()
        .enumerate()
        .map(|(i, c)| (i + 1, c.norm()))
        .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
    if magnitude <= 1e-12 {
        return (0.0, 0.0);
    }
    (k as f64 / (n as f64 * dt), 2.0 * magnitude / n as f64)
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len().is_multiple_of(2) {
        0.5 * (v[m - 1] + v[m])
    } else {
        v[m]
    })
}

/// An axis-aligned rectangle of the pool floor, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Area {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Area {
    /// Distance from `p` to the nearest side, m (negative outside).
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.x.0)
            .min(self.x.1 - p[0])
            .min(p[1] - self.y.0)
            .min(self.y.1 - p[1])
    }

    /// The `cell`-sized squares the area is cut into, along x and along y.
    pub fn cells(&self, cell: f64) -> (usize, usize) {
        let n = |(lo, hi): (f64, f64)| (((hi - lo) / cell).ceil().max(1.0)) as usize;
        (n(self.x), n(self.y))
    }

    /// The index (row-major, x fastest) of the `cell`-sized square holding `p`, if `p` lies
    /// in the area.
    pub fn cell_index(&self, p: [f64; 2], cell: f64) -> Option<usize> {
        let (nx, ny) = self.cells(cell);
        let inside = (self.x.0..=self.x.1).contains(&p[0]) && (self.y.0..=self.y.1).contains(&p[1]);
        let index =
            |v: f64, lo: f64, n: usize| (((v - lo) / cell).floor().max(0.0) as usize).min(n - 1);
        inside.then(|| index(p[1], self.y.0, ny) * nx + index(p[0], self.x.0, nx))
    }
}

/// The fraction of the area's `cell`-sized squares that the path visits.
pub fn coverage(path: &[[f64; 2]], area: Area, cell: f64) -> f64 {
    let (nx, ny) = area.cells(cell);
    let mut visited = vec![false; nx * ny];
    for i in path.iter().filter_map(|p| area.cell_index(*p, cell)) {
        visited[i] = true;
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
    fn the_spectrum_finds_an_oscillations_frequency_and_amplitude() {
        let dt = 1.0 / 56.0;
        let signal: Vec<f64> = (0..560)
            .map(|i| 0.3 + 0.8 * (2.0 * std::f64::consts::PI * 1.4 * i as f64 * dt).sin())
            .collect();
        let (f, a) = dominant(&signal, dt);
        assert!((f - 1.4).abs() < 0.1, "{f} Hz");
        assert!((a - 0.8).abs() < 0.05, "{a} rad");
        assert_eq!(dominant(&[0.5; 100], dt), (0.0, 0.0));
    }

    #[test]
    fn the_open_water_turn_rate_is_zero_on_a_line_and_the_angular_speed_on_a_circle() {
        let area = Area {
            x: (-4.0, 4.0),
            y: (-6.0, 6.0),
        };
        let dt = 0.05;
        let line: Vec<[f64; 2]> = (0..400).map(|i| [-2.0, -4.0 + 0.02 * i as f64]).collect();
        let clear = |p: &[[f64; 2]]| p.iter().map(|q| area.clearance(*q)).collect::<Vec<_>>();
        let r = open_water_turn_rate(&line, &clear(&line), dt, 40).unwrap();
        assert!(r.abs() < 1e-12, "{r}");
        // A 2-m circle about the centre at 0.1 rad/s, swaying sideways with the head.
        let circle: Vec<[f64; 2]> = (0..2000)
            .map(|i| {
                let (t, a) = (i as f64 * dt, 0.1 * i as f64 * dt);
                let sway = 0.05 * (2.0 * std::f64::consts::PI * 1.4 * t).sin();
                [(2.0 + sway) * a.cos(), (2.0 + sway) * a.sin()]
            })
            .collect();
        let r = open_water_turn_rate(&circle, &clear(&circle), dt, 40).unwrap();
        assert!((r - 0.1).abs() < 0.01, "{r}");
        // Near a wall nothing counts.
        let by_wall: Vec<[f64; 2]> = (0..400).map(|i| [3.5, -4.0 + 0.02 * i as f64]).collect();
        assert_eq!(
            open_water_turn_rate(&by_wall, &clear(&by_wall), dt, 40),
            None
        );
    }

    #[test]
    fn clearance_and_open_water_speed_use_the_distance_to_the_nearest_wall() {
        let area = Area {
            x: (0.0, 4.0),
            y: (0.0, 4.0),
        };
        assert_eq!(area.clearance([1.0, 3.5]), 0.5);
        // Along y = 2 at 0.5 m/s: open water except within 1 m of the side walls.
        let dt = 0.1;
        let path: Vec<[f64; 2]> = (0..80).map(|i| [i as f64 * 0.05, 2.0]).collect();
        let clearance: Vec<f64> = path.iter().map(|p| area.clearance(*p)).collect();
        let v = open_water_speed(&path, &clearance, dt, 10).unwrap();
        assert!((v - 0.5).abs() < 1e-9, "{v}");
        assert_eq!(
            open_water_speed(&path[..10], &clearance[..10], dt, 10),
            None
        );
    }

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
