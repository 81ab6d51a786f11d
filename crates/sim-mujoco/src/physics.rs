//! Loading MJCF and stepping MuJoCo safely: divergence becomes an error value, external pushes
//! expire on their own.

use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjSpec, MjtWarning};

use crate::error::SimError;

/// Loads an MJCF file from disk with MuJoCo's own parser.
pub fn load_mjcf(path: &Path) -> Result<MjModel, SimError> {
    check_path(path)?;
    let model = MjModel::from_xml(path).map_err(|e| load_error(path, e.to_string()))?;
    check_timestep(&model).map_err(|m| load_error(path, m))?;
    Ok(model)
}

/// Loads an MJCF file as [`load_mjcf`] does, with its physics step replaced by `timestep`
/// s (a world whose step is its data's sampling period, not the file's).
pub fn load_mjcf_with_timestep(path: &Path, timestep: f64) -> Result<MjModel, SimError> {
    check_path(path)?;
    let mut spec = MjSpec::from_xml(path).map_err(|e| load_error(path, e.to_string()))?;
    spec.option_mut().timestep = timestep;
    let model = spec
        .compile()
        .map_err(|e| load_error(path, e.to_string()))?;
    check_timestep(&model).map_err(|m| load_error(path, m))?;
    Ok(model)
}

fn load_error(path: &Path, message: String) -> SimError {
    SimError::Load {
        path: path.to_owned(),
        message,
    }
}

/// What MuJoCo's loader would panic on or misname, refused before it is called.
fn check_path(path: &Path) -> Result<(), SimError> {
    let text = path
        .to_str()
        .ok_or_else(|| load_error(path, "the path is not valid UTF-8".into()))?;
    // mujoco-rs turns the path into a C string and panics on an interior NUL.
    if text.contains('\0') {
        return Err(load_error(path, "the path contains a NUL byte".into()));
    }
    // MuJoCo's own words for these ("file size over 2GB", "empty file") mislead.
    match std::fs::metadata(path) {
        Err(_) => Err(load_error(path, "no such file".into())),
        Ok(m) if m.is_dir() => Err(load_error(
            path,
            "this is a folder, not an MJCF file".into(),
        )),
        Ok(_) => Ok(()),
    }
}

/// Shortest and longest physics step a world may take, s: below, a control period takes
/// millions of steps (0 never ends one); above, contacts and joints go unstable.
const TIMESTEP_RANGE: (f64, f64) = (1e-5, 0.1);

fn check_timestep(model: &MjModel) -> Result<(), String> {
    let dt = model.ffi().opt.timestep;
    let (lo, hi) = TIMESTEP_RANGE;
    if dt.is_finite() && (lo..=hi).contains(&dt) {
        Ok(())
    } else {
        Err(format!(
            "<option timestep=\"{dt}\">: the physics step must be between {lo} and {hi} s"
        ))
    }
}

/// Loads MJCF held in memory (a generated world). `label` names it in errors.
pub fn load_mjcf_str(xml: &str, label: &str) -> Result<MjModel, SimError> {
    let load_error = |message: String| SimError::Load {
        path: label.into(),
        message,
    };
    if xml.contains('\0') {
        return Err(load_error("the MJCF text contains a NUL byte".into()));
    }
    let model = MjModel::from_xml_string(xml).map_err(|e| load_error(e.to_string()))?;
    check_timestep(&model).map_err(load_error)?;
    Ok(model)
}

/// For every body of `model`, whether it is `root` or one of its descendants.
pub(crate) fn subtree(model: &MjModel, root: usize) -> Vec<bool> {
    let parent = model.body_parentid();
    (0..model.ffi().nbody as usize)
        .map(|mut b| {
            // Body 0 (the world) is every tree's root and its own parent.
            while b != 0 && b != root {
                b = parent[b] as usize;
            }
            b == root
        })
        .collect()
}

/// An external force (and torque) on one body, world frame at the body's centre of mass,
/// applied until simulated time `until`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Push {
    body: usize,
    wrench: [f64; 6],
    until: f64,
}

/// The warnings after which MuJoCo's state is no longer a continuation of the trial. MuJoCo
/// handles them by resetting `mjData`, so they must be caught by counting, not by looking at
/// the state afterwards.
const DIVERGENCE_WARNINGS: [(MjtWarning, &str); 3] = [
    (
        MjtWarning::mjWARN_BADQACC,
        "bad qacc (NaN, Inf or huge acceleration)",
    ),
    (
        MjtWarning::mjWARN_BADQVEL,
        "bad qvel (NaN, Inf or huge velocity)",
    ),
    (
        MjtWarning::mjWARN_BADQPOS,
        "bad qpos (NaN, Inf or huge position)",
    ),
];

/// One trial's physics state: an `MjData` on a shared model plus pending pushes and a latch
/// that keeps a diverged trial from being stepped on as if nothing happened.
#[derive(Debug)]
pub(crate) struct Physics<'m> {
    pub data: MjData<&'m MjModel>,
    pushes: Vec<Push>,
    diverged: Option<(f64, String)>,
}

impl<'m> Physics<'m> {
    pub(crate) fn new(model: &'m MjModel) -> Self {
        Self {
            data: MjData::new(model),
            pushes: Vec::new(),
            diverged: None,
        }
    }

    pub(crate) fn time(&self) -> f64 {
        self.data.time()
    }

    fn warning_counts(&self) -> [i32; 3] {
        let w = self.data.warning();
        DIVERGENCE_WARNINGS.map(|(kind, _)| w[kind as usize].number)
    }

    /// [`World::push`](crate::World::push) for any world: checks the force and duration,
    /// finds the body by name and schedules a force (no torque) at its centre of mass.
    pub(crate) fn push_named(
        &mut self,
        names: &crate::names::Names<'_>,
        body: &str,
        force: [f64; 3],
        duration: f64,
    ) -> Result<(), SimError> {
        crate::world::check_push(force, duration)?;
        let id = names.body(body)?;
        let [fx, fy, fz] = force;
        self.push(id, [fx, fy, fz, 0.0, 0.0, 0.0], duration);
        Ok(())
    }

    /// Schedules a push that starts now and lasts `duration` seconds of simulated time.
    pub(crate) fn push(&mut self, body: usize, wrench: [f64; 6], duration: f64) {
        let until = self.time() + duration;
        self.pushes.push(Push {
            body,
            wrench,
            until,
        });
    }

    fn apply_pushes(&mut self) {
        let now = self.data.time();
        let nbody = self.data.xfrc_applied().len();
        let mut total = vec![[0.0; 6]; nbody];
        let mut any = false;
        for p in &self.pushes {
            // The half-step tolerance keeps a push of k*dt from leaking into step k+1 through
            // rounding in the accumulated time.
            if now + 0.5 * self.data.model().ffi().opt.timestep < p.until {
                for (t, w) in total[p.body].iter_mut().zip(p.wrench) {
                    *t += w;
                }
                any = true;
            }
        }
        let had = !self.pushes.is_empty();
        self.pushes
            .retain(|p| now + 0.5 * self.data.model().ffi().opt.timestep < p.until);
        if any || had {
            self.data.xfrc_applied_mut().copy_from_slice(&total);
        }
    }

    /// Advances `n` physics steps, stopping at the first sign of divergence.
    pub(crate) fn step(&mut self, n: usize) -> Result<(), SimError> {
        if let Some((time, reason)) = &self.diverged {
            return Err(SimError::Diverged {
                time: *time,
                reason: format!("{reason} (earlier; the trial cannot continue)"),
            });
        }
        for _ in 0..n {
            let before = self.warning_counts();
            let time = self.data.time();
            self.apply_pushes();
            self.data.step();
            let after = self.warning_counts();
            let reason = DIVERGENCE_WARNINGS
                .iter()
                .zip(before.iter().zip(after))
                .find(|(_, (b, a))| a > *b)
                .map(|((_, what), _)| (*what).to_owned())
                .or_else(|| {
                    let finite = self.data.qpos().iter().all(|v| v.is_finite())
                        && self.data.qvel().iter().all(|v| v.is_finite());
                    (!finite).then(|| "non-finite joint state".to_owned())
                });
            if let Some(reason) = reason {
                self.diverged = Some((time, reason.clone()));
                return Err(SimError::Diverged { time, reason });
            }
        }
        Ok(())
    }
}
