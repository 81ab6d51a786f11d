//! Independent, reproducible seeds for every random thing a run does, derived from the
//! scenario's one seed. Each trial's seeds depend only on (seed, stream, index), never on
//! which thread runs it or in which order, so results are the same for any thread count.

/// What a derived seed is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    Demonstration = 1,
    Som = 2,
    Start = 3,
    SensorNoise = 4,
    /// The order in which a blind swim replays its chunks.
    BlindOrder = 5,
    /// A swim's random start placement.
    SwimStart = 6,
    /// The direction a LASA fold's start is moved in.
    LasaStart = 7,
}

/// SplitMix64 of the seed, stream and index: well-mixed, so neighbouring indices give
/// unrelated generators.
pub fn derive(seed: u64, stream: Stream, index: usize) -> u64 {
    let mut z = seed
        ^ (stream as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93)
        ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_by_stream_and_index_and_repeat() {
        let a = derive(7, Stream::Demonstration, 0);
        assert_eq!(a, derive(7, Stream::Demonstration, 0));
        assert_ne!(a, derive(7, Stream::Demonstration, 1));
        assert_ne!(a, derive(7, Stream::Som, 0));
        assert_ne!(a, derive(8, Stream::Demonstration, 0));
    }
}
