//! Sequence-encoding layers (paper Fig. 2, lines 10-18): every window of D activations of a
//! level is stored, once, as a node one level up.

use std::collections::HashMap;

use crate::config::LayerShape;
use crate::error::HsomeError;
use crate::stm::Memory;

/// The stored windows of one sequence level: node `n` holds `len[n]` winners of the level
/// below, oldest first, at `seq[n * D..n * D + len[n]]`. Nodes are occupied in order, so the
/// occupied nodes are `0..used()`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SequenceLevel {
    pub(crate) shape: LayerShape,
    pub(crate) d: usize,
    pub(crate) len: Vec<u8>,
    pub(crate) seq: Vec<u32>,
}

impl SequenceLevel {
    pub(crate) fn used(&self) -> usize {
        self.len.len()
    }

    #[inline]
    pub(crate) fn window(&self, n: usize) -> &[u32] {
        let start = n * self.d;
        &self.seq[start..start + self.len[n] as usize]
    }

    pub(crate) fn from_windows(shape: LayerShape, d: usize, windows: &[Vec<u32>]) -> Self {
        let mut len = Vec::with_capacity(windows.len());
        let mut seq = vec![0; windows.len() * d];
        for (n, w) in windows.iter().enumerate() {
            len.push(w.len() as u8);
            seq[n * d..n * d + w.len()].copy_from_slice(w);
        }
        SequenceLevel { shape, d, len, seq }
    }
}

/// Nodes of one level while encoding: exact-match lookup, else the next unoccupied node.
#[derive(Default)]
struct LevelBuilder {
    windows: Vec<Vec<u32>>,
    index: HashMap<Vec<u32>, u32>,
}

impl LevelBuilder {
    fn find_or_occupy(&mut self, window: &[u32]) -> u32 {
        if let Some(&n) = self.index.get(window) {
            return n;
        }
        let n = self.windows.len() as u32;
        self.windows.push(window.to_vec());
        self.index.insert(window.to_vec(), n);
        n
    }
}

/// Encodes the bottom winners of every demonstration into `layers.len()` sequence levels.
///
/// The STM is reset before each demonstration; a demonstration that ends mid-window is
/// stored as its partial window (the last `p < D` winners only, in the top `p` bits of the
/// activation pattern). A level that needs more nodes than its layer has is an error naming
/// the level and the number of nodes the demonstrations need there.
pub(crate) fn encode(
    winners: &[Vec<u32>],
    d: usize,
    bottom_nodes: usize,
    layers: &[LayerShape],
) -> Result<Vec<SequenceLevel>, HsomeError> {
    // The STM of a level must have room for every node the encoding could create, so the
    // count of nodes needed can be reported even when a layer is too small.
    let mut sizes = vec![bottom_nodes];
    let mut span: usize = 1;
    for layer in layers {
        span = span.saturating_mul(d);
        let bound: usize = winners.iter().map(|w| w.len().div_ceil(span)).sum();
        sizes.push(layer.nodes().max(bound).max(1));
    }
    let mut memory = Memory::new(&sizes, d)?;
    let mut builders: Vec<LevelBuilder> = (0..=layers.len())
        .map(|_| LevelBuilder::default())
        .collect();
    let mut choose = |l: usize, window: &[u32]| -> Result<u32, HsomeError> {
        Ok(builders[l].find_or_occupy(window))
    };
    for demo in winners {
        memory.reset();
        for &w in demo {
            memory.step(w, &mut choose)?;
        }
        memory.flush(&mut choose)?;
    }
    for (i, layer) in layers.iter().enumerate() {
        let needed = builders[i + 1].windows.len();
        if needed > layer.nodes() {
            return Err(HsomeError::LayerTooSmall {
                level: i + 1,
                rows: layer.rows,
                cols: layer.cols,
                capacity: layer.nodes(),
                needed,
            });
        }
    }
    Ok(layers
        .iter()
        .zip(builders.iter().skip(1))
        .map(|(shape, b)| SequenceLevel::from_windows(*shape, d, &b.windows))
        .collect())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn shapes(n: usize) -> Vec<LayerShape> {
        vec![LayerShape { rows: 4, cols: 4 }; n]
    }

    fn windows(level: &SequenceLevel) -> Vec<Vec<u32>> {
        (0..level.used())
            .map(|n| level.window(n).to_vec())
            .collect()
    }

    #[test]
    fn windows_partial_windows_and_reuse() {
        // D = 2: 0 1 2 1 0 -> level 1 [0 1] [2 1] [0]; level 2 [n0 n1] [n2]; level 3 [m0 m1].
        let levels = encode(&[vec![0, 1, 2, 1, 0]], 2, 3, &shapes(3)).unwrap();
        assert_eq!(windows(&levels[0]), vec![vec![0, 1], vec![2, 1], vec![0]]);
        assert_eq!(windows(&levels[1]), vec![vec![0, 1], vec![2]]);
        assert_eq!(windows(&levels[2]), vec![vec![0, 1]]);
        // A second demonstration repeating the first window reuses its node.
        let levels = encode(&[vec![0, 1, 2, 1, 0], vec![0, 1, 1]], 2, 3, &shapes(3)).unwrap();
        assert_eq!(
            windows(&levels[0]),
            vec![vec![0, 1], vec![2, 1], vec![0], vec![1]]
        );
        assert_eq!(windows(&levels[1]), vec![vec![0, 1], vec![2], vec![0, 3]]);
    }

    #[test]
    fn a_partial_window_excludes_the_previous_window() {
        // D = 4, 6 steps: the partial window is [4 5], not the last four winners [2 3 4 5].
        let levels = encode(&[vec![0, 1, 2, 3, 4, 5]], 4, 6, &shapes(1)).unwrap();
        assert_eq!(windows(&levels[0]), vec![vec![0, 1, 2, 3], vec![4, 5]]);
    }

    #[test]
    fn too_small_layer_reports_the_nodes_needed() {
        let small = [
            LayerShape { rows: 1, cols: 2 },
            LayerShape { rows: 2, cols: 2 },
        ];
        let err = encode(&[vec![0, 1, 2, 3, 4, 5, 6, 7]], 2, 8, &small).unwrap_err();
        match err {
            HsomeError::LayerTooSmall {
                level,
                needed,
                capacity,
                ..
            } => {
                assert_eq!((level, needed, capacity), (1, 4, 2));
            }
            other => panic!("unexpected error {other}"),
        }
    }
}
