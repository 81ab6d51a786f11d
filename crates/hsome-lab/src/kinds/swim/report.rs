//! What a swim run writes: the resolved scenario and hierarchy configuration, the ten
//! demonstration chunks, the hierarchy, one trace per swim (HSOME and CPG), `summary.json`,
//! `timing.json`, `report.md` and the paper's Fig. 10 (paths) and Fig. 11 (joints).

use crate::trace;
use anyhow::{Context, Result};
use hsome_core::readable;
use sim_mujoco::Channel;
use sim_mujoco::salamander::{ACTION_CHANNELS, ROOT_JOINTS};
use std::fmt::Write as _;

use super::figures::figures;
use super::plan::SwimPlan;
use super::runner::SwimRun;
use super::summary::SwimSummary;
use super::trace::SwimRow;
use crate::plan::{Plan, ScaledFrom};
use crate::report::{Written, save_report_figures, write_inputs, write_som};
use crate::run_folder::RunFolder;
use crate::stats::Share;

pub fn write(
    folder: &RunFolder,
    plan: &Plan<SwimPlan>,
    run: &SwimRun,
    threads: usize,
) -> Result<Written> {
    let s = &plan.experiment;
    write_inputs(folder, plan, &run.training)?;
    folder.write("hierarchy.json", run.hierarchy.to_json_string())?;
    let diagnostics = run
        .hierarchy
        .bottom_diagnostics(run.training.demonstrations())?;
    write_som(folder, &[("hierarchy".to_owned(), diagnostics)])?;
    let controllers = [
        ("hsome", &run.hsome),
        ("cpg", &run.baseline),
        ("blind-clear", &run.blind_clear),
        ("blind-random", &run.blind_random),
    ];
    for (controller, traces) in controllers {
        for (i, rows) in traces.iter().enumerate() {
            let name = format!("traces/trial-{i:02}-{controller}.csv");
            write_trace(
                folder,
                &name,
                (i, controller),
                super::task::observation(s),
                rows,
            )?;
        }
    }
    let summary = SwimSummary::of(
        plan,
        &run.results,
        run.recording
            .chunks
            .iter()
            .map(|c| c.initial_observation)
            .collect(),
        chunk_start_nodes(run)?,
        run.pool.map(|(lo, hi)| [lo, hi]),
    );
    let criteria_met = summary.criteria_met;
    folder.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let simulated = s.duration * 2.0 * run.results.len() as f64;
    run.timing.write(folder, threads, simulated)?;
    let here = folder.path("");
    let (figures_md, _) = save_report_figures(&here, &figures(&here)?)?;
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
    observation: &[Channel],
    rows: &[SwimRow],
) -> Result<()> {
    let path = folder.path(name);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut header = vec![
        "trial".to_owned(),
        "controller".to_owned(),
        "time".to_owned(),
    ];
    header.extend(observation.iter().map(|c| format!("obs.{}", c.name)));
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
            "reprimed",
            "im",
            "hm",
            "ap",
        ]
        .map(String::from),
    );
    let rows = rows.iter().map(|r| {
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
                u8::from(d.reprimed).to_string(),
                readable(d.im),
                readable(d.hm),
                readable(d.ap),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 6)),
        }
        row
    });
    crate::output::write_csv(&path, &header, rows)
}

/// Wall avoidance, per trial and controller: whether the skill was learned.
fn avoidance_table(s: &SwimSummary) -> String {
    let mut t = String::from(
        "## Wall avoidance\n\nPer trial and controller: wall-contact episodes per minute, the \
         share of time touching a wall and within 0.3 m of one, the head's smallest clearance, \
         the speed in open water (1 m from every wall) and how fast the direction of travel \
         turns there, how often it turned away within 5 s of an eye first seeing a wall and the median delay, the \
         tail joint's dominant frequency and amplitude, and how often a new input re-primed \
         HSOME's period early. The blind controllers replay chunks whatever the eyes see.\n\n\
         | trial | controller | contacts/min | touching | within 0.3 m | min clearance (m) | \
         open-water speed (m/s) | open-water turn (rad/s) | turned away | reaction (s) | \
         tail Hz / amplitude (rad) | re-primed |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let opt = |v: Option<f64>, p: usize| v.map_or("—".to_owned(), |v| format!("{v:.p$}"));
    for r in &s.per_trial {
        for (name, m) in [
            ("HSOME", &r.hsome),
            ("CPG", &r.baseline),
            ("blind, clear-water chunk", &r.blind_clear),
            ("blind, random chunks", &r.blind_random),
        ] {
            let tail = 5.min(m.joint_frequency.len().saturating_sub(1));
            let _ = writeln!(
                t,
                "| {} | {name} | {:.1} | {:.1} % | {:.1} % | {:.2} | {} | {} | {} of {} | {} | {:.2} / {:.2} | {} |",
                r.trial,
                m.contacts_per_minute,
                100.0 * m.share_touching,
                100.0 * m.share_near_wall,
                m.min_clearance,
                opt(m.open_water_speed, 3),
                opt(m.open_water_turn_rate, 3),
                m.turned_away,
                m.sightings,
                opt(m.reaction_delay, 2),
                m.joint_frequency.get(tail).copied().unwrap_or(0.0),
                m.joint_amplitude.get(tail).copied().unwrap_or(0.0),
                m.reprimings.map_or("—".to_owned(), |n| n.to_string()),
            );
        }
    }
    t
}

fn table(s: &SwimSummary, scaled: Option<&ScaledFrom>) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| trial | coverage HSOME / CPG | speed HSOME / CPG (m/s) | longest stuck HSOME / CPG (s) | wall contacts HSOME / CPG | success |\n|---|---|---|---|---|---|"
    );
    for r in &s.per_trial {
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
    let _ = writeln!(
        t,
        "\n*trial*: the start's number (its traces are `traces/trial-NN-*.csv`); *coverage*: the \
         share of the pool's cells the head visited, HSOME's and the CPG's from the same start, \
         and their ratio; *speed*: the head's mean speed over 1-s windows, and the ratio; \
         *longest stuck*: the longest stretch the head stayed within the stuck radius (`criteria.stuck_radius`); *wall contacts*: episodes of \
         touching a wall; *success*: the criteria below were met."
    );
    let c = &s.criteria;
    let contacts = c.contact_ratio.map_or(String::new(), |r| {
        format!(", wall contacts per minute at most {r}× the better blind baseline's")
    });
    let _ = writeln!(
        t,
        "\n{} of {} trials (95 % CI {}) met the criteria (coverage >= {}× and speed >= {}× the CPG's, no stuck interval over {} s{contacts}); {} needed{}: {}.",
        s.success,
        s.trials,
        Share::new(s.success, s.trials).interval(),
        c.coverage_ratio,
        c.speed_ratio,
        c.max_stuck,
        c.min_success,
        ScaledFrom::note(scaled),
        if s.criteria_met { "met" } else { "NOT met" }
    );
    t
}

/// The bottom node each chunk's first sample wins under the training distance.
fn chunk_start_nodes(run: &SwimRun) -> Result<Vec<usize>> {
    run.recording
        .chunks
        .iter()
        .map(|c| {
            let first = c
                .demonstration
                .samples
                .first()
                .context("a swim chunk without samples")?;
            Ok(run
                .hierarchy
                .bottom_winner(&first.observation, &first.action, first.reward)?)
        })
        .collect()
}

/// "10 chunks start at 9 bottom nodes; chunks 4 and 5 share node 10", for the report.
fn start_nodes_sentence(nodes: &[usize]) -> String {
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for (chunk, &node) in nodes.iter().enumerate() {
        match groups.iter_mut().find(|(n, _)| *n == node) {
            Some((_, chunks)) => chunks.push(chunk),
            None => groups.push((node, vec![chunk])),
        }
    }
    let shared: Vec<String> = groups
        .iter()
        .filter(|(_, chunks)| chunks.len() > 1)
        .map(|(node, chunks)| {
            let names: Vec<String> = chunks.iter().map(usize::to_string).collect();
            let (last, rest) = names.split_last().map_or(("", &[][..]), |(l, r)| (l, r));
            format!("chunks {} and {last} share node {node}", rest.join(", "))
        })
        .collect();
    let mut out = format!(
        "The {} chunks start at {} distinct bottom nodes ({nodes:?})",
        nodes.len(),
        groups.len()
    );
    if shared.is_empty() {
        out.push_str(": every chunk can be chosen by the eyes when a period begins.");
    } else {
        let _ = write!(
            out,
            "; {}: when a period begins the eyes choose the node, not which of its chunks follows.",
            shared.join(", ")
        );
    }
    out
}

fn report(plan: &Plan<SwimPlan>, s: &SwimSummary, table: &str, sections: &[&str]) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# {}\n\n{}\n", plan.name, plan.description);
    let w = s.weights;
    let _ = writeln!(
        r,
        "Selection weights λ = {}, ψ = {}, φ = {}; {} s per swim; seed {}. Chunks' initial observations: {:.3?}. {}\n",
        w.lambda,
        w.psi,
        w.phi,
        s.duration,
        s.seed,
        s.chunk_observations,
        start_nodes_sentence(&s.chunk_start_nodes)
    );
    let _ = writeln!(r, "## Outcomes\n\n{table}");
    for section in sections {
        let _ = writeln!(r, "{section}");
    }
    r
}

#[cfg(test)]
mod tests {
    use super::start_nodes_sentence;

    #[test]
    fn shared_start_nodes_are_named_with_their_chunks() {
        let s = start_nodes_sentence(&[24, 24, 25, 10, 10, 10, 3]);
        assert!(
            s.starts_with("The 7 chunks start at 4 distinct bottom nodes"),
            "{s}"
        );
        assert!(
            s.contains("chunks 0 and 1 share node 24, chunks 3, 4 and 5 share node 10"),
            "{s}"
        );
        let all = start_nodes_sentence(&[1, 2, 3]);
        assert!(
            all.contains("3 distinct") && all.contains("every chunk can be chosen"),
            "{all}"
        );
    }
}
