//! The salamander aquarium and its CPG: straight swimming, steering, eyes, walls, and two
//! minutes of obstacle avoidance in the default pool.
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use sim_mujoco::cpg::{Cpg, CpgParams, spine_offset};
use sim_mujoco::salamander::{
    ACTION_CHANNELS, CONTROL_PERIOD, EYE_RANGE, EYE_RAYS, OBSERVATION, STEPS_PER_PERIOD,
    SalamanderParams, SalamanderTrial, SalamanderWorld, default_model_path, eye_ray_directions,
};
use sim_mujoco::{SimError, World};

fn world() -> &'static SalamanderWorld {
    static W: OnceLock<SalamanderWorld> = OnceLock::new();
    W.get_or_init(|| SalamanderWorld::load(&default_model_path()).unwrap())
}

/// Runs the CPG for `secs`; `offset` gives the spine offset from the trial (feedback) or a
/// constant. Returns (time, head position, heading) after every control step.
fn swim(
    t: &mut SalamanderTrial<'_>,
    secs: f64,
    mut offset: impl FnMut(&SalamanderTrial<'_>) -> f64,
) -> Vec<(f64, [f64; 3], f64)> {
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    let n = (secs / t.control_period()).round() as usize;
    let mut log = Vec::with_capacity(n);
    for _ in 0..n {
        let targets = cpg.step(offset(t));
        t.command(&targets).unwrap();
        t.advance().unwrap();
        log.push((t.time(), t.head_position(), t.heading()));
    }
    log
}

fn planar_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn trials_are_send_and_channels_match() {
    fn assert_send<T: Send>() {}
    assert_send::<SalamanderTrial<'static>>();
    let t = world().trial().unwrap();
    assert_eq!(t.observation_channels(), &OBSERVATION);
    assert_eq!(t.action_channels(), &ACTION_CHANNELS);
    // One control step is 1/40 of the CPG's 1.4 Hz period, as the paper's 40-step chunks need.
    assert!((t.control_period() - 1.0 / 56.0).abs() < 1e-12);
    let cpg = Cpg::new(CpgParams::default()).unwrap();
    assert!((cpg.steps_per_period() - STEPS_PER_PERIOD as f64).abs() < 1e-9);
    // Starts in the pool centre, submerged, facing +y, eyes clear.
    assert_eq!(t.observe(), vec![0.0, 1.0]);
    assert_eq!(t.eyes(), (0.7, 0.7));
    assert!((t.heading() - std::f64::consts::FRAC_PI_2).abs() < 1e-8);
}

#[test]
fn cpg_swims_straight_at_a_steady_speed_and_neutral_depth() {
    let mut t = world().trial().unwrap();
    let z0 = t.head_position()[2];
    let log = swim(&mut t, 25.0, |_| 0.0);
    // Speed over 5-s windows after a 5-s start-up.
    let at = |time: f64| log.iter().find(|(s, _, _)| *s >= time - 0.02).unwrap().1;
    let speeds: Vec<f64> = (1..5)
        .map(|k| planar_distance(at(5.0 * k as f64), at(5.0 * (k + 1) as f64)) / 5.0)
        .collect();
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    eprintln!("straight swimming: speeds over 5 s windows {speeds:.4?} m/s, mean {mean:.4}");
    assert!(mean > 0.1 && mean < 0.5, "{mean}");
    for s in &speeds {
        assert!((s - mean).abs() < 0.15 * mean, "unsteady: {speeds:?}");
    }
    // Forward is +y (the start heading).
    assert!(at(25.0)[1] - at(5.0)[1] > 0.9 * 20.0 * mean);
    let dz = log
        .iter()
        .map(|(_, p, _)| (p[2] - z0).abs())
        .fold(0.0, f64::max);
    eprintln!("largest depth excursion: {dz:.4} m");
    assert!(dz < 0.02, "{dz}");
}

#[test]
fn positive_spine_offset_turns_right_and_negative_turns_left() {
    let mut rates = Vec::new();
    for offset in [0.2, -0.2] {
        let mut t = world().trial().unwrap();
        let log = swim(&mut t, 15.0, |_| offset);
        // Heading change over whole periods after the start-up, so the body's own
        // undulation averages out (4 periods of 40 steps after a 2-s start-up).
        let (a, b) = (&log[112], &log[112 + 4 * STEPS_PER_PERIOD]);
        let rate = (b.2 - a.2) / (b.0 - a.0);
        eprintln!("spine offset {offset}: mean turn rate {rate:.3} rad/s");
        rates.push(rate);
    }
    assert!(rates[0] < -0.1, "{rates:?}");
    assert!(rates[1] > 0.1, "{rates:?}");
}

#[test]
fn eyes_read_clear_far_from_walls_and_less_approaching_one_and_contacts_are_detected() {
    // Start 1.4 m from the north wall, facing it, and swim without feedback.
    let params = SalamanderParams {
        start: [0.0, 4.6],
        ..SalamanderParams::default()
    };
    let w = SalamanderWorld::from_params(&params).unwrap();
    let mut t = w.trial().unwrap();
    let mut readings = Vec::new();
    let mut first_contact = None;
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    for _ in 0..(14.0 / CONTROL_PERIOD) as usize {
        t.command(&cpg.step(0.0)).unwrap();
        t.advance().unwrap();
        let (l, r) = t.eyes();
        let gap = 6.0 - t.head_position()[1];
        readings.push((gap, l, r));
        if let (None, Some(c)) = (&first_contact, t.wall_contacts().first()) {
            first_contact = Some((t.time(), c.clone()));
        }
    }
    // Clear while the wall is beyond 0.7 * cos(45°) + margin.
    for &(gap, l, r) in &readings {
        if gap > 0.8 {
            assert_eq!((l, r), (0.7, 0.7), "gap {gap}");
        }
    }
    let near: Vec<_> = readings.iter().filter(|(g, _, _)| *g < 0.3).collect();
    assert!(
        !near.is_empty(),
        "never got near the wall: {:?}",
        readings.last()
    );
    // The head swings with the body wave, so near the wall at least one eye sees it (the
    // other may look along it).
    for &&(gap, l, r) in &near {
        assert!(l.min(r) < 0.7, "gap {gap}: {l} {r}");
    }
    // Closer means smaller readings (compare 0.45 m and 0.2 m gaps).
    let reading_at = |g: f64| {
        readings
            .iter()
            .find(|(gap, _, _)| *gap < g)
            .map(|(_, l, r)| l.min(*r))
            .unwrap()
    };
    eprintln!(
        "eye minimum at 0.45 m gap {:.3}, at 0.2 m gap {:.3}",
        reading_at(0.45),
        reading_at(0.2)
    );
    assert!(reading_at(0.2) < reading_at(0.45));
    let (time, contact) = first_contact.unwrap();
    eprintln!("first wall contact at {time:.2} s: {contact:?}");
    assert_eq!(contact.wall, "wall_north");
}

#[test]
fn with_feedback_the_cpg_swims_two_minutes_without_getting_stuck() {
    let mut t = world().trial().unwrap();
    let mut touching = 0usize;
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    let steps = (120.0 / CONTROL_PERIOD) as usize;
    let mut log = Vec::with_capacity(steps);
    let z0 = t.head_position()[2];
    for _ in 0..steps {
        let (l, r) = t.eyes();
        t.command(&cpg.step(spine_offset(l, r))).unwrap();
        t.advance().unwrap();
        touching += usize::from(t.touching_wall());
        log.push(t.head_position());
    }
    // Stuck = less than 0.5 m of progress over any 10 s (a free swimmer covers ~1.8 m).
    let window = (10.0 / CONTROL_PERIOD) as usize;
    let worst = log
        .windows(window)
        .step_by(16)
        .map(|w| planar_distance(w[0], w[window - 1]))
        .fold(f64::INFINITY, f64::min);
    let path: f64 = log.windows(2).map(|w| planar_distance(w[0], w[1])).sum();
    let (xmin, xmax) = log
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let (ymin, ymax) = log
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    let dz = log.iter().map(|p| (p[2] - z0).abs()).fold(0.0, f64::max);
    eprintln!(
        "2 min with feedback: path {path:.1} m, worst 10-s progress {worst:.2} m, wall contact in {touching}/{steps} steps, x [{xmin:.2}, {xmax:.2}], y [{ymin:.2}, {ymax:.2}], depth excursion {dz:.3} m"
    );
    assert!(worst > 0.5, "stuck: {worst}");
    assert!(
        touching * 20 < steps,
        "touching a wall {touching} of {steps} steps"
    );
    // It must have reached a wall region and turned there (the pool is 12 m long).
    assert!(ymax - ymin > 5.0 || xmax - xmin > 5.0);
    assert!(dz < 0.03, "{dz}");
}

#[test]
fn missing_names_bad_commands_and_divergence_are_errors() {
    let xml = std::fs::read_to_string(default_model_path()).unwrap();
    let broken = xml.replace(
        r#"<rangefinder name="ds_left""#,
        r#"<rangefinder name="eye_l""#,
    );
    assert_ne!(xml, broken);
    let dir = std::env::temp_dir().join(format!("sim-mujoco-sal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("salamander-broken.xml");
    std::fs::write(&path, broken).unwrap();
    let e = SalamanderWorld::load(&path).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.to_string().contains("ds_left"), "{e}");

    let mut t = world().trial().unwrap();
    assert!(matches!(
        t.command(&[0.0; 6]),
        Err(SimError::WrongLength {
            expected: 10,
            got: 6,
            ..
        })
    ));
    t.push("seg6", [0.0, 0.0, 1e30], 1.0).unwrap();
    assert!(matches!(t.advance(), Err(SimError::Diverged { .. })));

    let e = SalamanderWorld::from_params(&SalamanderParams {
        pool_x: 1.0,
        ..SalamanderParams::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("pool_x"), "{e}");
}

#[test]
fn a_smaller_pool_is_a_parameter() {
    let w = SalamanderWorld::from_params(&SalamanderParams {
        pool_x: 3.0,
        pool_y: 4.0,
        ..SalamanderParams::default()
    })
    .unwrap();
    let mut t = w.trial().unwrap();
    // Facing +y from the centre, the north wall is 2 m away: reached within 20 s.
    let log = swim(&mut t, 20.0, |_| 0.0);
    assert!(log.iter().any(|(_, p, _)| p[1] > 1.5));
}

#[test]
fn the_control_period_travels_in_the_file_and_must_be_whole_physics_steps() {
    let w = SalamanderWorld::from_params(&SalamanderParams {
        timestep: 0.004,
        control_period: 0.032,
        ..SalamanderParams::default()
    })
    .unwrap();
    assert_eq!(w.substeps(), 8);
    assert!((w.trial().unwrap().control_period() - 0.032).abs() < 1e-12);
    let e = SalamanderWorld::from_params(&SalamanderParams {
        timestep: 0.004,
        control_period: 0.017,
        ..SalamanderParams::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("control_period"), "{e}");
    // A file without the numeric cannot say how long a command is held.
    let xml = std::fs::read_to_string(default_model_path()).unwrap();
    let stripped = xml.replace(r#"name="control_period""#, r#"name="something_else""#);
    assert_ne!(xml, stripped);
    let dir = std::env::temp_dir().join(format!("sim-mujoco-cp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("no-period.xml");
    std::fs::write(&path, &stripped).unwrap();
    let e = SalamanderWorld::load(&path).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.to_string().contains("control_period"), "{e}");
}

#[test]
fn place_moves_the_robot_and_refuses_spots_outside_the_pool() {
    let w = world();
    assert_eq!(w.pool(), [(-4.0, 4.0), (-6.0, 6.0)]);
    let mut t = w.trial().unwrap();
    t.place(1.5, -2.0, 0.3).unwrap();
    let p = t.head_position();
    assert!(
        (p[0] - 1.5).abs() < 1e-9 && (p[1] + 2.0).abs() < 1e-9,
        "{p:?}"
    );
    assert!((t.heading() - 0.3).abs() < 1e-12);
    assert!(t.swimming());
    // The straight body must lie inside: 3.5 m east facing the east wall fits (the snout is
    // 0.48 m from it), facing west the tail would stick out.
    t.place(3.5, 0.0, 0.0).unwrap();
    assert!(t.place(3.5, 0.0, std::f64::consts::PI).is_err());
    assert!(t.place(3.95, 0.0, 0.0).is_err());
    assert!(t.place(0.0, f64::NAN, 0.0).is_err());
}

/// What Webots's generic 6-ray sensor reads facing a flat wall `gap` m ahead of the eye: each
/// ray's distance to the wall (or the range), weighed by exp(-(theta / aperture)^2) and
/// normalised, where theta is the ray's angle off the eye's axis.
fn webots_reading(gap: f64, yaw: f64) -> f64 {
    let (c, s) = (yaw.cos(), yaw.sin());
    let rays = eye_ray_directions();
    let weight = |d: &[f64; 3]| (-(d[0].clamp(-1.0, 1.0).acos() / 0.8).powi(2)).exp();
    let total: f64 = rays.iter().map(weight).sum();
    rays.iter()
        .map(|d| {
            // Forward component in the head frame, the eye yawed by `yaw`.
            let forward = c * d[0] - s * d[1];
            weight(d) / total * (gap / forward).min(EYE_RANGE)
        })
        .sum()
}

#[test]
fn six_ray_eyes_read_as_webots_averages_its_cone() {
    let one = SalamanderWorld::load(&default_model_path()).unwrap();
    assert_eq!(one.eye_rays(), 1);
    let six = SalamanderWorld::load(&default_model_path())
        .unwrap()
        .with_eye_rays(EYE_RAYS)
        .unwrap();
    assert!(
        SalamanderWorld::load(&default_model_path())
            .unwrap()
            .with_eye_rays(3)
            .is_err()
    );
    // Open water: clear, the floor beyond the lower rays' reach as in Webots.
    assert_eq!(six.trial().unwrap().eyes(), (EYE_RANGE, EYE_RANGE));
    let quarter = std::f64::consts::FRAC_PI_4;
    for gap in [0.3, 0.45, 0.55, 0.65] {
        let reading = |w: &SalamanderWorld| {
            let mut t = w.trial().unwrap();
            // Facing the north wall (inner face at y = 6), body straight.
            t.place(0.0, 6.0 - gap, std::f64::consts::FRAC_PI_2)
                .unwrap();
            t.eyes()
        };
        let (l1, r1) = reading(&one);
        let (l6, r6) = reading(&six);
        let axis = (gap / quarter.cos()).min(EYE_RANGE);
        let cone = webots_reading(gap, quarter);
        eprintln!(
            "gap {gap}: one ray {l1:.4} {r1:.4} (axis {axis:.4}); six {l6:.4} {r6:.4} (Webots {cone:.4})"
        );
        for v in [l1, r1] {
            assert!((v - axis).abs() < 1e-6, "gap {gap}: {v} vs {axis}");
        }
        for v in [l6, r6] {
            assert!((v - cone).abs() < 1e-6, "gap {gap}: {v} vs {cone}");
        }
    }
    // At 0.55 m the axis misses the wall but the cone's inner rays see it.
    let mut t = six.trial().unwrap();
    t.place(0.0, 5.45, std::f64::consts::FRAC_PI_2).unwrap();
    assert!(t.eyes().0 < EYE_RANGE - 0.01, "{:?}", t.eyes());
}

#[test]
fn the_eyes_mean_is_an_optional_third_observation() {
    use sim_mujoco::salamander::{OBSERVATION_WITH_MEAN, Observation};
    let paper = SalamanderWorld::load(&default_model_path()).unwrap();
    let with_mean = SalamanderWorld::load(&default_model_path())
        .unwrap()
        .with_eye_rays(EYE_RAYS)
        .unwrap()
        .with_observation(Observation::DifferenceAndMean);
    assert_eq!(paper.observation_channels(), &OBSERVATION);
    assert_eq!(with_mean.observation_channels(), &OBSERVATION_WITH_MEAN);
    // Facing a corner squarely (the north-east one, 0.4 m from each wall): both eyes see a
    // wall, their difference is small and their mean is well below the clear 0.7.
    let mut t = with_mean.trial().unwrap();
    t.place(3.6, 5.6, std::f64::consts::FRAC_PI_4).unwrap();
    let (l, r) = t.eyes();
    let o = t.observe();
    assert_eq!(o.len(), 3);
    assert_eq!(t.observation_channels().len(), 3);
    assert!(
        (o[0] - (r - l)).abs() < 1e-12 && (o[2] - 0.5 * (l + r)).abs() < 1e-12,
        "{o:?}"
    );
    assert!(o[0].abs() < 0.1 && o[2] < 0.6, "{o:?}");
    // In open water the mean reads clear.
    let t = with_mean.trial().unwrap();
    assert_eq!(t.observe(), vec![0.0, 1.0, EYE_RANGE]);
    assert_eq!(paper.trial().unwrap().observe(), vec![0.0, 1.0]);
}

#[test]
fn the_eyes_averaged_over_a_period_follow_the_body_not_the_swinging_head() {
    use sim_mujoco::salamander::MAX_EYE_WINDOW;
    for bad in [0, MAX_EYE_WINDOW + 1] {
        let e = SalamanderWorld::load(&default_model_path())
            .unwrap()
            .with_eye_window(bad)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("eye_window") && e.contains(&bad.to_string()),
            "{e}"
        );
    }
    let w = SalamanderWorld::load(&default_model_path())
        .unwrap()
        .with_eye_rays(EYE_RAYS)
        .unwrap()
        .with_eye_window(STEPS_PER_PERIOD)
        .unwrap();
    assert_eq!(w.eye_window(), STEPS_PER_PERIOD);
    // Swimming straight north 0.35 m from the east wall: the right eye sees it, and with
    // every sway of the head it sees it nearer or farther.
    let mut t = w.trial().unwrap();
    t.place(3.65, -2.0, std::f64::consts::FRAC_PI_2).unwrap();
    let mut present = vec![t.proximity_diff()];
    let mut observed = vec![t.observe()[0]];
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    for _ in 0..3 * STEPS_PER_PERIOD {
        t.command(&cpg.step(0.0)).unwrap();
        t.advance().unwrap();
        present.push(t.proximity_diff());
        observed.push(t.observe()[0]);
    }
    // The observation is the mean of the present readings over the window (fewer at first).
    for (k, o) in observed.iter().enumerate() {
        let seen = &present[(k + 1).saturating_sub(STEPS_PER_PERIOD)..=k];
        let mean = seen.iter().sum::<f64>() / seen.len() as f64;
        assert!((o - mean).abs() < 1e-12, "step {k}: {o} against {mean}");
    }
    // Over the last period the present difference swings with the head; the average barely.
    let spread = |v: &[f64]| {
        let last = &v[v.len() - STEPS_PER_PERIOD..];
        last.iter().cloned().fold(f64::MIN, f64::max)
            - last.iter().cloned().fold(f64::MAX, f64::min)
    };
    let (swing, averaged) = (spread(&present), spread(&observed));
    assert!(
        swing > 0.05,
        "the wall should be seen nearer and farther: {swing}"
    );
    assert!(averaged < 0.1 * swing, "{averaged} against {swing}");
    assert!(
        *observed.last().unwrap() < -0.02,
        "a wall on the right reads negative"
    );
}

#[test]
fn the_nearest_reading_over_a_period_shows_a_parallel_wall_the_present_one_misses() {
    use sim_mujoco::salamander::EyeSummary;
    let load = |summary| {
        SalamanderWorld::load(&default_model_path())
            .unwrap()
            .with_eye_rays(EYE_RAYS)
            .unwrap()
            .with_eye_window(STEPS_PER_PERIOD)
            .unwrap()
            .with_eye_summary(summary)
    };
    let nearest = load(EyeSummary::Nearest);
    assert_eq!(nearest.eye_summary(), EyeSummary::Nearest);
    // Swimming north 0.55 m from the east wall, where the eyes, turned 45° outwards with a
    // 0.7 m range, see it only when the head sways towards it.
    let mut t = nearest.trial().unwrap();
    t.place(3.45, -2.0, std::f64::consts::FRAC_PI_2).unwrap();
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    let mut seen = Vec::new();
    for _ in 0..3 * STEPS_PER_PERIOD {
        t.command(&cpg.step(0.0)).unwrap();
        t.advance().unwrap();
        seen.push(t.eyes());
    }
    let last = &seen[seen.len() - STEPS_PER_PERIOD..];
    let nearest_right = last.iter().map(|e| e.1).fold(EYE_RANGE, f64::min);
    let nearest_left = last.iter().map(|e| e.0).fold(EYE_RANGE, f64::min);
    // The observation is each eye's nearest reading over the window.
    let o = t.observe();
    assert!(
        (o[0] - (nearest_right - nearest_left)).abs() < 1e-12,
        "{o:?}"
    );
    // Within the period the right eye sees the wall at some phase but not at every one, and
    // the left never: the nearest reading says "wall on the right" every period.
    assert!(
        last.iter().any(|e| e.1 >= EYE_RANGE - 1e-9),
        "the present reading should miss the wall at some phase: {last:?}"
    );
    assert!(
        nearest_right < 0.65 && nearest_left == EYE_RANGE,
        "{last:?}"
    );
    // In open water both summaries read clear.
    for summary in [EyeSummary::Mean, EyeSummary::Nearest] {
        let w = load(summary);
        let mut t = w.trial().unwrap();
        t.place(0.0, 0.0, 0.0).unwrap();
        for _ in 0..STEPS_PER_PERIOD {
            t.command(&cpg.step(0.0)).unwrap();
            t.advance().unwrap();
        }
        assert_eq!(t.observe()[0], 0.0, "{summary:?}");
    }
}
