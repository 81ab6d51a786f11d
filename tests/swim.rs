//! The paper's swimming result, held by CI: HSOME, trained on ten one-period CPG chunks,
//! swims the aquarium from the proximity difference alone, covering it like the CPG it
//! learned from and touching the walls far less than a controller that does not look.
//! Thresholds come from `scenarios/swim.toml`'s `[criteria]` (a regression floor: docs/results.md).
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
            "trials=3",
            "criteria.min_success=1",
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

    // The figures redraw from the folder's files alone (`hsome plot`), byte for byte; the
    // one bottom map is diagnosed against the ten chunks.
    let redraw = tempfile::tempdir().unwrap();
    let files = hsome_lab::replay::plot(&single.folder, Some(redraw.path()), false).unwrap();
    for stem in [
        "paths",
        "controllers",
        "joints",
        "clearance",
        "paths-all",
        "clearance-all",
        "som",
    ] {
        let name = format!("{stem}.svg");
        assert!(files.iter().any(|f| f.ends_with(&name)), "{files:?}");
        assert!(
            std::fs::read(single.folder.join(&name)).unwrap()
                == std::fs::read(redraw.path().join(&name)).unwrap(),
            "{name} redrawn differs from the run's"
        );
    }
    // The sheets of every start are a supplement: linked, not shown on the page.
    let report = single.text("report.md");
    assert!(
        report.contains("### Supplement") && report.contains("](paths-all.png)"),
        "{report}"
    );
    assert!(!report.contains("![Every start: "), "{report}");
    let som: serde_json::Value = serde_json::from_str(&single.text("som.json")).unwrap();
    assert_eq!(som["maps"][0]["map"], "hierarchy");
    assert!(single.summary["pool"][0][1].as_f64().unwrap() > 0.0);
    // Each chunk's start node is named, one per chunk, and is a node of the bottom map.
    let starts = r.summary["chunk_start_nodes"].as_array().unwrap();
    let nodes = r.summary["chunk_observations"].as_array().unwrap().len();
    assert_eq!(starts.len(), nodes);
    let bottom: serde_json::Value = serde_json::from_str(&r.text("hierarchy.json")).unwrap();
    let bottom_nodes = bottom["bottom"]["weights"].as_array().unwrap().len() as u64;
    assert!(
        starts.iter().all(|n| n.as_u64().unwrap() < bottom_nodes),
        "{starts:?}"
    );

    // What the eyes are for: a blind replay of the chunks touches the walls far more. Every
    // trial that counts as a success avoids the walls (the criteria include it); HSOME's
    // body keeps the CPG's rhythm (its spectrum's peak) in every trial.
    let trials = r.summary["per_trial"].as_array().unwrap();
    for t in trials {
        let per_minute = |c: &str| t[c]["contacts_per_minute"].as_f64().unwrap();
        let blind = per_minute("blind_clear").min(per_minute("blind_random"));
        if t["success"] == true {
            assert!(
                per_minute("hsome") <= r.criterion("contact_ratio") * blind,
                "HSOME {} vs blind {blind} contacts per minute",
                per_minute("hsome"),
            );
        }
        let tail = |c: &str| t[c]["joint_frequency"][5].as_f64().unwrap();
        assert!(
            (tail("hsome") - tail("baseline")).abs() < 0.05 * tail("baseline"),
            "{t}"
        );
    }
    // The avoidance criterion is not trivial: coverage, speed and never being stuck do not
    // need eyes. A blind replay of the chunks meets those three against the CPG in some
    // trial; only the contact criterion tells it from a swimmer that looks.
    let blind_covering = trials
        .iter()
        .flat_map(|t| ["blind_clear", "blind_random"].map(|who| (&t[who], &t["baseline"])))
        .filter(|(blind, cpg)| {
            let m = |x: &serde_json::Value, k: &str| x[k].as_f64().unwrap();
            m(blind, "coverage") >= r.criterion("coverage_ratio") * m(cpg, "coverage")
                && m(blind, "speed") >= r.criterion("speed_ratio") * m(cpg, "speed")
                && m(blind, "longest_stuck") <= r.criterion("max_stuck")
        })
        .count();
    assert!(blind_covering > 0, "{}", r.table);
}

/// Seed 23's four demonstration swims meet the walls on one side only: no chunk turns hard
/// to the other side, and HSOME is trapped in a corner there (docs/results.md). With the
/// scenario's `max_swims` the teacher swims on until its chunks reach both sides; with
/// four swims only it does not (the ablation that shows the check is what changes the
/// library).
#[test]
fn swims_that_meet_walls_on_one_side_go_on_until_the_chunks_turn_both_ways() {
    let sets = ["seed=23", "trials=1", "reproduction.duration=5"];
    let span = |r: &regressions::Run| {
        let o: Vec<f64> = r.summary["chunk_observations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let (lo, hi) = (
            o.iter().copied().fold(0.0, f64::min),
            o.iter().copied().fold(0.0, f64::max),
        );
        ((-lo).min(hi), (-lo).max(hi))
    };
    let four = [&sets[..], &["demonstrator.max_swims=4"]].concat();
    let (near, far) = span(&run("swim", &four, 2));
    assert!(
        near < 0.5 * far,
        "seed 23's four swims: {near} against {far}"
    );
    let (near, far) = span(&run("swim", &sets, 2));
    assert!(near >= 0.5 * far, "with max_swims: {near} against {far}");
}

/// Each chunk's initial proximity difference and its mean spine command (the turn it
/// commands), from the run's `demonstrations.csv`.
fn chunk_turns(r: &regressions::Run) -> Vec<(f64, f64)> {
    let set = hsome_lab::demo_csv::read(&r.folder.join("demonstrations.csv")).unwrap();
    let diff = set
        .observation_names()
        .iter()
        .position(|n| n == "proximity_diff")
        .unwrap();
    let spine: Vec<usize> = (1..=6)
        .map(|j| {
            let name = format!("spine_{j}");
            set.action_names().iter().position(|n| *n == name).unwrap()
        })
        .collect();
    set.demonstrations()
        .iter()
        .map(|demo| {
            let command = |a: &[f64]| spine.iter().map(|&k| a[k]).sum::<f64>() / 6.0;
            let turn = demo.samples.iter().map(|s| command(&s.action)).sum::<f64>();
            (demo.samples[0].observation[diff], turn / demo.len() as f64)
        })
        .collect()
}

/// Seed 204's four swims leave two chunks that start with a wall on the left and end in a
/// corner with it on the right, where the CPG turned back: chosen for a wall on the left,
/// they turn towards it, and HSOME brushes the corner
/// (docs/notebook/2026-12-17-wrong-way-chunks-one-sided.md). With `turns_away`,
/// the scenario's setting, which leaves out exactly such chunks, every chunk turns away from
/// the wall it starts by seeing, and so with `one_sided`, which leaves out every chunk whose
/// wall switches side; without either (the ablation) seed 204's library has such chunks.
#[test]
fn chunks_chosen_one_sided_or_turning_away_turn_away_from_the_wall_they_start_by_seeing() {
    // Chunks with an initial difference beyond `beyond` whose mean spine command has the
    // other sign.
    let wrong_way = |filters: &[&str], beyond: f64| {
        let mut sets = vec!["seed=204", "trials=1", "reproduction.duration=1"];
        sets.extend_from_slice(filters);
        let turns = chunk_turns(&run("swim", &sets, 2));
        assert_eq!(turns.len(), 10);
        turns
            .iter()
            .filter(|(d, turn)| d.abs() > beyond && d * turn < 0.0)
            .count()
    };
    // Clear water reads exactly 0, and its chunk swims straight; `one_sided` makes no
    // promise about a chunk that starts with a wall barely seen.
    let turns_away = [
        "demonstrator.one_sided=false",
        "demonstrator.turns_away=true",
    ];
    let one_sided = [
        "demonstrator.one_sided=true",
        "demonstrator.turns_away=false",
    ];
    let neither = [
        "demonstrator.one_sided=false",
        "demonstrator.turns_away=false",
    ];
    assert_eq!(wrong_way(&turns_away, 0.0), 0);
    assert_eq!(wrong_way(&one_sided, 0.02), 0);
    assert!(wrong_way(&neither, 0.02) >= 1);
}
