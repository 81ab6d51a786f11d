//! Helpers for writing MJCF text.

use std::fmt::Write as _;

/// Formats a number the way a person would write it in MJCF: up to 9 decimals (enough for
/// NAO's limits in radians to survive exactly), no trailing zeros, so generated files diff
/// cleanly.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// Space-separated numbers for an MJCF vector attribute.
pub(crate) fn vec(xs: &[f64]) -> String {
    join(xs, num)
}

/// Space-separated numbers in Rust's shortest round-trip form, for values that must reach
/// MuJoCo to the last bit (a joint's `ref` and the frame turned by it, which have to agree).
pub(crate) fn exact_vec(xs: &[f64]) -> String {
    join(xs, |x| format!("{x}"))
}

fn join(xs: &[f64], text: impl Fn(f64) -> String) -> String {
    let mut out = String::new();
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{}", text(*x));
    }
    out
}
