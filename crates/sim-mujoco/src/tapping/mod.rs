//! The tapping pair: a NAO-like producer taps a NAO-like receiver's skin-covered upper arm.
//!
//! Observation (paper IV-A): the producer's 5 left-arm joint angles, the fingertip pressure
//! and the total skin pressure (both touch readings in newtons). No velocities and no time:
//! that is what makes the double tap a hidden-state problem. Action: the 5 target angles.

mod model;
mod poses;

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::{MjModel, MjtObjBase};

pub use model::{
    ARM_JOINTS, ArmJoint, FINGERTIP_GEOM, FINGERTIP_POS, FINGERTIP_SITE, FINGERTIP_TOUCH,
    SKIN_BODY, SKIN_GEOM, TappingParams, taxel_name,
};
pub use poses::TappingPose;

use crate::error::SimError;
use crate::names::{JointSlot, Names, SensorSlot};
use crate::physics::{Physics, load_mjcf, load_mjcf_str, subtree};
use crate::world::{Channel, ChannelKind, World, check_command};

/// The observation, in [`World::observe`] order: the producer's measured joint angles and
/// the two touch readings (no velocities: the double tap's hidden state). [`observation`]
/// assembles it, for a running trial and for a recorded period alike.
pub const OBSERVATION: [Channel; 7] = [
    angle("LShoulderPitch"),
    angle("LShoulderRoll"),
    angle("LElbowYaw"),
    angle("LElbowRoll"),
    angle("LWristYaw"),
    Channel {
        name: "fingertip_pressure",
        kind: ChannelKind::Pressure,
    },
    Channel {
        name: "skin_pressure",
        kind: ChannelKind::Pressure,
    },
];

const fn angle(name: &'static str) -> Channel {
    Channel {
        name,
        kind: ChannelKind::Angle,
    }
}

/// The observation of [`OBSERVATION`] from its parts: joint angles (rad), fingertip and
/// skin readings (N).
pub fn observation(joints: [f64; 5], fingertip: f64, skin: f64) -> Vec<f64> {
    let mut o = Vec::with_capacity(OBSERVATION.len());
    o.extend(joints);
    o.push(fingertip);
    o.push(skin);
    o
}
/// Action channel names (target joint angles, rad), in [`World::command`] order.
pub const ACTION_CHANNELS: [&str; 5] = [
    "LShoulderPitch",
    "LShoulderRoll",
    "LElbowYaw",
    "LElbowRoll",
    "LWristYaw",
];

/// The paper recorded its demonstrations at about 50 Hz, so one control period is 20 ms.
pub const CONTROL_PERIOD: f64 = 0.02;

/// Where the default tapping model lives in the repository.
pub fn default_model_path() -> PathBuf {
    crate::models_dir().join("tapping").join("tapping.xml")
}

/// Indices of everything the API reads, resolved once.
#[derive(Debug)]
struct Ids {
    actuators: [usize; 5],
    joints: [JointSlot; 5],
    fingertip_touch: SensorSlot,
    fingertip_pos: SensorSlot,
    taxels: Vec<SensorSlot>,
    /// The taxels' sites, in the order of `taxels`.
    taxel_sites: Vec<usize>,
    rings: usize,
    columns: usize,
    fingertip_geom: usize,
    skin_body: usize,
    skin_geom: usize,
    /// Per geom: part of the producer's arm (the subtree of the first arm joint's body).
    arm_geom: Vec<bool>,
}

/// A loaded tapping world: the shared, read-only model. Make one [`TappingTrial`] per trial.
#[derive(Debug)]
pub struct TappingWorld {
    model: MjModel,
    ids: Ids,
    source: PathBuf,
    substeps: usize,
}

impl TappingWorld {
    /// Loads a tapping model from an MJCF file (for example [`default_model_path`]).
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let model = load_mjcf(path)?;
        Self::from_model(model, path.to_owned())
    }

    /// Generates and loads the world for `params` (no file involved).
    pub fn from_params(params: &TappingParams) -> Result<Self, SimError> {
        let xml = params.mjcf()?;
        let label = "generated tapping model";
        let model = load_mjcf_str(&xml, label)?;
        Self::from_model(model, label.into())
    }

    fn from_model(model: MjModel, source: PathBuf) -> Result<Self, SimError> {
        let names = Names::new(&model, &source.display().to_string());
        let mut actuators = [0; 5];
        let mut joints = [JointSlot {
            qpos: 0,
            dof: 0,
            range: [0.0; 2],
        }; 5];
        for (i, j) in ARM_JOINTS.iter().enumerate() {
            actuators[i] = names.actuator(j.name)?;
            joints[i] = names.joint(j.name)?;
        }
        // The grid's shape is read back from the names so a model with another grid works.
        let columns = (0..)
            .take_while(|&c| names.sensor(&taxel_name(0, c)).is_ok())
            .count();
        let rings = (0..)
            .take_while(|&r| names.sensor(&taxel_name(r, 0)).is_ok())
            .count();
        if rings == 0 || columns == 0 {
            names.sensor(&taxel_name(0, 0))?;
        }
        let mut taxels = Vec::with_capacity(rings * columns);
        let mut taxel_sites = Vec::with_capacity(rings * columns);
        for r in 0..rings {
            for c in 0..columns {
                taxels.push(names.sensor(&taxel_name(r, c))?);
                taxel_sites.push(names.site(&taxel_name(r, c))?);
            }
        }
        names.site(FINGERTIP_SITE)?;
        let shoulder = model.jnt_bodyid()[names.joint_id(ARM_JOINTS[0].name)?] as usize;
        let arm_body = subtree(&model, shoulder);
        let arm_geom = model
            .geom_bodyid()
            .iter()
            .map(|&b| arm_body[b as usize])
            .collect();
        let ids = Ids {
            actuators,
            joints,
            fingertip_touch: names.sensor(FINGERTIP_TOUCH)?,
            fingertip_pos: names.sensor(FINGERTIP_POS)?,
            taxels,
            taxel_sites,
            rings,
            columns,
            fingertip_geom: names.geom(FINGERTIP_GEOM)?,
            skin_body: names.body(SKIN_BODY)?,
            skin_geom: names.geom(SKIN_GEOM)?,
            arm_geom,
        };
        let dt = model.ffi().opt.timestep;
        let substeps = (CONTROL_PERIOD / dt).round().max(1.0) as usize;
        Ok(Self {
            model,
            ids,
            source,
            substeps,
        })
    }

    fn names(&self) -> Names<'_> {
        Names::new(&self.model, &self.source.display().to_string())
    }

    /// Checks that the model has a body named `name`, as a push needs.
    pub fn check_body(&self, name: &str) -> Result<(), SimError> {
        self.names().body(name).map(|_| ())
    }

    /// The MuJoCo model, shared by all trials.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// Each arm joint's range `[low, high]`, rad, in [`ACTION_CHANNELS`] order: where a
    /// command is clamped to.
    pub fn joint_ranges(&self) -> [[f64; 2]; 5] {
        std::array::from_fn(|k| self.ids.joints[k].range)
    }

    /// Where the model came from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Physics steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// How long each command is held, s: [`Self::substeps`] physics steps.
    pub fn control_period(&self) -> f64 {
        self.substeps as f64 * self.model.ffi().opt.timestep
    }

    /// Taxel grid shape: (rings along the arm, columns around it).
    pub fn taxel_grid(&self) -> (usize, usize) {
        (self.ids.rings, self.ids.columns)
    }

    /// Each taxel's centre in world coordinates, m, ring-major: where the receiver's skin
    /// is (the receiver does not move).
    pub fn taxel_positions(&self) -> Vec<[f64; 3]> {
        let mut scratch = Physics::new(&self.model);
        scratch.data.forward_kinematics();
        let xpos = scratch.data.site_xpos();
        self.ids.taxel_sites.iter().map(|&s| xpos[s]).collect()
    }

    /// Starts a trial with the arm at rest in `pose`.
    pub fn trial(&self, pose: TappingPose) -> TappingTrial<'_> {
        let mut t = TappingTrial {
            world: self,
            physics: Physics::new(&self.model),
            target: pose.joints(),
            in_contact: false,
            events: Vec::new(),
        };
        t.place(pose.joints());
        t
    }
}

/// Start or end of a fingertip-on-skin contact, found at the end of a control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactEvent {
    /// The fingertip touched the skin.
    Touch {
        /// Simulated time, s.
        time: f64,
        /// Contact normal force at that moment, N.
        force: f64,
    },
    /// The fingertip left the skin.
    Release {
        /// Simulated time, s.
        time: f64,
    },
}

/// One tapping trial: its own `MjData` on the shared model. `Send`, so trials can run on
/// rayon workers.
#[derive(Debug)]
pub struct TappingTrial<'w> {
    world: &'w TappingWorld,
    physics: Physics<'w>,
    target: [f64; 5],
    in_contact: bool,
    events: Vec<ContactEvent>,
}

impl TappingTrial<'_> {
    /// Puts the arm at `q` at rest, holding it there, without simulating the way there.
    fn place(&mut self, q: [f64; 5]) {
        let ids = &self.world.ids;
        let q = clamp_to_joints(&ids.joints, q);
        let d = &mut self.physics.data;
        for (j, v) in ids.joints.iter().zip(q) {
            d.qpos_mut()[j.qpos] = v;
            d.qvel_mut()[j.dof] = 0.0;
        }
        for (a, v) in ids.actuators.iter().zip(q) {
            d.ctrl_mut()[*a] = v;
        }
        self.target = q;
        d.forward();
        self.in_contact = self.fingertip_skin_force().is_some();
    }

    /// Teleports the arm to `q` at rest (for setting up a trial or a test).
    pub fn set_joints(&mut self, q: &[f64]) -> Result<(), SimError> {
        check_command(q, &ACTION_CHANNELS, "tapping joint configuration")?;
        let mut a = [0.0; 5];
        a.copy_from_slice(q);
        self.place(a);
        Ok(())
    }

    /// The 5 arm joint angles, rad.
    pub fn joint_angles(&self) -> [f64; 5] {
        let q = self.physics.data.qpos();
        self.world.ids.joints.map(|j| q[j.qpos])
    }

    /// The target the actuators currently hold (after clamping to the joint limits).
    pub fn target(&self) -> [f64; 5] {
        self.target
    }

    /// Fingertip touch reading, N.
    pub fn fingertip_pressure(&self) -> f64 {
        self.physics.data.sensordata()[self.world.ids.fingertip_touch.adr]
    }

    /// Each taxel's touch reading, N, ring-major (see [`TappingWorld::taxel_grid`]).
    pub fn taxel_pressures(&self) -> Vec<f64> {
        let s = self.physics.data.sensordata();
        self.world.ids.taxels.iter().map(|t| s[t.adr]).collect()
    }

    /// Sum of all taxel readings, N: what the skin as a whole reports.
    pub fn skin_pressure(&self) -> f64 {
        let s = self.physics.data.sensordata();
        self.world.ids.taxels.iter().map(|t| s[t.adr]).sum()
    }

    /// The fingertip's world position, m (task space for plots).
    pub fn fingertip_position(&self) -> [f64; 3] {
        let s = self.physics.data.sensordata();
        let a = self.world.ids.fingertip_pos.adr;
        [s[a], s[a + 1], s[a + 2]]
    }

    /// Forward kinematics of the fingertip for a joint configuration, without disturbing the
    /// trial's state (works on a scratch copy).
    pub fn fingertip_at(&self, q: &[f64]) -> Result<[f64; 3], SimError> {
        check_command(q, &ACTION_CHANNELS, "tapping joint configuration")?;
        let mut scratch = Physics::new(&self.world.model);
        for (j, v) in self.world.ids.joints.iter().zip(q) {
            scratch.data.qpos_mut()[j.qpos] = *v;
        }
        scratch.data.forward_kinematics();
        let site = self.world.names().site(FINGERTIP_SITE)?;
        Ok(scratch.data.site_xpos()[site])
    }

    /// Normal force of the fingertip-on-skin contact, if they touch now.
    pub fn fingertip_skin_force(&self) -> Option<f64> {
        let ids = &self.world.ids;
        let d = &self.physics.data;
        let mut total = None;
        for (i, c) in d.contact().iter().enumerate() {
            let pair = [c.geom[0] as usize, c.geom[1] as usize];
            let hits = pair.contains(&ids.fingertip_geom) && pair.contains(&ids.skin_geom);
            if hits && c.efc_address >= 0 {
                let f = d.contact_force(i)[0];
                *total.get_or_insert(0.0) += f;
            }
        }
        total
    }

    /// A contact of the producer's arm with anything but the skin, if there is one now: the
    /// names of the arm's geom and of the other. A teacher never guides the hand into the
    /// receiver's body, so demonstrations refuse these; reproductions count them.
    pub fn stray_contact(&self) -> Option<(String, String)> {
        let ids = &self.world.ids;
        let m = &self.world.model;
        let name = |g: usize| {
            m.id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                .map_or_else(|| format!("geom {g}"), str::to_owned)
        };
        self.physics.data.contact().iter().find_map(|c| {
            let [a, b] = [c.geom[0] as usize, c.geom[1] as usize];
            let (arm, other) = match (ids.arm_geom[a], ids.arm_geom[b]) {
                (true, false) => (a, b),
                (false, true) => (b, a),
                _ => return None,
            };
            (other != ids.skin_geom && c.efc_address >= 0).then(|| (name(arm), name(other)))
        })
    }

    /// Touch and release events since the last call.
    pub fn drain_contact_events(&mut self) -> Vec<ContactEvent> {
        std::mem::take(&mut self.events)
    }

    /// The skin body's index, for callers that inspect MuJoCo directly.
    pub fn skin_body(&self) -> usize {
        self.world.ids.skin_body
    }

    /// Read access to MuJoCo's state.
    pub fn data(&self) -> &mujoco_rs::prelude::MjData<&MjModel> {
        &self.physics.data
    }
}

fn clamp_to_joints(joints: &[JointSlot; 5], q: [f64; 5]) -> [f64; 5] {
    let mut out = q;
    for (v, j) in out.iter_mut().zip(joints) {
        *v = v.clamp(j.range[0], j.range[1]);
    }
    out
}

impl World for TappingTrial<'_> {
    fn observation_channels(&self) -> &'static [Channel] {
        &OBSERVATION
    }

    fn action_channels(&self) -> &'static [&'static str] {
        &ACTION_CHANNELS
    }

    fn observe(&self) -> Vec<f64> {
        observation(
            self.joint_angles(),
            self.fingertip_pressure(),
            self.skin_pressure(),
        )
    }

    /// Targets outside NAO's joint limits are clamped to them, as NAOqi does.
    fn command(&mut self, target: &[f64]) -> Result<(), SimError> {
        check_command(target, &ACTION_CHANNELS, "tapping command")?;
        let mut q = [0.0; 5];
        q.copy_from_slice(target);
        let q = clamp_to_joints(&self.world.ids.joints, q);
        let ctrl = self.physics.data.ctrl_mut();
        for (a, v) in self.world.ids.actuators.iter().zip(q) {
            ctrl[*a] = v;
        }
        self.target = q;
        Ok(())
    }

    fn advance(&mut self) -> Result<(), SimError> {
        self.physics.step(self.world.substeps)?;
        let force = self.fingertip_skin_force();
        let time = self.physics.time();
        match (self.in_contact, force) {
            (false, Some(force)) => self.events.push(ContactEvent::Touch { time, force }),
            (true, None) => self.events.push(ContactEvent::Release { time }),
            _ => {}
        }
        self.in_contact = force.is_some();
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
