//! A swim in the viewer: HSOME's and the CPG's from the same start, one whole state per
//! control period, with HSOME's quantities of each decision.

use super::plan::SwimPlan;
use super::video::{self, Swimmer};
use crate::plan::Plan;
use crate::runner::progress::Progress;
use crate::runner::timing::Timing;
use crate::view::{Recording, Shown, ViewOptions, check_trial, displayed, number, play};
use anyhow::Result;
use sim_mujoco::render::{Replay, State};
use sim_mujoco::salamander::SalamanderWorld;
use sim_mujoco::view::{Framing, Viewer};
use std::path::Path;

/// Plays trial `options.trial` (see `kind::Experiment::view`).
pub(crate) fn view(
    plan: &Plan<SwimPlan>,
    world: &SalamanderWorld,
    run: Option<&Path>,
    source: &str,
    options: &ViewOptions,
) -> Result<Shown> {
    let trial = options.trial;
    let starts = super::runner::starts(plan, world)?;
    check_trial(trial, starts.len(), source)?;
    displayed()?;
    let swimmers = match run {
        Some(folder) => {
            let summary = crate::report::stored::summary(folder)?;
            video::simulate(plan, world, folder, &summary, trial)?
        }
        None => {
            let hierarchy = taught(plan, world)?;
            video::simulate_with(plan, world, &hierarchy, trial)?.0
        }
    };
    let title = format!("hsome view: {} trial {trial} ({source})", plan.name);
    let [(x0, x1), (y0, y1)] = world.pool();
    let framing = Framing {
        center: [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0],
        distance: 1.35 * (x1 - x0).max(y1 - y0),
        azimuth: 0.0,
        elevation: -89.0,
    };
    let recordings = recordings(swimmers);
    let mut viewer = Viewer::open(world.model(), &title, framing, options.shadows)?;
    let mut replay = Replay::new(world.model());
    play(
        &mut viewer,
        &title,
        &recordings,
        run.is_some(),
        options,
        &mut |viewer, _, state| Ok(viewer.show(replay.show(state)?)?),
    )
}

/// The swim scenario's one hierarchy, taught as the run teaches it.
fn taught(plan: &Plan<SwimPlan>, world: &SalamanderWorld) -> Result<hsome_core::Hierarchy> {
    let (_, _, hierarchy) =
        super::runner::teach(plan, world, &mut Timing::default(), &Progress::new(false))?;
    Ok(hierarchy)
}

fn recordings(swimmers: [Swimmer; 2]) -> [Recording<State>; 2] {
    swimmers.map(|s| {
        // The states are the start and one after every control period; rows, one a period.
        let rows = s
            .states
            .iter()
            .enumerate()
            .map(|(i, state)| {
                let mut rows = vec![("time".to_owned(), format!("{:.2} s", state.time))];
                if let Some(r) = i.checked_sub(1).and_then(|k| s.rows.get(k)) {
                    rows.push((
                        "eyes left, right (m)".into(),
                        format!("{:.2}, {:.2}", r.eyes[0], r.eyes[1]),
                    ));
                    rows.push((
                        "touching a wall".into(),
                        if r.touching_wall { "yes" } else { "no" }.into(),
                    ));
                    if let Some(d) = &r.decision {
                        rows.push(("winner (bottom node)".into(), d.node.to_string()));
                        let step = if d.reprimed {
                            format!("{} (re-primed by the eyes)", d.period_step)
                        } else {
                            d.period_step.to_string()
                        };
                        rows.push(("step of its period".into(), step));
                        rows.push(("IM  input match".into(), number(d.im)));
                        rows.push(("HM  historical match".into(), number(d.hm)));
                        rows.push(("AP  activation potential".into(), number(d.ap)));
                    }
                }
                rows
            })
            .collect();
        Recording {
            title: s.title.to_owned(),
            times: s.states.iter().map(|x| x.time).collect(),
            poses: s.states,
            rows,
            verdict: s.summary,
        }
    })
}
