//! Endogenous rhythmic mode (paper III-F): the input chooses a pattern at the start of each
//! period, the memory carries the rest of the period, and the STM is reset between periods.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, SelectionWeights,
    TrainingSet,
};

const PERIOD: usize = 8;
const SIGNALS: [f64; 3] = [-1.0, 0.0, 1.0];

/// One full period of a two-joint oscillation per input signal. The third one holds the
/// same command several times (hidden states inside the period).
fn patterns() -> [[[f64; 2]; PERIOD]; 3] {
    [
        [
            [0., 0.],
            [1., 0.],
            [2., 1.],
            [1., 2.],
            [0., 2.],
            [-1., 1.],
            [-2., 0.],
            [-1., -1.],
        ],
        [
            [0., 1.],
            [0., 2.],
            [0., 3.],
            [0., 2.],
            [0., 1.],
            [0., 0.],
            [0., -1.],
            [0., 0.],
        ],
        [
            [2., 2.],
            [2., 2.],
            [1., 1.],
            [0., 0.],
            [0., 0.],
            [1., 1.],
            [2., 2.],
            [2., 2.],
        ],
    ]
}

fn hierarchy() -> Hierarchy {
    let demos = patterns()
        .iter()
        .zip(SIGNALS)
        .map(|(p, s)| {
            Demonstration::with_final_reward(
                vec![vec![s]; PERIOD],
                p.iter().map(|a| a.to_vec()).collect(),
            )
            .unwrap()
        })
        .collect();
    let set =
        TrainingSet::new(vec!["signal".into()], vec!["j0".into(), "j1".into()], demos).unwrap();
    let mut config = HierarchyConfig {
        layers: vec![LayerShape { rows: 5, cols: 5 }; 2],
        ..HierarchyConfig::default()
    };
    config.bottom.rows = 7;
    config.bottom.cols = 7;
    config.bottom.steps = 20_000;
    Hierarchy::train(&config, &set).unwrap()
}

/// Runs one period per entry of `choices`: the first step sees the chosen pattern's signal,
/// the others a signal of a different pattern. Returns the commands of each period.
fn run(h: &Hierarchy, period: Option<usize>, choices: &[usize]) -> Vec<Vec<[f64; 2]>> {
    let weights = SelectionWeights::new(0.01, 0.99, 0.0).unwrap();
    let cfg = RecallConfig {
        period,
        ..RecallConfig::new(weights)
    };
    let mut recall = Recall::new(h, cfg).unwrap();
    choices
        .iter()
        .map(|&k| {
            (0..PERIOD)
                .map(|t| {
                    let signal = if t == 0 {
                        SIGNALS[k]
                    } else {
                        SIGNALS[(k + 1 + t % 2) % 3]
                    };
                    let view = recall.step(&[signal]).unwrap();
                    if period.is_some() {
                        assert_eq!(view.period_step, t);
                    }
                    [view.command[0].round(), view.command[1].round()]
                })
                .collect()
        })
        .collect()
}

#[test]
fn each_period_reproduces_the_pattern_primed_by_its_first_input() {
    let h = hierarchy();
    let choices = [2, 0, 1, 1, 0, 2, 2, 1];
    let got = run(&h, Some(PERIOD), &choices);
    let patterns = patterns();
    for (i, (&k, period)) in choices.iter().zip(&got).enumerate() {
        assert_eq!(
            period.as_slice(),
            patterns[k].as_slice(),
            "period {i}, pattern {k}"
        );
    }
}

#[test]
fn without_period_resets_later_periods_are_not_primed() {
    let h = hierarchy();
    let choices = [2, 0, 1, 1, 0, 2, 2, 1];
    let got = run(&h, None, &choices);
    let patterns = patterns();
    let wrong = choices
        .iter()
        .zip(&got)
        .filter(|(k, period)| period.as_slice() != patterns[**k].as_slice())
        .count();
    assert!(
        wrong > 0,
        "without resets the stale memory must disturb some period"
    );
}
