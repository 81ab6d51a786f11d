//! `hsome bench scale`: how training and recall time grow with the bottom map's size, the
//! sample dimension, the number and length of demonstrations, D and the hierarchy's height.
//! Every point is one short run (wall time, single thread); the fits are least squares on
//! log time against log size, so a slope of 1 means linear growth.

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
    pub gaussian_us: Option<f64>,
    pub moore_us: Option<f64>,
    /// Hierarchy training, milliseconds, and one reproduction step, microseconds.
    pub train_ms: Option<f64>,
    pub recall_us: Option<f64>,
}

impl Scale {
    pub const STEPS: (usize, usize) = (100, 200_000);
    pub const RECALL_STEPS: (usize, usize) = (10, 100_000);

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
        within("--recall-steps", self.recall_steps, Self::RECALL_STEPS)
    }

    /// Every axis, in order.
    pub fn run(&self) -> Result<Vec<Point>> {
        self.check()?;
        let mut points = Vec::new();
        for side in MAP_SIDES {
            let (gaussian, moore) = self.som(side, 13)?;
            let set = training_set(1, 100);
            let (train, recall) = self.hierarchy(&set, side, 4, None)?;
            points.push(Point {
                axis: "map nodes (dim 13)",
                value: side * side,
                size: (side * side * 13) as f64,
                gaussian_us: Some(gaussian),
                moore_us: Some(moore),
                train_ms: Some(train),
                recall_us: Some(recall),
            });
        }
        for dim in DIMS {
            let (gaussian, moore) = self.som(12, dim)?;
            points.push(Point {
                axis: "sample dimension (12x12)",
                value: dim,
                size: (144 * dim) as f64,
                gaussian_us: Some(gaussian),
                moore_us: Some(moore),
                train_ms: None,
                recall_us: None,
            });
        }
        let mut hierarchy_point = |axis, value, size, set: &TrainingSet, d, height| {
            let (train, recall) = self.hierarchy(set, 12, d, height)?;
            points.push(Point {
                axis,
                value,
                size,
                gaussian_us: None,
                moore_us: None,
                train_ms: Some(train),
                recall_us: Some(recall),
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
    let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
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
    out += "\nfitted growth (time ~ size^slope; size is nodes x dim, samples, or the value):\n";
    for (axis, measure, slope) in fits(points) {
        out += &format!("  {axis:<30} {measure:<16} slope {slope:.2}\n");
    }
    out
}

type Measure = (&'static str, fn(&Point) -> Option<f64>);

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
                .filter_map(|p| Some((p.size, get(p)?)))
                .collect();
            if let Some((slope, _)) = fit(&xy) {
                out.push((axis, name, slope));
            }
        }
    }
    out
}

/// One panel per axis: each measure against the axis value, on linear axes.
pub fn plot(points: &[Point], stem: &Path) -> Result<()> {
    let panels = axes(points)
        .into_iter()
        .map(|axis| {
            let lines = MEASURES
                .iter()
                .enumerate()
                .filter_map(|(color, (name, get))| {
                    let pts: Vec<[f64; 2]> = points
                        .iter()
                        .filter(|p| p.axis == axis)
                        .filter_map(|p| Some([p.value as f64, get(p)?]))
                        .collect();
                    (!pts.is_empty()).then(|| Line {
                        label: format!("{name} ({})", if *name == "train" { "ms" } else { "us" }),
                        points: pts,
                        color,
                        ..Line::default()
                    })
                })
                .collect();
            Panel {
                title: axis.to_string(),
                x_label: axis.to_string(),
                y_label: "time".into(),
                lines,
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: "hsome bench scale: training and recall time".into(),
        panels,
        columns: 3,
        panel_size: (520, 380),
    }
    .save(stem)?;
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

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
        };
        assert!(bad.check().unwrap_err().to_string().contains("--steps 50"));
        let bad = Scale {
            steps: 1000,
            recall_steps: 0,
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
        };
        for (n, len, d, h) in [(8, 100, 4, None), (1, 400, 2, None), (1, 60, 4, Some(6))] {
            s.hierarchy(&training_set(n, len), 12, d, h).unwrap();
        }
    }
}
