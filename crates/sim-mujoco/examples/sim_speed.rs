//! Prints each world's simulation speed:
//! `cargo run --release -p sim-mujoco --example sim_speed`.

use sim_mujoco::salamander::{self, SalamanderWorld};
use sim_mujoco::speed::{measure_salamander, measure_tapping};
use sim_mujoco::tapping::{self, TappingWorld};

fn main() -> Result<(), sim_mujoco::SimError> {
    let tap = TappingWorld::load(&tapping::default_model_path())?;
    let sal = SalamanderWorld::load(&salamander::default_model_path())?;
    for s in [
        measure_tapping(&tap, 60.0)?,
        measure_salamander(&sal, 120.0)?,
    ] {
        println!(
            "{}: dt {} s, {} steps in {:.3} s: {:.0} steps/s, {:.1} x real time",
            s.world,
            s.timestep,
            s.physics_steps,
            s.wall_seconds,
            s.steps_per_second,
            s.realtime_factor
        );
    }
    Ok(())
}
