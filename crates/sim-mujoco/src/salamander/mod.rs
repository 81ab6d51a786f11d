//! The salamander aquarium: the Webots salamander swimming in a walled pool.
//!
//! Observation (paper IV-B): the proximity difference right - left of the two eyes (each in
//! [0, 0.7] m, 0.7 meaning clear) and the swim flag (1 swimming, 0 walking). Action: the 10
//! joint targets, 6 spine hinges head to tail then 4 limbs (held folded while swimming).

mod model;

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};

pub use model::{
    CONTROL_PERIOD, CONTROL_PERIOD_NUMERIC, CPG_FREQUENCY, DEFAULT_SUBSTEPS, EYE_APERTURE,
    EYE_GAUSSIAN_WIDTH, EYE_LEFT, EYE_RANGE, EYE_RAYS, EYE_RIGHT, GPS, HEAD, INTEGRATOR, LEG_FOLD,
    LEG_JOINTS, SPINE_JOINTS, SPINE_LIMIT, STEPS_PER_PERIOD, SalamanderParams, WALL_PREFIX,
    eye_ray_directions, eye_ray_name, eye_ray_weight,
};

use crate::error::SimError;
use crate::names::{JointSlot, Names, SensorSlot};
use crate::physics::{Physics, load_mjcf, load_mjcf_str, subtree};
use crate::world::{Channel, ChannelKind, World, check_command};

/// The observation, in [`World::observe`] order: the right eye's reading minus the left's
/// (the paper's observation and the CPG's spineOffset) and the swimming mode (1 in water).
pub const OBSERVATION: [Channel; 2] = [
    Channel {
        name: "proximity_diff",
        kind: ChannelKind::Range,
    },
    Channel {
        name: "swimming",
        kind: ChannelKind::Flag,
    },
];
/// [`OBSERVATION`] and the mean of the two eyes' readings, `(left + right) / 2` m: it tells
/// a corner (both eyes near a wall, their difference near 0) from open water (both clear).
pub const OBSERVATION_WITH_MEAN: [Channel; 3] = [
    OBSERVATION[0],
    OBSERVATION[1],
    Channel {
        name: "proximity_mean",
        kind: ChannelKind::Range,
    },
];

/// What the salamander observes (`[world] observation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observation {
    /// The paper's [`OBSERVATION`]: the eyes' difference and the swimming mode.
    #[default]
    Difference,
    /// [`OBSERVATION_WITH_MEAN`]: also the eyes' mean reading (this project's extension).
    DifferenceAndMean,
}

impl Observation {
    /// The channels [`World::observe`] returns.
    pub fn channels(self) -> &'static [Channel] {
        match self {
            Observation::Difference => &OBSERVATION,
            Observation::DifferenceAndMean => &OBSERVATION_WITH_MEAN,
        }
    }
}

/// How the observation summarises each eye over the eye window (`[world] eye_summary`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EyeSummary {
    /// The mean of the window's readings.
    #[default]
    Mean,
    /// The nearest reading in the window (the smallest distance). The head sways about the
    /// path, so the eye on a wall's side looks outwards at some phase of every period: a wall
    /// 0.55 m off and parallel, which the present reading at the period's start misses
    /// (0.67-0.70), reads about 0.55 at its nearest.
    Nearest,
}

/// Action channel names, in [`World::command`] order.
pub const ACTION_CHANNELS: [&str; 10] = [
    "spine_1", "spine_2", "spine_3", "spine_4", "spine_5", "spine_6", "leg_1", "leg_2", "leg_3",
    "leg_4",
];
/// How far the snout lies ahead of the head's origin, m (the head ellipsoid's front).
const SNOUT: f64 = 0.019;
/// How far the tail's end lies behind the head's origin, m (Salamander.proto: -0.804).
const TAIL_END: f64 = 0.804;
/// Half the widest part of the body (the girdles' boxes), m.
const BODY_HALF_WIDTH: f64 = 0.032;
/// The least gap between a placed body and a wall, m.
pub const PLACE_CLEARANCE: f64 = 0.05;
/// Webots switches to swimming when the GPS height drops below this (m) ...
const SWIM_BELOW: f64 = -0.015;
/// ... and back to walking when it rises above this.
const WALK_ABOVE: f64 = -0.003;

/// The joints that place the body in the pool (the model's first six): position, then yaw,
/// pitch and roll.
pub const ROOT_JOINTS: [&str; 6] = [
    "root_x",
    "root_y",
    "root_z",
    "root_yaw",
    "root_pitch",
    "root_roll",
];

/// Where the default aquarium model lives in the repository.
pub fn default_model_path() -> PathBuf {
    crate::models_dir()
        .join("salamander")
        .join("salamander.xml")
}

#[derive(Debug)]
struct Ids {
    actuators: [usize; 10],
    joints: [JointSlot; 10],
    /// Left and right eye.
    eyes: [Eye; 2],
    gps: SensorSlot,
    head: usize,
    yaw: JointSlot,
    root_x: JointSlot,
    root_y: JointSlot,
    /// The six root joints, in [`ROOT_JOINTS`]' order.
    root: [JointSlot; 6],
    /// Inner faces of the walls: (x_min, x_max), (y_min, y_max), m.
    pool: [(f64, f64); 2],
    /// Geom index -> is a pool wall.
    wall: Vec<bool>,
    /// Body index -> belongs to the salamander.
    robot_body: Vec<bool>,
    start_key: usize,
}

/// A loaded aquarium: the shared, read-only model. Make one [`SalamanderTrial`] per trial.
#[derive(Debug)]
pub struct SalamanderWorld {
    model: MjModel,
    ids: Ids,
    source: PathBuf,
    substeps: usize,
    eye_rays: usize,
    eye_window: usize,
    eye_summary: EyeSummary,
    observation: Observation,
}

/// The longest eye window [`SalamanderWorld::with_eye_window`] takes, control steps (about
/// 18 s at the salamander's 56 Hz).
pub const MAX_EYE_WINDOW: usize = 1000;

/// One eye's rays: where each reading lives and its weight in the eye's reading.
#[derive(Debug)]
struct Eye {
    /// `sensordata` address and normalised weight of each ray, the axis first.
    rays: Vec<(usize, f64)>,
}

impl Eye {
    /// The eye's axis sensor `name` and the cone rays `name_1`, `name_2`, … the model has,
    /// each weighed as Webots weighs a ray by its angle off the axis.
    fn find(model: &MjModel, names: &Names<'_>, name: &str) -> Result<Self, SimError> {
        let direction = |sensor: &str| -> Result<(usize, [f64; 3]), SimError> {
            let slot = names.sensor(sensor)?;
            // A rangefinder's object is its site.
            let [w, x, y, z] = usize::try_from(model.sensor_objid()[slot.id])
                .ok()
                .and_then(|site| model.site_quat().get(site).copied())
                .unwrap_or([1.0, 0.0, 0.0, 0.0]);
            // The site's +z axis, along which a rangefinder casts.
            let dir = [
                2.0 * (x * z + w * y),
                2.0 * (y * z - w * x),
                1.0 - 2.0 * (x * x + y * y),
            ];
            Ok((slot.adr, dir))
        };
        let (axis_adr, axis) = direction(name)?;
        let mut rays = vec![(axis_adr, eye_ray_weight(0.0))];
        for i in 1.. {
            let ray = eye_ray_name(name, i);
            if model.name_to_id(MjtObjBase::mjOBJ_SENSOR, &ray).is_none() {
                break;
            }
            let (adr, dir) = direction(&ray)?;
            let cos = (0..3)
                .map(|k| axis[k] * dir[k])
                .sum::<f64>()
                .clamp(-1.0, 1.0);
            rays.push((adr, eye_ray_weight(cos.acos())));
        }
        let total: f64 = rays.iter().map(|r| r.1).sum();
        rays.iter_mut().for_each(|r| r.1 /= total);
        Ok(Self { rays })
    }
}

impl SalamanderWorld {
    /// Loads an aquarium from an MJCF file (for example [`default_model_path`]).
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let model = load_mjcf(path)?;
        Self::from_model(model, path.to_owned())
    }

    /// Generates and loads the aquarium for `params` (another pool size, start, gains).
    pub fn from_params(params: &SalamanderParams) -> Result<Self, SimError> {
        let xml = params.mjcf()?;
        let label = format!(
            "generated salamander aquarium {} x {} m",
            params.pool_x, params.pool_y
        );
        Self::from_mjcf_str(&xml, &label)
    }

    /// Loads an aquarium from MJCF text (`label` names it in errors): a variant of the
    /// generated file, such as the integrators `examples/physics_study.rs` compares.
    pub fn from_mjcf_str(xml: &str, label: &str) -> Result<Self, SimError> {
        let model = load_mjcf_str(xml, label)?;
        Self::from_model(model, label.into())
    }

    fn from_model(model: MjModel, source: PathBuf) -> Result<Self, SimError> {
        let names = Names::new(&model, &source.display().to_string());
        let mut actuators = [0; 10];
        let mut joints = [JointSlot {
            qpos: 0,
            dof: 0,
            range: [0.0; 2],
        }; 10];
        for (i, n) in ACTION_CHANNELS.iter().enumerate() {
            actuators[i] = names.actuator(n)?;
            joints[i] = names.joint(n)?;
        }
        let head = names.body(HEAD)?;
        let ngeom = model.ffi().ngeom as usize;
        let wall: Vec<bool> = (0..ngeom)
            .map(|g| {
                model
                    .id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                    .is_some_and(|n| n.starts_with(WALL_PREFIX))
            })
            .collect();
        if !wall.iter().any(|&w| w) {
            return Err(SimError::MissingName {
                model: source.display().to_string(),
                kind: "geom",
                name: format!("{WALL_PREFIX}*"),
            });
        }
        // The salamander's bodies all descend from the head.
        let robot_body = subtree(&model, head);
        let start_key = model
            .name_to_id(MjtObjBase::mjOBJ_KEY, "start")
            .ok_or_else(|| SimError::MissingName {
                model: source.display().to_string(),
                kind: "keyframe",
                name: "start".into(),
            })?;
        let ids = Ids {
            actuators,
            joints,
            eyes: [
                Eye::find(&model, &names, EYE_LEFT)?,
                Eye::find(&model, &names, EYE_RIGHT)?,
            ],
            gps: names.sensor(GPS)?,
            head,
            yaw: names.joint("root_yaw")?,
            root_x: names.joint("root_x")?,
            root_y: names.joint("root_y")?,
            root: [
                names.joint(ROOT_JOINTS[0])?,
                names.joint(ROOT_JOINTS[1])?,
                names.joint(ROOT_JOINTS[2])?,
                names.joint(ROOT_JOINTS[3])?,
                names.joint(ROOT_JOINTS[4])?,
                names.joint(ROOT_JOINTS[5])?,
            ],
            pool: pool_interior(&model, &wall),
            wall,
            robot_body,
            start_key,
        };
        let dt = model.ffi().opt.timestep;
        let period = control_period(&model, &source)?;
        let substeps = model::substeps(period, dt).ok_or_else(|| SimError::BadModel {
            model: source.display().to_string(),
            what: format!(
                "numeric \"{CONTROL_PERIOD_NUMERIC}\" {period} s is not a whole number of {dt} s \
                 physics steps"
            ),
        })?;
        Ok(Self {
            model,
            ids,
            source,
            substeps,
            eye_rays: 1,
            eye_window: 1,
            eye_summary: EyeSummary::default(),
            observation: Observation::default(),
        })
    }

    /// Observes `observation` (the paper's by default).
    pub fn with_observation(mut self, observation: Observation) -> Self {
        self.observation = observation;
        self
    }

    /// The channels a trial of this world observes.
    pub fn observation_channels(&self) -> &'static [Channel] {
        self.observation.channels()
    }

    /// The observation of eye readings `left` and `right` (m) while swimming or not.
    pub fn observation_of(&self, left: f64, right: f64, swimming: bool) -> Vec<f64> {
        let mut o = vec![right - left, f64::from(u8::from(swimming))];
        if self.observation == Observation::DifferenceAndMean {
            o.push(0.5 * (left + right));
        }
        o
    }

    /// The observation of a swimmer in clear water: neither eye sees anything.
    pub fn clear_observation(&self) -> Vec<f64> {
        self.observation_of(EYE_RANGE, EYE_RANGE, true)
    }

    /// Reads each eye from `rays` rays: 1 (its axis only) or all the model has (Webots's
    /// weighted average over its cone, [`EYE_RAYS`] in the committed model).
    pub fn with_eye_rays(mut self, rays: usize) -> Result<Self, SimError> {
        let have = self.ids.eyes[0].rays.len().min(self.ids.eyes[1].rays.len());
        if rays != 1 && rays != have {
            let choice = if have == 1 {
                "its eyes have only the axis ray: read 1".to_owned()
            } else {
                format!("its eyes have {have} rays: read 1 (the axis) or {have}")
            };
            return Err(SimError::InvalidParameter {
                field: "eye_rays".into(),
                reason: format!("{}: {choice}, not {rays}", self.source.display()),
            });
        }
        self.eye_rays = rays;
        Ok(self)
    }

    /// How many rays each eye's reading averages (see [`SalamanderWorld::with_eye_rays`]).
    pub fn eye_rays(&self) -> usize {
        self.eye_rays
    }

    /// Observes each eye's reading averaged over the last `steps` control steps, the current
    /// one included (fewer right after a placement): 1 observes the present reading, as the
    /// paper does; the salamander's period (40 steps) averages out the head's sway, so the
    /// observation says where the body, not the swinging head, points. Only the observation
    /// is averaged: the CPG steers by the present eyes ([`SalamanderTrial::eyes`]).
    pub fn with_eye_window(mut self, steps: usize) -> Result<Self, SimError> {
        if !(1..=MAX_EYE_WINDOW).contains(&steps) {
            return Err(SimError::InvalidParameter {
                field: "eye_window".into(),
                reason: format!(
                    "control steps to average each eye over: 1 to {MAX_EYE_WINDOW}, not {steps}"
                ),
            });
        }
        self.eye_window = steps;
        Ok(self)
    }

    /// Over how many control steps the observation averages each eye (see
    /// [`SalamanderWorld::with_eye_window`]).
    pub fn eye_window(&self) -> usize {
        self.eye_window
    }

    /// Summarises each eye over the eye window by `summary` instead of the mean. With a
    /// window of 1 step both are the present reading.
    pub fn with_eye_summary(mut self, summary: EyeSummary) -> Self {
        self.eye_summary = summary;
        self
    }

    /// How the observation summarises each eye over the window.
    pub fn eye_summary(&self) -> EyeSummary {
        self.eye_summary
    }

    /// The MuJoCo model, shared by all trials.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// Where the model came from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The water inside the walls: (x_min, x_max), (y_min, y_max) of the walls' inner faces, m.
    pub fn pool(&self) -> [(f64, f64); 2] {
        self.ids.pool
    }

    /// Whether a straight body with its head origin at (x, y), facing `yaw`, lies at least
    /// `clearance` m (plus half its width) inside every wall: its snout and its tail's end,
    /// which bound it, both do.
    pub fn fits(&self, x: f64, y: f64, yaw: f64, clearance: f64) -> bool {
        if !(x.is_finite() && y.is_finite() && yaw.is_finite() && clearance.is_finite()) {
            return false;
        }
        let [(x0, x1), (y0, y1)] = self.ids.pool;
        let m = clearance + BODY_HALF_WIDTH;
        let (c, s) = (yaw.cos(), yaw.sin());
        [SNOUT, -TAIL_END].iter().all(|&along| {
            let (px, py) = (x + along * c, y + along * s);
            px >= x0 + m && px <= x1 - m && py >= y0 + m && py <= y1 - m
        })
    }

    /// Physics steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// How long each command is held, s: [`Self::substeps`] physics steps.
    pub fn control_period(&self) -> f64 {
        self.substeps as f64 * self.model.ffi().opt.timestep
    }

    fn names(&self) -> Names<'_> {
        Names::new(&self.model, &self.source.display().to_string())
    }

    /// Starts a trial at the model's "start" keyframe, limbs folded, spine straight.
    pub fn trial(&self) -> Result<SalamanderTrial<'_>, SimError> {
        let mut physics = Physics::new(&self.model);
        physics
            .data
            .reset_keyframe(self.ids.start_key)
            .map_err(|e| SimError::BadModel {
                model: self.source.display().to_string(),
                what: format!("keyframe \"start\": {e}"),
            })?;
        physics.data.forward();
        let mut t = SalamanderTrial {
            world: self,
            physics,
            swimming: false,
            seen: VecDeque::with_capacity(self.eye_window),
        };
        t.update_mode();
        t.remember_eyes();
        Ok(t)
    }
}

/// The innermost wall faces on each side of the origin. A wall is a box; its thin axis tells
/// whether it bounds x or y.
fn pool_interior(model: &MjModel, wall: &[bool]) -> [(f64, f64); 2] {
    let mut out = [(f64::NEG_INFINITY, f64::INFINITY); 2];
    for (g, _) in wall.iter().enumerate().filter(|(_, w)| **w) {
        let (pos, size) = (model.geom_pos()[g], model.geom_size()[g]);
        let axis = usize::from(size[1] < size[0]);
        let face = pos[axis] - pos[axis].signum() * size[axis];
        let (lo, hi) = &mut out[axis];
        if pos[axis] < 0.0 {
            *lo = lo.max(face);
        } else {
            *hi = hi.min(face);
        }
    }
    out
}

/// The control period the file declares in its `<numeric name="control_period">`.
fn control_period(model: &MjModel, source: &Path) -> Result<f64, SimError> {
    let missing = || SimError::MissingName {
        model: source.display().to_string(),
        kind: "numeric",
        name: CONTROL_PERIOD_NUMERIC.into(),
    };
    let id = model
        .name_to_id(MjtObjBase::mjOBJ_NUMERIC, CONTROL_PERIOD_NUMERIC)
        .ok_or_else(missing)?;
    let adr = usize::try_from(model.numeric_adr()[id]).map_err(|_| missing())?;
    let period = *model.numeric_data().get(adr).ok_or_else(missing)?;
    if !(period.is_finite() && period > 0.0) {
        return Err(SimError::BadModel {
            model: source.display().to_string(),
            what: format!("numeric \"{CONTROL_PERIOD_NUMERIC}\" {period} s is not a positive time"),
        });
    }
    Ok(period)
}

/// A contact between the salamander and a pool wall.
#[derive(Debug, Clone, PartialEq)]
pub struct WallContact {
    /// The wall geom's name.
    pub wall: String,
    /// Contact point, world frame, m.
    pub position: [f64; 3],
    /// Normal force, N.
    pub force: f64,
}

/// One swimming trial: its own `MjData` on the shared model. `Send`.
#[derive(Debug)]
pub struct SalamanderTrial<'w> {
    world: &'w SalamanderWorld,
    physics: Physics<'w>,
    swimming: bool,
    /// The eyes (left, right) at the last [`SalamanderWorld::eye_window`] control steps,
    /// oldest first, the present last.
    seen: VecDeque<(f64, f64)>,
}

impl SalamanderTrial<'_> {
    /// One ray's distance as Webots's generic sensor takes it: the hit distance within range,
    /// the range when the ray hits nothing (MuJoCo reads -1).
    fn ray(&self, adr: usize) -> f64 {
        let raw = self.physics.data.sensordata()[adr];
        if raw < 0.0 {
            EYE_RANGE
        } else {
            raw.clamp(0.0, EYE_RANGE)
        }
    }

    fn eye(&self, eye: &Eye) -> f64 {
        if self.world.eye_rays == 1 {
            return self.ray(eye.rays[0].0);
        }
        // The weights sum to 1 only to rounding; a clear view must read the range exactly.
        let sum: f64 = eye.rays.iter().map(|&(adr, w)| w * self.ray(adr)).sum();
        sum.min(EYE_RANGE)
    }

    /// The two eye readings (left, right), m in [0, 0.7]; 0.7 means nothing within range.
    pub fn eyes(&self) -> (f64, f64) {
        let [l, r] = &self.world.ids.eyes;
        (self.eye(l), self.eye(r))
    }

    /// Each eye's reading summarised over the world's eye window (averaged, or the nearest
    /// with [`EyeSummary::Nearest`]): what the trial observes.
    pub fn observed_eyes(&self) -> (f64, f64) {
        if self.world.eye_window == 1 {
            return self.eyes();
        }
        if self.world.eye_summary == EyeSummary::Nearest {
            return self
                .seen
                .iter()
                .fold((EYE_RANGE, EYE_RANGE), |(l, r), &(a, b)| {
                    (l.min(a), r.min(b))
                });
        }
        let n = self.seen.len() as f64;
        let (l, r) = self
            .seen
            .iter()
            .fold((0.0, 0.0), |(l, r), &(a, b)| (l + a, r + b));
        (l / n, r / n)
    }

    fn remember_eyes(&mut self) {
        if self.world.eye_window == 1 {
            return;
        }
        if self.seen.len() == self.world.eye_window {
            self.seen.pop_front();
        }
        let eyes = self.eyes();
        self.seen.push_back(eyes);
    }

    /// Right minus left eye reading: the paper's observation and the CPG's spineOffset.
    pub fn proximity_diff(&self) -> f64 {
        let (l, r) = self.eyes();
        r - l
    }

    /// The head's GPS position, m.
    pub fn head_position(&self) -> [f64; 3] {
        let s = self.physics.data.sensordata();
        let a = self.world.ids.gps.adr;
        [s[a], s[a + 1], s[a + 2]]
    }

    /// The body's root joints ([`ROOT_JOINTS`]: m, m, m, rad, rad, rad): with
    /// [`SalamanderTrial::joint_angles`] the whole `qpos`, so a recorded swim can be
    /// replayed.
    pub fn root_pose(&self) -> [f64; 6] {
        let q = self.physics.data.qpos();
        self.world.ids.root.map(|j| q[j.qpos])
    }

    /// Heading of the head's +x axis about the vertical, rad (unwrapped).
    pub fn heading(&self) -> f64 {
        self.physics.data.qpos()[self.world.ids.yaw.qpos]
    }

    /// Moves the robot, at rest with a straight spine, to head position (x, y) facing `yaw`
    /// (rad, about the vertical), keeping the depth. The straight body must lie at least
    /// [`PLACE_CLEARANCE`] m inside every wall (see [`SalamanderWorld::fits`]).
    pub fn place(&mut self, x: f64, y: f64, yaw: f64) -> Result<(), SimError> {
        if !self.world.fits(x, y, yaw, PLACE_CLEARANCE) {
            let [(x0, x1), (y0, y1)] = self.world.ids.pool;
            return Err(SimError::InvalidParameter {
                field: "placement".into(),
                reason: format!(
                    "a straight body with its head at ({x}, {y}) facing {yaw} rad is not \
                     {PLACE_CLEARANCE} m inside the pool x [{x0}, {x1}], y [{y0}, {y1}]"
                ),
            });
        }
        let ids = &self.world.ids;
        let body = self.world.model.body_pos()[ids.head];
        let d = &mut self.physics.data;
        d.reset_keyframe(ids.start_key)
            .map_err(|e| SimError::BadModel {
                model: self.world.source.display().to_string(),
                what: format!("keyframe \"start\": {e}"),
            })?;
        let q = d.qpos_mut();
        q[ids.root_x.qpos] = x - body[0];
        q[ids.root_y.qpos] = y - body[1];
        q[ids.yaw.qpos] = yaw;
        d.forward();
        self.swimming = false;
        self.update_mode();
        self.seen.clear();
        self.remember_eyes();
        Ok(())
    }

    /// Webots's mode switch on the GPS height: true while swimming.
    pub fn swimming(&self) -> bool {
        self.swimming
    }

    fn update_mode(&mut self) {
        let z = self.head_position()[2];
        if self.swimming && z > WALK_ABOVE {
            self.swimming = false;
        } else if !self.swimming && z < SWIM_BELOW {
            self.swimming = true;
        }
    }

    /// The 10 joint angles in [`ACTION_CHANNELS`] order, rad.
    pub fn joint_angles(&self) -> [f64; 10] {
        let q = self.physics.data.qpos();
        self.world.ids.joints.map(|j| q[j.qpos])
    }

    /// Contacts between any part of the salamander and a wall, now.
    pub fn wall_contacts(&self) -> Vec<WallContact> {
        let ids = &self.world.ids;
        let d = &self.physics.data;
        let m = &self.world.model;
        let geom_body = m.geom_bodyid();
        let mut out = Vec::new();
        for (i, c) in d.contact().iter().enumerate() {
            let (g1, g2) = (c.geom[0] as usize, c.geom[1] as usize);
            let wall = if ids.wall[g1] && ids.robot_body[geom_body[g2] as usize] {
                g1
            } else if ids.wall[g2] && ids.robot_body[geom_body[g1] as usize] {
                g2
            } else {
                continue;
            };
            out.push(WallContact {
                wall: m
                    .id_to_name(MjtObjBase::mjOBJ_GEOM, wall)
                    .unwrap_or("wall")
                    .to_owned(),
                position: c.pos,
                force: d.contact_force(i)[0],
            });
        }
        out
    }

    /// True while any part of the body touches a wall.
    pub fn touching_wall(&self) -> bool {
        !self.wall_contacts().is_empty()
    }

    /// Read access to MuJoCo's state.
    pub fn data(&self) -> &MjData<&MjModel> {
        &self.physics.data
    }

    /// The head body's index.
    pub fn head_body(&self) -> usize {
        self.world.ids.head
    }
}

impl World for SalamanderTrial<'_> {
    fn observation_channels(&self) -> &'static [Channel] {
        self.world.observation_channels()
    }

    fn action_channels(&self) -> &'static [&'static str] {
        &ACTION_CHANNELS
    }

    fn observe(&self) -> Vec<f64> {
        let (l, r) = self.observed_eyes();
        self.world.observation_of(l, r, self.swimming)
    }

    /// Targets beyond the joint limits are clamped to them, as Webots's controller does.
    fn command(&mut self, target: &[f64]) -> Result<(), SimError> {
        check_command(target, &ACTION_CHANNELS, "salamander command")?;
        let ctrl = self.physics.data.ctrl_mut();
        for ((a, j), v) in self
            .world
            .ids
            .actuators
            .iter()
            .zip(&self.world.ids.joints)
            .zip(target)
        {
            ctrl[*a] = v.clamp(j.range[0], j.range[1]);
        }
        Ok(())
    }

    fn advance(&mut self) -> Result<(), SimError> {
        self.physics.step(self.world.substeps)?;
        self.update_mode();
        self.remember_eyes();
        Ok(())
    }

    fn push(&mut self, body: &str, force: [f64; 3], duration: f64) -> Result<(), SimError> {
        self.physics
            .push_named(&self.world.names(), body, force, duration)
    }

    fn time(&self) -> f64 {
        self.physics.time()
    }

    fn control_period(&self) -> f64 {
        self.world.control_period()
    }
}
