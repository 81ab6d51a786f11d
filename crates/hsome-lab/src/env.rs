//! A scenario's world and task as the parts of a reinforcement-learning environment: what
//! the Python package's Gymnasium environments (`hsome.envs`) are built from, so another
//! learner meets the same robot, sensors and success rule as HSOME's reproductions.
//!
//! The double tap: an episode starts the producer's arm at the scenario's start pose (with
//! its `reproduction.start_jitter`), an action is the five joint targets held for one
//! decision (`demonstrator.sample_every` control periods, the rate HSOME decides at), an
//! observation is what HSOME observes (with the scenario's sensor noise). The episode ends
//! (`terminated`) when the arm has made a skin contact and is back within
//! `criteria.goal_tolerance` of the rest pose, or when it has made more taps than
//! `criteria.taps`; the reward is 1 on the step that ends it with exactly `criteria.taps`
//! taps, 0 otherwise, as a reproduction's success is counted (`kinds/tapping/task.rs`; the
//! single tap's "sooner than its demonstration" is left out, an environment has no
//! demonstration). It is truncated after `reproduction.max_decisions` decisions.
//!
//! The swim: an episode starts the salamander at a random placement in the pool (as the
//! scenario's `random_starts` are drawn), an action is the ten joint targets held for one
//! control period (HSOME decides every period in the swim), an observation is what HSOME
//! observes (`[world] observation`, the eyes as `[world]` sets them). The reward of a step is
//! the pool's cells (`criteria.cell` m squares) the head enters for the first time, less 1
//! when a wall contact begins: over an episode, the cells covered less the wall contacts,
//! the two things a swim is judged by (`kinds/swim/task.rs` judges them against the CPG,
//! which an environment has not). It is truncated after `reproduction.duration` seconds and
//! never terminated.

use crate::kind::Scenario;
use crate::kinds::swim::metrics::Area;
use crate::kinds::{self, swim, tapping};
use crate::plan::{self, Override};
use anyhow::{Result, anyhow};
use rand_chacha::ChaCha8Rng;
use sim_mujoco::contact::EpisodeRule;
use sim_mujoco::noise::SensorNoise;
use sim_mujoco::salamander::SalamanderWorld;
use sim_mujoco::tapping::{TappingPose, TappingWorld};
use std::path::PathBuf;

/// A scenario found and checked, with its path.
fn load(scenario: &str, overrides: &[Override]) -> Result<(PathBuf, Box<dyn Scenario>)> {
    let path = plan::locate(scenario)?;
    let loaded = kinds::load(&path, overrides)?;
    Ok((path, loaded))
}

fn wrong_kind((path, loaded): &(PathBuf, Box<dyn Scenario>), wanted: &str) -> anyhow::Error {
    anyhow!(
        "{}: a {} scenario; the {wanted} environment needs a {wanted} scenario",
        path.display(),
        loaded.kind()
    )
}

/// Everything a double-tap environment needs, from a checked tapping scenario.
#[derive(Debug)]
pub struct TapEnvSpec {
    pub world: TappingWorld,
    /// Control periods an action is held for.
    pub hold: usize,
    /// Decisions before the episode is truncated.
    pub max_decisions: usize,
    pub noise: SensorNoise,
    /// How skin contacts are counted (the teacher's rule).
    pub rule: EpisodeRule,
    /// Taps a successful episode makes.
    pub taps: usize,
    /// How close (rad, every joint) to rest the arm must end.
    pub goal_tolerance: f64,
    pub start: [f64; 5],
    /// Uniform jitter of the start pose, rad per joint.
    pub start_jitter: f64,
    pub rest: [f64; 5],
    /// The scenario's seed (the episodes' when `reset` is given none).
    pub seed: u64,
}

/// Where a double-tap episode stands after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TapOutcome {
    /// Skin contacts so far.
    pub taps: usize,
    /// Every joint within the goal tolerance of the rest pose.
    pub at_rest: bool,
    pub terminated: bool,
    pub reward: f64,
}

impl TapEnvSpec {
    /// The episode's state from the skin's noise-free reading at every control period so
    /// far and the arm's joints now: the module's rule, in one place.
    pub fn outcome(&self, skin: &[f64], joints: &[f64; 5]) -> TapOutcome {
        let taps = self.rule.episodes(skin).len();
        let touching = skin.last().is_some_and(|&f| f > self.rule.threshold);
        let at_rest = tapping::metrics::joint_distance(joints, &self.rest) <= self.goal_tolerance;
        let terminated = (taps >= 1 && !touching && at_rest) || taps > self.taps;
        TapOutcome {
            taps,
            at_rest,
            terminated,
            reward: f64::from(u8::from(terminated && taps == self.taps)),
        }
    }
}

/// The double-tap environment's parts from a tapping scenario (a name from `scenarios/` or
/// a path) with `overrides`; errors name the file, line and key, as `hsome experiment`'s.
pub fn tapping(scenario: &str, overrides: &[Override]) -> Result<TapEnvSpec> {
    let loaded = load(scenario, overrides)?;
    let plan = tapping::plan_of(&*loaded.1).ok_or_else(|| wrong_kind(&loaded, "tapping"))?;
    let (world, _) = crate::runner::load_world(plan, TappingWorld::load)?;
    let t = &plan.experiment;
    let r = &t.reproduction;
    Ok(TapEnvSpec {
        world,
        hold: t.teacher.sample_every,
        max_decisions: r.max_decisions,
        noise: r.sensor_noise(),
        rule: t.teacher.episodes,
        taps: t.criteria.taps,
        goal_tolerance: t.criteria.goal_tolerance,
        start: TappingPose::Start.joints(),
        start_jitter: r.start_jitter,
        rest: TappingPose::Rest.joints(),
        seed: plan.seed,
    })
}

/// Everything a swim environment needs, from a checked swim scenario.
#[derive(Debug)]
pub struct SwimEnvSpec {
    pub world: SalamanderWorld,
    /// Control periods before the episode is truncated.
    pub steps: usize,
    /// The pool's floor, m, and the side of its coverage cells.
    pub area: Area,
    pub cell: f64,
    /// The scenario's seed (the episodes' when `reset` is given none).
    pub seed: u64,
}

impl SwimEnvSpec {
    /// The pool's coverage cells.
    pub fn cells(&self) -> usize {
        let (nx, ny) = self.area.cells(self.cell);
        nx * ny
    }

    /// The coverage cell the head at `p` is in, if it is in the pool.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<usize> {
        self.area.cell_index(p, self.cell)
    }

    /// A random start `[x, y, yaw]`, as the scenario's random starts are drawn.
    pub fn random_start(&self, rng: &mut ChaCha8Rng) -> Option<[f64; 3]> {
        swim::runner::random_start(&self.world, rng)
    }
}

/// Where a swim episode stands: the cells entered and whether the body touches a wall.
#[derive(Debug, Clone)]
pub struct SwimScore {
    visited: Vec<bool>,
    touching: bool,
}

/// What one swim step earned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwimStep {
    /// The head entered a cell for the first time this episode.
    pub entered: bool,
    /// A wall contact began.
    pub contact: bool,
    /// `entered` less `contact`.
    pub reward: f64,
    /// The share of the pool's cells entered so far.
    pub coverage: f64,
}

impl SwimScore {
    /// An episode's score at its start, the head at `head` and `touching` a wall or not
    /// (the start's own cell is entered, and earns nothing).
    pub fn new(spec: &SwimEnvSpec, head: [f64; 2], touching: bool) -> Self {
        let mut score = SwimScore {
            visited: vec![false; spec.cells()],
            touching,
        };
        score.enter(spec, head);
        score
    }

    fn enter(&mut self, spec: &SwimEnvSpec, head: [f64; 2]) -> bool {
        match spec.cell_of(head) {
            Some(i) if !self.visited[i] => {
                self.visited[i] = true;
                true
            }
            _ => false,
        }
    }

    /// The step to the head at `head`, `touching` a wall or not: the module's reward rule,
    /// in one place.
    pub fn step(&mut self, spec: &SwimEnvSpec, head: [f64; 2], touching: bool) -> SwimStep {
        let entered = self.enter(spec, head);
        let contact = touching && !self.touching;
        self.touching = touching;
        let covered = self.visited.iter().filter(|&&v| v).count();
        SwimStep {
            entered,
            contact,
            reward: f64::from(u8::from(entered)) - f64::from(u8::from(contact)),
            coverage: covered as f64 / self.visited.len() as f64,
        }
    }
}

/// The swim environment's parts from a swim scenario (a name from `scenarios/` or a path)
/// with `overrides`; errors name the file, line and key, as `hsome experiment`'s.
pub fn swim(scenario: &str, overrides: &[Override]) -> Result<SwimEnvSpec> {
    let loaded = load(scenario, overrides)?;
    let plan = swim::plan_of(&*loaded.1).ok_or_else(|| wrong_kind(&loaded, "swim"))?;
    let (world, _) = swim::runner::load(plan)?;
    let [x, y] = world.pool();
    let s = &plan.experiment;
    Ok(SwimEnvSpec {
        steps: swim::task::steps(s, world.control_period()),
        world,
        area: Area { x, y },
        cell: s.criteria.cell,
        seed: plan.seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swim_earns_each_new_cell_once_and_loses_one_for_each_wall_contact_begun() {
        let spec = swim("swim", &[]).expect("the project's swim scenario loads");
        let (x0, y0) = (spec.area.x.0, spec.area.y.0);
        let cell = |i: f64| [x0 + (i + 0.5) * spec.cell, y0 + 0.5 * spec.cell];
        let mut score = SwimScore::new(&spec, cell(0.0), false);
        let rewards: Vec<f64> = [
            (cell(0.0), false), // the start's own cell: nothing
            (cell(1.0), false), // a new cell: 1
            (cell(1.0), true),  // a contact begins: -1
            (cell(2.0), true),  // a new cell during the same contact: 1
            (cell(0.0), false), // back to a cell seen: nothing
            (cell(0.0), true),  // a second contact: -1
        ]
        .into_iter()
        .map(|(head, touching)| score.step(&spec, head, touching).reward)
        .collect();
        assert_eq!(rewards, [0.0, 1.0, -1.0, 1.0, 0.0, -1.0]);
        let last = score.step(&spec, [x0 - 1.0, y0], false);
        assert_eq!(last.coverage, 3.0 / spec.cells() as f64);
        assert!(
            !last.entered && !last.contact,
            "outside the pool nothing is entered"
        );
    }
}
