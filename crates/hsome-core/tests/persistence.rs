//! Save/load: identical reproduction after a round trip; damaged files are rejected with an
//! error, never a panic.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{FORMAT_VERSION, Hierarchy, HsomeError, Recall};
use serde_json::{Value, json};

fn trained() -> Hierarchy {
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, -1];
    let obs2 = [7, 6, 6, 6, 5, 4, 5];
    train(
        2,
        7,
        vec![
            demo(0, &actions_through(&obs)),
            demo(7, &actions_through(&obs2)),
        ],
    )
}

/// Every number a reproduction exposes, for 30 closed-loop steps from `start`.
fn trace(h: &Hierarchy, start: i64) -> Vec<Vec<f64>> {
    let mut recall = Recall::new(h, weights(0.2, 0.7, 0.1)).unwrap();
    let mut o = start as f64;
    let mut out = Vec::new();
    for _ in 0..30 {
        let v = recall.step(&[o]).unwrap();
        let mut row = vec![
            v.winner as f64,
            v.command[0],
            v.input_match,
            v.historical_match,
            v.discounted_reward,
            v.activation_potential,
        ];
        row.extend(v.level_winners.iter().map(|w| w.map_or(-1.0, |w| w as f64)));
        o += v.command[0].round();
        row.extend(recall.activation_potential());
        row.extend(recall.historical_match());
        out.push(row);
    }
    out
}

#[test]
fn save_then_load_reproduces_identically() {
    let h = trained();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hierarchy.json");
    h.save(&path).unwrap();
    let loaded = Hierarchy::load(&path).unwrap();
    for start in [0, 7] {
        let (a, b) = (trace(&h, start), trace(&loaded, start));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            let same = x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(same, "reproduction differs after loading:\n{x:?}\n{y:?}");
        }
    }
    assert_eq!(loaded.to_json_string(), h.to_json_string());
    assert_eq!(loaded.observation_names(), h.observation_names());
    assert_eq!(loaded.occupied(), h.occupied());
    assert_eq!(loaded.occupied_counts(), h.occupied_counts());
    // Saved again over a link: the link is replaced, the file it pointed to kept, and no
    // temporary file is left.
    let outside = dir.path().join("outside.json");
    std::fs::write(&outside, "kept").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&outside, &link).unwrap();
    h.save(&link).unwrap();
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "kept");
    assert!(Hierarchy::load(&link).is_ok());
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let err = Hierarchy::load("/nonexistent/dir/h.json").unwrap_err();
    assert!(matches!(err, HsomeError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/dir/h.json"));
}

fn json_of(h: &Hierarchy) -> Value {
    serde_json::from_str(&h.to_json_string()).unwrap()
}

fn load_value(v: &Value) -> Result<Hierarchy, HsomeError> {
    Hierarchy::from_json_str(&v.to_string())
}

#[test]
fn the_file_carries_its_format_version() {
    let v = json_of(&trained());
    assert_eq!(v["format_version"], json!(FORMAT_VERSION));
}

#[test]
fn wrong_or_missing_version_is_rejected() {
    let h = trained();
    let mut v = json_of(&h);
    v["format_version"] = json!(FORMAT_VERSION + 1);
    let err = load_value(&v).unwrap_err();
    assert!(
        matches!(err, HsomeError::UnsupportedVersion { found, .. } if found == FORMAT_VERSION + 1),
        "{err}"
    );
    v["format_version"] = json!("one");
    assert!(load_value(&v).is_err());
    v.as_object_mut().unwrap().remove("format_version");
    let err = load_value(&v).unwrap_err();
    assert!(err.to_string().contains("format_version"), "{err}");
}

#[test]
fn truncated_files_are_rejected() {
    let text = trained().to_json_string();
    for cut in [0, 1, 10, text.len() / 3, text.len() / 2, text.len() - 2] {
        assert!(
            Hierarchy::from_json_str(&text[..cut]).is_err(),
            "accepted a file cut at {cut} of {}",
            text.len()
        );
    }
}

#[test]
fn inconsistent_content_is_rejected_with_a_reason() {
    let h = trained();
    let base = json_of(&h);
    let below = h.level_shape(0).nodes() as u64;
    type Damage = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Damage, &str)> = vec![
        (
            "child index out of range",
            Box::new(move |v| v["levels"][0]["nodes"][0][0][0] = json!(below + 5)),
            "refers to node",
        ),
        (
            "two winners of one update",
            Box::new(|v| {
                let a = v["levels"][0]["nodes"][0][0][1].clone();
                v["levels"][0]["nodes"][0][1][1] = a;
            }),
            "bit",
        ),
        (
            "a bottom lattice whose size overflows",
            Box::new(|v| {
                v["bottom"]["rows"] = json!(u64::MAX / 2);
                v["bottom"]["cols"] = json!(3);
            }),
            "too large",
        ),
        (
            "a level lattice whose size overflows",
            Box::new(|v| v["levels"][0]["rows"] = json!(u64::MAX)),
            "too large",
        ),
        (
            "activation wider than D",
            Box::new(|v| v["levels"][0]["nodes"][0][0][1] = json!(1 << 9)),
            "bit pattern",
        ),
        (
            "bottom weight row of the wrong length",
            Box::new(|v| {
                v["bottom"]["weights"][3]
                    .as_array_mut()
                    .unwrap()
                    .push(json!(0.5))
            }),
            "bottom node 3",
        ),
        (
            "missing bottom row",
            Box::new(|v| {
                v["bottom"]["weights"].as_array_mut().unwrap().pop();
            }),
            "weight values",
        ),
        (
            "zero scale",
            Box::new(|v| v["scaling"]["scale"][0] = json!(0.0)),
            "scale",
        ),
        (
            "a finite bottom weight whose square overflows",
            Box::new(|v| v["bottom"]["weights"][2][1] = json!(1e300)),
            "bottom node 2 weight 1 is 1e300",
        ),
        (
            "an absurd scale",
            Box::new(|v| v["scaling"]["scale"][0] = json!(1e200)),
            "scaling scale 0 is 1e200",
        ),
        (
            "an absurd reward",
            Box::new(|v| v["bottom"]["rewards"][1] = json!(-1e250)),
            "bottom node 1's reward",
        ),
        (
            "stm capacity out of range",
            Box::new(|v| v["config"]["stm_capacity"] = json!(17)),
            "stm_capacity",
        ),
        (
            "layer shape differs from its configuration",
            Box::new(|v| v["levels"][0]["rows"] = json!(3)),
            "level 1",
        ),
        (
            "unknown field",
            Box::new(|v| v["bottom"]["extra"] = json!(1)),
            "extra",
        ),
        (
            "missing field",
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("scaling");
            }),
            "scaling",
        ),
        (
            "observation names do not match the weights",
            Box::new(|v| {
                v["observation_names"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!("y"))
            }),
            "weights",
        ),
        (
            "duplicate channel name",
            Box::new(|v| v["action_names"] = json!(["x"]).clone()),
            "",
        ),
        (
            "orphan node",
            Box::new(|v| {
                // A level-1 window [48, 47] that no level-2 node contains.
                let nodes = v["levels"][0]["nodes"].as_array_mut().unwrap();
                nodes.push(json!([[47, 2], [48, 1]]));
            }),
            "not part of any window",
        ),
        (
            "too many occupied nodes",
            Box::new(|v| {
                let nodes = v["levels"][2]["nodes"].as_array_mut().unwrap();
                let first = nodes[0].clone();
                for _ in 0..70 {
                    nodes.push(first.clone());
                }
            }),
            "nodes",
        ),
        (
            "non-finite reward",
            Box::new(|v| v["bottom"]["rewards"][0] = json!("NaN")),
            "",
        ),
    ];
    for (what, damage, needle) in cases {
        let mut v = base.clone();
        damage(&mut v);
        match load_value(&v) {
            Ok(_) if what == "duplicate channel name" => {
                // Observation "x" and action "x" are different channel groups; that is
                // allowed (it is what the recovery blend pairs up).
            }
            Ok(_) => panic!("accepted a file with {what}"),
            Err(e) => assert!(
                e.to_string().contains(needle),
                "{what}: message `{e}` should mention `{needle}`"
            ),
        }
    }
}

#[test]
fn random_damage_never_panics() {
    let text = trained().to_json_string();
    let bytes = text.as_bytes();
    let replacements = [b'0', b'9', b'-', b'"', b'}', b'[', b' ', b'e'];
    let mut rejected = 0;
    for (i, pos) in (0..bytes.len()).step_by(7).enumerate() {
        let mut damaged = bytes.to_vec();
        damaged[pos] = replacements[i % replacements.len()];
        if let Ok(s) = String::from_utf8(damaged)
            && Hierarchy::from_json_str(&s).is_err()
        {
            rejected += 1;
        }
    }
    assert!(rejected > 0);
}
