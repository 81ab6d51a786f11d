//! Bakes into the binary the source's git commit, and whether the tree had uncommitted
//! changes, for the runs' `provenance.json` (without git, a source archive, both are
//! unknown); and the MuJoCo library's folder as its run path, so `hsome` starts without
//! `LD_LIBRARY_PATH`, copied anywhere on the machine.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

fn main() {
    // `.cargo/config.toml` (or the user's own environment) names MuJoCo's folder, absolute.
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{dir}");
    }
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".to_owned());
    let root = Path::new(&manifest).join("../..");
    let root = root.to_string_lossy();
    let commit = git(&["-C", &root, "rev-parse", "HEAD"]).unwrap_or_default();
    // `--no-optional-locks`: a plain `git status` refreshes the index's file times and
    // rewrites `.git/index` when they are stale (after a checkout or a merge), and the
    // index is watched below, so the next build would run this script, and rebuild the
    // crate, again for nothing.
    let dirty = git(&[
        "-C",
        &root,
        "--no-optional-locks",
        "status",
        "--porcelain",
        "--untracked-files=no",
    ])
    .map_or(String::new(), |s| (!s.is_empty()).to_string());
    println!("cargo:rustc-env=HSOME_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=HSOME_GIT_DIRTY={dirty}");
    // A new commit moves HEAD or a ref; an edit to the sources changes the dirty flag. Only
    // paths that exist are named: cargo reruns the script on every build for a missing one.
    let absolute = |p: String| {
        if Path::new(&p).is_absolute() {
            p
        } else {
            format!("{root}/{p}")
        }
    };
    let mut watched: Vec<String> = ["HEAD", "index", "refs/heads", "packed-refs"]
        .iter()
        .filter_map(|name| git(&["-C", &root, "rev-parse", "--git-path", name]).map(absolute))
        .collect();
    watched.extend(
        ["crates", "configs", "models", "scenarios", "xtask"]
            .iter()
            .map(|tree| format!("{root}/{tree}")),
    );
    for path in watched.iter().filter(|p| Path::new(p).exists()) {
        println!("cargo:rerun-if-changed={path}");
    }
}
