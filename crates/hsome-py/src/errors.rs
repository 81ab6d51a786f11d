//! Rust errors as Python exceptions: a file that cannot be read is an `OSError` (its
//! `FileNotFoundError` or `PermissionError` where the system says so), everything else the
//! caller gave wrong a `ValueError`, each with the whole message on one line.

use pyo3::PyErr;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};

/// An `anyhow` error from the lab (a file, a scenario, a training refused).
pub fn lab(err: &anyhow::Error) -> PyErr {
    let text = hsome_lab::error_text(err);
    let io = err
        .chain()
        .find_map(|cause| cause.downcast_ref::<std::io::Error>());
    match io.map(std::io::Error::kind) {
        Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(text),
        Some(std::io::ErrorKind::PermissionDenied) => PyPermissionError::new_err(text),
        Some(_) => PyOSError::new_err(text),
        None => PyValueError::new_err(text),
    }
}

/// An error of the algorithm's library (a setting out of range, an observation refused).
pub fn core(err: hsome_core::HsomeError) -> PyErr {
    match err {
        hsome_core::HsomeError::Io { .. } => lab(&anyhow::Error::new(err)),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// A `ValueError` naming the argument: `obs: expected 3 values (x, y, z), got 2`.
pub fn argument(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {message}"))
}

/// `path` when it exists; a `FileNotFoundError` naming it and the argument otherwise (the
/// lab's readers say so in words, which Python code cannot catch by type).
pub fn existing<'a>(path: &'a std::path::Path, what: &str) -> Result<&'a std::path::Path, PyErr> {
    if path.exists() {
        Ok(path)
    } else {
        Err(PyFileNotFoundError::new_err(format!(
            "{what}: {} does not exist",
            path.display()
        )))
    }
}
