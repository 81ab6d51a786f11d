//! A fold in the viewer: HSOME's reproduction beside the other method's (see `video.rs`),
//! one state a sample.

use super::plan::LasaPlan;
use super::video::{FoldShown, simulate};
use super::world::{LasaWorld, folds};
use crate::plan::Plan;
use crate::view::{Recording, Shown, ViewOptions, check_trial, displayed, play};
use anyhow::Result;
use sim_mujoco::render::{Replay, State};
use sim_mujoco::view::{Framing, Viewer};
use std::path::Path;

/// Plays fold `options.trial` (see `kind::Experiment::view`).
pub(crate) fn view(
    plan: &Plan<LasaPlan>,
    world: &LasaWorld,
    run: Option<&Path>,
    source: &str,
    options: &ViewOptions,
) -> Result<Shown> {
    let index = options.trial;
    check_trial(index, folds(world).len(), source)?;
    displayed()?;
    let summary = match run {
        Some(folder) => Some(crate::report::stored::summary(folder)?),
        None => None,
    };
    let fold = simulate(plan, world, run, summary.as_ref(), index)?;
    let title = format!(
        "hsome view: {} {} fold {} ({source})",
        plan.name, fold.shape, fold.fold
    );
    let framing = Framing {
        center: [0.0, 0.0, 0.0],
        distance: 160.0,
        azimuth: 90.0,
        elevation: -89.0,
    };
    let FoldShown {
        world: planar,
        shown,
        ..
    } = fold;
    let recordings: [Recording<State>; 2] = shown.map(|s| {
        let rows = s
            .states
            .iter()
            .zip(&s.path)
            .map(|(state, p)| {
                vec![
                    ("time".to_owned(), format!("{:.3} s", state.time)),
                    ("position".to_owned(), format!("{:.2}, {:.2}", p[0], p[1])),
                ]
            })
            .collect();
        Recording {
            title: s.title,
            times: s.states.iter().map(|x| x.time).collect(),
            poses: s.states,
            rows,
            verdict: s.verdict.join("; "),
        }
    });
    let mut viewer = Viewer::open(planar.model(), &title, framing, options.shadows)?;
    let mut replay = Replay::new(planar.model());
    play(
        &mut viewer,
        &title,
        &recordings,
        run.is_some(),
        options,
        &mut |viewer, _, state| Ok(viewer.show(replay.show(state)?)?),
    )
}
