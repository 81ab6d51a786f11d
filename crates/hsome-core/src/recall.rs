//! Reproduction (paper III-D, III-E, III-F): the short-term memory of one trial.
//!
//! A [`Recall`] borrows an immutable [`Hierarchy`] and owns every buffer a step needs, all
//! allocated in [`Recall::new`]; [`Recall::step`] does not touch the heap.

use serde::{Deserialize, Serialize};

use crate::error::{HsomeError, readable};
use crate::hierarchy::Hierarchy;
use crate::range;
use crate::stm::{MAX_STM_CAPACITY, Memory, NO_WINNER};

/// The weights of Eq. 4: `AP = lambda * IM + psi * HM + phi * DR` (λ, ψ and φ in the
/// paper; `lambda`, `psi` and `phi` in scenario files too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionWeights {
    lambda: f64,
    psi: f64,
    phi: f64,
}

impl SelectionWeights {
    /// Each weight must be finite and >= 0, and they must sum to 1 (within 1e-6).
    pub fn new(lambda: f64, psi: f64, phi: f64) -> Result<SelectionWeights, HsomeError> {
        for (name, v) in [("lambda", lambda), ("psi", psi), ("phi", phi)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(HsomeError::Config {
                    field: format!("weights.{name}"),
                    message: format!("must be a finite number >= 0, got {}", readable(v)),
                });
            }
        }
        let sum = lambda + psi + phi;
        if (sum - 1.0).abs() > 1e-6 {
            return Err(HsomeError::Config {
                field: "weights".into(),
                message: format!(
                    "must sum to 1, but lambda + psi + phi = {lambda} + {psi} + {phi} = {sum}"
                ),
            });
        }
        Ok(SelectionWeights { lambda, psi, phi })
    }

    /// Weight of the input match.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Weight of the historical match.
    pub fn psi(&self) -> f64 {
        self.psi
    }

    /// Weight of the expected discounted future reward.
    pub fn phi(&self) -> f64 {
        self.phi
    }
}

/// Which reading of the historical match the reproduction uses (docs/algorithm.md §6,
/// "Historical match"). The paper leaves the calculation to a cited work but states how it
/// behaves; [`HistoricalMatch::Span`] is the reading that has every property it states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HistoricalMatch {
    /// Span-weighted and prospective (the default): the candidate counts as the element its
    /// chain of windows expects next, each level's agreement is weighed by the bottom steps
    /// one of its elements spans (`D^(l-1)`), and the sum is over the most it can reach.
    /// Along a followed demonstration it grows with the steps since the reset.
    #[default]
    Span,
    /// Matches over the `p_l` elements of the window so far (1 when `p_l = 0`), levels
    /// combined by the mean `(m + support) / 2`: 1 at once along any followed path.
    Window,
    /// Matches over the capacity `D` (0 when `p_l = 0`), levels combined by the mean: grows
    /// within each window, but weighs the top levels least and gives every node 0 when all
    /// windows start.
    Capacity,
}

impl HistoricalMatch {
    /// Every reading, the default first.
    pub const ALL: [HistoricalMatch; 3] = [
        HistoricalMatch::Span,
        HistoricalMatch::Window,
        HistoricalMatch::Capacity,
    ];

    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            HistoricalMatch::Span => "span",
            HistoricalMatch::Window => "window",
            HistoricalMatch::Capacity => "capacity",
        }
    }
}

impl std::fmt::Display for HistoricalMatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for HistoricalMatch {
    type Err = String;

    fn from_str(s: &str) -> Result<HistoricalMatch, String> {
        HistoricalMatch::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                format!("unknown historical match `{s}`: expected `span`, `window` or `capacity`")
            })
    }
}

/// Where a period that is re-primed early (`RecallConfig::reprime_threshold`) enters the
/// pattern the new input chose (docs/algorithm.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReprimeEntry {
    /// At the pattern's first step; the period counts anew from the re-priming step.
    #[default]
    Start,
    /// At the pattern's step that the period has reached, so the rhythm keeps its phase: the
    /// STM is reset, primed by the new input and run silently through the pattern's first
    /// steps (as many as the period had taken), and the period ends when it would have.
    Phase,
}

impl ReprimeEntry {
    /// Every entry, the default first.
    pub const ALL: [ReprimeEntry; 2] = [ReprimeEntry::Start, ReprimeEntry::Phase];

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ReprimeEntry::Start => "start",
            ReprimeEntry::Phase => "phase",
        }
    }
}

/// Which nodes the discounted reward counts for at a decision, and over which it is scaled
/// (docs/algorithm.md §6, "Discounted reward").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RewardScope {
    /// The paper's: every candidate, with DR scaled once over all occupied nodes.
    #[default]
    Global,
    /// This project's extension: only the last winner and the nodes the hierarchy's
    /// connections allow next (its successors in the encoded demonstrations), with DR scaled
    /// to [0, 1] over those at every decision and 0 for the rest. Nodes within `radius` of
    /// the last winner (scaled observation space) count as connected too, with their
    /// successors; 0 connects nothing else. The first decision after a reset has no last
    /// winner and uses the global DR.
    Successors {
        /// Observation-space radius, in scaled units, >= 0.
        radius: f64,
    },
}

/// Settings of one reproduction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecallConfig {
    /// Action-selection weights of Eq. 4.
    pub weights: SelectionWeights,
    /// Perturbation-recovery weight `w` in [0, 1]: for every action channel that has an
    /// observation channel of the same name, the command is
    /// `(1 - w) * action + w * expected_observation` of the winning node; other channels
    /// get the action unchanged. 0 disables the blend.
    pub recovery: f64,
    /// Endogenous rhythmic mode (paper III-F): the whole STM is reset before every step
    /// whose counter is a positive multiple of `period`, so each period is primed anew by
    /// the input. `None` never resets.
    pub period: Option<usize>,
    /// With a period: also reset the STM early, before a step whose observation lies
    /// farther than this (Euclidean, in the observation's own units) from the one that
    /// primed the current period, so a new input re-primes without waiting for the period
    /// to end (the paper's "delayed reaction to obstacles"). `None` waits for the period.
    pub reprime_threshold: Option<f64>,
    /// Where a period re-primed early enters the pattern the new input chose.
    pub reprime_entry: ReprimeEntry,
    /// Which reading of the historical match.
    pub historical_match: HistoricalMatch,
    /// Where the discounted reward counts.
    pub reward: RewardScope,
    /// Clamp each scaled observation value to `[0, 1]`, the range the demonstrations
    /// covered, before the input match. Min-max scaling stretches a channel the
    /// demonstrations saw over a narrow range, so a reading far outside it (the swim's eyes
    /// in a corner, both near, against chunks that each saw one wall) outweighs every other
    /// channel and picks the node nearest the range's edge in that channel alone, whatever
    /// the others say. Clamped, the reading counts as the edge of what was demonstrated and
    /// the other channels decide among the nodes there. `false` (the default) compares the
    /// reading as it is.
    pub clamp_observation: bool,
}

impl RecallConfig {
    /// Only the selection weights; no recovery blend, no period, the default (span) HM.
    pub fn new(weights: SelectionWeights) -> RecallConfig {
        RecallConfig {
            weights,
            recovery: 0.0,
            period: None,
            reprime_threshold: None,
            reprime_entry: ReprimeEntry::default(),
            historical_match: HistoricalMatch::default(),
            reward: RewardScope::default(),
            clamp_observation: false,
        }
    }

    /// Checks every setting; [`Recall::new`] does so too. Errors name the field as a path
    /// in this value (`recovery`, `connection_radius`, `weights.psi`).
    ///
    /// # Errors
    /// [`HsomeError::Config`] for a setting out of its range.
    pub fn check(&self) -> Result<(), HsomeError> {
        range::within("recovery", self.recovery, (0.0, 1.0), "")?;
        if let Some(p) = self.period {
            range::count("period", p, 1, MAX_PERIOD)?;
        }
        if let Some(t) = self.reprime_threshold {
            range::positive_within("reprime_threshold", t, MAX_REPRIME_THRESHOLD, "")?;
            if self.period.is_none() {
                return Err(HsomeError::Config {
                    field: "reprime_threshold".into(),
                    message: "re-priming needs a period (the endogenous rhythmic mode)".into(),
                });
            }
        }
        if let RewardScope::Successors { radius } = self.reward {
            range::non_negative("connection_radius", radius)?;
        }
        Ok(())
    }
}

/// The longest period of endogenous rhythm, in steps.
pub const MAX_PERIOD: usize = 10_000;
/// The largest re-priming threshold, in the observation's units.
pub const MAX_REPRIME_THRESHOLD: f64 = 1e6;

/// What one reproduction step decided.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// Step counter before this step (0 for the first step since creation or reset).
    pub step: usize,
    /// Steps since the last STM reset (equals `step` without a period).
    pub period_step: usize,
    /// Whether the input re-primed the period at this step (`RecallConfig::reprime_threshold`).
    pub reprimed: bool,
    /// The winning bottom node.
    pub winner: usize,
    /// The command to execute: the winner's action after the recovery blend, in data units.
    pub command: &'a [f64],
    /// The winner's action, in data units.
    pub action: &'a [f64],
    /// The winner's observation (the state it expects), in data units.
    pub expected_observation: &'a [f64],
    /// IM of the winner.
    pub input_match: f64,
    /// HM of the winner.
    pub historical_match: f64,
    /// DR of the winner.
    pub discounted_reward: f64,
    /// AP of the winner.
    pub activation_potential: f64,
    /// Latest winner of every level after this step (index 0 = bottom); `None` where the
    /// level has not been activated since the last reset.
    pub level_winners: &'a [Option<usize>],
}

/// The short-term memory of one reproduction over a borrowed [`Hierarchy`].
#[derive(Debug, Clone)]
pub struct Recall<'h> {
    h: &'h Hierarchy,
    cfg: RecallConfig,
    memory: Memory,
    step: usize,
    period_step: usize,
    scaled_obs: Vec<f64>,
    /// The observation that primed the current period (its first step's).
    primed_obs: Vec<f64>,
    /// Per occupied node (`occupied[i]` at `i`, so the passes run down contiguous lanes):
    /// the four partial sums of the squared distance (sum `a` of node `i` at `a * m + i`),
    /// the squared distance, HM, an upper bound of the AP (see
    /// [`Recall::select_and_activate`]) and DR. IM and AP are computed only for the
    /// candidates that may win, and for all of them when asked ([`Recall::input_match`]).
    partial: Vec<f64>,
    c_dist: Vec<f64>,
    c_hm: Vec<f64>,
    c_ap_bound: Vec<f64>,
    c_dr: Vec<f64>,
    /// The IM's `(farthest distance, farthest - nearest)` at the last step.
    im_scale: (f64, f64),
    tiny: crate::som::Tiny<f64>,
    /// DR of every bottom node at the last step (the hierarchy's own DR for `Global`).
    dr: Vec<f64>,
    /// With `Successors { radius > 0 }`: the occupied nodes within the radius of each node.
    near: Vec<Vec<u32>>,
    /// The candidates the reward counts for at this step, and a stamp per node to collect
    /// them without duplicates.
    reward_candidates: Vec<usize>,
    stamp: Vec<u32>,
    stamp_now: u32,
    /// `H_l(n)` per sequence level (index l-1), occupied nodes only.
    h_level: Vec<Vec<f64>>,
    /// Support from above, `max{H_{l+1}(N) : N predicts n next}`, per level (index l-1).
    support: Vec<Vec<f64>>,
    /// `D^(l-1)`, the bottom steps one element of level l spans, per level (index l-1).
    span: Vec<f64>,
    /// `D * sum_l D^(l-1)`: the span-weighted sum of a chain that agrees everywhere.
    span_total: f64,
    command: Vec<f64>,
    /// Live windows per level (index l): the last `p_l` winners of level l-1, then
    /// [`NO_WINNER`] up to `D`.
    live: Vec<[u32; MAX_STM_CAPACITY]>,
    /// Every stored window of each sequence level (index l-1) at a stride of `D`: node
    /// `n`'s element `e` at `n * D + e`, [`PAST_END`] beyond its length (which no live
    /// element equals).
    windows: Vec<Vec<u32>>,
    /// For each level-1 node and position `e`: the candidate (position in `occupied`) its
    /// window holds at `e`, or `u32::MAX` beyond its length.
    next_candidate: Vec<u32>,
    /// Per sequence level (index l-1): which stored windows hold a given element at a
    /// given position, and every node's agreements with the live window at this step.
    holders: Vec<Holders>,
    same: Vec<Vec<u32>>,
    last: Option<Last>,
}

/// The nodes of one sequence level whose stored window holds element `v` (a node of the
/// level below) at position `e`: `nodes[start[e * below + v]..start[e * below + v + 1]]`,
/// ascending. A node's agreements with the live window are then counted from the live
/// window's `p` elements, a short list each, instead of `D` compares for every node
/// (about a tenth of a step in the tapping hierarchy).
#[derive(Debug, Clone)]
struct Holders {
    below: usize,
    start: Vec<u32>,
    nodes: Vec<u32>,
}

impl Holders {
    fn new(windows: &[u32], d: usize, below: usize) -> Holders {
        let key = |e: usize, v: u32| (v as usize) < below && e < d;
        let mut count = vec![0u32; d * below + 1];
        for w in windows.chunks_exact(d) {
            for (e, &v) in w.iter().enumerate() {
                if key(e, v) {
                    count[e * below + v as usize + 1] += 1;
                }
            }
        }
        for i in 1..count.len() {
            count[i] += count[i - 1];
        }
        let start = count.clone();
        let mut nodes = vec![0u32; *count.last().unwrap_or(&0) as usize];
        for (n, w) in windows.chunks_exact(d).enumerate() {
            for (e, &v) in w.iter().enumerate() {
                if key(e, v) {
                    let slot = &mut count[e * below + v as usize];
                    nodes[*slot as usize] = n as u32;
                    *slot += 1;
                }
            }
        }
        Holders {
            below,
            start,
            nodes,
        }
    }

    /// `same[n]` = how many of `live`'s elements node `n`'s window holds at the same
    /// position (an element that is no node, [`NO_WINNER`], agrees with none).
    #[inline]
    fn count(&self, live: &[u32], same: &mut [u32]) {
        same.fill(0);
        for (e, &v) in live.iter().enumerate() {
            if (v as usize) < self.below {
                let key = e * self.below + v as usize;
                let holders = &self.nodes[self.start[key] as usize..self.start[key + 1] as usize];
                for &n in holders {
                    same[n as usize] += 1;
                }
            }
        }
    }
}

/// A stored window's element beyond its length: never a node (a layer has fewer than
/// `NO_WINNER` nodes) and never [`NO_WINNER`], so it equals no live element.
const PAST_END: u32 = NO_WINNER - 1;

/// What [`Recall::last_step`] needs besides the buffers.
#[derive(Debug, Clone, Copy)]
struct Last {
    step: usize,
    period_step: usize,
    reprimed: bool,
    winner: usize,
    /// The winner's position in `occupied` (its HM in `c_hm`).
    candidate: usize,
    input_match: f64,
    activation_potential: f64,
}

impl<'h> Recall<'h> {
    /// A fresh reproduction (empty STM) over `hierarchy`.
    pub fn new(hierarchy: &'h Hierarchy, cfg: RecallConfig) -> Result<Recall<'h>, HsomeError> {
        cfg.check()?;
        let n0 = hierarchy.level_shape(0).nodes();
        let m = hierarchy.occupied.len();
        // Level l's STM only ever holds occupied nodes of level l.
        let mut sizes = vec![n0];
        sizes.extend(hierarchy.levels.iter().map(|l| l.used()));
        let memory = Memory::new(&sizes, hierarchy.d)?;
        let span: Vec<f64> = (0..hierarchy.levels.len())
            .map(|i| (hierarchy.d as f64).powi(i as i32))
            .collect();
        let span_total = hierarchy.d as f64 * span.iter().sum::<f64>();
        // Position of every bottom node in `occupied` (`u32::MAX` for the others).
        let mut occupied_index = vec![u32::MAX; n0];
        for (i, &j) in hierarchy.occupied.iter().enumerate() {
            occupied_index[j] = i as u32;
        }
        Ok(Recall {
            h: hierarchy,
            cfg,
            memory,
            step: 0,
            period_step: 0,
            scaled_obs: vec![0.0; hierarchy.obs_dim],
            primed_obs: vec![0.0; hierarchy.obs_dim],
            partial: vec![0.0; 4 * m],
            c_dist: vec![0.0; m],
            c_hm: vec![0.0; m],
            c_ap_bound: vec![0.0; m],
            c_dr: vec![0.0; m],
            im_scale: (0.0, 0.0),
            tiny: crate::som::Tiny::new(1.0).tuned(),
            dr: hierarchy.dr.clone(),
            near: match cfg.reward {
                RewardScope::Successors { radius } if radius > 0.0 => neighbours(hierarchy, radius),
                _ => Vec::new(),
            },
            reward_candidates: Vec::with_capacity(n0),
            stamp: vec![0; n0],
            stamp_now: 0,
            h_level: hierarchy
                .levels
                .iter()
                .map(|l| vec![0.0; l.used()])
                .collect(),
            support: hierarchy
                .levels
                .iter()
                .map(|l| vec![0.0; l.used()])
                .collect(),
            span,
            span_total,
            command: vec![0.0; hierarchy.act_dim],
            live: vec![[NO_WINNER; MAX_STM_CAPACITY]; sizes.len()],
            windows: hierarchy
                .levels
                .iter()
                .map(|level| {
                    let mut padded = vec![PAST_END; level.used() * hierarchy.d];
                    for n in 0..level.used() {
                        let w = level.window(n);
                        padded[n * hierarchy.d..n * hierarchy.d + w.len()].copy_from_slice(w);
                    }
                    padded
                })
                .collect(),
            next_candidate: match hierarchy.levels.first() {
                Some(level) => (0..level.used() * hierarchy.d)
                    .map(|i| {
                        let w = level.window(i / hierarchy.d);
                        w.get(i % hierarchy.d)
                            .map_or(u32::MAX, |&j| occupied_index[j as usize])
                    })
                    .collect(),
                None => Vec::new(),
            },
            holders: Vec::new(),
            same: hierarchy.levels.iter().map(|l| vec![0; l.used()]).collect(),
            last: None,
        })
        .map(|mut r: Recall<'h>| {
            let below = |i: usize| {
                if i == 0 {
                    n0
                } else {
                    hierarchy.levels[i - 1].used()
                }
            };
            r.holders = (0..r.windows.len())
                .map(|i| Holders::new(&r.windows[i], hierarchy.d, below(i)))
                .collect();
            r
        })
    }

    /// The hierarchy this reproduction reads.
    pub fn hierarchy(&self) -> &'h Hierarchy {
        self.h
    }

    /// The settings of this reproduction.
    pub fn config(&self) -> &RecallConfig {
        &self.cfg
    }

    /// Forgets the STM and restarts the step counter, as at the start of a reproduction.
    pub fn reset(&mut self) {
        self.memory.reset();
        self.step = 0;
        self.period_step = 0;
        self.last = None;
    }

    /// Steps taken since creation or the last [`Recall::reset`].
    pub fn steps(&self) -> usize {
        self.step
    }

    /// IM of every bottom node at the last step (0 for nodes that are not candidates).
    pub fn input_match(&self) -> Vec<f64> {
        let im: Vec<f64> = (0..self.c_dist.len()).map(|i| self.im(i)).collect();
        self.every_node(&im)
    }

    /// IM of candidate `i`: the distance mapped linearly to 1 at the nearest and 0 at the
    /// farthest candidate (1 for all when all are equally far).
    fn im(&self, i: usize) -> f64 {
        let (hi, range) = self.im_scale;
        if range > 0.0 {
            (hi - self.c_dist[i].sqrt()) / range
        } else {
            1.0
        }
    }

    /// AP of candidate `i` (Eq. 4), with the DR of this step.
    fn ap(&self, i: usize) -> f64 {
        let w = self.cfg.weights;
        let dr = match self.cfg.reward {
            RewardScope::Global => self.h.occupied_dr[i],
            _ => self.c_dr[i],
        };
        w.lambda * self.im(i) + w.psi * self.c_hm[i] + w.phi * dr
    }

    /// HM of every bottom node at the last step (0 for nodes that are not candidates).
    pub fn historical_match(&self) -> Vec<f64> {
        self.every_node(&self.c_hm)
    }

    /// DR of every bottom node at the last step (0 for nodes that are not candidates; with
    /// [`RewardScope::Global`] the hierarchy's constant DR).
    pub fn discounted_reward(&self) -> &[f64] {
        &self.dr
    }

    /// AP of every bottom node at the last step (0 for nodes that are not candidates).
    pub fn activation_potential(&self) -> Vec<f64> {
        let ap: Vec<f64> = (0..self.c_dist.len()).map(|i| self.ap(i)).collect();
        self.every_node(&ap)
    }

    /// A per-candidate vector spread over every bottom node, 0 where there is no candidate.
    /// Built on request rather than at each step: a step then writes only the candidates'
    /// values (the scatter cost a sixth of a step,
    /// docs/notebook/2026-12-16-perf-second-machine-zen1.md).
    fn every_node(&self, per_candidate: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.h.level_shape(0).nodes()];
        for (&j, &v) in self.h.occupied.iter().zip(per_candidate) {
            out[j] = v;
        }
        out
    }

    /// Latest winner of every level (index 0 = bottom), `None` where none since the reset.
    pub fn level_winners(&self) -> &[Option<usize>] {
        &self.memory.winners
    }

    /// One reproduction step: scores every occupied bottom node against `observation` and
    /// the STM, activates the winner (running the clocks of the levels above) and returns
    /// what was chosen. `observation` has one finite value per observation channel.
    pub fn step(&mut self, observation: &[f64]) -> Result<StepView<'_>, HsomeError> {
        let h = self.h;
        if observation.len() != h.obs_dim {
            return Err(HsomeError::Observation {
                step: self.step,
                message: format!(
                    "expected {} values ({}), got {}",
                    h.obs_dim,
                    h.observation_names().join(", "),
                    observation.len()
                ),
            });
        }
        if let Some(k) = observation.iter().position(|v| !v.is_finite()) {
            return Err(HsomeError::Observation {
                step: self.step,
                message: format!(
                    "`{}` is not finite ({})",
                    h.observation_names()[k],
                    observation[k]
                ),
            });
        }
        // Its squared distances would overflow, and every match would be NaN.
        if let Some(k) = observation
            .iter()
            .position(|v| v.abs() > crate::hierarchy::MAX_MAGNITUDE)
        {
            return Err(HsomeError::Observation {
                step: self.step,
                message: format!(
                    "`{}` is {:e}, beyond the ±{:e} an observation may have",
                    h.observation_names()[k],
                    observation[k],
                    crate::hierarchy::MAX_MAGNITUDE
                ),
            });
        }
        let scaling = &h.stored.scaling;
        let clamp = self.cfg.clamp_observation;
        for (k, (s, &o)) in self.scaled_obs.iter_mut().zip(observation).enumerate() {
            let v = (o - scaling.offset[k]) / scaling.scale[k];
            *s = if clamp { v.clamp(0.0, 1.0) } else { v };
        }
        if self.period_step == 0 {
            self.primed_obs.copy_from_slice(observation);
        }
        let mut reprimed = false;
        if let Some(p) = self.cfg.period {
            let period_ends = self.period_step == p;
            let reprime = !period_ends && self.period_step > 0 && self.moved_away(observation);
            reprimed = reprime;
            if period_ends || reprime {
                let reached = self.period_step;
                self.memory.reset();
                self.period_step = 0;
                self.primed_obs.copy_from_slice(observation);
                if reprime && self.cfg.reprime_entry == ReprimeEntry::Phase {
                    // The new input primes its pattern; the pattern's first steps are only
                    // remembered, not executed, so the executed step is its `reached`-th.
                    for _ in 0..reached {
                        self.select_and_activate();
                        self.period_step += 1;
                    }
                }
            }
        }
        let (winner, candidate, best) = self.select_and_activate();
        let input_match = self.im(candidate);

        let action = h.node_action(winner);
        let expected = h.node_observation(winner);
        let r = self.cfg.recovery;
        for (k, c) in self.command.iter_mut().enumerate() {
            *c = match h.act_to_obs[k] {
                Some(o) if r > 0.0 => (1.0 - r) * action[k] + r * expected[o],
                _ => action[k],
            };
        }
        self.last = Some(Last {
            step: self.step,
            period_step: self.period_step,
            reprimed,
            winner,
            candidate,
            input_match,
            activation_potential: best,
        });
        self.step += 1;
        self.period_step += 1;
        self.last_step()
            .ok_or_else(|| HsomeError::Recall("no step recorded".into()))
    }

    /// Scores every occupied node against the scaled observation and the STM (IM, HM, DR,
    /// AP) and activates the winner in the STM; returns the winner, its position among the
    /// candidates and its AP.
    ///
    /// The square root and the division of a candidate's IM (slow: about a fifth of a step
    /// on Zen 1) are taken only where the AP may be the largest. `IM <= 1` exactly (`hi - d
    /// <= hi - lo` and rounding is monotonic), and so is `AP <= (lambda + psi HM) + phi DR`,
    /// the same operations with `IM = 1` and weights `>= 0`. A candidate whose bound is
    /// below an AP already found cannot be the first largest; the others get their exact
    /// AP, so the winner and every value reported are those of computing all of them.
    fn select_and_activate(&mut self) -> (usize, usize, f64) {
        let h = self.h;
        self.input_match_pass();
        self.historical_match_pass();
        self.reward_pass();

        let w = self.cfg.weights;
        let global = matches!(self.cfg.reward, RewardScope::Global);
        if !global {
            for (c, &j) in self.c_dr.iter_mut().zip(&h.occupied) {
                *c = self.dr[j];
            }
        }
        let dr = if global { &h.occupied_dr } else { &self.c_dr };
        // `lambda * 1` is `lambda`.
        let lambda = w.lambda;
        for ((a, &hm), &dr) in self.c_ap_bound.iter_mut().zip(&self.c_hm).zip(dr) {
            *a = lambda + w.psi * hm + w.phi * dr;
        }
        // Start from the largest bound's exact AP, then keep the first largest exact AP of
        // the candidates whose bound reaches the best so far (which only grows).
        let mut best_i = first_max(&self.c_ap_bound);
        let mut best = self.ap(best_i);
        // Most candidates' bounds are below the best from the start (about one exact AP a
        // step in the tapping hierarchy), so a chunk is first looked at whole, one vector
        // compare, rather than a compare and a branch a candidate.
        const CHUNK: usize = 8;
        for first in (0..self.c_ap_bound.len()).step_by(CHUNK) {
            let end = (first + CHUNK).min(self.c_ap_bound.len());
            let chunk = &self.c_ap_bound[first..end];
            if !chunk.iter().fold(false, |any, &b| any | (b >= best)) {
                continue;
            }
            for i in first..end {
                // A later candidate must beat the best, an earlier one may tie it.
                let bound = self.c_ap_bound[i];
                if bound > best || (bound == best && i < best_i) {
                    let ap = self.ap(i);
                    if ap > best || (ap == best && i < best_i) {
                        (best, best_i) = (ap, i);
                    }
                }
            }
        }
        let winner = h.occupied[best_i];

        let (support, holders, same) = (&self.support, &self.holders, &mut self.same);
        self.memory
            .step::<std::convert::Infallible>(winner as u32, |l, window| {
                let support = support.get(l - 1).filter(|_| l < h.levels.len());
                let (holders, same) = (&holders[l - 1], &mut same[l - 1]);
                Ok(best_match(
                    window,
                    support.map(Vec::as_slice),
                    holders,
                    same,
                ))
            })
            .unwrap_or_else(|never| match never {});
        (winner, best_i, best)
    }

    /// The view of the latest step again, as a shared borrow (so it can be held while the
    /// full IM/HM/DR/AP vectors are read); `None` before the first step after a reset.
    pub fn last_step(&self) -> Option<StepView<'_>> {
        let last = self.last?;
        let h = self.h;
        let winner = last.winner;
        Some(StepView {
            step: last.step,
            period_step: last.period_step,
            reprimed: last.reprimed,
            winner,
            command: &self.command,
            action: h.node_action(winner),
            expected_observation: h.node_observation(winner),
            input_match: last.input_match,
            historical_match: self.c_hm[last.candidate],
            discounted_reward: self.dr[winner],
            activation_potential: last.activation_potential,
            level_winners: &self.memory.winners,
        })
    }

    /// Whether `observation` lies beyond the re-priming threshold from the priming one.
    fn moved_away(&self, observation: &[f64]) -> bool {
        self.cfg
            .reprime_threshold
            .is_some_and(|t| crate::som::squared_distance(observation, &self.primed_obs) > t * t)
    }

    /// The squared Euclidean distances in scaled observation space and the IM's scale
    /// (see [`Recall::im`]).
    fn input_match_pass(&mut self) {
        let h = self.h;
        pulp::Arch::new().dispatch(InputMatch {
            obs: &h.occupied_obs,
            m: h.occupied.len(),
            y: &self.scaled_obs,
            tiny: self.tiny,
            partial: &mut self.partial,
            dist: &mut self.c_dist,
            scale: &mut self.im_scale,
        });
    }

    /// DR for this step: constant with `Global`; with `Successors`, `V` scaled over the last
    /// winner's connections.
    fn reward_pass(&mut self) {
        let RewardScope::Successors { .. } = self.cfg.reward else {
            return;
        };
        let h = self.h;
        let Some(last) = self.memory.winners[0] else {
            self.dr.copy_from_slice(&h.dr);
            return;
        };
        self.stamp_now = self.stamp_now.wrapping_add(1);
        if self.stamp_now == 0 {
            self.stamp.fill(0);
            self.stamp_now = 1;
        }
        self.reward_candidates.clear();
        let (stamp, now, cand) = (&mut self.stamp, self.stamp_now, &mut self.reward_candidates);
        let mut add = |j: usize| {
            if stamp[j] != now {
                stamp[j] = now;
                cand.push(j);
            }
        };
        add(last);
        h.successors[last].iter().for_each(|&s| add(s as usize));
        if let Some(near) = self.near.get(last) {
            for &m in near {
                add(m as usize);
                h.successors[m as usize]
                    .iter()
                    .for_each(|&s| add(s as usize));
            }
        }
        let (lo, hi) = cand
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &j| {
                (lo.min(h.value[j]), hi.max(h.value[j]))
            });
        for &j in &h.occupied {
            self.dr[j] = 0.0;
        }
        if hi > lo {
            for &j in cand.iter() {
                self.dr[j] = (h.value[j] - lo) / (hi - lo);
            }
        }
    }

    /// HM, top-down and temporally realigned (docs/algorithm.md, "Historical match").
    fn historical_match_pass(&mut self) {
        let h = self.h;
        let reading = self.cfg.historical_match;
        let top = h.levels.len();
        let dd = h.d;
        for l in 1..=top {
            let p = self.memory.live_window(l, &mut self.live[l]);
            self.live[l][p..dd].fill(NO_WINNER);
        }
        for l in (1..=top).rev() {
            let p = self.memory.fill[l];
            // Past `p` the live window holds `NO_WINNER` and a stored one its elements or
            // `PAST_END`, which never agree: the count over `D` is the count over `p`.
            let live = &self.live[l][..dd];
            if l < top {
                // support[l-1][n] = max H_{l+1}(N) over N whose next element is n.
                let support = &mut self.support[l - 1];
                support.fill(0.0);
                let p_above = self.memory.fill[l + 1];
                if p_above < dd {
                    let above = self.windows[l].chunks_exact(dd);
                    for (w, &h_above) in above.zip(&self.h_level[l]) {
                        if w[p_above] != PAST_END {
                            let c = w[p_above] as usize;
                            if h_above > support[c] {
                                support[c] = h_above;
                            }
                        }
                    }
                }
            }
            let span = self.span[l - 1];
            let d = h.d as f64;
            let from_above: &[f64] = if l < top { &self.support[l - 1] } else { &[] };
            self.holders[l - 1].count(&live[..p], &mut self.same[l - 1]);
            let same = &self.same[l - 1];
            for (n, (out, &same)) in self.h_level[l - 1].iter_mut().zip(same).enumerate() {
                let same = same as f64;
                let support = from_above.get(n).copied().unwrap_or(0.0);
                let mean = |m: f64| if l < top { 0.5 * (m + support) } else { m };
                *out = match reading {
                    HistoricalMatch::Span => span * (1.0 + same) + support,
                    HistoricalMatch::Window if p == 0 => mean(1.0),
                    HistoricalMatch::Window => mean(same / p as f64),
                    HistoricalMatch::Capacity => mean(same / d),
                };
            }
        }
        self.c_hm.fill(0.0);
        let p = self.memory.fill[1];
        // The span reading divides by `span_total` > 0. Division by a positive number is
        // monotonic, so the maximum of the quotients is the quotient of the maximum, bit for
        // bit: dividing the level-1 values (one per node of level 1) gives the same HM as
        // dividing every bottom node's.
        let scale = reading == HistoricalMatch::Span;
        if p >= dd {
            return;
        }
        for (next, &h1) in self.next_candidate.chunks_exact(dd).zip(&self.h_level[0]) {
            if next[p] != u32::MAX {
                let i = next[p] as usize;
                let v = if scale { h1 / self.span_total } else { h1 };
                if v > self.c_hm[i] {
                    self.c_hm[i] = v;
                }
            }
        }
    }
}

/// For every bottom node, the occupied nodes (itself excluded) whose scaled observation lies
/// within `radius` of its own; empty for nodes that are not occupied.
fn neighbours(h: &Hierarchy, radius: f64) -> Vec<Vec<u32>> {
    let no = h.obs_dim;
    let obs = |j: usize| &h.obs_scaled[j * no..(j + 1) * no];
    let mut near = vec![Vec::new(); h.level_shape(0).nodes()];
    for &a in &h.occupied {
        for &b in &h.occupied {
            if a != b && crate::som::squared_distance(obs(a), obs(b)) <= radius * radius {
                near[a].push(b as u32);
            }
        }
    }
    near
}

/// The input match over the occupied nodes' lanes as a [`pulp::WithSimd`], compiled for
/// AVX-512, AVX2 and the baseline and chosen at run time like the SOM's training loop (the
/// same numbers on all three: no operation is fused or reordered).
struct InputMatch<'a> {
    obs: &'a [f64],
    m: usize,
    y: &'a [f64],
    tiny: crate::som::Tiny<f64>,
    partial: &'a mut [f64],
    dist: &'a mut [f64],
    scale: &'a mut (f64, f64),
}

impl pulp::WithSimd for InputMatch<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        occupied_distances(self.obs, self.m, self.y, self.tiny, self.partial, self.dist);
        // A square root is monotonic, so the extremes of the distances are the roots of
        // the squares' extremes, bit for bit.
        let (lo, hi) = min_max(simd, self.dist);
        let (lo, hi) = (lo.sqrt(), hi.sqrt());
        *self.scale = (hi, hi - lo);
    }
}

/// `out[i]` = the squared Euclidean distance of occupied node `i` (dimension-major
/// `obs`, `m` nodes) to `y`, in exactly the order of `som::squared_distance(node, y)`: four
/// partial sums over the whole chunks of four dimensions (`partial`, sum `a` of node `i` at
/// `a * m + i`), then `((s0 + s1) + (s2 + s3)) + tail`. One dimension at a time over all
/// nodes, so every operation runs down contiguous lanes. Each sum's first term is added to
/// a literal +0 rather than to a cleared buffer (the same bits), and a sum that does not
/// exist counts as +0, which saves clearing `partial` and `out` at every step.
#[inline(always)]
fn occupied_distances(
    obs: &[f64],
    m: usize,
    y: &[f64],
    tiny: crate::som::Tiny<f64>,
    partial: &mut [f64],
    out: &mut [f64],
) {
    let whole = y.len() / 4 * 4;
    for (k, &yk) in y.iter().enumerate() {
        let w = &obs[k * m..(k + 1) * m];
        let (sum, first) = if k < whole {
            (&mut partial[(k % 4) * m..(k % 4 + 1) * m], k < 4)
        } else {
            (&mut *out, k == whole)
        };
        // See `som::Tiny`: a scaled observation of exactly 0 against a node whose weight
        // decayed into the subnormal range would otherwise cost an assist per square. Both
        // conditions are the same for the whole loop, which the compiler unswitches.
        let small = tiny.on() && yk.abs() < <f64 as crate::som::SomFloat>::SMALL;
        for (s, &w) in sum.iter_mut().zip(w) {
            let so_far = if first { 0.0 } else { *s };
            let e = if small {
                tiny.squash(w - yk, so_far)
            } else {
                w - yk
            };
            *s = so_far + e * e;
        }
    }
    let (p01, p23) = partial.split_at(2 * m);
    let (p0, p1) = p01.split_at(m);
    let (p2, p3) = p23.split_at(m);
    let (chunks, tail) = (whole > 0, y.len() > whole);
    for (i, o) in out.iter_mut().enumerate() {
        let head = if chunks {
            (p0[i] + p1[i]) + (p2[i] + p3[i])
        } else {
            0.0
        };
        *o = head + if tail { *o } else { 0.0 };
    }
}

/// The smallest and the largest of `values` (no NaN), with the instruction set's vector
/// minimum and maximum: the same loop over plain lanes (`if v < lo { v } else { lo }`)
/// compiled to compares, packs and blends, not `vminpd` and `vmaxpd`. A minimum and a
/// maximum are exact, so the order of the lanes does not matter (the distances are sums of
/// squares from +0, never -0).
#[inline(always)]
fn min_max<S: pulp::Simd>(simd: S, values: &[f64]) -> (f64, f64) {
    let (head, tail) = S::as_simd_f64s(values);
    let mut lo = simd.splat_f64s(f64::INFINITY);
    let mut hi = simd.splat_f64s(f64::NEG_INFINITY);
    for &v in head {
        lo = simd.min_f64s(v, lo);
        hi = simd.max_f64s(v, hi);
    }
    let low = tail
        .iter()
        .fold(simd.reduce_min_f64s(lo), |m, &v| if v < m { v } else { m });
    let high = tail
        .iter()
        .fold(simd.reduce_max_f64s(hi), |m, &v| if v > m { v } else { m });
    (low, high)
}

/// Position of the first largest of `values` (no NaN): the lowest index on ties.
fn first_max(values: &[f64]) -> usize {
    const LANES: usize = 8;
    let (chunks, tail) = values.as_chunks::<LANES>();
    let mut lanes = [f64::NEG_INFINITY; LANES];
    for chunk in chunks {
        for i in 0..LANES {
            lanes[i] = if chunk[i] > lanes[i] {
                chunk[i]
            } else {
                lanes[i]
            };
        }
    }
    let best = lanes
        .iter()
        .chain(tail)
        .fold(f64::NEG_INFINITY, |m, &v| if v > m { v } else { m });
    crate::som::first_of(values, best)
}

/// The level-`l` node to activate when level `l-1` completes `window` during reproduction
/// (no node is created): the node whose stored window has the most elements equal to
/// `window` at the same positions; among those, the one the level above expects most
/// (`support`, from this step's HM pass; `None` at the top); then the lowest index. When no
/// node agrees with any element, no node wins ([`NO_WINNER`]): the past matches no stored
/// context, and activating one (the expected node, or an arbitrary index) would make the
/// levels above report an agreement that did not happen (docs/algorithm.md §6). The
/// agreements are counted by `holders` of level `l` into `same` (scratch).
fn best_match(window: &[u32], support: Option<&[f64]>, holders: &Holders, same: &mut [u32]) -> u32 {
    holders.count(window, same);
    let mut best = (0u32, f64::NEG_INFINITY, NO_WINNER);
    for (n, &same) in same.iter().enumerate() {
        if same == 0 {
            continue;
        }
        let expected = support.map_or(0.0, |s| s[n]);
        if same > best.0 || (same == best.0 && expected > best.1) {
            best = (same, expected, n as u32);
        }
    }
    best.2
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn lane_distances_equal_the_node_by_node_distances_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let value = |rng: &mut ChaCha8Rng| match rng.random_range(0..5) {
            0 => 0.0,
            1 => f64::from_bits(rng.random_range(1..1u64 << 52)),
            2 => f64::from_bits(rng.random_range(1u64 << 52..600u64 << 52)),
            _ => rng.random::<f64>(),
        };
        for dim in 0..=11 {
            let m = 13;
            let nodes: Vec<Vec<f64>> = (0..m)
                .map(|_| (0..dim).map(|_| value(&mut rng)).collect())
                .collect();
            let y: Vec<f64> = (0..dim).map(|_| value(&mut rng)).collect();
            let obs: Vec<f64> = (0..dim)
                .flat_map(|k| nodes.iter().map(move |w| w[k]))
                .collect();
            // Whatever the buffers held before: each sum starts with its first term.
            let mut partial = vec![f64::NAN; 4 * m];
            let mut out = vec![f64::NAN; m];
            occupied_distances(
                &obs,
                m,
                &y,
                crate::som::Tiny::new(1.0),
                &mut partial,
                &mut out,
            );
            for (i, w) in nodes.iter().enumerate() {
                let expected = crate::som::squared_distance(w, &y);
                assert_eq!(out[i].to_bits(), expected.to_bits(), "dim {dim} node {i}");
            }
        }
    }
}
