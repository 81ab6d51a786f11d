//! First contact with MuJoCo in CI: load a small MJCF file from `models/`, step it, and read a
//! touch sensor and a rangefinder by name. Proves that linking and loading work and that the
//! two sensor kinds behave as the worlds assume.
#![allow(clippy::unwrap_used)]

use mujoco_rs::prelude::{MjData, MjtObjBase};
use sim_mujoco::{SimError, load_mjcf, models_dir};

fn read(data: &MjData<&mujoco_rs::prelude::MjModel>, name: &str) -> f64 {
    data.sensor(name).unwrap().view(data).data[0]
}

#[test]
fn touch_rises_on_contact_and_range_falls_as_the_probe_approaches() {
    let model = load_mjcf(&models_dir().join("sensor-check.xml")).unwrap();
    let mut data = MjData::new(&model);
    let actuator = model
        .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, "probe_z")
        .unwrap();

    let mut ranges = Vec::new();
    // Lower the probe in 5 cm stages, settling 0.5 s at each.
    for stage in 0..7 {
        data.ctrl_mut()[actuator] = -0.05 * stage as f64;
        for _ in 0..250 {
            data.step();
        }
        ranges.push(read(&data, "pad_eye"));
        assert_eq!(
            read(&data, "pad_touch"),
            0.0,
            "no contact yet at stage {stage}"
        );
    }
    for w in ranges.windows(2) {
        assert!(
            w[1] < w[0] - 0.04,
            "range must fall as the probe nears: {ranges:?}"
        );
    }
    // Probe surface: body at 0.4, radius 0.015, sagging 0.1 kg * g / kp = 4.9 mm under its
    // own weight; the eye sits at 0.071.
    let expected = 0.4 - 0.015 - 0.1 * 9.81 / 200.0 - 0.071;
    assert!(
        (ranges[0] - expected).abs() < 1e-3,
        "{ranges:?} vs {expected}"
    );

    // Press the probe into the pad.
    data.ctrl_mut()[actuator] = -0.4;
    for _ in 0..250 {
        data.step();
    }
    let touch = read(&data, "pad_touch");
    // Static balance: the pad carries the servo's push kp * (q - target) (below its 20 N
    // limit here) plus the probe's 0.98 N weight.
    let q = data.joint("probe_z").unwrap().view(&data).qpos[0];
    let expected = 200.0 * (q + 0.4) + 0.1 * 9.81;
    assert!(touch > 1.0, "touch {touch}");
    assert!(
        (touch - expected).abs() < 0.02 * expected,
        "touch {touch} vs {expected}"
    );
}

#[test]
fn missing_and_malformed_files_are_errors_naming_the_file() {
    let missing = models_dir().join("no-such-model.xml");
    let err = load_mjcf(&missing).unwrap_err();
    assert!(matches!(err, SimError::Load { .. }));
    assert!(err.to_string().contains("no-such-model.xml"), "{err}");

    let dir = std::env::temp_dir().join(format!("sim-mujoco-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("broken.xml");
    std::fs::write(&bad, "<mujoco><worldbody><body><geom type='box'/></body>").unwrap();
    let err = load_mjcf(&bad).unwrap_err().to_string();
    assert!(err.contains("broken.xml"), "{err}");
    // MuJoCo's own parser message comes through.
    assert!(err.len() > "cannot load MJCF model ".len() + bad.display().to_string().len() + 4);
    std::fs::remove_dir_all(&dir).unwrap();
}
