//! MuJoCo 3.17.0 on a fresh machine: found in the user's environment or fetched once from
//! the `mujoco` wheel on the Python package registry, checked, and unpacked under `target/`.

use crate::wheel::{self, Wheel, sha256_hex};
use anyhow::{Context, Result, bail};
use std::fs;
use std::path::{Path, PathBuf};

pub const VERSION: &str = "3.17.0";
/// The variable mujoco-rs reads to link MuJoCo dynamically.
pub const LINK_DIR_VAR: &str = "MUJOCO_DYNAMIC_LINK_DIR";

/// The one wheel we fetch. Its tags are pinned so the download is the same whatever Python
/// the machine has; the library inside is the same for every CPython tag.
const WHEEL_PLATFORM: &str = "manylinux_2_28_x86_64";
const WHEEL_PYTHON: &str = "3.11";
const WHEEL_ABI: &str = "cp311";
const WHEEL_FILE: &str =
    "mujoco-3.17.0-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl";
const WHEEL_SHA256: &str = "d66928d86a2d1b601bbaa4dc11db50214d17d5301bb8afd84721313b67ff0874";
const LIBRARY_FILE: &str = "libmujoco.so.3.17.0";
const LIBRARY_SHA256: &str = "23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad";

/// Where the MuJoCo shared library lives for this workspace, and whether it is ours.
#[derive(Debug, Clone)]
pub struct Mujoco {
    pub lib_dir: PathBuf,
}

/// The folder that `.cargo/config.toml` points `MUJOCO_DYNAMIC_LINK_DIR` at.
pub fn cache_root(workspace: &Path) -> PathBuf {
    workspace.join("target").join("mujoco").join(VERSION)
}

/// Finds MuJoCo: the user's own (if `MUJOCO_DYNAMIC_LINK_DIR` names another folder) or the
/// workspace's cached copy, fetching it on first use.
pub fn ensure(workspace: &Path) -> Result<Mujoco> {
    let root = cache_root(workspace);
    let ours = root.join("lib");
    if let Some(theirs) = std::env::var_os(LINK_DIR_VAR).map(PathBuf::from) {
        // `.cargo/config.toml` sets the variable to our cache folder for every cargo
        // process, this one included; only another value is the user's own MuJoCo.
        if !same_path(&theirs, &ours) {
            check_user_library(&theirs)?;
            return Ok(Mujoco { lib_dir: theirs });
        }
    }
    if cached_library_ok(&ours) {
        return Ok(Mujoco { lib_dir: ours });
    }
    install(workspace, &root)?;
    Ok(Mujoco { lib_dir: ours })
}

fn same_path(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// A user-supplied folder must hold `libmujoco.so`, and if its name tells a version, 3.17.
fn check_user_library(dir: &Path) -> Result<()> {
    let advice = format!(
        "Set {LINK_DIR_VAR} to the absolute path of the `lib` folder of a MuJoCo {VERSION} \
         installation (the one holding libmujoco.so), or unset it to let `cargo xtask setup` \
         fetch MuJoCo {VERSION} into target/mujoco."
    );
    if !dir.is_absolute() {
        bail!(
            "{LINK_DIR_VAR}={} is not an absolute path. {advice}",
            dir.display()
        );
    }
    let lib = dir.join("libmujoco.so");
    if !lib.is_file() {
        bail!(
            "{LINK_DIR_VAR}={} does not contain libmujoco.so{}. {advice}",
            dir.display(),
            if dir.is_dir() {
                ""
            } else {
                " (the folder does not exist)"
            }
        );
    }
    if let Ok(real) = lib.canonicalize()
        && let Some(name) = real.file_name().and_then(|n| n.to_str())
        && let Some(version) = name.strip_prefix("libmujoco.so.")
        && version != VERSION
    {
        bail!(
            "{LINK_DIR_VAR}={} holds MuJoCo {version}, but this project is built for MuJoCo \
             {VERSION} (mujoco-rs 7). {advice}",
            dir.display()
        );
    }
    Ok(())
}

fn cached_library_ok(lib_dir: &Path) -> bool {
    let lib = lib_dir.join(LIBRARY_FILE);
    lib_dir.join("libmujoco.so").exists()
        && fs::read(&lib).is_ok_and(|bytes| sha256_hex(&bytes) == LIBRARY_SHA256)
}

const WHEEL: Wheel = Wheel {
    what: "MuJoCo 3.17.0",
    requirement: "mujoco==3.17.0",
    file: WHEEL_FILE,
    sha256: WHEEL_SHA256,
    tags: Some([WHEEL_PLATFORM, WHEEL_PYTHON, WHEEL_ABI]),
    advice: "Alternatively install MuJoCo 3.17.0 yourself and set MUJOCO_DYNAMIC_LINK_DIR to \
             its `lib` folder.",
};

fn install(workspace: &Path, root: &Path) -> Result<()> {
    if std::env::consts::OS != "linux" || std::env::consts::ARCH != "x86_64" {
        bail!(
            "cargo xtask can fetch MuJoCo {VERSION} only for x86_64 Linux; this is {} {}. \
             Install MuJoCo {VERSION} and set {LINK_DIR_VAR} to its `lib` folder.",
            std::env::consts::ARCH,
            std::env::consts::OS
        );
    }
    let wheel = WHEEL.fetch(&workspace.join("target").join("mujoco").join("wheel"))?;
    // The library, its plugins and headers; the link the build script looks for.
    wheel::unpack(&wheel, root, destination, |staging| {
        let lib = staging.join("lib");
        let so =
            fs::read(lib.join(LIBRARY_FILE)).context("the wheel holds no libmujoco.so.3.17.0")?;
        if sha256_hex(&so) != LIBRARY_SHA256 {
            bail!("{LIBRARY_FILE} in the wheel does not have the pinned sha256");
        }
        std::os::unix::fs::symlink(LIBRARY_FILE, lib.join("libmujoco.so"))
            .context("linking libmujoco.so")
    })?;
    eprintln!("xtask: MuJoCo {VERSION} is in {}", root.display());
    Ok(())
}

/// Maps a file of the wheel to its place in the cache, or None for the Python parts.
fn destination(name: &Path) -> Option<PathBuf> {
    let rest = name.strip_prefix("mujoco").ok()?;
    if rest == Path::new(LIBRARY_FILE) {
        return Some(Path::new("lib").join(LIBRARY_FILE));
    }
    if let Ok(plugin) = rest.strip_prefix("plugin") {
        return Some(Path::new("lib").join("plugin").join(plugin));
    }
    if rest.starts_with("include") {
        return Some(rest.to_path_buf());
    }
    None
}
