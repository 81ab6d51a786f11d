//! MuJoCo's interactive viewer (cargo feature `viewer`): a window showing a world's states,
//! with mujoco-rs's egui side panel and one panel of the caller's own (a heading, rows of
//! name and value, and playback buttons). The viewer only ever sees a copy of the state it is
//! shown, so nothing done in the window (dragging a body, resetting, editing a joint in the
//! side panel) reaches the caller's simulation.
//!
//! What mujoco-rs 7 allows and what it does not: the window, the camera's mouse controls, the
//! side panel and custom egui widgets (`MjViewer::add_ui_callback`) are there; the viewer's
//! visualisation options (`mjvOption`: contact points and forces) and its camera are private,
//! so contact forces are switched on by the user (side panel, "Rendering") and the opening
//! camera is chosen through the model's own `statistic` and `visual` values, which MuJoCo's
//! free camera starts from. Drawing extra geoms into the scene needs `unsafe`
//! (`MjvScene::create_geom`), which this workspace forbids. Rangefinder rays are drawn by
//! MuJoCo's defaults.

use std::cell::RefCell;
use std::rc::Rc;

use mujoco_rs::prelude::{MjData, MjModel};
use mujoco_rs::viewer::{MjViewer, egui};

use crate::error::SimError;

fn view_error(message: String) -> SimError {
    SimError::View { message }
}

/// Where the viewer's free camera starts: it looks at `center` from `distance` metres, from
/// `azimuth` and `elevation` degrees (elevation -90 looks straight down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    pub center: [f64; 3],
    pub distance: f64,
    pub azimuth: f64,
    pub elevation: f64,
}

/// What the caller's panel shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// The first line, in bold.
    pub heading: String,
    /// Rows of name and value.
    pub rows: Vec<(String, String)>,
    /// Lines under the rows.
    pub notes: Vec<String>,
}

/// What the user asked for since the last [`Viewer::take_input`], from the panel's buttons or
/// the keys named on them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Input {
    /// Space: pause or play.
    pub toggle_pause: bool,
    /// Right arrow (+1) and left arrow (-1): one control period, pausing.
    pub step: i32,
    /// `+` (+1) and `-` (-1): play faster or slower.
    pub speed: i32,
    /// Tab: show the other of two recordings.
    pub switch: bool,
    /// Home: back to the start.
    pub restart: bool,
}

impl Input {
    fn add(&mut self, other: Input) {
        self.toggle_pause ^= other.toggle_pause;
        self.step += other.step;
        self.speed += other.speed;
        self.switch ^= other.switch;
        self.restart |= other.restart;
    }
}

#[derive(Debug, Default)]
struct Shared {
    panel: Panel,
    input: Input,
}

/// An open viewer window. Not `Send`: keep it on the main thread, which opened it.
pub struct Viewer {
    viewer: MjViewer,
    shared: Rc<RefCell<Shared>>,
}

impl std::fmt::Debug for Viewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viewer").finish_non_exhaustive()
    }
}

/// Why no window can open here, when that can be told before trying: no display to open it on.
pub fn no_display() -> Option<String> {
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if set("DISPLAY") || set("WAYLAND_DISPLAY") {
        None
    } else {
        Some(
            "there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set); run it in a \
             desktop session, over `ssh -X`, or under a virtual X server \
             (`xvfb-run -s \"-screen 0 1280x800x24\" hsome view ...`)"
                .into(),
        )
    }
}

impl Viewer {
    /// Opens a window titled `title` showing `model`, its camera at `framing`. With
    /// `shadows` false the model is drawn without shadows (Mesa's software OpenGL draws
    /// several times faster so). Fails with the reason where there is no display or no
    /// OpenGL; never panics for that.
    pub fn open(
        model: &MjModel,
        title: &str,
        framing: Framing,
        shadows: bool,
    ) -> Result<Self, SimError> {
        if let Some(why) = no_display() {
            return Err(view_error(why));
        }
        let mut look = model.clone();
        {
            let stat = look.stat_mut();
            stat.center = framing.center;
            // MuJoCo's free camera starts 1.5 extents away (mjv_defaultFreeCamera).
            stat.extent = framing.distance / 1.5;
            let vis = look.vis_mut();
            vis.global.azimuth = framing.azimuth as f32;
            vis.global.elevation = framing.elevation as f32;
            if !shadows {
                vis.quality.shadowsize = 0;
            }
        }
        let builder = MjViewer::builder().window_name(title.to_owned());
        // winit and glutin panic rather than fail on some broken displays (a display that
        // reports no OpenGL configuration); that is an error to report, not a crash.
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let opened = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            builder.build_passive(&look)
        }));
        std::panic::set_hook(hook);
        let mut viewer = match opened {
            Ok(Ok(v)) => v,
            Ok(Err(e)) => {
                return Err(view_error(format!("the viewer window did not open: {e}")));
            }
            Err(panic) => {
                let why = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                    .unwrap_or_else(|| "no reason given".into());
                return Err(view_error(format!(
                    "the viewer window did not open (the windowing library gave up: {why})"
                )));
            }
        };
        let shared = Rc::new(RefCell::new(Shared::default()));
        let for_ui = Rc::clone(&shared);
        viewer.add_ui_callback(move |ui, _| {
            let mut shared = for_ui.borrow_mut();
            let input = panel_ui(ui, &shared.panel);
            shared.input.add(input);
        });
        Ok(Self { viewer, shared })
    }

    /// False once the user closed the window (or pressed Ctrl+Q).
    pub fn running(&self) -> bool {
        self.viewer.running()
    }

    /// Sets what the caller's panel shows from the next frame on.
    pub fn set_panel(&mut self, panel: Panel) {
        self.shared.borrow_mut().panel = panel;
    }

    /// What the user asked for since the last call.
    pub fn take_input(&mut self) -> Input {
        std::mem::take(&mut self.shared.borrow_mut().input)
    }

    /// Shows the state in `data` (a copy of it: `data` is never changed, whatever the user
    /// does in the window) and processes the window's events.
    pub fn show(&mut self, data: &MjData<&MjModel>) -> Result<(), SimError> {
        let mut copy = data.clone();
        self.viewer.sync_data(&mut copy);
        self.viewer
            .render()
            .map_err(|e| view_error(format!("the viewer failed to draw: {e}")))
    }
}

/// Draws the caller's panel; returns the buttons pressed and keys typed this frame.
fn panel_ui(ui: &mut egui::Ui, panel: &Panel) -> Input {
    let mut input = Input::default();
    ui.input(|i| {
        input.toggle_pause = i.key_pressed(egui::Key::Space);
        input.step = i32::from(i.key_pressed(egui::Key::ArrowRight))
            - i32::from(i.key_pressed(egui::Key::ArrowLeft));
        input.speed = i32::from(i.key_pressed(egui::Key::Plus) || i.key_pressed(egui::Key::Equals))
            - i32::from(i.key_pressed(egui::Key::Minus));
        input.switch = i.key_pressed(egui::Key::Tab);
        input.restart = i.key_pressed(egui::Key::Home);
    });
    egui::Window::new("HSOME")
        .default_pos([930.0, 20.0])
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label(egui::RichText::new(&panel.heading).strong());
            egui::Grid::new("hsome-rows")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    for (name, value) in &panel.rows {
                        ui.label(name);
                        ui.monospace(value);
                        ui.end_row();
                    }
                });
            for note in &panel.notes {
                ui.label(note);
            }
            ui.separator();
            ui.horizontal(|ui| {
                let press = |ui: &mut egui::Ui, text: &str, hint: &str| {
                    ui.button(text).on_hover_text(hint).clicked()
                };
                if press(ui, "|<", "back to the start (Home)") {
                    input.restart = true;
                }
                if press(ui, "<", "one control period back, paused (left arrow)") {
                    input.step -= 1;
                }
                if press(ui, "play/pause", "Space") {
                    input.toggle_pause ^= true;
                }
                if press(ui, ">", "one control period on, paused (right arrow)") {
                    input.step += 1;
                }
                if press(ui, "slower", "half the speed (-)") {
                    input.speed -= 1;
                }
                if press(ui, "faster", "twice the speed (+)") {
                    input.speed += 1;
                }
                if press(ui, "other", "show the other recording (Tab)") {
                    input.switch ^= true;
                }
            });
        });
    input
}
