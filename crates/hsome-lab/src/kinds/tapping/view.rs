//! A tapping trial in the viewer: the reproduction and its demonstration, one arm pose per
//! control period, with HSOME's quantities of each decision.

use super::plan::{TappingPlan, Training};
use super::video::{self, Footage};
use crate::plan::Plan;
use crate::runner::progress::Progress;
use crate::runner::timing::Timing;
use crate::view::{Recording, Shown, ViewOptions, check_trial, displayed, number, play};
use anyhow::{Result, bail};
use sim_mujoco::World;
use sim_mujoco::tapping::{TappingPose, TappingWorld};
use sim_mujoco::view::{Framing, Viewer};
use std::path::Path;

/// The arm's joints and the targets its actuators held.
type ArmPose = ([f64; 5], [f64; 5]);

/// Plays trial `options.trial` (see `kind::Experiment::view`).
pub(crate) fn view(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    run: Option<&Path>,
    source: &str,
    options: &ViewOptions,
) -> Result<Shown> {
    let trial = options.trial;
    check_trial(trial, plan.experiment.trials, source)?;
    displayed()?;
    let footage = match run {
        Some(folder) => {
            let summary = crate::report::stored::summary(folder)?;
            video::simulate(plan, world, folder, &summary, trial)?
        }
        None => {
            let hierarchy = taught(plan, world, trial)?;
            video::simulate_with(plan, world, &hierarchy, trial)?.0
        }
    };
    let title = format!("hsome view: {} trial {trial} ({source})", plan.name);
    let framing = Framing {
        center: footage.contact,
        distance: video::DISTANCE * 1.6,
        azimuth: video::AZIMUTH,
        elevation: video::ELEVATION,
    };
    let recordings = recordings(footage);
    let mut viewer = Viewer::open(world.model(), &title, framing, options.shadows)?;
    let mut arms = [
        world.trial(TappingPose::Start),
        world.trial(TappingPose::Start),
    ];
    play(
        &mut viewer,
        &title,
        &recordings,
        run.is_some(),
        options,
        &mut |viewer, which, (joints, targets)| {
            let Some(arm) = arms.get_mut(which) else {
                bail!("recording {which} has no arm");
            };
            arm.command(targets)?;
            arm.set_joints(joints)?;
            Ok(viewer.show(arm.data())?)
        },
    )
}

/// The hierarchy trial `trial` of a tapping scenario reproduces with, taught as the run
/// teaches it (per-trial training needs only the trials up to this one: a trial's seeds
/// depend on its index alone).
fn taught(
    plan: &Plan<TappingPlan>,
    world: &TappingWorld,
    trial: usize,
) -> Result<hsome_core::Hierarchy> {
    let mut plan = plan.clone();
    if plan.experiment.training == Training::PerTrial {
        plan.experiment.trials = trial + 1;
    }
    let taught = super::runner::teach(&plan, world, &mut Timing::default(), &Progress::new(false))?;
    let mut hierarchies = taught.hierarchies;
    let i = if hierarchies.len() == 1 { 0 } else { trial };
    if i >= hierarchies.len() {
        bail!("trial {trial}: no hierarchy was taught for it");
    }
    Ok(hierarchies.swap_remove(i))
}

fn recordings(footage: Footage) -> [Recording<ArmPose>; 2] {
    let Footage {
        demo,
        reproduction,
        trace,
        ..
    } = footage;
    let taps_by = |starts: &[f64], t: f64| starts.iter().filter(|&&s| s <= t + 1e-9).count();
    let demo_rows = demo
        .times
        .iter()
        .map(|&t| {
            vec![
                ("time".into(), format!("{t:.2} s")),
                ("taps felt".into(), taps_by(&demo.tap_starts, t).to_string()),
            ]
        })
        .collect();
    let repro_rows = trace
        .iter()
        .map(|r| {
            let winners: Vec<String> = r.level_winners.iter().map(|w| w.to_string()).collect();
            vec![
                ("time".into(), format!("{:.2} s", r.time)),
                ("decision".into(), r.decision.to_string()),
                ("winner (bottom node)".into(), r.node.to_string()),
                ("IM  input match".into(), number(r.im)),
                ("HM  historical match".into(), number(r.hm)),
                ("DR  discounted reward".into(), number(r.dr)),
                ("AP  activation potential".into(), number(r.ap)),
                ("HM of the runner-up".into(), number(r.hm_runner_up)),
                ("winners by level".into(), winners.join(" ")),
                (
                    "skin, fingertip (N)".into(),
                    format!("{:.2}, {:.2}", r.skin, r.fingertip),
                ),
                (
                    "taps felt".into(),
                    taps_by(&reproduction.tap_starts, r.time).to_string(),
                ),
            ]
        })
        .collect();
    [
        Recording {
            title: reproduction.title,
            times: reproduction.times,
            poses: reproduction
                .joints
                .into_iter()
                .zip(reproduction.targets)
                .collect(),
            rows: repro_rows,
            verdict: reproduction.verdict,
        },
        Recording {
            title: demo.title,
            times: demo.times,
            poses: demo.joints.into_iter().zip(demo.targets).collect(),
            rows: demo_rows,
            verdict: demo.verdict,
        },
    ]
}
