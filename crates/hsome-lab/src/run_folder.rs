//! A run folder that is never presented as complete unless it is: everything is written
//! into `<name>.partial/`, which is renamed to `<name>/` only when the run has finished.
//! A run that fails or is interrupted leaves the `.partial` folder (with `error.txt` when
//! the failure was an error), so its contents can still be inspected.
//!
//! The `.partial` folder is also what makes a run folder one run's alone: it is created
//! with `create_dir`, which fails if it exists, so of two runs on one path exactly one gets
//! it, and the other stops before any work. An existing `.partial` folder is never removed:
//! it is an earlier run's evidence, or a run still going.

use crate::output;
use anyhow::{Context, Result, bail};
use std::fs;
use std::path::{Path, PathBuf};

const PARTIAL_SUFFIX: &str = ".partial";

#[derive(Debug)]
pub struct RunFolder {
    staging: PathBuf,
    final_path: PathBuf,
}

/// Why a run folder could not be had.
enum Refused {
    /// The final folder exists: a finished run.
    Finished(PathBuf),
    /// The `.partial` folder exists: a run that failed, or one still running.
    Staged(PathBuf),
    /// The file system refused.
    Io(anyhow::Error),
}

impl From<Refused> for anyhow::Error {
    fn from(refused: Refused) -> anyhow::Error {
        match refused {
            Refused::Finished(path) => anyhow::anyhow!(
                "the run folder {} already exists; choose another --out",
                path.display()
            ),
            Refused::Staged(staging) => anyhow::anyhow!(
                "{} exists: an earlier run on this --out failed (see its error.txt) or is \
                 still running; remove that folder to run again, or choose another --out",
                staging.display()
            ),
            Refused::Io(err) => err,
        }
    }
}

impl RunFolder {
    /// Checks that a run folder could be created at `path` without creating anything: the
    /// path ends in a name, the folder it goes in exists or can be created, and neither the
    /// folder nor its `.partial` staging folder exists. Returns the absolute path. Commands
    /// call this before any work, so a bad `--out` costs nothing.
    pub fn check(path: &Path) -> Result<PathBuf> {
        let resolved = output::resolve(path, "--out")?;
        output::check_parent(&resolved, "--out")?;
        match taken(&resolved) {
            Some(refused) => Err(refused.into()),
            None => Ok(resolved),
        }
    }

    /// A new run folder at `path` (which must not exist yet), staged at `path.partial`.
    pub fn create(path: &Path) -> Result<Self> {
        Ok(Self::claim(Self::check(path)?)?)
    }

    /// A new run folder under `base/<scenario>/<timestamp>` (the default location); a
    /// timestamp another run holds gets a `-2`, `-3`, ... suffix.
    pub fn create_timestamped(base: &Path, scenario: &str) -> Result<Self> {
        const MOST_PER_SECOND: usize = 10_000;
        let stamp = jiff::Timestamp::now()
            .strftime("%Y%m%d-%H%M%SZ")
            .to_string();
        let dir = base.join(scenario);
        let mut candidate = dir.join(&stamp);
        for n in 2..MOST_PER_SECOND {
            let resolved = output::resolve(&candidate, "the run folder")?;
            output::check_parent(&resolved, "the run folder")?;
            match Self::claim(resolved) {
                Ok(folder) => return Ok(folder),
                Err(Refused::Io(err)) => return Err(err),
                Err(_) => candidate = dir.join(format!("{stamp}-{n}")),
            }
        }
        bail!(
            "{}: {MOST_PER_SECOND} runs started in one second; choose an --out",
            dir.display()
        )
    }

    /// Creates the staging folder of `final_path` (absolute) atomically: of two runs on one
    /// path, one gets it and the other is refused.
    fn claim(final_path: PathBuf) -> Result<Self, Refused> {
        if let Some(refused) = taken(&final_path) {
            return Err(refused);
        }
        let staging = partial_name(&final_path);
        if let Some(parent) = staging.parent() {
            fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))
                .map_err(Refused::Io)?;
        }
        match fs::create_dir(&staging) {
            Ok(()) => {}
            Err(err) if err.kind() == std::io::ErrorKind::AlreadyExists => {
                return Err(Refused::Staged(staging));
            }
            Err(err) => {
                return Err(Refused::Io(
                    anyhow::Error::new(err).context(format!("creating {}", staging.display())),
                ));
            }
        }
        // A run on the same path may have finished between the check and the claim.
        if fs::symlink_metadata(&final_path).is_ok() {
            let _ = fs::remove_dir(&staging);
            return Err(Refused::Finished(final_path));
        }
        Ok(Self {
            staging,
            final_path,
        })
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
        output::write_atomically(&path, contents.as_ref())?;
        Ok(path)
    }

    /// Marks the run complete by renaming the folder to its final name.
    pub fn finish(self) -> Result<PathBuf> {
        // `rename` would replace an empty folder that appeared meanwhile; never merge into
        // anything.
        if fs::symlink_metadata(&self.final_path).is_ok() {
            bail!(
                "{} appeared while the run was going; the complete results stay in {}",
                self.final_path.display(),
                self.staging.display()
            );
        }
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
                let (left, note) = self.fail(&err);
                let mut context = format!("stopped; the partial results are in {}", left.display());
                if let Some(note) = note {
                    context.push_str(&format!(" (without error.txt: {note})"));
                }
                Err(err.context(context))
            }
        }
    }

    /// Leaves the folder marked partial, with the error that stopped the run in
    /// `error.txt`, written whole or not at all; what could not be written is said in the
    /// returned note.
    pub fn fail(self, error: &anyhow::Error) -> (PathBuf, Option<String>) {
        let file = self.staging.join("error.txt");
        let note =
            output::write_atomically(&file, format!("{}\n", crate::error_text(error)).as_bytes())
                .err()
                .map(|e| format!("{e:#}"));
        (self.staging, note)
    }
}

/// Checks that `folder` is a finished run folder, as the commands that read one back need
/// (`plot`, `compare`, `rerun`, `video`, `view`): a folder holding `summary.json`, and not
/// the `.partial` folder a failed or interrupted run left (which may hold a `summary.json`
/// without the rest, and its `error.txt`).
pub(crate) fn check_finished(folder: &Path) -> Result<()> {
    let meta = fs::metadata(folder)
        .with_context(|| format!("{}: cannot read (is this a run folder?)", folder.display()))?;
    if !meta.is_dir() {
        bail!("{}: not a folder (expected a run folder)", folder.display());
    }
    let partial = folder
        .file_name()
        .is_some_and(|n| n.to_string_lossy().ends_with(PARTIAL_SUFFIX));
    if partial || folder.join("error.txt").exists() {
        bail!(
            "{}: the folder of a run that did not finish (it failed or was interrupted{}); \
             only a finished run folder is read back: run the scenario again",
            folder.display(),
            if folder.join("error.txt").is_file() {
                "; its error.txt says why"
            } else {
                ""
            }
        );
    }
    if !folder.join("summary.json").is_file() {
        bail!(
            "{}: not a finished run folder (expected the scenario.toml and summary.json that \
             `hsome experiment` writes)",
            folder.display()
        );
    }
    Ok(())
}

/// Whether another run has the folder `path` (absolute).
fn taken(path: &Path) -> Option<Refused> {
    let staging = partial_name(path);
    if fs::symlink_metadata(path).is_ok() {
        Some(Refused::Finished(path.to_path_buf()))
    } else if fs::symlink_metadata(&staging).is_ok() {
        Some(Refused::Staged(staging))
    } else {
        None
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
        assert_eq!(done, fs::canonicalize(&target).unwrap());
        assert!(target.join("summary.json").is_file());
        assert!(!tmp.path().join("run.partial").exists());
    }

    #[test]
    fn a_failed_run_stays_partial_with_its_error() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let run = RunFolder::create(&target).unwrap();
        let (left, note) = run.fail(&anyhow::anyhow!("the arm diverged"));
        assert_eq!(note, None);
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
    fn a_staged_run_is_neither_shared_nor_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let first = RunFolder::create(&target).unwrap();
        first.write("trace.csv", "a").unwrap();
        let err = RunFolder::create(&target).unwrap_err().to_string();
        assert!(
            err.contains("run.partial exists") && err.contains("error.txt"),
            "{err}"
        );
        assert!(tmp.path().join("run.partial/trace.csv").is_file(), "kept");
        let (left, _) = first.fail(&anyhow::anyhow!("stopped"));
        assert!(
            RunFolder::create(&target).is_err(),
            "a failed run's evidence stays"
        );
        assert!(left.join("error.txt").is_file());
    }

    #[test]
    fn a_path_that_cannot_be_a_new_folder_is_refused_before_anything_exists() {
        let tmp = tempfile::tempdir().unwrap();
        fs::write(tmp.path().join("file"), "").unwrap();
        for bad in ["new/..", "file/run", "."] {
            let err = RunFolder::check(&tmp.path().join(bad)).unwrap_err();
            assert!(err.to_string().contains("--out"), "{bad}: {err}");
        }
        assert!(!tmp.path().join("new").exists());
        let nested = RunFolder::check(&tmp.path().join("a/b/run")).unwrap();
        assert!(nested.ends_with("a/b/run") && !tmp.path().join("a").exists());
    }

    #[test]
    fn timestamped_runs_never_collide() {
        let tmp = tempfile::tempdir().unwrap();
        let a = RunFolder::create_timestamped(tmp.path(), "swim").unwrap();
        let b = RunFolder::create_timestamped(tmp.path(), "swim").unwrap();
        assert_ne!(a.final_path(), b.final_path());
        assert!(
            a.final_path()
                .starts_with(fs::canonicalize(tmp.path()).unwrap().join("swim"))
        );
    }
}
