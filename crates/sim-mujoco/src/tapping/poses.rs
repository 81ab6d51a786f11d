//! Named arm configurations for demonstrators and tests. Measured on the default world; see
//! `docs/worlds.md` for the fingertip positions and contact forces they give.

/// A named configuration of the producer's left arm (order: shoulder pitch, shoulder roll,
/// elbow yaw, elbow roll, wrist yaw; rad).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TappingPose {
    /// Paper Fig. 4's top-left start: the upper arm raised forward and a little out, elbow
    /// bent. It is kept clearly apart from the retract pose (0.6 rad in shoulder pitch): a
    /// start that looks like "drawn back after the last tap" lets a reward-seeking
    /// reproduction go straight to rest without touching (measured with a start 0.1 rad from
    /// retract: the single-tap runs ended mostly without contact; docs/results.md). Shoulder
    /// roll stays at 0.1: from 0.15 up, the way to the skin runs the fingertip into the
    /// receiver's torso (docs/worlds.md).
    Start,
    /// Hand drawn back from the receiver's arm, between taps. Not lower: from shoulder
    /// pitch 1.05 up, drawing back sweeps the producer's forearm over the receiver's hand.
    Retract,
    /// Fingertip just touching the receiver's upper arm.
    Contact,
    /// A target 1 % further along the retract-to-contact line than contact: holding it
    /// presses the fingertip into the skin with about 5 N. The tap pushes nearly along the
    /// line from the shoulder to the fingertip, so a few milliradians make newtons.
    Reach,
    /// The final rest: arm down next to the producer's left side, abducted enough (shoulder
    /// roll 0.5) that neither the hand nor the way there touches the receiver's hand.
    Rest,
}

impl TappingPose {
    /// All poses, for iteration.
    pub const ALL: [TappingPose; 5] = [
        TappingPose::Start,
        TappingPose::Retract,
        TappingPose::Contact,
        TappingPose::Reach,
        TappingPose::Rest,
    ];

    /// The joint angles of this pose.
    pub fn joints(self) -> [f64; 5] {
        const YAW: f64 = -std::f64::consts::FRAC_PI_2;
        match self {
            TappingPose::Start => [0.35, 0.1, YAW, -1.3, 0.0],
            TappingPose::Retract => [0.95, 0.0, YAW, -1.5, 0.0],
            TappingPose::Contact => [0.634, 0.0, YAW, -0.721, 0.0],
            TappingPose::Reach => [0.6293, 0.0, YAW, -0.7132, 0.0],
            TappingPose::Rest => [1.3, 0.5, YAW, -0.5, 0.0],
        }
    }

    /// The pose's name as used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            TappingPose::Start => "start",
            TappingPose::Retract => "retract",
            TappingPose::Contact => "contact",
            TappingPose::Reach => "reach",
            TappingPose::Rest => "rest",
        }
    }
}
