//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong in `hsome-core`.
///
/// Messages are written for the person who wrote the configuration, recorded the
/// demonstrations or handed over the file: they name the field, the demonstration and
/// step, the level, or the JSON location involved.
#[derive(Debug, thiserror::Error)]
pub enum HsomeError {
    /// A configuration value is out of range or inconsistent.
    #[error("invalid configuration: `{field}`: {message}")]
    Config {
        /// The offending field, e.g. `stm_capacity` or `bottom.neighbourhood.sigma`.
        field: String,
        /// What is wrong and what would be accepted.
        message: String,
    },

    /// A demonstration (or one of its samples) is unusable.
    #[error("demonstration {demo}{}: {message}", step.map(|s| format!(", step {s}")).unwrap_or_default())]
    Demonstration {
        /// Index of the demonstration in the training set (0-based).
        demo: usize,
        /// Index of the sample inside the demonstration (0-based), when one sample is at fault.
        step: Option<usize>,
        /// What is wrong.
        message: String,
    },

    /// The training set as a whole is unusable (no demonstrations, bad channel names, ...).
    #[error("invalid training set: {0}")]
    TrainingSet(String),

    /// A sequence-encoding layer has fewer nodes than the demonstrations need.
    #[error(
        "sequence layer at level {level} ({rows}x{cols} = {capacity} nodes) is too small: encoding \
         the demonstrations needs {needed} nodes at this level; make it at least {needed} nodes"
    )]
    LayerTooSmall {
        /// Level of the layer (1 = the lowest sequence layer, 0 would be the bottom SOM).
        level: usize,
        /// Configured rows.
        rows: usize,
        /// Configured columns.
        cols: usize,
        /// rows * cols.
        capacity: usize,
        /// Number of distinct windows the demonstrations produce at this level.
        needed: usize,
    },

    /// Action-selection weights or other reproduction settings are invalid.
    #[error("invalid recall settings: {0}")]
    Recall(String),

    /// An observation handed to [`crate::Recall::step`] is unusable.
    #[error("invalid observation at reproduction step {step}: {message}")]
    Observation {
        /// The step counter of the recall when the observation was rejected.
        step: usize,
        /// What is wrong.
        message: String,
    },

    /// Invalid input to the stand-alone [`crate::Som`] API.
    #[error("invalid SOM input: {0}")]
    Som(String),

    /// A hierarchy file is not valid JSON or does not have the expected shape.
    #[error("hierarchy file is not valid: {0}")]
    Json(#[from] serde_json::Error),

    /// A hierarchy file is well-formed JSON but its content is inconsistent.
    #[error("hierarchy file is inconsistent: {0}")]
    Format(String),

    /// A hierarchy file was written by a different version of the format.
    #[error(
        "hierarchy file has format_version {found}, but this build of hsome-core reads only \
         format_version {supported}"
    )]
    UnsupportedVersion {
        /// The version found in the file.
        found: u64,
        /// The only version this build understands.
        supported: u64,
    },

    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl HsomeError {
    pub(crate) fn config(field: impl Into<String>, message: impl Into<String>) -> Self {
        HsomeError::Config {
            field: field.into(),
            message: message.into(),
        }
    }

    pub(crate) fn format(message: impl Into<String>) -> Self {
        HsomeError::Format(message.into())
    }
}

/// A number as an error message shows it: `1e300`, not three hundred digits.
pub fn readable(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
