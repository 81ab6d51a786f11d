//! The double-tap world as the core of a Gymnasium environment (`hsome/DoubleTap-v0`,
//! `python/hsome/envs.py`): reset, step and render over the Rust world, with the task the
//! lab defines (`hsome_lab::env`).

use crate::arrays::{to_array, with_vector};
use crate::errors::{argument, lab};
use hsome_lab::env::{TapEnvSpec, tapping};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_mujoco::noise::Noisy;
use sim_mujoco::render::{Aim, Camera, Decorations, Renderer};
use sim_mujoco::tapping::{ACTION_CHANNELS, OBSERVATION, TappingPose, TappingTrial};
use sim_mujoco::{ChannelKind, World};
use std::sync::Arc;

type NoisyTap<'w> = Noisy<TappingTrial<'w>>;

/// What `step` returns: observation, reward, terminated, truncated, info.
type Transition<'py> = (
    Bound<'py, PyArray1<f64>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

self_cell::self_cell!(
    /// One episode's trial and the world it runs in, owned together.
    struct TapEpisode {
        owner: Arc<TapEnvSpec>,
        #[not_covariant]
        dependent: NoisyTap,
    }
);

impl std::fmt::Debug for TapEpisode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TapEpisode")
    }
}

fn sim(err: sim_mujoco::SimError) -> PyErr {
    PyRuntimeError::new_err(err.to_string())
}

/// The double tap as an environment: `reset`, `step`, `render`; `hsome.envs.DoubleTap`
/// wraps it in Gymnasium's API.
#[pyclass(module = "hsome", name = "TapEnvCore", unsendable)]
#[derive(Debug)]
pub struct PyTapEnv {
    spec: Arc<TapEnvSpec>,
    episode: Option<TapEpisode>,
    /// The skin's noise-free reading at every control period of the episode (taps are
    /// counted on it, as a reproduction's are).
    skin: Vec<f64>,
    decisions: usize,
    done: bool,
    renderer: Option<Renderer>,
    /// Where the fingertip touches the skin, m: what the camera looks at.
    contact: [f64; 3],
}

/// The camera's default direction, degrees.
const DEFAULT_AZIMUTH: f64 = 90.0;

#[pymethods]
impl PyTapEnv {
    /// The environment of a tapping scenario (a name from `scenarios/` or a TOML path) with
    /// `overrides` as `run_experiment` takes them.
    #[new]
    #[pyo3(signature = (scenario="double-tap", overrides=None))]
    fn new(
        py: Python<'_>,
        scenario: &str,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let overrides = crate::experiment::overrides_of(overrides)?;
        let spec = py
            .detach(|| tapping(scenario, &overrides))
            .map_err(|e| lab(&e))?;
        Ok(PyTapEnv {
            spec: Arc::new(spec),
            episode: None,
            skin: Vec::new(),
            decisions: 0,
            done: true,
            renderer: None,
            contact: [0.0; 3],
        })
    }

    /// Starts an episode: the arm at the start pose, jittered by the scenario's
    /// `start_jitter` from `seed` (the scenario's seed when None). Returns the observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let seed = seed.unwrap_or(self.spec.seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let jitter = self.spec.start_jitter;
        let start: Vec<f64> = self
            .spec
            .start
            .iter()
            .map(|q| q + jitter * rng.random_range(-1.0..=1.0))
            .collect();
        let noise_seed = rng.random::<u64>();
        let episode = TapEpisode::try_new(Arc::clone(&self.spec), |spec| {
            let mut arm = spec.world.trial(TappingPose::Start);
            arm.set_joints(&start)?;
            Noisy::new(arm, spec.noise, noise_seed)
        })
        .map_err(sim)?;
        self.skin.clear();
        self.decisions = 0;
        self.done = false;
        let obs = episode.with_dependent(|_, trial| trial.observe());
        self.episode = Some(episode);
        Ok(to_array(py, &obs))
    }

    /// Holds the joint targets `action` (5 values, rad; clamped to the joints' ranges) for
    /// one decision. Returns (observation, reward, terminated, truncated, info).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Transition<'py>> {
        let Some(episode) = self.episode.as_mut().filter(|_| !self.done) else {
            return Err(PyRuntimeError::new_err(
                "the episode has ended (or not begun): call reset() first",
            ));
        };
        let names: Vec<String> = ACTION_CHANNELS.iter().map(|&n| n.to_owned()).collect();
        let spec = &self.spec;
        let skin = &mut self.skin;
        let (obs, joints, time) = with_vector(action, "action", &names, |target| {
            episode.with_dependent_mut(|_, trial| {
                trial.command(target).map_err(|e| argument("action", e))?;
                for _ in 0..spec.hold {
                    trial.advance().map_err(sim)?;
                    skin.push(trial.inner().skin_pressure());
                }
                Ok((trial.observe(), trial.inner().joint_angles(), trial.time()))
            })
        })?;
        self.decisions += 1;
        let taps = spec.rule.episodes(skin).len();
        let touching = skin.last().is_some_and(|&f| f > spec.rule.threshold);
        let at_rest = spec.at_rest(&joints);
        let terminated = (taps >= 1 && !touching && at_rest) || taps > spec.taps;
        let reward = f64::from(u8::from(terminated && taps == spec.taps));
        let truncated = !terminated && self.decisions >= spec.max_decisions;
        self.done = terminated || truncated;
        let info = PyDict::new(py);
        info.set_item("taps", taps)?;
        info.set_item("at_rest", at_rest)?;
        info.set_item("time", time)?;
        info.set_item("decisions", self.decisions)?;
        Ok((to_array(py, &obs), reward, terminated, truncated, info))
    }

    /// The current state as an RGB frame (height, width, 3), contacts and their forces
    /// drawn; the camera looks at the tap's contact point from `distance` m, `azimuth` and
    /// `elevation` degrees (by default both robots from the side).
    #[pyo3(signature = (width=480, height=360, *, distance=1.0, azimuth=DEFAULT_AZIMUTH, elevation=-15.0))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
        distance: f64,
        azimuth: f64,
        elevation: f64,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some(episode) = self.episode.as_ref() else {
            return Err(PyRuntimeError::new_err(
                "nothing to render: call reset() first",
            ));
        };
        let camera = |contact| Camera {
            aim: Aim::Point(contact),
            distance,
            azimuth,
            elevation,
        };
        let renderer = match &mut self.renderer {
            Some(r) if r.size() == (width, height) => r,
            slot => {
                let r = Renderer::new(
                    self.spec.world.model(),
                    width,
                    height,
                    Decorations { contacts: true },
                )
                .map_err(sim)?;
                let contact = episode
                    .with_dependent(|_, t| t.inner().fingertip_at(&TappingPose::Contact.joints()))
                    .map_err(sim)?;
                self.contact = contact;
                slot.insert(r)
            }
        };
        renderer.set_camera(camera(self.contact));
        let rgb = episode
            .with_dependent(|_, t| renderer.render(t.inner().data()).map(<[u8]>::to_vec))
            .map_err(sim)?;
        let frame = Array3::from_shape_vec((height as usize, width as usize, 3), rgb)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(frame.into_pyarray(py))
    }

    #[getter]
    fn observation_names(&self) -> Vec<&'static str> {
        OBSERVATION.iter().map(|c| c.name).collect()
    }

    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        ACTION_CHANNELS.to_vec()
    }

    /// Each observation channel's bounds: `[0, inf)` for a touch reading, unbounded for an
    /// angle (its noise may carry a reading past the joint's range).
    #[getter]
    fn observation_bounds(&self) -> Vec<[f64; 2]> {
        OBSERVATION
            .iter()
            .map(|c| match c.kind {
                ChannelKind::Pressure => [0.0, f64::INFINITY],
                _ => [f64::NEG_INFINITY, f64::INFINITY],
            })
            .collect()
    }

    /// The joints' ranges, (5, 2), rad: the action space.
    #[getter]
    fn action_bounds(&self) -> Vec<[f64; 2]> {
        self.spec.world.joint_ranges().to_vec()
    }

    /// Seconds of simulated time one step takes.
    #[getter]
    fn step_seconds(&self) -> f64 {
        self.spec.hold as f64 * self.spec.world.control_period()
    }

    #[getter]
    fn max_steps(&self) -> usize {
        self.spec.max_decisions
    }

    #[getter]
    fn taps(&self) -> usize {
        self.spec.taps
    }

    fn __repr__(&self) -> String {
        format!(
            "TapEnvCore({} taps to make; {} joints; {} s a step; at most {} steps)",
            self.spec.taps,
            ACTION_CHANNELS.len(),
            self.step_seconds(),
            self.spec.max_decisions
        )
    }
}
