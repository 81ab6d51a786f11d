//! Sensor noise on any world: the observation a controller sees, with Gaussian noise whose
//! standard deviation depends on each channel's kind. The world itself stays noise-free, so
//! what an experiment measures (contacts, positions) is exact. The demonstrators add their
//! recordings' noise through the same [`NoiseModel`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimError;
use crate::world::{Channel, ChannelKind, World};

/// Standard deviations of the sensor noise, by channel kind (0 leaves a kind exact).
/// Pressures stay >= 0; flags are never noisy.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// Joint angles, rad.
    pub angle: f64,
    /// Touch readings, N.
    pub pressure: f64,
    /// Rangefinder readings.
    pub range: f64,
}

/// The noise of one observation, channel by channel.
#[derive(Debug, Clone)]
pub struct NoiseModel {
    /// Per channel: the noise and whether readings are clamped at 0; `None` for exact ones.
    channels: Vec<Option<(Normal<f64>, bool)>>,
}

impl NoiseModel {
    /// The noise `noise` gives the observation `channels`.
    pub fn new(channels: &[Channel], noise: SensorNoise) -> Result<NoiseModel, SimError> {
        let channels = channels
            .iter()
            .map(|c| {
                let sd = match c.kind {
                    ChannelKind::Angle => noise.angle,
                    ChannelKind::Pressure => noise.pressure,
                    ChannelKind::Range => noise.range,
                    // The planar point's state is exact: the LASA data carry their own noise.
                    ChannelKind::Flag | ChannelKind::Position | ChannelKind::Velocity => {
                        return Ok(None);
                    }
                };
                let bad = |why: String| SimError::InvalidParameter {
                    field: "sensor noise".into(),
                    reason: format!("channel {}: standard deviation {sd}: {why}", c.name),
                };
                if !(sd.is_finite() && sd >= 0.0) {
                    return Err(bad("must be finite and >= 0".into()));
                }
                Normal::new(0.0, sd)
                    .map(|n| Some((n, c.kind == ChannelKind::Pressure)))
                    .map_err(|e| bad(e.to_string()))
            })
            .collect::<Result<_, _>>()?;
        Ok(NoiseModel { channels })
    }

    /// Adds one draw of the noise to `observation`, channel by channel in order.
    pub fn apply(&self, observation: &mut [f64], rng: &mut impl Rng) {
        for (v, noise) in observation.iter_mut().zip(&self.channels) {
            if let Some((normal, non_negative)) = noise {
                *v += normal.sample(rng);
                if *non_negative {
                    *v = v.max(0.0);
                }
            }
        }
    }
}

/// `W` observed through noisy sensors.
#[derive(Debug)]
pub struct Noisy<W> {
    inner: W,
    noise: NoiseModel,
    rng: std::cell::RefCell<ChaCha8Rng>,
}

impl<W: World> Noisy<W> {
    /// Wraps `inner` with the noise `noise` on its observation, drawn from `seed`.
    pub fn new(inner: W, noise: SensorNoise, seed: u64) -> Result<Self, SimError> {
        let noise = NoiseModel::new(inner.observation_channels(), noise)?;
        Ok(Self {
            inner,
            noise,
            rng: std::cell::RefCell::new(ChaCha8Rng::seed_from_u64(seed)),
        })
    }

    /// The noise-free world.
    pub fn inner(&self) -> &W {
        &self.inner
    }

    /// The noise-free world, mutably.
    pub fn inner_mut(&mut self) -> &mut W {
        &mut self.inner
    }
}

impl<W: World> World for Noisy<W> {
    fn observation_channels(&self) -> &'static [Channel] {
        self.inner.observation_channels()
    }

    fn action_channels(&self) -> &'static [&'static str] {
        self.inner.action_channels()
    }

    fn observe(&self) -> Vec<f64> {
        let mut o = self.inner.observe();
        self.noise.apply(&mut o, &mut *self.rng.borrow_mut());
        o
    }

    fn command(&mut self, target: &[f64]) -> Result<(), SimError> {
        self.inner.command(target)
    }

    fn advance(&mut self) -> Result<(), SimError> {
        self.inner.advance()
    }

    fn push(&mut self, body: &str, force: [f64; 3], duration: f64) -> Result<(), SimError> {
        self.inner.push(body, force, duration)
    }

    fn time(&self) -> f64 {
        self.inner.time()
    }

    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const CHANNELS: [Channel; 3] = [
        Channel {
            name: "q",
            kind: ChannelKind::Angle,
        },
        Channel {
            name: "touch",
            kind: ChannelKind::Pressure,
        },
        Channel {
            name: "mode",
            kind: ChannelKind::Flag,
        },
    ];

    #[test]
    fn noise_acts_by_kind() {
        let noise = SensorNoise {
            angle: 0.1,
            pressure: 1.0,
            range: 0.0,
        };
        let model = NoiseModel::new(&CHANNELS, noise).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut angles_moved = 0;
        for _ in 0..200 {
            let mut o = [0.5, 0.0, 1.0];
            model.apply(&mut o, &mut rng);
            angles_moved += usize::from(o[0] != 0.5);
            assert!(o[1] >= 0.0, "a pressure reading went negative: {}", o[1]);
            assert_eq!(o[2], 1.0, "a flag is never noisy");
        }
        assert_eq!(angles_moved, 200);
    }

    #[test]
    fn a_negative_deviation_names_the_channel() {
        let noise = SensorNoise {
            angle: 0.0,
            pressure: -1.0,
            range: 0.0,
        };
        let err = NoiseModel::new(&CHANNELS, noise).unwrap_err().to_string();
        assert!(err.contains("touch"), "{err}");
    }
}
