//! The double-tap and swim worlds as the cores of Gymnasium environments
//! (`hsome/DoubleTap-v0`, `hsome/Swim-v0`, `python/hsome/envs.py`): reset, step and render over the Rust world, with the task the
//! lab defines (`hsome_lab::env`).

use crate::arrays::{to_array, with_vector};
use crate::errors::{argument, lab};
use hsome_lab::env::{SwimEnvSpec, SwimScore, TapEnvSpec, TapOutcome, swim, tapping};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_mujoco::cpg::{Cpg, CpgParams, spine_offset};
use sim_mujoco::noise::Noisy;
use sim_mujoco::render::{Aim, Camera, Decorations, Renderer};
use sim_mujoco::salamander::{ACTION_CHANNELS as SWIM_ACTIONS, SPINE_LIMIT, SalamanderTrial};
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

const NOT_BEGUN: &str = "nothing to render: call reset() first";

/// A step after the episode's end, or before its start.
fn ended() -> PyErr {
    PyRuntimeError::new_err("the episode has ended (or not begun): call reset() first")
}

fn owned(names: &[&str]) -> Vec<String> {
    names.iter().map(|&n| n.to_owned()).collect()
}

/// A renderer's RGB bytes as a (height, width, 3) array.
fn frame(
    py: Python<'_>,
    width: u32,
    height: u32,
    rgb: Vec<u8>,
) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let frame = Array3::from_shape_vec((height as usize, width as usize, 3), rgb)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(frame.into_pyarray(py))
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
            return Err(ended());
        };
        let names = owned(&ACTION_CHANNELS);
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
        let TapOutcome {
            taps,
            at_rest,
            terminated,
            reward,
        } = spec.outcome(skin, &joints);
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
            return Err(PyRuntimeError::new_err(NOT_BEGUN));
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
        frame(py, width, height, rgb)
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

self_cell::self_cell!(
    /// One swim's trial and the world it runs in, owned together.
    struct SwimEpisode {
        owner: Arc<SwimEnvSpec>,
        #[not_covariant]
        dependent: SalamanderTrial,
    }
);

impl std::fmt::Debug for SwimEpisode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SwimEpisode")
    }
}

/// The swim as an environment: `reset`, `step`, `render`; `hsome.envs.Swim` wraps it in
/// Gymnasium's API.
#[pyclass(module = "hsome", name = "SwimEnvCore", unsendable)]
#[derive(Debug)]
pub struct PySwimEnv {
    spec: Arc<SwimEnvSpec>,
    episode: Option<SwimEpisode>,
    score: Option<SwimScore>,
    steps: usize,
    done: bool,
    renderer: Option<Renderer>,
}

#[pymethods]
impl PySwimEnv {
    /// The environment of a swim scenario (a name from `scenarios/` or a TOML path) with
    /// `overrides` as `run_experiment` takes them.
    #[new]
    #[pyo3(signature = (scenario="swim", overrides=None))]
    fn new(
        py: Python<'_>,
        scenario: &str,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let overrides = crate::experiment::overrides_of(overrides)?;
        let spec = py
            .detach(|| swim(scenario, &overrides))
            .map_err(|e| lab(&e))?;
        Ok(PySwimEnv {
            spec: Arc::new(spec),
            episode: None,
            score: None,
            steps: 0,
            done: true,
            renderer: None,
        })
    }

    /// Starts an episode at a random placement in the pool drawn from `seed` (the scenario's
    /// seed when None). Returns the observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed.unwrap_or(self.spec.seed));
        let start = self
            .spec
            .random_start(&mut rng)
            .ok_or_else(|| PyRuntimeError::new_err("no start fits in the pool"))?;
        let episode = SwimEpisode::try_new(Arc::clone(&self.spec), |spec| {
            let mut t = spec.world.trial()?;
            t.place(start[0], start[1], start[2])?;
            Ok::<_, sim_mujoco::SimError>(t)
        })
        .map_err(sim)?;
        let (obs, head, touching) =
            episode.with_dependent(|_, t| (t.observe(), t.head_position(), t.touching_wall()));
        self.score = Some(SwimScore::new(&self.spec, [head[0], head[1]], touching));
        self.steps = 0;
        self.done = false;
        self.episode = Some(episode);
        Ok(to_array(py, &obs))
    }

    /// Holds the joint targets `action` (10 values, rad) for one control period. Returns
    /// (observation, reward, terminated, truncated, info).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Transition<'py>> {
        let (Some(episode), Some(score)) = (
            self.episode.as_mut().filter(|_| !self.done),
            self.score.as_mut(),
        ) else {
            return Err(ended());
        };
        let names = owned(&SWIM_ACTIONS);
        let (obs, head, touching, time) = with_vector(action, "action", &names, |target| {
            episode.with_dependent_mut(|_, t| {
                t.command(target).map_err(|e| argument("action", e))?;
                t.advance().map_err(sim)?;
                Ok((t.observe(), t.head_position(), t.touching_wall(), t.time()))
            })
        })?;
        let step = score.step(&self.spec, [head[0], head[1]], touching);
        self.steps += 1;
        let truncated = self.steps >= self.spec.steps;
        self.done = truncated;
        let info = PyDict::new(py);
        info.set_item("coverage", step.coverage)?;
        info.set_item("touching_wall", touching)?;
        info.set_item("wall_contact", step.contact)?;
        info.set_item("head", head.to_vec())?;
        info.set_item("time", time)?;
        let reward = step.reward;
        Ok((to_array(py, &obs), reward, false, truncated, info))
    }

    /// The current state as an RGB frame (height, width, 3): the pool from above.
    #[pyo3(signature = (width=480, height=360))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some(episode) = self.episode.as_ref() else {
            return Err(PyRuntimeError::new_err(NOT_BEGUN));
        };
        let renderer = match &mut self.renderer {
            Some(r) if r.size() == (width, height) => r,
            slot => {
                let mut r = Renderer::new(
                    self.spec.world.model(),
                    width,
                    height,
                    Decorations::default(),
                )
                .map_err(sim)?;
                let [(x0, x1), (y0, y1)] = self.spec.world.pool();
                let side = (x1 - x0).max(y1 - y0);
                r.set_camera(Camera {
                    aim: Aim::Point([0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0]),
                    // The pool's longer side fills the frame's height, with a margin.
                    distance: 0.55 * side / (0.5 * r.fovy().to_radians()).tan(),
                    azimuth: 90.0,
                    elevation: -90.0,
                });
                slot.insert(r)
            }
        };
        let rgb = episode
            .with_dependent(|_, t| renderer.render(t.data()).map(<[u8]>::to_vec))
            .map_err(sim)?;
        frame(py, width, height, rgb)
    }

    #[getter]
    fn observation_names(&self) -> Vec<&'static str> {
        self.spec
            .world
            .observation_channels()
            .iter()
            .map(|c| c.name)
            .collect()
    }

    /// Each observation channel's bounds: the eyes' readings and their difference lie within
    /// ±(the rangefinders' reach); the swimming flag is 0 or 1.
    #[getter]
    fn observation_bounds(&self) -> Vec<[f64; 2]> {
        self.spec
            .world
            .observation_channels()
            .iter()
            .map(|c| match c.kind {
                ChannelKind::Flag => [0.0, 1.0],
                _ => [f64::NEG_INFINITY, f64::INFINITY],
            })
            .collect()
    }

    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        SWIM_ACTIONS.to_vec()
    }

    /// Each joint's command range, rad: the spine hinges' limits, the legs' full turn.
    #[getter]
    fn action_bounds(&self) -> Vec<[f64; 2]> {
        (0..SWIM_ACTIONS.len())
            .map(|k| {
                let limit = if k < 6 {
                    SPINE_LIMIT
                } else {
                    std::f64::consts::PI
                };
                [-limit, limit]
            })
            .collect()
    }

    /// Seconds of simulated time one step takes.
    #[getter]
    fn step_seconds(&self) -> f64 {
        self.spec.world.control_period()
    }

    #[getter]
    fn max_steps(&self) -> usize {
        self.spec.steps
    }

    /// The pool's coverage cells.
    #[getter]
    fn cells(&self) -> usize {
        self.spec.cells()
    }

    fn __repr__(&self) -> String {
        format!(
            "SwimEnvCore({} joints; {} s a step; {} steps an episode; {} cells in the pool)",
            SWIM_ACTIONS.len(),
            self.step_seconds(),
            self.spec.steps,
            self.spec.cells()
        )
    }
}

/// The salamander's central pattern generator (the swim's baseline controller, the Webots
/// controller's constants): `step(eyes)` gives the ten joint targets of the next control
/// period, steering away from the nearer wall when given the eyes' readings.
#[pyclass(module = "hsome", name = "Cpg")]
#[derive(Debug)]
pub struct PyCpg {
    cpg: Cpg,
}

#[pymethods]
impl PyCpg {
    #[new]
    fn new() -> PyResult<Self> {
        Ok(PyCpg {
            cpg: Cpg::new(CpgParams::default()).map_err(sim)?,
        })
    }

    /// The targets (10,) of the next control period; `eyes` (left, right rangefinder
    /// readings, m) steer it as the Webots controller does, None swims straight.
    #[pyo3(signature = (eyes=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        eyes: Option<(f64, f64)>,
    ) -> Bound<'py, PyArray1<f64>> {
        let offset = eyes.map_or(0.0, |(l, r)| spine_offset(l, r));
        to_array(py, &self.cpg.step(offset))
    }
}
