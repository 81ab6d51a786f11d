//! The salamander aquarium's MJCF, generated so the pool size stays a parameter.
//! `models/salamander/salamander.xml` is this generator's output for
//! [`SalamanderParams::default`]; a test keeps the two identical.

use std::fmt::Write as _;

use crate::error::SimError;
use crate::mjcf::{num, vec};

/// The 6 actuated spine hinges, head to tail (Webots's motor_1..motor_6).
pub const SPINE_JOINTS: [&str; 6] = [
    "spine_1", "spine_2", "spine_3", "spine_4", "spine_5", "spine_6",
];
/// The 4 limb hinges (Webots's motor_leg_1..4: front left, front right, hind left, hind right).
pub const LEG_JOINTS: [&str; 4] = ["leg_1", "leg_2", "leg_3", "leg_4"];
/// Spine joint limit, rad (Webots: ±1.13446 = ±65°).
pub const SPINE_LIMIT: f64 = 1.13446;
/// Left and right eye rangefinders (Webots ds_left and ds_right).
pub const EYE_LEFT: &str = "ds_left";
/// See [`EYE_LEFT`].
pub const EYE_RIGHT: &str = "ds_right";
/// The head position sensor (Webots's GPS).
pub const GPS: &str = "gps";
/// The head body, root of the kinematic tree.
pub const HEAD: &str = "head";
/// Rangefinder range: Webots's lookup table maps 0..0.7 m to 0..0.7 and reads 0.7 when clear.
pub const EYE_RANGE: f64 = 0.7;
/// Rays per eye (Salamander.proto `numberOfRays 6`): one along the eye's axis (the sensor
/// named [`EYE_LEFT`] or [`EYE_RIGHT`]) and five on a cone around it (`ds_left_1` … `_5`).
pub const EYE_RAYS: usize = 6;
/// Opening angle of an eye's cone of rays, rad (Salamander.proto `aperture 0.8`).
pub const EYE_APERTURE: f64 = 0.8;
/// Width of the Gaussian that weighs an eye's rays (Webots's default `gaussianWidth 1`).
pub const EYE_GAUSSIAN_WIDTH: f64 = 1.0;
/// Depth of the Webots aquarium's water: its floor lies this far below the robot, which
/// swims at the surface.
const WEBOTS_WATER_DEPTH: f64 = 0.25;
/// Top of the pool walls, m (salamander.wbt: 0.7 m high, centred at z = 0.1).
const WALL_TOP: f64 = 0.45;

/// The name of ray `i` of the eye whose axis sensor is `eye` (ray 0 is the axis itself).
pub fn eye_ray_name(eye: &str, i: usize) -> String {
    if i == 0 {
        eye.to_owned()
    } else {
        format!("{eye}_{i}")
    }
}

/// The directions of Webots's 6 rays in the sensor's frame (x along the axis, y left, z up):
/// the axis, then 5 rays half the aperture off it, the first pointing up and the rest 72°
/// apart, so the set is symmetric left to right (Webots's `WbDistanceSensor::setupRayDirs`).
pub fn eye_ray_directions() -> [[f64; 3]; EYE_RAYS] {
    let mut out = [[1.0, 0.0, 0.0]; EYE_RAYS];
    let theta = EYE_APERTURE / 2.0;
    for (k, d) in out.iter_mut().enumerate().skip(1) {
        let alpha = std::f64::consts::FRAC_PI_2
            + (k - 1) as f64 * 2.0 * std::f64::consts::PI / (EYE_RAYS - 1) as f64;
        *d = [
            theta.cos(),
            -theta.sin() * alpha.cos(),
            theta.sin() * alpha.sin(),
        ];
    }
    out
}

/// Webots's weight of a ray `theta` rad off the eye's axis, before normalising:
/// `exp(-(theta / (aperture * gaussianWidth))^2)`.
pub fn eye_ray_weight(theta: f64) -> f64 {
    (-(theta / (EYE_APERTURE * EYE_GAUSSIAN_WIDTH)).powi(2)).exp()
}
/// Limb angle that folds a leg back along the flank (Webots's swim target is
/// `phase - fmod(phase, 2π) - π/2`, i.e. -π/2 modulo a full turn).
pub const LEG_FOLD: f64 = -std::f64::consts::FRAC_PI_2;
/// Prefix of the pool's wall geoms.
pub const WALL_PREFIX: &str = "wall_";
/// The paper's demonstration chunk: one CPG period lasts 40 control steps (paper IV-B).
pub const STEPS_PER_PERIOD: usize = 40;
/// Webots's CPG frequency, Hz (`salamander.c` FREQUENCY).
pub const CPG_FREQUENCY: f64 = 1.4;
/// Default control period, s: 1 / (1.4 Hz * 40) = 17.86 ms, so one period of Webots's 1.4 Hz
/// CPG is exactly the paper's 40 steps and every 40-step chunk is a whole period (Webots's
/// own 32 ms gives 22.3 steps; see docs/salamander-world.md for why the step, not the
/// frequency, moved).
pub const CONTROL_PERIOD: f64 = 1.0 / (CPG_FREQUENCY * STEPS_PER_PERIOD as f64);
/// Physics steps per default control period: 8.93 ms with the RK4 integrator, which keeps
/// the converged swim (straight speed within 0.7 %, path within 0.4 % of RK4 at a quarter of
/// the step) at a third of the cost of implicitfast at 4.46 ms (`examples/physics_study.rs`,
/// docs/salamander-world.md, "Integrator and timestep").
pub const DEFAULT_SUBSTEPS: usize = 2;
/// The integrator the aquarium is simulated with (see [`DEFAULT_SUBSTEPS`]).
pub const INTEGRATOR: &str = "RK4";
/// Name of the MJCF `<numeric>` that carries the control period, so a loaded file knows it.
pub const CONTROL_PERIOD_NUMERIC: &str = "control_period";

/// What can be varied in the generated aquarium.
#[derive(Debug, Clone, PartialEq)]
pub struct SalamanderParams {
    /// Pool size along x, m (Webots: 8).
    pub pool_x: f64,
    /// Pool size along y, m (Webots: 12).
    pub pool_y: f64,
    /// Start position of the head (x, y), m.
    pub start: [f64; 2],
    /// Start heading (yaw of the head's +x axis), rad.
    pub start_yaw: f64,
    /// Depth of the body's mid-plane below the water surface (z = 0), m.
    pub depth: f64,
    /// Physics timestep, s; must divide `control_period` (default half of it, 8.93 ms; see
    /// [`DEFAULT_SUBSTEPS`]).
    pub timestep: f64,
    /// Control period, s: how long each command is held (default [`CONTROL_PERIOD`]).
    pub control_period: f64,
    /// Position gain of the spine servos, N·m/rad.
    pub spine_kp: f64,
    /// Velocity gain of the spine servos, N·m·s/rad.
    pub spine_kv: f64,
}

impl Default for SalamanderParams {
    fn default() -> Self {
        Self {
            pool_x: 8.0,
            pool_y: 12.0,
            start: [0.0, 0.0],
            start_yaw: std::f64::consts::FRAC_PI_2,
            depth: 0.1,
            timestep: CONTROL_PERIOD / DEFAULT_SUBSTEPS as f64,
            control_period: CONTROL_PERIOD,
            spine_kp: 10.0,
            spine_kv: 0.05,
        }
    }
}

/// The deepest the body may swim, m: the Webots water's depth, less half the body's height.
const MAX_DEPTH: f64 = 0.21;

/// One rigid piece of the body chain.
struct Piece {
    name: &'static str,
    /// Offset from the previous piece's origin along -x, m.
    offset: f64,
    /// Joint at this piece's origin, if actuated.
    joint: Option<&'static str>,
    girdle: bool,
    /// Length from this origin to the next one (for the box), m.
    length: f64,
}

/// Webots Salamander.proto's chain: head → 0.108 → thorax (rigid) → 0.066 → seg1 → 0.095
/// → seg2 → 0.095 → seg3 → 0.108 → pelvis (rigid) → 0.066 → seg4 → 0.095 → seg5 → 0.095
/// → seg6, which ends 0.076 behind its joint (overall 0.823 m from the snout).
const CHAIN: [Piece; 8] = [
    Piece {
        name: "thorax",
        offset: 0.108,
        joint: None,
        girdle: true,
        length: 0.066,
    },
    Piece {
        name: "seg1",
        offset: 0.066,
        joint: Some("spine_1"),
        girdle: false,
        length: 0.095,
    },
    Piece {
        name: "seg2",
        offset: 0.095,
        joint: Some("spine_2"),
        girdle: false,
        length: 0.095,
    },
    Piece {
        name: "seg3",
        offset: 0.095,
        joint: Some("spine_3"),
        girdle: false,
        length: 0.108,
    },
    Piece {
        name: "pelvis",
        offset: 0.108,
        joint: None,
        girdle: true,
        length: 0.066,
    },
    Piece {
        name: "seg4",
        offset: 0.066,
        joint: Some("spine_4"),
        girdle: false,
        length: 0.095,
    },
    Piece {
        name: "seg5",
        offset: 0.095,
        joint: Some("spine_5"),
        girdle: false,
        length: 0.095,
    },
    Piece {
        name: "seg6",
        offset: 0.095,
        joint: Some("spine_6"),
        girdle: false,
        length: 0.076,
    },
];

/// Physics steps per control period, if `period` is a whole multiple of `dt` (to 1e-6 of a
/// step, so decimal round-off in a file does not matter but 17 ms over 4 ms does).
pub(crate) fn substeps(period: f64, dt: f64) -> Option<usize> {
    let n = period / dt;
    let whole = n.round();
    (n.is_finite() && whole >= 1.0 && (n - whole).abs() < 1e-6).then_some(whole as usize)
}

impl SalamanderParams {
    fn check(&self) -> Result<(), SimError> {
        let bad = |name: &str, reason: String| {
            Err(SimError::InvalidParameter {
                field: name.to_owned(),
                reason,
            })
        };
        for (name, v, lo, hi) in [
            ("pool_x", self.pool_x, 2.0, 200.0),
            ("pool_y", self.pool_y, 2.0, 200.0),
            ("depth", self.depth, 0.04, MAX_DEPTH),
            ("timestep", self.timestep, 1e-4, 0.02),
            ("control_period", self.control_period, 1e-3, 0.2),
            ("spine_kp", self.spine_kp, 0.01, 1e4),
            ("spine_kv", self.spine_kv, 0.0, 100.0),
            ("start_yaw", self.start_yaw, -10.0, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return bad(name, format!("{v} is not in [{lo}, {hi}]"));
            }
        }
        if substeps(self.control_period, self.timestep).is_none() {
            return bad(
                "control_period",
                format!(
                    "{} s is not a whole number of {} s physics steps",
                    self.control_period, self.timestep
                ),
            );
        }
        // The whole 0.82 m body must start inside the walls.
        let margin = 0.9;
        for (name, v, size) in [
            ("start.0", self.start[0], self.pool_x),
            ("start.1", self.start[1], self.pool_y),
        ] {
            if !(v.is_finite() && v.abs() <= size / 2.0 - margin) {
                return bad(
                    name,
                    format!("{v} is not at least {margin} m inside the {size} m pool"),
                );
            }
        }
        Ok(())
    }

    /// The MJCF text of this world.
    pub fn mjcf(&self) -> Result<String, SimError> {
        self.check()?;
        let mut x = String::new();
        let (hx, hy) = (self.pool_x / 2.0, self.pool_y / 2.0);
        let floor = self.depth + WEBOTS_WATER_DEPTH;
        // Writing to a String cannot fail; results are ignored on purpose.
        let _ = write!(
            x,
            r#"<!-- GENERATED by crates/sim-mujoco (salamander::SalamanderParams::mjcf). Do not edit by hand:
     change the generator and run `SIM_MUJOCO_BLESS=1 cargo test -p sim-mujoco --test models`.

     The Webots salamander (cyberbotics/webots projects/robots/epfl/biorob) swimming in a walled
     {px} x {py} m pool of water {depth_pool} m deep. Proportions and masses follow Salamander.proto:
     head, thorax girdle, 3 segments, pelvis girdle, 3 segments; 6 actuated yaw hinges of ±65°;
     4 limbs held folded back. Water is MuJoCo's ellipsoid fluid model (density 1000 kg/m³,
     viscosity 0.0009 Pa·s). MuJoCo has no buoyancy, so gravcomp="1" on every body makes the
     robot neutrally buoyant. Two rangefinder eyes on the head look 45° to each side (Webots
     ds_left / ds_right). The body collides with the walls and the floor, never with itself. -->
<mujoco model="salamander-aquarium">
  <compiler angle="radian" autolimits="true"/>
  <custom>
    <!-- Read by SalamanderWorld: each command is held this long ({per_ms} ms). -->
    <numeric name="{CONTROL_PERIOD_NUMERIC}" data="{period}"/>
  </custom>
  <option timestep="{dt}" integrator="{INTEGRATOR}" density="1000" viscosity="0.0009"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <map zfar="100"/>
  </visual>
  <statistic center="{sx} {sy} 0" extent="2"/>
  <default>
    <default class="body">
      <geom fluidshape="ellipsoid" contype="1" conaffinity="2" condim="3" friction="0.2 0.005 0.0001"
            rgba="0.2 0.45 0.3 1"/>
      <default class="spine">
        <joint type="hinge" axis="0 0 1" range="{lim}" damping="0.01" armature="0.001"/>
        <position kp="{kp}" kv="{kv}" ctrlrange="{lim}" forcerange="-100 100"/>
      </default>
      <default class="leg">
        <joint type="hinge" axis="0 -1 0" range="-3.14159 3.14159" damping="0.01" armature="0.0001"/>
        <geom type="capsule" size="0.006" rgba="0.25 0.35 0.25 1"/>
        <position kp="0.5" kv="0.005" ctrlrange="-3.14159 3.14159" forcerange="-5 5"/>
      </default>
    </default>
    <default class="wall">
      <geom type="box" contype="2" conaffinity="1" condim="3" friction="0.2 0.005 0.0001"
            rgba="0.6 0.62 0.68 1"/>
    </default>
  </default>
  <asset>
    <texture name="tiles" type="2d" builtin="checker" rgb1="0.55 0.6 0.65" rgb2="0.45 0.5 0.55"
             width="256" height="256"/>
    <material name="tiles" texture="tiles" texrepeat="{trx} {try_}"/>
  </asset>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <camera name="overview" pos="0 0 {camz}" xyaxes="1 0 0 0 1 0"/>
    <camera name="follow" mode="trackcom" pos="0 -1.2 1.0" xyaxes="1 0 0 0 0.64 0.77"/>
    <!-- The floor lies as far below the body as the Webots aquarium's floor below its robot,
         which swims at the surface of water 0.25 m deep, so the eyes' lower rays miss it as
         they do in Webots. The Webots world's land plateau and slope are replaced by the
         permanent wall the paper added: the robot is always in water. -->
    <geom name="pool_floor" type="plane" pos="0 0 -{floor}" size="{fx} {fy} 0.05" material="tiles"
          contype="2" conaffinity="1"/>
    <!-- Walls 0.02 m thick from the floor up to z = 0.45, the top of salamander.wbt's. -->
    <geom name="{WALL_PREFIX}east" class="wall" pos="{hx_w} 0 {wall_z}" size="0.01 {hy} {wall_h}"/>
    <geom name="{WALL_PREFIX}west" class="wall" pos="-{hx_w} 0 {wall_z}" size="0.01 {hy} {wall_h}"/>
    <geom name="{WALL_PREFIX}north" class="wall" pos="0 {hy_w} {wall_z}" size="{hx} 0.01 {wall_h}"/>
    <geom name="{WALL_PREFIX}south" class="wall" pos="0 -{hy_w} {wall_z}" size="{hx} 0.01 {wall_h}"/>
    <body name="{HEAD}" pos="{sx} {sy} -{depth}" gravcomp="1" childclass="body">
      <!-- Six root joints instead of a free joint, so the hydrostatics MuJoCo lacks can be
           springs: the Webots robot floats (buoyancy acts on its immersed volume), which
           pulls it back to its waterline and levels it. These are the restoring constants of
           a 0.82 x 0.045 m waterplane: heave rho*g*L*b = 362 N/m, pitch rho*g*b*L^3/12 =
           20.3 N·m/rad, roll rho*g*L*b^3/12 = 0.061 N·m/rad. Yaw and the horizontal
           position are free. The start pose is keyframe "start". -->
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_y" type="slide" axis="0 1 0"/>
      <joint name="root_z" type="slide" axis="0 0 1" stiffness="362"/>
      <joint name="root_yaw" type="hinge" axis="0 0 1"/>
      <joint name="root_pitch" type="hinge" axis="0 1 0" stiffness="20.3"/>
      <joint name="root_roll" type="hinge" axis="1 0 0" stiffness="0.061"/>
      <geom name="head" type="ellipsoid" size="0.045 0.026 0.022" pos="-0.026 0 0" mass="0.18"/>
      <!-- Webots ds_left/ds_right at (0, ±0.02, 0.03) on the head, yawed 45° outwards, each
           with 6 rays over a 0.8 rad cone: one site per ray. A MuJoCo rangefinder casts along
           its site's +z and ignores its own body; the rays start at the snout and point
           forward-outwards, so no other part of the body is ever ahead of them (the spine
           cannot bend the body in front of the head). -->
{eye_sites}      <site name="{GPS}" pos="0 0 0" size="0.004"/>
"#,
            px = num(self.pool_x),
            py = num(self.pool_y),
            depth_pool = num(floor),
            floor = num(floor),
            wall_z = num((WALL_TOP - floor) / 2.0),
            wall_h = num((WALL_TOP + floor) / 2.0),
            eye_sites = eye_sites(),
            // Full precision, so the period is an exact multiple of the timestep once parsed.
            dt = self.timestep,
            period = self.control_period,
            per_ms = num((self.control_period * 1e5).round() / 100.0),
            sx = num(self.start[0]),
            sy = num(self.start[1]),
            lim = vec(&[-SPINE_LIMIT, SPINE_LIMIT]),
            kp = num(self.spine_kp),
            kv = num(self.spine_kv),
            trx = num((self.pool_x / 2.0).round().max(1.0)),
            try_ = num((self.pool_y / 2.0).round().max(1.0)),
            camz = num(self.pool_x.max(self.pool_y) * 0.95),
            fx = num(hx),
            fy = num(hy),
            hx = num(hx),
            hy = num(hy),
            hx_w = num(hx + 0.01),
            hy_w = num(hy + 0.01),
            depth = num(self.depth),
        );
        let mut indent = String::from("      ");
        let mut leg = 0;
        // qpos of the keyframe, in the tree order MuJoCo numbers the joints in.
        let mut key_joints = String::new();
        for p in &CHAIN {
            let _ = writeln!(
                x,
                r#"{indent}<body name="{n}" pos="-{o} 0 0" gravcomp="1">"#,
                n = p.name,
                o = num(p.offset)
            );
            indent.push_str("  ");
            if let Some(j) = p.joint {
                let _ = writeln!(x, r#"{indent}<joint name="{j}" class="spine"/>"#);
                key_joints.push_str(" 0");
            }
            // Salamander.proto's shapes: a vertical cylinder at the joint plus a box behind it.
            // Small segment: cylinder r 0.019 h 0.0561 and box 0.076 x 0.038 x 0.056 with mass
            // 0.180281 kg; girdle: cylinder r 0.032 and box 0.047 x 0.064 x 0.056 with 0.279137 kg.
            let (r, bw, mass) = if p.girdle {
                (0.032, 0.032, 0.279137)
            } else {
                (0.019, 0.019, 0.180281)
            };
            let box_len = (p.length - r).max(0.03);
            let _ = writeln!(
                x,
                r#"{indent}<geom name="{n}_joint" type="cylinder" size="{r} 0.028" mass="{m1}"/>
{indent}<geom name="{n}" type="box" size="{bx} {bw} 0.028" pos="-{bp} 0 0" mass="{m2}"/>"#,
                n = p.name,
                r = num(r),
                m1 = num(mass * 0.3),
                bx = num(box_len / 2.0),
                bw = num(bw),
                bp = num(r + box_len / 2.0 - 0.005),
                m2 = num(mass * 0.7),
            );
            if p.girdle {
                // Limbs: Webots hips at (-0.02, ±0.032, 0). Folded back they lie along the
                // flank; -π/2 is the fold (Webots's swim target phase - fmod(phase, 2π) - π/2).
                for side in [1.0, -1.0] {
                    let name = LEG_JOINTS[leg];
                    leg += 1;
                    let _ = write!(key_joints, " {}", num(LEG_FOLD));
                    let _ = writeln!(
                        x,
                        r#"{indent}<body name="{name}" pos="-0.02 {y} -0.01" gravcomp="1">
{indent}  <joint name="{name}" class="leg"/>
{indent}  <geom name="{name}_femur" class="leg" fromto="0 {yo} 0 0 {yo} -0.03" mass="0.00242"/>
{indent}  <geom name="{name}_tibia" class="leg" fromto="0 {yo} -0.03 0 {yo} -0.07" mass="0.00457"/>
{indent}</body>"#,
                        y = num(side * 0.032),
                        yo = num(side * 0.012),
                    );
                }
            }
        }
        for _ in &CHAIN {
            indent.truncate(indent.len() - 2);
            let _ = writeln!(x, "{indent}</body>");
        }
        let _ = writeln!(x, "    </body>\n  </worldbody>\n  <actuator>");
        for j in SPINE_JOINTS {
            let _ = writeln!(x, r#"    <position name="{j}" class="spine" joint="{j}"/>"#);
        }
        for j in LEG_JOINTS {
            let _ = writeln!(x, r#"    <position name="{j}" class="leg" joint="{j}"/>"#);
        }
        let _ = writeln!(
            x,
            r#"  </actuator>
  <sensor>
{eye_sensors}    <framepos name="{GPS}" objtype="site" objname="{GPS}"/>
  </sensor>
  <keyframe>
    <key name="start" qpos="0 0 0 {yaw} 0 0{joints}"
         ctrl="0 0 0 0 0 0  {fold} {fold} {fold} {fold}"/>
  </keyframe>
</mujoco>"#,
            eye_sensors = eye_sensors(),
            yaw = num(self.start_yaw),
            fold = num(LEG_FOLD),
            joints = key_joints,
        );
        Ok(x)
    }
}

/// The eyes' sites on the head: each ray of each eye, its +z along the ray (the eye's axis
/// yawed 45° outwards, Webots's `rotation 0 0 1 ±0.785`).
fn eye_sites() -> String {
    let mut x = String::new();
    for (eye, y, yaw) in [
        (EYE_LEFT, 0.02, std::f64::consts::FRAC_PI_4),
        (EYE_RIGHT, -0.02, -std::f64::consts::FRAC_PI_4),
    ] {
        let (c, s) = (yaw.cos(), yaw.sin());
        for (i, d) in eye_ray_directions().iter().enumerate() {
            let z = [c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]];
            let _ = writeln!(
                x,
                r#"      <site name="{n}" pos="0 {y} 0.03" zaxis="{z}" size="{size}" rgba="1 0 0 1"/>"#,
                n = eye_ray_name(eye, i),
                y = num(y),
                z = vec(&z.map(|v| (v * 1e6).round() / 1e6)),
                size = if i == 0 { "0.005" } else { "0.002" },
            );
        }
    }
    x
}

/// One rangefinder per ray of each eye.
fn eye_sensors() -> String {
    let mut x = String::new();
    for eye in [EYE_LEFT, EYE_RIGHT] {
        for i in 0..EYE_RAYS {
            let n = eye_ray_name(eye, i);
            let _ = writeln!(
                x,
                r#"    <rangefinder name="{n}" site="{n}" cutoff="{EYE_RANGE}"/>"#
            );
        }
    }
    x
}
