//! Range checks that name what they refuse: every count, size and duration a user sets has
//! a range, so a typo (1e9 for 1.0) is refused where the value is built, never a run that
//! exhausts the machine. The crates that build a value from a user's file check it here, and
//! a file's reader adds where the field sits (`demonstrator.` + `taps`).

use crate::error::{HsomeError, readable};

/// A value outside its range: the field's path in the checked value, and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{field}`: {message}")]
pub struct OutOfRange {
    /// The field, as a dotted path inside the checked value (`episodes.min_gap`).
    pub field: String,
    /// What is wrong and what would be accepted.
    pub message: String,
}

impl OutOfRange {
    /// A refusal of `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> OutOfRange {
        OutOfRange {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The same refusal of a value that sits at `prefix` in a larger one.
    #[must_use]
    pub fn under(self, prefix: &str) -> OutOfRange {
        OutOfRange {
            field: format!("{prefix}.{}", self.field),
            message: self.message,
        }
    }
}

impl From<OutOfRange> for HsomeError {
    fn from(e: OutOfRange) -> HsomeError {
        HsomeError::Config {
            field: e.field,
            message: e.message,
        }
    }
}

/// A count or size in `lo..=hi`.
///
/// # Errors
/// Outside the range.
pub fn count(field: &str, v: usize, lo: usize, hi: usize) -> Result<usize, OutOfRange> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(OutOfRange::new(
            field,
            format!("must be between {lo} and {hi}, got {v}"),
        ))
    }
}

/// A finite number in `[lo, hi]`, in `unit` (`" s"`, or `""`).
///
/// # Errors
/// Not finite, or outside the range.
pub fn within(field: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64, OutOfRange> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(OutOfRange::new(
            field,
            format!(
                "must be a number between {lo} and {hi}{unit}, got {}",
                readable(v)
            ),
        ))
    }
}

/// A finite number in `(0, hi]`, in `unit`.
///
/// # Errors
/// Not finite, not above 0, or above `hi`.
pub fn positive_within(field: &str, v: f64, hi: f64, unit: &str) -> Result<f64, OutOfRange> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(OutOfRange::new(
            field,
            format!(
                "must be a number > 0 and at most {hi}{unit}, got {}",
                readable(v)
            ),
        ))
    }
}

/// A finite number >= 0.
///
/// # Errors
/// Not finite, or negative.
pub fn non_negative(field: &str, v: f64) -> Result<f64, OutOfRange> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(OutOfRange::new(
            field,
            format!("must be a finite number >= 0, got {}", readable(v)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_name_the_field_and_the_range() {
        assert_eq!(count("taps", 2, 1, 20), Ok(2));
        let e = count("taps", 0, 1, 20).unwrap_err().under("demonstrator");
        assert_eq!(
            e.to_string(),
            "`demonstrator.taps`: must be between 1 and 20, got 0"
        );
        let e = within("dwell", 1e9, (0.0, 60.0), " s").unwrap_err();
        assert_eq!(e.message, "must be a number between 0 and 60 s, got 1e9");
        assert!(within("dwell", f64::NAN, (0.0, 60.0), " s").is_err());
        assert!(positive_within("approach", 0.0, 60.0, " s").is_err());
        assert_eq!(positive_within("approach", 60.0, 60.0, " s"), Ok(60.0));
        assert!(non_negative("contact_end", -1.0).is_err());
        assert!(non_negative("contact_end", f64::INFINITY).is_err());
    }
}
