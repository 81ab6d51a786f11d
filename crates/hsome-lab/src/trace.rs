//! What a trial records, one row per control period: the rows the runners write, the
//! metrics measure and the reports draw.

use hsome_core::readable;
use serde::Serialize;

/// A trace's time as its CSV writes it: to the nanosecond, in the shortest form that reads
/// back to that value (`0.02`). MuJoCo sums its timestep into the simulated time, which
/// carries rounding far below a nanosecond (`0.020000000000000004`).
pub(crate) fn time_text(time: f64) -> String {
    readable((time * 1e9).round() / 1e9)
}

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

#[cfg(test)]
mod tests {
    use super::time_text;

    #[test]
    fn times_are_written_to_the_nanosecond_and_numbers_in_shortest_form() {
        assert_eq!(time_text(0.020000000000000004), "0.02");
        assert_eq!(time_text(11.300000000000443), "11.3");
        assert_eq!(time_text(0.0), "0");
        assert_eq!(hsome_core::readable(2.27e-220), "2.27e-220");
        assert_eq!(hsome_core::readable(0.125), "0.125");
    }
}
