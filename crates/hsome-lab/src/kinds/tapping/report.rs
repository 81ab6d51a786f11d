//! What a tapping run writes: the resolved scenario and hierarchy configuration, the
//! demonstrations, the trained hierarchies, one trace per trial, `summary.json` (results
//! only, deterministic), `timing.json`, `report.md` and the figures.

use super::task::OBSERVATION;
use crate::trace;
use anyhow::{Context, Result};
use hsome_core::readable;
use sim_mujoco::tapping::ACTION_CHANNELS;
use std::fmt::Write as _;

use super::figures::{figures, n_trials, taps_label};
use super::plan::{TappingPlan, Training};
use super::runner::TappingRun;
use super::summary::TappingSummary;
use super::trace::TraceRow;
use crate::plan::{Plan, ScaledFrom};
use crate::report::{Written, save_report_figures, write_csv, write_inputs, write_som};
use crate::run_folder::RunFolder;
use crate::stats::Share;
use sim_mujoco::demonstrator::TapDemonstration;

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
    let (figures_md, _) = save_report_figures(&here, &figures(&here)?)?;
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
    let _ = writeln!(
        t,
        "| taps | class | trials (of {}) | share (95 % CI) |\n|---|---|---|---|",
        s.trials
    );
    let by = &s.outcomes_by_taps;
    let share = |k: usize| {
        let share = Share::new(k, s.trials);
        let percent = 100.0 * k as f64 / s.trials.max(1) as f64;
        format!("{percent:.0} % ({})", share.interval())
    };
    for (taps, &n) in by.by_taps.iter().enumerate() {
        let class = match taps {
            0 => "no contact",
            1 => "single tap",
            2 => "double tap",
            _ => "other",
        };
        let _ = writeln!(t, "| {taps} | {class} | {n} | {} |", share(n));
    }
    let _ = writeln!(
        t,
        "| — | diverged | {} | {} |",
        by.diverged,
        share(by.diverged)
    );
    let _ = writeln!(
        t,
        "\n*taps*: skin contacts the reproduction made, counted as the teacher counts its own; \
         *class*: the paper's name for that count (`outcomes` in summary.json), *diverged* \
         for a trial the simulation stopped; *trials*: how many ended so; *share*: their share \
         of the trials, with Wilson's 95 % score interval.\n"
    );
    let _ = writeln!(
        t,
        "{} of {} (95 % CI {}) met the criteria ({}, rest within {} rad{}); {} needed{}: {}.",
        s.success,
        n_trials(s.trials),
        Share::new(s.success, s.trials).interval(),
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
    let _ = writeln!(t, "\ntap counts: {:?}", s.tap_counts);
    let _ = writeln!(
        t,
        "\nsingle taps that reached rest, however long they took (the paper's count): {}",
        s.single_taps_reaching_rest
    );
    if let (Some(r), Some(d)) = (s.mean_time_to_goal, s.mean_demonstration_time_to_goal) {
        let _ = writeln!(
            t,
            "\nmean time to the rest pose: {r:.2} s (their demonstrations: {d:.2} s)"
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
