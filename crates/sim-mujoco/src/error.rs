//! Errors of the simulated worlds. Everything a caller can get wrong (a path, a name, a
//! vector length) or the physics can do wrong (diverge) comes back as a [`SimError`].

use std::path::PathBuf;

/// What can go wrong loading, querying or stepping a world.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// MuJoCo refused the MJCF file (missing, unreadable or malformed).
    #[error("cannot load MJCF model {path}: {message}")]
    Load {
        /// The file (or a description of the in-memory source).
        path: PathBuf,
        /// MuJoCo's own message.
        message: String,
    },
    /// Writing a generated model file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The model lacks an element the world's API relies on.
    #[error("model {model:?} has no {kind} named {name:?}")]
    MissingName {
        /// The model's file (or what generated it).
        model: String,
        /// "sensor", "actuator", "joint", "body", "site" or "geom".
        kind: &'static str,
        /// The name that was looked up.
        name: String,
    },
    /// An element exists but has the wrong shape (for example a joint that is not a hinge).
    #[error("model {model:?}: {what}")]
    BadModel {
        /// The model's file (or what generated it).
        model: String,
        /// What is wrong.
        what: String,
    },
    /// A vector given to the world has the wrong number of entries.
    #[error("{what} needs {expected} values, got {got}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// How many the world needs.
        expected: usize,
        /// How many came.
        got: usize,
    },
    /// A command or parameter is NaN or infinite.
    #[error("{what}: value {value} for {channel:?} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// The channel name.
        channel: String,
        /// The offending value.
        value: f64,
    },
    /// A world or controller parameter is out of its meaningful range.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParameter {
        /// The parameter: a field's path in the checked value (`episodes.min_gap`), or what
        /// was asked for where no field holds it (`placement`).
        field: String,
        /// Why it was refused, and what would be accepted.
        reason: String,
    },
    /// The physics blew up; the trial's state is no longer meaningful.
    #[error("simulation diverged at t = {time:.4} s: {reason}")]
    Diverged {
        /// Simulated time when it was noticed.
        time: f64,
        /// MuJoCo's warning or the non-finite quantity.
        reason: String,
    },
    /// Rendering a frame failed (feature `render`): no EGL device, a size beyond the model's
    /// offscreen buffer, or a file that could not be written.
    #[error("cannot render: {message}")]
    Render {
        /// What the renderer reported.
        message: String,
    },
    /// No offscreen OpenGL context could be made, so nothing can be rendered on this
    /// machine (no EGL, no GPU driver): unlike [`SimError::Render`], not a failure of one
    /// frame or file.
    #[error("no offscreen OpenGL context: {message}")]
    NoRenderer {
        /// What the context's creation reported.
        message: String,
    },
    /// The interactive viewer (feature `viewer`) could not open or draw: no display, no
    /// OpenGL.
    #[error("{message}")]
    View {
        /// What went wrong, and what to do about it.
        message: String,
    },
}

impl From<hsome_core::range::OutOfRange> for SimError {
    fn from(e: hsome_core::range::OutOfRange) -> SimError {
        SimError::InvalidParameter {
            field: e.field,
            reason: e.message,
        }
    }
}
