//! What a tapping trial records, one row per control period: the rows the runner writes,
//! the metrics measure and the report draws.

use serde::Serialize;

/// One control period of a reproduction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceRow {
    pub time: f64,
    /// The decision whose command is in force.
    pub decision: usize,
    /// What HSOME observed when it took that decision (with sensor noise).
    pub observation: Vec<f64>,
    pub command: [f64; 5],
    pub joints: [f64; 5],
    pub fingertip: f64,
    pub skin: f64,
    pub fingertip_position: [f64; 3],
    /// The producer's arm touched something other than the skin (`stray` in the trace).
    pub stray_contact: bool,
    pub node: usize,
    pub im: f64,
    pub hm: f64,
    pub dr: f64,
    pub ap: f64,
    /// The highest HM of any other candidate: the margin by which history chose the winner.
    pub hm_runner_up: f64,
    /// Winning node per level after the decision (-1 where a level has none yet).
    pub level_winners: Vec<i64>,
}
