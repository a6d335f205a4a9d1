//! A catalogue motor's nomogram as a results-file record: runs the core's nomogram and
//! records where the motor's data come from (down to the data file's SHA-256).

use std::sync::atomic::AtomicBool;

use rocketgram_core::nomogram::{LevelLine, NomogramOptions, flying_range, nomogram_until};
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite};
use sha2::{Digest, Sha256};

use crate::catalog::CatalogMotor;
use crate::error::{Error, Result};
use crate::results::record::file_name;
use crate::results::{
    FlagBits, FlagCounts, MotorRecord, NomogramRecord, Ranges, SCHEMA_VERSION, SiteRecord,
    ThrustPoints,
};

/// Computes the nomogram of a catalogue motor and wraps it with its provenance.
///
/// The value ranges are the core's [`flying_range`] of the apogee and apex-time surfaces; the
/// worst fidelity is the largest `max_rel_deviation` over every line.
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
    nomogram_record_until(motor, site, config, options, &rocketgram_core::stop::NEVER)
}

/// [`nomogram_record`], stopping with the core's `Cancelled` once `stop` is set (between grid
/// rows and level lines: [`nomogram_until`]).
///
/// # Errors
/// [`nomogram_record`]'s errors; `Error::Core(Cancelled)`.
pub fn nomogram_record_until(
    motor: &CatalogMotor,
    site: &LaunchSite,
    config: &FlightConfig,
    options: &NomogramOptions,
    stop: &AtomicBool,
) -> Result<NomogramRecord> {
    let curve = motor.selected();
    let bytes = std::fs::read(&curve.path).map_err(|source| Error::Io {
        path: curve.path.clone(),
        source,
    })?;
    let core_motor = motor.to_motor();
    let model = FlightModel::new(&core_motor, site, config)?;
    let nomogram = nomogram_until(&core_motor, &model, options, stop)?;
    let s = &nomogram.surfaces;
    let range = |values: &[f64]| flying_range(values, &s.flags).map(|(lo, hi)| [lo, hi]);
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
            apogee_m: range(&s.apogee_m),
            apex_time_s: range(&s.apex_time_s),
        },
        flag_bits: FlagBits::default(),
        flagged_points: FlagCounts::of(&s.flags),
        worst_rel_deviation: 0.0,
        nomogram,
    };
    record.worst_rel_deviation = record
        .lines()
        .map(LevelLine::max_rel_deviation)
        .fold(0.0, f64::max);
    Ok(record)
}

/// Lower-case hex of `bytes`.
fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}
