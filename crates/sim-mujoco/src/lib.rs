//! MuJoCo worlds that drive HSOME: the NAO-like tapping pair and the salamander aquarium
//! (paper Section IV), their sensors, and the salamander's CPG; and the planar point on which
//! the LASA handwriting benchmark is reproduced.
//!
//! Each world splits like MuJoCo itself: a `*World` holds the read-only `MjModel` and the
//! resolved names, shared by reference across trials; a `*Trial` holds one `MjData` and is
//! `Send`, so trials run on rayon workers. Both trials implement [`World`], the interface a
//! closed loop drives (observe, command, advance, push).

pub mod closed_loop;
pub mod contact;
pub mod cpg;
pub mod demonstrator;
mod error;
mod mjcf;
mod names;
pub mod noise;
mod physics;
pub mod planar;
#[cfg(feature = "render")]
pub mod render;
mod world;

pub mod salamander;
pub mod speed;
pub mod tapping;
#[cfg(feature = "viewer")]
pub mod view;

pub use error::SimError;
pub use physics::{load_mjcf, load_mjcf_str, load_mjcf_with_timestep};
pub use world::{Channel, ChannelKind, World, channel_names};

use std::path::PathBuf;

/// The version of the MuJoCo library this process runs on, as MuJoCo says it.
pub fn mujoco_version() -> &'static str {
    mujoco_rs::mujoco_version()
}

/// The repository's `models/` directory (where the committed MJCF files are).
pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("..")
        .join("models")
}
