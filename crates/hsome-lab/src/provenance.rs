//! Where a run came from, in its folder's `provenance.json`: the software and its source,
//! the command, the machine and the time. Kept apart from `summary.json`, which holds
//! results only and is byte-identical for the same scenario and seed.

use serde::Serialize;

/// What `provenance.json` holds.
#[derive(Debug, Serialize)]
pub(crate) struct Provenance {
    /// This project's version (`Cargo.toml`).
    pub version: &'static str,
    /// The git commit the binary was built from (`null` if built outside git).
    pub git_commit: Option<&'static str>,
    /// Whether the tree had uncommitted changes to tracked files when the binary was built.
    pub git_dirty: Option<bool>,
    /// The command line, program first.
    pub command_line: Vec<String>,
    /// The folder the command was run in.
    pub working_directory: Option<String>,
    /// The MuJoCo library's own version string.
    pub mujoco: &'static str,
    pub host: Host,
    /// Worker threads the trials ran on.
    pub threads: usize,
    /// When the run started (UTC, RFC 3339).
    pub started: String,
}

/// The machine a run ran on.
#[derive(Debug, Serialize)]
pub(crate) struct Host {
    /// The processor's model name (`/proc/cpuinfo`), if the system says.
    pub cpu: Option<String>,
    /// Hardware threads the system offers this process.
    pub cores: usize,
    /// The vector instruction set HSOME's kernels use here (`hsome_core::instruction_set`).
    pub simd: &'static str,
    pub os: &'static str,
    pub arch: &'static str,
}

impl Provenance {
    /// This process, now, with the trials on `threads` workers.
    pub(crate) fn now(threads: usize) -> Provenance {
        let non_empty = |s: &'static str| (!s.is_empty()).then_some(s);
        Provenance {
            version: env!("CARGO_PKG_VERSION"),
            git_commit: non_empty(env!("HSOME_GIT_COMMIT")),
            git_dirty: non_empty(env!("HSOME_GIT_DIRTY")).map(|d| d == "true"),
            command_line: std::env::args().collect(),
            working_directory: std::env::current_dir()
                .ok()
                .map(|d| d.display().to_string()),
            mujoco: sim_mujoco::mujoco_version(),
            host: Host {
                cpu: cpu_model(),
                cores: std::thread::available_parallelism().map_or(1, usize::from),
                simd: hsome_core::instruction_set(),
                os: std::env::consts::OS,
                arch: std::env::consts::ARCH,
            },
            threads,
            started: jiff::Timestamp::now().to_string(),
        }
    }
}

/// The processor's model name from `/proc/cpuinfo`, where the system has one.
pub(crate) fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find_map(|l| l.strip_prefix("model name")?.split_once(':'))
        .map(|(_, name)| name.trim().to_owned())
}
