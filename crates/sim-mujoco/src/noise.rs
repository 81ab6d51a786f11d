//! Sensor noise on any world: the observation a controller sees, with Gaussian noise of a
//! given standard deviation per channel. The world itself stays noise-free, so what an
//! experiment measures (contacts, positions) is exact.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimError;
use crate::world::World;

/// One channel's noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelNoise {
    /// Standard deviation, in the channel's units.
    pub sd: f64,
    /// Readings that cannot be negative (a touch sensor) are clamped at 0.
    pub non_negative: bool,
}

/// `W` observed through noisy sensors.
#[derive(Debug)]
pub struct Noisy<W> {
    inner: W,
    noise: Vec<(Normal<f64>, bool)>,
    rng: std::cell::RefCell<ChaCha8Rng>,
}

impl<W: World> Noisy<W> {
    /// Wraps `inner`; `noise` has one entry per observation channel.
    pub fn new(inner: W, noise: &[ChannelNoise], seed: u64) -> Result<Self, SimError> {
        if noise.len() != inner.observation_channels().len() {
            return Err(SimError::WrongLength {
                what: "sensor noise",
                expected: inner.observation_channels().len(),
                got: noise.len(),
            });
        }
        let noise = noise
            .iter()
            .map(|c| {
                Normal::new(0.0, c.sd)
                    .map(|n| (n, c.non_negative))
                    .map_err(|e| SimError::InvalidParameter {
                        name: "sensor noise",
                        reason: e.to_string(),
                    })
            })
            .collect::<Result<_, _>>()?;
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
    fn observation_channels(&self) -> &'static [&'static str] {
        self.inner.observation_channels()
    }

    fn action_channels(&self) -> &'static [&'static str] {
        self.inner.action_channels()
    }

    fn observe(&self) -> Vec<f64> {
        let mut rng = self.rng.borrow_mut();
        let mut o = self.inner.observe();
        for (v, (normal, non_negative)) in o.iter_mut().zip(&self.noise) {
            *v += normal.sample(&mut *rng);
            if *non_negative {
                *v = v.max(0.0);
            }
        }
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
