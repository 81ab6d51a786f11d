//! The `hsome` Python package's native module (`hsome._hsome`): HSOME's training and
//! recall, numpy in and out, and the experiments of the lab. The pure-Python parts and the
//! type stubs are in `python/hsome/`; docs/python.md is the tutorial.

mod arrays;
mod demonstration;
mod envs;
mod errors;
mod experiment;
mod hierarchy;
mod recall;
mod toml_value;

use pyo3::prelude::*;

#[pymodule]
fn _hsome(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<demonstration::PyDemonstration>()?;
    m.add_class::<hierarchy::PyHierarchy>()?;
    m.add_class::<recall::PyRecall>()?;
    m.add_class::<recall::PyStep>()?;
    m.add_class::<envs::PyTapEnv>()?;
    m.add_class::<envs::PySwimEnv>()?;
    m.add_class::<envs::PyCpg>()?;
    m.add_function(wrap_pyfunction!(demonstration::read_demonstrations, m)?)?;
    m.add_function(wrap_pyfunction!(demonstration::write_demonstrations, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::run_experiment, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MUJOCO_VERSION", sim_mujoco::mujoco_version())?;
    Ok(())
}
