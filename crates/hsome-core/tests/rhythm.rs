//! Endogenous rhythmic mode (paper III-F): the input chooses a pattern at the start of each
//! period, the memory carries the rest of the period, and the STM is reset between periods.
#![allow(clippy::unwrap_used)]

use hsome_core::{
    Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall, RecallConfig, ReprimeEntry,
    SelectionWeights, TrainingSet,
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

/// One reproduction whose input switches from pattern `from`'s signal to pattern `to`'s at
/// step `at` and then holds it; returns each step's (period step, command).
fn switch(
    h: &Hierarchy,
    threshold: Option<f64>,
    entry: ReprimeEntry,
    from: usize,
    to: usize,
    at: usize,
) -> Vec<(usize, [f64; 2])> {
    let weights = SelectionWeights::new(0.01, 0.99, 0.0).unwrap();
    let cfg = RecallConfig {
        period: Some(PERIOD),
        reprime_threshold: threshold,
        reprime_entry: entry,
        ..RecallConfig::new(weights)
    };
    let mut recall = Recall::new(h, cfg).unwrap();
    (0..2 * PERIOD)
        .map(|t| {
            let signal = SIGNALS[if t < at { from } else { to }];
            let view = recall.step(&[signal]).unwrap();
            (
                view.period_step,
                [view.command[0].round(), view.command[1].round()],
            )
        })
        .collect()
}

#[test]
fn a_new_input_re_primes_the_period_at_once() {
    let h = hierarchy();
    let p = patterns();
    let (from, to, at) = (0, 2, 3);
    let got = switch(&h, Some(0.5), ReprimeEntry::Start, from, to, at);
    // The first pattern until the switch, then the second from its first step, for a whole
    // period counted from the switch.
    for (t, &(period_step, command)) in got.iter().enumerate() {
        let (want_step, want) = if t < at {
            (t, p[from][t])
        } else {
            ((t - at) % PERIOD, p[to][(t - at) % PERIOD])
        };
        assert_eq!((period_step, command), (want_step, want), "step {t}");
    }
}

#[test]
fn a_new_input_re_primes_at_the_same_phase_when_asked() {
    let h = hierarchy();
    let p = patterns();
    for at in 1..PERIOD {
        let (from, to) = (0, 2);
        let got = switch(&h, Some(0.5), ReprimeEntry::Phase, from, to, at);
        // The first pattern until the switch, then the second from the step the period had
        // reached; the periods keep their boundaries.
        for (t, &(period_step, command)) in got.iter().enumerate() {
            let want = if t < at {
                p[from][t]
            } else {
                p[to][t % PERIOD]
            };
            assert_eq!(
                (period_step, command),
                (t % PERIOD, want),
                "switch at {at}, step {t}"
            );
        }
    }
}

#[test]
fn without_re_priming_the_period_ends_first_and_small_changes_never_re_prime() {
    let h = hierarchy();
    let p = patterns();
    let (from, to, at) = (0, 2, 3);
    // The signal moves by 2; a threshold of 2.5 ignores it, as no threshold does.
    for (threshold, entry) in [
        (None, ReprimeEntry::Start),
        (Some(2.5), ReprimeEntry::Start),
        (Some(2.5), ReprimeEntry::Phase),
    ] {
        let got = switch(&h, threshold, entry, from, to, at);
        for (t, &(period_step, command)) in got.iter().enumerate() {
            let want = if t < PERIOD {
                p[from][t]
            } else {
                p[to][t - PERIOD]
            };
            assert_eq!(
                (period_step, command),
                (t % PERIOD, want),
                "step {t}, threshold {threshold:?}"
            );
        }
    }
}

#[test]
fn re_priming_needs_a_period_and_a_positive_threshold() {
    let h = hierarchy();
    let weights = SelectionWeights::new(0.01, 0.99, 0.0).unwrap();
    for (period, threshold) in [
        (None, Some(1.0)),
        (Some(PERIOD), Some(0.0)),
        (Some(PERIOD), Some(f64::NAN)),
    ] {
        let cfg = RecallConfig {
            period,
            reprime_threshold: threshold,
            ..RecallConfig::new(weights)
        };
        assert!(Recall::new(&h, cfg).is_err(), "{period:?} {threshold:?}");
    }
}
