//! The committed MJCF files are exactly what the generators produce, and they load with
//! MuJoCo's own parser. `SIM_MUJOCO_BLESS=1 cargo test -p sim-mujoco --test models` rewrites
//! them after a generator change.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use sim_mujoco::tapping::{self, TappingParams, TappingWorld};

fn check_generated(path: &Path, generated: &str) {
    if std::env::var_os("SIM_MUJOCO_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e} (run with SIM_MUJOCO_BLESS=1)", path.display()));
    assert!(
        committed == generated,
        "{} is out of date with its generator; run SIM_MUJOCO_BLESS=1 cargo test -p sim-mujoco --test models",
        path.display()
    );
}

#[test]
fn tapping_file_is_up_to_date_and_loads() {
    let path = tapping::default_model_path();
    check_generated(&path, &TappingParams::default().mjcf().unwrap());
    let world = TappingWorld::load(&path).unwrap();
    assert_eq!(world.taxel_grid(), (6, 8));
    assert_eq!(world.substeps(), 10);
}

#[test]
fn salamander_file_is_up_to_date_and_loads() {
    use sim_mujoco::salamander::{self, SalamanderParams};
    let path = salamander::default_model_path();
    check_generated(&path, &SalamanderParams::default().mjcf().unwrap());
    sim_mujoco::load_mjcf(&path).unwrap();
}
