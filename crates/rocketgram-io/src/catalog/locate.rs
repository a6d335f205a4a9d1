//! Where the catalogue is: a folder given, else `$ROCKETGRAM_CATALOG`, else `./catalog`.
//! The command line's `--catalog` and Python's `Catalog.open(path)` give the folder; both
//! find the catalogue through [`locate`].

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::parsed::FileFormat;

/// The environment variable naming the catalogue folder.
pub const CATALOG_ENV: &str = "ROCKETGRAM_CATALOG";

/// The catalogue folder looked for in the working directory when nothing else is given.
pub const DEFAULT_CATALOG_DIR: &str = "catalog";

/// How the catalogue folder was chosen (named in errors).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CatalogChoice {
    /// Given by the caller (`--catalog DIR`, `Catalog.open(path)`).
    Given,
    /// Named by `$ROCKETGRAM_CATALOG`.
    Environment,
    /// `./catalog`, as nothing else was given.
    Default,
}

impl std::fmt::Display for CatalogChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Given => "the folder given",
            Self::Environment => concat!("named by $", "ROCKETGRAM_CATALOG"),
            Self::Default => concat!(
                "the default, as no folder is given and $",
                "ROCKETGRAM_CATALOG is not set"
            ),
        })
    }
}

/// Finds the catalogue folder: `explicit` if given, else [`CATALOG_ENV`] of this process,
/// else [`DEFAULT_CATALOG_DIR`] in the working directory (see [`locate_catalog`]).
///
/// # Errors
/// As [`locate_catalog`]; [`Error::Io`] if the working directory cannot be read.
pub fn locate(explicit: Option<&Path>) -> Result<PathBuf> {
    let cwd = std::env::current_dir().map_err(|source| Error::Io {
        path: PathBuf::from("."),
        source,
    })?;
    let env = std::env::var_os(CATALOG_ENV);
    locate_catalog(explicit, env.as_deref(), &cwd)
}

/// Finds the catalogue folder.
///
/// `explicit` wins, else `env` (`$ROCKETGRAM_CATALOG`, ignored when empty), else `catalog/` in
/// `cwd`. A folder given explicitly or by the environment is used or is an error: it is never
/// silently replaced by the default. Relative paths are taken from `cwd`. Tested by
/// `empty_folder_is_no_catalog_and_locate_prefers_the_option` (`tests/it/catalog.rs`).
///
/// # Errors
/// [`Error::Io`] (not found) naming a given folder that does not exist; [`Error::NoCatalog`]
/// naming the folder and how it was chosen when it holds no `.eng` / `.rse` files.
pub fn locate_catalog(explicit: Option<&Path>, env: Option<&OsStr>, cwd: &Path) -> Result<PathBuf> {
    let (dir, chosen_by) = match (explicit, env.filter(|e| !e.is_empty())) {
        (Some(dir), _) => (cwd.join(dir), CatalogChoice::Given),
        (None, Some(dir)) => (cwd.join(dir), CatalogChoice::Environment),
        (None, None) => (cwd.join(DEFAULT_CATALOG_DIR), CatalogChoice::Default),
    };
    if chosen_by != CatalogChoice::Default && !dir.is_dir() {
        return Err(Error::Io {
            path: dir,
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("no such catalogue folder ({chosen_by})"),
            ),
        });
    }
    if has_motor_files(&dir) {
        Ok(dir)
    } else {
        Err(Error::NoCatalog {
            dir,
            chosen_by: Some(chosen_by),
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
