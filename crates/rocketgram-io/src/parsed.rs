//! What the parsers give: the parsed content of one motor data file, whatever its format
//! ([`MotorFile`]), and the warnings about it. The parsers ([`crate::eng`], [`crate::rse`])
//! and their helpers build these; [`crate::motor_file`] chooses the parser.

use std::path::{Path, PathBuf};

use rocketgram_core::{Delays, MassCurve, Motor, ThrustCurve};
use serde::{Deserialize, Serialize};

/// The format of a motor data file.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
pub enum FileFormat {
    /// RASP `.eng` (text).
    Rasp,
    /// RockSim `.rse` (XML).
    RockSim,
}

impl FileFormat {
    /// The format's usual name: `RASP` or `RockSim` (as ThrustCurve.org spells them).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Rasp => "RASP",
            Self::RockSim => "RockSim",
        }
    }

    /// The format of a file, from its extension (`.eng`, `.rse`, any case).
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "eng" => Some(Self::Rasp),
            "rse" => Some(Self::RockSim),
            _ => None,
        }
    }
}

/// What kind of suspicion a [`Warning`] raises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum WarningKind {
    /// The curve's total impulse lies outside the class letter of the designation.
    ImpulseOutsideClass,
    /// The last point's thrust is not zero (the curve drops to zero at burnout).
    FinalThrustNotZero,
    /// `I_tot / (m_p g0)` is outside a plausible 40..320 s.
    ImplausibleSpecificImpulse,
    /// The curve's impulse differs by more than 10 % from the file header or the metadata.
    ImpulseMismatch,
    /// Points were out of time order and have been sorted.
    PointsReordered,
    /// The mass curve is unusable (all zero, increasing, negative) and was dropped.
    MassCurveDropped,
    /// Anything else that was accepted but looks wrong.
    Other,
}

/// A file that was accepted but looks suspicious.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// The category.
    pub kind: WarningKind,
    /// A sentence with the numbers.
    pub message: String,
}

/// One motor data file, parsed and normalised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its format.
    pub format: FileFormat,
    /// The name inside the file (RASP header name, RockSim `code`), trimmed.
    pub name: String,
    /// The manufacturer token inside the file (RASP field 7, RockSim `mfg`), trimmed.
    pub manufacturer: String,
    /// Motor diameter, mm, as the file says.
    pub diameter_mm: f64,
    /// Motor length, mm, as the file says.
    pub length_mm: f64,
    /// The delay field verbatim (`""` when absent).
    pub delays_raw: String,
    /// The delay field interpreted.
    pub delays: Delays,
    /// Propellant mass, kg.
    pub propellant_mass_kg: f64,
    /// Loaded motor mass, kg.
    pub total_mass_kg: f64,
    /// The thrust curve (RASP files get their implicit `(0, 0)` start).
    pub curve: ThrustCurve,
    /// Propellant remaining over time (RockSim `m`, converted to kg), when usable.
    pub mass_curve: Option<MassCurve>,
    /// Total impulse stated in the file header (RockSim `Itot`), N s.
    pub header_impulse_ns: Option<f64>,
    /// Suspicious but accepted things about this file.
    pub warnings: Vec<Warning>,
}

impl MotorFile {
    /// The core's view of this motor, with the given designation and manufacturer name.
    #[must_use]
    pub fn to_motor(&self, designation: &str, manufacturer: &str) -> Motor {
        Motor {
            designation: designation.to_owned(),
            manufacturer: manufacturer.to_owned(),
            diameter_m: self.diameter_mm * 1e-3,
            length_m: self.length_mm * 1e-3,
            propellant_mass_kg: self.propellant_mass_kg,
            loaded_mass_kg: self.total_mass_kg,
            delays: self.delays.clone(),
            curve: self.curve.clone(),
            mass_curve: self.mass_curve.clone(),
        }
    }
}
