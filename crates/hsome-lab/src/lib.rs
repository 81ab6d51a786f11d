//! The paper's experiments on MuJoCo: scenario files, trials, metrics, run folders, reports.

pub mod bench;
pub mod config_file;
pub mod demo_csv;
pub mod experiment;
pub mod metrics;
pub mod plots;
pub mod run_folder;
pub mod scenario;
pub mod sweep;
pub mod tools;
