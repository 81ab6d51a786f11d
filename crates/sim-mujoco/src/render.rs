//! Offscreen frames of a world (cargo feature `render`), for looking at what a trial did:
//! RGB frames for videos and PNG files. Uses mujoco-rs's EGL renderer, which works headless
//! with Mesa's software device. The renderer holds a GL context, so it is not `Send`: keep
//! it on one thread.
//!
//! Software rendering is slow with MuJoCo's defaults (a 4096-pixel shadow map and 4x
//! multisampling cost about 0.3 s a frame on two cores); a [`Renderer`] draws from a copy of
//! the model without shadows and multisampling, about ten times faster.

use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjvCamera};
use mujoco_rs::renderer::MjRenderer;

use crate::error::SimError;

fn render_error(e: impl std::fmt::Display) -> SimError {
    SimError::Render {
        message: e.to_string(),
    }
}

/// Largest frame side, pixels.
pub const MAX_SIDE: u32 = 4096;

/// Where a camera looks from: a body it follows, or a fixed point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aim {
    /// Follows body `id` (its centre of mass).
    Body(usize),
    /// Looks at a point of the world, m.
    Point([f64; 3]),
}

/// A camera: what it looks at, from how far, and from which direction (degrees; elevation
/// -90 looks straight down, azimuth 90 puts the world's +y up in the picture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub aim: Aim,
    pub distance: f64,
    pub azimuth: f64,
    pub elevation: f64,
}

impl Camera {
    /// Where a camera aimed at a point puts `point` in a frame of `width` x `height` pixels
    /// with vertical field of view `fovy` degrees: (column, row) from the top left, or `None`
    /// behind the camera (or for a camera that follows a body).
    pub fn project(
        &self,
        fovy: f64,
        (width, height): (u32, u32),
        point: [f64; 3],
    ) -> Option<(f64, f64)> {
        let Aim::Point(lookat) = self.aim else {
            return None;
        };
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        let forward = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
        let up = [-el.sin() * az.cos(), -el.sin() * az.sin(), el.cos()];
        let right = [
            forward[1] * up[2] - forward[2] * up[1],
            forward[2] * up[0] - forward[0] * up[2],
            forward[0] * up[1] - forward[1] * up[0],
        ];
        let eye: [f64; 3] = std::array::from_fn(|i| lookat[i] - self.distance * forward[i]);
        let d: [f64; 3] = std::array::from_fn(|i| point[i] - eye[i]);
        let dot = |a: [f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
        let z = dot(forward);
        if z <= 1e-9 {
            return None;
        }
        let f = 0.5 * f64::from(height) / (0.5 * fovy.to_radians()).tan();
        Some((
            0.5 * f64::from(width) + f * dot(right) / z,
            0.5 * f64::from(height) - f * dot(up) / z,
        ))
    }
}

/// What is drawn besides the bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Decorations {
    /// Contact points and contact-force arrows.
    pub contacts: bool,
}

/// Renders a model's states to RGB frames of a fixed size.
#[derive(Debug)]
pub struct Renderer {
    renderer: MjRenderer,
    width: u32,
    height: u32,
    fovy: f64,
}

impl Renderer {
    /// A renderer of `width` x `height` pixels (each 16..=[`MAX_SIDE`]) for `model`. Fails,
    /// with the reason, where no EGL device can make a context.
    pub fn new(
        model: &MjModel,
        width: u32,
        height: u32,
        decorations: Decorations,
    ) -> Result<Self, SimError> {
        for (name, v) in [("width", width), ("height", height)] {
            if !(16..=MAX_SIDE).contains(&v) {
                return Err(SimError::InvalidParameter {
                    field: "frame size".into(),
                    reason: format!("{name} {v}: expected 16 to {MAX_SIDE} pixels"),
                });
            }
        }
        let mut look = model.clone();
        {
            let vis = look.vis_mut();
            vis.global.offwidth = vis.global.offwidth.max(width as i32);
            vis.global.offheight = vis.global.offheight.max(height as i32);
            vis.quality.shadowsize = 0;
            vis.quality.offsamples = 0;
        }
        let mut renderer = MjRenderer::builder()
            .width(width)
            .height(height)
            .build(&look)
            .map_err(|e| SimError::NoRenderer {
                message: format!("{e}; {e:?}"),
            })?;
        if decorations.contacts {
            let flags = &mut renderer.opts_mut().flags;
            flags[mujoco_rs::prelude::MjtVisFlag::mjVIS_CONTACTPOINT as usize] = 1;
            flags[mujoco_rs::prelude::MjtVisFlag::mjVIS_CONTACTFORCE as usize] = 1;
        }
        Ok(Self {
            renderer,
            width,
            height,
            fovy: f64::from(model.vis().global.fovy),
        })
    }

    /// The frame size, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The vertical field of view, degrees.
    pub fn fovy(&self) -> f64 {
        self.fovy
    }

    /// Points the camera.
    pub fn set_camera(&mut self, camera: Camera) {
        let mut c = match camera.aim {
            Aim::Body(id) => MjvCamera::new_tracking(id),
            Aim::Point(p) => {
                let mut c = MjvCamera::new_user();
                c.type_ = mujoco_rs::prelude::MjtCamera::mjCAMERA_FREE as i32;
                c.lookat = p;
                c
            }
        };
        c.distance = camera.distance;
        c.azimuth = camera.azimuth;
        c.elevation = camera.elevation;
        self.renderer.set_camera(c);
    }

    /// Renders the state in `data` (a copy of it; the trial is not touched): RGB, row by row
    /// from the top, `width * height * 3` bytes.
    pub fn render(&mut self, data: &MjData<&MjModel>) -> Result<&[u8], SimError> {
        let mut copy = data.clone();
        self.renderer.sync_data(&mut copy).map_err(render_error)?;
        self.renderer.render().map_err(render_error)?;
        self.renderer.rgb_flat().ok_or_else(|| SimError::Render {
            message: "the renderer kept no RGB image".into(),
        })
    }
}

/// What a frame needs of a simulation state: enough to pose the model again.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub time: f64,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
    pub ctrl: Vec<f64>,
}

impl State {
    /// The state of `data`.
    pub fn of(data: &MjData<&MjModel>) -> Self {
        Self {
            time: data.time(),
            qpos: data.qpos().to_vec(),
            qvel: data.qvel().to_vec(),
            ctrl: data.ctrl().to_vec(),
        }
    }
}

/// Poses a model in recorded states, for rendering them (positions, velocities and controls
/// set, then MuJoCo's forward pass: sensors and contacts as they were).
#[derive(Debug)]
pub struct Replay<'m> {
    data: MjData<&'m MjModel>,
}

impl<'m> Replay<'m> {
    pub fn new(model: &'m MjModel) -> Self {
        Self {
            data: MjData::new(model),
        }
    }

    /// Poses the model in `state` (a state of this model) and returns it.
    pub fn show(&mut self, state: &State) -> Result<&MjData<&'m MjModel>, SimError> {
        let fits = state.qpos.len() == self.data.qpos().len()
            && state.qvel.len() == self.data.qvel().len()
            && state.ctrl.len() == self.data.ctrl().len();
        if !fits {
            return Err(SimError::Render {
                message: "a recorded state does not fit the model".into(),
            });
        }
        self.data.qpos_mut().copy_from_slice(&state.qpos);
        self.data.qvel_mut().copy_from_slice(&state.qvel);
        self.data.ctrl_mut().copy_from_slice(&state.ctrl);
        self.data.set_time(state.time);
        self.data.forward();
        Ok(&self.data)
    }
}

/// Writes frames of one model as PNG files.
#[derive(Debug)]
pub struct FrameWriter {
    renderer: Renderer,
}

impl FrameWriter {
    /// A renderer of `width` x `height` pixels looking at the whole model, or following body
    /// `track` from `distance` metres.
    pub fn new(
        model: &MjModel,
        width: u32,
        height: u32,
        track: Option<(usize, f64)>,
    ) -> Result<Self, SimError> {
        let mut renderer = Renderer::new(model, width, height, Decorations::default())?;
        if let Some((body, distance)) = track {
            renderer.set_camera(Camera {
                aim: Aim::Body(body),
                distance,
                azimuth: 90.0,
                elevation: -45.0,
            });
        }
        Ok(Self { renderer })
    }

    /// Renders the state in `data` (a copy of it; the trial is not touched) to `path`.
    pub fn save(&mut self, data: &MjData<&MjModel>, path: &Path) -> Result<(), SimError> {
        let (w, h) = self.renderer.size();
        let rgb = self.renderer.render(data)?.to_vec();
        write_png(path, &rgb, w, h)
    }
}

/// Writes an RGB image as PNG, whole or not at all: encoded under a temporary name beside
/// `path`, synced, then renamed over it (which replaces a symbolic link there instead of
/// writing through it).
pub fn write_png(path: &Path, rgb: &[u8], width: u32, height: u32) -> Result<(), SimError> {
    let fail = |e: &dyn std::fmt::Display| SimError::Render {
        message: format!("{}: {e}", path.display()),
    };
    let name = path
        .file_name()
        .ok_or_else(|| fail(&"not a file name"))?
        .to_string_lossy();
    let temporary = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let mut encoded = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut encoded, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| fail(&e))?;
        writer.write_image_data(rgb).map_err(|e| fail(&e))?;
        writer.finish().map_err(|e| fail(&e))?;
    }
    let written = (|| -> Result<(), SimError> {
        use std::io::Write as _;
        let mut file = std::fs::File::create(&temporary).map_err(|e| fail(&e))?;
        file.write_all(&encoded).map_err(|e| fail(&e))?;
        file.sync_all().map_err(|e| fail(&e))?;
        std::fs::rename(&temporary, path).map_err(|e| fail(&e))
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_png_replaces_a_link_at_its_name_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("sim-mujoco-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let outside = dir.join("outside.png");
        std::fs::write(&outside, b"precious").unwrap();
        let link = dir.join("frame.png");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        write_png(&link, &[255u8; 2 * 2 * 3], 2, 2).unwrap();
        assert_eq!(std::fs::read(&outside).unwrap(), b"precious");
        assert!(!std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert!(std::fs::read(&link).unwrap().starts_with(b"\x89PNG"));
        // Too few pixels for the size: an error, and nothing left behind.
        let bad = dir.join("bad.png");
        assert!(write_png(&bad, &[0u8; 3], 2, 2).is_err());
        assert!(!bad.exists());
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
