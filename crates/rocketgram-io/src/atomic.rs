//! Writing files atomically: a temporary file in the same directory, then a rename, so that an
//! interrupted run never leaves a half-written file under the final name.
//!
//! Rules of every atomic write (tests `atomic_writes_refuse_non_regular_targets` and
//! `atomic_writes_get_the_umask_mode` in `tests/it/results.rs`):
//! - The target is a new name or a regular file, which is replaced. Anything else there (a
//!   symbolic link, a FIFO, a device, a folder) is refused with [`Error::NotRegularTarget`]
//!   before anything is written and checked again before the rename: a device is never
//!   replaced, and a link is not followed out of the folder named.
//! - The new file gets the mode a new file gets (`0666` less the umask), not the temporary
//!   file's `0600`, so a shared catalogue or results folder stays readable by others.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Writes `bytes` to `path` atomically, creating parent directories as needed.
///
/// # Errors
/// [`Error::Io`] naming `path` if any step fails; `path` is then unchanged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    with_atomic_writer(path, |w| w.write_all(bytes))
}

/// Runs `write` on a temporary file beside `path` and renames it onto `path` when `write`
/// succeeded; on failure the temporary file is removed and `path` is unchanged.
///
/// # Errors
/// [`Error::Io`] naming `path` if creating, writing, syncing or renaming fails.
pub fn with_atomic_writer<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> std::io::Result<()>,
{
    let io_err = |source| Error::Io {
        path: path.to_owned(),
        source,
    };
    let mut tmp = temp_file_beside(path)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut w).map_err(io_err)?;
        w.flush().map_err(io_err)?;
    }
    tmp.as_file().sync_all().map_err(io_err)?;
    persist(tmp.into_temp_path(), path)
}

/// Refuses a target that exists and is not a regular file.
///
/// # Errors
/// [`Error::NotRegularTarget`] naming what is there; [`Error::Io`] if it cannot be examined.
pub fn check_target(path: &Path) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) => Err(Error::NotRegularTarget {
            path: path.to_owned(),
            found: crate::error::SkipReason::not_regular(&m.file_type()),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(Error::Io {
            path: path.to_owned(),
            source,
        }),
    }
}

/// Renames the finished temporary file onto `path`, after checking the target again.
///
/// # Errors
/// [`Error::NotRegularTarget`] or [`Error::Io`] naming `path`; the temporary file is removed.
pub fn persist(temp: tempfile::TempPath, path: &Path) -> Result<()> {
    check_target(path)?;
    temp.persist(path).map_err(|e| Error::Io {
        path: path.to_owned(),
        source: e.error,
    })
}

/// A new temporary file in the directory of `path` (created if needed), so that renaming it
/// onto `path` is atomic; it is removed when dropped unless persisted. It is created with mode
/// `0666` less the umask (the kernel applies the umask), the mode it keeps after the rename.
///
/// # Errors
/// [`Error::NotRegularTarget`] if `path` is there and not a regular file; [`Error::Io`] naming
/// `path` if the directory or the file cannot be created.
pub fn temp_file_beside(path: &Path) -> Result<tempfile::NamedTempFile> {
    check_target(path)?;
    let io_err = |source| Error::Io {
        path: path.to_owned(),
        source,
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(io_err)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".rocketgram-").suffix(".part");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir).map_err(io_err)
}

/// A claim on an output path for the length of a run: the file `<path>.lock` beside it, made
/// with `create_new` and holding the process id, removed when the claim is dropped. A second
/// run on the same path while the first is going is refused with [`Error::Locked`] instead of
/// both finishing and the last rename silently winning. A lock left by a process that no
/// longer runs (killed) is taken over where that can be told (Linux: `/proc/<pid>`); elsewhere
/// the message says to remove it (test `a_second_run_on_the_same_output_is_refused`).
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// The lock file of `path`.
    #[must_use]
    pub fn lock_path(path: &Path) -> PathBuf {
        let mut name = path.file_name().unwrap_or_default().to_owned();
        name.push(".lock");
        path.with_file_name(name)
    }

    /// Claims `path`.
    ///
    /// # Errors
    /// [`Error::Locked`] if another running process holds it; [`Error::Io`] if the lock file
    /// cannot be written.
    pub fn acquire(path: &Path) -> Result<Self> {
        let lock = Self::lock_path(path);
        let io_err = |source| Error::Io {
            path: lock.clone(),
            source,
        };
        // The folder may be new (the temporary file beside `path` is made after the lock).
        if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io_err)?;
        }
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id()).map_err(io_err)?;
                    return Ok(Self { path: lock });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&lock)
                        .ok()
                        .and_then(|t| t.trim().parse::<u32>().ok());
                    if holder.is_some_and(is_gone) {
                        // Left by a run that was killed: take it over.
                        std::fs::remove_file(&lock).map_err(io_err)?;
                        continue;
                    }
                    return Err(Error::Locked {
                        path: path.to_owned(),
                        lock,
                        pid: holder,
                    });
                }
                Err(e) => return Err(io_err(e)),
            }
        }
        Err(Error::Locked {
            path: path.to_owned(),
            lock,
            pid: None,
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Nothing to do about a failure here: the next run reports the lock file.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` certainly no longer runs (Linux: no `/proc/<pid>`; elsewhere never
/// certain).
fn is_gone(pid: u32) -> bool {
    cfg!(target_os = "linux")
        && Path::new("/proc/self").exists()
        && !Path::new(&format!("/proc/{pid}")).exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/x.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(p.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        let r = with_atomic_writer(&p, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(r.is_err());
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
