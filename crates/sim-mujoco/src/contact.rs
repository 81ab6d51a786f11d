//! Contact episodes in a sampled touch signal: how taps are counted, by demonstrators (to
//! verify a recording) and by experiments (to score a reproduction) alike.

use std::ops::Range;

/// How a touch signal is cut into episodes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeRule {
    /// A sample is "in contact" when its force exceeds this, N.
    pub threshold: f64,
    /// Runs separated by fewer than this many samples out of contact are one episode (a
    /// finger that chatters on the skin during one tap is still one tap).
    pub min_gap: usize,
}

impl Default for EpisodeRule {
    /// 0.05 N, and 12 samples: at the tapping world's 50 Hz, contacts less than 0.24 s apart
    /// are one tap. A reproduced approach whose quantised commands make the finger stutter
    /// on the skin (lifting off for a tenth of a second) is one tap to an observer; the
    /// demonstrated taps are seconds apart.
    fn default() -> Self {
        Self {
            threshold: 0.05,
            min_gap: 12,
        }
    }
}

impl EpisodeRule {
    /// The episodes of `force`, as sample ranges.
    pub fn episodes(&self, force: &[f64]) -> Vec<Range<usize>> {
        let mut episodes: Vec<Range<usize>> = Vec::new();
        let mut start = None;
        for (i, &f) in force.iter().enumerate() {
            match (f > self.threshold, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    self.push(&mut episodes, s..i);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            self.push(&mut episodes, s..force.len());
        }
        episodes
    }

    fn push(&self, episodes: &mut Vec<Range<usize>>, episode: Range<usize>) {
        match episodes.last_mut() {
            Some(last) if episode.start - last.end < self.min_gap => last.end = episode.end,
            _ => episodes.push(episode),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(min_gap: usize) -> EpisodeRule {
        EpisodeRule {
            threshold: 0.1,
            min_gap,
        }
    }

    #[test]
    fn two_separate_presses_are_two_taps() {
        let p = [0.0, 0.5, 0.9, 0.0, 0.0, 0.0, 0.0, 0.7, 0.6, 0.0];
        assert_eq!(rule(2).episodes(&p), vec![1..3, 7..9]);
    }

    #[test]
    fn chatter_within_one_press_is_one_tap() {
        let p = [0.0, 0.5, 0.0, 0.6, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(rule(3).episodes(&p), vec![1..4]);
        assert_eq!(rule(1).episodes(&p).len(), 2);
    }

    #[test]
    fn a_press_still_held_at_the_end_counts() {
        assert_eq!(rule(2).episodes(&[0.0, 0.0, 1.0, 1.0]), vec![2..4]);
        assert!(rule(2).episodes(&[0.05; 10]).is_empty());
    }
}
