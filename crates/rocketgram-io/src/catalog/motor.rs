//! One motor of the catalogue with all its curves, and the choice of the curve that is used.

use std::cmp::Ordering;
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

use rocketgram_core::{Delays, ImpulseClass, Motor};
use serde::Serialize;

use super::LoadedFile;
use crate::delays::parse_delays;
use crate::lookup::{MotorNames, made_by, norm_manufacturer};
use crate::metadata::{DataSource, ManufacturerMeta, MotorMeta, SimfileMeta};
use crate::parsed::{FileFormat, MotorFile, Warning, WarningKind};

/// Relative difference between a curve's total impulse and the metadata `totImpulseNs` above
/// which the catalogue warns ([`WarningKind::ImpulseMismatch`]).
pub const IMPULSE_MISMATCH_FRACTION: f64 = 0.10;

/// One data file of a motor with the values derived from its curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CatalogCurve {
    /// ThrustCurve simfile id (from the file name), when the name has one.
    pub simfile_id: Option<String>,
    /// Where the numbers come from (`simfile_to_motor.json`; `Unknown` without it).
    pub source: DataSource,
    /// RASP or RockSim.
    pub format: FileFormat,
    /// The file.
    pub path: PathBuf,
    /// Whether this is the motor's selected curve (see [`CatalogMotor`]).
    pub selected: bool,
    /// Total impulse of the curve, N s.
    pub total_impulse_ns: f64,
    /// Burn time (last point), s.
    pub burn_time_s: f64,
    /// Average thrust `I_tot / t_B`, N.
    pub average_thrust_n: f64,
    /// Peak thrust, N.
    pub peak_thrust_n: f64,
    /// Impulse class of the curve's own total impulse.
    pub impulse_class: ImpulseClass,
    /// Warnings the catalogue adds (the parser's own are in `file.warnings`).
    pub catalog_warnings: Vec<Warning>,
    /// The parsed file.
    pub file: MotorFile,
}

impl CatalogCurve {
    fn new(loaded: LoadedFile, sim: Option<&SimfileMeta>, meta: Option<&MotorMeta>) -> Self {
        let curve = &loaded.file.curve;
        let total_impulse_ns = curve.total_impulse_ns();
        let mut catalog_warnings = Vec::new();
        if let Some(m) = meta.filter(|m| m.tot_impulse_ns.is_finite() && m.tot_impulse_ns > 0.0) {
            let diff = total_impulse_ns / m.tot_impulse_ns - 1.0;
            if diff.abs() > IMPULSE_MISMATCH_FRACTION {
                catalog_warnings.push(Warning {
                    kind: WarningKind::ImpulseMismatch,
                    message: format!(
                        "curve total impulse {total_impulse_ns:.2} N s differs by {:+.1} % from \
                         the metadata totImpulseNs {} N s of {}",
                        100.0 * diff,
                        m.tot_impulse_ns,
                        m.designation
                    ),
                });
            }
        }
        Self {
            simfile_id: loaded.simfile_id,
            source: sim.map_or(DataSource::Unknown, |s| s.source),
            format: loaded.file.format,
            path: loaded.file.path.clone(),
            selected: false,
            total_impulse_ns,
            burn_time_s: curve.burn_time_s(),
            average_thrust_n: curve.average_thrust_n(),
            peak_thrust_n: curve.peak_thrust_n(),
            impulse_class: curve.impulse_class(),
            catalog_warnings,
            file: loaded.file,
        }
    }

    /// The parser's warnings followed by the catalogue's.
    pub fn warnings(&self) -> impl Iterator<Item = &Warning> {
        self.file.warnings.iter().chain(&self.catalog_warnings)
    }

    /// The selection order: smaller is preferred.
    fn preference(&self, other: &Self) -> Ordering {
        let format_rank = |f: FileFormat| match f {
            FileFormat::RockSim => 0,
            FileFormat::Rasp => 1,
        };
        self.source
            .cmp(&other.source)
            .then(format_rank(self.format).cmp(&format_rank(other.format)))
            .then_with(|| match (&self.simfile_id, &other.simfile_id) {
                (Some(a), Some(b)) => a.cmp(b),
                (Some(_), None) => Ordering::Less,
                (None, Some(_)) => Ordering::Greater,
                (None, None) => Ordering::Equal,
            })
            .then_with(|| self.path.cmp(&other.path))
    }
}

/// A motor: its description (from `motors_metadata.json`, else from its files) and every data
/// file of it.
///
/// **Selected curve.** Of several data files one is used for flights ([`CatalogMotor::selected`],
/// [`CatalogMotor::to_motor`]). The rule, in order:
/// 1. certified data before manufacturer data before user data before unknown source
///    (`simfile_to_motor.json` `source`);
/// 2. among equals the RockSim file (it carries a propellant mass curve);
/// 3. then the smaller simfile id (older upload; a file without id last), then the path.
///
/// [`CatalogMotor::curves`] are in this order, so the first one is the selected one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CatalogMotor {
    /// ThrustCurve motor id, when the metadata maps the files to one.
    pub motor_id: Option<String>,
    /// Manufacturer name for display (metadata, else `manufacturers.json` by folder, else the
    /// folder name).
    pub manufacturer: String,
    /// Manufacturer abbreviation (metadata or `manufacturers.json`, else the in-file token).
    pub manufacturer_abbrev: String,
    /// The folder the files are in (may be spelt differently from `manufacturer`).
    pub folder: String,
    /// Designation, e.g. `J350W` (metadata, else the selected file's in-file name).
    pub designation: String,
    /// Common name, e.g. `J350` (metadata, else the file name's `<commonName>` part).
    pub common_name: String,
    /// Impulse class: from the common name, else the designation, else the metadata
    /// `impulseClass` (which says `A` for `1/2A`), else the selected curve.
    pub impulse_class: ImpulseClass,
    /// Diameter, mm (metadata, else the selected file).
    pub diameter_mm: f64,
    /// Length, mm (metadata, else the selected file).
    pub length_mm: f64,
    /// `reload`, `SU`, `hybrid` (metadata only).
    pub motor_type: Option<String>,
    /// The delay string the delays come from (metadata `delays`, else the selected file's).
    pub delays_raw: String,
    /// Delays sold.
    pub delays: Delays,
    /// The metadata entry, when there is one.
    pub metadata: Option<MotorMeta>,
    /// All curves, the selected one first (never empty).
    curves: Vec<CatalogCurve>,
}

impl CatalogMotor {
    /// All curves, in selection order (see the type's documentation).
    #[must_use]
    pub fn curves(&self) -> &[CatalogCurve] {
        &self.curves
    }

    /// The curve used for flights (the first of [`CatalogMotor::curves`]).
    #[must_use]
    pub fn selected(&self) -> &CatalogCurve {
        // Invariant: `build_motor` never makes a motor without curves.
        &self.curves[0]
    }

    /// The core's motor: curve, mass curve and masses (propellant, loaded) from the selected
    /// file's header, because they belong to that curve (metadata masses are missing for some
    /// motors and describe another measurement); designation, manufacturer, diameter, length and
    /// delays from this catalogue entry (metadata wins, it corrects wrong file headers).
    #[must_use]
    pub fn to_motor(&self) -> Motor {
        let file = &self.selected().file;
        let mut motor = file.to_motor(&self.designation, &self.manufacturer);
        motor.diameter_m = self.diameter_mm * 1e-3;
        motor.length_m = self.length_mm * 1e-3;
        motor.delays = self.delays.clone();
        motor
    }

    /// Whether `query` names this motor's manufacturer (name, abbreviation or folder; case,
    /// punctuation and blanks ignored).
    #[must_use]
    pub fn has_manufacturer(&self, query: &str) -> bool {
        made_by(self, query)
    }
}

impl MotorNames for CatalogMotor {
    fn designation(&self) -> &str {
        &self.designation
    }
    fn common_name(&self) -> &str {
        &self.common_name
    }
    fn manufacturer(&self) -> &str {
        &self.manufacturer
    }
    fn manufacturer_names(&self) -> Vec<&str> {
        vec![&self.manufacturer, &self.manufacturer_abbrev, &self.folder]
    }
}

/// Builds a motor from its files; `None` only when `files` is empty.
pub(super) fn build_motor(
    motor_id: Option<String>,
    meta: Option<&MotorMeta>,
    files: Vec<LoadedFile>,
    simfiles: &BTreeMap<String, SimfileMeta>,
    manufacturers: &HashMap<String, &ManufacturerMeta>,
) -> Option<CatalogMotor> {
    let folder = files.first()?.folder.clone();
    let file_common_name = files.iter().find_map(|f| f.file_common_name.clone());
    let mut curves: Vec<CatalogCurve> = files
        .into_iter()
        .map(|f| {
            let sim = f.simfile_id.as_ref().and_then(|id| simfiles.get(id));
            CatalogCurve::new(f, sim, meta)
        })
        .collect();
    curves.sort_by(CatalogCurve::preference);
    curves.first_mut()?.selected = true;
    let sel = &curves.first()?.file;

    let known_maker = manufacturers.get(&norm_manufacturer(if folder.is_empty() {
        &sel.manufacturer
    } else {
        &folder
    }));
    let (manufacturer, manufacturer_abbrev) = match (meta, known_maker) {
        (Some(m), _) => (m.manufacturer.clone(), m.manufacturer_abbrev.clone()),
        (None, Some(k)) => (k.name.clone(), k.abbrev.clone()),
        (None, None) if folder.is_empty() => (sel.manufacturer.clone(), sel.manufacturer.clone()),
        (None, None) => (folder.clone(), sel.manufacturer.clone()),
    };
    let designation = meta.map_or_else(|| sel.name.clone(), |m| m.designation.clone());
    let common_name = meta.map_or_else(
        || file_common_name.unwrap_or_else(|| derive_common_name(&designation)),
        |m| m.common_name.clone(),
    );
    let impulse_class = class_prefix(&common_name)
        .or_else(|| class_prefix(&designation))
        .or_else(|| meta.and_then(|m| m.impulse_class.parse().ok()))
        .unwrap_or_else(|| curves[0].impulse_class);
    let (delays_raw, delays) = match meta.and_then(|m| m.delays.as_deref()) {
        Some(raw) => (raw.to_owned(), parse_delays(raw)),
        None => (sel.delays_raw.clone(), sel.delays.clone()),
    };
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let diameter_mm = meta
        .map(|m| m.diameter)
        .filter(|&d| positive(d))
        .unwrap_or(sel.diameter_mm);
    let length_mm = meta
        .map(|m| m.length)
        .filter(|&l| positive(l))
        .unwrap_or(sel.length_mm);
    Some(CatalogMotor {
        motor_id,
        manufacturer,
        manufacturer_abbrev,
        folder,
        designation,
        common_name,
        impulse_class,
        diameter_mm,
        length_mm,
        motor_type: meta.map(|m| m.motor_type.clone()),
        delays_raw,
        delays,
        metadata: meta.cloned(),
        curves,
    })
}

/// The impulse class a name starts with: `1/8A`, `1/4A`, `1/2A`, or a letter followed by a
/// digit (`J350W` → J; `MicroMaxx` → none).
pub(crate) fn class_prefix(name: &str) -> Option<ImpulseClass> {
    let upper = name.trim().to_ascii_uppercase();
    for fraction in ["1/8A", "1/4A", "1/2A"] {
        if upper.starts_with(fraction) {
            return fraction.parse().ok();
        }
    }
    let bytes = upper.as_bytes();
    match bytes {
        [letter, digit, ..] if letter.is_ascii_uppercase() && digit.is_ascii_digit() => {
            upper[..1].parse().ok()
        }
        _ => None,
    }
}

/// `J350W` → `J350`, `1/2A3-4T` → `1/2A3`: the class and the average-thrust digits.
fn derive_common_name(designation: &str) -> String {
    let d = designation.trim();
    let class_len = if class_prefix(d).is_some() && d.starts_with("1/") {
        4
    } else if class_prefix(d).is_some() {
        1
    } else {
        return d.to_owned();
    };
    let digits = d[class_len..]
        .bytes()
        .take_while(u8::is_ascii_digit)
        .count();
    d[..class_len + digits].to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_prefixes() {
        let c = |s: &str| class_prefix(s).map(|c| c.to_string());
        assert_eq!(c("J350W").as_deref(), Some("J"));
        assert_eq!(c("1/2A3-4T").as_deref(), Some("1/2A"));
        assert_eq!(c("1/4a2").as_deref(), Some("1/4A"));
        assert_eq!(c("MicroMaxx"), None);
        assert_eq!(c("G"), None);
    }

    #[test]
    fn derived_common_names() {
        assert_eq!(derive_common_name("J350W"), "J350");
        assert_eq!(derive_common_name("C3.4T"), "C3");
        assert_eq!(derive_common_name("1/2A3-4T"), "1/2A3");
        assert_eq!(derive_common_name("HSM"), "HSM");
    }
}
