//! The paper's experiments on MuJoCo: scenario files become checked plans, runners drive the
//! worlds, metrics measure the traces, reports write the run folders. `docs/architecture.md`
//! is the map.

pub mod bench;
pub mod demo_csv;
pub mod experiment;
pub(crate) mod metrics;
pub mod own_data;
pub mod plan;
pub(crate) mod report;
pub(crate) mod run_folder;
pub(crate) mod runner;
pub mod sweep;
pub(crate) mod trace;
pub mod tune;
