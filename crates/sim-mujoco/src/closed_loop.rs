//! The closed loop that lets HSOME drive a world: observe, ask the recall for the next
//! bottom node, command its action, and advance the physics — repeated for every decision.
//! An observer sees every decision and every control period, so experiments can log
//! whatever they measure without this module knowing about it.

use hsome_core::{HsomeError, Recall, StepView};
use std::time::{Duration, Instant};

use crate::error::SimError;
use crate::world::World;

/// An external push applied when a given decision is taken (paper: "a human or artificial
/// push"), to exercise perturbation recovery.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// The decision (0-based) at which the push starts.
    pub at_decision: usize,
    /// The body pushed.
    pub body: String,
    /// World-frame force at the body's centre of mass, N.
    pub force: [f64; 3],
    /// How long the force acts, s of simulated time.
    pub duration: f64,
}

/// How long a reproduction runs and how often it decides.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoopPlan {
    /// Most HSOME decisions to take.
    pub decisions: usize,
    /// Control periods each decision's command is held for (the demonstrations' sub-sampling
    /// factor, so decisions come at the rate the hierarchy was trained at).
    pub hold: usize,
    /// Pushes during the reproduction.
    pub pushes: Vec<Push>,
    /// End the reproduction once a goal node has won: a bottom node whose immediate reward
    /// is at least this (the demonstrations' terminal reward, on their last samples). The
    /// task is then done. `None` never ends early.
    pub goal: Option<f64>,
    /// Control periods to keep simulating after the goal, holding its command, so the arm
    /// physically arrives where the goal node sends it.
    pub settle: usize,
}

/// How a reproduction ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOutcome {
    /// Decisions taken.
    pub decisions: usize,
    /// The decision at which a goal node won, if one did (with a `goal`).
    pub goal: Option<usize>,
    /// Wall-clock seconds spent in HSOME's decisions (`Recall::step`).
    pub decide_seconds: f64,
    /// Wall-clock seconds spent simulating (`World::advance`).
    pub physics_seconds: f64,
}

/// What a closed loop reports to its observer.
pub trait LoopObserver<W: World> {
    /// A decision was taken from `observation`; `world` is still in the observed state.
    fn decided(&mut self, world: &W, observation: &[f64], step: &StepView<'_>);
    /// Right after [`LoopObserver::decided`]: the recall itself, to read the full IM, HM, DR
    /// and AP vectors of that decision.
    fn recalled(&mut self, _recall: &Recall<'_>) {}
    /// One control period has been simulated.
    fn advanced(&mut self, world: &W);
}

/// Why a closed loop stopped early.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// The world refused a command or the physics diverged.
    #[error("decision {decision}: {source}")]
    Sim {
        /// The decision being executed.
        decision: usize,
        /// What the world reported.
        source: SimError,
    },
    /// The hierarchy was trained on other channels than the world observes or takes.
    #[error(
        "the hierarchy's {what} channels are ({}), the world's are ({})",
        hierarchy.join(", "),
        world.join(", ")
    )]
    Channels {
        /// "observation" or "action".
        what: &'static str,
        hierarchy: Vec<String>,
        world: Vec<String>,
    },
    /// The recall refused the observation.
    #[error("decision {decision}: {source}")]
    Recall {
        /// The decision being taken.
        decision: usize,
        /// What the recall reported.
        source: HsomeError,
    },
}

/// Runs `plan` on `world` under `recall`, reporting to `observer`.
pub fn reproduce<W: World, O: LoopObserver<W>>(
    world: &mut W,
    recall: &mut Recall<'_>,
    plan: &LoopPlan,
    observer: &mut O,
) -> Result<LoopOutcome, LoopError> {
    let hierarchy = recall.hierarchy();
    let observed: Vec<&str> = world
        .observation_channels()
        .iter()
        .map(|c| c.name)
        .collect();
    for (what, trained, world) in [
        ("observation", hierarchy.observation_names(), &observed[..]),
        ("action", hierarchy.action_names(), world.action_channels()),
    ] {
        if trained.len() != world.len() || trained.iter().zip(world).any(|(a, b)| a != b) {
            return Err(LoopError::Channels {
                what,
                hierarchy: trained.to_vec(),
                world: world.iter().map(|n| (*n).to_owned()).collect(),
            });
        }
    }
    let (mut decide, mut physics) = (Duration::ZERO, Duration::ZERO);
    let mut command = vec![0.0; world.action_channels().len()];
    for decision in 0..plan.decisions {
        let sim = |source| LoopError::Sim { decision, source };
        for push in plan.pushes.iter().filter(|p| p.at_decision == decision) {
            world
                .push(&push.body, push.force, push.duration)
                .map_err(sim)?;
        }
        let observation = world.observe();
        let started = Instant::now();
        let step = recall
            .step(&observation)
            .map_err(|source| LoopError::Recall { decision, source })?;
        decide += started.elapsed();
        observer.decided(world, &observation, &step);
        if step.command.len() != command.len() {
            return Err(sim(SimError::WrongLength {
                what: "HSOME command",
                expected: command.len(),
                got: step.command.len(),
            }));
        }
        command.copy_from_slice(step.command);
        let goal = plan
            .goal
            .is_some_and(|g| hierarchy.node_reward(step.winner) >= g);
        observer.recalled(recall);
        world.command(&command).map_err(sim)?;
        let periods = plan.hold.max(1) + if goal { plan.settle } else { 0 };
        for _ in 0..periods {
            let started = Instant::now();
            world.advance().map_err(sim)?;
            physics += started.elapsed();
            observer.advanced(world);
        }
        if goal {
            return Ok(LoopOutcome {
                decisions: decision + 1,
                goal: Some(decision),
                decide_seconds: decide.as_secs_f64(),
                physics_seconds: physics.as_secs_f64(),
            });
        }
    }
    Ok(LoopOutcome {
        decisions: plan.decisions,
        goal: None,
        decide_seconds: decide.as_secs_f64(),
        physics_seconds: physics.as_secs_f64(),
    })
}
