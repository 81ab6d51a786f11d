//! HSOME swims (paper V-B, issue 7's swim goals): trained on the swimming demonstrator's ten
//! 40-step chunks with the paper's salamander hierarchy, it drives the salamander from the
//! proximity difference alone, endogenously (λ = 0.01, ψ = 0.99, STM reset every period),
//! and is compared over the same pool, start and duration with the CPG it learned from. A
//! single SOM layer (input match only) cannot keep the body oscillating.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights, StepView,
    TrainingSet,
};
use hsome_lab::metrics::{Area, coverage, longest_stuck, mean_speed};
use sim_mujoco::World;
use sim_mujoco::closed_loop::{LoopObserver, LoopPlan, reproduce};
use sim_mujoco::cpg::{Cpg, CpgParams, spine_offset};
use sim_mujoco::demonstrator::SwimTeacher;
use sim_mujoco::salamander::{
    ACTION_CHANNELS, OBSERVATION_CHANNELS, SalamanderTrial, SalamanderWorld, default_model_path,
};

/// Simulated seconds of each swim: long enough to cross the 12 m pool several times and meet
/// walls at many angles (the CPG swims ~0.2 m/s), short enough for the dev profile.
const DURATION: f64 = 180.0;
/// Coverage cells, m.
const CELL: f64 = 0.5;
/// "Stuck" = staying within this radius, m (a free swimmer leaves it in under 3 s).
const STUCK_RADIUS: f64 = 0.5;
/// Speed is measured over 1-s windows so the head's sway averages out.
const SPEED_WINDOW_S: f64 = 1.0;
/// The first seconds, from a straight body at rest, are left out of the oscillation measure.
const START_UP_S: f64 = 2.0;

/// Goals (issue 7).
const MIN_COVERAGE_RATIO: f64 = 0.8;
const MIN_SPEED_RATIO: f64 = 0.5;
const MAX_STUCK_S: f64 = 20.0;

/// What one swim leaves behind, one entry per control period.
#[derive(Default)]
struct Trace {
    path: Vec<[f64; 2]>,
    tail: Vec<f64>,
    touching: Vec<bool>,
    /// Per HSOME decision: the winner and the period step.
    winners: Vec<(usize, usize)>,
    /// Per HSOME decision: the proximity difference and the heading.
    observations: Vec<f64>,
    heading: Vec<f64>,
}

impl Trace {
    fn record(&mut self, t: &SalamanderTrial<'_>) {
        let p = t.head_position();
        self.path.push([p[0], p[1]]);
        self.tail.push(t.joint_angles()[5]);
        self.touching.push(t.touching_wall());
    }
}

impl LoopObserver<SalamanderTrial<'_>> for Trace {
    fn decided(&mut self, w: &SalamanderTrial<'_>, o: &[f64], step: &StepView<'_>) {
        self.winners.push((step.winner, step.period_step));
        self.observations.push(o[0]);
        self.heading.push(w.heading());
    }
    fn advanced(&mut self, world: &SalamanderTrial<'_>) {
        self.record(world);
    }
}

#[derive(Debug)]
struct Outcome {
    coverage: f64,
    speed: f64,
    stuck: f64,
    /// Separate episodes of touching a wall.
    contacts: usize,
    /// Control periods spent touching a wall.
    touching: usize,
    /// Standard deviation and peak-to-peak of the tail joint after the start-up, rad.
    tail_sd: f64,
    tail_p2p: f64,
}

fn measure(trace: &Trace, world: &SalamanderWorld, dt: f64) -> Outcome {
    let [x, y] = world.pool();
    let skip = (START_UP_S / dt).round() as usize;
    let tail = &trace.tail[skip.min(trace.tail.len())..];
    let mean = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let sd =
        (tail.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / tail.len().max(1) as f64).sqrt();
    let p2p = tail.iter().copied().fold(f64::MIN, f64::max)
        - tail.iter().copied().fold(f64::MAX, f64::min);
    Outcome {
        coverage: coverage(&trace.path, Area { x, y }, CELL),
        speed: mean_speed(&trace.path, dt, (SPEED_WINDOW_S / dt).round() as usize),
        stuck: longest_stuck(&trace.path, dt, STUCK_RADIUS),
        contacts: trace
            .touching
            .iter()
            .zip(std::iter::once(&false).chain(&trace.touching))
            .filter(|(now, before)| **now && !**before)
            .count(),
        touching: trace.touching.iter().filter(|&&t| t).count(),
        tail_sd: sd,
        tail_p2p: p2p,
    }
}

/// The CPG with wall-avoidance feedback, as the demonstrator swims, from the world's start.
fn cpg_swim(world: &SalamanderWorld, steps: usize) -> Trace {
    let mut t = world.trial().unwrap();
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    let mut trace = Trace::default();
    for _ in 0..steps {
        let (l, r) = t.eyes();
        t.command(&cpg.step(spine_offset(l, r))).unwrap();
        t.advance().unwrap();
        trace.record(&t);
    }
    trace
}

fn hsome_swim(
    world: &SalamanderWorld,
    hierarchy: &Hierarchy,
    weights: SelectionWeights,
    period: usize,
    steps: usize,
) -> Trace {
    let mut t = world.trial().unwrap();
    let config = RecallConfig {
        period: Some(period),
        ..RecallConfig::new(weights)
    };
    let mut recall = Recall::new(hierarchy, config).unwrap();
    // One decision per control period, as the demonstrations were recorded.
    let plan = LoopPlan {
        decisions: steps,
        hold: 1,
        ..LoopPlan::default()
    };
    let mut trace = Trace::default();
    reproduce(&mut t, &mut recall, &plan, &mut trace).unwrap();
    trace
}

/// The paper's salamander configuration (IV-B 4): D = 4, height 4, bottom 5x5 trained for
/// 100,000 steps with the Moore schedule from a(0) = 0.9, sequence layers 10x10, 7x7, 5x5.
fn paper_config(seed: u64) -> HierarchyConfig {
    let mut config = HierarchyConfig {
        stm_capacity: 4,
        height: Some(4),
        layers: [10, 7, 5]
            .into_iter()
            .map(|n| LayerShape { rows: n, cols: n })
            .collect(),
        ..HierarchyConfig::default()
    };
    config.bottom.rows = 5;
    config.bottom.cols = 5;
    config.bottom.steps = 100_000;
    config.bottom.learning_rate = 0.9;
    config.bottom.seed = seed;
    config
}

#[test]
fn hsome_swims_and_avoids_walls_and_a_single_layer_cannot_oscillate() {
    let world = SalamanderWorld::load(&default_model_path()).unwrap();
    let teacher = SwimTeacher::default();
    let recording = teacher.demonstrate(&world, 1).unwrap();
    let names = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let set = TrainingSet::new(
        names(&OBSERVATION_CHANNELS),
        names(&ACTION_CHANNELS),
        recording.demonstrations(),
    )
    .unwrap();
    let hierarchy = Hierarchy::train(&paper_config(1), &set).unwrap();
    assert_eq!(hierarchy.height(), 4);

    let dt = world.trial().unwrap().control_period();
    let steps = (DURATION / dt).round() as usize;
    let paper = SelectionWeights::new(0.01, 0.99, 0.0).unwrap();
    let input_only = SelectionWeights::new(1.0, 0.0, 0.0).unwrap();
    let (cpg, hsome, single) = std::thread::scope(|s| {
        let cpg = s.spawn(|| cpg_swim(&world, steps));
        let hsome = s.spawn(|| hsome_swim(&world, &hierarchy, paper, teacher.chunk, steps));
        let single = hsome_swim(&world, &hierarchy, input_only, teacher.chunk, steps);
        (cpg.join().unwrap(), hsome.join().unwrap(), single)
    });
    let (c, h, a) = (
        measure(&cpg, &world, dt),
        measure(&hsome, &world, dt),
        measure(&single, &world, dt),
    );
    let distinct = |t: &Trace| {
        let mut w: Vec<usize> = t.winners.iter().map(|w| w.0).collect();
        w.sort_unstable();
        w.dedup();
        w.len()
    };
    eprintln!(
        "chunks' initial observations {:.3?}",
        recording
            .chunks
            .iter()
            .map(|c| c.initial_observation)
            .collect::<Vec<_>>()
    );
    if std::env::var_os("SWIM_DEBUG").is_some() {
        // Where HSOME is at the start of every period, what it sees and which node it starts.
        for p in 0..hsome.winners.len() / teacher.chunk {
            let k = p * teacher.chunk;
            let at = hsome.path[k];
            eprintln!(
                "period {p}: at ({:.2}, {:.2}) heading {:.2} observation {:.3} first node {}",
                at[0], at[1], hsome.heading[k], hsome.observations[k], hsome.winners[k].0
            );
        }
    }
    eprintln!("{DURATION} s from the pool centre, facing +y:");
    eprintln!("  CPG   {c:.3?}");
    eprintln!(
        "  HSOME {h:.3?} ({} distinct bottom nodes)",
        distinct(&hsome)
    );
    eprintln!(
        "  IM only {a:.3?} ({} distinct bottom nodes)",
        distinct(&single)
    );
    eprintln!(
        "  HSOME / CPG: coverage {:.2}, speed {:.2}",
        h.coverage / c.coverage,
        h.speed / c.speed
    );

    assert!(
        h.coverage >= MIN_COVERAGE_RATIO * c.coverage,
        "coverage {:.3} < {MIN_COVERAGE_RATIO} x CPG's {:.3}",
        h.coverage,
        c.coverage
    );
    assert!(
        h.speed >= MIN_SPEED_RATIO * c.speed,
        "speed {:.3} < {MIN_SPEED_RATIO} x CPG's {:.3}",
        h.speed,
        c.speed
    );
    assert!(h.stuck <= MAX_STUCK_S, "stuck for {:.1} s", h.stuck);
    // HSOME keeps the body oscillating like the CPG; input match alone does not.
    assert!(h.tail_sd > 0.5 * c.tail_sd, "{h:?} vs {c:?}");
    // The baseline itself must be the wall-avoiding swimmer it is meant to be.
    assert!(c.touching * 20 < steps, "CPG touching walls: {c:?}");
    eprintln!(
        "wall contacts (episodes / control periods touching): CPG {} / {}, HSOME {} / {}",
        c.contacts, c.touching, h.contacts, h.touching
    );
    assert!(
        a.tail_p2p < 0.2 * c.tail_p2p,
        "input match alone still oscillates: {a:?} vs CPG {c:?}"
    );
    assert!(
        a.tail_sd < 0.2 * c.tail_sd,
        "input match alone still oscillates: {a:?} vs CPG {c:?}"
    );
}
