//! The Webots salamander's swimming CPG (paper Eq. 5):
//! `theta_i = A sin(phi + i*lag) (i+5)/10 + spineOffset`, clamped to the joint limits, with
//! `phi -= control_step * f * 2π` every control step, as `salamander.c` does.
//!
//! Paper vs Webots: the paper says one period lasts 40 steps; with Webots's 32 ms step and
//! 1.4 Hz a period is 1 / (1.4 * 0.032) = 22.3 steps. The defaults keep 1.4 Hz and shorten the
//! step to 1 / (1.4 * 40) s (docs/salamander-world.md says why); every constant stays a field.

use std::f64::consts::{FRAC_PI_3, PI};

use crate::error::SimError;
use crate::salamander::{CONTROL_PERIOD, CPG_FREQUENCY, LEG_FOLD, SPINE_LIMIT};

/// The CPG's constants.
#[derive(Debug, Clone, PartialEq)]
pub struct CpgParams {
    /// Oscillation frequency, Hz (Webots FREQUENCY 1.4).
    pub frequency: f64,
    /// Amplitude A, rad (Webots SWIM_AMPL 1.0; the keyboard's `ampl` multiplier is folded in).
    pub amplitude: f64,
    /// Phase lag between consecutive joints, rad (Webots 2π/6 = π/3: one body wave).
    pub phase_lag: f64,
    /// Control step, s (default the aquarium's 17.86 ms, so a period is 40 steps; Webots
    /// CONTROL_STEP is 32 ms).
    pub control_step: f64,
    /// Targets are clamped to ±this, rad (the spine joints' ±65°).
    pub joint_limit: f64,
    /// Limb target while swimming, rad (folded back).
    pub leg_target: f64,
}

impl Default for CpgParams {
    fn default() -> Self {
        Self {
            frequency: CPG_FREQUENCY,
            amplitude: 1.0,
            phase_lag: FRAC_PI_3,
            control_step: CONTROL_PERIOD,
            joint_limit: SPINE_LIMIT,
            leg_target: LEG_FOLD,
        }
    }
}

/// The oscillator's state: one phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Cpg {
    params: CpgParams,
    phase: f64,
}

/// Webots AUTO mode's steering: `spine_offset = right - left` of the two eye readings.
pub fn spine_offset(left: f64, right: f64) -> f64 {
    right - left
}

impl Cpg {
    /// A CPG at phase 0.
    pub fn new(params: CpgParams) -> Result<Self, SimError> {
        for (name, v) in [
            ("frequency", params.frequency),
            ("amplitude", params.amplitude),
            ("phase_lag", params.phase_lag),
            ("control_step", params.control_step),
            ("joint_limit", params.joint_limit),
            ("leg_target", params.leg_target),
        ] {
            if !v.is_finite() {
                return Err(SimError::InvalidParameter {
                    field: name.to_owned(),
                    reason: format!("{v} is not finite"),
                });
            }
        }
        if params.control_step <= 0.0 || params.joint_limit <= 0.0 {
            let field = if params.control_step <= 0.0 {
                "control_step"
            } else {
                "joint_limit"
            };
            return Err(SimError::InvalidParameter {
                field: field.into(),
                reason: "must be positive".into(),
            });
        }
        Ok(Self { params, phase: 0.0 })
    }

    /// The constants.
    pub fn params(&self) -> &CpgParams {
        &self.params
    }

    /// Current phase, rad (decreasing, unwrapped).
    pub fn phase(&self) -> f64 {
        self.phase
    }

    /// Control steps per oscillation period (40 by default; 22.3 with Webots's 32 ms).
    pub fn steps_per_period(&self) -> f64 {
        1.0 / (self.params.frequency * self.params.control_step)
    }

    /// The 10 targets (6 spine joints head to tail, then 4 limbs) at the current phase.
    pub fn targets(&self, spine_offset: f64) -> [f64; 10] {
        let p = &self.params;
        let mut out = [p.leg_target; 10];
        for (i, t) in out.iter_mut().take(6).enumerate() {
            let envelope = (i as f64 + 5.0) / 10.0;
            let wave = p.amplitude * (self.phase + i as f64 * p.phase_lag).sin() * envelope;
            *t = (wave + spine_offset).clamp(-p.joint_limit, p.joint_limit);
        }
        out
    }

    /// Advances the phase by one control step (as Webots does before computing the
    /// targets) and returns the new targets.
    pub fn step(&mut self, spine_offset: f64) -> [f64; 10] {
        self.phase -= self.params.control_step * self.params.frequency * 2.0 * PI;
        self.targets(spine_offset)
    }
}
