//! `Recall::step` does not allocate: counted by an instrumented global allocator. This file
//! holds a single test so no other test allocates concurrently.
#![allow(clippy::unwrap_used)]

mod common;
use common::*;
use hsome_core::{Recall, RecallConfig, RewardScope, SelectionWeights};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn recall_steps_do_not_allocate() {
    let obs = [0, 1, 2, 3, 2, 1, 2, 3, 2, 1, 0, 1, 1, 1, 0];
    let h = train(
        2,
        6,
        vec![
            demo(0, &actions_through(&obs)),
            demo(5, &actions_through(&[5, 6, 7, 6])),
        ],
    );
    let w = SelectionWeights::new(0.2, 0.6, 0.2).unwrap();
    let cfg = |reward| RecallConfig {
        recovery: 0.3,
        period: Some(11),
        reward,
        ..RecallConfig::new(w)
    };
    let mut global = Recall::new(&h, cfg(RewardScope::Global)).unwrap();
    let mut successors = Recall::new(&h, cfg(RewardScope::Successors { radius: 0.3 })).unwrap();
    let inputs: Vec<[f64; 1]> = (0..200).map(|t| [((t * 7) % 9) as f64 - 1.0]).collect();
    let region = Region::new(GLOBAL);
    let mut checksum = 0usize;
    for (t, o) in inputs.iter().enumerate() {
        let recall = if t % 2 == 0 {
            &mut global
        } else {
            &mut successors
        };
        if t == 100 || t == 101 {
            recall.reset();
        }
        let v = recall.step(o).unwrap();
        checksum += v.winner + v.level_winners.iter().flatten().sum::<usize>();
        let again = recall.last_step().unwrap();
        checksum += again.winner + usize::from(again.activation_potential > 0.0);
        checksum += recall.discounted_reward().len();
    }
    let stats = region.change();
    assert!(checksum > 0);
    assert_eq!(
        (stats.allocations, stats.reallocations, stats.deallocations),
        (0, 0, 0),
        "recall steps touched the heap"
    );
}
