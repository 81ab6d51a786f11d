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
fn the_python_package_sits_on_top_and_writes_no_unsafe() {
    for member in ["crates/hsome-core", "crates/sim-mujoco", "crates/hsome-lab"] {
        refuses(member, &["hsome-py"]);
    }
    // Its lints deny `unsafe` rather than forbid it, for PyO3's and self_cell's macros,
    // which allow it inside their own expansions; the crate's own code has none.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/hsome-py/src");
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(!text.contains("unsafe"), "{} uses unsafe", path.display());
    }
}

#[test]
fn xtask_links_nothing_of_the_project() {
    refuses(
        "xtask",
        &["mujoco-rs", "hsome-core", "sim-mujoco", "hsome-lab"],
    );
}

/// The modules of `hsome-lab`, from the top down (`docs/architecture.md`, "Invariants, and
/// what keeps each"). A module may use only modules of lower layers; `kinds/<name>` stands
/// for each kind's folder, and no kind uses another.
const LAB_LAYERS: &[&[&str]] = &[
    &["tune", "compare", "bench", "own_data", "fuzz", "env"],
    &["sweep"],
    &["experiment", "replay"],
    &["kinds"],
    &["kinds/*"],
    &["kind"],
    &["view"],
    &["report", "video"],
    &["runner"],
    &["plan"],
    &[
        "plots",
        "run_folder",
        "trace",
        "demo_csv",
        "provenance",
        "shard",
        "stats",
    ],
    &["output", "input"],
    &["lib"],
];

/// The module a file of `hsome-lab/src` belongs to: its first path component (a kind's
/// folder for the files under `kinds/<name>/`).
fn lab_module(relative: &Path) -> String {
    let parts: Vec<String> = relative
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    match parts.as_slice() {
        [kinds, kind, ..] if kinds == "kinds" && kind != "mod" => format!("kinds/{kind}"),
        [first, ..] => first.clone(),
        [] => String::new(),
    }
}

/// The modules a file's code names as `crate::<module>` (grouped `crate::{a, b}` too),
/// comments left out; `kinds::<kind>` is that kind's folder, for each of `kinds`.
fn lab_uses(text: &str, kinds: &[String]) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let target = |path: &str| -> String {
        let first = ident(path);
        match path.strip_prefix("kinds::").map(ident) {
            Some(kind) if kinds.contains(&kind) => format!("kinds/{kind}"),
            _ => first,
        }
    };
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                let inner = group.split('}').next().unwrap_or("");
                out.extend(inner.split(',').map(|p| target(p.trim())));
            } else {
                out.push(target(rest));
            }
        }
    }
    out.retain(|m| !m.is_empty() && m != "self");
    out
}

fn lab_layer(module: &str) -> Option<usize> {
    let key = if module.starts_with("kinds/") {
        "kinds/*"
    } else {
        module
    };
    LAB_LAYERS.iter().position(|layer| layer.contains(&key))
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn the_lab_modules_depend_downwards_only() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/hsome-lab/src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let kinds: Vec<String> = std::fs::read_dir(src.join("kinds"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(kinds.len() >= 2, "kinds: {kinds:?}");
    let mut wrong = Vec::new();
    let mut edges = 0;
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let from = lab_module(relative);
        if from == "main" {
            continue;
        }
        let Some(from_layer) = lab_layer(&from) else {
            wrong.push(format!(
                "{}: module `{from}` has no layer",
                relative.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        for to in lab_uses(&text, &kinds) {
            // An item of the crate's root (`crate::error_text`) belongs to `lib`.
            let to = if lab_layer(&to).is_none()
                && !src.join(&to).exists()
                && !src.join(format!("{to}.rs")).exists()
            {
                "lib".to_owned()
            } else {
                to
            };
            if to == from {
                continue;
            }
            edges += 1;
            match lab_layer(&to) {
                Some(to_layer) if to_layer > from_layer => {}
                _ => wrong.push(format!("{}: `{from}` uses `{to}`", relative.display())),
            }
        }
    }
    wrong.sort();
    wrong.dedup();
    assert!(
        edges > 50,
        "only {edges} uses found: is the parser reading the files?"
    );
    assert!(
        wrong.is_empty(),
        "uses that run back up:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_use_parser_sees_groups_kinds_and_not_comments() {
    let uses = lab_uses(
        "use crate::{kinds, report::x};\n// crate::tune\nlet p = crate::kinds::tapping::plan_of(s);\nuse crate::kinds::load;",
        &["tapping".to_owned()],
    );
    assert_eq!(uses, ["kinds", "report", "kinds/tapping", "kinds"]);
    assert_eq!(lab_module(Path::new("kinds/swim/plan.rs")), "kinds/swim");
    assert_eq!(lab_module(Path::new("kinds/mod.rs")), "kinds");
    assert_eq!(lab_module(Path::new("bench/scale.rs")), "bench");
}
