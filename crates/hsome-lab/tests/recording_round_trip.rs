//! A simulated recording saved as CSV and read back trains the identical hierarchy.
#![allow(clippy::unwrap_used)]

use hsome_core::{Hierarchy, HierarchyConfig, TrainingSet};
use hsome_lab::demo_csv;
use sim_mujoco::channel_names;
use sim_mujoco::demonstrator::TapTeacher;
use sim_mujoco::tapping::{ACTION_CHANNELS, OBSERVATION, TappingWorld, default_model_path};

#[test]
fn a_saved_and_reloaded_recording_trains_the_identical_hierarchy() {
    let world = TappingWorld::load(&default_model_path()).unwrap();
    let teacher = TapTeacher::default();
    let demos = (0..2)
        .map(|seed| teacher.demonstrate(&world, seed).unwrap().demonstration)
        .collect();
    let names = |c: &[&str]| c.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>();
    let recorded =
        TrainingSet::new(channel_names(&OBSERVATION), names(&ACTION_CHANNELS), demos).unwrap();

    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("recording.csv");
    demo_csv::write(&path, &recorded).unwrap();
    let reloaded = demo_csv::read(&path).unwrap();
    assert_eq!(reloaded, recorded);

    let mut config = HierarchyConfig::default();
    config.bottom.steps = 20_000;
    let a = Hierarchy::train(&config, &recorded).unwrap();
    let b = Hierarchy::train(&config, &reloaded).unwrap();
    assert_eq!(a.to_json_string(), b.to_json_string());
}
