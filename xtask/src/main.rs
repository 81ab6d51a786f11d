//! `cargo xtask`: sets MuJoCo up on a fresh machine, then drives the `hsome` binary and the
//! test suite with the library on the link and load paths. Links no MuJoCo itself.

mod mujoco;

use anyhow::{Context, Result, bail};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, ExitStatus};

const USAGE: &str = "\
usage: cargo xtask <command> [args...]

commands:
  setup                 fetch and check MuJoCo 3.17.0 (once; later runs download nothing)
  test                  setup, then cargo fmt --check, clippy -D warnings, and every test
  fuzz [--cases N]      setup, then the file readers' fuzz properties with N cases each
                        (default 100000; `cargo xtask test` runs 5000)
  experiment <args...>  setup, then the release `hsome experiment <args...>`
                        (e.g. `cargo xtask experiment double-tap`)
  hsome <args...>       setup, then any release `hsome` subcommand
                        (e.g. `cargo xtask hsome bench som --map 12x12`)

MuJoCo: set MUJOCO_DYNAMIC_LINK_DIR to the `lib` folder of your own MuJoCo 3.17.0 to use it
instead of the copy that setup fetches into target/mujoco/.";

fn main() -> ExitCode {
    let mut args = std::env::args_os().skip(1);
    let command = args.next();
    let rest: Vec<OsString> = args.collect();
    let result = match command.as_ref().and_then(|c| c.to_str()) {
        Some("setup") => setup().map(|m| {
            println!("MuJoCo {} at {}", mujoco::VERSION, m.lib_dir.display());
            ExitCode::SUCCESS
        }),
        Some("test") => test(&rest),
        Some("fuzz") => fuzz(&rest),
        Some("experiment") => hsome(&prefixed("experiment", rest)),
        Some("hsome") => hsome(&rest),
        Some("help" | "-h" | "--help") => {
            println!("{USAGE}");
            Ok(ExitCode::SUCCESS)
        }
        Some(other) => {
            eprintln!("xtask: unknown command `{other}`\n\n{USAGE}");
            Ok(ExitCode::from(2))
        }
        None => {
            eprintln!("{USAGE}");
            Ok(ExitCode::from(2))
        }
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("xtask: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

fn prefixed(first: &str, rest: Vec<OsString>) -> Vec<OsString> {
    std::iter::once(OsString::from(first)).chain(rest).collect()
}

fn workspace_root() -> Result<PathBuf> {
    // CARGO_MANIFEST_DIR is xtask/ when run through the `cargo xtask` alias.
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.parent().context("xtask has no parent folder")?;
    Ok(root.to_path_buf())
}

fn setup() -> Result<mujoco::Mujoco> {
    mujoco::ensure(&workspace_root()?)
}

/// `cargo` with MuJoCo on the link path (for mujoco-rs's build script) and the load path
/// (for every test and binary that cargo runs).
fn cargo(mujoco: &mujoco::Mujoco, root: &Path) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let mut command = Command::new(cargo);
    command.current_dir(root);
    command.env(mujoco::LINK_DIR_VAR, &mujoco.lib_dir);
    let mut load_path = vec![mujoco.lib_dir.clone()];
    if let Some(existing) = std::env::var_os("LD_LIBRARY_PATH") {
        load_path.extend(std::env::split_paths(&existing));
    }
    if let Ok(joined) = std::env::join_paths(load_path) {
        command.env("LD_LIBRARY_PATH", joined);
    }
    command
}

fn run(mut command: Command, what: &str) -> Result<ExitStatus> {
    command
        .status()
        .with_context(|| format!("could not start {what}"))
}

fn exit_code(status: ExitStatus) -> ExitCode {
    use std::os::unix::process::ExitStatusExt;
    let code = status
        .code()
        .or_else(|| status.signal().map(|s| 128 + s))
        .unwrap_or(1);
    ExitCode::from(u8::try_from(code).unwrap_or(1))
}

fn test(extra: &[OsString]) -> Result<ExitCode> {
    let root = workspace_root()?;
    let mujoco = setup()?;
    let steps: [(&str, &[&str]); 4] = [
        ("cargo fmt --check", &["fmt", "--all", "--check"]),
        (
            "cargo clippy",
            &[
                "clippy",
                "--workspace",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        ),
        (
            // hsome without its `video` feature (no rendering, no encoders) still builds.
            "cargo clippy (hsome-lab without default features)",
            &[
                "clippy",
                "--package",
                "hsome-lab",
                "--no-default-features",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        ),
        ("cargo test", &["test", "--workspace"]),
    ];
    for (what, args) in steps {
        eprintln!("xtask: {what}");
        let mut command = cargo(&mujoco, &root);
        command.args(args);
        if what == "cargo test" {
            command.args(extra);
        }
        let status = run(command, what)?;
        if !status.success() {
            eprintln!("xtask: {what} failed");
            return Ok(exit_code(status));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A long fuzzing campaign: the readers' properties (`crates/hsome-lab/src/fuzz.rs`) with
/// `--cases N` cases each, through proptest's `PROPTEST_CASES`.
fn fuzz(args: &[OsString]) -> Result<ExitCode> {
    let mut cases: u64 = 100_000;
    let mut args = args.iter().map(|a| a.to_string_lossy());
    while let Some(arg) = args.next() {
        match arg.as_ref() {
            "--cases" => {
                let n = args.next().context("--cases needs a number")?;
                cases = n
                    .parse()
                    .ok()
                    .filter(|&n| n >= 1)
                    .with_context(|| format!("--cases {n}: expected a whole number >= 1"))?;
            }
            other => bail!("fuzz: unknown argument `{other}` (expected --cases N)"),
        }
    }
    let root = workspace_root()?;
    let mujoco = setup()?;
    let mut command = cargo(&mujoco, &root);
    command
        .args([
            "test",
            "--release",
            "--package",
            "hsome-lab",
            "--lib",
            "fuzz::",
        ])
        .env("PROPTEST_CASES", cases.to_string());
    eprintln!("xtask: fuzzing each reader with {cases} cases");
    Ok(exit_code(run(command, "cargo test (fuzz)")?))
}

fn hsome(args: &[OsString]) -> Result<ExitCode> {
    if args.is_empty() {
        bail!("`cargo xtask hsome` needs an hsome subcommand, e.g. `cargo xtask hsome --help`");
    }
    let root = workspace_root()?;
    let mujoco = setup()?;
    let mut command = cargo(&mujoco, &root);
    // Paths the user passes (and the default runs/ folder) are relative to where they are.
    if let Ok(here) = std::env::current_dir() {
        command.current_dir(here);
    }
    let manifest = root.join("Cargo.toml");
    command.arg("run").arg("--manifest-path").arg(&manifest);
    command.args([
        "--release",
        "--package",
        "hsome-lab",
        "--bin",
        "hsome",
        "--",
    ]);
    command.args(args);
    Ok(exit_code(run(command, "hsome")?))
}
