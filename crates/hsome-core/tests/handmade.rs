//! A hierarchy written by hand as JSON, small enough that every IM, HM, DR and AP value of a
//! reproduction can be worked out on paper (docs/training.md §5 and docs/algorithm.md §6).
#![allow(clippy::unwrap_used)]

use hsome_core::{Hierarchy, HistoricalMatch, Recall, RecallConfig, SelectionWeights};

/// D = 2; bottom 1x3 with nodes 0 and 1 at the same observation 0.5 and node 2 at 0.9;
/// one demonstration 0, 2, 1 with reward 1 at node 2. Level 1: N0 = [0, 2] (element 0 in
/// bit 0, element 1 in bit 1) and the partial N1 = [1] (top bit); level 2: T = [N0, N1].
const FILE: &str = r#"{
  "format_version": 1,
  "config": {
    "stm_capacity": 2,
    "bottom": { "rows": 1, "cols": 3 },
    "layers": [ { "rows": 1, "cols": 2 }, { "rows": 1, "cols": 1 } ],
    "discount": 0.5
  },
  "observation_names": ["x"],
  "action_names": ["dx"],
  "scaling": { "offset": [0, 0, 0], "scale": [1, 1, 1] },
  "bottom": {
    "rows": 1, "cols": 3,
    "weights": [[0.5, 0.25, 0], [0.5, 0.75, 0], [0.9, 0.125, 1]],
    "rewards": [0, 1, 0]
  },
  "levels": [
    { "rows": 1, "cols": 2, "nodes": [ [[0, 1], [2, 2]], [[1, 2]] ] },
    { "rows": 1, "cols": 1, "nodes": [ [[0, 1], [1, 2]] ] }
  ]
}"#;

fn recall(h: &Hierarchy, reading: HistoricalMatch, lambda: f64, psi: f64, phi: f64) -> Recall<'_> {
    Recall::new(
        h,
        RecallConfig {
            historical_match: reading,
            ..RecallConfig::new(SelectionWeights::new(lambda, psi, phi).unwrap())
        },
    )
    .unwrap()
}

#[test]
fn the_file_decodes_to_the_intended_windows_and_values() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    assert_eq!(h.height(), 3);
    assert_eq!(h.node_window(1, 0), &[0, 2]);
    assert_eq!(h.node_window(1, 1), &[1]);
    assert_eq!(h.node_window(2, 0), &[0, 1]);
    assert_eq!(h.occupied(), &[0, 1, 2]);
    // Sequence 0, 2, 1 with rewards r = (0, 0, 1) for nodes (0, 2, 1), gamma = 0.5:
    // V(1) = 1, V(2) = 0.5, V(0) = 0.25; DR min-max scaled.
    assert_eq!(h.expected_return(1), 1.0);
    assert_eq!(h.expected_return(2), 0.5);
    assert_eq!(h.expected_return(0), 0.25);
    assert_eq!(h.discounted_reward(0), 0.0);
    assert!((h.discounted_reward(2) - 1.0 / 3.0).abs() < 1e-15);
    assert_eq!(h.discounted_reward(1), 1.0);
    assert_eq!(h.node_action(2), &[0.125]);
}

#[test]
fn every_term_follows_the_definitions_with_the_span_reading() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    let mut r = recall(&h, HistoricalMatch::Span, 0.2, 0.5, 0.3);
    // Span weights D^(l-1): 1 at level 1, 2 at level 2; a chain that agrees everywhere sums
    // to D * (1 + 2) = 6.
    // Step 0, x = 0.5: IM 1, 1, 0. All p = 0: H_2(T) = 2 * (1 + 0) = 2 and T predicts N0;
    // H_1(N0) = 1 * (1 + 0) + 2 = 3 -> HM_0 = 3/6; N1 is predicted by nothing:
    // H_1(N1) = 1 -> HM_1 = 1/6; nothing predicts node 2.
    r.step(&[0.5]).unwrap();
    let v = r.last_step().unwrap();
    assert_eq!(r.input_match(), &[1.0, 1.0, 0.0]);
    assert_eq!(r.historical_match(), &[0.5, 1.0 / 6.0, 0.0]);
    // AP = 0.2 + 0.25, 0.2 + 0.5/6 + 0.3, 0.3/3: node 1 wins on reward.
    assert_eq!(v.winner, 1);
    assert_eq!(v.level_winners, &[Some(1), None, None]);

    // Step 1, x = 0.9: IM 0, 0, 1. Live level-1 window [1]: N0 = [0, 2] agrees nowhere,
    // H_1(N0) = 1 * (1 + 0) + 2 = 3 and predicts node 2 -> HM_2 = 3/6.
    r.step(&[0.9]).unwrap();
    let v = r.last_step().unwrap();
    assert_eq!(r.historical_match(), &[0.0, 0.0, 0.5]);
    assert_eq!(v.winner, 2);
    // The level-1 window [1, 2] agrees in one element with N0 = [0, 2] and with N1 = [1];
    // T expects N0 here, so N0 wins the tie.
    assert_eq!(v.level_winners, &[Some(2), Some(0), None]);
}

#[test]
fn a_tie_between_windows_goes_to_the_node_the_level_above_expects() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    let mut r = recall(&h, HistoricalMatch::Span, 0.5, 0.5, 0.0);
    let winners: Vec<usize> = [0.5, 0.9, 0.5, 0.9]
        .iter()
        .map(|&x| r.step(&[x]).unwrap().winner)
        .collect();
    // [0, 2] is N0; then T expects N1, which predicts node 1 (HM 5/6 against node 0's 1/6).
    assert_eq!(winners, [0, 2, 1, 2]);
    // [1, 2] agrees in one element with N0 and with N1: T expects N1 at its second
    // position, so N1 wins although N0 has the lower index; T = [N0, N1] completes.
    assert_eq!(
        r.last_step().unwrap().level_winners,
        &[Some(2), Some(1), Some(0)]
    );
}

#[test]
fn a_window_that_agrees_with_no_stored_window_activates_no_node() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    // Input only: x = 0.5 wins node 0 (tie with node 1, lowest index), x = 0.9 node 2.
    let mut r = recall(&h, HistoricalMatch::Span, 1.0, 0.0, 0.0);
    for x in [0.5, 0.9, 0.9, 0.5] {
        r.step(&[x]).unwrap();
    }
    // [0, 2] is N0; [2, 0] agrees with neither N0 = [0, 2] nor N1 = [1]: no level-1 node
    // wins (not node 0, a context that never happened). T = [N0, N1] agrees in its first
    // element with [N0, none], so it still wins the top.
    assert_eq!(
        r.last_step().unwrap().level_winners,
        &[Some(0), None, Some(0)]
    );
    // The next step sees a level-2 window with one unrecognised element.
    r.step(&[0.5]).unwrap();
    assert!(r.historical_match().iter().all(|v| (0.0..=1.0).contains(v)));
}

#[test]
fn every_term_follows_the_definitions_with_the_window_reading() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    let mut r = recall(&h, HistoricalMatch::Window, 0.2, 0.5, 0.3);
    // Step 0, x = 0.5: distances 0, 0, 0.4 -> IM 1, 1, 0. All p = 0: T predicts N0
    // (H = 1), N0 predicts node 0 -> HM_0 = 1; N1 is predicted by nothing -> H = 1/2,
    // predicts node 1 -> HM_1 = 0.5; nothing predicts node 2 -> 0.
    r.step(&[0.5]).unwrap();
    let v = r.last_step().unwrap();
    assert_eq!(r.input_match(), &[1.0, 1.0, 0.0]);
    assert_eq!(r.historical_match(), &[1.0, 0.5, 0.0]);
    let ap: Vec<f64> = (0..3)
        .map(|j| {
            0.2 * r.input_match()[j]
                + 0.5 * r.historical_match()[j]
                + 0.3 * r.discounted_reward()[j]
        })
        .collect();
    assert_eq!(r.activation_potential(), ap.as_slice());
    // AP = 0.7, 0.75, 0.1: node 1 wins on reward despite the history.
    assert_eq!(v.winner, 1);
    assert_eq!(v.command, &[0.75]);
    assert_eq!(v.level_winners, &[Some(1), None, None]);

    // Step 1, x = 0.9: IM 0, 0, 1. p_1 = 1 with live [1]: m_1(N0) = 0, m_1(N1) = 1; T
    // (p_2 = 0) still predicts N0: H_1(N0) = 1/2, H_1(N1) = 1/2. Element 1 of N0 is node
    // 2 -> HM_2 = 0.5; N1 has no element 1.
    r.step(&[0.9]).unwrap();
    let v = r.last_step().unwrap();
    assert_eq!(r.input_match(), &[0.0, 0.0, 1.0]);
    assert_eq!(r.historical_match(), &[0.0, 0.0, 0.5]);
    assert_eq!(v.winner, 2);
    // The level-1 window [1, 2] completes: N0 = [0, 2] matches 1 element, N1 = [1] matches
    // 1 element -> tie -> T (p_2 = 0) expects N0.
    assert_eq!(v.level_winners, &[Some(2), Some(0), None]);
}

#[test]
fn ties_go_to_the_lowest_index() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    // Input only: nodes 0 and 1 have the same observation.
    assert_eq!(
        recall(&h, HistoricalMatch::Window, 1.0, 0.0, 0.0)
            .step(&[0.5])
            .unwrap()
            .winner,
        0
    );
    // Step 1 with lambda = psi = 0.5 after following the history to node 0:
    // AP_0 = 0.5 * 1 + 0.5 * 0, AP_1 = 0.5 * 1 + 0.5 * 0, AP_2 = 0.5 * 0 + 0.5 * 1: all 0.5.
    let mut r = recall(&h, HistoricalMatch::Window, 0.5, 0.5, 0.0);
    assert_eq!(r.step(&[0.5]).unwrap().winner, 0);
    r.step(&[0.5]).unwrap();
    let v = r.last_step().unwrap();
    assert_eq!(r.activation_potential(), &[0.5, 0.5, 0.5]);
    assert_eq!(v.winner, 0);
}

#[test]
fn reproduction_runs_on_past_the_encoded_sequence() {
    let h = Hierarchy::from_json_str(FILE).unwrap();
    for (reading, at_start) in [
        (HistoricalMatch::Span, [0.5, 1.0 / 6.0, 0.0]),
        (HistoricalMatch::Window, [1.0, 0.5, 0.0]),
        (HistoricalMatch::Capacity, [0.0, 0.0, 0.0]),
    ] {
        let mut r = recall(&h, reading, 0.1, 0.9, 0.0);
        for t in 0..50usize {
            r.step(&[if t % 3 == 0 { 0.5 } else { 0.9 }]).unwrap();
            let v = r.last_step().unwrap();
            for x in [
                v.input_match,
                v.historical_match,
                v.discounted_reward,
                v.activation_potential,
            ] {
                assert!((0.0..=1.0).contains(&x), "{reading} step {t}: {x}");
            }
            // Every D^(L-1) = 4 steps all windows are complete, so such a step sees the
            // hierarchy as at its start, where HM favours the start of the demonstration.
            if t % 4 == 0 {
                assert_eq!(r.historical_match(), &at_start, "{reading} step {t}");
            }
        }
    }
}
