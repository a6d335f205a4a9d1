//! The real ThrustCurve.org catalogue, read in place (never copied into the repository):
//! `$ROCKETGRAM_CATALOG`, else `../shared/catalog/thrustcurve.org` beside the repository.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use rocketgram_core::Motor;
use rocketgram_io::catalog::Catalog;

/// Environment variable naming the catalogue folder.
pub const ENV: &str = "ROCKETGRAM_CATALOG";

/// A folder every copy of the catalogue has; its absence means the path is wrong.
pub const MARKER: &str = "AeroTech";

/// The impulse classes the class set spans, in order.
pub const CLASSES: &str = "ABCDEFGHIJKLMNO";

/// Motors per class in the class set ([`class_motors`]).
pub const PER_CLASS: usize = 4;

/// The catalogue folder: `$ROCKETGRAM_CATALOG`, else `../shared/catalog/thrustcurve.org`
/// beside the repository.
///
/// # Errors
/// When that folder has no `AeroTech` folder: the message names the path and the variable.
pub fn dir() -> Result<PathBuf, String> {
    let dir = std::env::var_os(ENV).map_or_else(
        || {
            // The folder that holds the repository (this crate is `<repo>/tests`).
            let beside = Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2);
            beside
                .unwrap_or(Path::new(".."))
                .join("shared/catalog/thrustcurve.org")
        },
        PathBuf::from,
    );
    if dir.join(MARKER).is_dir() {
        Ok(dir)
    } else {
        Err(format!(
            "the real ThrustCurve.org catalogue is not at {} (no {MARKER} folder); set {ENV} \
             to it",
            dir.display()
        ))
    }
}

/// [`dir`] for tests.
///
/// # Panics
/// With [`dir`]'s message when the catalogue is missing.
#[must_use]
pub fn shared_dir() -> PathBuf {
    dir().unwrap_or_else(|e| panic!("{e}"))
}

/// Opens the whole catalogue at [`dir`].
///
/// # Errors
/// A missing folder, or the catalogue's own error with the folder's path.
pub fn open() -> Result<Catalog, String> {
    let dir = dir()?;
    Catalog::open(&dir).map_err(|e| format!("cannot open the catalogue at {}: {e}", dir.display()))
}

/// The catalogue at [`dir`], opened once per process, for tests.
///
/// # Panics
/// With [`open`]'s message.
#[must_use]
pub fn shared() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| open().unwrap_or_else(|e| panic!("{e}")))
}

/// One motor of `cat` by designation and manufacturer, with its catalogue burn time in s
/// (metadata `burnTimeS`, else the selected curve's).
///
/// # Errors
/// When the catalogue has no such motor, or several.
pub fn motor(cat: &Catalog, manufacturer: &str, designation: &str) -> Result<(Motor, f64), String> {
    let m = cat
        .find_in(designation, Some(manufacturer))
        .map_err(|e| format!("motor {manufacturer} {designation}: {e}"))?;
    let motor = m.to_motor();
    let burn_s = m
        .metadata
        .as_ref()
        .map_or_else(|| motor.curve.burn_time_s(), |meta| meta.burn_time_s);
    Ok((motor, burn_s))
}

/// The class set: [`PER_CLASS`] motor files per impulse class A..O (fewer where a class has
/// fewer), spread evenly over the sorted list of every `.eng` and `.rse` file of the catalogue
/// that parses and validates with a loaded mass above its propellant; each file is its own
/// motor (several files of one motor can be chosen). Read once per process.
///
/// # Panics
/// When the catalogue is missing or a class has no usable file.
#[must_use]
pub fn class_motors() -> &'static [Motor] {
    static MOTORS: OnceLock<Vec<Motor>> = OnceLock::new();
    MOTORS.get_or_init(|| {
        let root = shared_dir();
        let read = |d: &Path| {
            std::fs::read_dir(d)
                .unwrap_or_else(|e| panic!("cannot list {}: {e}", d.display()))
                .filter_map(|e| e.ok().map(|e| e.path()))
        };
        let mut files: Vec<PathBuf> = read(&root)
            .filter(|p| p.is_dir())
            .flat_map(|d| read(&d).collect::<Vec<_>>())
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("eng" | "rse")))
            .collect();
        files.sort();
        let mut by_class: BTreeMap<char, Vec<Motor>> = BTreeMap::new();
        for path in files {
            let Ok(file) = rocketgram_io::read_motor_file(&path) else {
                continue;
            };
            let m = file.to_motor(&file.name, &file.manufacturer);
            if m.validate().is_err() || m.loaded_mass_kg <= m.propellant_mass_kg {
                continue;
            }
            let class = m.curve.impulse_class().to_string();
            if let Some(c) = class.chars().next().filter(|_| class.len() == 1) {
                by_class.entry(c).or_default().push(m);
            }
        }
        let mut out = Vec::new();
        for class in CLASSES.chars() {
            let list = by_class.get(&class).map_or(&[][..], |v| &v[..]);
            assert!(!list.is_empty(), "no catalogue motor of class {class}");
            let take = list.len().min(PER_CLASS);
            out.extend((0..take).map(|j| list[j * list.len() / take].clone()));
        }
        out
    })
}
