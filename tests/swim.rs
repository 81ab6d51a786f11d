//! The paper's swimming result, held by CI: HSOME, trained on ten one-period CPG chunks,
//! swims the aquarium from the proximity difference alone about as well as the CPG it
//! learned from. Thresholds come from `scenarios/swim.toml`'s `[criteria]`.
#![allow(clippy::unwrap_used)]

use regressions::run;

#[test]
fn hsome_swims_the_pool_like_the_cpg_and_a_single_layer_cannot_oscillate() {
    let r = run("swim", &[], 2);
    assert_eq!(r.summary["criteria_met"], true, "{}", r.table);

    // Ablation: a single SOM layer (the input match alone) picks the node nearest to the
    // current observation every step, so the body stops oscillating and the salamander drifts.
    let single = run(
        "swim",
        &[
            "reproduction.weights.lambda=1",
            "reproduction.weights.psi=0",
        ],
        2,
    );
    for (with, without) in r.summary["per_trial"]
        .as_array()
        .unwrap()
        .iter()
        .zip(single.summary["per_trial"].as_array().unwrap())
    {
        let cpg = with["baseline"]["tail_oscillation"].as_f64().unwrap();
        let hsome = with["hsome"]["tail_oscillation"].as_f64().unwrap();
        let alone = without["hsome"]["tail_oscillation"].as_f64().unwrap();
        assert!(
            hsome > 0.5 * cpg,
            "HSOME's tail oscillates {hsome:.3} rad vs the CPG's {cpg:.3}"
        );
        assert!(
            alone < 0.2 * cpg,
            "a single layer still oscillates: {alone:.3} rad vs the CPG's {cpg:.3}"
        );
    }
    assert_eq!(single.summary["criteria_met"], false, "{}", single.table);

    // What the eyes are for: the blind replay of the clear-water chunk swims into a wall and
    // stays there; HSOME, which looks, touches walls far less. And HSOME's body keeps the
    // CPG's rhythm (its spectrum's peak).
    for t in r.summary["per_trial"].as_array().unwrap() {
        let per_minute = |c: &str| t[c]["contacts_per_minute"].as_f64().unwrap();
        assert!(
            per_minute("hsome") * 5.0 < per_minute("blind_clear"),
            "HSOME {} vs blind {} contacts per minute",
            per_minute("hsome"),
            per_minute("blind_clear")
        );
        let tail = |c: &str| t[c]["joint_frequency"][5].as_f64().unwrap();
        assert!(
            (tail("hsome") - tail("baseline")).abs() < 0.05 * tail("baseline"),
            "{t}"
        );
    }
}
