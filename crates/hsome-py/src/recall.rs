//! `hsome.Recall`: one reproduction's short-term memory, stepped from the user's own loop;
//! and `Hierarchy.replay`, a whole episode in one call.

use crate::arrays::{matrix, rows_to_array, to_array, with_vector};
use crate::errors::{argument, core};
use hsome_core::{
    Hierarchy, HistoricalMatch, Recall, RecallConfig, ReprimeEntry, RewardScope, SelectionWeights,
    StepView,
};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

self_cell::self_cell!(
    /// A recall and the hierarchy it borrows, owned together.
    struct Live {
        owner: Arc<Hierarchy>,
        #[covariant]
        dependent: Recall,
    }
    impl {Debug}
);

const KEYWORDS: &str = "recovery, period, reprime_threshold, reprime_entry, historical_match, \
                        reward, connection_radius, clamp_observation";

/// The weights and keywords of `Hierarchy.recall` and `Hierarchy.replay` as a recall's
/// settings, checked.
pub fn recall_config(
    weights: (f64, f64, f64),
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<RecallConfig> {
    let (lambda, psi, phi) = weights;
    let weights =
        SelectionWeights::new(lambda, psi, phi).map_err(|e| argument("weights", e.to_string()))?;
    let mut config = RecallConfig::new(weights);
    let mut reward = "global".to_owned();
    let mut radius = 0.0;
    for (key, value) in options.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        let bad = |e: PyErr| argument(&key, e.value(value.py()).to_string());
        match key.as_str() {
            "recovery" => config.recovery = value.extract().map_err(bad)?,
            "period" => config.period = value.extract().map_err(bad)?,
            "reprime_threshold" => config.reprime_threshold = value.extract().map_err(bad)?,
            "clamp_observation" => config.clamp_observation = value.extract().map_err(bad)?,
            "connection_radius" => radius = value.extract().map_err(bad)?,
            "reward" => reward = value.extract().map_err(bad)?,
            "historical_match" => {
                let name: String = value.extract().map_err(bad)?;
                config.historical_match = name
                    .parse::<HistoricalMatch>()
                    .map_err(|e| argument(&key, e))?;
            }
            "reprime_entry" => {
                let name: String = value.extract().map_err(bad)?;
                config.reprime_entry = ReprimeEntry::ALL
                    .into_iter()
                    .find(|e| e.name() == name)
                    .ok_or_else(|| {
                        argument(&key, format!("`{name}`: expected `start` or `phase`"))
                    })?;
            }
            other => {
                return Err(argument(
                    other,
                    format!("not an option of a recall; the options are {KEYWORDS}"),
                ));
            }
        }
    }
    config.reward = match reward.as_str() {
        "global" if radius != 0.0 => {
            return Err(argument(
                "connection_radius",
                "counts only with reward=\"successors\"",
            ));
        }
        "global" => RewardScope::Global,
        "successors" => RewardScope::Successors { radius },
        other => {
            return Err(argument(
                "reward",
                format!("`{other}`: expected `global` or `successors`"),
            ));
        }
    };
    config.check().map_err(core)?;
    Ok(config)
}

/// One reproduction over a hierarchy: `step(obs)` gives the command of the node that wins
/// under `obs`, and remembers it for the next step.
#[pyclass(module = "hsome", name = "Recall")]
#[derive(Debug)]
pub struct PyRecall {
    live: Live,
}

impl PyRecall {
    pub fn new(hierarchy: Arc<Hierarchy>, config: RecallConfig) -> PyResult<Self> {
        let live = Live::try_new(hierarchy, |h| Recall::new(h, config)).map_err(core)?;
        Ok(PyRecall { live })
    }
}

/// What one step decided, as `Recall.last` gives it.
#[pyclass(module = "hsome", name = "Step", frozen, get_all)]
#[derive(Debug)]
pub struct PyStep {
    /// The step's counter (0 for the first since the recall was made or reset).
    step: usize,
    /// The winning bottom node.
    winner: usize,
    /// Input match, historical match, discounted reward and activation potential of the
    /// winner.
    im: f64,
    hm: f64,
    dr: f64,
    ap: f64,
    /// The command executed (the winner's action after the recovery blend).
    command: Vec<f64>,
    /// The winner's action and the observation it expects.
    action: Vec<f64>,
    expected_observation: Vec<f64>,
    /// Whether the input re-primed the period at this step.
    reprimed: bool,
    /// The latest winner of every level, the bottom first (None: not active since reset).
    level_winners: Vec<Option<usize>>,
}

impl PyStep {
    fn of(view: &StepView<'_>) -> Self {
        PyStep {
            step: view.step,
            winner: view.winner,
            im: view.input_match,
            hm: view.historical_match,
            dr: view.discounted_reward,
            ap: view.activation_potential,
            command: view.command.to_vec(),
            action: view.action.to_vec(),
            expected_observation: view.expected_observation.to_vec(),
            reprimed: view.reprimed,
            level_winners: view.level_winners.to_vec(),
        }
    }
}

#[pymethods]
impl PyStep {
    fn __repr__(&self) -> String {
        format!(
            "Step({}: winner {}, IM {:.3}, HM {:.3}, DR {:.3}, AP {:.3})",
            self.step, self.winner, self.im, self.hm, self.dr, self.ap
        )
    }
}

#[pymethods]
impl PyRecall {
    /// The command (n_act,) of the node that wins under `obs` (n_obs,), one value per action
    /// channel, in the demonstrations' units.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.live.with_dependent_mut(|hierarchy, recall| {
            with_vector(obs, "obs", hierarchy.observation_names(), |values| {
                let step = recall.step(values).map_err(core)?;
                Ok(to_array(py, step.command))
            })
        })
    }

    /// Empties the short-term memory: the next step starts a new reproduction.
    fn reset(&mut self) {
        self.live.with_dependent_mut(|_, recall| recall.reset());
    }

    /// What the last step decided, or None before the first.
    #[getter]
    fn last(&self) -> Option<PyStep> {
        self.live
            .borrow_dependent()
            .last_step()
            .map(|v| PyStep::of(&v))
    }

    /// Steps taken since the recall was made or reset.
    #[getter]
    fn steps(&self) -> usize {
        self.live.borrow_dependent().steps()
    }

    /// The input match of every bottom node at the last step (0 where unoccupied).
    fn input_match<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.live.borrow_dependent().input_match())
    }

    /// The historical match of every bottom node at the last step.
    fn historical_match<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.live.borrow_dependent().historical_match())
    }

    /// The discounted reward of every bottom node at the last step.
    fn discounted_reward<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_array(py, self.live.borrow_dependent().discounted_reward())
    }

    /// The activation potential of every bottom node at the last step.
    fn activation_potential<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.live.borrow_dependent().activation_potential())
    }

    fn __repr__(&self) -> String {
        let recall = self.live.borrow_dependent();
        let w = recall.config().weights;
        format!(
            "Recall(weights λ {} ψ {} φ {}; {} steps taken)",
            w.lambda(),
            w.psi(),
            w.phi(),
            recall.steps()
        )
    }
}

/// `Hierarchy.replay`: a fresh recall stepped through every row of `obs`.
pub fn replay<'py>(
    py: Python<'py>,
    hierarchy: &Hierarchy,
    obs: &Bound<'py, PyAny>,
    config: RecallConfig,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let names = hierarchy.observation_names();
    let (rows, values) = matrix(obs, "obs", names, None)?;
    let na = hierarchy.action_dim();
    let no = names.len();
    let commands = py.detach(|| -> Result<Vec<f64>, (usize, hsome_core::HsomeError)> {
        let mut recall = Recall::new(hierarchy, config).map_err(|e| (0, e))?;
        let mut out = Vec::with_capacity(rows * na);
        for (t, row) in values.chunks_exact(no.max(1)).enumerate().take(rows) {
            let step = recall.step(row).map_err(|e| (t, e))?;
            out.extend_from_slice(step.command);
        }
        Ok(out)
    });
    let commands = commands.map_err(|(t, e)| argument(&format!("obs row {t}"), e.to_string()))?;
    rows_to_array(py, rows, na, commands)
}
