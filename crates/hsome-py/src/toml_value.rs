//! Python values as TOML: a hierarchy configuration given as a dict, and the values of a
//! scenario's overrides, are checked by the same code as the files on disk.

use crate::errors::argument;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// `value` as TOML; `at` names it in errors (`config["bottom"]["rows"]`).
pub fn to_toml(value: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    // bool before int: Python's True is an int too.
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if value.is_instance_of::<PyInt>() {
        let n: i64 = value
            .extract()
            .map_err(|_| argument(at, "an integer beyond the 64-bit range"))?;
        return Ok(toml::Value::Integer(n));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d, at)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(i, item)| to_toml(&item?, &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and other numbers: as the float or int they say they are.
    if let Ok(n) = value
        .call_method0("__index__")
        .and_then(|n| n.extract::<i64>())
    {
        return Ok(toml::Value::Integer(n));
    }
    if let Ok(x) = value
        .call_method0("__float__")
        .and_then(|x| x.extract::<f64>())
    {
        return Ok(toml::Value::Float(x));
    }
    let kind = value.get_type().name()?;
    Err(argument(
        at,
        format!("a {kind} has no TOML form; expected a bool, number, str, list or dict"),
    ))
}

/// A dict of str keys as a TOML table.
pub fn to_table(dict: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| argument(at, "every key must be a str"))?;
        let value = to_toml(&value, &format!("{at}[{key:?}]"))?;
        table.insert(key, value);
    }
    Ok(table)
}
