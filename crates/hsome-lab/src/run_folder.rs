//! A run folder that is never presented as complete unless it is: everything is written
//! into `<name>.partial/`, which is renamed to `<name>/` only when the run has finished.
//! A run that fails or is interrupted leaves the `.partial` folder (with `error.txt` when
//! the failure was an error), so its contents can still be inspected.

use anyhow::{Context, Result, bail};
use std::fs;
use std::path::{Path, PathBuf};

const PARTIAL_SUFFIX: &str = ".partial";

#[derive(Debug)]
pub struct RunFolder {
    staging: PathBuf,
    final_path: PathBuf,
}

impl RunFolder {
    /// A new run folder at `path` (which must not exist yet), staged at `path.partial`.
    pub fn create(path: &Path) -> Result<Self> {
        if path.exists() {
            bail!(
                "the run folder {} already exists; choose another --out",
                path.display()
            );
        }
        let staging = partial_name(path);
        if staging.exists() {
            fs::remove_dir_all(&staging)
                .with_context(|| format!("removing the stale {}", staging.display()))?;
        }
        fs::create_dir_all(&staging).with_context(|| format!("creating {}", staging.display()))?;
        Ok(Self {
            staging,
            final_path: path.to_path_buf(),
        })
    }

    /// A new run folder under `base/<scenario>/<timestamp>` (the default location).
    pub fn create_timestamped(base: &Path, scenario: &str) -> Result<Self> {
        let stamp = jiff::Timestamp::now()
            .strftime("%Y%m%d-%H%M%SZ")
            .to_string();
        let dir = base.join(scenario);
        let mut candidate = dir.join(&stamp);
        let mut n = 2;
        while candidate.exists() || partial_name(&candidate).exists() {
            candidate = dir.join(format!("{stamp}-{n}"));
            n += 1;
        }
        Self::create(&candidate)
    }

    /// Where the folder will be once complete.
    #[cfg(test)]
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> Result<PathBuf> {
        let path = self.path(name);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        }
        fs::write(&path, contents).with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }

    /// Marks the run complete by renaming the folder to its final name.
    pub fn finish(self) -> Result<PathBuf> {
        fs::rename(&self.staging, &self.final_path).with_context(|| {
            format!(
                "renaming {} to {}",
                self.staging.display(),
                self.final_path.display()
            )
        })?;
        Ok(self.final_path)
    }

    /// Finishes the folder if `result` is a success; otherwise leaves it partial and says
    /// where in the error.
    pub fn conclude<T>(self, result: Result<T>) -> Result<(PathBuf, T)> {
        match result {
            Ok(value) => Ok((self.finish()?, value)),
            Err(err) => {
                let left = self.fail(&err);
                Err(err.context(format!(
                    "stopped; the partial results are in {}",
                    left.display()
                )))
            }
        }
    }

    /// Leaves the folder marked partial, with the error that stopped the run.
    pub fn fail(self, error: &anyhow::Error) -> PathBuf {
        let _ = fs::write(self.staging.join("error.txt"), format!("{error:#}\n"));
        self.staging
    }
}

fn partial_name(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(PARTIAL_SUFFIX);
    path.with_file_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_finished_run_has_its_final_name() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let run = RunFolder::create(&target).unwrap();
        run.write("summary.json", "{}").unwrap();
        assert!(!target.exists(), "an unfinished run must not look complete");
        assert!(tmp.path().join("run.partial/summary.json").is_file());
        let done = run.finish().unwrap();
        assert_eq!(done, target);
        assert!(target.join("summary.json").is_file());
        assert!(!tmp.path().join("run.partial").exists());
    }

    #[test]
    fn a_failed_run_stays_partial_with_its_error() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let run = RunFolder::create(&target).unwrap();
        let left = run.fail(&anyhow::anyhow!("the arm diverged"));
        assert!(!target.exists());
        let error = fs::read_to_string(left.join("error.txt")).unwrap();
        assert!(error.contains("the arm diverged"));
    }

    #[test]
    fn an_existing_folder_is_not_overwritten() {
        let tmp = tempfile::tempdir().unwrap();
        let err = RunFolder::create(tmp.path()).unwrap_err();
        assert!(err.to_string().contains("already exists"));
    }

    #[test]
    fn timestamped_runs_never_collide() {
        let tmp = tempfile::tempdir().unwrap();
        let a = RunFolder::create_timestamped(tmp.path(), "swim").unwrap();
        let b = RunFolder::create_timestamped(tmp.path(), "swim").unwrap();
        assert_ne!(a.final_path(), b.final_path());
        assert!(a.final_path().starts_with(tmp.path().join("swim")));
    }
}
