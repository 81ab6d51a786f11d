//! HSOME drives the producer's arm: trained on one demonstrated double tap, it taps twice
//! and goes to rest; without the historical match it cannot.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, Recall, RecallConfig, Sample, SelectionWeights,
    StepView, TrainingSet,
};
use sim_mujoco::closed_loop::{LoopObserver, LoopPlan, reproduce};
use sim_mujoco::demonstrator::TapTeacher;
use sim_mujoco::tapping::{
    ACTION_CHANNELS, OBSERVATION, TappingPose, TappingTrial, TappingWorld, default_model_path,
};
use sim_mujoco::{World, channel_names};

#[derive(Default)]
struct Skin {
    force: Vec<f64>,
    hm: Vec<f64>,
    winners: Vec<usize>,
}

impl LoopObserver<TappingTrial<'_>> for Skin {
    fn decided(&mut self, _: &TappingTrial<'_>, _: &[f64], step: &StepView<'_>) {
        self.hm.push(step.historical_match);
        self.winners.push(step.winner);
    }
    fn advanced(&mut self, world: &TappingTrial<'_>) {
        self.force.push(world.skin_pressure());
    }
}

fn run(weights: SelectionWeights, seed: u64) -> (usize, f64, Skin) {
    let world = TappingWorld::load(&default_model_path()).unwrap();
    let teacher = TapTeacher::default();
    let demo = teacher.demonstrate(&world, seed).unwrap();
    let names = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let set = TrainingSet::new(
        channel_names(&OBSERVATION),
        names(&ACTION_CHANNELS),
        vec![demo.demonstration.clone()],
    )
    .unwrap();
    let mut config = HierarchyConfig::default();
    config.bottom.seed = seed;
    let hierarchy = Hierarchy::train(&config, &set).unwrap();
    let mut recall = Recall::new(&hierarchy, RecallConfig::new(weights)).unwrap();
    let mut trial = world.trial(TappingPose::Start);
    trial.set_joints(&demo.recording[0].joints).unwrap();
    let plan = LoopPlan {
        decisions: 2 * demo.demonstration.len(),
        hold: teacher.sample_every,
        pushes: vec![],
        goal: Some(1.0),
        settle: 50,
    };
    let mut skin = Skin::default();
    reproduce(&mut trial, &mut recall, &plan, &mut skin).unwrap();
    let taps = teacher.episodes.episodes(&skin.force).len();
    let end = trial.joint_angles();
    let rest_error = end
        .iter()
        .zip(&demo.rest)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (taps, rest_error, skin)
}

#[test]
fn hsome_reproduces_a_double_tap() {
    for seed in 0..3 {
        let (taps, rest_error, skin) = run(SelectionWeights::new(0.1, 0.9, 0.0).unwrap(), seed);
        eprintln!(
            "seed {seed}: taps {taps}, rest error {rest_error:.3}, hm {:?}",
            skin.hm
                .iter()
                .map(|h| (h * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
        assert_eq!(taps, 2, "seed {seed}");
        assert!(
            rest_error < 0.1,
            "seed {seed}: ended {rest_error} rad from rest"
        );
    }
}

#[test]
fn input_match_alone_does_not() {
    let mut failures = 0;
    for seed in 0..3 {
        let (taps, rest_error, _) = run(SelectionWeights::new(1.0, 0.0, 0.0).unwrap(), seed);
        eprintln!("ablation seed {seed}: taps {taps}, rest error {rest_error:.3}");
        if taps != 2 || rest_error >= 0.1 {
            failures += 1;
        }
    }
    assert!(failures >= 2, "the double tap needs the historical match");
}

#[test]
fn a_hierarchy_trained_on_other_channels_is_refused_before_the_first_step() {
    let world = TappingWorld::load(&default_model_path()).unwrap();
    let mut names = channel_names(&OBSERVATION);
    names[6] = "skin".into();
    let samples = (0..4)
        .map(|t| Sample {
            observation: vec![t as f64; 7],
            action: vec![0.0; 5],
            reward: 0.0,
        })
        .collect();
    let set = TrainingSet::new(
        names,
        ACTION_CHANNELS.iter().map(|n| n.to_string()).collect(),
        vec![Demonstration::new(samples)],
    )
    .unwrap();
    let mut config = HierarchyConfig::default();
    config.bottom.steps = 100;
    let h = Hierarchy::train(&config, &set).unwrap();
    let mut recall = Recall::new(
        &h,
        RecallConfig::new(SelectionWeights::new(0.1, 0.9, 0.0).unwrap()),
    )
    .unwrap();
    let mut trial = world.trial(TappingPose::Start);
    let plan = LoopPlan {
        decisions: 3,
        hold: 1,
        ..LoopPlan::default()
    };
    struct Nothing;
    impl<W: World> LoopObserver<W> for Nothing {
        fn decided(&mut self, _: &W, _: &[f64], _: &StepView<'_>) {
            panic!("no decision may be taken");
        }
        fn advanced(&mut self, _: &W) {}
    }
    let err = reproduce(&mut trial, &mut recall, &plan, &mut Nothing)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("observation channels") && err.contains("skin_pressure"),
        "{err}"
    );
}
