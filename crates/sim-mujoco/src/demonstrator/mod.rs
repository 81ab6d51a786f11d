//! Scripted demonstrators that record the training data of the paper's experiments.

pub mod swimming;
pub mod tapping;

pub use swimming::{ClearGrid, Spread, SwimChunk, SwimRecording, SwimStep, SwimTeacher, Typical};
pub use tapping::{TapDemonstration, TapRecord, TapRewards, TapTeacher};
