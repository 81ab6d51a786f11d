//! The tapping pair's MJCF, generated from NAO's dimensions so the taxel grid and the
//! robots' placement stay parameters. `models/tapping/tapping.xml` is this generator's
//! output for [`TappingParams::default`]; a test keeps the two identical.

use std::fmt::Write as _;

use super::poses::TappingPose;
use crate::error::SimError;
use crate::mjcf::{exact_vec, num, vec};

/// One of the producer's arm joints, with NAO H25 V5 data (`nao_arms.xacro`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmJoint {
    /// Joint and actuator name (NAOqi's).
    pub name: &'static str,
    /// Lower and upper limit, rad.
    pub range: [f64; 2],
    /// NAO's effort limit, N·m (used as the actuator's force limit).
    pub effort: f64,
    /// The hinge axis in the link's frame.
    pub axis: [f64; 3],
}

/// The producer's left arm: shoulder pitch, shoulder roll, elbow yaw, elbow roll, wrist yaw.
pub const ARM_JOINTS: [ArmJoint; 5] = [
    ArmJoint {
        name: "LShoulderPitch",
        range: [-2.08567, 2.08567],
        effort: 1.329,
        axis: [0.0, 1.0, 0.0],
    },
    ArmJoint {
        name: "LShoulderRoll",
        range: [-0.314159, 1.32645],
        effort: 1.78,
        axis: [0.0, 0.0, 1.0],
    },
    ArmJoint {
        name: "LElbowYaw",
        range: [-2.08567, 2.08567],
        effort: 1.547,
        axis: [1.0, 0.0, 0.0],
    },
    ArmJoint {
        name: "LElbowRoll",
        range: [-1.54462, -0.0349066],
        effort: 1.532,
        axis: [0.0, 0.0, 1.0],
    },
    ArmJoint {
        name: "LWristYaw",
        range: [-1.82387, 1.82387],
        effort: 0.41,
        axis: [1.0, 0.0, 0.0],
    },
];

/// Name of the fingertip touch sensor (and its site).
pub const FINGERTIP_TOUCH: &str = "fingertip_touch";
/// Name of the fingertip site, whose world position is the task-space point for plots.
pub const FINGERTIP_SITE: &str = "fingertip";
/// `framepos` sensor on the fingertip site.
pub const FINGERTIP_POS: &str = "fingertip_pos";
/// The fingertip's collision geom.
pub const FINGERTIP_GEOM: &str = "fingertip";
/// The receiver's upper-arm body, which carries the skin.
pub const SKIN_BODY: &str = "receiver_l_upper_arm";
/// The receiver's upper-arm collision geom under the skin.
pub const SKIN_GEOM: &str = "receiver_l_upper_arm";

/// Name of the taxel in ring `ring` (0 at the shoulder) and column `col` (0 facing the
/// receiver's front, counting towards the receiver's left).
pub fn taxel_name(ring: usize, col: usize) -> String {
    format!("skin_r{ring}_c{col}")
}

/// What can be varied in the generated tapping world.
#[derive(Debug, Clone, PartialEq)]
pub struct TappingParams {
    /// Taxel rings along the receiver's upper arm.
    pub taxel_rings: usize,
    /// Taxels around the arm's circumference.
    pub taxel_columns: usize,
    /// Receiver torso origin ahead of the producer's (x), m.
    pub receiver_distance: f64,
    /// Receiver torso origin to the producer's left (y), m.
    pub receiver_lateral: f64,
    /// Physics timestep, s.
    pub timestep: f64,
    /// Position gain of every arm actuator, N·m/rad.
    pub kp: f64,
    /// Velocity (damping) gain of every arm actuator, N·m·s/rad. Unlike joint damping it
    /// counts against the force limit, like a servo's derivative term.
    pub kv: f64,
    /// Arm joint damping, N·m·s/rad.
    pub damping: f64,
    /// Arm joint armature (reflected rotor inertia), kg·m².
    pub armature: f64,
}

impl Default for TappingParams {
    fn default() -> Self {
        Self {
            taxel_rings: 6,
            taxel_columns: 8,
            receiver_distance: 0.261,
            receiver_lateral: 0.196,
            timestep: 0.002,
            kp: 60.0,
            kv: 1.0,
            damping: 0.1,
            armature: 0.002,
        }
    }
}

/// NAO's torso origin above the floor when it sits with its thighs (radius 0.04) on the
/// ground: the hips are 0.085 below the torso origin.
const SEAT_HEIGHT: f64 = 0.125;
/// Upper-arm capsule radius (NAO's upper arm is about 5.6 cm thick).
const UPPER_ARM_RADIUS: f64 = 0.028;
/// NAO's upper arm, shoulder to elbow, m.
const UPPER_ARM_LENGTH: f64 = 0.105;

impl TappingParams {
    fn check(&self) -> Result<(), SimError> {
        let bad = |name: &str, reason: String| {
            Err(SimError::InvalidParameter {
                field: name.to_owned(),
                reason,
            })
        };
        if !(4..=40).contains(&self.taxel_rings) {
            return bad(
                "taxel_rings",
                format!("{} is not in 4..=40", self.taxel_rings),
            );
        }
        if !(6..=64).contains(&self.taxel_columns) {
            return bad(
                "taxel_columns",
                format!("{} is not in 6..=64", self.taxel_columns),
            );
        }
        for (name, v, lo, hi) in [
            ("receiver_distance", self.receiver_distance, 0.15, 1.0),
            ("receiver_lateral", self.receiver_lateral, -1.0, 1.0),
            ("timestep", self.timestep, 1e-5, 0.005),
            ("kp", self.kp, 0.1, 1e4),
            ("kv", self.kv, 0.0, 100.0),
            ("damping", self.damping, 0.0, 100.0),
            ("armature", self.armature, 0.0, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return bad(name, format!("{v} is not in [{lo}, {hi}]"));
            }
        }
        Ok(())
    }

    /// The MJCF text of this world.
    pub fn mjcf(&self) -> Result<String, SimError> {
        self.check()?;
        let mut x = String::new();
        // Writing to a String cannot fail; the results are ignored on purpose.
        let _ = write!(
            x,
            r#"<!-- GENERATED by crates/sim-mujoco (tapping::TappingParams::mjcf). Do not edit by hand:
     change the generator and run `SIM_MUJOCO_BLESS=1 cargo test -p sim-mujoco --test models`.

     Two NAO-like robots (H25 V5 dimensions and masses, primitive geoms, no meshes) sit face to
     face on the floor. The producer (facing +x) has NAO's 5-joint left arm with position
     actuators and a touch-sensitive fingertip. The receiver (facing -x, shifted to the
     producer's left) is rigid; a {rings} x {cols} grid of taxels (touch sites) wraps its upper left
     arm, which is in reach of the producer's left hand.

     Collision bits: the producer's arm has contype 2 and nothing else has contype; the floor
     and the receiver's torso, head and arms have conaffinity 2. So the arm hits those but not
     the producer's own body (NAO self-collision is not modelled) and not the receiver's legs,
     which reach under the producer's arm at this distance (both robots sit with their legs
     stretched out; the legs are visual only). -->
<mujoco model="tapping-pair">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{dt}" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>
  <statistic center="0.13 0.1 0.2" extent="0.6"/>
  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" rgba="0.9 0.9 0.92 1"/>
    </default>
    <default class="receiver">
      <geom contype="0" conaffinity="2" condim="3" friction="0.8 0.005 0.0001"
            solref="0.02 1" solimp="0.95 0.99 0.001" rgba="0.75 0.78 0.9 1"/>
    </default>
    <default class="arm">
      <!-- actuatorgravcomp routes gravity compensation through the actuators, so it counts
           against NAO's effort limits like the integral action of NAO's servo loop would. -->
      <joint type="hinge" damping="{damping}" armature="{armature}" frictionloss="0.03"
             actuatorgravcomp="true"/>
      <geom contype="2" conaffinity="0" condim="3" friction="0.8 0.005 0.0001"
            solref="0.02 1" solimp="0.95 0.99 0.001" rgba="0.95 0.55 0.2 1"/>
      <position kp="{kp}" kv="{kv}"/>
    </default>
    <default class="taxel">
      <site type="box" group="3" rgba="1 0.3 0.1 0.35"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.32 0.35" rgb2="0.25 0.27 0.3"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light pos="0.1 0.1 1.5" dir="0 0 -1" directional="true"/>
    <camera name="side" pos="0.13 -0.75 0.35" xyaxes="1 0 0 0 0.3 1"/>
    <camera name="top" pos="0.13 0.1 1.0" xyaxes="1 0 0 0 1 0"/>
    <geom name="floor" type="plane" size="1 1 0.05" material="grid" contype="0" conaffinity="2"/>
"#,
            rings = self.taxel_rings,
            cols = self.taxel_columns,
            dt = num(self.timestep),
            damping = num(self.damping),
            armature = num(self.armature),
            kp = num(self.kp),
            kv = num(self.kv),
        );
        self.write_producer(&mut x);
        self.write_receiver(&mut x);
        let _ = writeln!(x, "  </worldbody>\n  <actuator>");
        for j in &ARM_JOINTS {
            let _ = writeln!(
                x,
                r#"    <position name="{n}" class="arm" joint="{n}" ctrlrange="{r}" forcerange="{f}"/>"#,
                n = j.name,
                r = vec(&j.range),
                f = vec(&[-j.effort, j.effort]),
            );
        }
        let _ = writeln!(x, "  </actuator>\n  <sensor>");
        let _ = writeln!(
            x,
            r#"    <touch name="{FINGERTIP_TOUCH}" site="{FINGERTIP_TOUCH}"/>
    <framepos name="{FINGERTIP_POS}" objtype="site" objname="{FINGERTIP_SITE}"/>"#
        );
        for ring in 0..self.taxel_rings {
            for col in 0..self.taxel_columns {
                let n = taxel_name(ring, col);
                let _ = writeln!(x, r#"    <touch name="{n}" site="{n}"/>"#);
            }
        }
        // Keyframe 0 is the demonstrations' start (also qpos0), with the controls that hold
        // it; keyframe 1 the final rest.
        let _ = writeln!(x, "  </sensor>\n  <keyframe>");
        for pose in [TappingPose::Start, TappingPose::Rest] {
            let q = vec(&pose.joints());
            let _ = writeln!(
                x,
                r#"    <key name="{}" qpos="{q}" ctrl="{q}"/>"#,
                pose.name()
            );
        }
        let _ = writeln!(x, "  </keyframe>\n</mujoco>");
        Ok(x)
    }

    /// Geoms shared by both robots' rigid parts: torso, head, sitting legs, and a hanging arm
    /// with the forearm resting forward on the lap.
    fn write_trunk(x: &mut String, class: &str, indent: &str, prefix: &str) {
        let leg = "visual";
        let _ = write!(
            x,
            r#"{indent}<geom name="{prefix}torso" class="{class}" type="box" size="0.05 0.075 0.105" pos="-0.01 0 0.02" mass="1.04956"/>
{indent}<geom name="{prefix}neck" class="{class}" type="capsule" fromto="0 0 0.105 0 0 0.14" size="0.02" mass="0.07842"/>
{indent}<geom name="{prefix}head" class="{class}" type="sphere" size="0.065" pos="0 0 0.185" mass="0.60533"/>
"#
        );
        for (side, y) in [("l", 0.05), ("r", -0.05)] {
            let _ = write!(
                x,
                r#"{indent}<geom name="{prefix}{side}_thigh" class="{leg}" type="capsule" fromto="0 {y} -0.085 0.1 {y} -0.085" size="0.04" mass="0.53"/>
{indent}<geom name="{prefix}{side}_tibia" class="{leg}" type="capsule" fromto="0.1 {y} -0.085 0.2029 {y} -0.085" size="0.035" mass="0.30"/>
{indent}<geom name="{prefix}{side}_foot" class="{leg}" type="box" size="0.012 0.04 0.08" pos="0.2279 {y} -0.045" mass="0.31"/>
"#,
                y = num(y)
            );
        }
    }

    /// A rigid arm hanging at the side, forearm forward on the lap.
    fn write_rigid_arm(x: &mut String, class: &str, indent: &str, prefix: &str, y: f64) {
        let _ = write!(
            x,
            r#"{indent}<geom name="{prefix}shoulder" class="{class}" type="sphere" size="0.028" pos="0 {y} 0.1" mass="0.09304"/>
{indent}<geom name="{prefix}upper_arm" class="{class}" type="capsule" fromto="0 {y} 0.1 0 {y} -0.005" size="{r}" mass="0.15777"/>
{indent}<geom name="{prefix}forearm" class="{class}" type="capsule" fromto="0 {y} -0.005 0.1 {y} -0.005" size="0.022" mass="0.14244"/>
{indent}<geom name="{prefix}hand" class="{class}" type="capsule" fromto="0.1 {y} -0.005 0.16 {y} -0.015" size="0.02" mass="0.18533"/>
"#,
            y = num(y),
            r = num(UPPER_ARM_RADIUS),
        );
    }

    fn write_producer(&self, x: &mut String) {
        let _ = writeln!(
            x,
            r#"    <body name="producer_torso" pos="0 0 {h}">"#,
            h = num(SEAT_HEIGHT)
        );
        Self::write_trunk(x, "visual", "      ", "producer_");
        Self::write_rigid_arm(x, "visual", "      ", "producer_r_", -0.098);
        // NAO's left arm. Joint origins, axes, limits and link masses are NAO H25 V5's; the
        // geoms only approximate the shells. gravcomp on every link + actuatorgravcomp on the
        // joints makes the servos hold the arm against gravity.
        //
        // The model opens in the demonstrations' start pose: each link's frame is turned by
        // its joint's start angle about the joint's axis, and the joint's `ref` is that angle,
        // so qpos keeps meaning NAO's joint angle while qpos0 is the start pose. (With all
        // angles 0 the straight arm would reach through the receiver's torso.)
        let start = TappingPose::Start.joints();
        let frames: [[f64; 4]; 5] = std::array::from_fn(|i| {
            let (s, c) = (start[i] / 2.0).sin_cos();
            let a = ARM_JOINTS[i].axis;
            [c, s * a[0], s * a[1], s * a[2]]
        });
        let _ = write!(
            x,
            r#"      <body name="l_shoulder" childclass="arm" pos="0 0.098 0.1" quat="{b0}" gravcomp="1">
        <joint name="LShoulderPitch" ref="{s0}" axis="{a0}" range="{r0}"/>
        <geom name="l_shoulder" type="sphere" size="0.028" mass="0.09304"/>
        <body name="l_bicep" quat="{b1}" gravcomp="1">
          <joint name="LShoulderRoll" ref="{s1}" axis="{a1}" range="{r1}"/>
          <geom name="l_upper_arm" type="capsule" fromto="0.025 0.004 0 0.085 0.012 0" size="0.026" mass="0.15777"/>
          <body name="l_elbow" pos="0.105 0.015 0" quat="{b2}" gravcomp="1">
            <joint name="LElbowYaw" ref="{s2}" axis="{a2}" range="{r2}"/>
            <geom name="l_elbow" type="sphere" size="0.022" mass="0.06483"/>
            <body name="l_forearm" quat="{b3}" gravcomp="1">
              <joint name="LElbowRoll" ref="{s3}" axis="{a3}" range="{r3}"/>
              <geom name="l_forearm" type="capsule" fromto="0.012 0 0 0.045 0 0" size="0.022" mass="0.07761"/>
              <body name="l_hand" pos="0.05595 0 0" quat="{b4}" gravcomp="1">
                <joint name="LWristYaw" ref="{s4}" axis="{a4}" range="{r4}"/>
                <geom name="l_hand" type="capsule" fromto="0.012 0 -0.004 0.058 0 -0.012" size="0.02" mass="0.18033"/>
                <!-- The fingertip sticks out 2 cm past the hand so it, not the palm, makes the
                     contact. The touch site is larger than the geom so every contact point on
                     the fingertip's surface lies inside it. -->
                <geom name="{FINGERTIP_GEOM}" type="sphere" size="0.008" pos="0.085 0 -0.015" mass="0.005" rgba="0.9 0.2 0.2 1"/>
                <site name="{FINGERTIP_SITE}" pos="0.085 0 -0.015" size="0.004"/>
                <site name="{FINGERTIP_TOUCH}" type="sphere" pos="0.085 0 -0.015" size="0.0115" rgba="1 0 0 0.2"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
"#,
            a0 = vec(&ARM_JOINTS[0].axis),
            a1 = vec(&ARM_JOINTS[1].axis),
            a2 = vec(&ARM_JOINTS[2].axis),
            a3 = vec(&ARM_JOINTS[3].axis),
            a4 = vec(&ARM_JOINTS[4].axis),
            b0 = exact_vec(&frames[0]),
            b1 = exact_vec(&frames[1]),
            b2 = exact_vec(&frames[2]),
            b3 = exact_vec(&frames[3]),
            b4 = exact_vec(&frames[4]),
            s0 = exact_vec(&[start[0]]),
            s1 = exact_vec(&[start[1]]),
            s2 = exact_vec(&[start[2]]),
            s3 = exact_vec(&[start[3]]),
            s4 = exact_vec(&[start[4]]),
            r0 = vec(&ARM_JOINTS[0].range),
            r1 = vec(&ARM_JOINTS[1].range),
            r2 = vec(&ARM_JOINTS[2].range),
            r3 = vec(&ARM_JOINTS[3].range),
            r4 = vec(&ARM_JOINTS[4].range),
        );
    }

    fn write_receiver(&self, x: &mut String) {
        // Rotated half a turn so it faces the producer; its left side is the world's -y.
        let _ = writeln!(
            x,
            r#"    <body name="receiver_torso" pos="{d} {l} {h}" quat="0 0 0 1">"#,
            d = num(self.receiver_distance),
            l = num(self.receiver_lateral),
            h = num(SEAT_HEIGHT)
        );
        Self::write_trunk(x, "receiver", "      ", "receiver_");
        Self::write_rigid_arm(x, "receiver", "      ", "receiver_r_", -0.098);
        // The skin arm is its own body so the taxels' touch sensors see contacts on the upper
        // arm only. Its local x points down the arm (world -z), local z points to the
        // receiver's front (towards the producer).
        let r = UPPER_ARM_RADIUS;
        let _ = write!(
            x,
            r#"      <geom name="receiver_l_shoulder" class="receiver" type="sphere" size="0.028" pos="0 0.098 0.1" mass="0.09304"/>
      <body name="{SKIN_BODY}" pos="0 0.098 0.1" quat="0.7071068 0 0.7071068 0">
        <geom name="{SKIN_GEOM}" class="receiver" type="capsule" fromto="0 0 0 {len} 0 0" size="{r}" mass="0.15777"/>
"#,
            len = num(UPPER_ARM_LENGTH),
            r = num(r),
        );
        // Taxels tile the capsule's cylindrical part. Each is a box tangent to the surface
        // whose half-thickness straddles it, so contact points (which lie within the
        // penetration depth of the surface) fall inside exactly one taxel.
        let x0 = 0.01;
        let x1 = UPPER_ARM_LENGTH - 0.005;
        let ring_len = (x1 - x0) / self.taxel_rings as f64;
        let cols = self.taxel_columns as f64;
        let half_width = r * (std::f64::consts::PI / cols).tan();
        for ring in 0..self.taxel_rings {
            let cx = x0 + (ring as f64 + 0.5) * ring_len;
            for col in 0..self.taxel_columns {
                let theta = 2.0 * std::f64::consts::PI * col as f64 / cols;
                // Column angle theta is measured from the receiver's front (+z local) towards
                // its left (+y local); the site's z axis is the outward normal there.
                let (s, c) = theta.sin_cos();
                let (hs, hc) = (-theta / 2.0).sin_cos();
                let _ = writeln!(
                    x,
                    r#"        <site name="{n}" class="taxel" pos="{p}" quat="{q}" size="{sz}"/>"#,
                    n = taxel_name(ring, col),
                    p = vec(&[cx, r * s, r * c]),
                    q = vec(&[hc, hs, 0.0, 0.0]),
                    sz = vec(&[ring_len / 2.0, half_width, 0.004]),
                );
            }
        }
        let _ = write!(
            x,
            r#"        <body name="receiver_l_forearm" pos="{len} 0 0">
          <geom name="receiver_l_forearm" class="receiver" type="capsule" fromto="0 0 0 0 0 0.1" size="0.022" mass="0.14244"/>
          <geom name="receiver_l_hand" class="receiver" type="capsule" fromto="0 0 0.1 0.01 0 0.16" size="0.02" mass="0.18533"/>
        </body>
      </body>
    </body>
"#,
            len = num(UPPER_ARM_LENGTH),
        );
    }
}
