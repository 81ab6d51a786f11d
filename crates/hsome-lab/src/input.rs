//! Where inputs come from: every file a command reads is checked to be what it should be
//! before it is opened (a regular file), so a named pipe
//! never blocks a read, a device is never taken for a file and a link loop is named as one;
//! and no file is read past a stated size.

use std::fs;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// An input refused: the path, and what it is instead of what was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Refused {
    pub path: PathBuf,
    pub message: String,
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for Refused {}

type Result<T> = std::result::Result<T, Refused>;

/// Refuses `path`, for the reason `format!` gives.
macro_rules! bail {
    ($path:expr, $($message:tt)+) => {
        return Err(Refused {
            path: $path.to_path_buf(),
            message: format!($($message)+),
        })
    };
}

/// Largest text a command reads whole: a scenario, a hierarchy configuration, a summary, a
/// shard's record (the project's largest is under a megabyte).
pub(crate) const MAX_TEXT_BYTES: u64 = 64 << 20;
/// Largest data file: demonstrations as CSV, a trained hierarchy, a MuJoCo model.
pub(crate) const MAX_DATA_BYTES: u64 = 4 << 30;

/// Checks that `path` is a regular file of at most `max` bytes (links followed); returns
/// its size. `what` names it in errors (`the model`, `--demos`).
pub(crate) fn check_file(path: &Path, what: &str, max: u64) -> Result<u64> {
    let meta = metadata(path, what)?;
    if !meta.is_file() {
        bail!(path, "{what} is {}, not a regular file", kind(&meta));
    }
    if meta.len() > max {
        bail!(
            path,
            "{what} is {} bytes, more than the {max} it may have",
            meta.len()
        );
    }
    Ok(meta.len())
}

/// The text of the regular file `path`, of at most `max` bytes.
pub(crate) fn read_text(path: &Path, what: &str, max: u64) -> Result<String> {
    check_file(path, what, max)?;
    let mut text = String::new();
    let read = fs::File::open(path)
        // The file may have grown since it was checked: read no more than the limit.
        .and_then(|f| f.take(max + 1).read_to_string(&mut text));
    match read {
        Ok(n) if n as u64 > max => bail!(path, "{what} is more than the {max} bytes it may have"),
        Ok(_) => Ok(text),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            bail!(path, "{what} is not UTF-8 text")
        }
        Err(e) => bail!(path, "cannot read {what}: {e}"),
    }
}

/// The bytes of the regular file `path`, of at most `max` bytes.
pub(crate) fn read_bytes(path: &Path, what: &str, max: u64) -> Result<Vec<u8>> {
    check_file(path, what, max)?;
    let mut bytes = Vec::new();
    match fs::File::open(path).and_then(|f| f.take(max + 1).read_to_end(&mut bytes)) {
        Ok(n) if n as u64 > max => bail!(path, "{what} is more than the {max} bytes it may have"),
        Ok(_) => Ok(bytes),
        Err(e) => bail!(path, "cannot read {what}: {e}"),
    }
}

fn metadata(path: &Path, what: &str) -> Result<fs::Metadata> {
    fs::metadata(path).or_else(|e| {
        // ELOOP: following the links never reaches a file.
        if e.raw_os_error() == Some(40) {
            bail!(
                path,
                "{what} is a symbolic link that leads back to itself (a loop)"
            );
        }
        if e.kind() == std::io::ErrorKind::NotFound {
            if fs::symlink_metadata(path).is_ok() {
                bail!(
                    path,
                    "{what} is a symbolic link to nothing (its target does not exist)"
                );
            }
            bail!(path, "{what}: no such file or folder");
        }
        bail!(path, "cannot read {what}: {e}")
    })
}

/// What a path that is not a regular file is, in words.
fn kind(meta: &fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a named pipe (FIFO)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn what_is_not_a_file_is_named_before_it_is_opened() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("s.toml");
        fs::write(&file, "seed = 1\n").unwrap();
        assert_eq!(read_text(&file, "the scenario", 100).unwrap(), "seed = 1\n");
        let err = read_text(&file, "the scenario", 4).unwrap_err().to_string();
        assert!(err.contains("more than the 4"), "{err}");

        let fifo = tmp.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Opened, a named pipe would block this test for ever.
            let err = read_text(&fifo, "the model", 100).unwrap_err().to_string();
            assert!(err.contains("a named pipe (FIFO)"), "{err}");
        }
        let err = check_file(Path::new("/dev/null"), "--demos", 100).unwrap_err();
        assert!(err.to_string().contains("a character device"), "{err}");
        let err = check_file(tmp.path(), "the model", 100).unwrap_err();
        assert!(err.to_string().contains("a folder"), "{err}");

        let a = tmp.path().join("a");
        let b = tmp.path().join("b");
        std::os::unix::fs::symlink(&b, &a).unwrap();
        std::os::unix::fs::symlink(&a, &b).unwrap();
        let err = check_file(&a, "the model", 100).unwrap_err();
        assert!(err.to_string().contains("loop"), "{err}");
        let dangling = tmp.path().join("dangling");
        std::os::unix::fs::symlink(tmp.path().join("gone"), &dangling).unwrap();
        let err = check_file(&dangling, "the model", 100).unwrap_err();
        assert!(err.to_string().contains("link to nothing"), "{err}");
        let err = check_file(&tmp.path().join("gone"), "the model", 100).unwrap_err();
        assert!(err.to_string().contains("no such file"), "{err}");
    }
}
