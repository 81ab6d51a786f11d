//! HSOME: the Hierarchical Self-Organizing Map-based Encoding of Pierris & Dahl, for robot
//! learning by demonstration. Pure Rust; no simulator, no file formats beyond serde JSON.
//!
//! The crate follows MuJoCo's model/data split:
//! - [`Hierarchy`] is the long-term memory (bottom SOM, sequence layers, reward values),
//!   built by [`Hierarchy::train`], immutable, `Send + Sync`, saved as versioned JSON;
//! - [`Recall`] is the short-term memory of one reproduction over a borrowed hierarchy,
//!   cheap to create and allocation-free per [`Recall::step`].
//!
//! The exact algorithm, with the paper's equation numbers and every definition this project
//! adds where the paper is silent, is in `docs/training.md` (training) and
//! `docs/algorithm.md` (reproduction).
//!
//! ```
//! use hsome_core::{Demonstration, Hierarchy, HierarchyConfig, LayerShape, Recall,
//!                  RecallConfig, SelectionWeights, TrainingSet};
//! # fn main() -> Result<(), hsome_core::HsomeError> {
//! // Observations 0 1 2 1 0 with actions +1 +1 -1 -1 0: observation 1 needs +1 the first
//! // time and -1 the second time, which only the memory can tell apart.
//! let obs = [0.0, 1.0, 2.0, 1.0, 0.0];
//! let act = [1.0, 1.0, -1.0, -1.0, 0.0];
//! let demo = Demonstration::with_final_reward(
//!     obs.iter().map(|&o| vec![o]).collect(),
//!     act.iter().map(|&a| vec![a]).collect(),
//! )?;
//! let set = TrainingSet::new(vec!["x".into()], vec!["dx".into()], vec![demo])?;
//! let mut config = HierarchyConfig::default();
//! config.bottom.rows = 4;
//! config.bottom.cols = 4;
//! config.bottom.steps = 5_000;
//! config.layers = vec![LayerShape { rows: 2, cols: 2 }; 4];
//! let hierarchy = Hierarchy::train(&config, &set)?;
//!
//! let weights = SelectionWeights::new(0.1, 0.9, 0.0)?;
//! let mut recall = Recall::new(&hierarchy, RecallConfig::new(weights))?;
//! let mut o = 0.0;
//! for &expected in &act {
//!     let a = recall.step(&[o])?.command[0].round();
//!     assert_eq!(a, expected);
//!     o += a;
//! }
//! # Ok(())
//! # }
//! ```

mod config;
mod demonstration;
mod diagnostics;
mod error;
mod hierarchy;
mod io;
pub mod range;
mod recall;
mod reward;
mod sequence;
mod som;
mod stm;

pub use config::{
    BottomConfig, ChannelWeights, DEFAULT_DISCOUNT, DEFAULT_STM_CAPACITY, HierarchyConfig,
    LayerShape, MAX_BOTTOM_STEPS, MAX_LAYER_NODES, Precision, Weighting,
};
pub use demonstration::{Demonstration, Sample, TrainingSet};
pub use diagnostics::{MapDiagnostics, diagnose};
pub use error::{HsomeError, readable};
pub use hierarchy::Hierarchy;
pub use io::FORMAT_VERSION;
pub use recall::{
    HistoricalMatch, MAX_PERIOD, MAX_REPRIME_THRESHOLD, Recall, RecallConfig, ReprimeEntry,
    RewardScope, SelectionWeights, StepView,
};
pub use som::{Decay, Neighbourhood, Schedule, Som, SomFloat, instruction_set};
pub use stm::{MAX_STM_CAPACITY, Stm};

#[cfg(test)]
mod send_sync {
    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn hierarchy_is_send_and_sync() {
        assert_send_sync::<crate::Hierarchy>();
        assert_send_sync::<crate::Recall<'static>>();
    }
}
