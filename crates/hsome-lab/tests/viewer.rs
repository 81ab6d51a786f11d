//! `hsome view` through the binary: without the `viewer` feature it says how to get it;
//! with it, bad input and a missing display are clear errors (never a panic), and under a
//! virtual X server (Xvfb) the window opens and plays a trial (`HSOME_VIEWER_TEST=1`, ignored
//! otherwise: it needs `xvfb-run`, which CI does not install; docs/videos.md, "Viewer").
#![allow(clippy::unwrap_used)]

use std::process::Output;

mod common;
use common::repo;

/// hsome with no display to open a window on.
fn hsome(args: &[&str]) -> Output {
    common::command(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap()
}

/// Asserts a clean failure (exit code 1, a short error, no panic); returns stderr.
fn fails(args: &[&str]) -> String {
    let out = hsome(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "hsome {args:?}: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "one paragraph:\n{stderr}");
    stderr
}

#[cfg(not(feature = "viewer"))]
#[test]
fn without_the_feature_view_says_how_to_build_it() {
    let scenario = repo("scenarios/double-tap.toml");
    let stderr = fails(&["view", scenario.to_str().unwrap(), "--trial", "0"]);
    assert!(stderr.contains("`viewer` feature"), "{stderr}");
    assert!(stderr.contains("--features viewer"), "{stderr}");
    assert!(stderr.contains("cargo xtask hsome view"), "{stderr}");
}

#[cfg(feature = "viewer")]
#[test]
fn bad_input_and_no_display_are_clear_errors() {
    let scenario = repo("scenarios/double-tap.toml");
    let scenario = scenario.to_str().unwrap();
    let stderr = fails(&["view", scenario, "--trial", "20"]);
    assert!(
        stderr.contains("--trial 20") && stderr.contains("0 to 19"),
        "{stderr}"
    );
    let stderr = fails(&["view", "no-such-scenario"]);
    assert!(stderr.contains("no-such-scenario"), "{stderr}");
    let stderr = fails(&["view", scenario, "--speed", "0"]);
    assert!(stderr.contains("--speed 0"), "{stderr}");
    let dir = tempfile::tempdir().unwrap();
    let stderr = fails(&["view", dir.path().to_str().unwrap()]);
    assert!(stderr.contains("no scenario.toml"), "{stderr}");
    let stderr = fails(&["view", scenario, "--trial", "0"]);
    assert!(stderr.contains("there is no display"), "{stderr}");
    assert!(stderr.contains("xvfb-run"), "{stderr}");
}

/// Under Xvfb the window opens and plays trial 0 of the double tap for 10 s at 2x: frames are
/// drawn and the played time advances. Set HSOME_VIEWER_TEST=1 and install Debian's `xvfb`.
#[cfg(feature = "viewer")]
#[test]
#[ignore = "needs Xvfb: HSOME_VIEWER_TEST=1 cargo test -p hsome-lab --features viewer --test viewer -- --ignored"]
fn the_window_opens_and_plays_a_trial_under_xvfb() {
    assert_eq!(
        std::env::var("HSOME_VIEWER_TEST").as_deref(),
        Ok("1"),
        "set HSOME_VIEWER_TEST=1 to run the viewer under Xvfb"
    );
    let scenario = repo("scenarios/double-tap.toml");
    let out = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_hsome"))
        .args(["view", scenario.to_str().unwrap()])
        .args(["--trial", "0", "--speed", "2", "--quit-after", "10"])
        .output()
        .expect("xvfb-run (Debian's xvfb package) is needed");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    // "…: F frames in S s (R frames/s), up to T s of E s"
    let frames: usize = stdout
        .split(": ")
        .last()
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no frame count in {stdout}"));
    assert!(frames >= 5, "{stdout}");
    let reached: f64 = stdout
        .split("up to ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time reached in {stdout}"));
    assert!(reached > 1.0, "the playback did not advance: {stdout}");
}
