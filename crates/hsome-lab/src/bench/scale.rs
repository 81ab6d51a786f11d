//! `hsome bench scale`: how training and recall time grow with the bottom map's size, the
//! sample dimension, the number and length of demonstrations, D and the hierarchy's height.
//! Every point is `repeats` short runs (wall time, single thread), reported as their median
//! and range; the fits are least squares on log median time against log size, so a slope of
//! 1 means linear growth.

use anyhow::{Result, bail};
use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, Schedule,
    SelectionWeights, Som, TrainingSet,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::time::Instant;

use crate::plots::{Figure, Line, Panel};

/// Bottom map sides (square maps) of the map-size axis.
pub const MAP_SIDES: [usize; 6] = [12, 16, 24, 32, 48, 64];
/// Sample dimensions of the dimension axis (12x12 map).
pub const DIMS: [usize; 6] = [8, 16, 32, 64, 128, 256];
const DEMOS: [usize; 4] = [1, 2, 4, 8];
const LENGTHS: [usize; 4] = [50, 100, 200, 400];
const CAPACITIES: [usize; 4] = [2, 3, 4, 6];
const HEIGHTS: [usize; 3] = [4, 5, 6];
/// Observation and action channels of the synthetic demonstrations (the tapping world's).
const OBS: usize = 7;
const ACT: usize = 5;

/// What `hsome bench scale` runs; every count is checked by [`Scale::check`].
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    /// SOM training steps per point (and the bottom map's steps in each hierarchy).
    pub steps: usize,
    /// Reproduction steps timed per hierarchy.
    pub recall_steps: usize,
    /// Runs per point: the median is reported, the range drawn.
    pub repeats: usize,
}

/// One measure of one point over its repeats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timed {
    pub median: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Timed {
    fn of(mut samples: Vec<f64>) -> Option<Timed> {
        let median = crate::plots::quantile(&mut samples, 0.5)?;
        let lo = samples.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(Timed { median, lo, hi })
    }
}

/// One measured point of one axis.
#[derive(Debug, Clone)]
pub struct Point {
    pub axis: &'static str,
    /// The axis value (nodes, dimension, demonstrations, samples, D, height).
    pub value: usize,
    /// The size the time is fitted against (nodes x dimension for the SOM axes, samples for
    /// the demonstration axes, the value itself otherwise).
    pub size: f64,
    /// Microseconds per SOM training step: Gaussian (every node moves), Moore (the paper's).
    pub gaussian_us: Option<Timed>,
    pub moore_us: Option<Timed>,
    /// Hierarchy training, milliseconds, and one reproduction step, microseconds.
    pub train_ms: Option<Timed>,
    pub recall_us: Option<Timed>,
}

impl Scale {
    pub const STEPS: (usize, usize) = (100, 200_000);
    pub const RECALL_STEPS: (usize, usize) = (10, 100_000);
    pub const REPEATS: (usize, usize) = (1, 20);

    /// Both counts in range, naming the flag otherwise.
    pub fn check(&self) -> Result<()> {
        let within = |flag: &str, v: usize, (lo, hi): (usize, usize)| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                bail!("{flag} {v}: expected {lo} to {hi}")
            }
        };
        within("--steps", self.steps, Self::STEPS)?;
        within("--recall-steps", self.recall_steps, Self::RECALL_STEPS)?;
        within("--repeats", self.repeats, Self::REPEATS)
    }

    /// `measure` run `repeats` times: the median and range of each of its two numbers.
    fn repeated(
        &self,
        mut measure: impl FnMut() -> Result<(f64, f64)>,
    ) -> Result<(Option<Timed>, Option<Timed>)> {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..self.repeats {
            let (x, y) = measure()?;
            a.push(x);
            b.push(y);
        }
        Ok((Timed::of(a), Timed::of(b)))
    }

    /// Every axis, in order.
    pub fn run(&self) -> Result<Vec<Point>> {
        self.check()?;
        let mut points = Vec::new();
        for side in MAP_SIDES {
            let (gaussian, moore) = self.repeated(|| self.som(side, 13))?;
            let set = training_set(1, 100);
            let (train, recall) = self.repeated(|| self.hierarchy(&set, side, 4, None))?;
            points.push(Point {
                axis: "map nodes (dim 13)",
                value: side * side,
                size: (side * side * 13) as f64,
                gaussian_us: gaussian,
                moore_us: moore,
                train_ms: train,
                recall_us: recall,
            });
        }
        for dim in DIMS {
            let (gaussian, moore) = self.repeated(|| self.som(12, dim))?;
            points.push(Point {
                axis: "sample dimension (12x12)",
                value: dim,
                size: (144 * dim) as f64,
                gaussian_us: gaussian,
                moore_us: moore,
                train_ms: None,
                recall_us: None,
            });
        }
        let mut hierarchy_point = |axis, value, size, set: &TrainingSet, d, height| {
            let (train, recall) = self.repeated(|| self.hierarchy(set, 12, d, height))?;
            points.push(Point {
                axis,
                value,
                size,
                gaussian_us: None,
                moore_us: None,
                train_ms: train,
                recall_us: recall,
            });
            anyhow::Ok(())
        };
        for n in DEMOS {
            let set = training_set(n, 100);
            hierarchy_point(
                "demonstrations (100 samples)",
                n,
                (n * 100) as f64,
                &set,
                4,
                None,
            )?;
        }
        for len in LENGTHS {
            let set = training_set(1, len);
            hierarchy_point("demonstration length", len, len as f64, &set, 4, None)?;
        }
        for d in CAPACITIES {
            let set = training_set(1, 100);
            hierarchy_point("D (STM capacity)", d, d as f64, &set, d, None)?;
        }
        for h in HEIGHTS {
            let set = training_set(1, 60);
            hierarchy_point("height (D 4, 60 samples)", h, h as f64, &set, 4, Some(h))?;
        }
        Ok(points)
    }

    /// Microseconds per step of a `side x side` map of dimension `dim`, Gaussian and Moore.
    fn som(&self, side: usize, dim: usize) -> Result<(f64, f64)> {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let data: Vec<f64> = (0..500 * dim).map(|_| rng.random::<f64>()).collect();
        let time = |schedule: Schedule| -> Result<f64> {
            let mut som: Som = Som::new(side, side, dim, 2)?;
            let start = Instant::now();
            som.train_random(&data, self.steps, &schedule, 3)?;
            Ok(start.elapsed().as_secs_f64() * 1e6 / self.steps as f64)
        };
        Ok((
            time(Schedule::minisom_gaussian(0.5, 3.0))?,
            time(Schedule::paper())?,
        ))
    }

    /// Training milliseconds and microseconds per reproduction step of one hierarchy.
    fn hierarchy(
        &self,
        set: &TrainingSet,
        side: usize,
        d: usize,
        height: Option<usize>,
    ) -> Result<(f64, f64)> {
        let mut config = HierarchyConfig {
            stm_capacity: d,
            height,
            layers: vec![LayerShape { rows: 24, cols: 24 }; 12],
            ..HierarchyConfig::default()
        };
        let height = config.resolve_height(set.longest())?;
        config.height = Some(height);
        config.layers.truncate(height - 1);
        config.bottom.rows = side;
        config.bottom.cols = side;
        config.bottom.steps = self.steps;
        let start = Instant::now();
        let hierarchy = Hierarchy::train(&config, set)?;
        let train_ms = start.elapsed().as_secs_f64() * 1e3;
        let observations: Vec<&[f64]> = set
            .demonstrations()
            .iter()
            .flat_map(|demo| demo.samples.iter().map(|s| s.observation.as_slice()))
            .collect();
        let cfg = RecallConfig {
            period: Some(set.longest()),
            ..RecallConfig::new(SelectionWeights::new(0.1, 0.9, 0.0)?)
        };
        let mut recall = Recall::new(&hierarchy, cfg)?;
        let start = Instant::now();
        let mut checksum = 0;
        for t in 0..self.recall_steps {
            checksum += recall.step(observations[t % observations.len()])?.winner;
        }
        let recall_us = start.elapsed().as_secs_f64() * 1e6 / self.recall_steps as f64;
        std::hint::black_box(checksum);
        Ok((train_ms, recall_us))
    }
}

/// `n` demonstrations of `len` samples: five joints on phase-shifted sines, observed with two
/// contact-like channels; the action is the next joint position.
fn training_set(n: usize, len: usize) -> TrainingSet {
    let joints = |demo: usize, t: usize| -> Vec<f64> {
        let phase = demo as f64 * 0.37;
        (0..ACT)
            .map(|j| (2.0 * std::f64::consts::PI * t as f64 / len as f64 + phase + j as f64).sin())
            .collect()
    };
    let demos = (0..n)
        .map(|demo| {
            let obs = (0..len)
                .map(|t| {
                    let mut o = joints(demo, t);
                    o.push(if t % 25 < 3 { 1.0 } else { 0.0 });
                    o.push((t as f64 / len as f64).min(1.0));
                    o
                })
                .collect();
            let act = (0..len)
                .map(|t| joints(demo, (t + 1).min(len - 1)))
                .collect();
            Demonstration::with_final_reward(obs, act)
        })
        .collect::<Result<Vec<_>, _>>();
    let names = |prefix: &str, k: usize| (0..k).map(|i| format!("{prefix}{i}")).collect();
    // The data is well formed by construction: a failure here is a bug in this function.
    demos
        .and_then(|demos| TrainingSet::new(names("o", OBS), names("o", ACT), demos))
        .unwrap_or_else(|e| panic!("synthetic training set: {e}"))
}

/// Least-squares slope and intercept of `ln y` against `ln x`: `y = e^b x^a`.
pub fn fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// The table `hsome bench scale` prints, then one fitted growth line per axis and measure.
pub fn table(points: &[Point]) -> String {
    let cell = |v: Option<Timed>| v.map_or("-".to_string(), |v| format!("{:.3}", v.median));
    let mut out = format!(
        "{:<30} {:>7} {:>14} {:>12} {:>12} {:>12}\n",
        "axis", "value", "gaussian us/st", "moore us/st", "train ms", "recall us"
    );
    for p in points {
        out += &format!(
            "{:<30} {:>7} {:>14} {:>12} {:>12} {:>12}\n",
            p.axis,
            p.value,
            cell(p.gaussian_us),
            cell(p.moore_us),
            cell(p.train_ms),
            cell(p.recall_us)
        );
    }
    out += "\nmedians of each point's repeats; fitted growth (time ~ size^slope; size is nodes x \
            dim, samples, or the value):\n";
    for (axis, measure, slope) in fits(points) {
        out += &format!("  {axis:<30} {measure:<16} slope {slope:.2}\n");
    }
    out
}

type Measure = (&'static str, fn(&Point) -> Option<Timed>);

const MEASURES: [Measure; 4] = [
    ("gaussian step", |p| p.gaussian_us),
    ("moore step", |p| p.moore_us),
    ("train", |p| p.train_ms),
    ("recall step", |p| p.recall_us),
];

fn axes(points: &[Point]) -> Vec<&'static str> {
    let mut axes: Vec<&'static str> = Vec::new();
    for p in points {
        if !axes.contains(&p.axis) {
            axes.push(p.axis);
        }
    }
    axes
}

/// (axis, measure, slope) for every axis and measure that has at least two points.
pub fn fits(points: &[Point]) -> Vec<(&'static str, &'static str, f64)> {
    let mut out = Vec::new();
    for axis in axes(points) {
        for (name, get) in MEASURES {
            let xy: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.axis == axis)
                .filter_map(|p| Some((p.size, get(p)?.median)))
                .collect();
            if let Some((slope, _)) = fit(&xy) {
                out.push((axis, name, slope));
            }
        }
    }
    out
}

/// The axes whose values are a few small integers (D, the height) are drawn linear with a
/// tick per integer; the others span decades and are drawn on log axes.
fn is_small_integer_axis(values: &[usize]) -> bool {
    values.iter().all(|&v| v <= 8)
}

/// One panel per axis: each measure's median against the axis value, its range over the
/// repeats as a band, every time in microseconds (training too) on a log time axis.
pub fn plot(points: &[Point], stem: &Path) -> Result<()> {
    figure(points).save(stem).map(|_| ())
}

fn figure(points: &[Point]) -> Figure {
    let panels = axes(points)
        .into_iter()
        .map(|axis| {
            let values: Vec<usize> = points
                .iter()
                .filter(|p| p.axis == axis)
                .map(|p| p.value)
                .collect();
            let integers = is_small_integer_axis(&values);
            let lines = MEASURES
                .iter()
                .enumerate()
                .filter_map(|(color, (name, get))| {
                    // Training is measured in ms: drawn in µs like the rest, one unit.
                    let to_us = if *name == "train" { 1e3 } else { 1.0 };
                    let timed: Vec<(f64, Timed)> = points
                        .iter()
                        .filter(|p| p.axis == axis)
                        .filter_map(|p| Some((p.value as f64, get(p)?)))
                        .collect();
                    (!timed.is_empty()).then(|| Line {
                        label: (*name).to_owned(),
                        points: timed.iter().map(|(x, t)| [*x, to_us * t.median]).collect(),
                        band: timed
                            .iter()
                            .map(|(x, t)| [*x, to_us * t.lo, to_us * t.hi])
                            .collect(),
                        color,
                        ..Line::default()
                    })
                })
                .collect();
            let (lo, hi) = (
                values.iter().copied().min().unwrap_or(0),
                values.iter().copied().max().unwrap_or(1),
            );
            Panel {
                title: axis.to_string(),
                x_label: axis.to_string(),
                y_label: "time (µs, log scale)".into(),
                lines,
                log_x: !integers,
                log_y: true,
                ticks: integers.then_some((hi - lo + 1, 8)),
                x_range: integers.then_some((lo as f64 - 0.25, hi as f64 + 0.25)),
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: "hsome bench scale: time per SOM step, hierarchy training and recall step".into(),
        panels,
        columns: 3,
        panel_size: (520, 380),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_draws_one_unit_log_time_the_repeats_range_and_integer_ticks_for_d() {
        let timed = |v: f64| {
            Some(Timed {
                median: v,
                lo: 0.8 * v,
                hi: 1.3 * v,
            })
        };
        let point = |axis, value: usize| Point {
            axis,
            value,
            size: value as f64,
            gaussian_us: None,
            moore_us: None,
            train_ms: timed(10.0 * value as f64),
            recall_us: timed(1.5),
        };
        let points = vec![
            point("map nodes (dim 13)", 144),
            point("map nodes (dim 13)", 4096),
            point("D (STM capacity)", 2),
            point("D (STM capacity)", 6),
        ];
        let f = figure(&points);
        let (nodes, d) = (&f.panels[0], &f.panels[1]);
        assert!(nodes.log_x && nodes.log_y && nodes.ticks.is_none());
        assert!(
            !d.log_x && d.log_y && d.ticks == Some((5, 8)),
            "a tick per D: {:?}",
            d.ticks
        );
        assert!(nodes.y_label.contains("µs"));
        // Training's milliseconds drawn as microseconds, with the repeats' range as a band.
        let train = nodes.lines.iter().find(|l| l.label == "train").unwrap();
        assert_eq!(train.points[0], [144.0, 1.44e6]);
        assert_eq!(train.band[0], [144.0, 0.8 * 1.44e6, 1.3 * 1.44e6]);
    }

    #[test]
    fn repeats_are_checked_and_reported_as_median_and_range() {
        let bad = Scale {
            steps: 1000,
            recall_steps: 100,
            repeats: 0,
        };
        assert!(bad.check().unwrap_err().to_string().contains("--repeats 0"));
        let t = Timed::of(vec![3.0, 1.0, 2.0, 10.0, 2.5]).unwrap();
        assert_eq!((t.median, t.lo, t.hi), (2.5, 1.0, 10.0));
    }

    #[test]
    fn fit_finds_the_exponent() {
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&x| (x, 3.0 * x * x))
            .collect();
        let (slope, intercept) = fit(&pts).unwrap();
        assert!((slope - 2.0).abs() < 1e-12);
        assert!((intercept - 3.0f64.ln()).abs() < 1e-12);
        assert!(fit(&pts[..1]).is_none());
    }

    #[test]
    fn counts_out_of_range_name_their_flag() {
        let bad = Scale {
            steps: 50,
            recall_steps: 100,
            repeats: 3,
        };
        assert!(bad.check().unwrap_err().to_string().contains("--steps 50"));
        let bad = Scale {
            steps: 1000,
            recall_steps: 0,
            repeats: 3,
        };
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("--recall-steps 0")
        );
    }

    #[test]
    fn synthetic_sets_train_at_every_axis_value() {
        let s = Scale {
            steps: 100,
            recall_steps: 10,
            repeats: 1,
        };
        for (n, len, d, h) in [(8, 100, 4, None), (1, 400, 2, None), (1, 60, 4, Some(6))] {
            s.hierarchy(&training_set(n, len), 12, d, h).unwrap();
        }
    }
}
