//! The LASA benchmark's world: a point in the plane on two slide joints, driven by two
//! velocity servos (`models/planar/point.xml`). One physics step is one sample of the data
//! it reproduces: [`PlanarWorld::load`] sets the step to the shape's sampling period.
//!
//! Observation: the point's position `x, y` (and, if asked, its velocity `vx, vy`), read by
//! MuJoCo's joint sensors. Action: the commanded velocity `vx, vy`, held by the servos.

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::{MjData, MjModel};

use crate::error::SimError;
use crate::names::{JointSlot, Names, SensorSlot};
use crate::physics::{Physics, load_mjcf_with_timestep};
use crate::world::{Channel, ChannelKind, World, check_command};

/// The position channels.
pub const POSITION: [Channel; 2] = [
    Channel {
        name: "x",
        kind: ChannelKind::Position,
    },
    Channel {
        name: "y",
        kind: ChannelKind::Position,
    },
];
/// The position and the velocity.
pub const POSITION_AND_VELOCITY: [Channel; 4] = [
    POSITION[0],
    POSITION[1],
    Channel {
        name: "vx",
        kind: ChannelKind::Velocity,
    },
    Channel {
        name: "vy",
        kind: ChannelKind::Velocity,
    },
];
/// The commanded velocity, length units per second.
pub const ACTION_CHANNELS: [&str; 2] = ["vx", "vy"];

/// What the point observes (`[world] observation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observation {
    /// [`POSITION`].
    #[default]
    Position,
    /// [`POSITION_AND_VELOCITY`].
    PositionAndVelocity,
}

impl Observation {
    /// The channels [`World::observe`] returns.
    pub fn channels(self) -> &'static [Channel] {
        match self {
            Observation::Position => &POSITION,
            Observation::PositionAndVelocity => &POSITION_AND_VELOCITY,
        }
    }
}

/// The committed model, `models/planar/point.xml`.
pub fn default_model_path() -> PathBuf {
    crate::models_dir().join("planar").join("point.xml")
}

/// Where the model's joints, servos and sensors are.
#[derive(Debug, Clone, Copy)]
struct Ids {
    joints: [JointSlot; 2],
    servos: [usize; 2],
    position: [SensorSlot; 2],
    velocity: [SensorSlot; 2],
    point: usize,
}

/// The loaded model, shared by every trial of one sampling period.
#[derive(Debug)]
pub struct PlanarWorld {
    model: MjModel,
    source: PathBuf,
    ids: Ids,
    observation: Observation,
}

impl PlanarWorld {
    /// Loads `path` with its physics step set to `timestep` s, and resolves its names.
    pub fn load(
        path: &Path,
        timestep: f64,
        observation: Observation,
    ) -> Result<PlanarWorld, SimError> {
        let model = load_mjcf_with_timestep(path, timestep)?;
        let label = path.display().to_string();
        let names = Names::new(&model, &label);
        let joints = [names.joint("x")?, names.joint("y")?];
        let servos = [names.actuator("vx")?, names.actuator("vy")?];
        let position = [names.sensor("x")?, names.sensor("y")?];
        let velocity = [names.sensor("vx")?, names.sensor("vy")?];
        let point = names.body("point")?;
        for (what, slot) in [("x", position[0]), ("y", position[1])]
            .into_iter()
            .chain([("vx", velocity[0]), ("vy", velocity[1])])
        {
            if slot.dim != 1 {
                return Err(SimError::BadModel {
                    model: label,
                    what: format!("sensor {what:?} has {} values, expected 1", slot.dim),
                });
            }
        }
        let ids = Ids {
            joints,
            servos,
            position,
            velocity,
            point,
        };
        Ok(PlanarWorld {
            model,
            source: path.to_owned(),
            ids,
            observation,
        })
    }

    /// The model, for rendering its states.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// The file it was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The physics step, s: one sample of the data.
    pub fn timestep(&self) -> f64 {
        self.model.opt().timestep
    }

    /// The point's body.
    pub fn point_body(&self) -> usize {
        self.ids.point
    }

    /// A trial at rest at the origin.
    pub fn trial(&self) -> PlanarTrial<'_> {
        let mut physics = Physics::new(&self.model);
        physics.data.forward();
        PlanarTrial {
            world: self,
            physics,
        }
    }
}

/// One running trial.
#[derive(Debug)]
pub struct PlanarTrial<'w> {
    world: &'w PlanarWorld,
    physics: Physics<'w>,
}

impl PlanarTrial<'_> {
    /// Puts the point at rest at `(x, y)`, time and commands reset.
    pub fn place(&mut self, [x, y]: [f64; 2]) -> Result<(), SimError> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(SimError::InvalidParameter {
                field: "placement".into(),
                reason: format!("({x}, {y}) is not finite"),
            });
        }
        let [jx, jy] = self.world.ids.joints;
        let data = &mut self.physics.data;
        data.reset();
        data.qpos_mut()[jx.qpos] = x;
        data.qpos_mut()[jy.qpos] = y;
        data.forward();
        Ok(())
    }

    /// The point's position, as its sensors read it.
    pub fn position(&self) -> [f64; 2] {
        self.read(self.world.ids.position)
    }

    /// The point's velocity, as its sensors read it.
    pub fn velocity(&self) -> [f64; 2] {
        self.read(self.world.ids.velocity)
    }

    fn read(&self, slots: [SensorSlot; 2]) -> [f64; 2] {
        let data = self.physics.data.sensordata();
        slots.map(|s| data[s.adr])
    }

    /// The MuJoCo state, for recording it.
    pub fn data(&self) -> &MjData<&MjModel> {
        &self.physics.data
    }
}

impl World for PlanarTrial<'_> {
    fn observation_channels(&self) -> &'static [Channel] {
        self.world.observation.channels()
    }

    fn action_channels(&self) -> &'static [&'static str] {
        &ACTION_CHANNELS
    }

    fn observe(&self) -> Vec<f64> {
        let [x, y] = self.position();
        match self.world.observation {
            Observation::Position => vec![x, y],
            Observation::PositionAndVelocity => {
                let [vx, vy] = self.velocity();
                vec![x, y, vx, vy]
            }
        }
    }

    /// The velocity the servos hold from now on.
    fn command(&mut self, target: &[f64]) -> Result<(), SimError> {
        check_command(target, &ACTION_CHANNELS, "planar command")?;
        let ctrl = self.physics.data.ctrl_mut();
        for (servo, v) in self.world.ids.servos.iter().zip(target) {
            ctrl[*servo] = *v;
        }
        Ok(())
    }

    /// One physics step: one sample. MuJoCo computes the sensors before it integrates, so
    /// a forward pass follows: the readings are the state after the step, not before it.
    fn advance(&mut self) -> Result<(), SimError> {
        self.physics.step(1)?;
        self.physics.data.forward();
        Ok(())
    }

    fn push(&mut self, body: &str, force: [f64; 3], duration: f64) -> Result<(), SimError> {
        let names = Names::new(&self.world.model, &self.world.source.display().to_string());
        self.physics.push_named(&names, body, force, duration)
    }

    fn time(&self) -> f64 {
        self.physics.time()
    }

    fn control_period(&self) -> f64 {
        self.world.timestep()
    }
}
