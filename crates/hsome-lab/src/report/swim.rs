//! What a swim run writes: the resolved scenario and hierarchy configuration, the ten
//! demonstration chunks, the hierarchy, one trace per swim (HSOME and CPG), `summary.json`,
//! `timing.json`, `report.md` and the paper's Fig. 10 (paths) and Fig. 11 (joints).

use crate::trace;
use anyhow::{Context, Result};
use hsome_core::readable;
use serde::Serialize;
use sim_mujoco::salamander::{ACTION_CHANNELS, OBSERVATION, ROOT_JOINTS};
use std::fmt::Write as _;

use super::plots::{Figure, Line, Panel};
use super::{Written, save_figures, write_inputs};
use crate::metrics::swim::{Area, SwimTrialResult};
use crate::plan::swim::SwimCriteria;
use crate::plan::{Plan, ScaledFrom, SwimPlan, Weights};
use crate::run_folder::RunFolder;
use crate::runner::swim::SwimRun;
use crate::trace::SwimRow;
use hsome_core::HistoricalMatch;

#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    experiment: &'static str,
    seed: u64,
    trials: usize,
    weights: Weights,
    historical_match: HistoricalMatch,
    duration: f64,
    criteria: &'a SwimCriteria,
    success: usize,
    criteria_met: bool,
    /// Initial observation of each selected chunk, sorted.
    chunk_observations: Vec<f64>,
    per_trial: &'a [SwimTrialResult],
}

pub fn write(
    folder: &RunFolder,
    plan: &Plan<SwimPlan>,
    run: &SwimRun,
    threads: usize,
) -> Result<Written> {
    let s = &plan.experiment;
    write_inputs(folder, plan, &run.training)?;
    folder.write("hierarchy.json", run.hierarchy.to_json_string())?;
    let controllers = [
        ("hsome", &run.hsome),
        ("cpg", &run.baseline),
        ("blind-clear", &run.blind_clear),
        ("blind-random", &run.blind_random),
    ];
    for (controller, traces) in controllers {
        for (i, rows) in traces.iter().enumerate() {
            let name = format!("traces/trial-{i:02}-{controller}.csv");
            write_trace(folder, &name, (i, controller), rows)?;
        }
    }
    let success = run.results.iter().filter(|r| r.success).count();
    let criteria_met = success >= s.criteria.min_success;
    let summary = Summary {
        scenario: &plan.name,
        experiment: "swim",
        seed: plan.seed,
        trials: run.results.len(),
        weights: s.recall.weights.into(),
        historical_match: s.recall.historical_match,
        duration: s.duration,
        criteria: &s.criteria,
        success,
        criteria_met,
        chunk_observations: run
            .recording
            .chunks
            .iter()
            .map(|c| c.initial_observation)
            .collect(),
        per_trial: &run.results,
    };
    folder.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let simulated = s.duration * 2.0 * run.results.len() as f64;
    run.timing.write(folder, threads, simulated)?;
    let figures_md = save_figures(folder, &figures(run)?)?;
    let table = table(&summary, plan.scaled_from.as_ref());
    let timing_md = run.timing.markdown(threads);
    folder.write(
        "report.md",
        report(
            plan,
            &summary,
            &table,
            &[&avoidance_table(&summary), &timing_md, &figures_md],
        ),
    )?;
    Ok(Written {
        table,
        criteria_met,
    })
}

/// `(trial, controller)` fill the first two columns, so traces can be concatenated.
fn write_trace(
    folder: &RunFolder,
    name: &str,
    (trial, controller): (usize, &str),
    rows: &[SwimRow],
) -> Result<()> {
    let path = folder.path(name);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut out =
        csv::Writer::from_path(&path).with_context(|| format!("creating {}", path.display()))?;
    let mut header = vec![
        "trial".to_owned(),
        "controller".to_owned(),
        "time".to_owned(),
    ];
    header.extend(OBSERVATION.iter().map(|c| format!("obs.{}", c.name)));
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("cmd.{c}")));
    header.extend(ACTION_CHANNELS.iter().map(|c| format!("q.{c}")));
    header.extend(["head_x", "head_y", "head_z"].map(String::from));
    header.extend(ROOT_JOINTS.map(String::from));
    header.extend(
        [
            "eye_left",
            "eye_right",
            "touching_wall",
            "node",
            "period_step",
            "im",
            "hm",
            "ap",
        ]
        .map(String::from),
    );
    out.write_record(&header)
        .with_context(|| format!("writing {}", path.display()))?;
    for r in rows {
        let mut row = vec![
            trial.to_string(),
            controller.to_owned(),
            trace::time_text(r.time),
        ];
        row.extend(
            r.observation
                .iter()
                .chain(&r.command)
                .chain(&r.joints)
                .chain(&r.head)
                .chain(&r.root)
                .chain(&r.eyes)
                .copied()
                .map(readable),
        );
        row.push(u8::from(r.touching_wall).to_string());
        match r.decision {
            Some(d) => row.extend([
                d.node.to_string(),
                d.period_step.to_string(),
                readable(d.im),
                readable(d.hm),
                readable(d.ap),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 5)),
        }
        out.write_record(&row)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    out.flush()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Wall avoidance, per trial and controller: whether the skill was learned.
fn avoidance_table(s: &Summary<'_>) -> String {
    let mut t = String::from(
        "## Wall avoidance\n\nPer trial and controller: wall-contact episodes per minute, the \
         share of time touching a wall and within 0.3 m of one, the head's smallest clearance, \
         the speed in open water (1 m from every wall), how often the direction of travel \
         turned away within 5 s of an eye first seeing a wall and the median delay, and the \
         tail joint's dominant frequency and amplitude. The blind controllers replay chunks \
         whatever the eyes see.\n\n\
         | trial | controller | contacts/min | touching | within 0.3 m | min clearance (m) | \
         open-water speed (m/s) | turned away | reaction (s) | tail Hz / amplitude (rad) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let opt = |v: Option<f64>, p: usize| v.map_or("—".to_owned(), |v| format!("{v:.p$}"));
    for r in s.per_trial {
        for (name, m) in [
            ("HSOME", &r.hsome),
            ("CPG", &r.baseline),
            ("blind, clear-water chunk", &r.blind_clear),
            ("blind, random chunks", &r.blind_random),
        ] {
            let tail = 5.min(m.joint_frequency.len().saturating_sub(1));
            let _ = writeln!(
                t,
                "| {} | {name} | {:.1} | {:.1} % | {:.1} % | {:.2} | {} | {} of {} | {} | {:.2} / {:.2} |",
                r.trial,
                m.contacts_per_minute,
                100.0 * m.share_touching,
                100.0 * m.share_near_wall,
                m.min_clearance,
                opt(m.open_water_speed, 3),
                m.turned_away,
                m.sightings,
                opt(m.reaction_delay, 2),
                m.joint_frequency.get(tail).copied().unwrap_or(0.0),
                m.joint_amplitude.get(tail).copied().unwrap_or(0.0),
            );
        }
    }
    t
}

fn table(s: &Summary<'_>, scaled: Option<&ScaledFrom>) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| trial | coverage HSOME / CPG | speed HSOME / CPG (m/s) | longest stuck HSOME / CPG (s) | wall contacts HSOME / CPG | success |\n|---|---|---|---|---|---|"
    );
    for r in s.per_trial {
        let _ = writeln!(
            t,
            "| {} | {:.3} / {:.3} ({:.2}×) | {:.3} / {:.3} ({:.2}×) | {:.1} / {:.1} | {} / {} | {} |",
            r.trial,
            r.hsome.coverage,
            r.baseline.coverage,
            r.coverage_ratio,
            r.hsome.speed,
            r.baseline.speed,
            r.speed_ratio,
            r.hsome.longest_stuck,
            r.baseline.longest_stuck,
            r.hsome.wall_contacts,
            r.baseline.wall_contacts,
            if r.success { "yes" } else { "no" }
        );
    }
    let c = s.criteria;
    let contacts = c.contact_ratio.map_or(String::new(), |r| {
        format!(", wall contacts per minute at most {r}× the better blind baseline's")
    });
    let _ = writeln!(
        t,
        "\n{} of {} trials met the criteria (coverage >= {}× and speed >= {}× the CPG's, no stuck interval over {} s{contacts}); {} needed{}: {}.",
        s.success,
        s.trials,
        c.coverage_ratio,
        c.speed_ratio,
        c.max_stuck,
        c.min_success,
        ScaledFrom::note(scaled),
        if s.criteria_met { "met" } else { "NOT met" }
    );
    t
}

fn report(plan: &Plan<SwimPlan>, s: &Summary<'_>, table: &str, sections: &[&str]) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# {}\n\n{}\n", plan.name, plan.description);
    let w = s.weights;
    let _ = writeln!(
        r,
        "Selection weights λ = {}, ψ = {}, φ = {}; {} s per swim; seed {}. Chunks' initial observations: {:.3?}.\n",
        w.lambda, w.psi, w.phi, s.duration, s.seed, s.chunk_observations
    );
    let _ = writeln!(r, "## Outcomes\n\n{table}");
    for section in sections {
        let _ = writeln!(r, "{section}");
    }
    r
}

fn figures(run: &SwimRun) -> Result<Vec<(String, Figure)>> {
    // Fig. 10: the whole path in blue, the last 2000 steps in red, walls in grey.
    let tail = 2000;
    let pool = pool_rects(run);
    let path_panel = |title: String, rows: &[SwimRow]| {
        let points: Vec<[f64; 2]> = rows.iter().map(|r| [r.head[0], r.head[1]]).collect();
        let split = points.len().saturating_sub(tail);
        Panel {
            title,
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            lines: vec![
                Line {
                    label: "path".into(),
                    points: points.clone(),
                    color: 1,
                    ..Line::default()
                },
                Line {
                    label: format!("last {tail} steps"),
                    points: points[split..].to_vec(),
                    color: 2,
                    ..Line::default()
                },
            ],
            rects: pool.clone(),
            ..Panel::default()
        }
    };
    let controllers = |i: usize| {
        [
            ("HSOME", &run.hsome[i]),
            ("CPG", &run.baseline[i]),
            ("blind, clear chunk", &run.blind_clear[i]),
            ("blind, random chunks", &run.blind_random[i]),
        ]
    };
    let mut panels = Vec::new();
    for i in 0..run.hsome.len() {
        for (name, rows) in controllers(i) {
            panels.push(path_panel(format!("trial {i}: {name}"), rows));
        }
    }
    let paths = Figure {
        title: "Salamander paths in the aquarium (paper Fig. 10), with two blind baselines".into(),
        panels,
        columns: 4,
        panel_size: (420, 560),
    };

    // The head's clearance from the walls over time, every controller of each trial.
    let area = Area {
        x: run.pool[0],
        y: run.pool[1],
    };
    let clearance = Figure {
        title: "The head's distance to the nearest wall".into(),
        panels: (0..run.hsome.len())
            .map(|i| Panel {
                title: format!("trial {i}"),
                x_label: "time (s)".into(),
                y_label: "clearance (m)".into(),
                lines: controllers(i)
                    .into_iter()
                    .enumerate()
                    .map(|(c, (name, rows))| Line {
                        label: name.into(),
                        points: rows
                            .iter()
                            .step_by(5)
                            .map(|r| [r.time, area.clearance([r.head[0], r.head[1]])])
                            .collect(),
                        color: [1, 0, 5, 3][c],
                        ..Line::default()
                    })
                    .collect(),
                ..Panel::default()
            })
            .collect(),
        columns: 1,
        panel_size: (1100, 260),
    };

    // Fig. 11: the observation and the six spine joints of trial 0 over 20 s, from 5 s
    // before the eyes first see a wall (the patterns change with the observation).
    let window = (20.0 / run.control_period).round() as usize;
    let lead = (5.0 / run.control_period).round() as usize;
    let all = run.hsome.first().map_or(&[][..], Vec::as_slice);
    let sighting = all
        .iter()
        .position(|r| r.observation[0].abs() > 0.05)
        .unwrap_or(0);
    let from = sighting.saturating_sub(lead);
    let rows = &all[from..(from + window).min(all.len())];
    let series = |title: String, unit: &str, f: &dyn Fn(&SwimRow) -> f64| Panel {
        title,
        x_label: "time (s)".into(),
        y_label: unit.to_owned(),
        lines: vec![Line {
            points: rows.iter().map(|r| [r.time, f(r)]).collect(),
            color: 1,
            ..Line::default()
        }],
        ..Panel::default()
    };
    let mut panels = vec![series(
        "observation: proximity right − left".into(),
        "m",
        &|r| r.observation[0],
    )];
    for j in 0..6 {
        panels.push(series(
            format!("spine joint {}", j + 1),
            "rad",
            &move |r: &SwimRow| r.joints[j],
        ));
    }
    let joints = Figure {
        title: "Reproduced spine angles and observation near the first wall (paper Fig. 11)".into(),
        panels,
        columns: 1,
        panel_size: (900, 170),
    };
    Ok(vec![
        ("fig10-paths".to_owned(), paths),
        ("fig11-joints".to_owned(), joints),
        ("clearance".to_owned(), clearance),
    ])
}

/// The pool's walls as thin rectangles around its floor.
fn pool_rects(run: &SwimRun) -> Vec<[[f64; 2]; 2]> {
    let [(x0, x1), (y0, y1)] = run.pool;
    let w = 0.05;
    vec![
        [[x0 - w, y0 - w], [x1 + w, y0]],
        [[x0 - w, y1], [x1 + w, y1 + w]],
        [[x0 - w, y0], [x0, y1]],
        [[x1, y0], [x1 + w, y1]],
    ]
}
