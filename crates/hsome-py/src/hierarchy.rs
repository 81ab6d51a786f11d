//! `hsome.Hierarchy`: the trained long-term memory, shared by every recall made from it.

use crate::demonstration::{PyDemonstration, training_set};
use crate::errors::{argument, core, existing, lab};
use crate::recall::{PyRecall, recall_config, replay};
use crate::toml_value::to_table;
use hsome_core::{Hierarchy, HierarchyConfig};
use hsome_lab::own_data::{Force, load_model, train_checked};
use hsome_lab::plan::{hierarchy_config_from_text, load_hierarchy_config};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A trained HSOME hierarchy: its bottom map, sequence layers and reward values. Immutable;
/// `recall` makes a reproduction over it.
#[pyclass(module = "hsome", name = "Hierarchy", frozen)]
#[derive(Debug)]
pub struct PyHierarchy {
    pub inner: Arc<Hierarchy>,
}

/// A configuration given as a TOML path or a dict, checked as `hsome train` checks a file.
fn read_config(config: &Bound<'_, PyAny>) -> PyResult<(HierarchyConfig, String)> {
    if let Ok(dict) = config.cast::<PyDict>() {
        let table = to_table(dict, "config")?;
        let text = toml::to_string(&table).map_err(|e| argument("config", e))?;
        let name = "config";
        let checked = hierarchy_config_from_text(Path::new(name), &text)
            .map_err(|e| without_position(lab(&e), config.py(), name))?;
        return Ok((checked, name.to_owned()));
    }
    let is_path =
        config.is_instance_of::<PyString>() || config.hasattr("__fspath__").unwrap_or(false);
    if !is_path {
        return Err(argument(
            "config",
            "expected the path of a hierarchy configuration (TOML) or a dict of its keys",
        ));
    }
    let path: PathBuf = config.extract()?;
    let checked = load_hierarchy_config(existing(&path, "config")?, &[]).map_err(|e| lab(&e))?;
    Ok((checked, path.display().to_string()))
}

/// A dict's error without the line and column of the TOML it was written as for the check
/// (`config:3:1: key `bottom`: ...` becomes `config: key `bottom`: ...`): the key names the
/// place in the dict.
fn without_position(err: PyErr, py: Python<'_>, name: &str) -> PyErr {
    let text = err.value(py).to_string();
    let Some(rest) = text.strip_prefix(name).and_then(|r| r.strip_prefix(':')) else {
        return err;
    };
    let position = rest.split(": ").next().filter(|p| {
        p.split(':')
            .all(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    });
    match position {
        Some(p) => PyValueError::new_err(format!("{name}{}", &rest[p.len()..])),
        None => err,
    }
}

#[pymethods]
impl PyHierarchy {
    /// Trains a hierarchy on `demonstrations` (a list of `Demonstration`s naming the same
    /// channels). `config` is the path of a hierarchy configuration (TOML, as in
    /// `configs/`) or a dict of its keys; `seed` replaces its `bottom.seed`. A training
    /// estimated at more than a day of work is refused unless `force`. The GIL is released
    /// while it trains.
    #[staticmethod]
    #[pyo3(signature = (config, demonstrations, *, seed=None, force=false))]
    fn train(
        py: Python<'_>,
        config: &Bound<'_, PyAny>,
        demonstrations: Vec<PyRef<'_, PyDemonstration>>,
        seed: Option<u64>,
        force: bool,
    ) -> PyResult<Self> {
        let (mut config, name) = read_config(config)?;
        if let Some(seed) = seed {
            config.bottom.seed = seed;
        }
        let set = training_set(&demonstrations)?;
        let force = Force {
            forced: force,
            config: &name,
            how: "pass force=True",
        };
        let trained = py
            .detach(|| train_checked(&config, &set, force))
            .map_err(|e| lab(&e))?;
        Ok(PyHierarchy {
            inner: Arc::new(trained),
        })
    }

    /// Reads a hierarchy saved by `save` or written by `hsome train` (versioned JSON).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let inner = load_model(existing(&path, "path")?, "path").map_err(|e| lab(&e))?;
        Ok(PyHierarchy {
            inner: Arc::new(inner),
        })
    }

    /// Writes the hierarchy as the JSON `hsome recall --model` reads, whole or not at all.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(core)
    }

    /// A reproduction over this hierarchy, its short-term memory empty. `weights` are the
    /// selection weights (λ, ψ, φ) of the input match, the historical match and the
    /// discounted reward; the keywords are every option of the library (see
    /// docs/python.md): `recovery`, `period`, `reprime_threshold`, `reprime_entry`
    /// ("start" or "phase"), `historical_match` ("span", "window" or "capacity"), `reward`
    /// ("global" or "successors"), `connection_radius`, `clamp_observation`.
    #[pyo3(signature = (weights=(0.1, 0.9, 0.0), **options))]
    fn recall(
        &self,
        weights: (f64, f64, f64),
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyRecall> {
        let config = recall_config(weights, options)?;
        PyRecall::new(Arc::clone(&self.inner), config)
    }

    /// The commands of a fresh reproduction under each row of `obs` (T, n_obs), as a
    /// (T, n_act) array: the same, bit for bit, as stepping a new `Recall` row by row and
    /// as `hsome recall` on the same rows. Options as for `recall`.
    #[pyo3(signature = (obs, weights=(0.1, 0.9, 0.0), **options))]
    fn replay<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        weights: (f64, f64, f64),
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let config = recall_config(weights, options)?;
        replay(py, &self.inner, obs, config)
    }

    /// How well the bottom map fits `demonstrations` (usually those it was trained on), in
    /// MiniSom's measures: a dict of `quantisation_error`, `topographic_error`, `u_matrix`
    /// (rows, cols), `hits` (rows, cols), `rows`, `cols`, `samples`.
    fn diagnostics<'py>(
        &self,
        py: Python<'py>,
        demonstrations: Vec<PyRef<'py, PyDemonstration>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let demos: Vec<_> = demonstrations.iter().map(|d| d.demo.clone()).collect();
        let d = self.inner.bottom_diagnostics(&demos).map_err(core)?;
        let out = PyDict::new(py);
        let grid = |values: Vec<f64>| crate::arrays::rows_to_array(py, d.rows, d.cols, values);
        out.set_item("rows", d.rows)?;
        out.set_item("cols", d.cols)?;
        out.set_item("samples", d.samples)?;
        out.set_item("quantisation_error", d.quantisation_error)?;
        out.set_item("topographic_error", d.topographic_error)?;
        out.set_item("u_matrix", grid(d.u_matrix.clone())?)?;
        let hits: Vec<u64> = d.hits.iter().map(|&h| h as u64).collect();
        let hits = Array2::from_shape_vec((d.rows, d.cols), hits)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        out.set_item("hits", hits.into_pyarray(py))?;
        Ok(out)
    }

    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.inner.observation_names().to_vec()
    }

    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.inner.action_names().to_vec()
    }

    /// Levels, the bottom map included.
    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }

    /// Occupied nodes per level, the bottom first.
    #[getter]
    fn occupied_counts(&self) -> Vec<usize> {
        self.inner.occupied_counts()
    }

    /// The short-term memory's capacity D.
    #[getter]
    fn stm_capacity(&self) -> usize {
        self.inner.stm_capacity()
    }

    /// The JSON `save` writes, as a string.
    fn to_json(&self) -> String {
        self.inner.to_json_string()
    }

    /// A hierarchy from the JSON `to_json` gives.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let inner = Hierarchy::from_json_str(text).map_err(core)?;
        Ok(PyHierarchy {
            inner: Arc::new(inner),
        })
    }

    /// Pickled as its JSON, so a hierarchy crosses to `multiprocessing` workers.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = py.get_type::<PyHierarchy>().getattr("from_json")?;
        Ok((from_json, (self.inner.to_json_string(),)))
    }

    fn __repr__(&self) -> String {
        let h = &self.inner;
        let bottom = h.level_shape(0);
        format!(
            "Hierarchy(obs: {}; act: {}; bottom {}x{}; {} levels, occupied {:?})",
            h.observation_names().join(", "),
            h.action_names().join(", "),
            bottom.rows,
            bottom.cols,
            h.height(),
            h.occupied_counts()
        )
    }
}
