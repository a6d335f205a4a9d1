//! The results file: every nomogram of a run in one MCAP file, one JSON message per motor.
//!
//! # Layout
//!
//! - MCAP with zstd-compressed chunks, a summary section (channels, schemas, statistics, chunk
//!   indexes), so [Foxglove](https://foxglove.dev) and the `mcap` CLI open it as it is.
//! - One channel, topic [`NOMOGRAM_TOPIC`], message encoding `json`, schema [`SCHEMA_NAME`] with
//!   encoding `jsonschema`: the JSON Schema of [`NomogramRecord`], derived from the Rust types
//!   with `schemars` ([`record_schema`]), so the schema cannot drift from what is written.
//! - Message `n` (0-based, catalogue order) has sequence `n` and log and publish time `n`
//!   seconds: a file replays one motor per second, and the same run gives the same bytes.
//! - Each message is a [`NomogramRecord`]: [`SCHEMA_VERSION`], the motor and where its data
//!   come from (down to the source file's SHA-256), the launch site, the flight model and the
//!   nomogram options, the chart and value ranges, the flag bits and their counts, the worst line
//!   fidelity and the [`Nomogram`] itself (surfaces, level lines with support and Bézier control
//!   points, delay lines, best-mass curves).
//!
//! - Motors whose nomogram failed are recorded too, one JSON message each on topic
//!   [`FAILURE_TOPIC`] (schema [`FAILURE_SCHEMA_NAME`], a [`FailureRecord`]: the motor and the
//!   error). The channel exists only in files with failures; readers of the nomogram topic
//!   skip it.
//!
//! Readers must check `schema_version`; a change of meaning or a removed field bumps it, a new
//! optional field does not. [`NomogramWriter`] writes to a temporary file beside the target and
//! renames it on [`NomogramWriter::finish`]: an interrupted run leaves no file under the final
//! name.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use rocketgram_core::nomogram::{
    FLAG_HIGH_MACH, FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF, LevelLine, MAX_CREDIBLE_MACH,
    MIN_THRUST_TO_WEIGHT, Nomogram, NomogramOptions, nomogram,
};
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::catalog::CatalogMotor;
use crate::error::{Error, Result};
use crate::metadata::DataSource;
use crate::motor_file::FileFormat;

/// Version of the record layout this rocketgram writes. Version 2 spells every enum by its
/// [`Named`](rocketgram_core::Named) snake_case name (version 1: `"Atmosphere"`,
/// `"InverseSquare"`); nothing else changed, so both are read ([`READS_VERSIONS`]).
pub const SCHEMA_VERSION: u32 = 2;
/// Versions of the record layout readers accept; others are refused with a message naming them.
pub const READS_VERSIONS: [u32; 2] = [1, 2];
/// Topic of the nomogram messages.
pub const NOMOGRAM_TOPIC: &str = "/nomogram";
/// Name of the schema record of the nomogram channel.
pub const SCHEMA_NAME: &str = "rocketgram.NomogramRecord";
/// Topic of the failure messages (motors whose nomogram could not be computed or written).
pub const FAILURE_TOPIC: &str = "/failure";
/// Name of the schema record of the failure channel.
pub const FAILURE_SCHEMA_NAME: &str = "rocketgram.FailureRecord";
/// Message encoding of the nomogram channel.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of the nomogram channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Chunk compression.
pub const COMPRESSION: &str = "zstd";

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
    /// The failure of a catalogue motor.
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
fn file_name(path: &Path) -> String {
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

    /// The record as its message, for [`NomogramWriter::write_encoded`]. Encoding costs more
    /// than the rest of writing, so a batch encodes on the worker that computed the record and
    /// leaves only compression to the one writing thread.
    ///
    /// # Errors
    /// The reason, naming the motor and the field, for a non-finite number (JSON has none).
    pub fn encode(&self) -> std::result::Result<EncodedRecord, String> {
        let bad = |reason: String| {
            format!(
                "motor {} ({}): {reason}",
                self.motor.designation, self.motor.manufacturer
            )
        };
        if let Some(field) = non_finite_field(self) {
            return Err(bad(format!(
                "non-finite number at {field}; the results file holds finite numbers only"
            )));
        }
        let data = serde_json::to_vec(self).map_err(|e| bad(format!("cannot encode: {e}")))?;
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
    data: Vec<u8>,
    /// Level and delay lines drawn.
    pub drawn_lines: usize,
    /// The worst relative deviation of a drawn line from its level.
    pub worst_rel_deviation: f64,
}

/// Computes the nomogram of a catalogue motor and wraps it with its provenance.
///
/// # Errors
/// [`Error::Io`] if the motor's data file cannot be read (for its SHA-256); [`Error::Core`] for
/// invalid site, model or options, or a motor the flight engine rejects.
pub fn nomogram_record(
    motor: &CatalogMotor,
    site: &LaunchSite,
    config: &FlightConfig,
    options: &NomogramOptions,
) -> Result<NomogramRecord> {
    let curve = motor.selected();
    let bytes = std::fs::read(&curve.path).map_err(|source| Error::Io {
        path: curve.path.clone(),
        source,
    })?;
    let core_motor = motor.to_motor();
    let model = FlightModel::new(&core_motor, site, config)?;
    let nomogram = nomogram(&core_motor, &model, options)?;
    let s = &nomogram.surfaces;
    let flying = |values: &[f64]| -> Option<[f64; 2]> {
        let (lo, hi) = values
            .iter()
            .zip(&s.flags)
            .filter(|(v, f)| *f & FLAG_NO_LIFTOFF == 0 && v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&v, _)| {
                (lo.min(v), hi.max(v))
            });
        (lo <= hi).then_some([lo, hi])
    };
    let count = |bit: u8| s.flags.iter().filter(|&&f| f & bit != 0).count();
    let mut record = NomogramRecord {
        schema_version: SCHEMA_VERSION,
        motor: MotorRecord {
            manufacturer: motor.manufacturer.clone(),
            manufacturer_abbrev: motor.manufacturer_abbrev.clone(),
            designation: motor.designation.clone(),
            common_name: motor.common_name.clone(),
            impulse_class: motor.impulse_class.to_string(),
            motor_id: motor.motor_id.clone(),
            simfile_id: curve.simfile_id.clone(),
            data_source: curve.source,
            format: curve.format,
            source_file: file_name(&curve.path),
            source_sha256: hex(&Sha256::digest(&bytes)),
            diameter_m: core_motor.diameter_m,
            length_m: core_motor.length_m,
            propellant_mass_kg: core_motor.propellant_mass_kg,
            loaded_mass_kg: core_motor.loaded_mass_kg,
            total_impulse_ns: core_motor.curve.total_impulse_ns(),
            burn_time_s: core_motor.curve.burn_time_s(),
            average_thrust_n: core_motor.curve.average_thrust_n(),
            peak_thrust_n: core_motor.curve.peak_thrust_n(),
            delays_raw: motor.delays_raw.clone(),
            delays_s: core_motor.delays.seconds.clone(),
            plugged: core_motor.delays.plugged,
            thrust_curve: ThrustPoints {
                time_s: core_motor.curve.times_s().to_vec(),
                thrust_n: core_motor.curve.thrusts_n().to_vec(),
            },
        },
        site: SiteRecord {
            altitude_m: site.altitude_m,
            temperature_offset_k: site.temperature_offset_k,
            density_kg_m3: model.site_density_kg_m3(),
            speed_of_sound_m_s: model.site_speed_of_sound_m_s(),
        },
        flight_config: config.clone(),
        options: options.clone(),
        ranges: Ranges {
            mass_kg: [s.mass.min, s.mass.max],
            k_kg_m: [s.k.min, s.k.max],
            apogee_m: flying(&s.apogee_m),
            apex_time_s: flying(&s.apex_time_s),
        },
        flag_bits: FlagBits::default(),
        flagged_points: FlagCounts {
            low_thrust_to_weight: count(FLAG_LOW_THRUST_TO_WEIGHT),
            high_mach: count(FLAG_HIGH_MACH),
            no_liftoff: count(FLAG_NO_LIFTOFF),
        },
        worst_rel_deviation: 0.0,
        nomogram,
    };
    record.worst_rel_deviation = record
        .lines()
        .map(LevelLine::max_rel_deviation)
        .fold(0.0, f64::max);
    Ok(record)
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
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
            return Some(format!("the {:?} line {}", line.quantity, line.target));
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

/// The JSON Schema of [`NomogramRecord`] (draft 2020-12, subschemas inlined: Foxglove reads
/// schemas without `$ref`).
#[must_use]
pub fn record_schema() -> serde_json::Value {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let schema = generator.into_root_schema_for::<NomogramRecord>();
    serde_json::to_value(schema).unwrap_or_default()
}

/// The JSON Schema of [`FailureRecord`] (as [`record_schema`]).
#[must_use]
pub fn failure_schema() -> serde_json::Value {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let schema = generator.into_root_schema_for::<FailureRecord>();
    serde_json::to_value(schema).unwrap_or_default()
}

/// Where a record went in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct WrittenMessage {
    /// 0-based message index (= MCAP sequence).
    pub index: u32,
    /// MCAP log time, ns (`index` seconds).
    pub log_time_ns: u64,
}

/// A finished results file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WrittenFile {
    /// The file.
    pub path: PathBuf,
    /// Messages written.
    pub messages: u32,
    /// File size, bytes.
    pub bytes: u64,
}

/// Streaming writer of a results file: [`NomogramWriter::create`], [`NomogramWriter::write`]
/// per motor, [`NomogramWriter::finish`]. Dropped without `finish`, it removes its temporary
/// file and the target path is untouched.
pub struct NomogramWriter {
    // Field order matters: the MCAP writer (which finishes itself on drop) goes before the
    // temporary path deletes the file.
    writer: mcap::Writer<BufWriter<File>>,
    temp: tempfile::TempPath,
    path: PathBuf,
    channel_id: u16,
    messages: u32,
    /// The failure channel, added with the first failure.
    failure_channel: Option<u16>,
    failures: u32,
}

impl std::fmt::Debug for NomogramWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NomogramWriter")
            .field("path", &self.path)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

fn mcap_err(path: &Path, what: &str, e: &mcap::McapError) -> Error {
    Error::Results {
        path: path.to_owned(),
        reason: format!("{what}: {e}"),
    }
}

impl NomogramWriter {
    /// Starts a results file that will appear at `path` on [`NomogramWriter::finish`].
    ///
    /// # Errors
    /// [`Error::Io`] if the temporary file beside `path` cannot be created.
    pub fn create(path: &Path) -> Result<Self> {
        let (file, temp) = crate::atomic::temp_file_beside(path)?.into_parts();
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("rocketgram ", env!("CARGO_PKG_VERSION")))
            // Single-threaded zstd: the rayon pool already uses every core, and the output
            // does not depend on the machine.
            .compression_threads(0)
            // Level 1, not zstd's default 3: measured on the AeroTech folder, the same size
            // (43.9 MB against 43.8) at half the compression time, which the one writing thread
            // spends while the workers compute.
            .compression_level(1);
        let mut writer = options
            .create(BufWriter::new(file))
            .map_err(|e| mcap_err(path, "cannot start the MCAP file", &e))?;
        let schema = serde_json::to_vec(&record_schema()).map_err(|e| Error::Results {
            path: path.to_owned(),
            reason: format!("cannot encode the JSON Schema: {e}"),
        })?;
        let schema_id = writer
            .add_schema(SCHEMA_NAME, SCHEMA_ENCODING, &schema)
            .map_err(|e| mcap_err(path, "cannot write the schema", &e))?;
        let metadata = BTreeMap::from([("schema_version".to_owned(), SCHEMA_VERSION.to_string())]);
        let channel_id = writer
            .add_channel(schema_id, NOMOGRAM_TOPIC, MESSAGE_ENCODING, &metadata)
            .map_err(|e| mcap_err(path, "cannot write the channel", &e))?;
        Ok(Self {
            writer,
            temp,
            path: path.to_owned(),
            channel_id,
            messages: 0,
            failure_channel: None,
            failures: 0,
        })
    }

    /// Appends one record.
    ///
    /// # Errors
    /// [`Error::Results`] for a record with a non-finite number (naming the field) or a failed
    /// write.
    pub fn write(&mut self, record: &NomogramRecord) -> Result<WrittenMessage> {
        let encoded = record.encode().map_err(|reason| Error::Results {
            path: self.path.clone(),
            reason,
        })?;
        self.write_encoded(&encoded)
    }

    /// Appends one record encoded beforehand ([`NomogramRecord::encode`]).
    ///
    /// # Errors
    /// [`Error::Results`] for a failed write.
    pub fn write_encoded(&mut self, record: &EncodedRecord) -> Result<WrittenMessage> {
        let index = self.messages;
        let log_time_ns = u64::from(index) * 1_000_000_000;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_id,
            sequence: index,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, &record.data)
            .map_err(|e| Error::Results {
                path: self.path.clone(),
                reason: format!("cannot write message {index}: {e}"),
            })?;
        self.messages += 1;
        Ok(WrittenMessage { index, log_time_ns })
    }

    /// Records a motor whose nomogram is not in the file (topic [`FAILURE_TOPIC`]). Its log
    /// time is that of the next nomogram message, so replay order is catalogue order.
    ///
    /// # Errors
    /// [`Error::Results`] if the failure cannot be encoded or written.
    pub fn write_failure(&mut self, failure: &FailureRecord) -> Result<()> {
        let bad = |reason: String| Error::Results {
            path: self.path.clone(),
            reason: format!(
                "failure record of {} ({}): {reason}",
                failure.designation, failure.manufacturer
            ),
        };
        let channel_id = match self.failure_channel {
            Some(id) => id,
            None => {
                let schema = serde_json::to_vec(&failure_schema())
                    .map_err(|e| bad(format!("cannot encode the JSON Schema: {e}")))?;
                let schema_id = self
                    .writer
                    .add_schema(FAILURE_SCHEMA_NAME, SCHEMA_ENCODING, &schema)
                    .map_err(|e| bad(format!("cannot write the schema: {e}")))?;
                let metadata =
                    BTreeMap::from([("schema_version".to_owned(), SCHEMA_VERSION.to_string())]);
                let id = self
                    .writer
                    .add_channel(schema_id, FAILURE_TOPIC, MESSAGE_ENCODING, &metadata)
                    .map_err(|e| bad(format!("cannot write the channel: {e}")))?;
                self.failure_channel = Some(id);
                id
            }
        };
        let data = serde_json::to_vec(failure).map_err(|e| bad(format!("cannot encode: {e}")))?;
        let log_time_ns = u64::from(self.messages) * 1_000_000_000;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.failures,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| bad(format!("cannot write: {e}")))?;
        self.failures += 1;
        Ok(())
    }

    /// Messages written so far.
    #[must_use]
    pub fn messages(&self) -> u32 {
        self.messages
    }

    /// Writes the summary, syncs and renames the file onto the target path.
    ///
    /// # Errors
    /// [`Error::Results`] or [`Error::Io`] naming the target; it is then unchanged.
    pub fn finish(mut self) -> Result<WrittenFile> {
        let path = self.path.clone();
        let io_err = |source| Error::Io {
            path: path.clone(),
            source,
        };
        self.writer
            .finish()
            .map_err(|e| mcap_err(&path, "cannot finish the MCAP file", &e))?;
        let Self {
            writer,
            temp,
            messages,
            ..
        } = self;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| io_err(e.into_error()))?;
        // tempfile creates 0600; a results file is meant to be shared like any output.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(0o644))
                .map_err(io_err)?;
        }
        file.sync_all().map_err(io_err)?;
        let bytes = file.metadata().map_err(io_err)?.len();
        drop(file);
        temp.persist(&path).map_err(|e| io_err(e.error))?;
        Ok(WrittenFile {
            path,
            messages,
            bytes,
        })
    }
}

/// One channel of a results file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelSummary {
    /// Topic.
    pub topic: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Schema name (empty without schema).
    pub schema_name: String,
    /// Schema encoding (empty without schema).
    pub schema_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
    /// Messages on it.
    pub messages: u64,
}

/// The summary section of a results file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FileSummary {
    /// Channels, by topic.
    pub channels: Vec<ChannelSummary>,
    /// All messages.
    pub messages: u64,
    /// Chunks.
    pub chunks: usize,
    /// Compression of each chunk (`""` = none).
    pub chunk_compression: Vec<String>,
    /// Compressed bytes of all chunks.
    pub compressed_bytes: u64,
    /// Uncompressed bytes of all chunks.
    pub uncompressed_bytes: u64,
}

/// A results file read into memory; records are decoded one at a time.
#[derive(Debug)]
pub struct ResultsFile {
    path: PathBuf,
    bytes: Vec<u8>,
}

/// The MCAP magic every file starts with.
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

impl ResultsFile {
    /// Reads `path` and checks that it is an MCAP file.
    ///
    /// # Errors
    /// [`Error::Io`] if it cannot be read; [`Error::Results`] if it is not an MCAP file.
    pub fn open(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        if !bytes.starts_with(MCAP_MAGIC) {
            return Err(Error::Results {
                path: path.to_owned(),
                reason: "not an MCAP file (it does not start with the MCAP magic bytes)".to_owned(),
            });
        }
        Ok(Self {
            path: path.to_owned(),
            bytes,
        })
    }

    /// The summary section.
    ///
    /// # Errors
    /// [`Error::Results`] if the file has no readable summary.
    pub fn summary(&self) -> Result<FileSummary> {
        let summary = mcap::Summary::read(&self.bytes)
            .map_err(|e| mcap_err(&self.path, "unreadable MCAP summary", &e))?
            .ok_or_else(|| Error::Results {
                path: self.path.clone(),
                reason: "the MCAP file has no summary section".to_owned(),
            })?;
        let counts = summary
            .stats
            .as_ref()
            .map(|s| s.channel_message_counts.clone())
            .unwrap_or_default();
        let mut channels: Vec<ChannelSummary> = summary
            .channels
            .iter()
            .map(|(id, c)| ChannelSummary {
                topic: c.topic.clone(),
                message_encoding: c.message_encoding.clone(),
                schema_name: c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                schema_encoding: c
                    .schema
                    .as_ref()
                    .map(|s| s.encoding.clone())
                    .unwrap_or_default(),
                metadata: c.metadata.clone(),
                messages: counts.get(id).copied().unwrap_or(0),
            })
            .collect();
        channels.sort_by(|a, b| a.topic.cmp(&b.topic));
        Ok(FileSummary {
            messages: summary.stats.as_ref().map_or(0, |s| s.message_count),
            chunks: summary.chunk_indexes.len(),
            chunk_compression: summary
                .chunk_indexes
                .iter()
                .map(|c| c.compression.clone())
                .collect(),
            compressed_bytes: summary
                .chunk_indexes
                .iter()
                .map(|c| c.compressed_size)
                .sum(),
            uncompressed_bytes: summary
                .chunk_indexes
                .iter()
                .map(|c| c.uncompressed_size)
                .sum(),
            channels,
        })
    }

    /// The records of the nomogram topic, in file order; messages on other topics are skipped.
    ///
    /// # Errors
    /// Each item: [`Error::Results`] for a corrupt file, a channel with another encoding or
    /// schema, another schema version or malformed JSON, naming the message index and motor.
    pub fn records(&self) -> Result<Records<'_>> {
        let stream = mcap::MessageStream::new(&self.bytes)
            .map_err(|e| mcap_err(&self.path, "not a readable MCAP file", &e))?;
        Ok(Records {
            path: &self.path,
            stream,
            index: 0,
            failed: false,
            failures: Vec::new(),
        })
    }

    /// Every record of the file: the nomograms and the failures, each in file order.
    ///
    /// # Errors
    /// As [`ResultsFile::records`], for failure messages too.
    pub fn contents(&self) -> Result<Contents> {
        let mut records = self.records()?;
        let nomograms = records.by_ref().collect::<Result<Vec<_>>>()?;
        Ok(Contents {
            nomograms,
            failures: records.failures,
        })
    }
}

/// What a results file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    /// The nomograms, in file order.
    pub nomograms: Vec<NomogramRecord>,
    /// The motors whose nomogram failed, in file order.
    pub failures: Vec<FailureRecord>,
}

/// Iterator over the records of a [`ResultsFile`].
pub struct Records<'a> {
    path: &'a Path,
    stream: mcap::MessageStream<'a>,
    index: usize,
    failed: bool,
    failures: Vec<FailureRecord>,
}

impl std::fmt::Debug for Records<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Records")
            .field("path", &self.path)
            .field("index", &self.index)
            .finish_non_exhaustive()
    }
}

/// Just enough of a record to name it in an error.
#[derive(Deserialize)]
struct Probe {
    schema_version: Option<u32>,
    motor: Option<ProbeMotor>,
}

#[derive(Deserialize)]
struct ProbeMotor {
    designation: Option<String>,
}

impl Records<'_> {
    fn error(&self, reason: String) -> Error {
        Error::Results {
            path: self.path.to_owned(),
            reason,
        }
    }

    /// The failures passed over so far (all of them once the iterator is exhausted).
    #[must_use]
    pub fn failures(&self) -> &[FailureRecord] {
        &self.failures
    }

    fn decode_failure(&self, channel: &mcap::Channel<'_>, data: &[u8]) -> Result<FailureRecord> {
        let index = self.failures.len();
        let schema_ok = channel
            .schema
            .as_ref()
            .is_some_and(|s| s.name == FAILURE_SCHEMA_NAME && s.encoding == SCHEMA_ENCODING);
        if channel.message_encoding != MESSAGE_ENCODING || !schema_ok {
            return Err(self.error(format!(
                "failure message {index}: topic {FAILURE_TOPIC} has encoding `{}` and schema \
                 `{}`; expected `{MESSAGE_ENCODING}` and `{FAILURE_SCHEMA_NAME}`",
                channel.message_encoding,
                channel.schema.as_ref().map_or("", |s| s.name.as_str())
            )));
        }
        match serde_json::from_slice::<FailureRecord>(data) {
            Ok(f) if READS_VERSIONS.contains(&f.schema_version) => Ok(f),
            Ok(f) => Err(self.error(format!(
                "failure message {index} (motor {}): schema version {}, this rocketgram reads \
                 versions {READS_VERSIONS:?}",
                f.designation, f.schema_version
            ))),
            Err(e) => Err(self.error(format!("failure message {index}: malformed record: {e}"))),
        }
    }

    fn decode(&self, index: usize, data: &[u8]) -> Result<NomogramRecord> {
        match serde_json::from_slice::<NomogramRecord>(data) {
            Ok(r) if READS_VERSIONS.contains(&r.schema_version) => Ok(r),
            Ok(r) => Err(self.error(format!(
                "message {index} (motor {}): schema version {}, this rocketgram reads versions \
                 {READS_VERSIONS:?}",
                r.motor.designation, r.schema_version
            ))),
            Err(e) => {
                let probe = serde_json::from_slice::<Probe>(data).ok();
                let motor = probe
                    .as_ref()
                    .and_then(|p| p.motor.as_ref())
                    .and_then(|m| m.designation.clone())
                    .map_or_else(String::new, |d| format!(" (motor {d})"));
                match probe.and_then(|p| p.schema_version) {
                    Some(v) if !READS_VERSIONS.contains(&v) => Err(self.error(format!(
                        "message {index}{motor}: schema version {v}, this rocketgram reads \
                         versions {READS_VERSIONS:?}"
                    ))),
                    _ => Err(self.error(format!("message {index}{motor}: malformed record: {e}"))),
                }
            }
        }
    }
}

impl Iterator for Records<'_> {
    type Item = Result<NomogramRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        loop {
            let message = match self.stream.next()? {
                Ok(m) => m,
                Err(e) => {
                    self.failed = true;
                    return Some(Err(mcap_err(
                        self.path,
                        &format!("corrupt MCAP data after message {}", self.index),
                        &e,
                    )));
                }
            };
            if message.channel.topic == FAILURE_TOPIC {
                match self.decode_failure(&message.channel, &message.data) {
                    Ok(f) => self.failures.push(f),
                    Err(e) => return Some(Err(e)),
                }
                continue;
            }
            if message.channel.topic != NOMOGRAM_TOPIC {
                continue;
            }
            let index = self.index;
            self.index += 1;
            let channel = &message.channel;
            let schema_ok = channel
                .schema
                .as_ref()
                .is_some_and(|s| s.name == SCHEMA_NAME && s.encoding == SCHEMA_ENCODING);
            if channel.message_encoding != MESSAGE_ENCODING || !schema_ok {
                return Some(Err(self.error(format!(
                    "message {index}: topic {NOMOGRAM_TOPIC} has encoding `{}` and schema `{}`; \
                     expected `{MESSAGE_ENCODING}` and `{SCHEMA_NAME}`",
                    channel.message_encoding,
                    channel.schema.as_ref().map_or("", |s| s.name.as_str())
                ))));
            }
            let data: &Cow<'_, [u8]> = &message.data;
            return Some(self.decode(index, data));
        }
    }
}

/// Reads every nomogram record of a results file.
///
/// # Errors
/// See [`ResultsFile::open`] and [`ResultsFile::records`]; the first bad record stops the read.
pub fn read_results(path: &Path) -> Result<Vec<NomogramRecord>> {
    ResultsFile::open(path)?.records()?.collect()
}

/// Reads every record of a results file: nomograms and failures.
///
/// # Errors
/// See [`ResultsFile::open`] and [`ResultsFile::contents`].
pub fn read_contents(path: &Path) -> Result<Contents> {
    ResultsFile::open(path)?.contents()
}
