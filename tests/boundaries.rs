//! The crate boundaries of `docs/architecture.md`, held: dependencies point one way
//! (hsome-lab -> sim-mujoco -> hsome-core), the algorithm knows no simulator, and xtask links
//! nothing of the project (it must build before MuJoCo is on the machine).
#![allow(clippy::unwrap_used)]

use std::path::Path;

/// The `[dependencies]` of a workspace member's manifest.
fn dependencies(member: &str) -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(member)
        .join("Cargo.toml");
    let manifest: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    manifest
        .get("dependencies")
        .and_then(toml::Value::as_table)
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

fn refuses(member: &str, forbidden: &[&str]) {
    let deps = dependencies(member);
    for f in forbidden {
        assert!(
            !deps.iter().any(|d| d == f),
            "{member} depends on {f}: {deps:?}"
        );
    }
}

#[test]
fn the_algorithm_knows_no_simulator_and_no_experiment() {
    refuses(
        "crates/hsome-core",
        &["mujoco-rs", "sim-mujoco", "hsome-lab"],
    );
}

#[test]
fn the_worlds_know_no_experiment() {
    refuses("crates/sim-mujoco", &["hsome-lab"]);
    assert!(dependencies("crates/sim-mujoco").contains(&"hsome-core".to_owned()));
}

#[test]
fn xtask_links_nothing_of_the_project() {
    refuses(
        "xtask",
        &["mujoco-rs", "hsome-core", "sim-mujoco", "hsome-lab"],
    );
}
