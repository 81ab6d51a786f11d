//! A swim run's figures, drawn from the run folder's files (`summary.json`,
//! `traces/trial-NN-*.csv`), so `hsome plot` redraws them exactly.
//!
//! The report's figures are readable on a page: one representative start (the one whose
//! HSOME coverage is the median over the starts, a rule fixed before looking) with each
//! controller, and every start's measures as box plots per controller. The sheets of every
//! start (`paths-all`, `clearance-all`) are a supplement: saved, and linked after the others.

use anyhow::Result;
use sim_mujoco::salamander::{ACTION_CHANNELS, OBSERVATION};

use super::metrics::{Area, SwimMeasures, SwimTrialResult};
use super::summary::SwimSummary;
use crate::plots::{Figure, Line, Panel, box_plot, colour, start_and_end};
use crate::report::stored::{self, Table};
use crate::report::{Drawn, som_figure};
use std::path::Path;

/// The controllers of a trial, their trace files' suffixes and their names in figures.
const CONTROLLERS: [(&str, &str); 4] = [
    ("hsome", "HSOME"),
    ("cpg", "CPG"),
    ("blind-clear", "blind, clear-water chunk"),
    ("blind-random", "blind, random chunks"),
];
/// Each controller's colour, in `CONTROLLERS`' order.
const COLOURS: [usize; 4] = [
    colour::REPRODUCTION,
    colour::DEMONSTRATION,
    colour::GREY,
    colour::ORANGE,
];
/// The paper's Fig. 10 draws a swim's last 2000 steps in red.
const TAIL: usize = 2000;

/// One swim's trace, as its file stores it.
struct Swim {
    table: Table,
    time: Vec<f64>,
    head: [Vec<f64>; 2],
}

impl Swim {
    fn read(path: &Path) -> Result<Swim> {
        let table = Table::read(path)?;
        Ok(Swim {
            time: table.column("time")?,
            head: [table.column("head_x")?, table.column("head_y")?],
            table,
        })
    }

    fn head(&self, k: usize) -> [f64; 2] {
        [self.head[0][k], self.head[1][k]]
    }

    /// The control period, s.
    fn period(&self) -> f64 {
        match self.time.as_slice() {
            [a, b, ..] if b > a => b - a,
            _ => 0.02,
        }
    }
}

/// A swim run's figures.
pub(crate) fn figures(folder: &Path) -> Result<Vec<Drawn>> {
    let summary: SwimSummary = stored::summary(folder)?;
    let trials = summary.per_trial.len();
    let [x, y] = summary.pool;
    let area = Area {
        x: (x[0], x[1]),
        y: (y[0], y[1]),
    };
    let swims: Vec<Vec<Swim>> = (0..trials)
        .map(|i| {
            CONTROLLERS
                .iter()
                .map(|(suffix, _)| {
                    Swim::read(&folder.join(format!("traces/trial-{i:02}-{suffix}.csv")))
                })
                .collect()
        })
        .collect::<Result<_>>()?;
    let typical = representative(&summary.per_trial);
    let mut drawn = Vec::new();
    if let Some(t) = typical {
        drawn.push(paths(&swims, &[t], &area, "paths", Some(t)));
    }
    drawn.push(aggregate(&summary.per_trial));
    if let Some(t) = typical {
        drawn.push(clearance(&swims, &[t], &area, "clearance"));
        drawn.push(joints(&swims[t], t)?);
    }
    let all: Vec<usize> = (0..trials).collect();
    drawn.push(som_figure(folder, None)?);
    for mut sheet in [
        paths(&swims, &all, &area, "paths-all", None),
        clearance(&swims, &all, &area, "clearance-all"),
    ] {
        sheet.supplement = true;
        drawn.push(sheet);
    }
    Ok(drawn)
}

/// The start whose HSOME coverage is the median over the starts (the lower of the two
/// middle ones for an even count); `None` without starts.
fn representative(trials: &[SwimTrialResult]) -> Option<usize> {
    let mut order: Vec<usize> = (0..trials.len()).collect();
    order.sort_by(|&a, &b| {
        trials[a]
            .hsome
            .coverage
            .total_cmp(&trials[b].hsome.coverage)
            .then(a.cmp(&b))
    });
    order.get(trials.len().saturating_sub(1) / 2).copied()
}

/// The head's path of each controller in the trials `which`, the last [`TAIL`] control
/// periods in another colour, the walls in grey; `typical` names the representative start.
fn paths(
    swims: &[Vec<Swim>],
    which: &[usize],
    area: &Area,
    stem: &str,
    typical: Option<usize>,
) -> Drawn {
    let pool = pool_rects(area);
    let mut panels = Vec::new();
    let mut tail_seconds = 0.0;
    for &i in which {
        for (swim, (_, name)) in swims[i].iter().zip(CONTROLLERS) {
            let points: Vec<[f64; 2]> = (0..swim.time.len()).map(|k| swim.head(k)).collect();
            let split = points.len().saturating_sub(TAIL);
            tail_seconds = (points.len() - split) as f64 * swim.period();
            let markers = start_and_end(&points);
            panels.push(Panel {
                title: format!("trial {i}: {name}"),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                lines: vec![
                    Line {
                        label: "head's path".into(),
                        points: points[..(split + 1).min(points.len())].to_vec(),
                        color: colour::REPRODUCTION,
                        ..Line::default()
                    },
                    Line {
                        label: format!("its last {tail_seconds:.0} s"),
                        points: points[split..].to_vec(),
                        color: colour::HIGHLIGHT,
                        ..Line::default()
                    },
                ],
                rects: pool.clone(),
                markers,
                equal_aspect: true,
                ..Panel::default()
            });
        }
    }
    let (title, whose) = match typical {
        Some(t) => (
            format!(
                "The salamander's head in the aquarium, trial {t}: HSOME, the CPG and two blind baselines"
            ),
            format!(
                "Trial {t}, the start whose HSOME coverage is the median of the {} starts \
                 (every start: `paths-all`).",
                swims.len()
            ),
        ),
        None => (
            "Every start: the salamander's head in the aquarium".to_owned(),
            format!("All {} starts, a row each.", swims.len()),
        ),
    };
    Drawn {
        stem: stem.into(),
        supplement: false,
        figure: Figure {
            title,
            panels,
            columns: 4,
            panel_size: (420, 520),
        },
        caption: format!(
            "{whose} Each controller swims from the same start; grey: the walls; the last \
             {tail_seconds:.0} s in vermilion (the paper's Fig. 10 marks its last 2000 steps so)."
        ),
    }
}

/// Every start's coverage, wall contacts per minute and speed, per controller.
fn aggregate(trials: &[SwimTrialResult]) -> Drawn {
    type Measure = (&'static str, &'static str, fn(&SwimMeasures) -> f64);
    let measures: [Measure; 3] = [
        ("coverage", "share of the pool's cells (%)", |m| {
            100.0 * m.coverage
        }),
        ("wall contacts", "contacts per minute", |m| {
            m.contacts_per_minute
        }),
        ("speed", "mean speed (m/s)", |m| m.speed),
    ];
    fn of(t: &SwimTrialResult, c: usize) -> &SwimMeasures {
        match c {
            0 => &t.hsome,
            1 => &t.baseline,
            2 => &t.blind_clear,
            _ => &t.blind_random,
        }
    }
    let panels = measures
        .iter()
        .map(|(title, unit, get)| {
            let mut lines = Vec::new();
            let mut markers = Vec::new();
            for (c, (_, name)) in CONTROLLERS.iter().enumerate() {
                let values: Vec<f64> = trials.iter().map(|t| get(of(t, c))).collect();
                let (boxed, dots) = box_plot(c as f64, &values, name, COLOURS[c]);
                lines.extend(boxed);
                markers.extend(dots);
            }
            Panel {
                title: (*title).to_owned(),
                x_label: "controller".into(),
                y_label: (*unit).to_owned(),
                lines,
                markers,
                x_range: Some((-0.6, CONTROLLERS.len() as f64 - 0.4)),
                ticks: Some((CONTROLLERS.len(), 8)),
                x_names: vec![
                    "HSOME".into(),
                    "CPG".into(),
                    "blind, clear".into(),
                    "blind, random".into(),
                ],
                ..Panel::default()
            }
        })
        .collect();
    Drawn {
        stem: "controllers".into(),
        supplement: false,
        figure: Figure {
            title: format!(
                "Every start's swim by controller: coverage, wall contacts, speed ({} starts)",
                trials.len()
            ),
            panels,
            columns: 3,
            panel_size: (520, 420),
        },
        caption: format!(
            "Over the {} starts (each controller from the same starts): the box spans the \
             middle half, the bar is the median, the whiskers reach the 5th and 95th \
             percentiles; below 30 starts each start is also a dot. Coverage: the share of \
             the pool's cells the head entered; wall contacts: episodes of touching a wall \
             per minute; speed: the head's mean over 1-s windows.",
            trials.len()
        ),
    }
}

/// The head's distance to the nearest wall over time, one panel per trial in `which`.
fn clearance(swims: &[Vec<Swim>], which: &[usize], area: &Area, stem: &str) -> Drawn {
    let title = match which {
        [t] => format!("The head's distance to the nearest wall, trial {t}"),
        _ => "The head's distance to the nearest wall, every start".to_owned(),
    };
    Drawn {
        stem: stem.into(),
        supplement: false,
        figure: Figure {
            title,
            panels: which
                .iter()
                .map(|&i| Panel {
                    title: format!("trial {i}"),
                    x_label: "time (s)".into(),
                    y_label: "clearance (m)".into(),
                    lines: swims[i]
                        .iter()
                        .zip(CONTROLLERS)
                        .zip(COLOURS)
                        .map(|((swim, (_, name)), color)| Line {
                            label: name.into(),
                            points: (0..swim.time.len())
                                .step_by(5)
                                .map(|k| [swim.time[k], area.clearance(swim.head(k))])
                                .collect(),
                            color,
                            ..Line::default()
                        })
                        .collect(),
                    ..Panel::default()
                })
                .collect(),
            columns: 1,
            panel_size: (1100, 260),
        },
        caption: "Every fifth control period; 0 is touching a wall.".into(),
    }
}

/// The observation and the six spine joints of trial `t`'s HSOME swim over 20 s, from 5 s
/// before the eyes first see a wall (the patterns change with the observation).
fn joints(trial: &[Swim], t: usize) -> Result<Drawn> {
    let Some(swim) = trial.first() else {
        return Ok(Drawn {
            stem: "joints".into(),
            supplement: false,
            figure: Figure {
                title: "No swims".into(),
                panels: Vec::new(),
                columns: 1,
                panel_size: (900, 170),
            },
            caption: String::new(),
        });
    };
    let period = swim.period();
    let observation = swim.table.column(&format!("obs.{}", OBSERVATION[0].name))?;
    let window = (20.0 / period).round() as usize;
    let lead = (5.0 / period).round() as usize;
    let sighting = observation.iter().position(|o| o.abs() > 0.05).unwrap_or(0);
    let from = sighting.saturating_sub(lead);
    let to = (from + window).min(observation.len());
    let series = |title: String, unit: &str, values: &[f64]| Panel {
        title,
        x_label: "time (s)".into(),
        y_label: unit.to_owned(),
        lines: vec![Line {
            points: (from..to).map(|k| [swim.time[k], values[k]]).collect(),
            color: colour::REPRODUCTION,
            ..Line::default()
        }],
        // A 170-px panel reads five angle labels, not ten.
        ticks: Some((12, 5)),
        ..Panel::default()
    };
    let mut panels = vec![series(
        "observation: proximity right − left".into(),
        "difference (m)",
        &observation,
    )];
    for (j, name) in ACTION_CHANNELS.iter().take(6).enumerate() {
        let angle = swim.table.column(&format!("q.{name}"))?;
        panels.push(series(
            format!("spine joint {} (head to tail)", j + 1),
            "angle (rad)",
            &angle,
        ));
    }
    Ok(Drawn {
        stem: "joints".into(),
        supplement: false,
        figure: Figure {
            title: format!("HSOME's observation and spine angles near the first wall (trial {t})"),
            panels,
            columns: 1,
            panel_size: (900, 170),
        },
        caption: format!(
            "From 5 s before an eye first sees a wall, 20 s of trial {t}'s HSOME swim: the \
             oscillation changes with the observation (the paper's Fig. 11)."
        ),
    })
}

/// The pool's walls as thin rectangles around its floor.
fn pool_rects(area: &Area) -> Vec<[[f64; 2]; 2]> {
    let ((x0, x1), (y0, y1)) = (area.x, area.y);
    let w = 0.05;
    vec![
        [[x0 - w, y0 - w], [x1 + w, y0]],
        [[x0 - w, y1], [x1 + w, y1 + w]],
        [[x0 - w, y0], [x0, y1]],
        [[x1, y0], [x1 + w, y1]],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(coverage: [f64; 4]) -> SwimTrialResult {
        let m = |c: f64| SwimMeasures {
            coverage: c,
            speed: 0.1 + c,
            contacts_per_minute: 1.0 - c,
            ..SwimMeasures::default()
        };
        SwimTrialResult {
            hsome: m(coverage[0]),
            baseline: m(coverage[1]),
            blind_clear: m(coverage[2]),
            blind_random: m(coverage[3]),
            ..SwimTrialResult::default()
        }
    }

    #[test]
    fn the_representative_start_is_hsomes_median_coverage() {
        let trials: Vec<SwimTrialResult> = [0.5, 0.1, 0.9, 0.3, 0.7]
            .into_iter()
            .map(|c| trial([c, 0.5, 0.2, 0.2]))
            .collect();
        assert_eq!(representative(&trials), Some(0));
        assert_eq!(
            representative(&trials[1..]),
            Some(2),
            "the lower middle of four"
        );
        assert_eq!(representative(&[]), None);
    }

    #[test]
    fn every_controller_is_a_box_of_every_start_with_each_start_a_dot() {
        let trials: Vec<SwimTrialResult> = (0..5)
            .map(|i| trial([0.2 + 0.1 * f64::from(i), 0.6, 0.3, 0.1]))
            .collect();
        let f = aggregate(&trials).figure;
        assert_eq!(f.panels.len(), 3);
        let coverage = &f.panels[0];
        assert_eq!(coverage.x_names.len(), 4);
        // Four lines a box (box, median, two whiskers) per controller, a dot per start.
        assert_eq!(coverage.lines.len(), 16);
        assert_eq!(coverage.markers.len(), 20);
        // HSOME's median coverage is its third start's, in percent.
        let median = &coverage.lines[1].points;
        assert!((median[0][1] - 40.0).abs() < 1e-9, "{median:?}");
        assert_eq!(coverage.lines[0].label, "HSOME");
    }
}
