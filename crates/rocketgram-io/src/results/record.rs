//! The records of a results file: what one message holds ([`NomogramRecord`], [`FailureRecord`])
//! and the check that makes a record a valid message ([`NomogramRecord::encode`]).

use std::path::Path;

use rocketgram_core::nomogram::{
    FLAG_HIGH_MACH, FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF, LevelLine, MAX_CREDIBLE_MACH,
    MIN_THRUST_TO_WEIGHT, Nomogram, NomogramOptions,
};
use rocketgram_core::{Delays, FlightConfig, Motor, ThrustCurve};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::SCHEMA_VERSION;
use crate::catalog::CatalogMotor;
use crate::error::{Error, Result};
use crate::metadata::DataSource;
use crate::parsed::FileFormat;

/// One motor's nomogram with everything needed to trust and reproduce it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NomogramRecord {
    /// [`SCHEMA_VERSION`] of the writer.
    pub schema_version: u32,
    /// The motor and the provenance of its data.
    pub motor: MotorRecord,
    /// The launch site.
    pub site: SiteRecord,
    /// The flight model (level, gravity, density, drag shape, integration steps).
    pub flight_config: FlightConfig,
    /// What was asked for (grid, ranges, extra lines, delay tolerance).
    pub options: NomogramOptions,
    /// The ranges of the chart and of the surfaces.
    pub ranges: Ranges,
    /// What the bits of `nomogram.surfaces.flags` mean.
    pub flag_bits: FlagBits,
    /// Grid points with each flag set.
    pub flagged_points: FlagCounts,
    /// Worst relative deviation of the true surface from the target over every line piece
    /// (apogee, apex-time and delay lines); 0 without lines.
    pub worst_rel_deviation: f64,
    /// The nomogram.
    pub nomogram: Nomogram,
}

/// A motor of the run whose nomogram is missing from the file, and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct FailureRecord {
    /// [`SCHEMA_VERSION`] of the writer.
    pub schema_version: u32,
    /// Manufacturer name.
    pub manufacturer: String,
    /// Designation, e.g. `J350W`.
    pub designation: String,
    /// ThrustCurve.org motor id, when the catalogue metadata has one.
    pub motor_id: Option<String>,
    /// File name of the selected data file.
    pub source_file: String,
    /// The error, as the run reported it.
    pub error: String,
}

impl FailureRecord {
    /// The failure of a catalogue motor; `error` is the message the run reported.
    #[must_use]
    pub fn new(motor: &CatalogMotor, error: String) -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            manufacturer: motor.manufacturer.clone(),
            designation: motor.designation.clone(),
            motor_id: motor.motor_id.clone(),
            source_file: file_name(&motor.selected().path),
            error,
        }
    }
}

/// The file name of `path` (empty if it has none).
pub(crate) fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The motor: description, derived values and where the data come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MotorRecord {
    /// Manufacturer, e.g. `AeroTech`.
    pub manufacturer: String,
    /// Manufacturer abbreviation, e.g. `AeroTech` or `CTI`.
    pub manufacturer_abbrev: String,
    /// Designation, e.g. `J350W`.
    pub designation: String,
    /// Common name, e.g. `J350`.
    pub common_name: String,
    /// Impulse class letter, e.g. `J`, `1/2A`.
    pub impulse_class: String,
    /// ThrustCurve.org motor id, when the catalogue metadata knows the motor.
    pub motor_id: Option<String>,
    /// ThrustCurve.org simfile id of the data file used, when its name has one.
    pub simfile_id: Option<String>,
    /// Who measured the data (`simfile_to_motor.json`).
    pub data_source: DataSource,
    /// Format of the data file.
    pub format: FileFormat,
    /// Name of the data file (no directory).
    pub source_file: String,
    /// SHA-256 of the data file's bytes, lower-case hex.
    pub source_sha256: String,
    /// Diameter, m.
    pub diameter_m: f64,
    /// Length, m.
    pub length_m: f64,
    /// Propellant mass, kg.
    pub propellant_mass_kg: f64,
    /// Loaded motor mass, kg.
    pub loaded_mass_kg: f64,
    /// Total impulse of the curve, N s.
    pub total_impulse_ns: f64,
    /// Burn time, s.
    pub burn_time_s: f64,
    /// Average thrust, N.
    pub average_thrust_n: f64,
    /// Peak thrust, N.
    pub peak_thrust_n: f64,
    /// The delay text the delays come from.
    pub delays_raw: String,
    /// Delays sold, s after burnout.
    pub delays_s: Vec<f64>,
    /// Whether the motor is sold plugged.
    pub plugged: bool,
    /// The thrust curve used.
    pub thrust_curve: ThrustPoints,
}

impl MotorRecord {
    /// The core's motor this record describes (no mass curve: records do not keep one).
    ///
    /// # Errors
    /// The core's error for a thrust curve or motor values it rejects (a record the writer
    /// accepted always converts; an edited file may not).
    pub fn to_motor(&self) -> rocketgram_core::Result<Motor> {
        let points: Vec<(f64, f64)> = self
            .thrust_curve
            .time_s
            .iter()
            .copied()
            .zip(self.thrust_curve.thrust_n.iter().copied())
            .collect();
        let motor = Motor {
            designation: self.designation.clone(),
            manufacturer: self.manufacturer.clone(),
            diameter_m: self.diameter_m,
            length_m: self.length_m,
            propellant_mass_kg: self.propellant_mass_kg,
            loaded_mass_kg: self.loaded_mass_kg,
            delays: Delays {
                seconds: self.delays_s.clone(),
                plugged: self.plugged,
            },
            curve: ThrustCurve::new(&points)?,
            mass_curve: None,
        };
        motor.validate()?;
        Ok(motor)
    }
}

impl crate::lookup::MotorNames for MotorRecord {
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
        vec![&self.manufacturer, &self.manufacturer_abbrev]
    }
}

impl From<&MotorRecord> for crate::lookup::MotorName {
    fn from(m: &MotorRecord) -> Self {
        Self {
            designation: m.designation.clone(),
            common_name: m.common_name.clone(),
            manufacturer: m.manufacturer.clone(),
            manufacturer_abbrev: m.manufacturer_abbrev.clone(),
        }
    }
}

/// A thrust curve as two columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ThrustPoints {
    /// Times, s.
    pub time_s: Vec<f64>,
    /// Thrusts, N.
    pub thrust_n: Vec<f64>,
}

/// The launch site and its air.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SiteRecord {
    /// Altitude above sea level, m.
    pub altitude_m: f64,
    /// Temperature offset from the standard day, K.
    pub temperature_offset_k: f64,
    /// Density the `K` axis refers to, kg/m^3.
    pub density_kg_m3: f64,
    /// Speed of sound at the site, m/s.
    pub speed_of_sound_m_s: f64,
}

/// Chart ranges (the axes) and value ranges (where the rocket flies).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Ranges {
    /// Liftoff mass axis `[min, max]`, kg.
    pub mass_kg: [f64; 2],
    /// `K` axis `[min, max]`, kg/m.
    pub k_kg_m: [f64; 2],
    /// Apogee over the grid points where the rocket flies, m; `None` if it flies nowhere.
    pub apogee_m: Option<[f64; 2]>,
    /// Time to apogee over those points, s.
    pub apex_time_s: Option<[f64; 2]>,
}

/// Meaning of the flag bits of the surfaces (a set bit marks an invalid region).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlagBits {
    /// Liftoff thrust-to-weight below `min_thrust_to_weight`.
    pub low_thrust_to_weight: u8,
    /// Maximum Mach number above `max_credible_mach`.
    pub high_mach: u8,
    /// No liftoff, or the rocket sinks back before burnout; surface values are 0 there.
    pub no_liftoff: u8,
    /// The thrust-to-weight threshold.
    pub min_thrust_to_weight: f64,
    /// The Mach threshold.
    pub max_credible_mach: f64,
}

impl Default for FlagBits {
    fn default() -> Self {
        Self {
            low_thrust_to_weight: FLAG_LOW_THRUST_TO_WEIGHT,
            high_mach: FLAG_HIGH_MACH,
            no_liftoff: FLAG_NO_LIFTOFF,
            min_thrust_to_weight: MIN_THRUST_TO_WEIGHT,
            max_credible_mach: MAX_CREDIBLE_MACH,
        }
    }
}

/// Grid points with each flag set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
pub struct FlagCounts {
    /// Points below the thrust-to-weight threshold.
    pub low_thrust_to_weight: usize,
    /// Points above the Mach threshold.
    pub high_mach: usize,
    /// Points where the rocket does not fly.
    pub no_liftoff: usize,
}

impl FlagCounts {
    /// The counts of a surface's flag grid.
    #[must_use]
    pub fn of(flags: &[u8]) -> Self {
        let count = |bit: u8| flags.iter().filter(|&&f| f & bit != 0).count();
        Self {
            low_thrust_to_weight: count(FLAG_LOW_THRUST_TO_WEIGHT),
            high_mach: count(FLAG_HIGH_MACH),
            no_liftoff: count(FLAG_NO_LIFTOFF),
        }
    }
}

impl NomogramRecord {
    /// All level lines: apogee, apex time, then centre and edges of each delay.
    pub fn lines(&self) -> impl Iterator<Item = &LevelLine> {
        let n = &self.nomogram;
        n.apogee_lines.iter().chain(&n.apex_time_lines).chain(
            n.delay_lines
                .iter()
                .flat_map(|d| [&d.center, &d.early_edge, &d.late_edge]),
        )
    }

    /// Number of level lines with at least one piece.
    #[must_use]
    pub fn drawn_lines(&self) -> usize {
        self.lines().filter(|l| !l.pieces.is_empty()).count()
    }

    /// The record as its message, for
    /// [`NomogramWriter::write_encoded`](super::NomogramWriter::write_encoded). Encoding costs
    /// more than the rest of writing, so a batch encodes on the worker that computed the record
    /// and leaves only compression to the one writing thread.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the motor and the field (JSON has no NaN or infinity; the
    /// test `the_writer_refuses_non_finite_numbers_naming_the_field` checks it).
    pub fn encode(&self) -> Result<EncodedRecord> {
        if let Some(field) = non_finite_field(self) {
            return Err(Error::NonFinite {
                designation: self.motor.designation.clone(),
                manufacturer: self.motor.manufacturer.clone(),
                field,
            });
        }
        let data = serde_json::to_vec(self).map_err(|source| Error::Encode {
            what: "nomogram record",
            source,
        })?;
        Ok(EncodedRecord {
            data,
            drawn_lines: self.drawn_lines(),
            worst_rel_deviation: self.worst_rel_deviation,
        })
    }
}

/// A nomogram record encoded as its message ([`NomogramRecord::encode`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EncodedRecord {
    pub(super) data: Vec<u8>,
    /// Level and delay lines drawn.
    pub drawn_lines: usize,
    /// The worst relative deviation of a drawn line from its level.
    pub worst_rel_deviation: f64,
}

/// Where a record holds a non-finite number (JSON has no NaN or infinity), if anywhere.
fn non_finite_field(record: &NomogramRecord) -> Option<String> {
    fn finite<'a>(mut values: impl Iterator<Item = &'a f64>) -> bool {
        values.all(|v| v.is_finite())
    }
    let n = &record.nomogram;
    let s = &n.surfaces;
    for (name, values) in [
        ("apogee_m", &s.apogee_m),
        ("apex_time_s", &s.apex_time_s),
        ("coast_time_s", &s.coast_time_s),
    ] {
        if !finite(values.iter()) {
            return Some(format!("nomogram.surfaces.{name}"));
        }
    }
    for line in record.lines() {
        let ok = line.target.is_finite()
            && line.pieces.iter().all(|p| {
                p.max_rel_deviation.is_finite()
                    && finite(p.support.iter().flatten())
                    && finite(p.control.iter().flatten().flatten())
            });
        if !ok {
            return Some(format!("the {} line {}", line.quantity, line.target));
        }
    }
    for (name, b) in [
        ("best_mass_apogee", &n.best_mass_apogee),
        ("best_mass_apex_time", &n.best_mass_apex_time),
    ] {
        if !finite(b.k_kg_m.iter().chain(&b.mass_kg).chain(&b.value)) {
            return Some(format!("nomogram.{name}"));
        }
    }
    (!record.worst_rel_deviation.is_finite()).then(|| "worst_rel_deviation".to_owned())
}
