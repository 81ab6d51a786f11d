//! Scripted demonstrators that record the training data of the paper's experiments.

pub mod tapping;

pub use tapping::{TapDemonstration, TapRecord, TapTeacher};
