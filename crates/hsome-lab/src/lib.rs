//! The paper's experiments on MuJoCo: scenario files become checked plans, runners drive the
//! worlds, metrics measure the traces, reports write the run folders. `docs/architecture.md`
//! is the map.

pub mod bench;
pub mod compare;
pub mod demo_csv;
pub mod env;
pub mod experiment;
#[cfg(test)]
mod fuzz;
pub(crate) mod input;
pub(crate) mod kind;
pub(crate) mod kinds;
pub(crate) mod output;
pub mod own_data;
pub mod plan;
pub(crate) mod plots;
pub(crate) mod provenance;
pub mod replay;
pub(crate) mod report;
pub(crate) mod run_folder;
pub(crate) mod runner;
pub mod shard;
pub(crate) mod stats;
pub mod sweep;
pub(crate) mod trace;
pub mod tune;
#[cfg(feature = "video")]
pub mod video;
#[cfg(feature = "viewer")]
pub mod view;

/// An error and its causes on one line, each said once. Many errors repeat their cause in
/// their own message (`cannot read x: No such file`, with the OS error as the cause); the
/// plain `{:#}` chain would print that cause twice.
pub fn error_text(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}
