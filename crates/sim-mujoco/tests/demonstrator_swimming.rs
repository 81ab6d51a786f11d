//! The swimming demonstrator: its chunks are whole CPG periods, all starting at the same
//! phase, spanning the observations from a wall on the right to a wall on the left; the
//! recording is reproducible from its seed; a chunk that is not a whole period is refused,
//! and so is a typical chunk without the spread over the difference.
#![allow(clippy::unwrap_used)]

use std::f64::consts::TAU;
use std::sync::OnceLock;

use sim_mujoco::cpg::CpgParams;
use sim_mujoco::demonstrator::{Spread, SwimRecording, SwimTeacher, Typical};
use sim_mujoco::salamander::{SalamanderParams, SalamanderWorld, default_model_path};

fn world() -> &'static SalamanderWorld {
    static W: OnceLock<SalamanderWorld> = OnceLock::new();
    W.get_or_init(|| SalamanderWorld::load(&default_model_path()).unwrap())
}

fn recording() -> &'static SwimRecording {
    static R: OnceLock<SwimRecording> = OnceLock::new();
    R.get_or_init(|| SwimTeacher::default().demonstrate(world(), 1).unwrap())
}

#[test]
fn chunks_span_a_wall_on_the_right_to_a_wall_on_the_left() {
    let rec = recording();
    let teacher = SwimTeacher::default();
    let initial: Vec<f64> = rec.chunks.iter().map(|c| c.initial_observation).collect();
    let contacts = rec.log.iter().filter(|s| s.wall_contact).count();
    let near = rec.candidates.iter().filter(|o| o.abs() > 0.05).count();
    eprintln!(
        "starts {:.2?}\n{} candidate chunks ({near} with a wall in view), range [{:.3}, {:.3}]; chosen {:.3?}; wall contact in {contacts}/{} steps",
        rec.starts,
        rec.candidates.len(),
        rec.candidates[0],
        rec.candidates[rec.candidates.len() - 1],
        initial,
        rec.log.len()
    );
    assert_eq!(rec.chunks.len(), teacher.count);
    // Right - left: negative when only the right eye sees a wall, positive for the left.
    // Chunks start at phase 0, where the head is turned 0.48 rad to the right, so the right
    // eye sees walls sooner and the range is lopsided (measured [-0.36, +0.15]; see
    // `SwimTeacher::phase_offset`). Both sides must still be well represented.
    assert!(initial[0] < -0.3, "{initial:?}");
    assert!(initial[teacher.count - 1] > 0.1, "{initial:?}");
    assert!(
        initial.iter().filter(|&&o| o > 0.05).count() >= 2,
        "{initial:?}"
    );
    assert!(initial.windows(2).all(|w| w[0] <= w[1]), "{initial:?}");
    // Spread uniformly: no gap between chosen values much larger than an even step.
    let even = (initial[teacher.count - 1] - initial[0]) / (teacher.count - 1) as f64;
    let widest = initial.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    assert!(
        widest < 2.5 * even,
        "gap {widest} vs even step {even}: {initial:?}"
    );
    // One chunk is clear water all through: what to do when nothing is in view.
    assert!(
        rec.chunks.iter().any(|c| c
            .demonstration
            .samples
            .iter()
            .all(|s| s.observation[0] == 0.0)),
        "no clear-water chunk"
    );
    for c in &rec.chunks {
        let d = &c.demonstration;
        assert_eq!(d.len(), teacher.chunk);
        let samples = &d.samples;
        assert_eq!(samples[0].observation[0], c.initial_observation);
        for (i, s) in samples.iter().enumerate() {
            assert_eq!(s.observation.len(), 2);
            assert_eq!(s.observation[1], 1.0, "always swimming");
            assert_eq!(s.action.len(), 10);
            assert!(
                s.action[6..]
                    .iter()
                    .all(|&l| l == -std::f64::consts::FRAC_PI_2)
            );
            let reward = if i + 1 == teacher.chunk { 1.0 } else { 0.0 };
            assert_eq!(s.reward, reward);
        }
    }
}

#[test]
fn every_chunk_is_one_whole_period_from_the_same_phase() {
    let rec = recording();
    let teacher = SwimTeacher::default();
    let step = TAU / teacher.chunk as f64;
    for c in &rec.chunks {
        let part = &rec.log[c.first..c.first + teacher.chunk];
        assert!(part.iter().all(|s| s.swim == part[0].swim), "one swim");
        // Every chunk starts at the same phase, `phase_offset + 1` steps past a period
        // boundary (the CPG steps before it computes, as in Webots), and ends one step short
        // of that phase again.
        let from_start = |p: f64| {
            let d = (-p - (teacher.phase_offset + 1) as f64 * step).rem_euclid(TAU);
            d.min(TAU - d)
        };
        assert!(from_start(part[0].phase) < 1e-6, "{}", part[0].phase);
        assert!((from_start(part[teacher.chunk - 1].phase) - step).abs() < 1e-6);
        // The wave's last targets lead into its first as smoothly as any step inside it. The
        // wave is the targets less the eyes' steering offset (right - left), which a wall
        // coming into view changes within a chunk.
        let spine = |s: &sim_mujoco::demonstrator::SwimStep| {
            s.command[..6]
                .iter()
                .map(|c| c - s.observation[0])
                .collect::<Vec<f64>>()
        };
        let jump = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        let inside = part
            .windows(2)
            .map(|w| jump(&spine(&w[0]), &spine(&w[1])))
            .fold(0.0, f64::max);
        let wrap = jump(&spine(&part[teacher.chunk - 1]), &spine(&part[0]));
        assert!(
            wrap <= 1.2 * inside + 0.02,
            "chunk at {}: end-to-start jump {wrap} vs {inside} inside",
            c.first
        );
        // And a chunk one step shorter would not close: the wave's own step is that large.
        assert!(jump(&spine(&part[teacher.chunk - 2]), &spine(&part[0])) > wrap);
    }
}

#[test]
fn the_recording_is_reproducible_from_its_seed() {
    let teacher = SwimTeacher {
        swims: 2,
        duration: 12.0,
        count: 4,
        ..SwimTeacher::default()
    };
    let a = teacher.demonstrate(world(), 7).unwrap();
    let b = teacher.demonstrate(world(), 7).unwrap();
    assert_eq!(a, b);
    let c = teacher.demonstrate(world(), 8).unwrap();
    assert_ne!(a.starts, c.starts);
}

#[test]
fn a_chunk_that_is_not_a_whole_period_is_refused() {
    let short = SwimTeacher {
        chunk: 39,
        ..SwimTeacher::default()
    };
    let e = short.demonstrate(world(), 0).unwrap_err();
    assert!(e.to_string().contains("whole number of CPG periods"), "{e}");
    // Two whole periods are whole.
    SwimTeacher {
        chunk: 80,
        swims: 1,
        duration: 8.0,
        count: 1,
        ..SwimTeacher::default()
    }
    .check(world())
    .unwrap();
    // Webots's own 32 ms step and 1.4 Hz: 22.3 steps per period, so 40 is refused.
    let webots = SalamanderWorld::from_params(&SalamanderParams {
        timestep: 0.004,
        control_period: 0.032,
        ..SalamanderParams::default()
    })
    .unwrap();
    let teacher = SwimTeacher {
        cpg: CpgParams {
            control_step: 0.032,
            ..CpgParams::default()
        },
        ..SwimTeacher::default()
    };
    let e = teacher.check(&webots).unwrap_err();
    assert!(e.to_string().contains("22.3"), "{e}");
    // A CPG stepping at another rate than the world is refused too.
    let e = SwimTeacher::default().check(&webots).unwrap_err();
    assert!(e.to_string().contains("control period"), "{e}");
}

#[test]
fn the_typical_chunk_needs_the_spread_over_the_difference() {
    let teacher = SwimTeacher {
        spread: Spread::Observation,
        typical: Typical::CommandedTurn,
        ..SwimTeacher::default()
    };
    let e = teacher.check(world()).unwrap_err();
    assert!(e.to_string().contains("spread = \"difference\""), "{e}");
    SwimTeacher {
        typical: Typical::HeadingChange,
        ..SwimTeacher::default()
    }
    .check(world())
    .unwrap();
}
