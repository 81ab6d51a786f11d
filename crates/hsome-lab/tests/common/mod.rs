//! What the `hsome` binary's integration tests share. Each test file is its own crate and uses
//! a subset, hence the allowance.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A path inside the repository.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// The `hsome` binary with `args`, not yet started.
pub fn command(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_hsome"));
    command.args(args);
    command
}

/// Runs the `hsome` binary with `args` to its end.
pub fn hsome(args: &[&str]) -> Output {
    command(args).output().expect("the hsome binary starts")
}

/// What a finished command wrote to stderr.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `hsome experiment` on `scenario` with two trials into `out`, quiet, plus `extra`
/// arguments: a few seconds of work, not yet started.
pub fn double_tap(scenario: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = command(&[
        "experiment",
        "--scenario",
        scenario.to_str().expect("a UTF-8 path"),
        "--trials",
        "2",
        "--out",
        out.to_str().expect("a UTF-8 path"),
        "--quiet",
    ]);
    command.args(extra);
    command
}
