//! The LASA task in one place: what HSOME is taught from a demonstration, what the point
//! observes, where a reproduction starts and when it ends, and what counts as a success.
//!
//! A demonstration becomes a training sequence of every `decide_every`-th sample and the
//! last: the observation there (the position, and with `position_and_velocity` the data's
//! velocity), the action that reaches the next kept sample (the displacement over its
//! duration, a velocity), and the paper's reward, 1.0 on the last sample only (III-D3): the
//! goal. The last sample's action is zero: at the goal the point stops.

use anyhow::Result;
use hsome_core::Demonstration;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_mujoco::Channel;
use sim_mujoco::planar::Observation;

use super::data::{MULTI_MODELS, Recorded, SINGLE_SHAPES};
use super::plan::LasaPlan;
use crate::runner::seeds::{Stream, derive};

/// Every demonstration of the dataset ends at the origin.
pub(crate) const GOAL: [f64; 2] = [0.0, 0.0];

/// What the point observes each decision (`[world] observation`).
pub(crate) fn observation(plan: &LasaPlan) -> &'static [Channel] {
    plan.observation.channels()
}

/// The samples a training sequence keeps: every `every`-th, and the last.
pub(crate) fn kept(samples: usize, every: usize) -> Vec<usize> {
    let mut kept: Vec<usize> = (0..samples).step_by(every.max(1)).collect();
    if kept.last() != Some(&(samples - 1)) {
        kept.push(samples - 1);
    }
    kept
}

/// A demonstration as HSOME is taught it.
pub(crate) fn teach(demo: &Recorded, plan: &LasaPlan) -> Result<Demonstration> {
    let p = &demo.positions;
    let kept = kept(p.len(), plan.decide_every);
    let velocity = |i: usize| -> [f64; 2] {
        match p.get(i + 1) {
            Some(next) => [(next[0] - p[i][0]) / demo.dt, (next[1] - p[i][1]) / demo.dt],
            None => [0.0, 0.0],
        }
    };
    let mut observations = Vec::with_capacity(kept.len());
    let mut actions = Vec::with_capacity(kept.len());
    for (k, &i) in kept.iter().enumerate() {
        let mut o = vec![p[i][0], p[i][1]];
        if plan.observation == Observation::PositionAndVelocity {
            o.extend(velocity(i));
        }
        observations.push(o);
        actions.push(match kept.get(k + 1) {
            Some(&j) => {
                let span = (j - i) as f64 * demo.dt;
                vec![(p[j][0] - p[i][0]) / span, (p[j][1] - p[i][1]) / span]
            }
            None => vec![0.0, 0.0],
        });
    }
    Ok(Demonstration::with_final_reward(observations, actions)?)
}

/// Where fold `fold` of shape `shape` starts: the held-out demonstration's first position,
/// moved `plan.start_offset` in a direction drawn from the seed, the shape's place in the
/// dataset and the fold (the same for every method, and for a run of fewer shapes).
pub(crate) fn start(
    plan: &LasaPlan,
    seed: u64,
    shape: &str,
    fold: usize,
    held_out: &Recorded,
) -> [f64; 2] {
    let [x, y] = held_out.positions[0];
    if plan.start_offset == 0.0 {
        return [x, y];
    }
    let place = SINGLE_SHAPES
        .iter()
        .chain(&MULTI_MODELS)
        .position(|s| *s == shape)
        .unwrap_or(0);
    let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, Stream::LasaStart, place * 1000 + fold));
    let angle = rng.random_range(0.0..std::f64::consts::TAU);
    [
        x + plan.start_offset * angle.cos(),
        y + plan.start_offset * angle.sin(),
    ]
}

/// A reproduction lasts as long as the held-out demonstration: as many samples, at its
/// sampling period.
pub(crate) fn samples(held_out: &Recorded) -> usize {
    held_out.positions.len()
}

/// A reproduction succeeds when it ends within `criteria.goal_tolerance` of the goal
/// (`metrics::Scores::reached`); the run meets its criteria when HSOME's do in at least
/// `criteria.min_success` folds.
pub(crate) fn criteria_met(plan: &LasaPlan, hsome_reached: usize) -> bool {
    hsome_reached >= plan.criteria.min_success
}
