//! Shards: a sweep's or a tune's work cut into `count` deterministic parts that run anywhere
//! (a Slurm job array, GNU parallel), and the checks of their folders before a merge joins
//! them into what one process would have written.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;

/// One of `count` deterministic parts of a sweep or a tune: item `k` (a sweep's point in the
/// order weights x grid x seeds, a tune's point of its first grid) belongs to shard
/// `k % count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based, as `--shard K/N` writes it.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Most shards a sweep can be cut into.
    pub const MAX: usize = 100_000;

    /// Parses `K/N` with `1 <= K <= N <= MAX`.
    pub fn parse(text: &str) -> Result<Shard> {
        let parsed = text.split_once('/').and_then(|(k, n)| {
            Some(Shard {
                index: k.trim().parse().ok()?,
                count: n.trim().parse().ok()?,
            })
        });
        match parsed {
            Some(s) if s.index >= 1 && s.index <= s.count && s.count <= Shard::MAX => Ok(s),
            _ => bail!(
                "--shard {text}: expected K/N with 1 <= K <= N <= {} (e.g. --shard 2/8)",
                Shard::MAX
            ),
        }
    }

    /// The shard a Slurm job array task is (`SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN`, of `SLURM_ARRAY_TASK_COUNT`), if the variables are set.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let number = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .with_context(|| format!("{name}={v} is not a whole number"))
        };
        let id = number("SLURM_ARRAY_TASK_ID", &id)?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        let count = number("SLURM_ARRAY_TASK_COUNT", &count)?;
        let index = id.checked_sub(min).with_context(|| {
            format!("SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")
        })?;
        // Named by the variables the user set, not by a `--shard` they never typed.
        let within = |n: usize| (1..=Shard::MAX).contains(&n);
        if !within(count) || index >= count {
            bail!(
                "SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min} and \
                 SLURM_ARRAY_TASK_COUNT={count} make task {} of {count}: a job array of 1 to \
                 {} tasks whose ids run from SLURM_ARRAY_TASK_MIN up by one is expected",
                index.saturating_add(1),
                Shard::MAX
            );
        }
        Ok(Some(Shard {
            index: index + 1,
            count,
        }))
    }

    /// Whether the `k`-th item (counted from 0) is this shard's.
    pub(crate) fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
}

/// Every shard folder's `shard.json`, as a `what` (`sweep` or `tune`) shard record.
pub(crate) fn read_shards<T: serde::de::DeserializeOwned>(
    shards: &[PathBuf],
    what: &str,
) -> Result<Vec<T>> {
    if shards.is_empty() {
        bail!("name the shard folders to merge");
    }
    shards
        .iter()
        .map(|dir| {
            let file = dir.join("shard.json");
            let text = crate::input::read_text(&file, "a shard's record", crate::input::MAX_TEXT_BYTES).with_context(|| {
                format!(
                    "{}: not a {what} shard folder (no shard.json; run `hsome {what} ... --shard K/N`)",
                    dir.display()
                )
            })?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not a {what} shard record", file.display()))
        })
        .collect()
}

/// Each of the `count` shards exactly once.
pub(crate) fn check_complete(shards: impl Iterator<Item = Shard>, count: usize) -> Result<()> {
    let mut seen = vec![false; count];
    for s in shards {
        if std::mem::replace(&mut seen[s.index - 1], true) {
            bail!("shard {}/{count} is given twice", s.index);
        }
    }
    match seen.iter().position(|s| !s) {
        Some(missing) => bail!("shard {}/{count} is missing", missing + 1),
        None => Ok(()),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_shard_is_k_of_n_and_owns_every_nth_point() {
        let s = Shard::parse("2/3").unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!((0..9).filter(|&k| s.owns(k)).collect::<Vec<_>>(), [1, 4, 7]);
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "1/1000000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_slurm_array_task_is_a_shard() {
        fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| (*v).to_owned())
            }
        }
        let none: &[(&str, &str)] = &[];
        assert_eq!(Shard::from_slurm(env(none)).unwrap(), None);
        let zero_based = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_slurm(env(&zero_based)).unwrap(),
            Some(Shard { index: 1, count: 4 })
        );
        let one_based = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_slurm(env(&one_based)).unwrap(),
            Some(Shard { index: 4, count: 4 })
        );
        let broken = [
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert!(Shard::from_slurm(env(&broken)).is_err());
        // Beyond the array: named by the variables set, never as a `--shard` not typed.
        let beyond = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        let err = Shard::from_slurm(env(&beyond)).unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_ID=5"), "{err}");
        assert!(!err.contains("--shard"), "{err}");
        let max = u64::MAX.to_string();
        let huge = [
            ("SLURM_ARRAY_TASK_ID", max.as_str()),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        let err = Shard::from_slurm(env(&huge)).unwrap_err().to_string();
        assert!(err.contains(&max), "{err}");
    }
}
