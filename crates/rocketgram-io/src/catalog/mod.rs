//! A catalogue directory tree, loaded and indexed.
//!
//! The layout is ThrustCurve.org's: one folder per manufacturer holding `.eng` / `.rse` files
//! named `<commonName>_<simfileId>.<ext>`, plus the metadata files of [`crate::metadata`] at the
//! top. [`Catalog::open`] parses every motor file (in parallel), groups the curves into motors and
//! indexes them; [`locate`] finds the folder: the one given, else `$ROCKETGRAM_CATALOG`, else
//! `./catalog`.
//!
//! Grouping: with `simfile_to_motor.json` a file belongs to the ThrustCurve motor id its simfile
//! id maps to, and `motors_metadata.json` names the motor. A file the metadata does not know is
//! grouped by what it says itself: its manufacturer folder plus its in-file name (normalised:
//! upper case, without `-`, `_` and blanks).

mod index;
mod locate;
mod motor;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{Error, Result, SkipReason};
use crate::lookup::{norm_manufacturer, norm_name};
use crate::metadata::{
    self, ManufacturerMeta, ManufacturersFile, MotorMeta, MotorsFile, SimfileMeta, SimfilesFile,
};
use crate::motor_file::read_motor_file;
use crate::parsed::{FileFormat, MotorFile, WarningKind};

pub use index::{DIAMETER_TOLERANCE_MM, Filter};
pub use locate::{
    CATALOG_ENV, CatalogChoice, DEFAULT_CATALOG_DIR, has_motor_files, locate, locate_catalog,
};
pub use motor::{CatalogCurve, CatalogMotor, IMPULSE_MISMATCH_FRACTION};

use index::Index;

/// A file that could not be used, with the reason.
#[derive(Debug)]
pub struct Rejected {
    /// The file.
    pub path: PathBuf,
    /// Why it was rejected (names the file, line and field).
    pub error: Error,
}

/// Counts of a load, for `rocketgram catalog check`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct LoadStats {
    /// `.eng` / `.rse` files found.
    pub motor_files: usize,
    /// Motor files parsed and in the catalogue.
    pub loaded: usize,
    /// Motor files rejected.
    pub rejected_motor_files: usize,
    /// Entries of the walk not read at all: links, motor-named entries that are not regular
    /// files, unreadable subfolders (each is in [`Catalog::rejected`] with its reason).
    pub skipped_entries: usize,
    /// Metadata JSON files present but unusable (the load went on without them).
    pub rejected_metadata_files: usize,
    /// Motors formed.
    pub motors: usize,
    /// Motors described by `motors_metadata.json`; the rest are known from their files only.
    pub motors_with_metadata: usize,
    /// Warnings of the parsers, by kind (sorted by kind name).
    pub file_warnings: Vec<(WarningKind, usize)>,
    /// Warnings the catalogue added (curve vs metadata), by kind.
    pub catalog_warnings: Vec<(WarningKind, usize)>,
}

/// A loaded, indexed catalogue. Motors are ordered by manufacturer, impulse class, total
/// impulse, designation.
#[derive(Debug)]
pub struct Catalog {
    root: PathBuf,
    motors: Vec<CatalogMotor>,
    rejected: Vec<Rejected>,
    motor_files: usize,
    skipped_entries: usize,
    rejected_metadata_files: usize,
    index: Index,
}

/// One parsed file before grouping.
struct LoadedFile {
    folder: String,
    simfile_id: Option<String>,
    /// The `<commonName>` part of the file name.
    file_common_name: Option<String>,
    file: MotorFile,
}

/// What a motor's curves are grouped by.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
enum GroupKey {
    /// A ThrustCurve motor id from `simfile_to_motor.json`.
    MotorId(String),
    /// No metadata: manufacturer (folder, else in-file token) and in-file name, normalised.
    Files { manufacturer: String, name: String },
}

/// The metadata of a catalogue folder; each part empty when its file is absent or unusable.
#[derive(Default)]
struct Metadata {
    motors: BTreeMap<String, MotorMeta>,
    simfiles: SimfilesFile,
    manufacturers: Vec<ManufacturerMeta>,
}

impl Catalog {
    /// Loads the catalogue below `dir`.
    ///
    /// Every `.eng` / `.rse` file is either loaded or listed in [`Catalog::rejected`]; a bad file
    /// never stops the load. A malformed metadata file is rejected the same way and the load goes
    /// on as if it were absent.
    ///
    /// # Errors
    /// [`Error::Io`] if `dir` cannot be read, [`Error::NoCatalog`] if it holds no motor files.
    pub fn open(dir: &Path) -> Result<Self> {
        Self::open_with(dir, read_motor_file)
    }

    /// [`Catalog::open`] with another file reader (tests use a double).
    pub(crate) fn open_with<F>(dir: &Path, read: F) -> Result<Self>
    where
        F: Fn(&Path) -> Result<MotorFile> + Sync,
    {
        let mut rejected = Vec::new();
        let paths = collect_motor_files(dir, &mut rejected)?;
        let skipped_entries = rejected.len();
        if paths.is_empty() {
            return Err(Error::NoCatalog {
                dir: dir.to_owned(),
                chosen_by: None,
            });
        }
        let (meta, bad_meta) = read_metadata(dir);
        let rejected_metadata_files = bad_meta.len();
        let motor_files = paths.len();

        let results: Vec<(PathBuf, String, Result<MotorFile>)> = paths
            .into_par_iter()
            .map(|(path, folder)| {
                let parsed = read(&path);
                (path, folder, parsed)
            })
            .collect();

        let mut groups: BTreeMap<GroupKey, Vec<LoadedFile>> = BTreeMap::new();
        for (path, folder, parsed) in results {
            match parsed {
                Ok(file) => {
                    let (file_common_name, simfile_id) = split_file_name(&path);
                    let loaded = LoadedFile {
                        folder,
                        simfile_id,
                        file_common_name,
                        file,
                    };
                    groups
                        .entry(group_key(&loaded, &meta.simfiles))
                        .or_default()
                        .push(loaded);
                }
                Err(error) => rejected.push(Rejected { path, error }),
            }
        }
        rejected.extend(bad_meta);

        let manufacturers: HashMap<String, &ManufacturerMeta> = meta
            .manufacturers
            .iter()
            .map(|m| (norm_manufacturer(&m.name), m))
            .collect();
        let mut motors: Vec<CatalogMotor> = groups
            .into_iter()
            .filter_map(|(key, files)| {
                let (motor_id, motor_meta) = match &key {
                    GroupKey::MotorId(id) => (Some(id.clone()), meta.motors.get(id)),
                    GroupKey::Files { .. } => (None, None),
                };
                motor::build_motor(motor_id, motor_meta, files, &meta.simfiles, &manufacturers)
            })
            .collect();
        motors.sort_by(|a, b| {
            a.manufacturer
                .to_lowercase()
                .cmp(&b.manufacturer.to_lowercase())
                .then(a.impulse_class.cmp(&b.impulse_class))
                .then(
                    a.selected()
                        .total_impulse_ns
                        .total_cmp(&b.selected().total_impulse_ns),
                )
                .then_with(|| a.designation.cmp(&b.designation))
                .then_with(|| a.motor_id.cmp(&b.motor_id))
        });
        let index = Index::build(&motors);
        Ok(Self {
            root: dir.to_owned(),
            motors,
            rejected,
            motor_files,
            skipped_entries,
            rejected_metadata_files,
            index,
        })
    }

    /// The folder it was loaded from.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// All motors.
    #[must_use]
    pub fn motors(&self) -> &[CatalogMotor] {
        &self.motors
    }

    /// Files that could not be used.
    #[must_use]
    pub fn rejected(&self) -> &[Rejected] {
        &self.rejected
    }

    /// Counts of this load.
    #[must_use]
    pub fn stats(&self) -> LoadStats {
        let mut file_warnings: HashMap<WarningKind, usize> = HashMap::new();
        let mut catalog_warnings: HashMap<WarningKind, usize> = HashMap::new();
        let mut loaded = 0;
        for curve in self.motors.iter().flat_map(CatalogMotor::curves) {
            loaded += 1;
            for w in &curve.file.warnings {
                *file_warnings.entry(w.kind).or_default() += 1;
            }
            for w in &curve.catalog_warnings {
                *catalog_warnings.entry(w.kind).or_default() += 1;
            }
        }
        let sorted = |m: HashMap<WarningKind, usize>| {
            let mut v: Vec<_> = m.into_iter().collect();
            v.sort_by_key(|(k, _)| format!("{k:?}"));
            v
        };
        LoadStats {
            motor_files: self.motor_files,
            loaded,
            rejected_motor_files: self.motor_files - loaded,
            skipped_entries: self.skipped_entries,
            rejected_metadata_files: self.rejected_metadata_files,
            motors: self.motors.len(),
            motors_with_metadata: self.motors.iter().filter(|m| m.metadata.is_some()).count(),
            file_warnings: sorted(file_warnings),
            catalog_warnings: sorted(catalog_warnings),
        }
    }
}

/// All `.eng` / `.rse` files below `root` (sorted), each with its manufacturer folder (the first
/// path component below `root`; empty for files directly in `root`). Hidden entries are skipped;
/// unreadable subfolders are reported in `rejected`, and so are symbolic links (never followed:
/// the walk cannot loop, count a file twice or leave `root`) and motor-named entries that are
/// not regular files (a FIFO would block the load, a device never end it); test
/// `catalog::non_regular_files_and_links_are_skipped_and_large_files_capped`.
fn collect_motor_files(
    root: &Path,
    rejected: &mut Vec<Rejected>,
) -> Result<Vec<(PathBuf, String)>> {
    const MAX_DEPTH: usize = 8;
    let mut found = Vec::new();
    let mut stack: Vec<(PathBuf, String, usize)> = vec![(root.to_owned(), String::new(), 0)];
    let skip = |path: PathBuf, reason| Rejected {
        path: path.clone(),
        error: Error::Skipped { path, reason },
    };
    while let Some((dir, folder, depth)) = stack.pop() {
        let entries = match std::fs::read_dir(&dir) {
            Ok(e) => e,
            Err(source) if depth == 0 => return Err(Error::Io { path: dir, source }),
            Err(source) => {
                rejected.push(Rejected {
                    path: dir.clone(),
                    error: Error::Io { path: dir, source },
                });
                continue;
            }
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            let path = entry.path();
            // The entry's own type: a link is not followed.
            let Ok(file_type) = entry.file_type() else {
                continue;
            };
            let motor_file = FileFormat::from_path(&path).is_some();
            if file_type.is_symlink() {
                let to_folder = std::fs::metadata(&path).is_ok_and(|m| m.is_dir());
                if motor_file || to_folder {
                    rejected.push(skip(path, SkipReason::Link));
                }
            } else if file_type.is_dir() {
                if depth < MAX_DEPTH {
                    let sub = if depth == 0 { name } else { folder.clone() };
                    stack.push((path, sub, depth + 1));
                }
            } else if motor_file && file_type.is_file() {
                found.push((path, folder.clone()));
            } else if motor_file {
                rejected.push(skip(path, SkipReason::not_regular(&file_type)));
            }
        }
    }
    found.sort();
    rejected.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(found)
}

/// Reads the three metadata files; unusable ones are returned as rejected.
fn read_metadata(dir: &Path) -> (Metadata, Vec<Rejected>) {
    fn get<T: serde::de::DeserializeOwned + Default>(
        dir: &Path,
        name: &str,
        bad: &mut Vec<Rejected>,
    ) -> T {
        let path = dir.join(name);
        match metadata::read_json_if_present::<T>(&path) {
            Ok(value) => value.unwrap_or_default(),
            Err(error) => {
                bad.push(Rejected { path, error });
                T::default()
            }
        }
    }
    let mut bad = Vec::new();
    let meta = Metadata {
        motors: get::<MotorsFile>(dir, metadata::MOTORS_FILE, &mut bad).motors,
        simfiles: get::<SimfilesFile>(dir, metadata::SIMFILES_FILE, &mut bad),
        manufacturers: get::<ManufacturersFile>(dir, metadata::MANUFACTURERS_FILE, &mut bad)
            .manufacturers,
    };
    (meta, bad)
}

/// `<commonName>_<simfileId>.<ext>` → (common name, simfile id); `(None, None)` for other names.
fn split_file_name(path: &Path) -> (Option<String>, Option<String>) {
    let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
        return (None, None);
    };
    match stem.rsplit_once('_') {
        Some((name, id))
            if !name.is_empty() && !id.is_empty() && id.bytes().all(|b| b.is_ascii_hexdigit()) =>
        {
            (Some(name.to_owned()), Some(id.to_owned()))
        }
        _ => (None, None),
    }
}

fn group_key(file: &LoadedFile, simfiles: &BTreeMap<String, SimfileMeta>) -> GroupKey {
    if let Some(sim) = file.simfile_id.as_ref().and_then(|id| simfiles.get(id)) {
        return GroupKey::MotorId(sim.motor_id.clone());
    }
    let manufacturer = if file.folder.is_empty() {
        &file.file.manufacturer
    } else {
        &file.folder
    };
    GroupKey::Files {
        manufacturer: norm_manufacturer(manufacturer),
        name: norm_name(&file.file.name),
    }
}

#[cfg(test)]
mod tests;
