//! What a trial records, one row per control period: the rows the runners write, the
//! metrics measure and the reports draw.

use hsome_core::readable;

/// A trace's time as its CSV writes it: to the nanosecond, in the shortest form that reads
/// back to that value (`0.02`). MuJoCo sums its timestep into the simulated time, which
/// carries rounding far below a nanosecond (`0.020000000000000004`).
pub(crate) fn time_text(time: f64) -> String {
    readable((time * 1e9).round() / 1e9)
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
