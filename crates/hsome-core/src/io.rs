//! Versioned JSON files of a trained [`Hierarchy`].
//!
//! The file holds only what training produced (configuration, channel names, scaling,
//! bottom weights and rewards, and the stored activation pattern of every sequence node).
//! Everything derived from it (decoded windows, occupied nodes, reward values, unscaled
//! weights) is rebuilt on load, after every index, dimension and bit pattern is checked.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::{HierarchyConfig, LayerShape};
use crate::error::HsomeError;
use crate::hierarchy::{Hierarchy, Scaling, StoredHierarchy};

/// The `format_version` this build writes and reads.
pub const FORMAT_VERSION: u64 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV1 {
    format_version: u64,
    config: HierarchyConfig,
    observation_names: Vec<String>,
    action_names: Vec<String>,
    scaling: ScalingFile,
    bottom: BottomFile,
    levels: Vec<LevelFile>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScalingFile {
    offset: Vec<f64>,
    scale: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BottomFile {
    rows: usize,
    cols: usize,
    /// One row per node: `[observation | action | reward]`, scaled.
    weights: Vec<Vec<f64>>,
    rewards: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelFile {
    rows: usize,
    cols: usize,
    /// One entry per occupied node: its stored activation map, sparse, as
    /// `[node of the level below, activation]` pairs.
    nodes: Vec<Vec<[u64; 2]>>,
}

#[derive(Deserialize)]
struct Probe {
    format_version: Option<serde_json::Value>,
}

/// The activation pattern of a stored window of `q` winners: element `e` (oldest first)
/// sits in bit `D - q + e`.
fn encode_window(window: &[u32], d: usize) -> Vec<[u64; 2]> {
    let q = window.len();
    let mut pairs: Vec<[u64; 2]> = Vec::with_capacity(q);
    for (e, &node) in window.iter().enumerate() {
        let bit = 1u64 << (d - q + e);
        match pairs.iter_mut().find(|p| p[0] == node as u64) {
            Some(p) => p[1] |= bit,
            None => pairs.push([node as u64, bit]),
        }
    }
    pairs.sort_unstable();
    pairs
}

/// Decodes a stored activation pattern back into its window, checking the bit layout.
fn decode_window(
    pairs: &[[u64; 2]],
    d: usize,
    below: usize,
    level: usize,
    n: usize,
) -> Result<Vec<u32>, HsomeError> {
    let at = |msg: String| HsomeError::format(format!("node {n} of level {level}: {msg}"));
    let mut by_bit: [Option<u32>; 16] = [None; 16];
    let mut seen = Vec::with_capacity(pairs.len());
    for &[node, activation] in pairs {
        if node >= below as u64 {
            return Err(at(format!(
                "refers to node {node} of level {}, which has only {below} nodes",
                level - 1
            )));
        }
        if seen.contains(&node) {
            return Err(at(format!("lists node {node} twice")));
        }
        seen.push(node);
        if activation == 0 || activation >= 1 << d {
            return Err(at(format!(
                "activation {activation} of node {node} is not a non-zero {d}-bit pattern"
            )));
        }
        for (bit, slot) in by_bit.iter_mut().enumerate().take(d) {
            if activation & (1 << bit) != 0 {
                if slot.is_some() {
                    return Err(at(format!(
                        "two nodes have bit {bit} set; one node wins each update"
                    )));
                }
                *slot = Some(node as u32);
            }
        }
    }
    let q = by_bit[..d].iter().filter(|b| b.is_some()).count();
    if q == 0 {
        return Err(at("stores no winner".into()));
    }
    if by_bit[..d - q].iter().any(Option::is_some) {
        return Err(at(format!(
            "the {q} set bits are not the top {q} bits; a window of {q} updates occupies bits {}..={}",
            d - q,
            d - 1
        )));
    }
    Ok(by_bit[d - q..d].iter().flatten().copied().collect())
}

impl Hierarchy {
    /// The hierarchy as pretty-printed JSON of format version [`FORMAT_VERSION`].
    pub fn to_json_string(&self) -> String {
        let p = &self.stored;
        let dim = self.obs_dim + self.act_dim + 1;
        let file = FileV1 {
            format_version: FORMAT_VERSION,
            config: p.config.clone(),
            observation_names: p.observation_names.clone(),
            action_names: p.action_names.clone(),
            scaling: ScalingFile {
                offset: p.scaling.offset.clone(),
                scale: p.scaling.scale.clone(),
            },
            bottom: BottomFile {
                rows: p.bottom_shape.rows,
                cols: p.bottom_shape.cols,
                weights: p
                    .bottom_weights
                    .chunks_exact(dim)
                    .map(<[f64]>::to_vec)
                    .collect(),
                rewards: p.bottom_rewards.clone(),
            },
            levels: p
                .levels
                .iter()
                .map(|(shape, windows)| LevelFile {
                    rows: shape.rows,
                    cols: shape.cols,
                    nodes: windows.iter().map(|w| encode_window(w, self.d)).collect(),
                })
                .collect(),
        };
        // Serialising plain numbers, strings and vectors cannot fail.
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// Parses and validates a hierarchy from JSON. Rejects anything training could not have
    /// produced: wrong version, unknown or missing fields, out-of-range indices, wrong
    /// dimensions, malformed bit patterns, non-finite numbers.
    pub fn from_json_str(json: &str) -> Result<Hierarchy, HsomeError> {
        let probe: Probe = serde_json::from_str(json)?;
        let version = match probe.format_version {
            None => {
                return Err(HsomeError::format(
                    "no `format_version`: this is not an HSOME hierarchy file",
                ));
            }
            Some(v) => v.as_u64().ok_or_else(|| {
                HsomeError::format(format!("`format_version` must be an integer, got {v}"))
            })?,
        };
        if version != FORMAT_VERSION {
            return Err(HsomeError::UnsupportedVersion {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let file: FileV1 = serde_json::from_str(json)?;
        let d = file.config.stm_capacity;
        file.config.validate()?;
        crate::config::check_lattice("bottom", file.bottom.rows, file.bottom.cols)?;
        for (i, level) in file.levels.iter().enumerate() {
            crate::config::check_lattice(&format!("levels[{i}]"), level.rows, level.cols)?;
        }
        let bottom_shape = LayerShape {
            rows: file.bottom.rows,
            cols: file.bottom.cols,
        };
        let dim = file.observation_names.len() + file.action_names.len() + 1;
        if let Some(i) = file.bottom.weights.iter().position(|w| w.len() != dim) {
            return Err(HsomeError::format(format!(
                "bottom node {i} has {} weights, expected {dim} (observations + actions + reward)",
                file.bottom.weights[i].len()
            )));
        }
        let mut levels = Vec::with_capacity(file.levels.len());
        let mut below = bottom_shape.nodes();
        for (i, level) in file.levels.iter().enumerate() {
            let windows = level
                .nodes
                .iter()
                .enumerate()
                .map(|(n, pairs)| decode_window(pairs, d, below, i + 1, n))
                .collect::<Result<Vec<_>, _>>()?;
            below = windows.len();
            levels.push((
                LayerShape {
                    rows: level.rows,
                    cols: level.cols,
                },
                windows,
            ));
        }
        Hierarchy::assemble(StoredHierarchy {
            config: file.config,
            observation_names: file.observation_names,
            action_names: file.action_names,
            scaling: Scaling {
                offset: file.scaling.offset,
                scale: file.scaling.scale,
            },
            bottom_shape,
            bottom_weights: file.bottom.weights.into_iter().flatten().collect(),
            bottom_rewards: file.bottom.rewards,
            levels,
        })
    }

    /// Writes [`Hierarchy::to_json_string`] to `path`, whole or not at all: into a
    /// temporary file beside it, synced, then renamed over it, so an error or a kill leaves
    /// the file that was there (and a symbolic link at `path` is replaced, not written
    /// through).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), HsomeError> {
        use std::io::Write as _;
        let path = path.as_ref();
        let io = |source| HsomeError::Io {
            path: path.to_path_buf(),
            source,
        };
        let name = path.file_name().ok_or_else(|| {
            io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a file name",
            ))
        })?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.tmp", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let written = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .and_then(|mut file| {
                file.write_all(self.to_json_string().as_bytes())?;
                file.sync_all()
            })
            .and_then(|()| std::fs::rename(&temp, path));
        if let Err(e) = written {
            let _ = std::fs::remove_file(&temp);
            return Err(io(e));
        }
        Ok(())
    }

    /// Reads and validates a hierarchy written by [`Hierarchy::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<Hierarchy, HsomeError> {
        let path = path.as_ref();
        let json = std::fs::read_to_string(path).map_err(|source| HsomeError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Hierarchy::from_json_str(&json)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn window_bit_layout_round_trips() {
        // Full window of D = 4 with a repeat: element e in bit e.
        let pairs = encode_window(&[3, 1, 3, 0], 4);
        assert_eq!(pairs, vec![[0, 0b1000], [1, 0b0010], [3, 0b0101]]);
        assert_eq!(decode_window(&pairs, 4, 5, 1, 0).unwrap(), vec![3, 1, 3, 0]);
        // Partial window of 2: the top two bits.
        let pairs = encode_window(&[2, 4], 4);
        assert_eq!(pairs, vec![[2, 0b0100], [4, 0b1000]]);
        assert_eq!(decode_window(&pairs, 4, 5, 1, 0).unwrap(), vec![2, 4]);
    }

    #[test]
    fn malformed_bit_patterns_are_rejected() {
        for pairs in [
            vec![[0, 0b0011]],              // bottom bits, not top bits
            vec![[0, 0b1000], [1, 0b1000]], // two winners of one update
            vec![[0, 0b10000]],             // more than D bits
            vec![[0, 0]],                   // empty
            vec![[7, 0b1000]],              // index out of range
            vec![[0, 0b1000], [0, 0b0100]], // node listed twice
            vec![],                         // no winner
        ] {
            assert!(decode_window(&pairs, 4, 5, 1, 0).is_err(), "{pairs:?}");
        }
    }
}
