//! A tapping run's figures, drawn from the run folder's own files (`summary.json`,
//! `traces/`, `demonstrations/`, `model.xml`), so `hsome plot` redraws them exactly.
//!
//! Below [`EACH_TRIAL_BELOW`] trials a figure draws every trial's line: a percentile band
//! over a handful of trials would claim a distribution it has not seen. Demonstrations are
//! black (a wide grey line under a path), reproductions the colour of their tap count, so
//! the two stay apart where they coincide and for every kind of colour vision.

use anyhow::{Context, Result};
use sim_mujoco::contact::EpisodeRule;
use sim_mujoco::tapping::{ACTION_CHANNELS, TappingWorld};
use std::collections::BTreeMap;
use std::path::Path;

use super::metrics::Outcome;
use super::summary::TappingSummary;
use crate::plots::{Figure, Line, Marker, Panel, Shape, colour, quantile, start_and_end};
use crate::report::stored::{self, Table};
use crate::report::{Drawn, som_figure};

/// Fewer trials than this are drawn one line each; more as a median and a band.
pub(super) const EACH_TRIAL_BELOW: usize = 10;
/// The demonstrations' colour in every tapping figure.
const DEMONSTRATION: usize = colour::BLACK;
/// The skin's total reading may differ from the fingertip's by this much (N) before it is
/// drawn as a panel of its own.
const SAME_FORCE: f64 = 0.01;

/// A tapping run's figures.
pub(crate) fn figures(folder: &Path) -> Result<Vec<Drawn>> {
    let summary: TappingSummary = stored::summary(folder)?;
    let trials: Vec<Trial> = summary
        .per_trial
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let name = format!("trial-{i:02}.csv");
            Ok(Trial {
                index: i,
                taps: t.taps,
                diverged: t.outcome == Outcome::Diverged,
                trace: Series::read(&folder.join("traces").join(&name), true)?,
                demo: Series::read(&folder.join("demonstrations").join(&name), false)?,
            })
        })
        .collect::<Result<_>>()?;
    let model = folder.join("model.xml");
    let taxels = TappingWorld::load(&model)
        .with_context(|| format!("{}: the run's world, for the skin's place", model.display()))?
        .taxel_positions();
    let mut drawn = draw(&trials, &taxels);
    // The first map is trial 0's (or the pooled one, which trial 0 recalls from).
    let winners: Option<Vec<usize>> = trials.first().map(|t| {
        t.trace
            .per_decision(&t.trace.node)
            .iter()
            .map(|p| p[1] as usize)
            .collect()
    });
    drawn.push(som_figure(
        folder,
        winners.as_deref().map(|w| ("trial 0", w)),
    )?);
    Ok(drawn)
}

/// The figures of `trials`, the receiver's skin at `taxels`.
fn draw(trials: &[Trial], taxels: &[[f64; 3]]) -> Vec<Drawn> {
    let groups = by_taps(trials);
    vec![
        profiles(trials, &groups),
        historical_match(&groups),
        task_space(trials, &groups, taxels),
    ]
}

/// One trial as its files store it.
struct Trial {
    index: usize,
    taps: usize,
    diverged: bool,
    trace: Series,
    demo: Series,
}

/// The columns of a trace or demonstration recording the figures use.
#[derive(Default)]
struct Series {
    time: Vec<f64>,
    shoulder: Vec<f64>,
    elbow: Vec<f64>,
    fingertip: Vec<f64>,
    skin: Vec<f64>,
    tip: [Vec<f64>; 3],
    /// Per control period of a reproduction (empty for a demonstration): the decision in
    /// force, its winner's historical match and the best other candidate's.
    decision: Vec<f64>,
    hm: Vec<f64>,
    hm_runner_up: Vec<f64>,
    /// The bottom node that won the decision.
    node: Vec<f64>,
}

impl Series {
    fn read(path: &Path, reproduction: bool) -> Result<Series> {
        let table = Table::read(path)?;
        let time = table.column("time")?;
        let start = time.first().copied().unwrap_or(0.0);
        let decisions = |name: &str| {
            if reproduction {
                table.column(name)
            } else {
                Ok(Vec::new())
            }
        };
        Ok(Series {
            time: time.iter().map(|t| t - start).collect(),
            shoulder: table.column(&format!("q.{}", ACTION_CHANNELS[0]))?,
            elbow: table.column(&format!("q.{}", ACTION_CHANNELS[3]))?,
            fingertip: table.column("fingertip")?,
            skin: table.column("skin")?,
            tip: [
                table.column("tip_x")?,
                table.column("tip_y")?,
                table.column("tip_z")?,
            ],
            decision: decisions("decision")?,
            node: decisions("node")?,
            hm: decisions("hm")?,
            hm_runner_up: decisions("hm_runner_up")?,
        })
    }

    fn pairs(&self, values: &[f64]) -> Vec<(f64, f64)> {
        self.time
            .iter()
            .copied()
            .zip(values.iter().copied())
            .collect()
    }

    /// `values` once per decision (the first control period of each).
    fn per_decision(&self, values: &[f64]) -> Vec<[f64; 2]> {
        let mut points: Vec<[f64; 2]> = Vec::new();
        for (&d, &v) in self.decision.iter().zip(values) {
            if points.last().is_none_or(|p| p[0] < d) {
                points.push([d, v]);
            }
        }
        points
    }

    /// The fingertip where each skin contact (the teacher's rule) pressed hardest, in the
    /// task-space axes `a` and `b`.
    fn contacts(&self, a: usize, b: usize) -> Vec<[f64; 2]> {
        EpisodeRule::default()
            .episodes(&self.skin)
            .into_iter()
            .filter_map(|e| {
                let peak = e.max_by(|&i, &j| self.skin[i].total_cmp(&self.skin[j]))?;
                Some([*self.tip[a].get(peak)?, *self.tip[b].get(peak)?])
            })
            .collect()
    }
}

/// The trials that did not diverge, grouped by tap count, fewest taps first.
fn by_taps(trials: &[Trial]) -> Vec<(usize, Vec<&Trial>)> {
    let mut groups: BTreeMap<usize, Vec<&Trial>> = BTreeMap::new();
    for t in trials.iter().filter(|t| !t.diverged) {
        groups.entry(t.taps).or_default().push(t);
    }
    groups.into_iter().collect()
}

/// The colour of the reproductions that tapped `taps` times, the same in every figure.
fn tap_colour(taps: usize) -> usize {
    match taps {
        0 => colour::ORANGE,
        1 => colour::HIGHLIGHT,
        2 => colour::REPRODUCTION,
        3 => colour::PURPLE,
        _ => colour::SKY,
    }
}

pub(super) fn taps_label(taps: usize) -> String {
    format!("{taps} {}", if taps == 1 { "tap" } else { "taps" })
}

/// `1 trial`, `2 trials`.
pub(super) fn n_trials(n: usize) -> String {
    format!("{n} {}", if n == 1 { "trial" } else { "trials" })
}

/// Median and 5th-95th percentile band of several time series on a common grid, each
/// holding its last value once it ends (the arm stays where it stopped).
fn envelope(series: &[Vec<(f64, f64)>], dt: f64) -> (Vec<[f64; 2]>, Vec<[f64; 3]>) {
    let end = series
        .iter()
        .filter_map(|s| s.last().map(|p| p.0))
        .fold(0.0, f64::max);
    let steps = (end / dt).ceil() as usize + 1;
    let mut median = Vec::with_capacity(steps);
    let mut band = Vec::with_capacity(steps);
    let mut cursors = vec![0usize; series.len()];
    for k in 0..steps {
        let t = k as f64 * dt;
        let mut values: Vec<f64> = series
            .iter()
            .zip(cursors.iter_mut())
            .filter(|(s, _)| !s.is_empty())
            .map(|(s, c)| {
                while *c + 1 < s.len() && s[*c + 1].0 <= t + 1e-9 {
                    *c += 1;
                }
                s[*c].1
            })
            .filter(|v| v.is_finite())
            .collect();
        let (Some(m), Some(lo), Some(hi)) = (
            quantile(&mut values, 0.5),
            quantile(&mut values, 0.05),
            quantile(&mut values, 0.95),
        ) else {
            continue;
        };
        median.push([t, m]);
        band.push([t, lo, hi]);
    }
    (median, band)
}

/// `series` (one per trial) as lines of `color`: each trial's below [`EACH_TRIAL_BELOW`],
/// else the median with its 5th-95th percentile band.
fn spread(
    what: &str,
    series: &[Vec<(f64, f64)>],
    dt: f64,
    color: usize,
    dashed: bool,
) -> Vec<Line> {
    let n = series.len();
    if n < EACH_TRIAL_BELOW {
        let label = format!("{what} (each of {})", n_trials(n));
        return series
            .iter()
            .map(|s| Line {
                label: label.clone(),
                points: s.iter().map(|&(t, v)| [t, v]).collect(),
                color,
                dashed,
                ..Line::default()
            })
            .collect();
    }
    let (points, band) = envelope(series, dt);
    vec![Line {
        label: format!("{what} ({}; median, 5th–95th percentile)", n_trials(n)),
        points,
        band,
        color,
        dashed,
        ..Line::default()
    }]
}

/// The largest difference between the skin's total reading and the fingertip's, N, at any
/// sample of any recording.
fn skin_against_fingertip(trials: &[Trial]) -> f64 {
    trials
        .iter()
        .flat_map(|t| [&t.demo, &t.trace])
        .flat_map(|s| s.fingertip.iter().zip(&s.skin).map(|(f, k)| (f - k).abs()))
        .fold(0.0, f64::max)
}

fn profiles(trials: &[Trial], groups: &[(usize, Vec<&Trial>)]) -> Drawn {
    let dt = trials
        .first()
        .and_then(|t| t.demo.time.get(1).copied())
        .filter(|d| *d > 0.0)
        .unwrap_or(0.02);
    let panel = |title: &str, y_label: &str, f: &dyn Fn(&Series) -> &Vec<f64>| {
        let demos: Vec<Vec<(f64, f64)>> = trials.iter().map(|t| t.demo.pairs(f(&t.demo))).collect();
        let mut lines = spread("demonstrations", &demos, dt, DEMONSTRATION, false);
        for (taps, group) in groups {
            let repro: Vec<Vec<(f64, f64)>> =
                group.iter().map(|t| t.trace.pairs(f(&t.trace))).collect();
            let what = format!("reproductions with {}", taps_label(*taps));
            lines.extend(spread(&what, &repro, dt, tap_colour(*taps), true));
        }
        Panel {
            title: title.to_owned(),
            x_label: "time (s)".into(),
            y_label: y_label.to_owned(),
            lines,
            ..Panel::default()
        }
    };
    let mut panels = vec![
        panel("(a) shoulder pitch", "angle (rad)", &|s| &s.shoulder),
        panel("(b) elbow roll", "angle (rad)", &|s| &s.elbow),
    ];
    let differ = skin_against_fingertip(trials);
    let skin = if differ <= SAME_FORCE {
        panels.push(panel(
            "(c) fingertip touch sensor = receiver's skin",
            "force (N)",
            &|s| &s.fingertip,
        ));
        format!(
            "The receiver's skin (all taxels) reads the fingertip's force to within {differ:.3} \
             N at every sample of every trial (the fingertip is all that touches it), so (c) \
             is both."
        )
    } else {
        panels.push(panel("(c) fingertip touch sensor", "force (N)", &|s| {
            &s.fingertip
        }));
        panels.push(panel(
            "(d) receiver's skin, all taxels",
            "force (N)",
            &|s| &s.skin,
        ));
        format!(
            "The skin and the fingertip differ by up to {differ:.3} N: something other than \
             the fingertip touched the skin, or the fingertip touched something else."
        )
    };
    let columns = if panels.len() == 3 { 3 } else { 2 };
    let drawn_as = if trials.len() < EACH_TRIAL_BELOW {
        "Each trial is a line (fewer than 10 trials: no percentiles)".to_owned()
    } else {
        format!(
            "Lines are medians, bands the 5th to 95th percentile over trials, on a {dt:.3} s grid"
        )
    };
    Drawn {
        stem: "profiles".into(),
        supplement: false,
        figure: Figure {
            title: "Joint angles and touch: demonstrations and reproductions by tap count".into(),
            panels,
            columns,
            panel_size: (620, 340),
        },
        caption: format!(
            "{drawn_as}; a trial that ended early holds its last value. Demonstrations are \
             solid black, reproductions dashed in the colour of the taps they made (the \
             paper's Fig. 6 shows the double taps, Fig. 8 the single taps); trials that \
             diverged are left out. {skin}"
        ),
    }
}

fn historical_match(groups: &[(usize, Vec<&Trial>)]) -> Drawn {
    // Per decision: the winner's HM and the best HM of any other candidate (the margin by
    // which history chose), for the first trial of each tap count; the range of the
    // winner's HM over the group's trials as a band.
    let mut panels = Vec::new();
    for (taps, group) in groups {
        let Some(first) = group.first() else {
            continue;
        };
        let color = tap_colour(*taps);
        let winner = first.trace.per_decision(&first.trace.hm);
        let mut lines = Vec::new();
        if group.len() > 1 {
            let each: Vec<Vec<[f64; 2]>> = group
                .iter()
                .map(|t| t.trace.per_decision(&t.trace.hm))
                .collect();
            let longest = each.iter().map(Vec::len).max().unwrap_or(0);
            let band: Vec<[f64; 3]> = (0..longest)
                .filter_map(|k| {
                    let at: Vec<&[f64; 2]> = each.iter().filter_map(|e| e.get(k)).collect();
                    let x = at.first()?[0];
                    let lo = at.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
                    let hi = at.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
                    Some([x, lo, hi])
                })
                .collect();
            lines.push(Line {
                label: "winner, lowest to highest over the group's trials".into(),
                points: Vec::new(),
                band,
                color,
                ..Line::default()
            });
        }
        lines.push(Line {
            label: "winner, the group's first trial".into(),
            points: winner,
            color,
            ..Line::default()
        });
        lines.push(Line {
            label: "best other candidate, the group's first trial".into(),
            points: first.trace.per_decision(&first.trace.hm_runner_up),
            color: colour::GREY,
            dashed: true,
            ..Line::default()
        });
        panels.push(Panel {
            title: format!(
                "{} ({}): trial {}",
                taps_label(*taps),
                n_trials(group.len()),
                first.index
            ),
            x_label: "decision".into(),
            y_label: "historical match".into(),
            lines,
            y_range: Some((-0.02, 1.05)),
            ..Panel::default()
        });
    }
    // The paper's Fig. 7b sets a double tap's historical match beside a single tap's: with
    // one tap count there is nothing to set it beside, and the figure says so.
    let alone = match groups {
        [(taps, _)] => format!(
            " Every trial made {}, so there is no other tap count to compare with: the paper's \
             Fig. 7b sets a double tap beside a single tap (run the single-tap scenario, or \
             the historical match switched off with `--set reproduction.weights.lambda=1 --set \
             reproduction.weights.psi=0`, for the other side).",
            taps_label(*taps)
        ),
        _ => String::new(),
    };
    let title = match groups {
        [(taps, _)] => format!(
            "Historical match of the winning node per decision: every trial made {}, nothing \
             to compare",
            taps_label(*taps)
        ),
        _ => "Historical match of the winning node per decision, by tap count".to_owned(),
    };
    Drawn {
        stem: "historical-match".into(),
        supplement: false,
        figure: Figure {
            title,
            panels,
            columns: 1,
            panel_size: (900, 300),
        },
        caption: format!(
            "The historical match (0 to 1) of the node that won each decision, and the highest \
             of any other candidate: where they are close, the input match or the reward \
             decided (the paper's Fig. 7 shows the winner's for a double and a single tap).{alone}"
        ),
    }
}

fn task_space(trials: &[Trial], groups: &[(usize, Vec<&Trial>)], taxels: &[[f64; 3]]) -> Drawn {
    let path_panel = |title: &str, a: usize, b: usize, axes: (&str, &str)| {
        let path = |s: &Series| -> Vec<[f64; 2]> {
            s.tip[a]
                .iter()
                .zip(&s.tip[b])
                .map(|(&x, &y)| [x, y])
                .collect()
        };
        let mut lines: Vec<Line> = trials
            .iter()
            .map(|t| Line {
                label: "demonstrations (wide grey)".into(),
                points: path(&t.demo),
                color: colour::GREY,
                width: 7,
                ..Line::default()
            })
            .collect();
        let mut markers: Vec<Marker> = taxels
            .iter()
            .map(|p| Marker {
                label: "receiver's skin: taxel centres".into(),
                at: [p[a], p[b]],
                shape: Shape::Square,
                color: colour::SKY,
                size: 5.0,
                hollow: true,
            })
            .collect();
        for (taps, group) in groups {
            let color = tap_colour(*taps);
            for t in group {
                lines.push(Line {
                    label: format!("reproductions with {}", taps_label(*taps)),
                    points: path(&t.trace),
                    color,
                    ..Line::default()
                });
                markers.extend(t.trace.contacts(a, b).into_iter().map(|at| Marker {
                    label: format!("skin contacts with {}: hardest press", taps_label(*taps)),
                    at,
                    shape: Shape::Circle,
                    color,
                    size: 9.0,
                    hollow: false,
                }));
            }
        }
        if let Some(t) = trials.first() {
            markers.extend(start_and_end(&path(&t.demo)));
        }
        Panel {
            title: title.to_owned(),
            x_label: axes.0.to_owned(),
            y_label: axes.1.to_owned(),
            lines,
            markers,
            equal_aspect: true,
            ..Panel::default()
        }
    };
    Drawn {
        stem: "task-space".into(),
        supplement: false,
        figure: Figure {
            title: "Fingertip path in task space: every trial, and where it pressed the skin"
                .into(),
            panels: vec![
                path_panel("(a) side view", 0, 2, ("x (m)", "z (m)")),
                path_panel("(b) top view", 0, 1, ("x (m)", "y (m)")),
            ],
            columns: 2,
            panel_size: (560, 460),
        },
        caption: format!(
            "Each of the {} trials' fingertip path in world coordinates (the paper's Fig. 9): \
             demonstrations wide and grey, reproductions thin in the colour of their tap count \
             on top, so a reproduction that retraces its demonstration shows as a coloured \
             line inside a grey one. Dots: where each skin contact (counted as the teacher \
             counts taps) pressed hardest; squares: the centres of the receiver's skin \
             taxels; start and end of the first demonstration marked. Equal scales on both \
             axes.",
            trials.len()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial whose arm follows `f(time)` and presses the skin during `press` (s).
    fn trial(index: usize, taps: usize, shift: f64, press: &[(f64, f64)]) -> Trial {
        let series = |reproduction: bool| {
            let time: Vec<f64> = (0..200).map(|k| f64::from(k) * 0.02).collect();
            let force: Vec<f64> = time
                .iter()
                .map(|&t| {
                    if press.iter().any(|&(a, b)| (a..b).contains(&t)) {
                        2.0
                    } else {
                        0.0
                    }
                })
                .collect();
            let wave: Vec<f64> = time.iter().map(|&t| (t + shift).sin()).collect();
            Series {
                shoulder: wave.clone(),
                elbow: wave.iter().map(|v| -v).collect(),
                fingertip: force.clone(),
                skin: force,
                tip: [
                    wave.clone(),
                    vec![0.1; time.len()],
                    wave.iter().map(|v| 0.2 * v).collect(),
                ],
                decision: if reproduction {
                    (0..time.len()).map(|k| (k / 5) as f64).collect()
                } else {
                    Vec::new()
                },
                hm: if reproduction {
                    vec![0.5 + 0.1 * shift; time.len()]
                } else {
                    Vec::new()
                },
                hm_runner_up: if reproduction {
                    vec![0.3; time.len()]
                } else {
                    Vec::new()
                },
                node: Vec::new(),
                time,
            }
        };
        Trial {
            index,
            taps,
            diverged: false,
            trace: series(true),
            demo: series(false),
        }
    }

    fn double(index: usize) -> Trial {
        trial(index, 2, 0.01 * index as f64, &[(1.0, 1.3), (2.0, 2.3)])
    }

    fn labels(panel: &Panel) -> Vec<&str> {
        panel.lines.iter().map(|l| l.label.as_str()).collect()
    }

    #[test]
    fn profiles_draw_each_trial_below_ten_and_a_band_from_ten() {
        let few: Vec<Trial> = (0..3).map(double).collect();
        let f = &profiles(&few, &by_taps(&few)).figure;
        let a = &f.panels[0];
        assert_eq!(a.lines.len(), 6, "{:?}", labels(a));
        assert!(a.lines.iter().all(|l| l.band.is_empty()));
        assert!(labels(a).contains(&"demonstrations (each of 3 trials)"));
        let many: Vec<Trial> = (0..12).map(double).collect();
        let f = &profiles(&many, &by_taps(&many)).figure;
        let a = &f.panels[0];
        assert_eq!(a.lines.len(), 2, "{:?}", labels(a));
        assert!(a.lines.iter().all(|l| !l.band.is_empty()));
        // Demonstrations and reproductions are told apart by hue and by dashing.
        assert_ne!(a.lines[0].color, a.lines[1].color);
        assert!(!a.lines[0].dashed && a.lines[1].dashed);
    }

    #[test]
    fn the_skin_is_drawn_apart_only_when_it_reads_otherwise_than_the_fingertip() {
        let mut trials: Vec<Trial> = (0..2).map(double).collect();
        let drawn = profiles(&trials, &by_taps(&trials));
        assert_eq!(drawn.figure.panels.len(), 3);
        assert!(
            drawn.caption.contains("within 0.000 N"),
            "{}",
            drawn.caption
        );
        trials[1].trace.skin[150] = 0.5;
        let drawn = profiles(&trials, &by_taps(&trials));
        assert_eq!(drawn.figure.panels.len(), 4);
        assert!(
            drawn.caption.contains("differ by up to 0.500 N"),
            "{}",
            drawn.caption
        );
    }

    #[test]
    fn historical_match_says_when_there_is_nothing_to_compare() {
        let alone: Vec<Trial> = (0..3).map(double).collect();
        let drawn = historical_match(&by_taps(&alone));
        assert!(
            drawn.figure.title.contains("nothing to compare"),
            "{}",
            drawn.figure.title
        );
        assert!(drawn.caption.contains("no other tap count"));
        // The group's spread is a band, not lines hidden under the first trial's.
        let band = &drawn.figure.panels[0].lines[0].band;
        assert!(band.iter().all(|b| b[1] < b[2]), "{band:?}");

        let mut both = alone;
        both.push(trial(3, 1, 0.0, &[(1.0, 1.3)]));
        let drawn = historical_match(&by_taps(&both));
        assert_eq!(drawn.figure.panels.len(), 2);
        assert!(!drawn.figure.title.contains("nothing to compare"));
        assert!(drawn.figure.panels[0].title.starts_with("1 tap (1 trial)"));
    }

    #[test]
    fn task_space_draws_every_path_its_contacts_and_the_skin() {
        let trials: Vec<Trial> = (0..3).map(double).collect();
        let taxels = [[0.0, 0.1, 0.2], [0.01, 0.1, 0.2]];
        let f = task_space(&trials, &by_taps(&trials), &taxels).figure;
        let side = &f.panels[0];
        // Three demonstrations under three reproductions, wide under thin.
        assert_eq!(side.lines.len(), 6);
        assert!(
            side.lines[..3]
                .iter()
                .all(|l| l.width > side.lines[3].width)
        );
        let count = |label: &str| {
            side.markers
                .iter()
                .filter(|m| m.label.starts_with(label))
                .count()
        };
        assert_eq!(count("skin contacts with 2 taps"), 6, "two per trial");
        assert_eq!(count("receiver's skin"), 2);
        // A contact is marked where the fingertip was at its hardest press.
        let contact = side
            .markers
            .iter()
            .find(|m| m.label.starts_with("skin contacts"))
            .unwrap();
        let t = &trials[0].trace;
        assert!(t.tip[0].contains(&contact.at[0]) && t.tip[2].contains(&contact.at[1]));
    }
}
