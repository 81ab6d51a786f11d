//! One shared model, one MjData per trial, trials on several threads (as rayon will run them).
#![allow(clippy::unwrap_used)]

use sim_mujoco::World;
use sim_mujoco::tapping::{TappingPose, TappingWorld, default_model_path};

#[test]
fn trials_on_threads_share_one_model_and_agree() {
    let world = TappingWorld::load(&default_model_path()).unwrap();
    let run = || {
        let mut t = world.trial(TappingPose::Retract);
        t.command(&TappingPose::Reach.joints()).unwrap();
        for _ in 0..50 {
            t.advance().unwrap();
        }
        t.observe()
    };
    let results: Vec<Vec<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..3).map(|_| s.spawn(run)).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // MuJoCo is deterministic: identical trials give bit-identical observations.
    assert!(results.windows(2).all(|w| w[0] == w[1]), "{results:?}");
    assert!(results[0][5] > 0.0);
}
