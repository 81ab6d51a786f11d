//! What a tapping run writes: the resolved scenario and hierarchy configuration, the
//! demonstrations, the trained hierarchies, one trace per trial, `summary.json` (results
//! only, deterministic), `timing.json`, `report.md` and the figures.

use super::task::OBSERVATION;
use crate::trace;
use anyhow::{Context, Result};
use hsome_core::readable;
use sim_mujoco::tapping::ACTION_CHANNELS;
use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::metrics::Outcome;
use super::plan::{TappingPlan, Training};
use super::runner::TappingRun;
use super::summary::TappingSummary;
use super::trace::TraceRow;
use crate::plan::{Plan, ScaledFrom};
use crate::plots::{Figure, Line, Panel, colour, quantile, start_and_end};
use crate::report::stored::{self, Table};
use crate::report::{Drawn, Written, save_report_figures, write_csv, write_inputs, write_som};
use crate::run_folder::RunFolder;
use sim_mujoco::demonstrator::TapDemonstration;
use std::path::Path;

/// Writes the run folder's contents; returns the outcome table and whether the criteria
/// were met.
pub fn write(
    folder: &RunFolder,
    plan: &Plan<TappingPlan>,
    run: &TappingRun,
    threads: usize,
) -> Result<Written> {
    let s = &plan.experiment;
    write_inputs(folder, plan, &run.training)?;
    for (i, h) in run.hierarchies.iter().enumerate() {
        let name = match s.training {
            Training::PerTrial => format!("hierarchies/trial-{i:02}.json"),
            Training::Pooled => "hierarchy.json".to_owned(),
        };
        folder.write(&name, h.to_json_string())?;
    }
    let height = run
        .hierarchies
        .first()
        .map_or(0, hsome_core::Hierarchy::height);
    for (i, demo) in run.demonstrations.iter().enumerate() {
        write_demonstration(folder, &format!("demonstrations/trial-{i:02}.csv"), demo)?;
    }
    let demos = run.training.demonstrations();
    let maps = run
        .hierarchies
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let (name, shown) = match s.training {
                Training::PerTrial => (format!("trial-{i:02}"), demos.get(i..=i).unwrap_or(&[])),
                Training::Pooled => ("pooled".to_owned(), demos),
            };
            Ok((name, h.bottom_diagnostics(shown)?))
        })
        .collect::<Result<Vec<_>>>()?;
    write_som(folder, &maps)?;
    for (i, (trace, steps)) in run.traces.iter().zip(&run.node_steps).enumerate() {
        write_trace(
            folder,
            &format!("traces/trial-{i:02}.csv"),
            i,
            trace,
            height,
            steps,
        )?;
    }

    let summary = TappingSummary::of(plan, &run.results);
    let criteria_met = summary.criteria_met;
    folder.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let simulated: f64 = run
        .traces
        .iter()
        .filter_map(|t| t.last().map(|r| r.time))
        .sum();
    run.timing.write(folder, threads, simulated)?;
    let here = folder.path("");
    let (figures_md, _) = save_report_figures(&here, &here, figures(&here)?)?;
    let table = outcome_table(&summary, plan.scaled_from.as_ref());
    let timing_md = run.timing.markdown(threads);
    folder.write(
        "report.md",
        report(plan, &summary, &table, &[&timing_md, &figures_md]),
    )?;
    Ok(Written {
        table,
        criteria_met,
    })
}

/// `1 trial`, `2 trials`.
fn n_trials(n: usize) -> String {
    format!("{n} {}", if n == 1 { "trial" } else { "trials" })
}

/// A demonstration's full recording, one row per control period: what the teacher's
/// kinesthetic gesture measured, before it was sampled into `demonstrations.csv`.
fn write_demonstration(folder: &RunFolder, name: &str, demo: &TapDemonstration) -> Result<()> {
    let mut header = vec!["time".to_owned()];
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("q.{c}")));
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("target.{c}")));
    header.extend(["fingertip", "skin", "tip_x", "tip_y", "tip_z"].map(String::from));
    let rows = demo.recording.iter().map(|r| {
        std::iter::once(trace::time_text(r.time))
            .chain(
                r.joints
                    .into_iter()
                    .chain(r.target)
                    .chain([r.fingertip, r.skin])
                    .chain(r.fingertip_position)
                    .map(readable),
            )
            .collect()
    });
    write_csv(&folder.path(name), &header, rows)
}

/// `steps[node]`: the steps of the trial's demonstration that `node` encodes; `trial` fills
/// the first column, so traces can be concatenated.
fn write_trace(
    folder: &RunFolder,
    name: &str,
    trial: usize,
    rows: &[TraceRow],
    height: usize,
    steps: &[Vec<usize>],
) -> Result<()> {
    let path = folder.path(name);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut header = vec!["trial".to_owned(), "time".to_owned(), "decision".to_owned()];
    header.extend(OBSERVATION.iter().map(|c| format!("obs.{}", c.name)));
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("cmd.{c}")));
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("q.{c}")));
    header.extend(
        [
            "fingertip",
            "skin",
            "tip_x",
            "tip_y",
            "tip_z",
            "stray",
            "node",
            "node_steps",
            "im",
            "hm",
            "dr",
            "ap",
            "hm_runner_up",
        ]
        .map(String::from),
    );
    header.extend((0..height).map(|l| format!("winner.{l}")));
    let rows = rows.iter().map(|r| {
        let mut row = vec![
            trial.to_string(),
            trace::time_text(r.time),
            r.decision.to_string(),
        ];
        row.extend(r.observation.iter().copied().map(readable));
        row.extend(r.command.iter().chain(&r.joints).copied().map(readable));
        row.extend(
            [r.fingertip, r.skin]
                .iter()
                .chain(&r.fingertip_position)
                .copied()
                .map(readable),
        );
        row.push(u8::from(r.stray_contact).to_string());
        row.push(r.node.to_string());
        row.push(steps.get(r.node).map_or_else(String::new, |s| {
            s.iter().map(usize::to_string).collect::<Vec<_>>().join(" ")
        }));
        row.extend([r.im, r.hm, r.dr, r.ap, r.hm_runner_up].map(readable));
        row.extend(r.level_winners.iter().map(i64::to_string));
        row
    });
    crate::output::write_csv(&path, &header, rows)
}

fn outcome_table(s: &TappingSummary, scaled: Option<&ScaledFrom>) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "| taps | class | trials |\n|---|---|---|");
    let by = &s.outcomes_by_taps;
    for (taps, &n) in by.by_taps.iter().enumerate() {
        let class = match taps {
            0 => "no contact",
            1 => "single tap",
            2 => "double tap",
            _ => "other",
        };
        let _ = writeln!(t, "| {taps} | {class} | {n} |");
    }
    let _ = writeln!(t, "| — | diverged | {} |", by.diverged);
    let _ = writeln!(
        t,
        "\n*taps*: skin contacts the reproduction made, counted as the teacher counts its own; \
         *class*: the paper's name for that count (`outcomes` in summary.json), *diverged* \
         for a trial the simulation stopped; *trials*: how many ended so.\n"
    );
    let _ = writeln!(
        t,
        "{} of {} met the criteria ({}, rest within {} rad{}); {} needed{}: {}.",
        s.success,
        n_trials(s.trials),
        taps_label(s.criteria.taps),
        s.criteria.goal_tolerance,
        if s.criteria.sooner_than_demonstration {
            ", sooner than the demonstration"
        } else {
            ""
        },
        s.criteria.min_success,
        ScaledFrom::note(scaled),
        if s.criteria_met { "met" } else { "NOT met" }
    );
    let _ = writeln!(t, "tap counts: {:?}", s.tap_counts);
    let _ = writeln!(
        t,
        "single taps that reached rest, however long they took (the paper's count): {}",
        s.single_taps_reaching_rest
    );
    if let (Some(r), Some(d)) = (s.mean_time_to_goal, s.mean_demonstration_time_to_goal) {
        let _ = writeln!(
            t,
            "mean time to the rest pose: {r:.2} s (their demonstrations: {d:.2} s)"
        );
    }
    t
}

fn report(plan: &Plan<TappingPlan>, s: &TappingSummary, table: &str, sections: &[&str]) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# {}\n\n{}\n", plan.name, plan.description);
    let w = s.weights;
    let _ = writeln!(
        r,
        "Selection weights λ = {}, ψ = {}, φ = {}; {} trials; seed {}; training {}.\n",
        w.lambda,
        w.psi,
        w.phi,
        s.trials,
        s.seed,
        match s.training {
            Training::PerTrial => "per trial",
            Training::Pooled => "pooled",
        }
    );
    let _ = writeln!(r, "## Outcomes\n\n{table}");
    let _ = writeln!(
        r,
        "## Trials\n\n| trial | taps | outcome | rest error (rad) | time to rest (s) | demo (s) | touching other than skin (s) | in step | success |\n|---|---|---|---|---|---|---|---|---|"
    );
    for t in &s.per_trial {
        let time = |v: Option<f64>| v.map_or("—".to_owned(), |v| format!("{v:.2}"));
        let _ = writeln!(
            r,
            "| {} | {} | {} | {:.3} | {} | {} | {:.2} | {:.2} | {} |",
            t.trial,
            t.taps,
            t.outcome.name(),
            t.rest_error,
            time(t.time_to_goal),
            time(t.demonstration_time_to_goal),
            t.stray_contact_time,
            t.lockstep,
            if t.success { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        r,
        "\n*trial*: the trial's number (its trace is `traces/trial-NN.csv`); *taps*: skin \
         contacts made; *outcome*: the class of the outcome table; *rest error*: the largest \
         joint's distance to the demonstrated rest pose at the end; *time to rest*: from the \
         start until the arm came within the goal tolerance of rest for good (— if never); \
         *demo*: the same for the trial's demonstration; *touching other than skin*: time the \
         arm touched anything but the receiver's skin; *in step*: the share of decisions whose \
         winner encodes a demonstration step within 2 of the decision's own; *success*: the \
         criteria were met.\n"
    );
    for section in sections {
        let _ = writeln!(r, "{section}");
    }
    r
}

/// A tapping run's figures, from the folder's `summary.json`, `traces/trial-NN.csv` and
/// `demonstrations/trial-NN.csv`.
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
                trace: Series::read(&folder.join("traces").join(&name))?,
                demo: Series::read(&folder.join("demonstrations").join(&name))?,
            })
        })
        .collect::<Result<_>>()?;
    let groups = by_taps(&trials);
    Ok(vec![
        profiles(&trials, &groups),
        historical_match(&groups)?,
        task_space(&trials, &groups),
    ])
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
struct Series {
    table: Table,
    time: Vec<f64>,
    shoulder: Vec<f64>,
    elbow: Vec<f64>,
    fingertip: Vec<f64>,
    skin: Vec<f64>,
    tip: [Vec<f64>; 3],
}

impl Series {
    fn read(path: &Path) -> Result<Series> {
        let table = Table::read(path)?;
        let time = table.column("time")?;
        let start = time.first().copied().unwrap_or(0.0);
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
            table,
        })
    }

    fn pairs(&self, values: &[f64]) -> Vec<(f64, f64)> {
        self.time
            .iter()
            .copied()
            .zip(values.iter().copied())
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

fn taps_label(taps: usize) -> String {
    format!("{taps} {}", if taps == 1 { "tap" } else { "taps" })
}

/// Median and 5th-95th percentile band of several time series on a common grid, each
/// holding its last value once it ends (the arm stays where it stopped). Percentiles of
/// non-negative readings stay non-negative.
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

const BAND: &str = "median, 5th–95th percentile";

fn profiles(trials: &[Trial], groups: &[(usize, Vec<&Trial>)]) -> Drawn {
    let dt = trials
        .first()
        .and_then(|t| t.demo.time.get(1).copied())
        .filter(|d| *d > 0.0)
        .unwrap_or(0.02);
    let panel = |title: &str, y_label: &str, f: &dyn Fn(&Series) -> &Vec<f64>| {
        let demos: Vec<Vec<(f64, f64)>> = trials.iter().map(|t| t.demo.pairs(f(&t.demo))).collect();
        let (dm, db) = envelope(&demos, dt);
        let mut lines = vec![Line {
            label: format!("demonstrations ({}; {BAND})", n_trials(trials.len())),
            points: dm,
            band: db,
            color: colour::DEMONSTRATION,
            ..Line::default()
        }];
        for (taps, group) in groups {
            let repro: Vec<Vec<(f64, f64)>> =
                group.iter().map(|t| t.trace.pairs(f(&t.trace))).collect();
            let (rm, rb) = envelope(&repro, dt);
            lines.push(Line {
                label: format!(
                    "reproductions with {} ({})",
                    taps_label(*taps),
                    n_trials(group.len())
                ),
                points: rm,
                band: rb,
                color: tap_colour(*taps),
                dashed: true,
            });
        }
        Panel {
            title: title.to_owned(),
            x_label: "time (s)".into(),
            y_label: y_label.to_owned(),
            lines,
            ..Panel::default()
        }
    };
    Drawn {
        stem: "profiles".into(),
        figure: Figure {
            title: "Joint angles and touch readings: demonstrations and reproductions by tap count"
                .into(),
            panels: vec![
                panel("(a) shoulder pitch", "angle (rad)", &|s| &s.shoulder),
                panel("(b) elbow roll", "angle (rad)", &|s| &s.elbow),
                panel("(c) fingertip touch sensor", "force (N)", &|s| &s.fingertip),
                panel("(d) receiver's skin, all taxels", "force (N)", &|s| &s.skin),
            ],
            columns: 2,
            panel_size: (620, 340),
        },
        caption: format!(
            "Lines are medians, bands the 5th to 95th percentile over trials, on a {dt:.3} s grid; \
             a trial that ended early holds its last value. Reproductions are grouped by the \
             taps they made (the paper's Fig. 6 shows the double taps, Fig. 8 the single taps); \
             trials that diverged are left out. Forces are the simulated touch sensors' (N)."
        ),
    }
}

fn historical_match(groups: &[(usize, Vec<&Trial>)]) -> Result<Drawn> {
    // Per decision: the winner's HM and the best HM of any other candidate (the margin by
    // which history chose), for the first trial of each tap count; the winner's HM of the
    // group's other trials in grey.
    let per_decision = |t: &Trial, column: &str| -> Result<Vec<[f64; 2]>> {
        let decisions = t.trace.table.column("decision")?;
        let values = t.trace.table.column(column)?;
        let mut points: Vec<[f64; 2]> = Vec::new();
        for (d, v) in decisions.into_iter().zip(values) {
            if points.last().is_none_or(|p| p[0] < d) {
                points.push([d, v]);
            }
        }
        Ok(points)
    };
    let mut panels = Vec::new();
    for (taps, group) in groups {
        let Some((first, rest)) = group.split_first() else {
            continue;
        };
        let mut lines: Vec<Line> = rest
            .iter()
            .map(|t| {
                Ok(Line {
                    label: "winner, the group's other trials".into(),
                    points: per_decision(t, "hm")?,
                    color: colour::GREY,
                    ..Line::default()
                })
            })
            .collect::<Result<_>>()?;
        lines.push(Line {
            label: "winner, the group's first trial".into(),
            points: per_decision(first, "hm")?,
            color: colour::REPRODUCTION,
            ..Line::default()
        });
        lines.push(Line {
            label: "best other candidate, the group's first trial".into(),
            points: per_decision(first, "hm_runner_up")?,
            color: colour::HIGHLIGHT,
            dashed: true,
            ..Line::default()
        });
        panels.push(Panel {
            title: format!(
                "{}: trial {}{}",
                taps_label(*taps),
                first.index,
                if rest.is_empty() {
                    String::new()
                } else {
                    format!(" (grey: the other {})", n_trials(rest.len()))
                }
            ),
            x_label: "decision".into(),
            y_label: "historical match".into(),
            lines,
            y_range: Some((-0.02, 1.05)),
            ..Panel::default()
        });
    }
    Ok(Drawn {
        stem: "historical-match".into(),
        figure: Figure {
            title: "Historical match of the winning node per decision, by tap count".into(),
            panels,
            columns: 1,
            panel_size: (900, 300),
        },
        caption: "The historical match (0 to 1) of the node that won each decision, and the \
                  highest of any other candidate: where they are close, the input match or the \
                  reward decided (the paper's Fig. 7 shows the winner's for a double and a \
                  single tap)."
            .into(),
    })
}

fn task_space(trials: &[Trial], groups: &[(usize, Vec<&Trial>)]) -> Drawn {
    // Time-normalised mean paths: each path resampled at 300 evenly spaced fractions of its
    // duration, then averaged point by point.
    let mean_path = |paths: Vec<&Series>, a: usize, b: usize| -> Vec<[f64; 2]> {
        let n = 300;
        (0..n)
            .map(|k| {
                let u = k as f64 / (n - 1) as f64;
                let at = |s: &Series, i: usize| {
                    let len = s.tip[i].len();
                    s.tip[i][((u * (len - 1) as f64).round() as usize).min(len - 1)]
                };
                let pts: Vec<&Series> = paths
                    .iter()
                    .copied()
                    .filter(|s| !s.tip[0].is_empty())
                    .collect();
                let m =
                    |i: usize| pts.iter().map(|s| at(s, i)).sum::<f64>() / pts.len().max(1) as f64;
                [m(a), m(b)]
            })
            .collect()
    };
    let path_panel = |title: &str, a: usize, b: usize, axes: (&str, &str)| {
        let mut lines = vec![Line {
            label: "demonstrations (mean)".into(),
            points: mean_path(trials.iter().map(|t| &t.demo).collect(), a, b),
            color: colour::DEMONSTRATION,
            ..Line::default()
        }];
        for (taps, group) in groups {
            lines.push(Line {
                label: format!("reproductions with {} (mean)", taps_label(*taps)),
                points: mean_path(group.iter().map(|t| &t.trace).collect(), a, b),
                color: tap_colour(*taps),
                dashed: true,
                ..Line::default()
            });
        }
        let markers = lines
            .iter()
            .flat_map(|l| start_and_end(&l.points))
            .collect();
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
        figure: Figure {
            title: "Fingertip path in task space, by tap count".into(),
            panels: vec![
                path_panel("(a) side view", 0, 2, ("x (m)", "z (m)")),
                path_panel("(b) top view", 0, 1, ("x (m)", "y (m)")),
            ],
            columns: 2,
            panel_size: (560, 460),
        },
        caption: "The fingertip's mean path in world coordinates, each trial's path resampled \
                  by the fraction of its duration (the paper's Fig. 9); equal scales on both \
                  axes."
            .into(),
    }
}
