//! Which integrator, timestep and Jacobian keep the salamander's swim and cost least?
//! `cargo run --release -p sim-mujoco --example physics_study`
//!
//! Each variant is the generated aquarium with one option changed. The CPG with its eye
//! feedback swims 180 s from the swim scenario's three starts, and open loop it swims straight
//! and turns. Every variant is compared with a converged reference (RK4 at a quarter of the
//! step): mean speed, how far its head path strays from the reference's at the same time (as a
//! share of the reference's path length), wall contact, and the CPU time it took.
//! `docs/salamander-world.md` ("Integrator and timestep") records the choice, and
//! `docs/notebook/2026-12-16-integrator-and-timestep.md` the study.

/// This thread's time on a CPU, s (Linux's schedstat), so that another process sharing the
/// machine does not count; falls back to wall-clock time elsewhere.
fn cpu_seconds(wall: &std::time::Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

use sim_mujoco::World;
use sim_mujoco::cpg::{Cpg, CpgParams, spine_offset};
use sim_mujoco::salamander::{
    CONTROL_PERIOD, INTEGRATOR, STEPS_PER_PERIOD, SalamanderParams, SalamanderWorld,
};

struct Variant {
    name: &'static str,
    integrator: &'static str,
    substeps: usize,
    extra: &'static str,
}

/// The first variant is the reference: RK4 at a quarter of the step converges (its speeds
/// differ from RK4 at 4 steps by under 1 %), so each variant's error is measured against it.
const VARIANTS: [Variant; 10] = [
    Variant {
        name: "RK4, 16 steps (reference)",
        integrator: "RK4",
        substeps: 16,
        extra: "",
    },
    Variant {
        name: "implicitfast, 4 steps (before)",
        integrator: "implicitfast",
        substeps: 4,
        extra: "",
    },
    Variant {
        name: "implicitfast, 4 steps, sparse Jacobian",
        integrator: "implicitfast",
        substeps: 4,
        extra: r#" jacobian="sparse""#,
    },
    Variant {
        name: "implicitfast, 8 steps",
        integrator: "implicitfast",
        substeps: 8,
        extra: "",
    },
    Variant {
        name: "implicit, 4 steps",
        integrator: "implicit",
        substeps: 4,
        extra: "",
    },
    Variant {
        name: "Euler, 4 steps",
        integrator: "Euler",
        substeps: 4,
        extra: "",
    },
    Variant {
        name: "Euler, 16 steps",
        integrator: "Euler",
        substeps: 16,
        extra: "",
    },
    Variant {
        name: "RK4, 4 steps",
        integrator: "RK4",
        substeps: 4,
        extra: "",
    },
    Variant {
        name: "RK4, 2 steps",
        integrator: "RK4",
        substeps: 2,
        extra: "",
    },
    Variant {
        name: "RK4, 1 step",
        integrator: "RK4",
        substeps: 1,
        extra: "",
    },
];

const STARTS: [[f64; 3]; 3] = [
    [0.0, 0.0, std::f64::consts::FRAC_PI_2],
    [-2.0, -3.0, 0.5],
    [2.0, 3.0, -2.5],
];
const SECONDS: f64 = 180.0;

struct Swim {
    path: Vec<[f64; 2]>,
    touching_steps: usize,
    wall_seconds: f64,
    physics_steps: usize,
}

fn swim(world: &SalamanderWorld, start: [f64; 3]) -> Result<Swim, sim_mujoco::SimError> {
    let mut t = world.trial()?;
    t.place(start[0], start[1], start[2])?;
    let mut cpg = Cpg::new(CpgParams::default())?;
    let periods = (SECONDS / t.control_period()).round() as usize;
    let mut path = Vec::with_capacity(periods);
    let mut touching_steps = 0;
    let wall = std::time::Instant::now();
    let clock = cpu_seconds(&wall);
    for _ in 0..periods {
        let (l, r) = t.eyes();
        t.command(&cpg.step(spine_offset(l, r)))?;
        t.advance()?;
        let p = t.head_position();
        path.push([p[0], p[1]]);
        touching_steps += usize::from(t.touching_wall());
    }
    Ok(Swim {
        path,
        touching_steps,
        wall_seconds: cpu_seconds(&wall) - clock,
        physics_steps: periods * world.substeps(),
    })
}

/// Open loop, no eyes: the straight speed (offset 0) and the turn rate (offset +0.2), each
/// over 20 s after a 5 s start-up, from the pool centre facing +y.
fn open_loop(world: &SalamanderWorld) -> Result<(f64, f64), sim_mujoco::SimError> {
    let mut out = [0.0; 2];
    for (k, offset) in [0.0, 0.2].into_iter().enumerate() {
        let mut t = world.trial()?;
        let mut cpg = Cpg::new(CpgParams::default())?;
        let per_second = (1.0 / t.control_period()).round() as usize;
        let at = |t: &sim_mujoco::salamander::SalamanderTrial<'_>| {
            let p = t.head_position();
            (p[0], p[1], t.heading())
        };
        let mut marks = Vec::new();
        for step in 0..25 * per_second {
            if step == 5 * per_second {
                marks.push(at(&t));
            }
            t.command(&cpg.step(offset))?;
            t.advance()?;
        }
        marks.push(at(&t));
        let (a, b) = (marks[0], marks[1]);
        out[k] = if k == 0 {
            (b.0 - a.0).hypot(b.1 - a.1) / 20.0
        } else {
            (b.2 - a.2) / 20.0
        };
    }
    Ok((out[0], out[1]))
}

/// Path length of the head sampled once per CPG period, so the head's sway within a period
/// does not count.
fn length(path: &[[f64; 2]]) -> f64 {
    let per_period: Vec<[f64; 2]> = path.iter().copied().step_by(STEPS_PER_PERIOD).collect();
    per_period
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

fn main() -> Result<(), sim_mujoco::SimError> {
    let mut reference: Vec<Swim> = Vec::new();
    println!(
        "| variant | physics steps per CPU second | simulated seconds per CPU second | straight speed (m/s) | turn rate at \
         +0.2 (rad/s) | swim speed / reference's (3 starts) | largest path gap / path length | \
         control steps touching a wall |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for v in &VARIANTS {
        let params = SalamanderParams {
            timestep: CONTROL_PERIOD / v.substeps as f64,
            ..SalamanderParams::default()
        };
        let xml = params.mjcf()?.replacen(
            &format!(r#"integrator="{INTEGRATOR}""#),
            &format!(r#"integrator="{}"{}"#, v.integrator, v.extra),
            1,
        );
        let world = SalamanderWorld::from_mjcf_str(&xml, v.name)?;
        let swims: Vec<Swim> = STARTS
            .iter()
            .map(|&s| swim(&world, s))
            .collect::<Result<_, _>>()?;
        let (straight, turn) = open_loop(&world)?;
        let (steps, wall): (usize, f64) = swims.iter().fold((0, 0.0), |(n, w), s| {
            (n + s.physics_steps, w + s.wall_seconds)
        });
        let mut speeds = Vec::new();
        let mut gaps = Vec::new();
        for (i, s) in swims.iter().enumerate() {
            let base = reference.get(i).unwrap_or(s);
            speeds.push(length(&s.path) / length(&base.path));
            let gap = s
                .path
                .iter()
                .zip(&base.path)
                .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                .fold(0.0, f64::max);
            gaps.push(gap / length(&base.path));
        }
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        println!(
            "| {} | {:.0} | {:.1} | {:.4} | {:.4} | {} | {} | {} |",
            v.name,
            steps as f64 / wall,
            SECONDS * swims.len() as f64 / wall,
            straight,
            turn,
            fmt(&speeds),
            fmt(&gaps),
            swims
                .iter()
                .map(|s| s.touching_steps.to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        );
        if reference.is_empty() {
            reference = swims;
        }
    }
    Ok(())
}
