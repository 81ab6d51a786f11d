//! Offscreen frames of a world as PNG files (cargo feature `render`), for looking at what a
//! trial did. Uses mujoco-rs's EGL renderer, which works headless with Mesa's software
//! device. The renderer holds a GL context, so it is not `Send`: keep it on one thread.

use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjvCamera};
use mujoco_rs::renderer::MjRenderer;

use crate::error::SimError;

/// Writes frames of one model.
#[derive(Debug)]
pub struct FrameWriter {
    renderer: MjRenderer,
}

fn render_error(e: impl std::fmt::Display) -> SimError {
    SimError::Render {
        message: e.to_string(),
    }
}

impl FrameWriter {
    /// A renderer of `width` x `height` pixels (at most the model's `offwidth` x `offheight`,
    /// 640 x 480 unless the model says otherwise), looking at the whole model, or following
    /// body `track` from `distance` metres.
    pub fn new(
        model: &MjModel,
        width: u32,
        height: u32,
        track: Option<(usize, f64)>,
    ) -> Result<Self, SimError> {
        let mut renderer = MjRenderer::builder()
            .width(width)
            .height(height)
            .build(model)
            .map_err(render_error)?;
        if let Some((body, distance)) = track {
            let mut camera = MjvCamera::new_tracking(body);
            camera.distance = distance;
            camera.elevation = -45.0;
            renderer.set_camera(camera);
        }
        Ok(Self { renderer })
    }

    /// Renders the state in `data` (a copy of it; the trial is not touched) to `path`.
    pub fn save(&mut self, data: &MjData<&MjModel>, path: &Path) -> Result<(), SimError> {
        let mut copy = data.clone();
        self.renderer.sync_data(&mut copy).map_err(render_error)?;
        self.renderer.render().map_err(render_error)?;
        self.renderer.save_rgb(path).map_err(|e| SimError::Render {
            message: format!("{}: {e}", path.display()),
        })
    }
}
