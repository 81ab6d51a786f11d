//! Expected discounted future reward (paper III-D3): bottom-up then top-down propagation
//! through the stored windows, so every connected node holds the highest value.
//!
//! For a node `n` at level `l` with window `c_0 .. c_{q-1}` (level `l-1` nodes):
//! - duration `d(n) = sum_k d(c_k)`, with `d = 1` at the bottom;
//! - inner return `R(n) = sum_k gamma^(s_k) R(c_k)`, `s_k = d(c_0) + ... + d(c_{k-1})`, with
//!   `R(j) = r_j` (the node's immediate reward) at the bottom;
//! - continuation `C(n)`: the best discounted return that follows the end of `n`'s window.
//!   `C = 0` at the top; below, `C(c) = max over every occurrence of c as element k of a
//!   parent N of  sum_{i>k} gamma^(s_i - s_{k+1}) R(c_i) + gamma^(d(N) - s_{k+1}) C(N)`.
//!
//! The value of bottom node `j` is `V(j) = r_j + gamma * C(j)`.

use crate::sequence::SequenceLevel;

/// `V(j)` for every bottom node (0 for nodes no window refers to).
pub(crate) fn bottom_values(
    gamma: f64,
    bottom_rewards: &[f64],
    levels: &[SequenceLevel],
) -> Vec<f64> {
    // Bottom-up: durations and inner returns per level (index 0 = bottom).
    let mut duration: Vec<Vec<f64>> = vec![vec![1.0; bottom_rewards.len()]];
    let mut inner: Vec<Vec<f64>> = vec![bottom_rewards.to_vec()];
    for (i, level) in levels.iter().enumerate() {
        let (below_d, below_r) = (&duration[i], &inner[i]);
        let mut d = Vec::with_capacity(level.used());
        let mut r = Vec::with_capacity(level.used());
        for n in 0..level.used() {
            let (mut dn, mut rn) = (0.0, 0.0);
            // Backwards: R = R(c_0) + gamma^d(c_0) * (R(c_1) + ...).
            for &c in level.window(n).iter().rev() {
                let c = c as usize;
                rn = below_r[c] + gamma.powf(below_d[c]) * rn;
                dn += below_d[c];
            }
            d.push(dn);
            r.push(rn);
        }
        duration.push(d);
        inner.push(r);
    }
    // Top-down: continuation values.
    let top = levels.len();
    let mut cont: Vec<f64> = vec![0.0; inner[top].len()];
    for l in (1..=top).rev() {
        let level = &levels[l - 1];
        let mut below = vec![f64::NEG_INFINITY; inner[l - 1].len()];
        for (n, &c_n) in cont.iter().enumerate() {
            let window = level.window(n);
            // tail = return from the start of element k+1 to the end, continuation included.
            let mut tail = c_n;
            for k in (0..window.len()).rev() {
                let c = window[k] as usize;
                if tail > below[c] {
                    below[c] = tail;
                }
                tail = inner[l - 1][c] + gamma.powf(duration[l - 1][c]) * tail;
            }
        }
        cont = below;
    }
    bottom_rewards
        .iter()
        .zip(&cont)
        .map(|(&r, &c)| if c.is_finite() { r + gamma * c } else { 0.0 })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::config::LayerShape;
    use crate::sequence::encode;

    #[test]
    fn values_are_discounted_returns_along_one_demonstration() {
        // D = 2, nodes 0..5 in order, reward 1 on the last; V(t) = gamma^(4 - t).
        let shapes = vec![LayerShape { rows: 3, cols: 3 }; 3];
        let levels = encode(&[vec![0, 1, 2, 3, 4]], 2, 5, &shapes).unwrap();
        let g: f64 = 0.9;
        let v = bottom_values(g, &[0.0, 0.0, 0.0, 0.0, 1.0], &levels);
        for (t, value) in v.iter().enumerate() {
            assert!((value - g.powi(4 - t as i32)).abs() < 1e-12, "{t}: {value}");
        }
    }

    #[test]
    fn a_shared_node_holds_the_highest_value_of_its_contexts() {
        // Node 1 appears early in a long demonstration and just before the end of a short one.
        let shapes = vec![LayerShape { rows: 3, cols: 3 }; 3];
        let levels = encode(
            &[vec![0, 1, 2, 3, 4, 5, 6, 7], vec![8, 1, 9]],
            2,
            10,
            &shapes,
        )
        .unwrap();
        let g: f64 = 0.5;
        let mut r = vec![0.0; 10];
        r[7] = 1.0;
        r[9] = 1.0;
        let v = bottom_values(g, &r, &levels);
        assert!((v[1] - g).abs() < 1e-12, "{}", v[1]);
        assert!((v[2] - g.powi(5)).abs() < 1e-12);
        assert!((v[8] - g * g).abs() < 1e-12);
    }
}
