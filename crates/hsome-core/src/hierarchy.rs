//! The trained hierarchy: HSOME's long-term memory. Immutable after training.

use std::collections::HashSet;

use crate::config::{HierarchyConfig, LayerShape, Precision};
use crate::demonstration::{Demonstration, TrainingSet, check_names};
use crate::error::HsomeError;
use crate::reward::bottom_values;
use crate::sequence::{SequenceLevel, encode};
use crate::som::Som;

/// Per-dimension min-max scaling of a bottom sample `[observation | action | reward]`:
/// `scaled = (x - offset) / scale` with `offset` the minimum over all demonstration samples
/// and `scale` the range (1 for a constant dimension, so nothing divides by zero).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Scaling {
    pub(crate) offset: Vec<f64>,
    pub(crate) scale: Vec<f64>,
}

impl Scaling {
    fn from_data(set: &TrainingSet) -> Scaling {
        let dim = set.observation_names().len() + set.action_names().len() + 1;
        let mut lo = vec![f64::INFINITY; dim];
        let mut hi = vec![f64::NEG_INFINITY; dim];
        for demo in set.demonstrations() {
            for s in &demo.samples {
                let values = s.observation.iter().chain(&s.action).chain([&s.reward]);
                for (k, &v) in values.enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
        }
        let scale = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| {
                let range = h - l;
                if range > 0.0 && range.is_finite() {
                    range
                } else {
                    1.0
                }
            })
            .collect();
        Scaling { offset: lo, scale }
    }

    fn scale_into(&self, values: impl Iterator<Item = f64>, out: &mut Vec<f64>) {
        for (k, v) in values.enumerate() {
            out.push((v - self.offset[k]) / self.scale[k]);
        }
    }
}

/// What a hierarchy file stores: everything else is derived (and re-derived on load).
#[derive(Debug, Clone)]
pub(crate) struct StoredHierarchy {
    pub(crate) config: HierarchyConfig,
    pub(crate) observation_names: Vec<String>,
    pub(crate) action_names: Vec<String>,
    pub(crate) scaling: Scaling,
    pub(crate) bottom_shape: LayerShape,
    /// Scaled weights, `node * dim + k`, `dim = obs + act + 1`.
    pub(crate) bottom_weights: Vec<f64>,
    /// Immediate reward `r_j` per bottom node: the highest reward of the demonstration samples
    /// the node won during sequence encoding (0 for nodes that never won).
    pub(crate) bottom_rewards: Vec<f64>,
    /// Windows of every sequence level, lowest first.
    pub(crate) levels: Vec<(LayerShape, Vec<Vec<u32>>)>,
}

/// A trained HSOME hierarchy (the model, in MuJoCo's model/data split): bottom SOM, sequence
/// layers and reward values. Immutable, `Send + Sync`; share one `&Hierarchy` between any
/// number of [`crate::Recall`]s.
#[derive(Debug, Clone)]
pub struct Hierarchy {
    pub(crate) stored: StoredHierarchy,
    pub(crate) d: usize,
    pub(crate) obs_dim: usize,
    pub(crate) act_dim: usize,
    pub(crate) levels: Vec<SequenceLevel>,
    pub(crate) occupied: Vec<usize>,
    /// Scaled observation part of every bottom node, `node * obs_dim + k`.
    pub(crate) obs_scaled: Vec<f64>,
    /// The same for the occupied nodes only, dimension-major: `k * occupied.len() + i` for
    /// `occupied[i]`, so the reproduction's input match runs down contiguous lanes.
    pub(crate) occupied_obs: Vec<f64>,
    /// `DR` of `occupied[i]` at `i`.
    pub(crate) occupied_dr: Vec<f64>,
    pub(crate) obs_unscaled: Vec<f64>,
    pub(crate) act_unscaled: Vec<f64>,
    pub(crate) reward_unscaled: Vec<f64>,
    /// `V(j)`, the highest expected discounted future reward of bottom node j.
    pub(crate) value: Vec<f64>,
    /// `V` min-max scaled to [0, 1] over the occupied nodes (DR of Eq. 4).
    pub(crate) dr: Vec<f64>,
    /// For every bottom node, the bottom nodes that follow it somewhere in the encoded
    /// demonstrations, ascending (docs/training.md §5, "Successors").
    pub(crate) successors: Vec<Vec<u32>>,
    /// For each action channel, the observation channel of the same name.
    pub(crate) act_to_obs: Vec<Option<usize>>,
}

impl Hierarchy {
    /// Trains a hierarchy: scales the data, trains the bottom SOM on random samples
    /// (deterministic for a given `config.bottom.seed`), encodes every demonstration into
    /// the sequence layers and computes the reward values.
    pub fn train(config: &HierarchyConfig, set: &TrainingSet) -> Result<Hierarchy, HsomeError> {
        config.validate()?;
        let height = config.resolve_height(set.longest())?;
        let (no, na) = (set.observation_names().len(), set.action_names().len());
        let dim = no + na + 1;
        let scaling = Scaling::from_data(set);
        let total: usize = set.demonstrations().iter().map(|d| d.len()).sum();
        let mut data = Vec::with_capacity(total * dim);
        for demo in set.demonstrations() {
            for s in &demo.samples {
                let values = s.observation.iter().chain(&s.action).chain([&s.reward]);
                scaling.scale_into(values.copied(), &mut data);
            }
        }
        let distance_weights = config.bottom.dimension_weights(no, na);
        let b = &config.bottom;
        // A second, independent stream for the sample draws.
        let draw_seed = b.seed ^ 0x9E37_79B9_7F4A_7C15;
        let som = match b.precision {
            Precision::F64 => {
                let mut som = Som::<f64>::new(b.rows, b.cols, dim, b.seed)?;
                som.train_random_weighted(
                    &data,
                    b.steps,
                    &b.schedule(),
                    draw_seed,
                    Some(&distance_weights),
                )?;
                som
            }
            Precision::F32 => {
                // The same initial weights and draws, rounded to f32; the encoding below
                // and the recall use the trained weights widened back to f64.
                let narrow = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
                let mut som = Som::<f32>::new(b.rows, b.cols, dim, b.seed)?;
                som.train_random_weighted(
                    &narrow(&data),
                    b.steps,
                    &b.schedule(),
                    draw_seed,
                    Some(&narrow(&distance_weights)),
                )?;
                let wide = som.to_node_major().iter().map(|&w| f64::from(w)).collect();
                Som::<f64>::from_weights(b.rows, b.cols, dim, wide)?
            }
        };

        let n0 = som.len();
        let mut rewards = vec![f64::NEG_INFINITY; n0];
        let mut winners = Vec::with_capacity(set.demonstrations().len());
        let mut offset = 0;
        for demo in set.demonstrations() {
            let mut w = Vec::with_capacity(demo.len());
            for s in &demo.samples {
                let x = &data[offset * dim..(offset + 1) * dim];
                let j = som.winner_weighted(x, &distance_weights);
                rewards[j] = rewards[j].max(s.reward);
                w.push(j as u32);
                offset += 1;
            }
            winners.push(w);
        }
        for r in &mut rewards {
            if !r.is_finite() {
                *r = 0.0;
            }
        }
        let layers = &config.layers[..height - 1];
        let levels = encode(&winners, config.stm_capacity, n0, layers)?;
        let stored = StoredHierarchy {
            config: config.clone(),
            observation_names: set.observation_names().to_vec(),
            action_names: set.action_names().to_vec(),
            scaling,
            bottom_shape: LayerShape {
                rows: b.rows,
                cols: b.cols,
            },
            bottom_weights: som.to_node_major(),
            bottom_rewards: rewards,
            levels: levels
                .iter()
                .map(|l| {
                    let windows = (0..l.used()).map(|n| l.window(n).to_vec()).collect();
                    (l.shape, windows)
                })
                .collect(),
        };
        Hierarchy::assemble(stored)
    }

    /// Validates a stored hierarchy and derives everything the reproduction needs. Used by
    /// training and by loading, so a file is held to exactly the invariants training creates.
    pub(crate) fn assemble(stored: StoredHierarchy) -> Result<Hierarchy, HsomeError> {
        let bad = |m: String| HsomeError::format(m);
        let config = &stored.config;
        config.validate()?;
        check_names("observation", &stored.observation_names)?;
        check_names("action", &stored.action_names)?;
        let d = config.stm_capacity;
        let (no, na) = (stored.observation_names.len(), stored.action_names.len());
        if no == 0 {
            return Err(bad("at least one observation channel is needed".into()));
        }
        let dim = no + na + 1;
        let s = &stored.scaling;
        if s.offset.len() != dim || s.scale.len() != dim {
            return Err(bad(format!(
                "scaling must have {dim} values (observations + actions + reward), has {} offsets and {} scales",
                s.offset.len(),
                s.scale.len()
            )));
        }
        if s.offset.iter().any(|v| !v.is_finite())
            || s.scale.iter().any(|v| !(v.is_finite() && *v > 0.0))
        {
            return Err(bad(
                "scaling offsets must be finite and scales finite and > 0".into(),
            ));
        }
        for (what, values) in [("offset", &s.offset), ("scale", &s.scale)] {
            if let Some((k, v)) = beyond(values) {
                return Err(bad(format!(
                    "scaling {what} {k} is {v:e}, beyond the ±{MAX_MAGNITUDE:e} training can \
                     produce"
                )));
            }
        }
        let shape = stored.bottom_shape;
        if shape
            != (LayerShape {
                rows: config.bottom.rows,
                cols: config.bottom.cols,
            })
        {
            return Err(bad(format!(
                "bottom layer is {}x{} but its configuration says {}x{}",
                shape.rows, shape.cols, config.bottom.rows, config.bottom.cols
            )));
        }
        let n0 = shape.nodes();
        if stored.bottom_weights.len() != n0 * dim {
            return Err(bad(format!(
                "bottom layer has {} weight values, {n0} nodes of dimension {dim} need {}",
                stored.bottom_weights.len(),
                n0 * dim
            )));
        }
        if let Some(i) = stored.bottom_weights.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "bottom node {} has a non-finite weight",
                i / dim
            )));
        }
        // Squared distances to such a weight would overflow into infinity, and every match
        // of the recall into NaN.
        if let Some((i, v)) = beyond(&stored.bottom_weights) {
            return Err(bad(format!(
                "bottom node {} weight {} is {v:e}, beyond the ±{MAX_MAGNITUDE:e} training can \
                 produce (its squared distances would overflow)",
                i / dim,
                i % dim
            )));
        }
        if stored.bottom_rewards.len() != n0 {
            return Err(bad(format!(
                "bottom layer has {} rewards for {n0} nodes",
                stored.bottom_rewards.len()
            )));
        }
        if stored.bottom_rewards.iter().any(|v| !v.is_finite()) {
            return Err(bad("bottom rewards must be finite".into()));
        }
        if let Some((i, v)) = beyond(&stored.bottom_rewards) {
            return Err(bad(format!(
                "bottom node {i}'s reward is {v:e}, beyond the ±{MAX_MAGNITUDE:e} training can \
                 produce"
            )));
        }
        let height = stored.levels.len() + 1;
        if stored.levels.is_empty() {
            return Err(bad("a hierarchy needs at least one sequence level".into()));
        }
        if let Some(h) = config.height
            && h != height
        {
            return Err(bad(format!(
                "configuration says height {h} but the file has {height} levels"
            )));
        }
        if config.layers.len() < stored.levels.len() {
            return Err(bad(format!(
                "the file has {} sequence levels but its configuration only {} layers",
                stored.levels.len(),
                config.layers.len()
            )));
        }
        let mut levels = Vec::with_capacity(stored.levels.len());
        let mut below = n0;
        for (i, (shape, windows)) in stored.levels.iter().enumerate() {
            let l = i + 1;
            if *shape != config.layers[i] {
                return Err(bad(format!(
                    "level {l} is {}x{} but its configuration says {}x{}",
                    shape.rows, shape.cols, config.layers[i].rows, config.layers[i].cols
                )));
            }
            if windows.is_empty() {
                return Err(bad(format!("level {l} has no occupied node")));
            }
            if windows.len() > shape.nodes() {
                return Err(bad(format!(
                    "level {l} has {} occupied nodes but only {} nodes",
                    windows.len(),
                    shape.nodes()
                )));
            }
            let mut seen = HashSet::with_capacity(windows.len());
            let mut referenced = vec![false; below];
            for (n, w) in windows.iter().enumerate() {
                if w.is_empty() || w.len() > d {
                    return Err(bad(format!(
                        "node {n} of level {l} stores {} winners; it must store 1 to D = {d}",
                        w.len()
                    )));
                }
                for &c in w {
                    if c as usize >= below {
                        return Err(bad(format!(
                            "node {n} of level {l} refers to node {c} of level {}, which has only {below} {}",
                            l - 1,
                            if l == 1 { "nodes" } else { "occupied nodes" }
                        )));
                    }
                    referenced[c as usize] = true;
                }
                if l > 1 {
                    let prev: &SequenceLevel = &levels[i - 1];
                    if let Some(k) = w[..w.len() - 1]
                        .iter()
                        .position(|&c| prev.window(c as usize).len() < d)
                    {
                        return Err(bad(format!(
                            "node {n} of level {l} has a partial window of level {} at position {k}; \
                             partial windows end a demonstration, so they can only come last",
                            l - 1
                        )));
                    }
                }
                if !seen.insert(w.as_slice()) {
                    return Err(bad(format!(
                        "node {n} of level {l} repeats the window of an earlier node (training reuses nodes)"
                    )));
                }
            }
            if l > 1
                && let Some(orphan) = referenced.iter().position(|r| !r)
            {
                return Err(bad(format!(
                    "node {orphan} of level {} is not part of any window of level {l}",
                    l - 1
                )));
            }
            let level = SequenceLevel::from_windows(*shape, d, windows);
            below = level.used();
            levels.push(level);
        }
        let mut occupied: Vec<usize> = {
            let mut set = vec![false; n0];
            for n in 0..levels[0].used() {
                for &c in levels[0].window(n) {
                    set[c as usize] = true;
                }
            }
            (0..n0).filter(|&j| set[j]).collect()
        };
        occupied.shrink_to_fit();

        let mut obs_scaled = Vec::with_capacity(n0 * no);
        let mut obs_unscaled = Vec::with_capacity(n0 * no);
        let mut act_unscaled = Vec::with_capacity(n0 * na);
        let mut reward_unscaled = Vec::with_capacity(n0);
        for w in stored.bottom_weights.chunks_exact(dim) {
            for (k, &v) in w.iter().enumerate() {
                let u = s.offset[k] + s.scale[k] * v;
                if k < no {
                    obs_scaled.push(v);
                    obs_unscaled.push(u);
                } else if k < no + na {
                    act_unscaled.push(u);
                } else {
                    reward_unscaled.push(u);
                }
            }
        }
        let value = bottom_values(config.discount, &stored.bottom_rewards, &levels);
        let successors = successors(n0, &levels);
        let (lo, hi) = occupied
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &j| {
                (lo.min(value[j]), hi.max(value[j]))
            });
        let mut dr = vec![0.0; n0];
        if hi > lo {
            for &j in &occupied {
                dr[j] = (value[j] - lo) / (hi - lo);
            }
        }
        let occupied_obs = (0..no)
            .flat_map(|k| occupied.iter().map(move |&j| (j, k)))
            .map(|(j, k)| obs_scaled[j * no + k])
            .collect();
        let occupied_dr = occupied.iter().map(|&j| dr[j]).collect();
        let act_to_obs = stored
            .action_names
            .iter()
            .map(|a| stored.observation_names.iter().position(|o| o == a))
            .collect();
        Ok(Hierarchy {
            d,
            obs_dim: no,
            act_dim: na,
            levels,
            occupied,
            obs_scaled,
            occupied_obs,
            occupied_dr,
            obs_unscaled,
            act_unscaled,
            reward_unscaled,
            value,
            dr,
            successors,
            act_to_obs,
            stored,
        })
    }

    /// The configuration the hierarchy was trained with.
    pub fn config(&self) -> &HierarchyConfig {
        &self.stored.config
    }

    /// STM capacity D.
    pub fn stm_capacity(&self) -> usize {
        self.d
    }

    /// Number of levels, the bottom included.
    pub fn height(&self) -> usize {
        self.levels.len() + 1
    }

    /// Names of the observation channels.
    pub fn observation_names(&self) -> &[String] {
        &self.stored.observation_names
    }

    /// Names of the action channels.
    pub fn action_names(&self) -> &[String] {
        &self.stored.action_names
    }

    /// The range observation channel `k` covered in the demonstrations, `(lowest,
    /// highest)`; `(v, v + 1)` for a channel they held at `v` (its scale is then 1). A
    /// reading far outside it is one the hierarchy never saw (see `clamp_observation`).
    ///
    /// # Panics
    /// If `k >= self.observation_dim()`.
    pub fn observation_range(&self, k: usize) -> (f64, f64) {
        let s = &self.stored.scaling;
        (s.offset[k], s.offset[k] + s.scale[k])
    }

    /// Number of observation dimensions.
    pub fn observation_dim(&self) -> usize {
        self.obs_dim
    }

    /// Number of action dimensions.
    pub fn action_dim(&self) -> usize {
        self.act_dim
    }

    /// `(rows, cols)` of level `level` (0 = bottom).
    ///
    /// # Panics
    /// If `level >= self.height()`.
    pub fn level_shape(&self, level: usize) -> LayerShape {
        if level == 0 {
            self.stored.bottom_shape
        } else {
            self.levels[level - 1].shape
        }
    }

    /// Number of nodes of every level, bottom first.
    pub fn level_sizes(&self) -> Vec<usize> {
        (0..self.height())
            .map(|l| self.level_shape(l).nodes())
            .collect()
    }

    /// Number of occupied nodes of every level, bottom first (for the bottom: the nodes that
    /// won at least once during sequence encoding, the reproduction candidates).
    pub fn occupied_counts(&self) -> Vec<usize> {
        std::iter::once(self.occupied.len())
            .chain(self.levels.iter().map(SequenceLevel::used))
            .collect()
    }

    /// The bottom nodes that are reproduction candidates, ascending.
    ///
    /// The per-node accessors below take a bottom node index `< level_shape(0).nodes()` and
    /// panic on a larger one.
    pub fn occupied(&self) -> &[usize] {
        &self.occupied
    }

    /// Observation part of bottom node `node`'s weights, in the data's units.
    pub fn node_observation(&self, node: usize) -> &[f64] {
        &self.obs_unscaled[node * self.obs_dim..(node + 1) * self.obs_dim]
    }

    /// Action part of bottom node `node`'s weights, in the data's units.
    pub fn node_action(&self, node: usize) -> &[f64] {
        &self.act_unscaled[node * self.act_dim..(node + 1) * self.act_dim]
    }

    /// Reward part of bottom node `node`'s weights, in the data's units.
    pub fn node_reward_weight(&self, node: usize) -> f64 {
        self.reward_unscaled[node]
    }

    /// Immediate reward `r_j` used by the reward propagation: the highest reward of the
    /// demonstration samples that node `node` won during sequence encoding.
    pub fn node_reward(&self, node: usize) -> f64 {
        self.stored.bottom_rewards[node]
    }

    /// `V(j)`: the highest expected discounted future reward of bottom node `node`.
    pub fn expected_return(&self, node: usize) -> f64 {
        self.value[node]
    }

    /// DR of bottom node `node`: `V` scaled to [0, 1] over the occupied nodes.
    pub fn discounted_reward(&self, node: usize) -> f64 {
        self.dr[node]
    }

    /// The bottom nodes that follow bottom node `node` somewhere in the encoded
    /// demonstrations (its transitions in the level-1 windows, chained across window
    /// boundaries through the levels above), ascending.
    pub fn successors(&self, node: usize) -> &[u32] {
        &self.successors[node]
    }

    /// The window stored in node `node` of sequence level `level` (>= 1): the winners of
    /// level `level - 1`, oldest first.
    ///
    /// # Panics
    /// If `level` is 0 or too high, or `node` is not occupied.
    pub fn node_window(&self, level: usize, node: usize) -> &[u32] {
        self.levels[level - 1].window(node)
    }

    /// For every bottom node, the steps of `demo` it wins under the training distance (empty
    /// for nodes that win none): which moments of a demonstration a reproduction's winner
    /// stands for.
    pub fn encoded_steps(&self, demo: &Demonstration) -> Result<Vec<Vec<usize>>, HsomeError> {
        let mut steps = vec![Vec::new(); self.level_shape(0).nodes()];
        for (t, s) in demo.samples.iter().enumerate() {
            steps[self.bottom_winner(&s.observation, &s.action, s.reward)?].push(t);
        }
        Ok(steps)
    }

    fn sample_dim(&self) -> usize {
        self.obs_dim + self.act_dim + 1
    }

    /// The bottom node that wins a sample under the training distance (the node sequence
    /// encoding would activate for it).
    pub fn bottom_winner(
        &self,
        observation: &[f64],
        action: &[f64],
        reward: f64,
    ) -> Result<usize, HsomeError> {
        if observation.len() != self.obs_dim || action.len() != self.act_dim {
            return Err(HsomeError::TrainingSet(format!(
                "sample has {} observation and {} action values, the hierarchy has {} and {}",
                observation.len(),
                action.len(),
                self.obs_dim,
                self.act_dim
            )));
        }
        let dim = self.sample_dim();
        let s = &self.stored.scaling;
        let weights = self
            .stored
            .config
            .bottom
            .dimension_weights(self.obs_dim, self.act_dim);
        let mut best = (f64::INFINITY, 0);
        for (j, w) in self.stored.bottom_weights.chunks_exact(dim).enumerate() {
            let mut dist = 0.0;
            for (k, v) in observation
                .iter()
                .chain(action)
                .chain([&reward])
                .enumerate()
            {
                let x = (v - s.offset[k]) / s.scale[k];
                dist += weights[k] * (x - w[k]) * (x - w[k]);
            }
            if dist < best.0 {
                best = (dist, j);
            }
        }
        Ok(best.1)
    }
}

/// Every top window expanded to the bottom sequence it encodes (a demonstration, as the
/// hierarchy holds it); each consecutive pair is a transition.
fn successors(n0: usize, levels: &[SequenceLevel]) -> Vec<Vec<u32>> {
    fn expand(levels: &[SequenceLevel], l: usize, n: u32, out: &mut Vec<u32>) {
        if l == 0 {
            out.push(n);
        } else {
            for &c in levels[l - 1].window(n as usize) {
                expand(levels, l - 1, c, out);
            }
        }
    }
    let mut next = vec![Vec::new(); n0];
    let top = levels.len();
    let mut sequence = Vec::new();
    for n in 0..levels[top - 1].used() {
        sequence.clear();
        expand(levels, top, n as u32, &mut sequence);
        for pair in sequence.windows(2) {
            next[pair[0] as usize].push(pair[1]);
        }
    }
    for s in &mut next {
        s.sort_unstable();
        s.dedup();
    }
    next
}
/// Largest magnitude a stored number may have. Training keeps weights within the scaled
/// data (about 0 to 1, times a channel weight of at most 10^6) and scales within the data's
/// ranges (demonstrations are refused beyond ±10^12); a larger number in a file is
/// corruption or forgery, whose squared distances would overflow.
pub const MAX_MAGNITUDE: f64 = 1e15;

/// The first value beyond [`MAX_MAGNITUDE`], with its index.
fn beyond(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .copied()
        .enumerate()
        .find(|(_, v)| v.abs() > MAX_MAGNITUDE)
}
