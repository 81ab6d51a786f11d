//! Configuration and input errors: typed, with messages that say what to change.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, HsomeError, LayerShape, Recall, RecallConfig,
    RewardScope, Sample, SelectionWeights, TrainingSet,
};

fn small_set() -> TrainingSet {
    set(vec![demo(0, &actions_through(&[0, 1, 2, 1, 0]))])
}

#[test]
fn stm_capacity_must_be_1_to_16() {
    for d in [0, 17, 100] {
        let err = Hierarchy::train(&config(d, 4), &small_set()).unwrap_err();
        assert!(
            matches!(err, HsomeError::Config { ref field, .. } if field == "stm_capacity"),
            "{err}"
        );
        assert!(err.to_string().contains("between 1 and 16"), "{err}");
    }
}

#[test]
fn selection_weights_are_validated() {
    assert!(SelectionWeights::new(0.1, 0.9, 0.0).is_ok());
    assert!(SelectionWeights::new(0.45, 0.495, 0.055).is_ok());
    assert!(SelectionWeights::new(0.3, 0.3, 0.4 + 5e-7).is_ok());
    let err = SelectionWeights::new(0.5, 0.6, 0.0).unwrap_err();
    assert!(err.to_string().contains("sum to 1"), "{err}");
    let err = SelectionWeights::new(-0.1, 1.1, 0.0).unwrap_err();
    assert!(
        matches!(err, HsomeError::Config { ref field, .. } if field == "weights.lambda"),
        "{err}"
    );
    assert!(SelectionWeights::new(0.5, 0.5, f64::NAN).is_err());
    assert!(SelectionWeights::new(0.3, 0.3, 0.3).is_err());
}

#[test]
fn recall_settings_are_validated() {
    let h = Hierarchy::train(&config(2, 4), &small_set()).unwrap();
    let w = SelectionWeights::new(0.1, 0.9, 0.0).unwrap();
    for (cfg, wrong) in [
        (
            RecallConfig {
                recovery: 1.5,
                ..RecallConfig::new(w)
            },
            "recovery",
        ),
        (
            RecallConfig {
                recovery: -0.1,
                ..RecallConfig::new(w)
            },
            "recovery",
        ),
        (
            RecallConfig {
                period: Some(0),
                ..RecallConfig::new(w)
            },
            "period",
        ),
        (
            RecallConfig {
                reprime_threshold: Some(0.5),
                ..RecallConfig::new(w)
            },
            "reprime_threshold",
        ),
        (
            RecallConfig {
                reward: RewardScope::Successors { radius: f64::NAN },
                ..RecallConfig::new(w)
            },
            "connection_radius",
        ),
    ] {
        let err = Recall::new(&h, cfg).unwrap_err();
        assert!(
            matches!(err, HsomeError::Config { ref field, .. } if field == wrong),
            "{wrong}: {err}"
        );
        assert!(cfg.check().is_err());
    }
}

#[test]
fn a_layer_too_small_names_the_layer_and_the_nodes_needed() {
    // 12 steps, D = 2, no repeated window: level 1 needs 6 nodes, level 2 needs 3.
    let obs: Vec<i64> = (0..12).collect();
    let set = set(vec![demo(0, &actions_through(&obs))]);
    let mut c = config(2, 5);
    c.layers = vec![
        LayerShape { rows: 2, cols: 2 },
        LayerShape { rows: 1, cols: 1 },
        LayerShape { rows: 1, cols: 1 },
        LayerShape { rows: 1, cols: 1 },
    ];
    let err = Hierarchy::train(&c, &set).unwrap_err();
    match &err {
        HsomeError::LayerTooSmall {
            level,
            needed,
            capacity,
            ..
        } => {
            assert_eq!((*level, *needed, *capacity), (1, 6, 4));
        }
        other => panic!("unexpected {other}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("level 1") && msg.contains("needs 6 nodes"),
        "{msg}"
    );
    c.layers[0] = LayerShape { rows: 2, cols: 3 };
    let err = Hierarchy::train(&c, &set).unwrap_err();
    assert!(
        err.to_string().contains("level 2") && err.to_string().contains("needs 3"),
        "{err}"
    );
    c.layers[1] = LayerShape { rows: 1, cols: 3 };
    c.layers[2] = LayerShape { rows: 1, cols: 2 };
    assert!(Hierarchy::train(&c, &set).is_ok());
}

#[test]
fn demonstration_too_long_for_an_explicit_height() {
    let obs: Vec<i64> = (0..9).collect();
    let mut c = config(2, 4);
    c.height = Some(4);
    c.layers.truncate(3);
    let err = Hierarchy::train(&c, &set(vec![demo(0, &actions_through(&obs))])).unwrap_err();
    assert!(err.to_string().contains("at most 8 steps"), "{err}");
    // With D = 1 no height helps: the advice names the STM's capacity, height set or not.
    for height in [Some(4), None] {
        let mut c = config(1, 4);
        c.height = height;
        c.layers.truncate(3);
        let err = Hierarchy::train(&c, &set(vec![demo(0, &actions_through(&obs))])).unwrap_err();
        assert!(
            matches!(err, HsomeError::Config { ref field, .. } if field == "stm_capacity"),
            "{height:?}: {err}"
        );
        assert!(!err.to_string().contains("raise the height"), "{err}");
    }
}

#[test]
fn bad_demonstrations_name_demo_and_step() {
    let names = || (vec!["x".to_string()], vec!["dx".to_string()]);
    let good = demo(0, &[1, 0]);
    let (o, a) = names();
    let err = TrainingSet::new(o, a, vec![good.clone(), Demonstration::default()]).unwrap_err();
    assert!(err.to_string().contains("demonstration 1") && err.to_string().contains("empty"));

    let mut bad = good.clone();
    bad.samples.push(Sample {
        observation: vec![1.0, 2.0],
        action: vec![0.0],
        reward: 0.0,
    });
    let (o, a) = names();
    let err = TrainingSet::new(o, a, vec![bad]).unwrap_err();
    assert!(err.to_string().contains("demonstration 0, step 2"), "{err}");

    let mut bad = good.clone();
    bad.samples[1].action[0] = f64::INFINITY;
    let (o, a) = names();
    let err = TrainingSet::new(o, a, vec![good.clone(), bad]).unwrap_err();
    assert!(
        err.to_string().contains("demonstration 1, step 1") && err.to_string().contains("dx"),
        "{err}"
    );

    let mut bad = good.clone();
    bad.samples[0].reward = f64::NAN;
    let (o, a) = names();
    assert!(TrainingSet::new(o, a, vec![bad]).is_err());

    let (_, a) = names();
    assert!(TrainingSet::new(vec!["x".into(), "x".into()], a, vec![good.clone()]).is_err());
    let (o, a) = names();
    assert!(TrainingSet::new(o, a, vec![]).is_err());
}

#[test]
fn bad_observations_during_recall_are_errors() {
    let h = Hierarchy::train(&config(2, 4), &small_set()).unwrap();
    let mut recall = Recall::new(&h, weights(0.1, 0.9, 0.0)).unwrap();
    assert!(matches!(
        recall.step(&[1.0, 2.0]),
        Err(HsomeError::Observation { step: 0, .. })
    ));
    assert!(recall.step(&[f64::NAN]).is_err());
    recall.step(&[0.0]).unwrap();
    assert!(matches!(
        recall.step(&[]),
        Err(HsomeError::Observation { step: 1, .. })
    ));
    // Finite, but its squared distance would overflow and every match be NaN.
    let err = recall.step(&[1e300]).unwrap_err();
    assert!(err.to_string().contains("1e300"), "{err}");
}

#[test]
fn config_parses_from_json_with_defaults() {
    let c: HierarchyConfig =
        serde_json::from_str(r#"{"layers": [{"rows": 2, "cols": 2}]}"#).unwrap();
    assert_eq!(c.stm_capacity, 4);
    assert!(serde_json::from_str::<HierarchyConfig>(r#"{"layers": [], "typo": 1}"#).is_err());
}
