//! Hierarchy configuration: STM capacity, height, bottom SOM and sequence layers.

use serde::{Deserialize, Serialize};

use crate::error::HsomeError;
use crate::som::{Decay, Neighbourhood, Schedule};
use crate::stm::check_capacity;

/// Default STM capacity D (the paper uses 4 in every experiment).
pub const DEFAULT_STM_CAPACITY: usize = 4;
/// Default discount factor gamma of the expected discounted future reward (per step).
///
/// 0.99 gives a horizon of about 100 steps, the length of the paper's tapping demonstrations.
pub const DEFAULT_DISCOUNT: f64 = 0.99;

/// How a hierarchy is built. Deserialises from TOML/JSON with unknown keys rejected.
///
/// [`Default`] is the paper's tapping configuration (D = 4, bottom 12x12 with the paper's
/// schedule, sequence layers 8x8, 5x5, 4x4, 4x4, height derived from the data).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HierarchyConfig {
    /// STM capacity D, 1..=16 (default 4).
    #[serde(default = "default_stm_capacity")]
    pub stm_capacity: usize,
    /// Number of levels including the bottom. `None` derives it from the longest
    /// demonstration: the smallest `L >= 2` with `D^(L-1) >=` its length.
    #[serde(default)]
    pub height: Option<usize>,
    /// The bottom SOM.
    #[serde(default)]
    pub bottom: BottomConfig,
    /// Sizes of the sequence-encoding layers, lowest first. With an explicit height there
    /// must be exactly `height - 1`; with a derived height at least as many as needed (the
    /// lowest `height - 1` are used).
    pub layers: Vec<LayerShape>,
    /// Discount factor gamma in (0, 1] of the expected discounted future reward (default 0.99).
    #[serde(default = "default_discount")]
    pub discount: f64,
}

fn default_stm_capacity() -> usize {
    DEFAULT_STM_CAPACITY
}

fn default_discount() -> f64 {
    DEFAULT_DISCOUNT
}

impl Default for HierarchyConfig {
    fn default() -> Self {
        HierarchyConfig {
            stm_capacity: DEFAULT_STM_CAPACITY,
            height: None,
            bottom: BottomConfig::default(),
            layers: [(8, 8), (5, 5), (4, 4), (4, 4)]
                .into_iter()
                .map(|(rows, cols)| LayerShape { rows, cols })
                .collect(),
            discount: DEFAULT_DISCOUNT,
        }
    }
}

/// The size of one sequence-encoding layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerShape {
    /// Rows of the lattice.
    pub rows: usize,
    /// Columns of the lattice.
    pub cols: usize,
}

impl LayerShape {
    /// `rows * cols` (saturating: a shape read from a file is checked against
    /// [`MAX_LAYER_NODES`] before it is used, but asking must never overflow).
    pub fn nodes(&self) -> usize {
        self.rows.saturating_mul(self.cols)
    }
}

/// The bottom SOM: size, training schedule, seed and channel weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BottomConfig {
    /// Rows of the lattice (default 12).
    #[serde(default = "default_rows")]
    pub rows: usize,
    /// Columns of the lattice (default 12).
    #[serde(default = "default_rows")]
    pub cols: usize,
    /// Training steps, one random sample each (default 100,000).
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Initial learning rate (default 0.9).
    #[serde(default = "default_learning_rate")]
    pub learning_rate: f64,
    /// Neighbourhood function (default the paper's Moore schedule).
    #[serde(default = "default_neighbourhood")]
    pub neighbourhood: Neighbourhood,
    /// Decay of learning rate and width (default linear to zero).
    #[serde(default = "default_decay")]
    pub decay: Decay,
    /// Seed of the ChaCha8 generator used for initial weights and sample draws (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Relative weight of each channel in the bottom SOM's distance (default 1 each).
    #[serde(default)]
    pub channel_weights: ChannelWeights,
    /// How a channel's weight is shared among its dimensions (default the paper's plain
    /// concatenation, every dimension weighted alike).
    #[serde(default)]
    pub weighting: Weighting,
    /// The floating-point type the bottom SOM is trained in (default `f64`). `f32` trains
    /// about twice as many nodes a SIMD vector, so faster, with different maps
    /// (docs/performance.md, "Decisions in force"); the trained weights are kept as `f64`
    /// either way. Not written to a hierarchy file while it is the default, so files of
    /// `f64` hierarchies stay as they were.
    #[serde(default, skip_serializing_if = "Precision::is_f64")]
    pub precision: Precision,
}

/// The floating-point type of the bottom SOM's training ([`BottomConfig::precision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Double precision, the reference: every recorded result was trained so.
    #[default]
    F64,
    /// Single precision: the samples, the distance weights and the map's weights are
    /// rounded to `f32` for the training.
    F32,
}

impl Precision {
    fn is_f64(&self) -> bool {
        *self == Precision::F64
    }
}

/// How the bottom SOM's distance weighs a channel's dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// Every dimension of a channel gets the channel's weight, so a channel weighs as many
    /// times as it has dimensions (the paper's concatenated sample).
    #[default]
    PerDimension,
    /// A channel's weight is shared equally among its dimensions, so each channel (the
    /// observation, the action, the reward) weighs its `channel_weights` value in total,
    /// whatever its dimension: with 2 observation and 10 action values, each observation
    /// dimension weighs 5 times an action dimension.
    Balanced,
}

impl BottomConfig {
    /// The weight of each dimension of a sample with `observation` and `action` values and
    /// one reward, in the bottom SOM's distance (observation first, as samples are laid out).
    pub fn dimension_weights(&self, observation: usize, action: usize) -> Vec<f64> {
        let cw = self.channel_weights;
        let share = |n: usize| match self.weighting {
            Weighting::PerDimension => 1.0,
            Weighting::Balanced => 1.0 / n.max(1) as f64,
        };
        let (o, a, r) = (
            cw.observation * share(observation),
            cw.action * share(action),
            cw.reward,
        );
        std::iter::repeat_n(o, observation)
            .chain(std::iter::repeat_n(a, action))
            .chain([r])
            .collect()
    }
}

fn default_rows() -> usize {
    12
}
fn default_steps() -> usize {
    100_000
}
fn default_learning_rate() -> f64 {
    0.9
}
fn default_neighbourhood() -> Neighbourhood {
    Neighbourhood::Moore
}
fn default_decay() -> Decay {
    Decay::Linear
}

impl Default for BottomConfig {
    fn default() -> Self {
        BottomConfig {
            rows: default_rows(),
            cols: default_rows(),
            steps: default_steps(),
            learning_rate: default_learning_rate(),
            neighbourhood: default_neighbourhood(),
            decay: default_decay(),
            seed: 0,
            channel_weights: ChannelWeights::default(),
            weighting: Weighting::default(),
            precision: Precision::default(),
        }
    }
}

impl BottomConfig {
    /// The training schedule these settings describe.
    pub fn schedule(&self) -> Schedule {
        Schedule {
            learning_rate: self.learning_rate,
            neighbourhood: self.neighbourhood,
            decay: self.decay,
        }
    }
}

/// Weights of the three channels of a bottom sample in the SOM's distance. Each dimension is
/// scaled to [0, 1] first; the squared difference in a dimension is then multiplied by its
/// channel's weight. A weight of 0 leaves the channel out of the best-matching-unit search
/// (the nodes still learn its values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelWeights {
    /// Weight of every observation dimension (default 1).
    #[serde(default = "one")]
    pub observation: f64,
    /// Weight of every action dimension (default 1).
    #[serde(default = "one")]
    pub action: f64,
    /// Weight of the reward (default 1).
    #[serde(default = "one")]
    pub reward: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for ChannelWeights {
    fn default() -> Self {
        ChannelWeights {
            observation: 1.0,
            action: 1.0,
            reward: 1.0,
        }
    }
}

impl HierarchyConfig {
    /// Checks every value that does not depend on the data.
    pub fn validate(&self) -> Result<(), HsomeError> {
        check_capacity(self.stm_capacity)?;
        if let Some(h) = self.height {
            if h < 2 {
                return Err(HsomeError::config(
                    "height",
                    format!(
                        "a hierarchy needs the bottom layer and at least one sequence layer \
                         (height >= 2), got {h}"
                    ),
                ));
            }
            if self.layers.len() != h - 1 {
                return Err(HsomeError::config(
                    "layers",
                    format!(
                        "height {h} needs exactly {} sequence layers, {} are configured",
                        h - 1,
                        self.layers.len()
                    ),
                ));
            }
        }
        if self.layers.is_empty() {
            return Err(HsomeError::config(
                "layers",
                "at least one sequence-encoding layer is needed",
            ));
        }
        for (i, layer) in self.layers.iter().enumerate() {
            check_lattice(&format!("layers[{i}]"), layer.rows, layer.cols)?;
        }
        if !(self.discount.is_finite() && self.discount > 0.0 && self.discount <= 1.0) {
            return Err(HsomeError::config(
                "discount",
                format!("must be in (0, 1], got {}", crate::readable(self.discount)),
            ));
        }
        let b = &self.bottom;
        check_lattice("bottom", b.rows, b.cols)?;
        if !(1..=MAX_BOTTOM_STEPS).contains(&b.steps) {
            return Err(HsomeError::config(
                "bottom.steps",
                format!(
                    "the bottom SOM trains for 1 to {MAX_BOTTOM_STEPS} steps (the paper: \
                     100,000), got {}",
                    b.steps
                ),
            ));
        }
        b.schedule().validate("bottom.")?;
        let w = b.channel_weights;
        for (name, v) in [
            ("observation", w.observation),
            ("action", w.action),
            ("reward", w.reward),
        ] {
            // A weight near f64::MAX turns every distance into infinity.
            if !(v.is_finite() && (0.0..=1e6).contains(&v)) {
                return Err(HsomeError::config(
                    format!("bottom.channel_weights.{name}"),
                    format!(
                        "must be a number between 0 and 1e6, got {}",
                        crate::readable(v)
                    ),
                ));
            }
        }
        if w.observation + w.action + w.reward <= 0.0 {
            return Err(HsomeError::config(
                "bottom.channel_weights",
                "at least one channel weight must be > 0",
            ));
        }
        Ok(())
    }

    /// The number of levels (bottom included) for demonstrations whose longest has
    /// `longest` samples, checking that they fit and that enough layers are configured.
    pub fn resolve_height(&self, longest: usize) -> Result<usize, HsomeError> {
        let d = self.stm_capacity;
        let fits = |h: usize| span(d, h - 1) >= longest as u128;
        // With D = 1 no height is enough: say so whether or not a height is set.
        if d == 1 && longest > 1 {
            return Err(HsomeError::config(
                "stm_capacity",
                format!(
                    "with D = 1 a hierarchy of any height encodes only 1 step, but the \
                     longest demonstration has {longest}; raise stm_capacity"
                ),
            ));
        }
        match self.height {
            Some(h) => {
                if !fits(h) {
                    return Err(HsomeError::config(
                        "height",
                        format!(
                            "a hierarchy of height {h} with D = {d} encodes sequences of at most \
                             {} steps, but the longest demonstration has {longest}; raise the \
                             height or leave it out to derive it",
                            span(d, h - 1)
                        ),
                    ));
                }
                Ok(h)
            }
            None => {
                let mut h = 2;
                while !fits(h) {
                    h += 1;
                }
                if self.layers.len() < h - 1 {
                    return Err(HsomeError::config(
                        "layers",
                        format!(
                            "the longest demonstration has {longest} steps, which with D = {d} \
                             needs height {h} ({} sequence layers), but only {} are configured",
                            h - 1,
                            self.layers.len()
                        ),
                    ));
                }
                Ok(h)
            }
        }
    }
}

/// `D^levels` (saturating), the number of bottom steps one node at level `levels` spans.
pub(crate) fn span(d: usize, levels: usize) -> u128 {
    let mut s: u128 = 1;
    for _ in 0..levels {
        s = s.saturating_mul(d as u128);
    }
    s
}

/// Most nodes of one layer: a 1024x1024 map, whose bottom weights for a 30-dimensional
/// sample take 250 MB.
pub const MAX_LAYER_NODES: usize = 1 << 20;
/// Most training steps of the bottom SOM: 1000 times the paper's, a few minutes here.
pub const MAX_BOTTOM_STEPS: usize = 100_000_000;

pub(crate) fn check_lattice(field: &str, rows: usize, cols: usize) -> Result<(), HsomeError> {
    if rows == 0 || cols == 0 {
        return Err(HsomeError::config(
            field,
            format!("a layer needs at least one row and one column, got {rows}x{cols}"),
        ));
    }
    if rows.checked_mul(cols).is_none_or(|n| n > MAX_LAYER_NODES) {
        return Err(HsomeError::config(
            field,
            format!(
                "{rows}x{cols} is too large (at most {MAX_LAYER_NODES} nodes per layer, e.g. \
                 1024x1024)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn config(json: &str) -> Result<HierarchyConfig, String> {
        let c: HierarchyConfig = serde_json::from_str(json).map_err(|e| e.to_string())?;
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }

    #[test]
    fn defaults_fill_missing_fields() {
        let c = config(r#"{"layers":[{"rows":3,"cols":3}]}"#).unwrap();
        assert_eq!(c.stm_capacity, 4);
        assert_eq!(c.discount, DEFAULT_DISCOUNT);
        assert_eq!(c.bottom, BottomConfig::default());
        assert_eq!(c.bottom.steps, 100_000);
        assert_eq!(c.bottom.neighbourhood, Neighbourhood::Moore);
    }

    #[test]
    fn tagged_neighbourhood_and_decay_parse() {
        let c = config(
            r#"{"layers":[{"rows":3,"cols":3}],
                "bottom":{"neighbourhood":{"kind":"gaussian","sigma":3.0},
                          "decay":{"kind":"exponential","time_constant":100.0}}}"#,
        )
        .unwrap();
        assert_eq!(
            c.bottom.neighbourhood,
            Neighbourhood::Gaussian { sigma: 3.0 }
        );
        assert_eq!(
            c.bottom.decay,
            Decay::Exponential {
                time_constant: 100.0
            }
        );
    }

    #[test]
    fn precision_is_written_only_when_it_is_not_the_default() {
        let c = config(r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"precision":"f32"}}"#).unwrap();
        assert_eq!(c.bottom.precision, Precision::F32);
        let json = serde_json::to_string(&c).unwrap();
        assert!(json.contains(r#""precision":"f32""#), "{json}");
        let c = config(r#"{"layers":[{"rows":3,"cols":3}]}"#).unwrap();
        assert_eq!(c.bottom.precision, Precision::F64);
        let json = serde_json::to_string(&c).unwrap();
        assert!(!json.contains("precision"), "{json}");
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let e = config(r#"{"layers":[{"rows":3,"cols":3}],"stm_capcity":4}"#).unwrap_err();
        assert!(e.contains("stm_capcity"), "{e}");
        let e = config(
            r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"neighbourhood":{"kind":"gaussian","sigma":1,"x":2}}}"#,
        )
        .unwrap_err();
        assert!(e.contains('x'), "{e}");
    }

    #[test]
    fn out_of_range_values_name_their_field() {
        for (json, field) in [
            (
                r#"{"layers":[{"rows":3,"cols":3}],"stm_capacity":0}"#,
                "stm_capacity",
            ),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"stm_capacity":17}"#,
                "stm_capacity",
            ),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"discount":1.5}"#,
                "discount",
            ),
            (r#"{"layers":[{"rows":0,"cols":3}]}"#, "layers[0]"),
            (r#"{"layers":[]}"#, "layers"),
            (r#"{"layers":[{"rows":3,"cols":3}],"height":3}"#, "layers"),
            (r#"{"layers":[{"rows":3,"cols":3}],"height":1}"#, "height"),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"steps":0}}"#,
                "bottom.steps",
            ),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"learning_rate":-1}}"#,
                "bottom.learning_rate",
            ),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"neighbourhood":{"kind":"bubble","sigma":0}}}"#,
                "bottom.neighbourhood.sigma",
            ),
            (
                r#"{"layers":[{"rows":3,"cols":3}],"bottom":{"channel_weights":{"reward":-1}}}"#,
                "bottom.channel_weights.reward",
            ),
        ] {
            let e = config(json).unwrap_err();
            assert!(e.contains(field), "{json}: {e}");
        }
    }

    #[test]
    fn height_is_derived_from_the_longest_demonstration() {
        let c = HierarchyConfig::default();
        // The paper: 102 samples with D = 4 need height 5 (4^4 = 256 >= 102 > 64).
        assert_eq!(c.resolve_height(102).unwrap(), 5);
        assert_eq!(c.resolve_height(64).unwrap(), 4);
        assert_eq!(c.resolve_height(1).unwrap(), 2);
        assert_eq!(c.resolve_height(4).unwrap(), 2);
        assert_eq!(c.resolve_height(5).unwrap(), 3);
        // 4^5 = 1024 would need 5 sequence layers; only 4 configured.
        assert!(c.resolve_height(300).is_err());
        let explicit = HierarchyConfig {
            height: Some(3),
            layers: c.layers[..2].to_vec(),
            ..c
        };
        assert!(explicit.resolve_height(16).is_ok());
        assert!(explicit.resolve_height(17).is_err());
    }
}
