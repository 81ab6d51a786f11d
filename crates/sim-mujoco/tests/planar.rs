//! The LASA benchmark's planar point: its sensors read where it is placed, its servos reach
//! and hold a commanded velocity, and one physics step is the sampling period it was loaded
//! with.
#![allow(clippy::unwrap_used)]

use sim_mujoco::planar::{Observation, PlanarWorld, default_model_path};
use sim_mujoco::{SimError, World};

/// The Angle shape's sampling period, s.
const DT: f64 = 0.002_968_502_735_264_841;

fn world(observation: Observation) -> PlanarWorld {
    PlanarWorld::load(&default_model_path(), DT, observation).unwrap()
}

#[test]
fn a_placed_point_reads_its_place_at_rest() {
    let w = world(Observation::PositionAndVelocity);
    let mut t = w.trial();
    t.place([-43.8, -3.1]).unwrap();
    assert_eq!(t.observe(), vec![-43.8, -3.1, 0.0, 0.0]);
    assert_eq!(t.time(), 0.0);
    // Placed again after moving: at rest, the clock back at zero.
    t.command(&[20.0, 0.0]).unwrap();
    for _ in 0..10 {
        t.advance().unwrap();
    }
    assert!(t.position()[0] > -43.8);
    t.place([5.0, 6.0]).unwrap();
    assert_eq!(t.observe(), vec![5.0, 6.0, 0.0, 0.0]);
    assert_eq!(t.time(), 0.0);
}

#[test]
fn one_step_is_the_sampling_period_it_was_loaded_with() {
    let w = world(Observation::Position);
    assert_eq!(w.timestep(), DT);
    let mut t = w.trial();
    for _ in 0..100 {
        t.advance().unwrap();
    }
    assert!((t.time() - 100.0 * DT).abs() < 1e-12);
    assert_eq!(t.control_period(), DT);
    let other = PlanarWorld::load(&default_model_path(), 0.001, Observation::Position).unwrap();
    assert_eq!(other.timestep(), 0.001);
}

#[test]
fn the_servos_reach_and_hold_a_commanded_velocity() {
    let w = world(Observation::PositionAndVelocity);
    let mut t = w.trial();
    t.place([0.0, 0.0]).unwrap();
    let command = [30.0, -12.0];
    t.command(&command).unwrap();
    // kv / mass = 200 /s: a 5 ms time constant, under two samples.
    t.advance().unwrap();
    let first = t.velocity();
    assert!(
        first[0] > 0.2 * command[0] && first[0] < command[0],
        "{first:?}"
    );
    for _ in 0..20 {
        t.advance().unwrap();
    }
    let v = t.velocity();
    for (got, want) in v.iter().zip(command) {
        assert!((got - want).abs() < 1e-3 * want.abs(), "{v:?}");
    }
    // Held: the position then grows by the command every second.
    let before = t.position();
    let n = 200;
    for _ in 0..n {
        t.advance().unwrap();
    }
    let after = t.position();
    for k in 0..2 {
        let moved = after[k] - before[k];
        let want = command[k] * n as f64 * DT;
        assert!(
            (moved - want).abs() < 1e-3 * want.abs(),
            "{moved} vs {want}"
        );
    }
    // A zero command stops it where it is.
    t.command(&[0.0, 0.0]).unwrap();
    for _ in 0..50 {
        t.advance().unwrap();
    }
    let stopped = t.position();
    assert!(
        t.velocity().iter().all(|v| v.abs() < 1e-3),
        "{:?}",
        t.velocity()
    );
    let drift = (stopped[0] - after[0]).hypot(stopped[1] - after[1]);
    assert!(drift < 1.0, "{drift}");
}

#[test]
fn bad_commands_and_steps_are_refused() {
    let w = world(Observation::Position);
    let mut t = w.trial();
    assert!(matches!(
        t.command(&[1.0]),
        Err(SimError::WrongLength { expected: 2, .. })
    ));
    assert!(matches!(
        t.command(&[f64::NAN, 0.0]),
        Err(SimError::NotFinite { .. })
    ));
    assert!(t.place([f64::INFINITY, 0.0]).is_err());
    for bad in [0.0, 1.0, f64::NAN] {
        let e = PlanarWorld::load(&default_model_path(), bad, Observation::Position)
            .unwrap_err()
            .to_string();
        assert!(e.contains("timestep"), "{e}");
    }
    assert_eq!(w.trial().observe().len(), 2);
    assert_eq!(t.action_channels(), ["vx", "vy"]);
}
