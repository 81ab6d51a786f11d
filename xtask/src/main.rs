//! `cargo xtask`: sets MuJoCo up on a fresh machine, then drives the `hsome` binary and the
//! test suite with the library on the link and load paths. Links no MuJoCo itself.

mod browser;
mod lasa;
mod mujoco;
mod python;
mod wheel;

use anyhow::{Context, Result, bail};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, ExitStatus};

const USAGE: &str = "\
usage: cargo xtask <command> [args...]

commands:
  setup                 fetch and check MuJoCo 3.17.0 and the LASA handwriting dataset
                        (once; later runs download nothing)
  test                  setup, then cargo fmt --check, clippy -D warnings, the libraries'
                        docs without a broken link, every test, the Python package's
                        tests, and report.html in headless Chromium (Debian's `chromium`,
                        installed with apt-get when missing)
  fuzz [--cases N]      setup, then the file readers' fuzz properties with N cases each
                        (default 100000; `cargo xtask test` runs 5000)
  experiment <args...>  setup, then the release `hsome experiment <args...>`
                        (e.g. `cargo xtask experiment double-tap`)
  hsome <args...>       setup, then any release `hsome` subcommand
                        (e.g. `cargo xtask hsome bench som --map 12x12`); `hsome view`
                        is built with its `viewer` feature
  python [PYTHON]       setup, then build the `hsome` Python package (crates/hsome-py,
                        release) and pip-install it into PYTHON's environment (default:
                        the `python3` on PATH, e.g. your activated virtual environment)
  bench-python [--steps N] [--rounds R]
                        the speed of `Recall.step` and `Hierarchy.replay` from Python on
                        the double-tap hierarchy (crates/hsome-py/bench/recall_speed.py),
                        the package built in release mode into target/peers/py-bench
  bench-peers [--rounds N]
                        the SOM training speed of `hsome bench som` (f64 and f32) against
                        MiniSom 2.3.6's `train_random` on the same work, N rounds in turn
                        (default 3; medians and ratios); installs MiniSom with pip into a
                        virtual environment under target/peers/ once
  bench-peers lasa [args...]
                        the LASA handwriting benchmark with its peers: installs
                        movement-primitives 0.9.1 (DMP, ProMP), gmr 2.0.3 and numpy under
                        target/peers/ once, then runs `hsome experiment lasa [args...]`
                        with them on every fold

MuJoCo: set MUJOCO_DYNAMIC_LINK_DIR to the `lib` folder of your own MuJoCo 3.17.0 to use it
instead of the copy that setup fetches into target/mujoco/.";

fn main() -> ExitCode {
    let mut args = std::env::args_os().skip(1);
    let command = args.next();
    let rest: Vec<OsString> = args.collect();
    let result = match command.as_ref().and_then(|c| c.to_str()) {
        Some("setup") => setup().map(|m| {
            println!("MuJoCo {} at {}", mujoco::VERSION, m.lib_dir.display());
            if let Ok(root) = workspace_root() {
                let data = lasa::data_dir(&root);
                println!("LASA handwriting dataset at {}", data.display());
            }
            ExitCode::SUCCESS
        }),
        Some("test") => test(&rest),
        Some("fuzz") => fuzz(&rest),
        Some("experiment") => hsome(&prefixed("experiment", rest)),
        Some("hsome") => hsome(&rest),
        Some("bench-peers") => bench_peers(&rest),
        Some("python") => install_python(&rest),
        Some("bench-python") => bench_python(&rest),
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

/// MuJoCo and the LASA handwriting dataset, each fetched once.
fn setup() -> Result<mujoco::Mujoco> {
    let root = workspace_root()?;
    lasa::ensure(&root)?;
    mujoco::ensure(&root)
}

/// `cargo` with MuJoCo on the link path (for mujoco-rs's build script) and the load path
/// (for every test and binary that cargo runs).
fn cargo(mujoco: &mujoco::Mujoco, root: &Path) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let mut command = Command::new(cargo);
    command.current_dir(root);
    with_mujoco(mujoco, &mut command);
    command
}

/// MuJoCo on `command`'s link and load paths.
fn with_mujoco(mujoco: &mujoco::Mujoco, command: &mut Command) {
    command.env(mujoco::LINK_DIR_VAR, &mujoco.lib_dir);
    let mut load_path = vec![mujoco.lib_dir.clone()];
    if let Some(existing) = std::env::var_os("LD_LIBRARY_PATH") {
        load_path.extend(std::env::split_paths(&existing));
    }
    if let Ok(joined) = std::env::join_paths(load_path) {
        command.env("LD_LIBRARY_PATH", joined);
    }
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
    let steps: [(&str, &[&str]); 6] = [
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
        (
            // `hsome view` (MuJoCo's interactive viewer) builds and lints without a display;
            // its window libraries are loaded at run time, so nothing needs installing.
            "cargo clippy (hsome-lab with the viewer feature)",
            &[
                "clippy",
                "--package",
                "hsome-lab",
                "--features",
                "viewer",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        ),
        (
            // The libraries' API documentation: no broken or private links
            // (RUSTDOCFLAGS below).
            "cargo doc",
            &["doc", "--workspace", "--no-deps", "--lib"],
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
        if what == "cargo doc" {
            command.env("RUSTDOCFLAGS", "-D warnings");
        }
        let status = run(command, what)?;
        if !status.success() {
            eprintln!("xtask: {what} failed");
            return Ok(exit_code(status));
        }
    }
    eprintln!("xtask: the Python package's tests (pytest)");
    let python = venv_python(&root.join("target").join(python::VENV), python::PACKAGES)?;
    python::install(&python, &root, "dev", |c| with_mujoco(&mujoco, c))?;
    let hsome = python::hsome_binary(&root);
    if !python::pytest(&python, &root, &hsome, |c| with_mujoco(&mujoco, c))? {
        eprintln!("xtask: pytest failed");
        return Ok(ExitCode::FAILURE);
    }
    // The HTML report in a real browser: its test is ignored by a plain `cargo test`, which
    // may have no Chromium.
    let what = "report.html in headless Chromium";
    eprintln!("xtask: {what}");
    let chromium = browser::chromium()?;
    let mut command = cargo(&mujoco, &root);
    // `--workspace`, as the tests above: the same feature resolution reuses their build of
    // the dependencies (`--package hsome-lab` alone rebuilt them, minutes on two cores).
    command
        .args(["test", "--workspace", "--test", "report_html", "--"])
        .args(["--ignored", "--test-threads", "1"])
        .env("HSOME_CHROMIUM", &chromium);
    let status = run(command, what)?;
    if !status.success() {
        eprintln!("xtask: {what} failed");
        return Ok(exit_code(status));
    }
    Ok(ExitCode::SUCCESS)
}

/// `cargo xtask python [PYTHON]`: the package, release-built, into the user's environment.
fn install_python(args: &[OsString]) -> Result<ExitCode> {
    let python = match args {
        [] => PathBuf::from("python3"),
        [one] => PathBuf::from(one),
        _ => bail!("python: expected at most one argument, the python to install into"),
    };
    let root = workspace_root()?;
    let mujoco = setup()?;
    let mut maturin = Command::new(&python);
    // What the build needs (pinned) and what the package needs at run time.
    maturin.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        python::PACKAGES[0],
        "numpy>=1.21",
    ]);
    if !run(maturin, "pip install")?.success() {
        bail!(
            "{} -m pip could not install maturin and numpy",
            python.display()
        );
    }
    python::install(&python, &root, "release", |c| with_mujoco(&mujoco, c))?;
    println!(
        "installed the hsome package for {}; `import hsome` (docs/python.md)",
        python.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `cargo xtask bench-python`: the package's speed, release-built, in its own environment.
fn bench_python(args: &[OsString]) -> Result<ExitCode> {
    let root = workspace_root()?;
    let mujoco = setup()?;
    let python = peer_python(&root, "py-bench", python::PACKAGES)?;
    python::install(&python, &root, "release", |c| with_mujoco(&mujoco, c))?;
    let mut bench = Command::new(&python);
    bench
        .current_dir(&root)
        .arg("crates/hsome-py/bench/recall_speed.py")
        .args(args);
    with_mujoco(&mujoco, &mut bench);
    Ok(exit_code(run(bench, "the Python benchmark")?))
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
    command.args(["--release", "--package", "hsome-lab", "--bin", "hsome"]);
    // `hsome view` opens MuJoCo's interactive viewer, a cargo feature of its own.
    if args.first().is_some_and(|a| a == "view") {
        command.args(["--features", "viewer"]);
    }
    command.arg("--");
    command.args(args);
    Ok(exit_code(run(command, "hsome")?))
}

/// The anchor work of `hsome bench som` and of `xtask/peers/minisom_bench.py`.
const PEER_WORK: [&str; 10] = [
    "--map",
    "12x12",
    "--steps",
    "100000",
    "--dim",
    "30",
    "--neighbourhood",
    "gaussian",
    "--sigma",
    "3",
];

/// MiniSom's version, pinned: the figures in docs/performance.md are against it.
const MINISOM: &str = "minisom==2.3.6";

/// `cargo xtask bench-peers`: hsome's SOM training (f64, f32) and MiniSom's on the same work,
/// in turn, `--rounds` times; prints the medians and the ratios.
fn bench_peers(args: &[OsString]) -> Result<ExitCode> {
    if args.first().is_some_and(|a| a == "lasa") {
        return bench_peers_lasa(&args[1..]);
    }
    let mut rounds: usize = 3;
    let mut args = args.iter().map(|a| a.to_string_lossy());
    while let Some(arg) = args.next() {
        match arg.as_ref() {
            "--rounds" => {
                let n = args.next().context("--rounds needs a number")?;
                rounds = n
                    .parse()
                    .ok()
                    .filter(|n| (1..=20).contains(n))
                    .with_context(|| format!("--rounds {n}: expected a whole number 1 to 20"))?;
            }
            other => bail!("bench-peers: unknown argument `{other}` (expected --rounds N)"),
        }
    }
    let root = workspace_root()?;
    let mujoco = setup()?;
    let python = minisom_python(&root)?;
    eprintln!("xtask: building hsome (release)");
    let mut build = cargo(&mujoco, &root);
    build.args([
        "build",
        "--release",
        "--package",
        "hsome-lab",
        "--bin",
        "hsome",
    ]);
    if !run(build, "cargo build")?.success() {
        bail!("could not build hsome");
    }
    let hsome = root.join("target/release/hsome");
    let script = root.join("xtask/peers/minisom_bench.py");
    let mut figures: [Vec<f64>; 3] = Default::default();
    let mut kernels = None;
    let hsome_bench = |precision: &str| {
        let mut bench = Command::new(&hsome);
        with_mujoco(&mujoco, &mut bench);
        bench.args(["bench", "som"]).args(PEER_WORK);
        bench.args(["--lr", "0.5", "--precision", precision]);
        bench
    };
    // One untimed run first: hsome's run lasts a twentieth of a second, and the first one
    // after an idle spell ran 1.3 to 1.7 times slower than the next (the processor's clock
    // coming up), where MiniSom's runs last seconds.
    eprintln!("xtask: warming up");
    steps_per_second(&mut hsome_bench("f64"), "hsome bench som")?;
    for round in 1..=rounds {
        eprintln!("xtask: round {round} of {rounds}");
        for (i, precision) in ["f64", "f32"].iter().enumerate() {
            let (speed, text) = steps_per_second(&mut hsome_bench(precision), "hsome bench som")?;
            figures[i].push(speed);
            kernels = kernels.or_else(|| {
                text.lines()
                    .find_map(|l| l.strip_prefix("kernels: "))
                    .map(str::to_owned)
            });
        }
        let mut peer = Command::new(&python);
        peer.arg(&script);
        figures[2].push(steps_per_second(&mut peer, "minisom_bench.py")?.0);
    }
    let [f64s, f32s, minisom] = figures.map(|mut v| median(&mut v));
    println!("work: 12x12 map, dimension 30, gaussian sigma 3, learning rate 0.5, 100000 steps");
    println!(
        "median of {rounds} rounds, run in turn on this machine (hsome's kernels: {}):",
        kernels.as_deref().unwrap_or("not reported")
    );
    println!(
        "  hsome f64      {f64s:>12.0} steps/s  {:>7.3} us/step",
        1e6 / f64s
    );
    println!(
        "  hsome f32      {f32s:>12.0} steps/s  {:>7.3} us/step",
        1e6 / f32s
    );
    println!(
        "  {MINISOM}  {minisom:>11.0} steps/s  {:>7.3} us/step",
        1e6 / minisom
    );
    println!(
        "ratio to MiniSom: f64 {:.1}x, f32 {:.1}x",
        f64s / minisom,
        f32s / minisom
    );
    Ok(ExitCode::SUCCESS)
}

/// The LASA benchmark's peers, pinned: the versions its report was measured with.
const LASA_PEERS: [&str; 5] = [
    "movement-primitives==0.9.1",
    "pytransform3d==3.18.0",
    "gmr==2.0.3",
    "numpy==2.4.6",
    "scipy==1.17.1",
];

/// `cargo xtask bench-peers lasa [ARGS...]`: installs the LASA peers under target/peers/
/// once, then runs `hsome experiment lasa ARGS...` with them (a DMP, a ProMP and GMR on every
/// fold beside HSOME).
fn bench_peers_lasa(args: &[OsString]) -> Result<ExitCode> {
    let root = workspace_root()?;
    let python = peer_python(&root, "lasa-venv", &LASA_PEERS)?;
    let mut all = vec![
        OsString::from("experiment"),
        OsString::from("lasa"),
        OsString::from("--set"),
    ];
    let quoted = toml_string(&python.to_string_lossy());
    all.push(OsString::from(format!("peers.python={quoted}")));
    all.extend(args.iter().cloned());
    hsome(&all)
}

/// `text` as a TOML string.
fn toml_string(text: &str) -> String {
    let escaped = text.replace('\\', "\\\\").replace('"', "\\\"");
    format!("\"{escaped}\"")
}

/// A virtual environment's python with MiniSom installed (created once under target/peers/).
fn minisom_python(root: &Path) -> Result<PathBuf> {
    peer_python(root, "venv", &[MINISOM, "numpy"])
}

/// The python of the virtual environment `target/peers/<name>` with `packages` installed,
/// created once (and again when the pinned packages change).
fn peer_python(root: &Path, name: &str, packages: &[&str]) -> Result<PathBuf> {
    venv_python(&root.join("target/peers").join(name), packages)
}

/// The python of the virtual environment `venv` with `packages` installed, created once
/// (and again when the pinned packages change).
fn venv_python(venv: &Path, packages: &[&str]) -> Result<PathBuf> {
    let python = venv.join("bin/python");
    let ready = venv.join(".installed");
    let wanted = packages.join("\n");
    if std::fs::read_to_string(&ready).is_ok_and(|had| had == wanted) {
        return Ok(python);
    }
    eprintln!(
        "xtask: installing {} into {}",
        packages.join(", "),
        venv.display()
    );
    if !python.exists() {
        let mut make = Command::new("python3");
        make.arg("-m").arg("venv").arg(venv);
        if !run(make, "python3 -m venv")?.success() {
            bail!(
                "python3 -m venv {} failed (is python3 with venv installed?)",
                venv.display()
            );
        }
    }
    let mut pip = Command::new(&python);
    pip.args(["-m", "pip", "install", "--quiet"]).args(packages);
    if !run(pip, "pip install")?.success() {
        bail!("pip could not install {}", packages.join(", "));
    }
    std::fs::write(&ready, wanted).with_context(|| format!("writing {}", ready.display()))?;
    Ok(python)
}

/// Runs `command` and reads the number before the first ` steps/s` it prints; returns it
/// with everything it printed.
fn steps_per_second(command: &mut Command, what: &str) -> Result<(f64, String)> {
    let out = command
        .output()
        .with_context(|| format!("could not start {what}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "{what} failed: {}{}",
            text,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let speed = text
        .split(" steps/s")
        .next()
        .and_then(|head| head.split_whitespace().last())
        .and_then(|n| n.parse().ok())
        .with_context(|| format!("{what} printed no `<number> steps/s`: {text}"))?;
    Ok((speed, text.into_owned()))
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}
