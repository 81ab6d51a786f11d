//! numpy in and out. Inputs are anything numpy reads as float64 (an array, a list); a
//! contiguous float64 array is read in place, without a copy. Wrong shapes and values that
//! are not numbers are `ValueError`s naming the argument and what was expected.

use crate::errors::argument;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// `values` as a float64 array of any shape (a copy only where numpy must make one).
fn as_float_array<'py>(
    values: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = values.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    let numpy = values.py().import("numpy")?;
    let converted = numpy
        .call_method1("asarray", (values, "float64"))
        .map_err(|err| argument(name, format!("not an array of numbers ({err})")))?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| argument(name, "not an array of numbers"))
}

/// The shape of `array` as Python writes it: `(2, 3)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Calls `f` with `values` as a slice of `names.len()` numbers, one per named channel.
pub fn with_vector<R>(
    values: &Bound<'_, PyAny>,
    name: &str,
    names: &[String],
    f: impl FnOnce(&[f64]) -> PyResult<R>,
) -> PyResult<R> {
    // The common case, a contiguous float64 vector, is read where it lies.
    if let Ok(array) = values.cast::<PyArray1<f64>>() {
        let read = array.readonly();
        if let Ok(slice) = read.as_slice() {
            check_length(name, names, slice.len())?;
            return f(slice);
        }
    }
    let array = as_float_array(values, name)?;
    let shape = array.shape().to_vec();
    if shape.len() != 1 {
        return Err(argument(
            name,
            format!(
                "expected a 1-D array of {} values ({}), got shape {}",
                names.len(),
                names.join(", "),
                shape_text(&shape)
            ),
        ));
    }
    let copy: Vec<f64> = array.readonly().as_array().iter().copied().collect();
    check_length(name, names, copy.len())?;
    f(&copy)
}

fn check_length(name: &str, names: &[String], got: usize) -> PyResult<()> {
    if got == names.len() {
        return Ok(());
    }
    Err(argument(
        name,
        format!(
            "expected {} values ({}), got {got}",
            names.len(),
            names.join(", ")
        ),
    ))
}

/// `values` as rows of `names.len()` columns, one row a step: the rows and their values,
/// row-major. `rows` = `Some(n)` also checks the number of rows.
pub fn matrix(
    values: &Bound<'_, PyAny>,
    name: &str,
    names: &[String],
    rows: Option<usize>,
) -> PyResult<(usize, Vec<f64>)> {
    let array = as_float_array(values, name)?;
    let shape = array.shape().to_vec();
    let cols = names.len();
    let ok = shape.len() == 2 && shape[1] == cols && rows.is_none_or(|n| shape[0] == n);
    if !ok {
        let wanted = rows.map_or_else(|| "T".to_owned(), |n| n.to_string());
        return Err(argument(
            name,
            format!(
                "expected an array of shape ({wanted}, {cols}), one row a step and one column \
                 per channel ({}), got shape {}",
                names.join(", "),
                shape_text(&shape)
            ),
        ));
    }
    let values: Vec<f64> = array.readonly().as_array().iter().copied().collect();
    Ok((shape[0], values))
}

/// A vector of `n` float64 values (`n` = `Some`), or of any length.
pub fn vector(values: &Bound<'_, PyAny>, name: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    let array = as_float_array(values, name)?;
    let shape = array.shape().to_vec();
    if shape.len() != 1 || n.is_some_and(|n| shape[0] != n) {
        let wanted = n.map_or_else(|| "T".to_owned(), |n| n.to_string());
        return Err(argument(
            name,
            format!(
                "expected an array of shape ({wanted},), got shape {}",
                shape_text(&shape)
            ),
        ));
    }
    Ok(array.readonly().as_array().iter().copied().collect())
}

/// Rows of equal length as a 2-D float64 array.
pub fn rows_to_array<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = Array2::from_shape_vec((rows, cols), values)
        .map_err(|err| pyo3::exceptions::PyRuntimeError::new_err(err.to_string()))?;
    Ok(array.into_pyarray(py))
}

/// A slice as a new 1-D float64 array.
pub fn to_array<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}
