//! What an experiment kind is: the [`Experiment`] trait each kind implements (read its plan,
//! load and check its world, run, write its report and figures, render a trial, play it in
//! the viewer), and the object-safe faces the registry (`kinds`) and the commands use, so
//! that no command matches on kinds. A kind is a folder of `kinds/` and one line of
//! `kinds/mod.rs`; `docs/architecture.md` says which files it needs.

use anyhow::{Context, Result};
use std::any::Any;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use crate::plan::cost::Cost;
use crate::plan::{ConfigFile, Override, Plan, Videos, Weights};
use crate::report::{Drawn, Written};
use crate::run_folder::RunFolder;
use crate::runner::progress::Progress;

/// One experiment kind, as the scenario key `experiment = "<NAME>"` names it. Every method
/// is the kind's own code; the commands reach it through [`Kind`] and [`Scenario`].
pub(crate) trait Experiment: fmt::Debug + Send + Sync + 'static {
    /// The value of a scenario's `experiment` key, and of its run's `summary.json`.
    const NAME: &'static str;
    /// What only this kind's scenarios hold: the `E` of [`Plan<E>`].
    type Part: fmt::Debug + Clone + Send + Sync + 'static;
    /// Its loaded world, shared by every trial.
    type World: Send + Sync + 'static;
    /// What a run produced, for [`Experiment::write`].
    type Run;
    /// Its `summary.json`, written by [`Experiment::write`] and read back by every command.
    type Summary: RunSummary + serde::Serialize + serde::de::DeserializeOwned + 'static;

    /// Reads and checks this kind's keys of a scenario file (`hierarchy`: the overrides of
    /// the hierarchy configuration it names).
    fn plan(file: ConfigFile, hierarchy: &[Override]) -> Result<Plan<Self::Part>>;
    /// Loads the plan's world (`world.model`); returns it and the seconds it took.
    fn load(plan: &Plan<Self::Part>) -> Result<(Self::World, f64)>;
    /// The checks that need the loaded world; returns the run's cost estimate, refused
    /// beyond the machine unless the plan allows a large run.
    fn check(plan: &Plan<Self::Part>, world: &Self::World) -> Result<Cost>;
    /// Demonstrates, teaches, reproduces every trial and measures it.
    fn run(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        load_seconds: f64,
        progress: &Progress,
    ) -> Result<Self::Run>;
    /// Writes the run folder: inputs, hierarchies, traces, `summary.json`, `timing.json`,
    /// figures and `report.md`.
    fn write(
        folder: &RunFolder,
        plan: &Plan<Self::Part>,
        run: &Self::Run,
        threads: usize,
    ) -> Result<Written>;
    /// The figures of a run folder of this kind, drawn from its files alone.
    fn figures(folder: &Path) -> Result<Vec<Drawn>>;

    /// What the panes of this kind's videos show, one sentence.
    #[cfg(feature = "video")]
    const PANES: &'static str;
    /// Renders trial `trial` of the run in `folder` (its plan, world and `summary.json`)
    /// into `out`, re-simulated and checked against the summary first.
    #[cfg(feature = "video")]
    fn render(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        folder: &Path,
        summary: &Self::Summary,
        trial: usize,
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<crate::video::Encoded>;

    /// Plays trial `options.trial` in MuJoCo's viewer: from the run folder `run` (checked
    /// against its summary), or taught from the scenario as a run teaches it. `source`
    /// names where it came from.
    #[cfg(feature = "viewer")]
    fn view(
        plan: &Plan<Self::Part>,
        world: &Self::World,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown>;
}

/// What every kind's `summary.json` says, read through the kind's own type: what
/// `hsome compare`, `sweep` and `tune` tabulate without knowing the kind.
pub(crate) trait RunSummary: Send + Sync {
    /// The kind's name, as the file holds it.
    fn experiment(&self) -> &str;
    fn trials(&self) -> usize;
    /// Trials that met the criteria.
    fn success(&self) -> usize;
    /// Whether enough did.
    fn criteria_met(&self) -> bool;
    /// The selection weights the run reproduced with.
    fn weights(&self) -> Weights;
    /// Trials by outcome class, by the classes' names (none for a kind without classes).
    fn outcomes(&self) -> Vec<(String, usize)>;
    /// The counts `hsome compare` shows below trials and success, in their order.
    fn tallies(&self) -> Vec<Tally>;
    /// The summary as its file holds it.
    fn to_json(&self) -> serde_json::Result<serde_json::Value>;
    /// What `hsome compare` tabulates as measures (its numbers), and a sentence naming what a
    /// kind leaves out as too fine to read side by side (empty: nothing).
    fn compared(&self) -> serde_json::Result<(serde_json::Value, &'static str)> {
        Ok((self.to_json()?, ""))
    }
}

/// A count of trials, with where it sorts among its kind's counts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Tally {
    pub order: usize,
    pub label: String,
    pub count: usize,
}

/// An experiment kind as the registry holds it.
pub(crate) trait Kind: Sync {
    fn name(&self) -> &'static str;
    /// The checked plan of a scenario file of this kind.
    fn plan(&self, file: ConfigFile, hierarchy: &[Override]) -> Result<Box<dyn Scenario>>;
    /// The figures of one of its run folders.
    fn figures(&self, folder: &Path) -> Result<Vec<Drawn>>;
    /// The `summary.json` of one of its run folders.
    fn summary(&self, folder: &Path) -> Result<Box<dyn RunSummary>>;
}

impl<E: Experiment> Kind for E {
    fn name(&self) -> &'static str {
        E::NAME
    }

    fn plan(&self, file: ConfigFile, hierarchy: &[Override]) -> Result<Box<dyn Scenario>> {
        Ok(Box::new(Planned::<E>(E::plan(file, hierarchy)?)))
    }

    fn figures(&self, folder: &Path) -> Result<Vec<Drawn>> {
        E::figures(folder)
    }

    fn summary(&self, folder: &Path) -> Result<Box<dyn RunSummary>> {
        Ok(Box::new(crate::report::stored::summary::<E::Summary>(
            folder,
        )?))
    }
}

/// A checked scenario of any kind: what the commands do with a plan without knowing its
/// kind.
pub(crate) trait Scenario: fmt::Debug + Send + Sync {
    /// Its kind's name.
    fn kind(&self) -> &'static str;
    /// The scenario's name (the run folder's).
    fn name(&self) -> &str;
    /// The run's seed, overrides applied.
    fn seed(&self) -> u64;
    /// Whether the run may exceed the cost check's limits (`allow_large_run`).
    fn allow_large_run(&self) -> bool;
    /// Which trials the report shows as videos.
    fn videos(&self) -> Videos;
    /// Everything a run checks before it creates a folder, with the world from `worlds`
    /// (loaded the first time its model is asked for); returns the cost estimate.
    fn check(&self, worlds: &mut Worlds) -> Result<Cost>;
    /// Loads and checks the world: a run that then needs only a folder.
    fn prepare(&self) -> Result<Box<dyn Prepared + '_>>;
    /// Renders `trials` of the run in `folder` into `out`.
    #[cfg(feature = "video")]
    fn render(
        &self,
        folder: &Path,
        trials: &[usize],
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<Vec<crate::video::Rendered>>;
    /// What the panes of its videos show.
    #[cfg(feature = "video")]
    fn panes(&self) -> &'static str;
    /// Plays a trial in the viewer (see [`Experiment::view`]).
    #[cfg(feature = "viewer")]
    fn view(
        &self,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown>;
    /// The plan itself, for a command that serves one kind only (`hsome tune`).
    fn as_any(&self) -> &dyn Any;
}

/// A plan of kind `E`.
pub(crate) struct Planned<E: Experiment>(pub Plan<E::Part>);

impl<E: Experiment> fmt::Debug for Planned<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple(E::NAME).field(&self.0).finish()
    }
}

/// A plan with its world loaded and checked.
pub(crate) trait Prepared: Sync {
    /// The run, written into `folder`.
    fn run(&self, folder: &RunFolder, progress: &Progress, threads: usize) -> Result<Written>;
}

struct Loaded<'a, E: Experiment> {
    plan: &'a Plan<E::Part>,
    world: E::World,
    seconds: f64,
}

impl<E: Experiment> Prepared for Loaded<'_, E> {
    fn run(&self, folder: &RunFolder, progress: &Progress, threads: usize) -> Result<Written> {
        let run = E::run(self.plan, &self.world, self.seconds, progress)?;
        E::write(folder, self.plan, &run, threads)
    }
}

impl<E: Experiment> Scenario for Planned<E> {
    fn kind(&self) -> &'static str {
        E::NAME
    }

    fn name(&self) -> &str {
        &self.0.name
    }

    fn seed(&self) -> u64 {
        self.0.seed
    }

    fn allow_large_run(&self) -> bool {
        self.0.allow_large_run
    }

    fn videos(&self) -> Videos {
        self.0.videos
    }

    fn check(&self, worlds: &mut Worlds) -> Result<Cost> {
        E::check(&self.0, worlds.get::<E>(&self.0)?)
    }

    fn prepare(&self) -> Result<Box<dyn Prepared + '_>> {
        let (world, seconds) = E::load(&self.0)?;
        E::check(&self.0, &world)?;
        Ok(Box::new(Loaded::<E> {
            plan: &self.0,
            world,
            seconds,
        }))
    }

    #[cfg(feature = "video")]
    fn render(
        &self,
        folder: &Path,
        trials: &[usize],
        options: &crate::video::VideoOptions,
        out: &Path,
    ) -> Result<Vec<crate::video::Rendered>> {
        let summary: E::Summary = crate::report::stored::summary(folder)?;
        let (world, _) = E::load(&self.0)?;
        crate::video::timed(trials, |trial| {
            E::render(&self.0, &world, folder, &summary, trial, options, out)
        })
    }

    #[cfg(feature = "video")]
    fn panes(&self) -> &'static str {
        E::PANES
    }

    #[cfg(feature = "viewer")]
    fn view(
        &self,
        run: Option<&Path>,
        source: &str,
        options: &crate::view::ViewOptions,
    ) -> Result<crate::view::Shown> {
        let (world, _) = E::load(&self.0)?;
        E::check(&self.0, &world)?;
        E::view(&self.0, &world, run, source, options)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// Worlds loaded to check plans against, one per kind and model file: a sweep checks every
/// point and loads each model it names once.
#[derive(Default)]
pub(crate) struct Worlds {
    loaded: HashMap<(&'static str, PathBuf), Box<dyn Any + Send + Sync>>,
}

impl Worlds {
    /// The world of `plan`, loaded the first time its model is asked for.
    fn get<E: Experiment>(&mut self, plan: &Plan<E::Part>) -> Result<&E::World> {
        let key = (E::NAME, plan.model.clone());
        if !self.loaded.contains_key(&key) {
            let world: Box<dyn Any + Send + Sync> = Box::new(E::load(plan)?.0);
            self.loaded.insert(key.clone(), world);
        }
        self.loaded
            .get(&key)
            .and_then(|w| w.downcast_ref::<E::World>())
            .with_context(|| {
                format!(
                    "the {} world of {} was not kept",
                    E::NAME,
                    plan.model.display()
                )
            })
    }
}
