//! Renders a frame of each world to PNG (needs `--features render` and an EGL device; Mesa's
//! software one works headless): `cargo run -p sim-mujoco --features render --example
//! render_frames -- OUT_DIR`.

use std::path::PathBuf;

use sim_mujoco::World;
use sim_mujoco::render::FrameWriter;
use sim_mujoco::salamander::{SalamanderWorld, default_model_path as salamander_model};
use sim_mujoco::tapping::{TappingPose, TappingWorld, default_model_path as tapping_model};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&out)?;

    let tapping = TappingWorld::load(&tapping_model())?;
    let mut trial = tapping.trial(TappingPose::Retract);
    trial.command(&TappingPose::Reach.joints())?;
    for _ in 0..100 {
        trial.advance()?;
    }
    let mut frames = FrameWriter::new(tapping.model(), 640, 480, Some((trial.skin_body(), 0.9)))?;
    let path = out.join("tapping-contact.png");
    frames.save(trial.data(), &path)?;
    println!(
        "wrote {} (fingertip on the skin: {:.2} N)",
        path.display(),
        trial.skin_pressure()
    );

    let aquarium = SalamanderWorld::load(&salamander_model())?;
    let swimmer = aquarium.trial()?;
    let mut frames =
        FrameWriter::new(aquarium.model(), 640, 480, Some((swimmer.head_body(), 2.5)))?;
    let path = out.join("salamander-start.png");
    frames.save(swimmer.data(), &path)?;
    println!("wrote {}", path.display());
    Ok(())
}
