//! Simulation speed of each world under its typical load (`hsome bench sim` can print these).

use std::time::Instant;

use crate::cpg::{Cpg, CpgParams, spine_offset};
use crate::error::SimError;
use crate::salamander::SalamanderWorld;
use crate::tapping::{TappingPose, TappingWorld};
use crate::world::World;

/// How fast one world simulates on this machine, single-threaded.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSpeed {
    /// Which world and load.
    pub world: &'static str,
    /// Physics timestep, s.
    pub timestep: f64,
    /// Physics steps taken.
    pub physics_steps: usize,
    /// Wall-clock time they took, s.
    pub wall_seconds: f64,
    /// Physics steps per wall-clock second.
    pub steps_per_second: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
}

fn report(world: &'static str, timestep: f64, steps: usize, start: Instant) -> SimSpeed {
    let wall = start.elapsed().as_secs_f64().max(1e-9);
    SimSpeed {
        world,
        timestep,
        physics_steps: steps,
        wall_seconds: wall,
        steps_per_second: steps as f64 / wall,
        realtime_factor: steps as f64 * timestep / wall,
    }
}

/// Times `sim_seconds` of tapping: the arm goes retract -> reach -> retract once a second, so
/// half the time the fingertip is on the skin.
pub fn measure_tapping(world: &TappingWorld, sim_seconds: f64) -> Result<SimSpeed, SimError> {
    let mut t = world.trial(TappingPose::Retract);
    let periods = (sim_seconds / t.control_period()).round() as usize;
    let (a, b) = (TappingPose::Retract.joints(), TappingPose::Reach.joints());
    let start = Instant::now();
    for k in 0..periods {
        // A triangle wave in joint space with a 1 s period.
        let s = ((k % 50) as f64 / 25.0 - 1.0).abs();
        let q: Vec<f64> = a.iter().zip(b).map(|(a, b)| b + (a - b) * s).collect();
        t.command(&q)?;
        t.advance()?;
    }
    Ok(report(
        "tapping pair (double-tap motion)",
        world.model().ffi().opt.timestep,
        periods * world.substeps(),
        start,
    ))
}

/// Times `sim_seconds` of the salamander swimming with the CPG and its eye feedback.
pub fn measure_salamander(world: &SalamanderWorld, sim_seconds: f64) -> Result<SimSpeed, SimError> {
    let mut t = world.trial()?;
    let mut cpg = Cpg::new(CpgParams::default())?;
    let periods = (sim_seconds / t.control_period()).round() as usize;
    let start = Instant::now();
    for _ in 0..periods {
        let (l, r) = t.eyes();
        t.command(&cpg.step(spine_offset(l, r)))?;
        t.advance()?;
    }
    Ok(report(
        "salamander aquarium (CPG with feedback)",
        world.model().ffi().opt.timestep,
        periods * world.substeps(),
        start,
    ))
}
