//! Where the catalogue is: `--catalog DIR`, else `$ROCKETGRAM_CATALOG`, else `./catalog`.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::parsed::FileFormat;

/// The environment variable naming the catalogue folder.
pub const CATALOG_ENV: &str = "ROCKETGRAM_CATALOG";

/// The catalogue folder looked for in the working directory when nothing else is given.
pub const DEFAULT_CATALOG_DIR: &str = "catalog";

/// Finds the catalogue folder.
///
/// `explicit` (the `--catalog` option) wins, else `env` (`$ROCKETGRAM_CATALOG`, ignored when
/// empty), else `catalog/` in `cwd`. A folder given explicitly or by the environment is used or
/// is an error: it is never silently replaced by the default. Relative paths are taken from `cwd`.
///
/// # Errors
/// [`Error::Io`] naming a given folder that does not exist; [`Error::NoCatalog`] naming the
/// folder (and what chose it) when it holds no `.eng` / `.rse` files.
pub fn locate_catalog(explicit: Option<&Path>, env: Option<&OsStr>, cwd: &Path) -> Result<PathBuf> {
    if let Some(dir) = explicit {
        return given(cwd.join(dir), "--catalog");
    }
    if let Some(dir) = env.filter(|e| !e.is_empty()) {
        return given(cwd.join(dir), concat!("$", "ROCKETGRAM_CATALOG"));
    }
    let dir = cwd.join(DEFAULT_CATALOG_DIR);
    if has_motor_files(&dir) {
        Ok(dir)
    } else {
        Err(Error::NoCatalog {
            searched: format!(
                "{} (the default; neither --catalog nor ${CATALOG_ENV} is set)",
                dir.display()
            ),
        })
    }
}

fn given(dir: PathBuf, by: &str) -> Result<PathBuf> {
    if !dir.is_dir() {
        return Err(Error::Io {
            path: dir,
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("catalogue folder given by {by} does not exist"),
            ),
        });
    }
    if has_motor_files(&dir) {
        Ok(dir)
    } else {
        Err(Error::NoCatalog {
            searched: format!("{} (given by {by})", dir.display()),
        })
    }
}

/// Whether any `.eng` / `.rse` file lies in `dir` or its subfolders (stops at the first).
#[must_use]
pub fn has_motor_files(dir: &Path) -> bool {
    fn walk(dir: &Path, depth: usize) -> bool {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return false;
        };
        entries.flatten().any(|e| {
            let path = e.path();
            if e.file_name().to_string_lossy().starts_with('.') {
                false
            } else if path.is_dir() {
                depth < 8 && walk(&path, depth + 1)
            } else {
                FileFormat::from_path(&path).is_some()
            }
        })
    }
    walk(dir, 0)
}
