//! The tapping pair: contact, skin, actuator tracking, events, pushes and errors, on the
//! committed default model.
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use sim_mujoco::tapping::{
    ACTION_CHANNELS, ContactEvent, OBSERVATION, TappingPose, TappingTrial, TappingWorld,
    default_model_path,
};
use sim_mujoco::{ChannelKind, SimError, World};

fn world() -> &'static TappingWorld {
    static W: OnceLock<TappingWorld> = OnceLock::new();
    W.get_or_init(|| TappingWorld::load(&default_model_path()).unwrap())
}

/// Moves linearly in joint space from the current target to `to` over `secs`, then holds
/// for `hold` seconds, calling `each` after every control period.
fn go(
    t: &mut TappingTrial<'_>,
    to: [f64; 5],
    secs: f64,
    hold: f64,
    mut each: impl FnMut(&TappingTrial<'_>),
) {
    let from = t.target();
    let n = (secs / t.control_period()).round() as usize;
    for k in 1..=n {
        let s = k as f64 / n as f64;
        let q: Vec<f64> = from.iter().zip(to).map(|(a, b)| a + (b - a) * s).collect();
        t.command(&q).unwrap();
        t.advance().unwrap();
        each(t);
    }
    for _ in 0..(hold / t.control_period()).round() as usize {
        t.advance().unwrap();
        each(t);
    }
}

#[test]
fn trials_are_send() {
    fn assert_send<T: Send>() {}
    assert_send::<TappingTrial<'static>>();
}

#[test]
fn channels_and_observation_shape() {
    let t = world().trial(TappingPose::Start);
    assert_eq!(t.observation_channels(), &OBSERVATION);
    assert_eq!(t.action_channels(), &ACTION_CHANNELS);
    let kinds: Vec<ChannelKind> = OBSERVATION.iter().map(|c| c.kind).collect();
    assert_eq!(kinds[..5], [ChannelKind::Angle; 5]);
    assert_eq!(kinds[5..], [ChannelKind::Pressure; 2]);
    let o = t.observe();
    assert_eq!(o.len(), 7);
    for (a, b) in o[..5].iter().zip(TappingPose::Start.joints()) {
        assert!((a - b).abs() < 1e-12);
    }
    assert_eq!(&o[5..], &[0.0, 0.0]);
    assert!((t.control_period() - 0.02).abs() < 1e-12);
}

#[test]
fn reach_presses_fingertip_and_lights_only_nearby_taxels_and_retract_releases() {
    let mut t = world().trial(TappingPose::Retract);
    go(&mut t, TappingPose::Reach.joints(), 0.5, 0.5, |_| {});
    let o = t.observe();
    let (fingertip, skin) = (o[5], o[6]);
    eprintln!("reach hold: fingertip {fingertip:.3} N, skin {skin:.3} N");
    assert!(fingertip > 1.0, "fingertip {fingertip}");
    assert!(skin > 1.0, "skin {skin}");
    // One sphere-on-capsule contact: fingertip and skin feel the same force.
    assert!((fingertip - skin).abs() < 1e-6 * fingertip.max(1.0));
    assert!(fingertip < 15.0, "a tap, not a shove: {fingertip}");

    let (rings, cols) = world().taxel_grid();
    let p = t.taxel_pressures();
    let lit: Vec<(usize, usize)> = (0..rings * cols)
        .filter(|&i| p[i] > 0.0)
        .map(|i| (i / cols, i % cols))
        .collect();
    eprintln!("lit taxels (ring, column): {lit:?}");
    assert!(!lit.is_empty() && lit.len() <= 2, "{lit:?}");
    // The fingertip lands 5 cm down the arm on its front: ring 2 of 6, column 0.
    for &(r, c) in &lit {
        assert!((1..=3).contains(&r), "{lit:?}");
        assert!(c == 0 || c == 1 || c == cols - 1, "{lit:?}");
    }

    // The taxels' positions are where they feel: the one lit most is the nearest the
    // pressing fingertip, within a taxel's size of it.
    let at = world().taxel_positions();
    assert_eq!(at.len(), rings * cols);
    let tip = t.fingertip_position();
    let distance = |i: usize| {
        (0..3)
            .map(|k| (at[i][k] - tip[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let nearest = (0..at.len())
        .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
        .unwrap();
    let brightest = (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
    assert_eq!(nearest, brightest, "taxel positions {at:?}");
    assert!(distance(nearest) < 0.03, "{} m", distance(nearest));

    go(&mut t, TappingPose::Retract.joints(), 0.5, 0.2, |_| {});
    let o = t.observe();
    assert_eq!(o[5], 0.0);
    assert_eq!(o[6], 0.0);
    assert!(t.taxel_pressures().iter().all(|&v| v == 0.0));
}

#[test]
fn taps_at_demonstrated_speeds_neither_tunnel_nor_bounce() {
    // The paper's demonstrations take about 13 s for a double tap; 0.25 s for the whole
    // retract-to-reach stroke is several times faster than that.
    for secs in [1.0, 0.5, 0.25] {
        let mut t = world().trial(TappingPose::Retract);
        let mut peak: f64 = 0.0;
        let mut max_x: f64 = 0.0;
        go(&mut t, TappingPose::Reach.joints(), secs, 0.5, |t| {
            peak = peak.max(t.fingertip_pressure());
            max_x = max_x.max(t.fingertip_position()[0]);
        });
        let events = t.drain_contact_events();
        eprintln!("stroke {secs} s: peak {peak:.2} N, events {events:?}, max x {max_x:.4}");
        assert_eq!(events.len(), 1, "exactly one touch, no bounce: {events:?}");
        assert!(matches!(events[0], ContactEvent::Touch { .. }));
        assert!(
            t.fingertip_skin_force().is_some(),
            "still in contact while holding"
        );
        // The arm's front surface is at x = 0.261 - 0.028; the fingertip centre (radius 8 mm)
        // must stay more than ~5 mm short of it, or it went into the arm.
        assert!(
            max_x < 0.261 - 0.028 - 0.003,
            "tunnelled: fingertip x {max_x}"
        );
        assert!(peak < 40.0, "impact spike {peak} N");
        go(&mut t, TappingPose::Retract.joints(), secs, 0.1, |_| {});
        let events = t.drain_contact_events();
        assert!(
            matches!(events[..], [ContactEvent::Release { .. }]),
            "{events:?}"
        );
    }
}

#[test]
fn actuators_track_steps_and_demonstration_speed_motion() {
    // Steps of 0.05 rad from the start pose, one joint at a time. Measured: the fraction of
    // the step still missing after each 20 ms control period.
    let step = 0.05;
    for j in 0..5 {
        let mut t = world().trial(TappingPose::Start);
        let mut q = TappingPose::Start.joints();
        q[j] += step;
        t.command(&q).unwrap();
        let mut left = Vec::new();
        for _ in 0..3 {
            t.advance().unwrap();
            left.push((t.joint_angles()[j] - q[j]).abs() / step);
        }
        eprintln!(
            "{}: fraction of a 0.05 rad step left after 1,2,3 periods: {left:.3?}",
            ACTION_CHANNELS[j]
        );
        assert!(left[0] < 0.55, "{left:?}");
        assert!(left[1] < 0.15, "{left:?}");
        assert!(left[2] < 0.05, "{left:?}");
    }
    // A smooth cycle as fast as a demonstration's strokes (elbow 0.8 rad and shoulder
    // 0.4 rad peak to peak at 0.5 Hz, from the start pose up into free space): the servo
    // lag stays small.
    let mut t = world().trial(TappingPose::Start);
    let mut worst: f64 = 0.0;
    for k in 0..150 {
        let time = (k + 1) as f64 * 0.02;
        let c = 1.0 - (std::f64::consts::PI * time).cos();
        let mut q = TappingPose::Start.joints();
        q[3] += 0.4 * c;
        q[0] -= 0.2 * c;
        t.command(&q).unwrap();
        t.advance().unwrap();
        assert!(t.stray_contact().is_none() && t.skin_pressure() == 0.0);
        // Every period, from the first: the command of this period, reached by its end.
        let err = t
            .joint_angles()
            .iter()
            .zip(q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst = worst.max(err);
    }
    eprintln!("worst tracking error along a demonstration-speed cycle: {worst:.4} rad");
    assert!(worst < 0.03, "{worst}");
}

#[test]
fn forward_kinematics_matches_the_framepos_sensor() {
    let mut t = world().trial(TappingPose::Contact);
    t.advance().unwrap();
    let fk = t.fingertip_at(&t.joint_angles()).unwrap();
    // The framepos reading is one physics step older than qpos.
    let s = t.fingertip_position();
    for (a, b) in fk.iter().zip(s) {
        assert!((a - b).abs() < 1e-3, "{fk:?} vs {s:?}");
    }
    let contact = t.fingertip_at(&TappingPose::Contact.joints()).unwrap();
    assert!((contact[0] - 0.225).abs() < 2e-3, "{contact:?}");
}

#[test]
fn bad_commands_and_names_are_errors() {
    let mut t = world().trial(TappingPose::Start);
    let e = t.command(&[0.0; 4]).unwrap_err();
    assert!(
        matches!(
            e,
            SimError::WrongLength {
                expected: 5,
                got: 4,
                ..
            }
        ),
        "{e}"
    );
    let e = t.command(&[0.0, f64::NAN, 0.0, -1.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("LShoulderRoll"), "{e}");
    let e = t.push("no_such_body", [1.0, 0.0, 0.0], 0.1).unwrap_err();
    assert!(e.to_string().contains("no_such_body"), "{e}");
    // Out-of-range targets are clamped to NAO's limits, not refused.
    t.command(&[9.0, 9.0, 9.0, 9.0, 9.0]).unwrap();
    assert_eq!(t.target()[3], -0.0349066);
}

#[test]
fn a_model_missing_a_sensor_is_an_error_naming_it() {
    let xml = std::fs::read_to_string(default_model_path()).unwrap();
    let broken = xml.replace(
        r#"<touch name="fingertip_touch""#,
        r#"<touch name="renamed_touch""#,
    );
    assert_ne!(xml, broken);
    let dir = std::env::temp_dir().join(format!("sim-mujoco-tap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tapping-broken.xml");
    std::fs::write(&path, broken).unwrap();
    let e = TappingWorld::load(&path).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        matches!(e, SimError::MissingName { kind: "sensor", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("fingertip_touch"), "{e}");
}

#[test]
fn a_push_moves_the_arm_and_then_the_servos_recover() {
    let mut t = world().trial(TappingPose::Start);
    let before = t.fingertip_position();
    t.push("l_hand", [0.0, 0.0, -10.0], 0.2).unwrap();
    for _ in 0..10 {
        t.advance().unwrap();
    }
    let pushed = t.fingertip_position();
    let dz = pushed[2] - before[2];
    eprintln!("10 N down on the hand for 0.2 s: fingertip moved {dz:.4} m");
    assert!(dz < -0.01, "{dz}");
    for _ in 0..50 {
        t.advance().unwrap();
    }
    let after = t.fingertip_position();
    assert!(
        (after[2] - before[2]).abs() < 0.003,
        "{after:?} vs {before:?}"
    );
}

#[test]
fn divergence_is_an_error_not_a_panic() {
    let mut t = world().trial(TappingPose::Start);
    t.push("l_hand", [1e30, 0.0, 0.0], 1.0).unwrap();
    let e = t.advance().unwrap_err();
    assert!(matches!(e, SimError::Diverged { .. }), "{e}");
    eprintln!("{e}");
    // The trial stays failed.
    assert!(matches!(t.advance(), Err(SimError::Diverged { .. })));
}

#[test]
fn touching_anything_but_the_skin_is_a_stray_contact() {
    // From a start with the upper arm further out, the way to the skin runs the fingertip
    // into the receiver's torso (the project's first start pose did; docs/worlds.md).
    let mut t = world().trial(TappingPose::Start);
    t.set_joints(&[0.5, 0.3, -std::f64::consts::FRAC_PI_2, -1.3, 0.0])
        .unwrap();
    let mut stray = None;
    go(&mut t, TappingPose::Reach.joints(), 2.0, 0.5, |t| {
        stray = stray.take().or_else(|| t.stray_contact());
    });
    assert_eq!(
        stray,
        Some(("fingertip".to_owned(), "receiver_torso".to_owned()))
    );
    // Pressing the skin from the drawn-back pose is not.
    let mut t = world().trial(TappingPose::Retract);
    let mut pressed: f64 = 0.0;
    go(&mut t, TappingPose::Reach.joints(), 0.5, 0.5, |t| {
        assert_eq!(t.stray_contact(), None);
        pressed = pressed.max(t.skin_pressure());
    });
    assert!(pressed > 1.0, "{pressed}");
}

#[test]
fn the_model_opens_in_the_start_pose_with_the_arm_touching_nothing() {
    use mujoco_rs::prelude::MjData;
    let model = world().model();
    let mut d = MjData::new(model);
    let start = TappingPose::Start.joints();
    assert_eq!(d.qpos().len(), start.len());
    for (q, s) in d.qpos().iter().zip(start) {
        assert_eq!(
            *q,
            s,
            "qpos0 {:?} is not the start pose {start:?}",
            d.qpos()
        );
    }
    d.forward();
    assert_eq!(d.contact().len(), 0, "contacts at qpos0");
}

#[test]
fn joint_ranges_hold_every_pose_and_clamp_commands() {
    let ranges = world().joint_ranges();
    for [low, high] in ranges {
        assert!(low < high, "{low} {high}");
    }
    for pose in TappingPose::ALL {
        for (q, [low, high]) in pose.joints().iter().zip(ranges) {
            assert!(
                (low..=high).contains(q),
                "{}: {q} outside [{low}, {high}]",
                pose.name()
            );
        }
    }
    // A command beyond the ranges is held at their edge.
    let mut t = world().trial(TappingPose::Start);
    t.command(&[10.0; 5]).unwrap();
    assert_eq!(t.target(), ranges.map(|r| r[1]));
}
