//! What a swim records, one row per control period: the rows the runner writes, the metrics
//! measure and the report draws.

use serde::Serialize;

/// One control period of a swim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwimRow {
    pub time: f64,
    /// Every observation channel of the world (`[world] observation`).
    pub observation: Vec<f64>,
    pub command: [f64; 10],
    pub joints: [f64; 10],
    pub head: [f64; 3],
    /// The root joints (`sim_mujoco::salamander::ROOT_JOINTS`): with `joints`, the whole
    /// pose.
    pub root: [f64; 6],
    /// The eyes' readings (left, right), m; 0.7 sees nothing.
    pub eyes: [f64; 2],
    pub touching_wall: bool,
    /// HSOME's winning bottom node and its selection terms (`None` for the CPG).
    pub decision: Option<Decision>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decision {
    pub node: usize,
    pub period_step: usize,
    /// The input re-primed the period at this step (`[reproduction] reprime_threshold`).
    pub reprimed: bool,
    pub im: f64,
    pub hm: f64,
    pub ap: f64,
}
