//! The tapping demonstrator records what it was asked to, as the touch sensors show.
#![allow(clippy::unwrap_used)]

use sim_mujoco::demonstrator::{TapRewards, TapTeacher};
use sim_mujoco::tapping::{TappingWorld, default_model_path};

fn world() -> TappingWorld {
    TappingWorld::load(&default_model_path()).unwrap()
}

#[test]
fn a_double_tap_has_two_contact_episodes_and_ends_at_rest() {
    let world = world();
    let teacher = TapTeacher::default();
    for seed in 0..3 {
        let demo = teacher.demonstrate(&world, seed).unwrap();
        assert_eq!(demo.contacts.len(), 2, "seed {seed}");
        let n = demo.demonstration.len();
        assert!(
            (90..=115).contains(&n),
            "seed {seed}: {n} samples, the paper has about 102"
        );
        let last = demo.recording.last().unwrap();
        for (q, r) in last.joints.iter().zip(&demo.rest) {
            assert!(
                (q - r).abs() < 0.05,
                "seed {seed}: ended at {:?}, rest {:?}",
                last.joints,
                demo.rest
            );
        }
        // The paper's reward convention: 1.0 on the last sample only.
        let rewards: Vec<f64> = demo
            .demonstration
            .samples
            .iter()
            .map(|s| s.reward)
            .collect();
        assert_eq!(rewards.iter().sum::<f64>(), 1.0);
        assert_eq!(*rewards.last().unwrap(), 1.0);
        // The skin is pressed during each episode, not only touched.
        for c in &demo.contacts {
            let peak = demo.recording[c.clone()]
                .iter()
                .map(|r| r.skin)
                .fold(0.0, f64::max);
            assert!(peak > 1.0, "seed {seed}: peak skin force {peak} N");
        }
    }
}

#[test]
fn a_triple_tap_has_three() {
    let teacher = TapTeacher {
        taps: 3,
        ..TapTeacher::default()
    };
    let demo = teacher.demonstrate(&world(), 7).unwrap();
    assert_eq!(demo.contacts.len(), 3);
}

#[test]
fn demonstrations_vary_with_the_seed_and_repeat_with_it() {
    let world = world();
    let teacher = TapTeacher::default();
    let a = teacher.demonstrate(&world, 1).unwrap();
    let b = teacher.demonstrate(&world, 1).unwrap();
    let c = teacher.demonstrate(&world, 2).unwrap();
    assert_eq!(a.demonstration, b.demonstration);
    assert_ne!(a.demonstration, c.demonstration);
    // No demonstration is shorter than the bound a scenario is checked by before any run;
    // without the jitter, the bound is the length itself.
    let shortest = teacher.shortest_samples(world.control_period());
    for seed in 0..8 {
        let n = teacher
            .demonstrate(&world, seed)
            .unwrap()
            .demonstration
            .len();
        assert!(n >= shortest, "seed {seed}: {n} samples, below {shortest}");
    }
    let steady = TapTeacher {
        timing_jitter: 0.0,
        ..TapTeacher::default()
    };
    let n = steady.demonstrate(&world, 0).unwrap().demonstration.len();
    assert_eq!(n, steady.shortest_samples(world.control_period()));
}

#[test]
fn the_action_is_the_next_samples_target() {
    let demo = TapTeacher::default().demonstrate(&world(), 3).unwrap();
    let every = TapTeacher::default().sample_every;
    let samples = &demo.demonstration.samples;
    for (i, s) in samples.iter().enumerate().take(samples.len() - 1) {
        assert_eq!(s.action, demo.recording[(i + 1) * every].target.to_vec());
    }
}

#[test]
fn a_sub_goal_reward_marks_the_sample_where_each_contact_has_ended() {
    let world = world();
    let teacher = TapTeacher {
        rewards: TapRewards {
            terminal: 1.0,
            contact_end: 0.5,
        },
        ..TapTeacher::default()
    };
    let demo = teacher.demonstrate(&world, 1).unwrap();
    let samples = &demo.demonstration.samples;
    let skin = |i: usize| samples[i].observation[6];
    let marked: Vec<usize> = (0..samples.len())
        .filter(|&i| samples[i].reward == 0.5)
        .collect();
    assert_eq!(marked.len(), demo.contacts.len(), "{marked:?}");
    for &i in &marked {
        // The skin is free again at the marked sample, and was pressed shortly before.
        assert!(skin(i) < 0.05, "sample {i}: skin {}", skin(i));
        assert!(
            (i.saturating_sub(3)..i).any(|k| skin(k) > 0.05),
            "sample {i}"
        );
    }
    assert_eq!(samples.last().unwrap().reward, 1.0);
    // The same seed without sub-goals moves identically: only the rewards differ.
    let plain = TapTeacher::default().demonstrate(&world, 1).unwrap();
    assert_eq!(plain.recording, demo.recording);
    let bad = TapTeacher {
        rewards: TapRewards {
            terminal: 1.0,
            contact_end: 1.0,
        },
        ..TapTeacher::default()
    };
    assert!(bad.demonstrate(&world, 1).is_err());
}
