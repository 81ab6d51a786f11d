//! Name-to-index resolution. The worlds resolve every name once at load time so a typo in a
//! model shows up as one error naming the element, never as a wrong reading later.

use mujoco_rs::prelude::{MjModel, MjtObjBase};

use crate::error::SimError;

/// Resolves names of one model and reports missing ones with the model's name.
#[derive(Debug)]
pub(crate) struct Names<'a> {
    model: &'a MjModel,
    model_name: String,
}

/// Where a sensor's values live in `sensordata`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SensorSlot {
    pub id: usize,
    pub adr: usize,
    pub dim: usize,
}

/// Where a 1-dof joint's state lives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointSlot {
    pub qpos: usize,
    pub dof: usize,
    pub range: [f64; 2],
}

impl<'a> Names<'a> {
    /// `label` identifies the model in errors (its file, or what generated it).
    pub(crate) fn new(model: &'a MjModel, label: &str) -> Self {
        Self {
            model,
            model_name: label.to_owned(),
        }
    }

    fn id(&self, kind: &'static str, ty: MjtObjBase, name: &str) -> Result<usize, SimError> {
        let missing = || SimError::MissingName {
            model: self.model_name.clone(),
            kind,
            name: name.to_owned(),
        };
        // mj_name2id takes a C string; an interior NUL would make mujoco-rs panic.
        if name.contains('\0') {
            return Err(missing());
        }
        self.model.name_to_id(ty, name).ok_or_else(missing)
    }

    pub(crate) fn sensor(&self, name: &str) -> Result<SensorSlot, SimError> {
        let id = self.id("sensor", MjtObjBase::mjOBJ_SENSOR, name)?;
        Ok(SensorSlot {
            id,
            adr: self.model.sensor_adr()[id] as usize,
            dim: self.model.sensor_dim()[id] as usize,
        })
    }

    pub(crate) fn actuator(&self, name: &str) -> Result<usize, SimError> {
        self.id("actuator", MjtObjBase::mjOBJ_ACTUATOR, name)
    }

    /// A joint's index.
    pub(crate) fn joint_id(&self, name: &str) -> Result<usize, SimError> {
        self.id("joint", MjtObjBase::mjOBJ_JOINT, name)
    }

    /// A hinge or slide joint (one qpos, one dof).
    pub(crate) fn joint(&self, name: &str) -> Result<JointSlot, SimError> {
        let id = self.joint_id(name)?;
        let qpos = self.model.jnt_qposadr()[id] as usize;
        let dof = self.model.jnt_dofadr()[id] as usize;
        let next_q = self
            .model
            .jnt_qposadr()
            .get(id + 1)
            .map_or(self.model.ffi().nq as usize, |&a| a as usize);
        if next_q != qpos + 1 {
            return Err(SimError::BadModel {
                model: self.model_name.clone(),
                what: format!("joint {name:?} is not a single-dof hinge or slide"),
            });
        }
        Ok(JointSlot {
            qpos,
            dof,
            range: self.model.jnt_range()[id],
        })
    }

    pub(crate) fn body(&self, name: &str) -> Result<usize, SimError> {
        self.id("body", MjtObjBase::mjOBJ_BODY, name)
    }

    pub(crate) fn geom(&self, name: &str) -> Result<usize, SimError> {
        self.id("geom", MjtObjBase::mjOBJ_GEOM, name)
    }

    pub(crate) fn site(&self, name: &str) -> Result<usize, SimError> {
        self.id("site", MjtObjBase::mjOBJ_SITE, name)
    }
}
