//! A real browser for the check of `report.html`: Debian's `chromium` package, installed
//! with apt-get when it is missing (the README's test command does all set-up), run
//! headless by `crates/hsome-lab/tests/report_html.rs`.

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Debian package, and the command it installs.
const PACKAGE: &str = "chromium";

/// The `chromium` command: found on PATH, or installed first (as root, through apt-get).
pub fn chromium() -> Result<PathBuf> {
    if let Some(found) = on_path(PACKAGE) {
        return Ok(found);
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !root || on_path("apt-get").is_none() {
        bail!(
            "the check of report.html needs Chromium, and it is not installed: install Debian's \
             `{PACKAGE}` package (`sudo apt-get install {PACKAGE}`), or put a `{PACKAGE}` \
             command on PATH, then run `cargo xtask test` again"
        );
    }
    eprintln!("xtask: installing Debian's {PACKAGE} package (once) for the check of report.html");
    for args in [
        &["update", "-qq"][..],
        &["install", "-y", "-qq", "--no-install-recommends", PACKAGE][..],
    ] {
        let status = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()?;
        if !status.success() {
            bail!("apt-get {} failed ({status})", args.join(" "));
        }
    }
    on_path(PACKAGE)
        .ok_or_else(|| anyhow::anyhow!("apt-get installed {PACKAGE}, but it is not on PATH"))
}

/// `name` as the shell would find it on PATH.
fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|candidate| is_executable(candidate))
    })
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}
