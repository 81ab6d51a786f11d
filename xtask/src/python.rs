//! HSOME from Python: the `hsome` package (crates/hsome-py) built by maturin and installed
//! into a virtual environment, and its pytest suite.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the package is built and tested with, pinned (Python's own `mujoco`, for the test
/// that both share a process; Gymnasium, for the environments; Optuna, for the example
/// that tunes with it).
pub const PACKAGES: &[&str] = &[
    "maturin==1.16.0",
    "numpy==2.4.6",
    "pytest==9.2.0",
    "mujoco==3.17.0",
    "gymnasium==1.4.0",
    "optuna==5.1.0",
];

/// The test suite's virtual environment, under target/.
pub const VENV: &str = "py-venv";

/// Builds the package with cargo's `profile` and installs it into `python`'s environment.
/// The dev profile shares every dependency with `cargo test`'s build.
pub fn install(
    python: &Path,
    root: &Path,
    profile: &str,
    configure: impl Fn(&mut Command),
) -> Result<()> {
    let mut pip = Command::new(python);
    pip.current_dir(root)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-build-isolation",
            "--no-deps",
        ])
        .args(["--force-reinstall", "./crates/hsome-py"])
        .env("MATURIN_PEP517_ARGS", format!("--profile {profile}"));
    // maturin's build backend runs the `maturin` beside `python`.
    if let Some(bin) = python.parent().filter(|p| !p.as_os_str().is_empty()) {
        let mut path = vec![bin.to_path_buf()];
        if let Some(existing) = std::env::var_os("PATH") {
            path.extend(std::env::split_paths(&existing));
        }
        if let Ok(joined) = std::env::join_paths(path) {
            pip.env("PATH", joined);
        }
    }
    configure(&mut pip);
    eprintln!("xtask: building the hsome Python package ({profile} profile)");
    let status = pip.status().context("could not start pip")?;
    if !status.success() {
        bail!("pip could not build and install crates/hsome-py");
    }
    Ok(())
}

/// Runs the package's pytest suite with `python`; `hsome` is the command-line binary the
/// suite compares against.
pub fn pytest(
    python: &Path,
    root: &Path,
    hsome: &Path,
    configure: impl Fn(&mut Command),
) -> Result<bool> {
    let mut test = Command::new(python);
    test.current_dir(root)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "crates/hsome-py/tests",
        ])
        .env("HSOME_BIN", hsome);
    configure(&mut test);
    Ok(test.status().context("could not start pytest")?.success())
}

/// The binary `cargo test` built beside its tests.
pub fn hsome_binary(root: &Path) -> PathBuf {
    root.join("target/debug/hsome")
}
