//! What a tapping run writes: the resolved scenario and hierarchy configuration, the
//! demonstrations, the trained hierarchies, one trace per trial, `summary.json` (results
//! only, deterministic), `timing.json`, `report.md` and the figures.

use crate::trace;
use anyhow::{Context, Result};
use hsome_core::readable;
use serde::Serialize;
use sim_mujoco::tapping::{ACTION_CHANNELS, OBSERVATION};
use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::plots::{Figure, Line, Panel};
use super::{Written, save_figures, write_inputs};
use crate::metrics::tapping::{Outcome, TrialResult};
use crate::plan::tapping::{Reward, TappingCriteria, Training};
use crate::plan::{Plan, ScaledFrom, TappingPlan, Weights};
use crate::run_folder::RunFolder;
use crate::runner::tapping::TappingRun;
use crate::trace::TraceRow;
use hsome_core::{HistoricalMatch, RewardScope};
use sim_mujoco::demonstrator::TapRewards;

#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    experiment: &'static str,
    seed: u64,
    trials: usize,
    training: Training,
    weights: Weights,
    historical_match: HistoricalMatch,
    reward: Reward,
    connection_radius: f64,
    /// The rewards the demonstrations' samples carried (`[reward]`).
    demonstration_rewards: TapRewards,
    criteria: &'a TappingCriteria,
    /// Trials that met the criteria.
    success: usize,
    criteria_met: bool,
    tap_counts: Vec<usize>,
    outcomes: BTreeMap<&'static str, usize>,
    /// Trials that tapped once and reached the rest pose, however long they took: the
    /// paper's count of single taps (V-A2), beside the criteria's stricter one.
    single_taps_reaching_rest: usize,
    /// Trials whose hierarchy's transitions offer a way past the demonstration's last tap
    /// (`graph_skips_a_tap`): where a reward-driven single tap can happen at all.
    graphs_skipping_a_tap: usize,
    /// Over the trials that reached the goal.
    mean_time_to_goal: Option<f64>,
    mean_demonstration_time_to_goal: Option<f64>,
    mean_distance_to_demonstration: Option<f64>,
    per_trial: &'a [TrialResult],
}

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

    let results = &run.results;
    let success = results.iter().filter(|r| r.success).count();
    let criteria_met = success >= s.criteria.min_success;
    let mut outcomes: BTreeMap<&'static str, usize> =
        Outcome::ALL.iter().map(|o| (o.name(), 0)).collect();
    for r in results {
        *outcomes.entry(r.outcome.name()).or_default() += 1;
    }
    let reached: Vec<&TrialResult> = results.iter().filter(|r| r.reached_goal).collect();
    let summary = Summary {
        scenario: &plan.name,
        experiment: "tapping",
        seed: plan.seed,
        trials: s.trials,
        training: s.training,
        weights: s.recall.weights.into(),
        historical_match: s.recall.historical_match,
        reward: match s.recall.reward {
            RewardScope::Global => Reward::Global,
            RewardScope::Successors { .. } => Reward::Successors,
        },
        demonstration_rewards: s.teacher.rewards,
        connection_radius: match s.recall.reward {
            RewardScope::Global => 0.0,
            RewardScope::Successors { radius } => radius,
        },
        criteria: &s.criteria,
        success,
        criteria_met,
        tap_counts: results.iter().map(|r| r.taps).collect(),
        outcomes,
        single_taps_reaching_rest: results
            .iter()
            .filter(|r| r.taps == 1 && r.reached_goal)
            .count(),
        graphs_skipping_a_tap: results.iter().filter(|r| r.graph_skips_a_tap).count(),
        mean_time_to_goal: mean(reached.iter().filter_map(|r| r.time_to_goal)),
        mean_demonstration_time_to_goal: mean(
            reached.iter().filter_map(|r| r.demonstration_time_to_goal),
        ),
        mean_distance_to_demonstration: mean(results.iter().map(|r| r.distance_to_demonstration)),
        per_trial: results,
    };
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
    let figures_md = save_figures(folder, &figures(run)?)?;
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

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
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
    let mut out =
        csv::Writer::from_path(&path).with_context(|| format!("creating {}", path.display()))?;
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
    out.write_record(&header)
        .with_context(|| format!("writing {}", path.display()))?;
    for r in rows {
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
        out.write_record(&row)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    out.flush()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn outcome_table(s: &Summary<'_>, scaled: Option<&ScaledFrom>) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "| outcome | trials |\n|---|---|");
    for (name, n) in &s.outcomes {
        let _ = writeln!(t, "| {name} | {n} |");
    }
    let _ = writeln!(
        t,
        "\n{} of {} trials met the criteria ({} taps, rest within {} rad{}); {} needed{}: {}.",
        s.success,
        s.trials,
        s.criteria.taps,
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

fn report(plan: &Plan<TappingPlan>, s: &Summary<'_>, table: &str, sections: &[&str]) -> String {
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
    for t in s.per_trial {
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
    for section in sections {
        let _ = writeln!(r, "{section}");
    }
    r
}

/// Mean and ±1.96σ envelope of several time series on a common grid, each holding its
/// last value once it ends (the arm stays where it stopped).
fn envelope(series: &[Vec<(f64, f64)>], dt: f64) -> (Vec<[f64; 2]>, Vec<[f64; 3]>) {
    let end = series
        .iter()
        .filter_map(|s| s.last().map(|p| p.0))
        .fold(0.0, f64::max);
    let steps = (end / dt).ceil() as usize + 1;
    let mut mean = Vec::with_capacity(steps);
    let mut band = Vec::with_capacity(steps);
    let mut cursors = vec![0usize; series.len()];
    for k in 0..steps {
        let t = k as f64 * dt;
        let values: Vec<f64> = series
            .iter()
            .zip(cursors.iter_mut())
            .filter(|(s, _)| !s.is_empty())
            .map(|(s, c)| {
                while *c + 1 < s.len() && s[*c + 1].0 <= t + 1e-9 {
                    *c += 1;
                }
                s[*c].1
            })
            .collect();
        if values.is_empty() {
            continue;
        }
        let n = values.len() as f64;
        let m = values.iter().sum::<f64>() / n;
        let sd = (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt();
        mean.push([t, m]);
        band.push([t, m - 1.96 * sd, m + 1.96 * sd]);
    }
    (mean, band)
}

fn figures(run: &TappingRun) -> Result<Vec<(String, Figure)>> {
    let dt = run
        .demonstrations
        .first()
        .and_then(|d| d.recording.get(1).map(|r| r.time - d.recording[0].time))
        .unwrap_or(0.02);
    let start = |d: &sim_mujoco::demonstrator::TapDemonstration| {
        d.recording.first().map_or(0.0, |r| r.time)
    };
    let demo_series =
        |f: &dyn Fn(&sim_mujoco::demonstrator::TapRecord) -> f64| -> Vec<Vec<(f64, f64)>> {
            run.demonstrations
                .iter()
                .map(|d| {
                    d.recording
                        .iter()
                        .map(|r| (r.time - start(d), f(r)))
                        .collect()
                })
                .collect()
        };
    let repro_series = |f: &dyn Fn(&TraceRow) -> f64| -> Vec<Vec<(f64, f64)>> {
        run.traces
            .iter()
            .map(|t| t.iter().map(|r| (r.time, f(r))).collect())
            .collect()
    };
    let panel =
        |title: &str, unit: &str, demo: Vec<Vec<(f64, f64)>>, repro: Vec<Vec<(f64, f64)>>| {
            let (dm, db) = envelope(&demo, dt);
            let (rm, rb) = envelope(&repro, dt);
            Panel {
                title: title.to_owned(),
                x_label: "time (s)".into(),
                y_label: unit.to_owned(),
                lines: vec![
                    Line {
                        label: "demonstrations (mean ± 1.96σ)".into(),
                        points: dm,
                        band: db,
                        color: 0,
                        ..Line::default()
                    },
                    Line {
                        label: "reproductions (mean ± 1.96σ)".into(),
                        points: rm,
                        band: rb,
                        color: 1,
                        dashed: true,
                    },
                ],
                ..Panel::default()
            }
        };
    let elbow = 3;
    let profiles = Figure {
        title: "Demonstrations vs reproductions (paper Fig. 6/8)".into(),
        panels: vec![
            panel(
                "(a) shoulder pitch",
                "rad",
                demo_series(&|r| r.joints[0]),
                repro_series(&|r| r.joints[0]),
            ),
            panel(
                "(b) elbow roll",
                "rad",
                demo_series(&|r| r.joints[elbow]),
                repro_series(&|r| r.joints[elbow]),
            ),
            panel(
                "(c) fingertip pressure",
                "N",
                demo_series(&|r| r.fingertip),
                repro_series(&|r| r.fingertip),
            ),
            panel(
                "(d) skin pressure",
                "N",
                demo_series(&|r| r.skin),
                repro_series(&|r| r.skin),
            ),
        ],
        columns: 2,
        panel_size: (620, 340),
    };

    // Per decision of trial 0: the winner's HM and the best HM of any other candidate (the
    // margin by which history chose), and the winner's HM in every other trial, in grey.
    let per_decision = |t: &[TraceRow], f: &dyn Fn(&TraceRow) -> f64| -> Vec<[f64; 2]> {
        let mut points: Vec<[f64; 2]> = Vec::new();
        for r in t {
            if points.last().is_none_or(|p| p[0] < r.decision as f64) {
                points.push([r.decision as f64, f(r)]);
            }
        }
        points
    };
    let mut hm_lines: Vec<Line> = run
        .traces
        .iter()
        .skip(1)
        .map(|t| Line {
            points: per_decision(t, &|r| r.hm),
            color: 5,
            ..Line::default()
        })
        .collect();
    if let Some(first) = run.traces.first() {
        hm_lines.push(Line {
            label: "trial 0: winner".into(),
            points: per_decision(first, &|r| r.hm),
            color: 2,
            ..Line::default()
        });
        hm_lines.push(Line {
            label: "trial 0: best other candidate".into(),
            points: per_decision(first, &|r| r.hm_runner_up),
            color: 1,
            dashed: true,
            ..Line::default()
        });
    }
    let hm = Figure {
        title: "Historical match of the winning node (paper Fig. 7); other trials in grey".into(),
        panels: vec![Panel {
            title: "HM per decision".into(),
            x_label: "decision".into(),
            y_label: "HM".into(),
            lines: hm_lines,
            y_range: Some((-0.02, 1.05)),
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (900, 380),
    };

    let path_panel = |title: &str, a: usize, b: usize, axes: (&str, &str)| {
        let mean_path = |paths: Vec<Vec<[f64; 3]>>| -> Vec<[f64; 2]> {
            let n = 300;
            (0..n)
                .map(|k| {
                    let u = k as f64 / (n - 1) as f64;
                    let pts: Vec<[f64; 3]> = paths
                        .iter()
                        .filter(|p| !p.is_empty())
                        .map(|p| p[((u * (p.len() - 1) as f64).round() as usize).min(p.len() - 1)])
                        .collect();
                    let m =
                        |i: usize| pts.iter().map(|p| p[i]).sum::<f64>() / pts.len().max(1) as f64;
                    [m(a), m(b)]
                })
                .collect()
        };
        let demo = mean_path(
            run.demonstrations
                .iter()
                .map(|d| d.recording.iter().map(|r| r.fingertip_position).collect())
                .collect(),
        );
        let repro = mean_path(
            run.traces
                .iter()
                .map(|t| t.iter().map(|r| r.fingertip_position).collect())
                .collect(),
        );
        Panel {
            title: title.to_owned(),
            x_label: axes.0.to_owned(),
            y_label: axes.1.to_owned(),
            lines: vec![
                Line {
                    label: "demonstrations (mean)".into(),
                    points: demo,
                    color: 0,
                    ..Line::default()
                },
                Line {
                    label: "reproductions (mean)".into(),
                    points: repro,
                    color: 1,
                    dashed: true,
                    ..Line::default()
                },
            ],
            ..Panel::default()
        }
    };
    let task = Figure {
        title: "Fingertip path in task space (paper Fig. 9), time-normalised means".into(),
        panels: vec![
            path_panel("side view", 0, 2, ("x (m)", "z (m)")),
            path_panel("top view", 0, 1, ("x (m)", "y (m)")),
        ],
        columns: 2,
        panel_size: (560, 420),
    };
    Ok(vec![
        ("fig6-profiles".to_owned(), profiles),
        ("fig7-historical-match".to_owned(), hm),
        ("fig9-task-space".to_owned(), task),
    ])
}
