//! ThrustCurve.org metadata files, in the shape the API returns them.
//!
//! A catalogue folder may hold `motors_metadata.json` (`{"motors": {motorId: MotorMeta}}`),
//! `simfile_to_motor.json` (`{simfileId: SimfileMeta}`) and `manufacturers.json`
//! (`{"manufacturers": [ManufacturerMeta]}`). Unknown fields are ignored and kept out, so newer
//! API versions still load.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// File name of the motor metadata.
pub const MOTORS_FILE: &str = "motors_metadata.json";
/// File name of the data-file-to-motor map.
pub const SIMFILES_FILE: &str = "simfile_to_motor.json";
/// File name of the manufacturer list.
pub const MANUFACTURERS_FILE: &str = "manufacturers.json";

/// One motor as ThrustCurve.org describes it (units as in the API: mm, g, N, N s, s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
#[allow(missing_docs)] // the API's own field names; see thrustcurve-api.yaml
pub struct MotorMeta {
    pub motor_id: String,
    pub manufacturer: String,
    pub manufacturer_abbrev: String,
    pub designation: String,
    pub common_name: String,
    pub impulse_class: String,
    pub diameter: f64,
    pub length: f64,
    #[serde(rename = "type")]
    pub motor_type: String,
    pub avg_thrust_n: f64,
    pub max_thrust_n: Option<f64>,
    pub tot_impulse_ns: f64,
    pub burn_time_s: f64,
    pub data_files: u32,
    pub info_url: Option<String>,
    pub total_weight_g: Option<f64>,
    pub prop_weight_g: Option<f64>,
    pub delays: Option<String>,
    pub case_info: Option<String>,
    pub prop_info: Option<String>,
    #[serde(default)]
    pub sparky: bool,
    pub updated_on: Option<String>,
}

/// `motors_metadata.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MotorsFile {
    /// Motors by ThrustCurve motor id.
    pub motors: BTreeMap<String, MotorMeta>,
}

/// Where a data file's numbers come from; orders the choice of a motor's selected curve.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum DataSource {
    /// Certification test data (best).
    Cert,
    /// Manufacturer data.
    Mfr,
    /// Contributed by a user.
    User,
    /// Not known (no metadata).
    #[serde(other)]
    Unknown,
}

impl DataSource {
    /// The API's spelling: `cert`, `mfr`, `user` (or `unknown`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Cert => "cert",
            Self::Mfr => "mfr",
            Self::User => "user",
            Self::Unknown => "unknown",
        }
    }
}

/// One data file ("simfile") as ThrustCurve.org describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
#[allow(missing_docs)] // the API's own field names
pub struct SimfileMeta {
    pub motor_id: String,
    /// `RASP` or `RockSim`.
    pub format: String,
    pub source: DataSource,
    pub license: Option<String>,
    pub info_url: Option<String>,
    pub data_url: Option<String>,
}

/// `simfile_to_motor.json`: data files by simfile id.
pub type SimfilesFile = BTreeMap<String, SimfileMeta>;

/// One manufacturer.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManufacturerMeta {
    /// Full name, e.g. `AeroTech`, `Public Missiles, Ltd.`.
    pub name: String,
    /// Abbreviation, e.g. `AMW`.
    pub abbrev: String,
}

/// `manufacturers.json`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManufacturersFile {
    /// All manufacturers.
    pub manufacturers: Vec<ManufacturerMeta>,
}

/// Reads a JSON file into `T`; `Ok(None)` when the file does not exist.
///
/// # Errors
/// [`Error::Io`] when it exists but cannot be read, [`Error::Json`] when it is malformed.
pub fn read_json_if_present<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>> {
    match std::fs::read(path) {
        Ok(bytes) => serde_json::from_slice(&bytes)
            .map(Some)
            .map_err(|source| Error::Json {
                path: path.to_owned(),
                source,
            }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(Error::Io {
            path: path.to_owned(),
            source,
        }),
    }
}
