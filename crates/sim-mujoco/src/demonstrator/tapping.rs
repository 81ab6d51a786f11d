//! A scripted teacher that guides the producer's arm through taps on the receiver's upper
//! arm (paper Fig. 4), in the style of kinesthetic teaching: smooth minimum-jerk joint-space
//! segments between via-points, with human variability (timing, via-points, press depth,
//! sensor noise) drawn from a seeded generator.
//!
//! The physics runs at the world's control rate (50 Hz); the demonstration keeps every
//! `sample_every`-th period (about 8 Hz), as the paper sub-sampled its recordings. Each sample
//! is the observation at that time, the action — the teacher's target configuration at the
//! next sample — and the reward (1.0 on the last sample, 0 elsewhere). Every demonstration is
//! checked against the touch sensors and the contacts: it must hold exactly the requested
//! number of fingertip-on-skin contact episodes, touch nothing but the skin, and end at the
//! rest pose, or it is refused.

use crate::noise::{NoiseModel, SensorNoise};
use hsome_core::{Demonstration, Sample, range};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::contact::EpisodeRule;
use crate::error::SimError;
use crate::tapping::{OBSERVATION, TappingPose, TappingTrial, TappingWorld, observation};
use crate::world::World;

/// The rewards a demonstration's samples carry. The paper's convention (III-D3) is 1.0 on
/// the last sample and 0 elsewhere; a sub-goal reward on the sample where each skin contact
/// has ended is this project's extension ("not just to reach the final state but also to
/// achieve intentional contact", IV-A2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TapRewards {
    /// On the last sample: the goal. > 0.
    pub terminal: f64,
    /// On the first sample after each contact has ended; 0 (the default) for none, below
    /// `terminal` so goal nodes stay apart.
    pub contact_end: f64,
}

impl Default for TapRewards {
    fn default() -> Self {
        TapRewards {
            terminal: 1.0,
            contact_end: 0.0,
        }
    }
}

impl TapRewards {
    /// `terminal` in (0, 1e6]; `contact_end` finite, >= 0 and below `terminal`. Errors name
    /// the field (`terminal`, `contact_end`).
    pub fn validate(&self) -> Result<(), SimError> {
        let terminal = range::positive_within("terminal", self.terminal, MAX_REWARD, "")?;
        let contact_end = range::non_negative("contact_end", self.contact_end)?;
        if contact_end >= terminal {
            return Err(SimError::InvalidParameter {
                field: "contact_end".into(),
                reason: format!(
                    "must stay below the terminal reward ({terminal}) so the goal nodes stay \
                     apart, got {contact_end}"
                ),
            });
        }
        Ok(())
    }
}

/// The largest reward a sample may carry.
pub const MAX_REWARD: f64 = 1e6;
/// The most taps a teacher demonstrates.
pub const MAX_TAPS: usize = 20;
/// The longest segment of a demonstration, s.
pub const MAX_SEGMENT_S: f64 = 60.0;
/// The largest `episodes.min_gap`, in control periods (over half an hour at 50 Hz).
pub const MAX_MIN_GAP: usize = 100_000;

/// How the teacher moves. Times are nominal seconds; each is stretched or shrunk by up to
/// `timing_jitter` (uniformly) in every demonstration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TapTeacher {
    /// Number of taps (1, 2, 3, ...).
    pub taps: usize,
    /// Keep every n-th control period (50 Hz / 6 = 8.3 Hz, the paper's ~8 Hz).
    pub sample_every: usize,
    /// Hold still at the start pose before moving.
    pub settle: f64,
    /// Move from the start (or retract) pose onto the skin.
    pub approach: f64,
    /// Keep pressing.
    pub dwell: f64,
    /// Draw the hand back between taps.
    pub retract: f64,
    /// Wait drawn back before the next tap.
    pub pause: f64,
    /// Move from the last contact to the rest pose.
    pub to_rest: f64,
    /// Hold still at rest at the end.
    pub hold_rest: f64,
    /// Relative timing variability, e.g. 0.12 for ±12 %.
    pub timing_jitter: f64,
    /// Uniform jitter of the start, retract and rest via-points, rad per joint.
    pub via_jitter: f64,
    /// Relative variability of how far past first contact the teacher presses.
    pub depth_jitter: f64,
    /// Standard deviation of the recorded joint angles' noise, rad.
    pub angle_noise: f64,
    /// Standard deviation of the recorded pressures' noise, N (readings stay >= 0).
    pub pressure_noise: f64,
    /// How contact episodes are counted when the recording is checked.
    pub episodes: EpisodeRule,
    /// How close (rad, every joint) the arm must end to the rest via-point.
    pub rest_tolerance: f64,
    /// The samples' rewards (a scenario's `[reward]`, not part of `[demonstrator]`).
    #[serde(skip)]
    pub rewards: TapRewards,
}

impl Default for TapTeacher {
    fn default() -> Self {
        Self {
            taps: 2,
            sample_every: 6,
            settle: 0.6,
            approach: 2.0,
            dwell: 0.6,
            retract: 1.5,
            pause: 0.4,
            to_rest: 2.4,
            hold_rest: 0.6,
            timing_jitter: 0.12,
            via_jitter: 0.03,
            depth_jitter: 0.3,
            angle_noise: 0.002,
            pressure_noise: 0.02,
            episodes: EpisodeRule::default(),
            rest_tolerance: 0.05,
            rewards: TapRewards::default(),
        }
    }
}

/// One control period of a recording, at the physics' control rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TapRecord {
    /// Simulated time, s.
    pub time: f64,
    /// Measured joint angles, rad (noise-free).
    pub joints: [f64; 5],
    /// The teacher's target, rad.
    pub target: [f64; 5],
    /// Fingertip touch reading, N (noise-free).
    pub fingertip: f64,
    /// Total skin reading, N (noise-free).
    pub skin: f64,
    /// Fingertip position in the world, m.
    pub fingertip_position: [f64; 3],
}

impl TapRecord {
    /// What the producer observed in this period, noise-free (the world's one observation).
    pub fn observation(&self) -> Vec<f64> {
        observation(self.joints, self.fingertip, self.skin)
    }
}

/// A verified demonstration: the ~8 Hz samples HSOME trains on and the full recording.
#[derive(Debug, Clone, PartialEq)]
pub struct TapDemonstration {
    /// The sub-sampled `<observation, action, reward>` samples.
    pub demonstration: Demonstration,
    /// Every control period.
    pub recording: Vec<TapRecord>,
    /// The contact episodes found in the skin signal, as ranges of `recording`.
    pub contacts: Vec<std::ops::Range<usize>>,
    /// Where the teacher left the arm (the rest via-point of this demonstration).
    pub rest: [f64; 5],
}

/// A demonstration whose recording did not show what the script asked for.
fn refused(what: String) -> SimError {
    SimError::InvalidParameter {
        field: "demonstration".into(),
        reason: what,
    }
}

impl TapTeacher {
    /// The nominal segment times, in the order of the script.
    fn segment_times(&self) -> [f64; 7] {
        [
            self.settle,
            self.approach,
            self.dwell,
            self.retract,
            self.pause,
            self.to_rest,
            self.hold_rest,
        ]
    }

    /// Checks every parameter; [`TapTeacher::demonstrate`] does so too. Errors name the
    /// field (`taps`, `episodes.min_gap`, `rewards.terminal`).
    pub fn validate(&self) -> Result<(), SimError> {
        range::count("taps", self.taps, 1, MAX_TAPS)?;
        range::count("sample_every", self.sample_every, 1, 1000)?;
        for (field, v) in [
            ("settle", self.settle),
            ("dwell", self.dwell),
            ("retract", self.retract),
            ("pause", self.pause),
            ("hold_rest", self.hold_rest),
        ] {
            range::within(field, v, (0.0, MAX_SEGMENT_S), " s")?;
        }
        // The arm has to get onto the skin and back to rest: these two take time.
        for (field, v) in [("approach", self.approach), ("to_rest", self.to_rest)] {
            range::positive_within(field, v, MAX_SEGMENT_S, " s")?;
        }
        // Jitters are fractions of a nominal value, which they must not cancel.
        range::within("timing_jitter", self.timing_jitter, (0.0, 0.99), "")?;
        range::within("depth_jitter", self.depth_jitter, (0.0, 0.99), "")?;
        range::within("via_jitter", self.via_jitter, (0.0, 0.5), " rad")?;
        range::within("angle_noise", self.angle_noise, (0.0, 0.5), " rad")?;
        range::within("pressure_noise", self.pressure_noise, (0.0, 100.0), " N")?;
        range::within("rest_tolerance", self.rest_tolerance, (0.0, 3.2), " rad")?;
        range::within(
            "episodes.threshold",
            self.episodes.threshold,
            (0.0, 1000.0),
            " N",
        )?;
        range::count("episodes.min_gap", self.episodes.min_gap, 0, MAX_MIN_GAP)?;
        self.rewards.validate().map_err(|e| match e {
            SimError::InvalidParameter { field, reason } => SimError::InvalidParameter {
                field: format!("rewards.{field}"),
                reason,
            },
            other => other,
        })
    }

    /// The fewest samples a demonstration can have at `control_period` seconds a control
    /// period: every segment shortened by the whole timing jitter. What a hierarchy must
    /// encode at least, known before anything is simulated.
    pub fn shortest_samples(&self, control_period: f64) -> usize {
        let [settle, approach, dwell, retract, pause, to_rest, hold_rest] = self.segment_times();
        let taps = self.taps as f64;
        let nominal = settle
            + taps * (approach + dwell + retract)
            + (taps - 1.0).max(0.0) * pause
            + to_rest
            + hold_rest;
        let duration = nominal * (1.0 - self.timing_jitter);
        // As `demonstrate` records: periods 0 to ceil(duration / dt), every
        // `sample_every`-th kept.
        let periods = (duration / control_period).ceil().max(0.0) as usize + 1;
        periods.div_ceil(self.sample_every.max(1))
    }

    /// Records and verifies one demonstration, its variability drawn from `seed`.
    pub fn demonstrate(
        &self,
        world: &TappingWorld,
        seed: u64,
    ) -> Result<TapDemonstration, SimError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let plan = self.plan(&mut rng);
        let mut trial = world.trial(TappingPose::Start);
        trial.set_joints(&plan.via[0].1)?;
        let dt = trial.control_period();
        let periods = (plan.duration() / dt).ceil() as usize;
        let mut recording = Vec::with_capacity(periods + 1);
        recording.push(record(&trial, plan.at(0.0)));
        for k in 1..=periods {
            let t = k as f64 * dt;
            let target = plan.at(t);
            trial.command(&target)?;
            trial.advance()?;
            if let Some((arm, other)) = trial.stray_contact() {
                return Err(refused(format!(
                    "seed {seed}: at {:.2} s the producer's {arm} touched {other}; a teacher \
                     guides the hand onto the skin only",
                    trial.time()
                )));
            }
            recording.push(record(&trial, target));
        }
        let skin: Vec<f64> = recording.iter().map(|r| r.skin).collect();
        let contacts = self.episodes.episodes(&skin);
        if contacts.len() != self.taps {
            return Err(refused(format!(
                "seed {seed}: the touch sensors show {} contact episodes, {} were asked for \
                 (peak skin force {:.3} N)",
                contacts.len(),
                self.taps,
                skin.iter().cloned().fold(0.0, f64::max)
            )));
        }
        let rest = plan.via[plan.via.len() - 1].1;
        let end = recording[recording.len() - 1].joints;
        let error = end
            .iter()
            .zip(&rest)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if error > self.rest_tolerance {
            return Err(refused(format!(
                "seed {seed}: the arm ended {error:.3} rad from the rest pose (tolerance {})",
                self.rest_tolerance
            )));
        }
        let demonstration = self.sample(&recording, &contacts, &mut rng)?;
        Ok(TapDemonstration {
            demonstration,
            recording,
            contacts,
            rest,
        })
    }

    /// Sub-samples the recording and adds sensor noise to what the robot observes.
    fn sample(
        &self,
        recording: &[TapRecord],
        contacts: &[std::ops::Range<usize>],
        rng: &mut ChaCha8Rng,
    ) -> Result<Demonstration, SimError> {
        let noise = NoiseModel::new(
            &OBSERVATION,
            SensorNoise {
                angle: self.angle_noise,
                pressure: self.pressure_noise,
                range: 0.0,
            },
        )?;
        let picked: Vec<&TapRecord> = recording.iter().step_by(self.sample_every).collect();
        let n = picked.len();
        // The first sample at or after the period in which each contact has ended.
        let ended: Vec<usize> = contacts
            .iter()
            .map(|c| c.end.div_ceil(self.sample_every))
            .collect();
        let samples = picked
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let mut observation = r.observation();
                noise.apply(&mut observation, rng);
                let next = picked.get(i + 1).unwrap_or(r);
                Sample {
                    observation,
                    action: next.target.to_vec(),
                    reward: if i + 1 == n {
                        self.rewards.terminal
                    } else if ended.contains(&i) {
                        self.rewards.contact_end
                    } else {
                        0.0
                    },
                }
            })
            .collect();
        Ok(Demonstration::new(samples))
    }

    /// Via-points and segment durations of one demonstration.
    fn plan(&self, rng: &mut ChaCha8Rng) -> Plan {
        let mut time =
            |nominal: f64| nominal * (1.0 + self.timing_jitter * rng.random_range(-1.0..=1.0));
        let [settle, approach, dwell, retract, pause, to_rest, hold_rest] =
            self.segment_times().map(&mut time);
        let mut jitter = |pose: TappingPose, amount: f64| {
            pose.joints()
                .map(|q| q + amount * rng.random_range(-1.0..=1.0))
        };
        let start = jitter(TappingPose::Start, self.via_jitter);
        let retract_pose = jitter(TappingPose::Retract, self.via_jitter);
        let rest = jitter(TappingPose::Rest, self.via_jitter);
        let contact = TappingPose::Contact.joints();
        let reach = TappingPose::Reach.joints();
        let mut via = vec![(0.0, start)];
        let mut t = settle;
        via.push((t, start));
        for tap in 0..self.taps {
            let depth = 1.0 + self.depth_jitter * rng.random_range(-1.0..=1.0);
            let press: [f64; 5] =
                std::array::from_fn(|j| contact[j] + depth * (reach[j] - contact[j]));
            t += approach;
            via.push((t, press));
            t += dwell;
            via.push((t, press));
            // Draw back after every tap; the last retract leads on to the rest pose
            // (straight from the skin to rest would sweep the hand through the receiver).
            t += retract;
            via.push((t, retract_pose));
            if tap + 1 < self.taps {
                t += pause;
                via.push((t, retract_pose));
            }
        }
        // Lower the arm with the elbow still bent, then open it: opening the elbow first
        // would swing the hand into the receiver's arm.
        let mut lowered = rest;
        lowered[3] = retract_pose[3];
        t += 0.5 * to_rest;
        via.push((t, lowered));
        t += 0.5 * to_rest;
        via.push((t, rest));
        t += hold_rest;
        via.push((t, rest));
        Plan { via }
    }
}

/// Minimum-jerk segments through timed via-points.
#[derive(Debug, Clone)]
struct Plan {
    via: Vec<(f64, [f64; 5])>,
}

impl Plan {
    fn duration(&self) -> f64 {
        self.via.last().map_or(0.0, |v| v.0)
    }

    fn at(&self, t: f64) -> [f64; 5] {
        for pair in self.via.windows(2) {
            let ((t0, a), (t1, b)) = (pair[0], pair[1]);
            if t <= t1 {
                let tau = if t1 > t0 {
                    ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                return std::array::from_fn(|j| a[j] + s * (b[j] - a[j]));
            }
        }
        self.via.last().map_or([0.0; 5], |v| v.1)
    }
}

fn record(trial: &TappingTrial<'_>, target: [f64; 5]) -> TapRecord {
    TapRecord {
        time: trial.time(),
        joints: trial.joint_angles(),
        target,
        fingertip: trial.fingertip_pressure(),
        skin: trial.skin_pressure(),
        fingertip_position: trial.fingertip_position(),
    }
}
