//! The interface a closed loop drives, shared by every world.

use crate::error::SimError;

/// What an observation channel measures; decides how sensor noise acts on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// A joint angle, rad.
    Angle,
    /// A touch reading, N; never negative.
    Pressure,
    /// A rangefinder reading, or a difference of two (the salamander's eyes).
    Range,
    /// An exact on/off state, 0 or 1 (the salamander's swimming mode); never noisy.
    Flag,
    /// A coordinate in the plane, in the model's length unit (the LASA point's position).
    Position,
    /// A velocity in the plane, length units per second (the LASA point's).
    Velocity,
}

/// One channel of a world's observation: the name a hierarchy knows it by, and its kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    pub name: &'static str,
    pub kind: ChannelKind,
}

/// The names of `channels`, in order (a training set's channel names).
pub fn channel_names(channels: &[Channel]) -> Vec<String> {
    channels.iter().map(|c| c.name.to_owned()).collect()
}

/// One running trial of a world: what a controller (a CPG, a demonstrator, an HSOME recall)
/// sees and drives, one control period at a time.
pub trait World {
    /// The entries of [`World::observe`], in order: the world's one declared observation.
    fn observation_channels(&self) -> &'static [Channel];
    /// Names of the entries [`World::command`] takes, in order.
    fn action_channels(&self) -> &'static [&'static str];
    /// The observation the experiments record (see each world for its channels).
    fn observe(&self) -> Vec<f64>;
    /// Sets the target joint configuration held during the following control periods.
    fn command(&mut self, target: &[f64]) -> Result<(), SimError>;
    /// Steps the physics through one control period.
    fn advance(&mut self) -> Result<(), SimError>;
    /// Pushes body `body` with a world-frame force (N) at its centre of mass for `duration`
    /// seconds of simulated time, starting now.
    fn push(&mut self, body: &str, force: [f64; 3], duration: f64) -> Result<(), SimError>;
    /// Simulated time in seconds.
    fn time(&self) -> f64;
    /// Length of one [`World::advance`] in seconds.
    fn control_period(&self) -> f64;
}

/// Checks a command vector's length and finiteness against the channel names.
pub(crate) fn check_command(
    target: &[f64],
    channels: &[&str],
    what: &'static str,
) -> Result<(), SimError> {
    if target.len() != channels.len() {
        return Err(SimError::WrongLength {
            what,
            expected: channels.len(),
            got: target.len(),
        });
    }
    if let Some((value, channel)) = target.iter().zip(channels).find(|(v, _)| !v.is_finite()) {
        return Err(SimError::NotFinite {
            what,
            channel: (*channel).to_owned(),
            value: *value,
        });
    }
    Ok(())
}

/// Checks a push's parameters.
pub(crate) fn check_push(force: [f64; 3], duration: f64) -> Result<(), SimError> {
    if !force.iter().all(|f| f.is_finite()) {
        return Err(SimError::InvalidParameter {
            field: "force".into(),
            reason: format!("{force:?} is not finite"),
        });
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(SimError::InvalidParameter {
            field: "duration".into(),
            reason: format!("{duration} s must be finite and >= 0"),
        });
    }
    Ok(())
}
