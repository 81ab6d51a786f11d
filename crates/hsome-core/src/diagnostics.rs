//! How well a trained bottom map fits its data, in the measures MiniSom users know:
//! quantisation error, topographic error, the U-matrix and the hit map.
//!
//! Every distance is the bottom SOM's own training distance: the weighted Euclidean distance
//! between scaled samples and node weights (`bottom.channel_weights`, `bottom.weighting`), so
//! a quantisation error of 0.05 means 5 % of a channel's range. Neighbours on the
//! rectangular lattice are the up to eight nodes around a node (diagonals included), as in
//! MiniSom's rectangular topology.

use serde::Serialize;

use crate::{Demonstration, Hierarchy, HsomeError};

/// The diagnostics of one map against a set of samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapDiagnostics {
    pub rows: usize,
    pub cols: usize,
    /// Samples the measures are taken over.
    pub samples: usize,
    /// Mean distance from each sample to its best-matching node.
    pub quantisation_error: f64,
    /// Share of the samples whose best and second-best matching nodes are not lattice
    /// neighbours: 0 for a map whose order follows the data's.
    pub topographic_error: f64,
    /// Per node, row-major: the mean distance of its weights to its lattice neighbours'.
    /// High values are borders between clusters.
    pub u_matrix: Vec<f64>,
    /// Per node, row-major: how many samples it is the best match of.
    pub hits: Vec<usize>,
}

impl MapDiagnostics {
    /// Nodes that are the best match of at least one sample.
    pub fn nodes_hit(&self) -> usize {
        self.hits.iter().filter(|&&h| h > 0).count()
    }
}

/// Diagnoses a `rows` × `cols` map whose node `j` has the weights
/// `weights[j * dim..(j + 1) * dim]` (`dim = dimension_weights.len()`), against `samples`
/// (each `dim` values, in the map's space).
///
/// # Errors
/// If the map is empty, `weights` does not hold `rows * cols` nodes of `dim` values, or a
/// sample has another length.
pub fn diagnose(
    rows: usize,
    cols: usize,
    weights: &[f64],
    dimension_weights: &[f64],
    samples: &[Vec<f64>],
) -> Result<MapDiagnostics, HsomeError> {
    let dim = dimension_weights.len();
    let nodes = rows * cols;
    if nodes == 0 || dim == 0 || weights.len() != nodes * dim {
        return Err(HsomeError::TrainingSet(format!(
            "a {rows}x{cols} map of {dim}-dimensional nodes needs {} weights, it has {}",
            nodes * dim,
            weights.len()
        )));
    }
    let distance = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .zip(dimension_weights)
            .map(|((x, y), w)| w * (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    let node = |j: usize| &weights[j * dim..(j + 1) * dim];
    let neighbours = |j: usize| {
        let (r, c) = ((j / cols) as isize, (j % cols) as isize);
        (-1..=1)
            .flat_map(move |dr| (-1..=1).map(move |dc| (r + dr, c + dc)))
            .filter(move |&(rr, cc)| {
                (rr, cc) != (r, c)
                    && (0..rows as isize).contains(&rr)
                    && (0..cols as isize).contains(&cc)
            })
            .map(move |(rr, cc)| rr as usize * cols + cc as usize)
    };
    let u_matrix = (0..nodes)
        .map(|j| {
            let (sum, n) = neighbours(j).fold((0.0, 0usize), |(s, n), k| {
                (s + distance(node(j), node(k)), n + 1)
            });
            if n == 0 { 0.0 } else { sum / n as f64 }
        })
        .collect();
    let mut hits = vec![0; nodes];
    let mut quantisation = 0.0;
    let mut topographic = 0usize;
    for (i, x) in samples.iter().enumerate() {
        if x.len() != dim {
            return Err(HsomeError::TrainingSet(format!(
                "sample {i} has {} values, the map's nodes {dim}",
                x.len()
            )));
        }
        // The best node is the first of the smallest distances, as in training.
        let (mut best, mut second) = ((f64::INFINITY, 0), (f64::INFINITY, usize::MAX));
        for j in 0..nodes {
            let d = distance(x, node(j));
            if d < best.0 {
                second = best;
                best = (d, j);
            } else if d < second.0 {
                second = (d, j);
            }
        }
        hits[best.1] += 1;
        quantisation += best.0;
        if nodes > 1 && !neighbours(best.1).any(|k| k == second.1) {
            topographic += 1;
        }
    }
    let n = samples.len().max(1) as f64;
    Ok(MapDiagnostics {
        rows,
        cols,
        samples: samples.len(),
        quantisation_error: quantisation / n,
        topographic_error: topographic as f64 / n,
        u_matrix,
        hits,
    })
}

impl Hierarchy {
    /// The bottom map's diagnostics against the samples of `demonstrations` (those it was
    /// trained on, for the usual reading), in the map's scaled training space.
    ///
    /// # Errors
    /// If a sample's observation or action length is not the hierarchy's.
    pub fn bottom_diagnostics(
        &self,
        demonstrations: &[Demonstration],
    ) -> Result<MapDiagnostics, HsomeError> {
        let s = &self.stored;
        let scaling = &s.scaling;
        let mut samples = Vec::new();
        for (d, demo) in demonstrations.iter().enumerate() {
            for (t, sample) in demo.samples.iter().enumerate() {
                if sample.observation.len() != self.obs_dim || sample.action.len() != self.act_dim {
                    return Err(HsomeError::Demonstration {
                        demo: d,
                        step: Some(t),
                        message: format!(
                            "{} observation and {} action values, the hierarchy has {} and {}",
                            sample.observation.len(),
                            sample.action.len(),
                            self.obs_dim,
                            self.act_dim
                        ),
                    });
                }
                let values = sample
                    .observation
                    .iter()
                    .chain(&sample.action)
                    .chain([&sample.reward]);
                samples.push(
                    values
                        .enumerate()
                        .map(|(k, v)| (v - scaling.offset[k]) / scaling.scale[k])
                        .collect(),
                );
            }
        }
        let shape = s.bottom_shape;
        diagnose(
            shape.rows,
            shape.cols,
            &s.bottom_weights,
            &s.config
                .bottom
                .dimension_weights(self.obs_dim, self.act_dim),
            &samples,
        )
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A 1 × n map whose node j sits at x = j.
    fn line(order: &[f64]) -> Vec<f64> {
        order.to_vec()
    }

    fn samples(xs: &[f64]) -> Vec<Vec<f64>> {
        xs.iter().map(|&x| vec![x]).collect()
    }

    #[test]
    fn an_ordered_line_has_no_topographic_error() {
        let map = line(&[0.0, 1.0, 2.0, 3.0, 4.0]);
        let d = diagnose(
            1,
            5,
            &map,
            &[1.0],
            &samples(&[0.1, 1.2, 2.4, 3.0, 3.9, 1.4]),
        )
        .unwrap();
        assert_eq!(d.topographic_error, 0.0);
        assert_eq!(d.hits, vec![1, 2, 1, 1, 1]);
        let qe = (0.1 + 0.2 + 0.4 + 0.0 + 0.1 + 0.4) / 6.0;
        assert!(
            (d.quantisation_error - qe).abs() < 1e-12,
            "{}",
            d.quantisation_error
        );
        // End nodes have one neighbour at distance 1, inner ones two.
        assert_eq!(d.u_matrix, vec![1.0; 5]);
        assert_eq!(d.nodes_hit(), 5);
    }

    #[test]
    fn two_swapped_nodes_are_a_topographic_error() {
        // Nodes at 0 3 2 1 4: a sample at 0.9 matches node 3 (x = 1) best and node 0 (x = 0)
        // second, three lattice steps apart.
        let map = line(&[0.0, 3.0, 2.0, 1.0, 4.0]);
        let d = diagnose(1, 5, &map, &[1.0], &samples(&[0.9, 2.1, 4.0])).unwrap();
        assert!(d.topographic_error > 0.0);
        assert_eq!(d.hits, vec![0, 0, 1, 1, 1]);
        // 0.9 errs (best x = 1 at node 3, second x = 0 at node 0), and so does 4.0 (best
        // node 4, second x = 3 at node 1); 2.1 (best node 2, second node 1) does not.
        assert!((d.topographic_error - 2.0 / 3.0).abs() < 1e-12);
        // Node 1 (x = 3) has neighbours at x = 0 and 2: distances 3 and 1.
        assert_eq!(d.u_matrix[1], 2.0);
    }

    #[test]
    fn diagonal_neighbours_count_on_a_grid() {
        // 2 × 2: every node neighbours every other, so no sample can err.
        let map = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let d = diagnose(2, 2, &map, &[1.0, 1.0], &[vec![0.9, 0.9], vec![0.1, 0.0]]).unwrap();
        assert_eq!(d.topographic_error, 0.0);
        assert_eq!(d.hits, vec![1, 0, 0, 1]);
        // Node 0: neighbours at distance 1, 1 and √2.
        let u0 = (2.0 + 2f64.sqrt()) / 3.0;
        assert!((d.u_matrix[0] - u0).abs() < 1e-12);
    }

    #[test]
    fn dimension_weights_scale_the_distance() {
        let d = diagnose(1, 1, &[0.0, 0.0], &[4.0, 0.0], &[vec![1.0, 7.0]]).unwrap();
        assert!((d.quantisation_error - 2.0).abs() < 1e-12);
        assert_eq!(d.topographic_error, 0.0);
        assert_eq!(d.u_matrix, vec![0.0]);
    }

    #[test]
    fn a_mismatched_map_or_sample_is_an_error() {
        assert!(diagnose(2, 2, &[0.0; 3], &[1.0], &[]).is_err());
        assert!(diagnose(0, 2, &[], &[1.0], &[]).is_err());
        assert!(diagnose(1, 2, &[0.0, 1.0], &[1.0], &[vec![0.0, 1.0]]).is_err());
    }
}
