//! Where outputs go. An output path is resolved and checked before any work (so a bad
//! `--out` costs nothing), an output that is one of the command's inputs is refused (writing
//! it would destroy the input), and an output file is written whole or not at all: into a
//! temporary file beside it, renamed over it only once everything is on disk, so a full disk
//! or a kill never leaves a truncated file under the output's name.

use anyhow::{Context, Result, bail};
use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

/// The absolute path `path` names, whether or not it exists yet: its nearest existing
/// ancestor canonicalised (symbolic links and `..` resolved by the file system), followed by
/// the names that do not exist yet. `what` names the path in errors (e.g. `--out`).
pub(crate) fn resolve(path: &Path, what: &str) -> Result<PathBuf> {
    let shown = || format!("{what} {}", path.display());
    if path.as_os_str().is_empty() {
        bail!("{what}: the path is empty");
    }
    match path.components().next_back() {
        Some(Component::Normal(_)) => {}
        _ => bail!(
            "{}: the path must end in a name to create (not `/`, `.` or `..`)",
            shown()
        ),
    }
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .context("reading the current folder")?
            .join(path)
    };
    // Walk up to the deepest ancestor that exists; everything below it is yet to be created.
    let mut existing = absolute.as_path();
    let mut missing = Vec::new();
    while fs::symlink_metadata(existing).is_err() {
        // `file_name` is `None` at a `..`: one below a folder that does not exist has no
        // meaning the file system could give it.
        let (Some(name), Some(parent)) = (existing.file_name(), existing.parent()) else {
            bail!("{}: `..` after a folder that does not exist", shown());
        };
        missing.push(name.to_owned());
        existing = parent;
    }
    let mut resolved =
        fs::canonicalize(existing).with_context(|| format!("{}: resolving", shown()))?;
    for name in missing.iter().rev() {
        resolved.push(name);
    }
    Ok(resolved)
}

/// The folder an output will be created in must exist or be creatable: its nearest existing
/// ancestor must be a folder.
pub(crate) fn check_parent(resolved: &Path, what: &str) -> Result<()> {
    let mut ancestor = resolved.parent();
    while let Some(a) = ancestor {
        match fs::metadata(a) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(_) => bail!(
                "{what} {}: {} is a file, not a folder",
                resolved.display(),
                a.display()
            ),
            Err(_) => ancestor = a.parent(),
        }
    }
    Ok(())
}

/// Refuses an output file `out` (given as `flag`) before any work: one that is one of
/// `inputs` (flag and path) under any name, since writing it would replace what the command
/// reads; one that exists but is not a regular file (a folder, or a device that the rename
/// would replace); one whose folder cannot be. Returns the file to write: `out` with its
/// symbolic links resolved, so that the rename replaces the file a link points to and not
/// the link.
pub(crate) fn check_output_file(
    flag: &str,
    out: &Path,
    inputs: &[(&str, &Path)],
) -> Result<PathBuf> {
    let target = resolve(out, flag)?;
    check_parent(&target, flag)?;
    match fs::metadata(&target) {
        Ok(m) if m.is_dir() => bail!("{flag} {}: this is a folder; name a file", out.display()),
        Ok(m) if !m.is_file() => bail!(
            "{flag} {}: not a regular file (a device or a pipe); name a file",
            out.display()
        ),
        _ => {}
    }
    for (input_flag, input) in inputs {
        let Ok(source) = fs::canonicalize(input) else {
            continue;
        };
        if target == source || same_file(&target, &source) {
            bail!(
                "{flag} {} is the {input_flag} input {}; writing it would replace the input \
                 (choose another {flag})",
                out.display(),
                input.display()
            );
        }
    }
    Ok(target)
}

/// Two names of one file (hard links), by device and inode.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (fs::metadata(a), fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Writes `contents` to `path` whole or not at all.
pub(crate) fn write_atomically(path: &Path, contents: &[u8]) -> Result<()> {
    write_atomically_with(path, |w| w.write_all(contents))
}

/// Writes what `fill` writes to `path` whole or not at all (see [`Staged`]). On any error
/// `path` is as it was; the error names `path`.
pub(crate) fn write_atomically_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let mut staged = Staged::create(path)?;
    let mut out = std::io::BufWriter::new(&mut staged);
    fill(&mut out)
        .and_then(|()| out.flush())
        .with_context(|| format!("writing {}", path.display()))?;
    drop(out);
    staged.commit().map(|_| ())
}

/// Writes a CSV file of `header` and `rows` whole or not at all.
pub(crate) fn write_csv(
    path: &Path,
    header: &[String],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<()> {
    write_atomically_with(path, |w| {
        let mut out = csv::Writer::from_writer(w);
        out.write_record(header)?;
        for row in rows {
            out.write_record(&row)?;
        }
        out.flush()
    })
}

/// An output file written under a temporary name in its folder (so the rename cannot cross
/// file systems), synced and renamed over its name by [`Staged::commit`]. Until then the
/// name holds what it held, or nothing: a full disk, an error or a kill never leaves a
/// partial file under it. The rename replaces a symbolic link at the name and never writes
/// through it, so no file outside the output's folder changes. Dropped uncommitted, the
/// temporary file is removed.
pub(crate) struct Staged {
    file: tempfile::NamedTempFile,
    path: PathBuf,
}

impl Staged {
    /// Starts writing `path`.
    pub(crate) fn create(path: &Path) -> Result<Staged> {
        let name = path
            .file_name()
            .with_context(|| format!("{}: not a file name", path.display()))?;
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let mut prefix = std::ffi::OsString::from(".");
        prefix.push(name);
        prefix.push(".");
        // The extension last too: an encoder that writes to a path picks its format by it.
        let mut suffix = std::ffi::OsString::from(".tmp");
        if let Some(ext) = path.extension() {
            suffix.push(".");
            suffix.push(ext);
        }
        // A temporary file is private (0600); an output is as readable as any file the user
        // creates (0666 less the umask), so that a shared run folder stays readable.
        use std::os::unix::fs::PermissionsExt as _;
        let file = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(&suffix)
            .permissions(fs::Permissions::from_mode(0o666))
            .tempfile_in(folder)
            .with_context(|| format!("creating {}", path.display()))?;
        Ok(Staged {
            file,
            path: path.to_owned(),
        })
    }

    /// Syncs the file and renames it over its name; returns its size in bytes.
    pub(crate) fn commit(self) -> Result<u64> {
        let what = || format!("writing {}", self.path.display());
        // A full disk may only show when the data reaches it.
        self.file.as_file().sync_all().with_context(what)?;
        let bytes = self.file.as_file().metadata().with_context(what)?.len();
        self.file
            .persist(&self.path)
            .map_err(|e| e.error)
            .with_context(what)?;
        Ok(bytes)
    }
}

impl Write for Staged {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Seek for Staged {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("model.json");
        fs::write(&path, "old").unwrap();
        let err = write_atomically_with(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::from(std::io::ErrorKind::StorageFull))
        })
        .unwrap_err();
        assert!(format!("{err:#}").contains("model.json"), "{err:#}");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(
            fs::read_dir(tmp.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        write_atomically(&path, b"new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_link_at_the_name_is_replaced_not_written_through() {
        let tmp = tempfile::tempdir().unwrap();
        let outside = tmp.path().join("outside.svg");
        fs::write(&outside, "precious").unwrap();
        let folder = tmp.path().join("run");
        fs::create_dir(&folder).unwrap();
        let link = folder.join("figure.svg");
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        write_atomically(&link, b"drawn").unwrap();
        assert_eq!(fs::read_to_string(&outside).unwrap(), "precious");
        assert!(!fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(fs::read_to_string(&link).unwrap(), "drawn");
    }

    #[test]
    fn an_output_is_as_readable_as_a_file_the_user_creates() {
        use std::os::unix::fs::PermissionsExt as _;
        let tmp = tempfile::tempdir().unwrap();
        let plain = tmp.path().join("plain.txt");
        fs::write(&plain, "x").unwrap();
        let staged = tmp.path().join("summary.json");
        write_atomically(&staged, b"{}").unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&staged), mode(&plain));
    }

    #[test]
    fn an_uncommitted_file_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("video.mp4");
        let mut staged = Staged::create(&path).unwrap();
        staged.write_all(b"half a video").unwrap();
        drop(staged);
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 0);
    }

    #[test]
    fn paths_resolve_before_they_exist_and_dot_dot_is_not_a_name() {
        let tmp = tempfile::tempdir().unwrap();
        let base = fs::canonicalize(tmp.path()).unwrap();
        assert_eq!(
            resolve(&tmp.path().join("a/b"), "--out").unwrap(),
            base.join("a/b")
        );
        fs::create_dir(tmp.path().join("a")).unwrap();
        assert_eq!(
            resolve(&tmp.path().join("a/../c"), "--out").unwrap(),
            base.join("c")
        );
        for bad in ["new/..", "..", "/"] {
            let err = resolve(&tmp.path().join(bad), "--out").unwrap_err();
            assert!(err.to_string().contains("--out"), "{bad}: {err}");
        }
        assert!(resolve(&tmp.path().join("new/../c"), "--out").is_err());
    }

    #[test]
    fn an_output_that_is_an_input_or_a_folder_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let input = tmp.path().join("demos.csv");
        fs::write(&input, "x").unwrap();
        let err = check_output_file("--out", &input, &[("--demos", &input)]).unwrap_err();
        assert!(err.to_string().contains("--demos"), "{err}");
        let link = tmp.path().join("link.csv");
        fs::hard_link(&input, &link).unwrap();
        assert!(check_output_file("--out", &link, &[("--demos", &input)]).is_err());
        let other = tmp.path().join("model.json");
        check_output_file("--out", &other, &[("--demos", &input)]).unwrap();
        let err = check_output_file("--out", Path::new("/dev/null"), &[]).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        // Beside the demonstrations in their folder is fine: only `*.csv` files are read.
        check_output_file("--out", &other, &[("--demos", tmp.path())]).unwrap();
        let err = check_output_file("--out", tmp.path(), &[]).unwrap_err();
        assert!(err.to_string().contains("folder"), "{err}");
    }
}
