//! The swimming demonstrator of paper IV-B: the Webots CPG with wall-avoidance feedback
//! (spineOffset = right − left eye) swims long enough to meet the walls from many angles;
//! every control step logs the observation [proximity difference, swim flag] and the 10-D
//! command; the log is cut into whole-period chunks that all start at the same CPG phase
//! ([`SwimTeacher::phase_offset`] says which and why),
//! sorted by their initial observation, and `count` chunks spread uniformly over the observed
//! range become the demonstrations.
//!
//! One start does not do: a swimmer that first turns one way at a wall tends to keep
//! circling that way, so it meets walls on one side only and the observations are one-signed.
//! The teacher therefore swims several times from seeded random placements and headings,
//! and, with [`SwimTeacher::max_swims`], swims on while its chunks still turn one way only.

use std::f64::consts::PI;

use hsome_core::{Demonstration, range};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cpg::{Cpg, CpgParams, spine_offset};
use crate::error::SimError;
use crate::salamander::{STEPS_PER_PERIOD, SalamanderWorld};
use crate::world::World;

/// How far (in steps, over the whole chunk) the chunk length may differ from a whole number
/// of CPG periods. Chunks are cut at fixed step counts from phase 0, so any mismatch
/// accumulates chunk after chunk; 1e-6 step per chunk stays below a thousandth of a step
/// over the longest swims.
const PERIOD_TOLERANCE: f64 = 1e-6;

/// Placements keep the head this far from the walls, m: the body fits at any heading, with
/// room to turn before the eyes (0.7 m) see a wall.
const START_MARGIN: f64 = 1.0;

/// [`SwimTeacher::max_swims`]: the chunks cover both sides when the nearer of their farthest
/// initial differences on each side of clear water (0) is at least this share of the
/// farther. A library whose chunks reach +0.34 on one side and −0.09 on the other (measured:
/// four swims that met walls on one side only) has no chunk that turns hard to the second
/// side, and a swimmer that meets a wall there turns too gently and ends in a corner.
pub const BOTH_SIDES: f64 = 0.5;

/// How the teacher swims and cuts its log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwimTeacher {
    /// Control steps per chunk (paper: 40, one full period).
    pub chunk: usize,
    /// Chunks kept as demonstrations (paper: 10).
    pub count: usize,
    /// Swims, each from its own seeded random placement and heading.
    pub swims: usize,
    /// Swim on, `swims` more at a time, up to this many swims in all, while the candidate
    /// chunks do not cover both sides ([`BOTH_SIDES`]). `None` (the default): exactly
    /// `swims`, as in the paper. Which swims are added depends only on the seed and on what
    /// the swims before them recorded.
    pub max_swims: Option<usize>,
    /// Duration of each swim, s.
    pub duration: f64,
    /// Control steps into each CPG period at which chunks begin (0 = phase 0, where Webots's
    /// CPG starts; default 0). The head sways ±0.5 rad about the swimming direction and the
    /// eyes are on the head, so this decides what the observation that primes each chunk
    /// sees. At phase 0 the head points 0.48 rad to the right: right-wall readings dominate
    /// (observed range about [-0.46, +0.2]). 8 steps later it points along the path and the
    /// range is symmetric (about [-0.36, +0.33]), but then, with the eyes' difference alone,
    /// a head-on approach to a corner reads 0 on both sides, exactly like clear water, and
    /// HSOME, which looks only at each period's start, swims into the corner and stays there
    /// (measured: stuck 64 s of 180 s; the same at 28 steps, the other head-straight point).
    /// The swim scenario observes the eyes' mean too, which tells a corner from open water,
    /// and starts its chunks at 8. docs/salamander-world.md has the numbers.
    pub phase_offset: usize,
    /// Move the grid value nearest to the clear-water reading (0: both eyes see nothing) onto
    /// it. Most of a swim is in clear water, but an even spread over [min, max] (with 10
    /// chunks and a range like [-0.36, +0.33]) has no value at 0, so every chosen chunk is
    /// part of a wall encounter and carries a turn; in clear water the reproduction then
    /// picks the chunk nearest 0 and circles for ever. Default true.
    pub include_clear: bool,
    /// How the grid makes room for the clear-water value with `include_clear`
    /// ([`ClearGrid`]). Default [`ClearGrid::Moved`].
    pub clear_grid: ClearGrid,
    /// Whole periods discarded at the start of each swim, while the body gets up to speed
    /// from rest with a straight spine.
    pub warmup_periods: usize,
    /// Over what the chosen chunks are spread: their initial proximity difference (the
    /// paper's, the default) or every value of their initial observation.
    pub spread: Spread,
    /// Keep only chunks during which the wall stays on the side it was first seen on. In a
    /// corner the wall can pass from one eye to the other within a period: the proximity
    /// difference takes the sign opposite to its first value and the CPG turns back the other
    /// way, so the chunk's commands answer another observation than the one that would choose
    /// it (measured: such a chunk, chosen for a wall on the left, turns towards it). Default
    /// false: every whole chunk is a candidate, as in the paper.
    pub one_sided: bool,
    /// Leave out every chunk whose commanded turn (its mean spine command,
    /// [`Typical::CommandedTurn`]) has the sign opposite to its initial proximity difference:
    /// the CPG steers by adding the difference to the spine, so such a chunk turns towards
    /// the wall that would choose it. It is the defect `one_sided` cuts (every such chunk
    /// measured switched side), cut alone: chunks whose wall switches side but which turn
    /// the right way stay candidates. Clear water (a difference of exactly 0) has no wall to
    /// turn from and is always kept. Default false, as in the paper.
    pub turns_away: bool,
    /// Which of the candidates near each chosen value becomes its chunk ([`Typical`]).
    /// Default [`Typical::None`]: the one nearest the value, as in the paper.
    pub typical: Typical,
    /// The oscillator. Its control step must be the world's control period.
    #[serde(skip)]
    pub cpg: CpgParams,
}

impl Default for SwimTeacher {
    fn default() -> Self {
        Self {
            chunk: STEPS_PER_PERIOD,
            count: 10,
            swims: 4,
            max_swims: None,
            duration: 150.0,
            phase_offset: 0,
            include_clear: true,
            clear_grid: ClearGrid::Moved,
            warmup_periods: 2,
            spread: Spread::Difference,
            one_sided: false,
            turns_away: false,
            typical: Typical::None,
            cpg: CpgParams::default(),
        }
    }
}

/// Over what the chosen chunks are spread ([`SwimTeacher::spread`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spread {
    /// The paper's: evenly over the range of the initial proximity difference.
    #[default]
    Difference,
    /// Every value of the initial observation that varies (with the eyes' mean: the
    /// difference and the mean), each scaled by its observed range: the clear-water chunk
    /// first (with `include_clear`), then each time the candidate farthest from all chosen
    /// ones. With the difference alone, a head-on approach to a wall (both eyes near, the
    /// difference near 0) has no chunk of its own.
    Observation,
}

/// How the grid of chosen values makes room for clear water ([`SwimTeacher::clear_grid`]),
/// with `spread = "difference"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClearGrid {
    /// The even grid from the smallest difference to the largest, its value nearest 0 moved
    /// onto 0. That leaves a gap of up to one and a half grid spacings on the side the value
    /// came from and as little as half a spacing on the other: with ten chunks over
    /// [-0.30, +0.31], the nearest chunks to clear water lie at -0.099 and +0.038, so a wall
    /// seen faintly on the right (-0.03 to -0.05) chooses the straight clear-water chunk.
    #[default]
    Moved,
    /// 0 and, on each side, values evenly spaced from 0 to that side's extreme, the other
    /// `count - 1` values shared between the sides in proportion to their ranges (at least
    /// one each): no gap on either side is larger than that side's own spacing.
    Anchored,
}

/// Which candidate represents a chosen value ([`SwimTeacher::typical`]). Candidates with
/// nearly the same initial observation can do different things in the recorded swim: one
/// began while the body was still turning from a wall, another in a corner where the wall
/// passed to the other eye. HSOME replays a chunk's commands whatever the body is doing, so
/// an outlier among its neighbours answers its observation the way the CPG rarely did.
/// With `CommandedTurn` or `HeadingChange`, the chunk for a value is taken among the
/// candidates within half a grid spacing of it that no other value took: the one whose turn
/// lies nearest the median turn of that neighbourhood, ties to the one nearest the value.
/// Only with `spread = "difference"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Typical {
    /// The candidate nearest the value (the paper's).
    #[default]
    None,
    /// The mean spine command over the chunk: the CPG adds its steering offset to every
    /// spine joint and the wave averages out over a whole period, so this is the mean
    /// steering the chunk commands, which is what a reproduction replays.
    CommandedTurn,
    /// The head's heading change over the chunk in the recorded swim: what the commands did
    /// there, including the body's state when the chunk began.
    HeadingChange,
}

/// One control step of the log.
#[derive(Debug, Clone, PartialEq)]
pub struct SwimStep {
    /// Which swim (0-based).
    pub swim: usize,
    /// Control step within the swim (0-based).
    pub step: usize,
    /// Simulated time at the observation, s.
    pub time: f64,
    /// The world's observation before the command: [proximity difference right − left, swim
    /// flag] (and the eyes' mean with `Observation::DifferenceAndMean`).
    pub observation: Vec<f64>,
    /// The CPG's 10 targets from that observation (6 spine, 4 limbs).
    pub command: [f64; 10],
    /// The measured joint angles at the observation.
    pub joints: [f64; 10],
    /// The head's GPS position at the observation, m.
    pub head: [f64; 3],
    /// The head's heading at the observation, rad (unwrapped).
    pub heading: f64,
    /// The CPG phase the command was computed at, rad (decreasing, unwrapped).
    pub phase: f64,
    /// Whether any part of the body touched a wall after the step.
    pub wall_contact: bool,
}

/// A chunk of the log kept as a demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct SwimChunk {
    /// Index of its first step in [`SwimRecording::log`].
    pub first: usize,
    /// Its initial observation (the proximity difference it was sorted by).
    pub initial_observation: f64,
    /// The demonstration: `chunk` samples, reward 1.0 on the last one.
    pub demonstration: Demonstration,
}

/// The full recording and the chosen demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct SwimRecording {
    /// Every control step of every swim, in order.
    pub log: Vec<SwimStep>,
    /// The initial observation of every candidate chunk, sorted ascending.
    pub candidates: Vec<f64>,
    /// The chosen chunks, by ascending initial observation.
    pub chunks: Vec<SwimChunk>,
    /// The placements the swims started from: (x, y, yaw).
    pub starts: Vec<(f64, f64, f64)>,
}

impl SwimRecording {
    /// The demonstrations alone, in chunk order.
    pub fn demonstrations(&self) -> Vec<Demonstration> {
        self.chunks
            .iter()
            .map(|c| c.demonstration.clone())
            .collect()
    }
}

fn invalid(field: &str, reason: String) -> SimError {
    SimError::InvalidParameter {
        field: field.to_owned(),
        reason,
    }
}

/// The longest chunk, in control steps.
pub const MAX_CHUNK: usize = 10_000;
/// The most swims a teacher makes.
pub const MAX_SWIMS: usize = 100;
/// The longest swim, s.
pub const MAX_SWIM_S: f64 = 3600.0;

impl SwimTeacher {
    /// Checks every setting of its own; [`SwimTeacher::check`] adds the checks that need the
    /// world. Errors name the field (`chunk`, `max_swims`).
    pub fn validate(&self) -> Result<(), SimError> {
        range::count("chunk", self.chunk, 1, MAX_CHUNK)?;
        range::count("count", self.count, 1, 1000)?;
        range::count("swims", self.swims, 1, MAX_SWIMS)?;
        if let Some(max) = self.max_swims {
            range::count("max_swims", max, self.swims, MAX_SWIMS)?;
        }
        range::count("phase_offset", self.phase_offset, 0, self.chunk - 1)?;
        range::count("warmup_periods", self.warmup_periods, 0, 1000)?;
        range::positive_within("duration", self.duration, MAX_SWIM_S, " s")?;
        if self.clear_grid == ClearGrid::Anchored
            && !(self.include_clear && self.spread == Spread::Difference)
        {
            return Err(invalid(
                "clear_grid",
                "an anchored grid needs include_clear = true and spread = \"difference\": it \
                 places the clear-water value in the grid of proximity differences"
                    .to_string(),
            ));
        }
        if self.typical != Typical::None && self.spread != Spread::Difference {
            return Err(invalid(
                "typical",
                "choosing the typical chunk needs spread = \"difference\": the neighbourhood \
                 of a chosen value is a range of the proximity difference"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// Checks the settings, and against the world: the CPG must run at the world's control
    /// period (an error names `cpg.control_step`), and `chunk` must be a whole number of CPG
    /// periods.
    pub fn check(&self, world: &SalamanderWorld) -> Result<(), SimError> {
        self.validate()?;
        let cpg = Cpg::new(self.cpg.clone()).map_err(|e| match e {
            SimError::InvalidParameter { field, reason } => {
                invalid(&format!("cpg.{field}"), reason)
            }
            other => other,
        })?;
        let world_period = world.substeps() as f64 * world.model().ffi().opt.timestep;
        if (self.cpg.control_step - world_period).abs() > 1e-9 * world_period {
            return Err(invalid(
                "cpg.control_step",
                format!(
                    "{} s is not the world's control period {world_period} s",
                    self.cpg.control_step
                ),
            ));
        }
        let per_period = cpg.steps_per_period();
        let periods = (self.chunk as f64 / per_period).round();
        if periods < 1.0 || (self.chunk as f64 - periods * per_period).abs() > PERIOD_TOLERANCE {
            return Err(invalid(
                "chunk",
                format!(
                    "{} steps is not a whole number of CPG periods: a period is {per_period:.4} \
                     steps ({} Hz at {} s per step)",
                    self.chunk, self.cpg.frequency, self.cpg.control_step
                ),
            ));
        }
        Ok(())
    }

    /// Swims, logs, cuts, sorts and selects. Deterministic for a given world and seed.
    pub fn demonstrate(
        &self,
        world: &SalamanderWorld,
        seed: u64,
    ) -> Result<SwimRecording, SimError> {
        self.check(world)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let [(x0, x1), (y0, y1)] = world.pool();
        if x1 - x0 <= 2.0 * START_MARGIN || y1 - y0 <= 2.0 * START_MARGIN {
            return Err(invalid(
                "pool",
                format!("x [{x0}, {x1}], y [{y0}, {y1}] leaves no room to start"),
            ));
        }
        let steps = (self.duration / self.cpg.control_step).round() as usize;
        let limit = self.max_swims.unwrap_or(self.swims);
        let mut starts: Vec<(f64, f64, f64)> = Vec::new();
        let mut log = Vec::with_capacity(self.swims * steps);
        // (initial observation, first log index) of every whole chunk after the warm-up.
        let mut candidates: Vec<(f64, usize)> = Vec::new();
        let skip = self.warmup_periods * self.chunk + self.phase_offset;
        loop {
            let batch = self.swims.min(limit - starts.len());
            let first_swim = starts.len();
            starts.extend((0..batch).map(|_| {
                (
                    rng.random_range(x0 + START_MARGIN..x1 - START_MARGIN),
                    rng.random_range(y0 + START_MARGIN..y1 - START_MARGIN),
                    rng.random_range(-PI..PI),
                )
            }));
            // The swims are independent trials on the shared model: run them side by side
            // (on rayon's pool, so `--threads` bounds them) and join them in order, so the
            // result does not depend on the scheduling.
            let swims: Vec<Result<Vec<SwimStep>, SimError>> = starts[first_swim..]
                .par_iter()
                .enumerate()
                .map(|(k, &start)| self.swim(world, first_swim + k, start, steps))
                .collect();
            for swim in swims {
                let base = log.len();
                log.extend(swim?);
                for start in (skip..steps.saturating_sub(self.chunk - 1)).step_by(self.chunk) {
                    let first = base + start;
                    let chunk = &log[first..first + self.chunk];
                    if (self.one_sided && switches_side(chunk))
                        || (self.turns_away && turns_towards_wall(chunk))
                    {
                        continue;
                    }
                    candidates.push((log[first].observation[0], first));
                }
            }
            if starts.len() >= limit || covers_both_sides(&candidates) {
                break;
            }
        }
        if candidates.len() < self.count {
            return Err(invalid(
                "duration",
                format!(
                    "{} whole chunks after the warm-up{}{}, fewer than the {} wanted",
                    candidates.len(),
                    if self.one_sided {
                        " that keep the wall on one side (one_sided)"
                    } else {
                        ""
                    },
                    if self.turns_away {
                        " that turn away from the wall they start by seeing (turns_away)"
                    } else {
                        ""
                    },
                    self.count
                ),
            ));
        }
        // Equal initial observations (clear water reads exactly 0) are ordered by how little
        // the observation strays from it during the chunk, so the chunk chosen for a value is
        // the one that represents it best; then by log position, so the order is total.
        let stray = |first: usize| {
            let o = log[first].observation[0];
            log[first..first + self.chunk]
                .iter()
                .map(|s| (s.observation[0] - o).abs())
                .fold(0.0, f64::max)
        };
        let mut keyed: Vec<(f64, f64, usize)> = candidates
            .iter()
            .map(|&(o, first)| (o, stray(first), first))
            .collect();
        keyed.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        let candidates: Vec<(f64, usize)> = keyed.into_iter().map(|(o, _, f)| (o, f)).collect();
        let chosen = match self.spread {
            Spread::Difference => {
                let pin = self.include_clear.then_some(0.0);
                let turn: Option<fn(&[SwimStep]) -> f64> = match self.typical {
                    Typical::None => None,
                    Typical::CommandedTurn => Some(commanded_turn),
                    Typical::HeadingChange => Some(heading_change),
                };
                match turn {
                    None => spread(&candidates, self.count, pin, self.clear_grid),
                    Some(turn) => {
                        let turns: Vec<f64> = candidates
                            .iter()
                            .map(|&(_, first)| turn(&log[first..first + self.chunk]))
                            .collect();
                        spread_typical(&candidates, &turns, self.count, pin, self.clear_grid)
                    }
                }
            }
            Spread::Observation => {
                let points: Vec<&[f64]> = candidates
                    .iter()
                    .map(|&(_, first)| log[first].observation.as_slice())
                    .collect();
                let clear = world.clear_observation();
                spread_farthest(
                    &points,
                    self.count,
                    self.include_clear.then_some(&clear[..]),
                )
            }
        };
        let chunks = chosen
            .into_iter()
            .map(|i| {
                let (initial_observation, first) = candidates[i];
                let part = &log[first..first + self.chunk];
                let demonstration = Demonstration::with_final_reward(
                    part.iter().map(|s| s.observation.to_vec()).collect(),
                    part.iter().map(|s| s.command.to_vec()).collect(),
                )
                .map_err(|e| invalid("demonstration", e.to_string()))?;
                Ok(SwimChunk {
                    first,
                    initial_observation,
                    demonstration,
                })
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        Ok(SwimRecording {
            log,
            candidates: candidates.iter().map(|c| c.0).collect(),
            chunks,
            starts,
        })
    }
}

impl SwimTeacher {
    /// One swim of `steps` control steps from `start` = (x, y, yaw), the CPG from phase 0.
    fn swim(
        &self,
        world: &SalamanderWorld,
        swim: usize,
        (x, y, yaw): (f64, f64, f64),
        steps: usize,
    ) -> Result<Vec<SwimStep>, SimError> {
        let mut trial = world.trial()?;
        trial.place(x, y, yaw)?;
        let mut cpg = Cpg::new(self.cpg.clone())?;
        let mut log = Vec::with_capacity(steps);
        for step in 0..steps {
            let (left, right) = trial.eyes();
            let observation = trial.observe();
            let (time, joints, head, heading) = (
                trial.time(),
                trial.joint_angles(),
                trial.head_position(),
                trial.heading(),
            );
            let command = cpg.step(spine_offset(left, right));
            trial.command(&command)?;
            trial.advance()?;
            log.push(SwimStep {
                swim,
                step,
                time,
                observation,
                command,
                joints,
                head,
                heading,
                phase: cpg.phase(),
                wall_contact: trial.touching_wall(),
            });
        }
        Ok(log)
    }
}

/// Whether the candidates' initial differences reach both sides of clear water ([`BOTH_SIDES`]).
fn covers_both_sides(candidates: &[(f64, usize)]) -> bool {
    let (lo, hi) = candidates
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), &(o, _)| (lo.min(o), hi.max(o)));
    let (near, far) = ((-lo).min(hi), (-lo).max(hi));
    far > 0.0 && near >= BOTH_SIDES * far
}

/// The spine's joints come first in a command (6 spine, 4 limbs).
const SPINE: usize = 6;

/// [`Typical::CommandedTurn`]: the mean over `chunk` of its spine commands' mean.
fn commanded_turn(chunk: &[SwimStep]) -> f64 {
    chunk
        .iter()
        .map(|s| s.command[..SPINE].iter().sum::<f64>() / SPINE as f64)
        .sum::<f64>()
        / chunk.len() as f64
}

/// [`Typical::HeadingChange`]: the heading at `chunk`'s last step less that at its first.
fn heading_change(chunk: &[SwimStep]) -> f64 {
    chunk[chunk.len() - 1].heading - chunk[0].heading
}

/// Whether the proximity difference (the first observation value) takes, somewhere in
/// `chunk`, the sign opposite to its first value: the wall passed from one eye to the other.
fn switches_side(chunk: &[SwimStep]) -> bool {
    let first = chunk.first().map_or(0.0, |s| s.observation[0]);
    chunk.iter().any(|s| s.observation[0] * first < 0.0)
}

/// Whether `chunk`'s commanded turn has the sign opposite to its initial proximity
/// difference ([`SwimTeacher::turns_away`]). A chunk from clear water (difference 0) or one
/// that commands no turn at all never does.
fn turns_towards_wall(chunk: &[SwimStep]) -> bool {
    let first = chunk.first().map_or(0.0, |s| s.observation[0]);
    first * commanded_turn(chunk) < 0.0
}

/// Indices into `sorted` (ascending by value) of `count` distinct entries nearest to `count`
/// evenly spaced values from the smallest to the largest, ascending; with `pin`, the value
/// nearest to it is moved onto it first (if it lies inside the range), or the grid is
/// anchored at it ([`ClearGrid`]). `count <= sorted.len()`.
fn spread(sorted: &[(f64, usize)], count: usize, pin: Option<f64>, grid: ClearGrid) -> Vec<usize> {
    let mut used = vec![false; sorted.len()];
    let mut out = Vec::with_capacity(count);
    for target in targets(sorted, count, pin, grid) {
        if let Some(i) = nearest_unused(sorted, &used, target) {
            used[i] = true;
            out.push(i);
        }
    }
    out.sort_unstable();
    out
}

/// Like [`spread`], but each value's entry is the typical one among the unused entries
/// within half a grid spacing of it: the one whose `turns` lies nearest the median of
/// theirs, ties to the entry nearest the value, then to the lower index. An empty
/// neighbourhood falls back to the nearest unused entry. With a single value the
/// neighbourhood is every entry. `turns[i]` belongs to `sorted[i]`.
fn spread_typical(
    sorted: &[(f64, usize)],
    turns: &[f64],
    count: usize,
    pin: Option<f64>,
    grid: ClearGrid,
) -> Vec<usize> {
    let (lo, hi) = (sorted[0].0, sorted[sorted.len() - 1].0);
    // The even grid's half spacing, also with an anchored grid, whose spacings are near it.
    let half = if count > 1 {
        0.5 * (hi - lo) / (count - 1) as f64
    } else {
        f64::INFINITY
    };
    let mut used = vec![false; sorted.len()];
    let mut out = Vec::with_capacity(count);
    for target in targets(sorted, count, pin, grid) {
        let near: Vec<usize> = (0..sorted.len())
            .filter(|&i| !used[i] && (sorted[i].0 - target).abs() <= half)
            .collect();
        let pick = if near.is_empty() {
            nearest_unused(sorted, &used, target)
        } else {
            let mut values: Vec<f64> = near.iter().map(|&i| turns[i]).collect();
            values.sort_by(f64::total_cmp);
            let median = values[values.len() / 2];
            near.iter().copied().min_by(|&a, &b| {
                (turns[a] - median)
                    .abs()
                    .total_cmp(&(turns[b] - median).abs())
                    .then(
                        (sorted[a].0 - target)
                            .abs()
                            .total_cmp(&(sorted[b].0 - target).abs()),
                    )
                    .then(a.cmp(&b))
            })
        };
        if let Some(i) = pick {
            used[i] = true;
            out.push(i);
        }
    }
    out.sort_unstable();
    out
}

/// The nearest unused entry of `sorted` to `target`; ties go to the lower index.
fn nearest_unused(sorted: &[(f64, usize)], used: &[bool], target: f64) -> Option<usize> {
    (0..sorted.len()).filter(|&i| !used[i]).min_by(|&a, &b| {
        (sorted[a].0 - target)
            .abs()
            .total_cmp(&(sorted[b].0 - target).abs())
    })
}

/// `count` evenly spaced values from the smallest entry of `sorted` to the largest; with
/// `pin` (if it lies inside the range), the value nearest to it moved onto it, or with
/// [`ClearGrid::Anchored`] and `pin` strictly inside, `pin` and each side evenly spaced from
/// it to that side's end.
fn targets(sorted: &[(f64, usize)], count: usize, pin: Option<f64>, grid: ClearGrid) -> Vec<f64> {
    let (lo, hi) = (sorted[0].0, sorted[sorted.len() - 1].0);
    if let Some(p) = pin.filter(|p| lo < *p && *p < hi)
        && grid == ClearGrid::Anchored
        && count >= 3
    {
        let others = count - 1;
        let below = ((others as f64 * (p - lo) / (hi - lo)).round() as usize).clamp(1, others - 1);
        let above = others - below;
        let lower = (0..below).map(|k| lo + (p - lo) * k as f64 / below as f64);
        let upper = (1..=above).map(|k| p + (hi - p) * k as f64 / above as f64);
        return lower.chain([p]).chain(upper).collect();
    }
    let mut targets: Vec<f64> = (0..count)
        .map(|k| {
            if count == 1 {
                lo
            } else {
                lo + (hi - lo) * k as f64 / (count - 1) as f64
            }
        })
        .collect();
    if let Some(p) = pin.filter(|p| (lo..=hi).contains(p)) {
        let nearest =
            (0..count).min_by(|&a, &b| (targets[a] - p).abs().total_cmp(&(targets[b] - p).abs()));
        if let Some(i) = nearest {
            targets[i] = p;
        }
    }
    targets
}

/// Indices into `points` of `count` distinct points spread over their range by farthest-point
/// sampling, ascending: first the point nearest to `start` (the first point without it), then
/// each time the point whose nearest chosen point is farthest, every coordinate scaled by its
/// range (a coordinate that never varies counts for nothing). Ties go to the lower index.
/// `count <= points.len()`.
fn spread_farthest(points: &[&[f64]], count: usize, start: Option<&[f64]>) -> Vec<usize> {
    let dim = points.first().map_or(0, |p| p.len());
    let scale: Vec<f64> = (0..dim)
        .map(|k| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[k]), hi.max(p[k]))
                });
            if hi > lo { 1.0 / (hi - lo) } else { 0.0 }
        })
        .collect();
    let distance = |a: &[f64], b: &[f64]| -> f64 {
        (0..dim)
            .map(|k| ((a[k] - b[k]) * scale[k]).powi(2))
            .sum::<f64>()
    };
    let first = start.map_or(0, |s| {
        (0..points.len())
            .min_by(|&a, &b| distance(points[a], s).total_cmp(&distance(points[b], s)))
            .unwrap_or(0)
    });
    let mut nearest: Vec<f64> = points.iter().map(|p| distance(p, points[first])).collect();
    let mut out = vec![first];
    nearest[first] = f64::NEG_INFINITY;
    while out.len() < count.min(points.len()) {
        // The first of the farthest: `max_by` would keep the last of equal ones.
        let mut best = 0;
        for i in 1..points.len() {
            if nearest[i] > nearest[best] {
                best = i;
            }
        }
        out.push(best);
        nearest[best] = f64::NEG_INFINITY;
        for (i, p) in points.iter().enumerate() {
            if nearest[i] > f64::NEG_INFINITY {
                nearest[i] = nearest[i].min(distance(p, points[best]));
            }
        }
    }
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::{
        ClearGrid, SwimStep, covers_both_sides, spread, spread_farthest, spread_typical,
        switches_side, targets, turns_towards_wall,
    };

    fn steps(differences: &[f64]) -> Vec<SwimStep> {
        differences
            .iter()
            .enumerate()
            .map(|(step, &d)| SwimStep {
                swim: 0,
                step,
                time: 0.0,
                observation: vec![d, 1.0, 0.7],
                command: [0.0; 10],
                joints: [0.0; 10],
                head: [0.0; 3],
                heading: 0.0,
                phase: 0.0,
                wall_contact: false,
            })
            .collect()
    }

    #[test]
    fn chunks_cover_both_sides_when_each_side_reaches_half_the_other() {
        let c = |o: &[f64]| o.iter().map(|&v| (v, 0)).collect::<Vec<_>>();
        assert!(covers_both_sides(&c(&[-0.31, 0.0, 0.2])));
        assert!(covers_both_sides(&c(&[-0.2, 0.4])));
        // Seed 23's four swims: a hard turn to one side only.
        assert!(!covers_both_sides(&c(&[-0.086, 0.0, 0.341])));
        assert!(!covers_both_sides(&c(&[0.0, 0.1, 0.3])));
        // Clear water alone has no side at all.
        assert!(!covers_both_sides(&c(&[0.0, 0.0])));
        assert!(!covers_both_sides(&[]));
    }

    #[test]
    fn a_chunk_switches_side_when_the_wall_passes_to_the_other_eye() {
        // A wall on the left (difference > 0) that passes to the right in a corner.
        assert!(switches_side(&steps(&[0.25, 0.1, 0.0, -0.3])));
        assert!(switches_side(&steps(&[-0.1, 0.05])));
        // Fading to clear water (0) or growing on the same side is not a switch, and a
        // chunk from clear water has no side to switch from.
        assert!(!switches_side(&steps(&[0.25, 0.1, 0.0, 0.0])));
        assert!(!switches_side(&steps(&[-0.1, -0.3, -0.2])));
        assert!(!switches_side(&steps(&[0.0, 0.2, -0.2])));
    }

    #[test]
    fn a_chunk_turns_towards_the_wall_when_its_spine_steers_against_its_first_reading() {
        // (difference, spine offset) per step; the spine's 6 joints carry the offset on a
        // wave that averages out, the limbs something else.
        let chunk = |steps_: &[(f64, f64)]| {
            let mut log = steps(&steps_.iter().map(|s| s.0).collect::<Vec<_>>());
            for (k, (s, &(_, offset))) in log.iter_mut().zip(steps_).enumerate() {
                let wave = if k % 2 == 0 { 0.5 } else { -0.5 };
                s.command = [offset + wave; 10];
                s.command[6..].copy_from_slice(&[-1.0; 4]);
            }
            log
        };
        // The traced corner: a wall on the left (+0.21) passes to the right and the CPG
        // turns back hard: the mean steering is negative, towards the first wall.
        assert!(turns_towards_wall(&chunk(&[
            (0.21, 0.21),
            (-0.3, -0.3),
            (-0.31, -0.31),
            (-0.3, -0.3)
        ])));
        // The wall switches side but the turn stays with the first reading: kept.
        assert!(!turns_towards_wall(&chunk(&[
            (0.3, 0.3),
            (0.2, 0.2),
            (-0.05, -0.05),
            (0.1, 0.1)
        ])));
        // Either side, turning away.
        assert!(!turns_towards_wall(&chunk(&[(-0.2, -0.2), (-0.3, -0.3)])));
        assert!(turns_towards_wall(&chunk(&[(-0.01, -0.01), (0.2, 0.2)])));
        // Clear water has no wall to turn towards, whatever the chunk commands later.
        assert!(!turns_towards_wall(&chunk(&[(0.0, 0.0), (-0.4, -0.4)])));
    }

    #[test]
    fn farthest_spread_starts_at_clear_water_and_covers_both_values() {
        // (difference, swim flag, mean): clear water (0, 1, 0.7) is most of the log; a
        // head-on approach (0, 1, 0.1) has the clear water's difference.
        let points: Vec<[f64; 3]> = vec![
            [0.0, 1.0, 0.7],
            [0.0, 1.0, 0.7],
            [-0.4, 1.0, 0.5],
            [0.01, 1.0, 0.1],
            [0.4, 1.0, 0.5],
            [0.0, 1.0, 0.69],
        ];
        let refs: Vec<&[f64]> = points.iter().map(|p| p.as_slice()).collect();
        assert_eq!(spread_farthest(&refs, 1, Some(&[0.0, 1.0, 0.7])), vec![0]);
        // The head-on approach is farthest from clear water, then the two sides.
        assert_eq!(
            spread_farthest(&refs, 4, Some(&[0.0, 1.0, 0.7])),
            vec![0, 2, 3, 4]
        );
        // Three: clear water, the head-on approach, then the first of the two equally far
        // sides. By the difference alone three are clear water and the two sides.
        assert_eq!(
            spread_farthest(&refs, 3, Some(&[0.0, 1.0, 0.7])),
            vec![0, 2, 3]
        );
        let mut by_difference: Vec<(f64, usize)> = points.iter().map(|p| p[0]).zip(0..).collect();
        by_difference.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let picked: Vec<usize> = spread(&by_difference, 3, Some(0.0), ClearGrid::Moved)
            .into_iter()
            .map(|i| by_difference[i].1)
            .collect();
        assert_eq!(picked, vec![2, 0, 4]);
        // Without a start, the first point starts; every point is taken once.
        assert_eq!(spread_farthest(&refs, 6, None), vec![0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn typical_spread_takes_the_median_turn_near_each_value() {
        // Three values over [-0.4, 0.4] (spacing 0.4, neighbourhoods ±0.2). Near -0.4 the
        // turns are 0.3, 0.31, -0.2 (one chunk turned back): the median 0.3's chunk is
        // taken although -0.4 itself is the outlier's. Near 0: 0.05, 0.0, -0.01, so the
        // chunk turning 0.0. Near 0.4 only two: the median of two is the larger, -0.29.
        let values = [-0.4, -0.35, -0.3, -0.05, 0.0, 0.1, 0.3, 0.4];
        let turns = [-0.2, 0.3, 0.31, 0.05, 0.0, -0.01, -0.3, -0.29];
        let sorted: Vec<(f64, usize)> = values.iter().map(|&v| (v, 0)).collect();
        assert_eq!(
            spread_typical(&sorted, &turns, 3, Some(0.0), ClearGrid::Moved),
            vec![1, 4, 7]
        );
        // Equal turns go to the entry nearest the value: the plain spread.
        let flat = [0.0; 8];
        assert_eq!(
            spread_typical(&sorted, &flat, 3, Some(0.0), ClearGrid::Moved),
            spread(&sorted, 3, Some(0.0), ClearGrid::Moved)
        );
        // A value with no candidate within half a spacing (0.2 for 5 values, -0.2 has
        // none) takes the nearest unused entry, as the plain spread does.
        let sparse = [(-0.4, 0), (-0.39, 0), (0.0, 0), (0.4, 0)];
        assert_eq!(
            spread_typical(&sparse, &[0.0; 4], 4, None, ClearGrid::Moved),
            vec![0, 1, 2, 3]
        );
        // Every entry is taken once even when the neighbourhoods overlap.
        assert_eq!(
            spread_typical(&sorted, &turns, 8, None, ClearGrid::Moved),
            (0..8).collect::<Vec<_>>()
        );
    }

    #[test]
    fn spread_takes_both_ends_and_evenly_spaced_values_between() {
        let values = [-0.6, -0.1, 0.0, 0.0, 0.0, 0.0, 0.05, 0.3, 0.59, 0.6];
        let sorted: Vec<(f64, usize)> = values.iter().map(|&v| (v, 0)).collect();
        let picked: Vec<f64> = spread(&sorted, 4, None, ClearGrid::Moved)
            .iter()
            .map(|&i| values[i])
            .collect();
        assert_eq!(picked, vec![-0.6, -0.1, 0.3, 0.6]);
        // Pinning 0.05 moves the grid value 0.2 there.
        let picked = spread(&sorted, 4, Some(0.05), ClearGrid::Moved);
        assert_eq!(picked, vec![0, 1, 6, 9]);
        // Among equal values the first (the caller sorts the best representative first) wins.
        let picked = spread(&sorted, 3, Some(0.0), ClearGrid::Moved);
        assert_eq!(picked, vec![0, 2, 9]);
        // With many equal values, repeated targets take distinct entries.
        let picked: Vec<usize> = spread(&sorted, 10, None, ClearGrid::Moved);
        assert_eq!(picked, (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn an_anchored_grid_spaces_each_side_evenly_from_clear_water() {
        // Ten values over [-0.30, +0.31], the example of `ClearGrid::Moved`: moving the
        // nearest grid value onto 0 leaves the negative side's nearest at -0.097 and the
        // positive side's at +0.039.
        let sorted = [(-0.30, 0), (0.31, 0)];
        let moved = targets(&sorted, 10, Some(0.0), ClearGrid::Moved);
        let near = |t: &[f64]| {
            let below = t
                .iter()
                .copied()
                .filter(|&v| v < 0.0)
                .fold(f64::MIN, f64::max);
            let above = t
                .iter()
                .copied()
                .filter(|&v| v > 0.0)
                .fold(f64::MAX, f64::min);
            (below, above)
        };
        let (below, above) = near(&moved);
        assert!((below + 0.0967).abs() < 1e-3 && (above - 0.0389).abs() < 1e-3);
        // Anchored: 4 of the other 9 below (9 x 0.30 / 0.61 = 4.4) at -0.075 spacing, 5
        // above at +0.062.
        let anchored = targets(&sorted, 10, Some(0.0), ClearGrid::Anchored);
        assert_eq!(anchored.len(), 10);
        assert!(anchored.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((anchored[0], anchored[4], anchored[9]), (-0.30, 0.0, 0.31));
        let (below, above) = near(&anchored);
        assert!((below + 0.075).abs() < 1e-12 && (above - 0.062).abs() < 1e-12);
        // Each side keeps at least one value, however lopsided the range.
        let lopsided = targets(&[(-0.01, 0), (0.5, 0)], 4, Some(0.0), ClearGrid::Anchored);
        assert_eq!(lopsided.iter().filter(|&&v| v < 0.0).count(), 1);
        // A pin at an end of the range, or too few values to have both sides, falls back to
        // the moved grid.
        let sorted = [(0.0, 0), (0.6, 0)];
        assert_eq!(
            targets(&sorted, 4, Some(0.0), ClearGrid::Anchored),
            targets(&sorted, 4, Some(0.0), ClearGrid::Moved)
        );
        let sorted = [(-0.3, 0), (0.3, 0)];
        assert_eq!(
            targets(&sorted, 2, Some(0.0), ClearGrid::Anchored),
            targets(&sorted, 2, Some(0.0), ClearGrid::Moved)
        );
    }
}
