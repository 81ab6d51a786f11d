//! `hsome.Demonstration`: one recorded episode, its channels named; and the CSV files
//! `hsome train` reads (`demo, step, obs.*, act.*, reward`).

use crate::arrays::{matrix, rows_to_array, vector};
use crate::errors::{argument, core, existing, lab};
use hsome_core::{Demonstration, Sample, TrainingSet};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// One demonstration: observations and actions step by step, the reward of each step, and
/// the names of the channels.
#[pyclass(module = "hsome", name = "Demonstration", frozen)]
#[derive(Debug, Clone)]
pub struct PyDemonstration {
    pub demo: Demonstration,
    pub obs_names: Vec<String>,
    pub act_names: Vec<String>,
}

fn default_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|k| format!("{prefix}{k}")).collect()
}

/// The number of columns of a 2-D array-like, to name its channels when no names are given.
fn columns(values: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let shape: Vec<usize> = values
        .py()
        .import("numpy")?
        .call_method1("shape", (values,))?
        .extract()?;
    match shape[..] {
        [_, cols] => Ok(cols),
        _ => Err(argument(
            name,
            format!(
                "expected a 2-D array, one row a step, got {} dimensions",
                shape.len()
            ),
        )),
    }
}

#[pymethods]
impl PyDemonstration {
    /// `obs` (T, n_obs) and `act` (T, n_act) float64 arrays, one row a step; `reward` (T,)
    /// the reward of each step (default: 1 on the last step, 0 before, the task's end);
    /// `obs_names` and `act_names` the channels (default `obs0, obs1, ...`, `act0, ...`).
    #[new]
    #[pyo3(signature = (obs, act, reward=None, obs_names=None, act_names=None))]
    fn new(
        obs: &Bound<'_, PyAny>,
        act: &Bound<'_, PyAny>,
        reward: Option<&Bound<'_, PyAny>>,
        obs_names: Option<Vec<String>>,
        act_names: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let obs_names = match obs_names {
            Some(names) => names,
            None => default_names("obs", columns(obs, "obs")?),
        };
        let act_names = match act_names {
            Some(names) => names,
            None => default_names("act", columns(act, "act")?),
        };
        let (steps, o) = matrix(obs, "obs", &obs_names, None)?;
        let (_, a) = matrix(act, "act", &act_names, Some(steps))?;
        if steps == 0 {
            return Err(argument("obs", "a demonstration needs at least one step"));
        }
        let rewards = match reward {
            Some(r) => vector(r, "reward", Some(steps))?,
            None => (0..steps)
                .map(|t| f64::from(u8::from(t + 1 == steps)))
                .collect(),
        };
        let (no, na) = (obs_names.len(), act_names.len());
        let samples = (0..steps)
            .map(|t| Sample {
                observation: o[t * no..(t + 1) * no].to_vec(),
                action: a[t * na..(t + 1) * na].to_vec(),
                reward: rewards[t],
            })
            .collect();
        let demo = Demonstration::new(samples);
        // The library's own checks: names unique and non-empty, values finite.
        TrainingSet::new(obs_names.clone(), act_names.clone(), vec![demo.clone()]).map_err(core)?;
        Ok(PyDemonstration {
            demo,
            obs_names,
            act_names,
        })
    }

    /// The observations, (T, n_obs).
    #[getter]
    fn obs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let values = self
            .demo
            .samples
            .iter()
            .flat_map(|s| s.observation.iter().copied());
        rows_to_array(py, self.demo.len(), self.obs_names.len(), values.collect())
    }

    /// The actions, (T, n_act).
    #[getter]
    fn act<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let values = self
            .demo
            .samples
            .iter()
            .flat_map(|s| s.action.iter().copied());
        rows_to_array(py, self.demo.len(), self.act_names.len(), values.collect())
    }

    /// The reward of each step, (T,).
    #[getter]
    fn reward<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let values: Vec<f64> = self.demo.samples.iter().map(|s| s.reward).collect();
        PyArray1::from_vec(py, values)
    }

    #[getter]
    fn obs_names(&self) -> Vec<String> {
        self.obs_names.clone()
    }

    #[getter]
    fn act_names(&self) -> Vec<String> {
        self.act_names.clone()
    }

    fn __len__(&self) -> usize {
        self.demo.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Demonstration({} steps; obs: {}; act: {})",
            self.demo.len(),
            self.obs_names.join(", "),
            self.act_names.join(", ")
        )
    }
}

/// The demonstrations as one training set: every one must name the same channels.
pub fn training_set(demos: &[PyRef<'_, PyDemonstration>]) -> PyResult<TrainingSet> {
    let Some(first) = demos.first() else {
        return Err(argument(
            "demonstrations",
            "at least one demonstration is needed",
        ));
    };
    for (i, d) in demos.iter().enumerate() {
        if d.obs_names != first.obs_names || d.act_names != first.act_names {
            return Err(argument(
                "demonstrations",
                format!(
                    "demonstration {i} has the channels obs ({}) and act ({}), demonstration 0 \
                     has obs ({}) and act ({})",
                    d.obs_names.join(", "),
                    d.act_names.join(", "),
                    first.obs_names.join(", "),
                    first.act_names.join(", ")
                ),
            ));
        }
    }
    TrainingSet::new(
        first.obs_names.clone(),
        first.act_names.clone(),
        demos.iter().map(|d| d.demo.clone()).collect(),
    )
    .map_err(core)
}

/// Reads a demonstration CSV file, or a folder of them, as `hsome train` does: one
/// `Demonstration` per value of its `demo` column, in order.
#[pyfunction]
pub fn read_demonstrations(path: PathBuf) -> PyResult<Vec<PyDemonstration>> {
    let set = hsome_lab::demo_csv::read(existing(&path, "path")?).map_err(|e| lab(&e))?;
    Ok(set
        .demonstrations()
        .iter()
        .map(|demo| PyDemonstration {
            demo: demo.clone(),
            obs_names: set.observation_names().to_vec(),
            act_names: set.action_names().to_vec(),
        })
        .collect())
}

/// Writes demonstrations as one CSV file that `hsome train` and `read_demonstrations` read;
/// whole or not at all.
#[pyfunction]
pub fn write_demonstrations(
    path: PathBuf,
    demonstrations: Vec<PyRef<'_, PyDemonstration>>,
) -> PyResult<()> {
    let set = training_set(&demonstrations)?;
    hsome_lab::demo_csv::write(&path, &set).map_err(|e| lab(&e))
}
