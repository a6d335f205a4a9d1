//! `rocketgram guide`: one rocket on every catalogue motor that fits it.
//!
//! Parses the flags into the io crate's overrides, reads the rocket file, selects the motors
//! (`rocketgram_io::guide`), runs the core's guide and prints it (`rocketgram_io::guide_report`).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use rocketgram_core::guide::{GuideOptions, GuideSort, Limits, MonteCarloOptions};
use rocketgram_core::{FlightConfig, ImpulseClass, Model, MotorType};
use rocketgram_io::drag_table::DragTableFormat;
use rocketgram_io::guide::{GuideFilter, guide_motors};
use rocketgram_io::guide_report::{ReportSource, write_csv, write_json, write_table};
use rocketgram_io::rocket_file::{RocketOverrides, launch_conditions, rocket_input};
use rocketgram_io::units::{self, Amount, UnitSystem};

use super::catalog;
use super::setup::{LaunchArgs, named};
use crate::host::{Exit, Host};
use crate::interrupt::run_stoppable;

fn fraction(s: &str) -> Result<Amount, String> {
    units::amount(s, units::number)
}

fn mass_amount(s: &str) -> Result<Amount, String> {
    units::amount(s, units::mass_kg)
}

fn class(s: &str) -> Result<ImpulseClass, String> {
    s.parse().map_err(|e: rocketgram_core::Error| e.to_string())
}

fn motor_type(s: &str) -> Result<MotorType, String> {
    MotorType::from_metadata(s)
        .ok_or_else(|| format!("`{s}` is not a motor type: reload, single_use (or SU), hybrid"))
}

fn percent(s: &str) -> Result<f64, String> {
    match units::amount(s, units::number)? {
        Amount::Fraction(f) => Ok(f),
        Amount::Absolute(v) => Ok(v),
    }
}

/// Arguments of `rocketgram guide`.
#[derive(Debug, Args)]
pub struct GuideArgs {
    /// The rocket as a rocket.toml file; the flags below replace its values
    #[arg(long, value_name = "FILE")]
    pub rocket: Option<PathBuf>,
    /// A name for the report
    #[arg(long, value_name = "TEXT")]
    pub name: Option<String>,
    /// Dry mass, without motor: `1.2kg`, `42oz` (bare number: kg)
    #[arg(long, value_name = "MASS", value_parser = units::mass_kg)]
    pub dry_mass: Option<f64>,
    /// Body diameter: `54mm`, `2.6in` (bare number: mm)
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub diameter: Option<f64>,
    /// Constant drag coefficient
    #[arg(long, value_name = "CD", value_parser = units::number, conflicts_with = "cd_table")]
    pub cd: Option<f64>,
    /// Drag table: a Mach/Cd CSV, a RASAero II aero data export or an OpenRocket simulation export
    #[arg(long, value_name = "FILE")]
    pub cd_table: Option<PathBuf>,
    /// Layout of --cd-table (default: recognised from the file)
    #[arg(long, value_name = "FORMAT", value_parser = named::<DragTableFormat>())]
    pub cd_table_format: Option<DragTableFormat>,
    /// Motor mount diameter: `38mm`, `1.5in` (bare number: mm)
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub mount_diameter: Option<f64>,
    /// Longest motor the mount takes: `250mm` (bare number: mm)
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub max_motor_length: Option<f64>,
    /// Launch rail or rod length: `1.5m`, `6ft` (default 1 m)
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m)]
    pub rail_length: Option<f64>,
    /// Cd uncertainty: `10%` or an absolute `0.05`
    #[arg(long, value_name = "AMOUNT", value_parser = fraction)]
    pub cd_uncertainty: Option<Amount>,
    /// Dry-mass uncertainty: `50g`, `2oz` or `5%`
    #[arg(long, value_name = "AMOUNT", value_parser = mass_amount)]
    pub mass_uncertainty: Option<Amount>,
    /// The day's conditions.
    #[command(flatten)]
    pub launch: LaunchArgs,
    /// Model level
    #[arg(long, value_name = "MODEL", value_parser = named::<Model>(), default_value = "atmosphere")]
    pub model: Model,
    /// Only motors of this manufacturer
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// Only motors of this impulse class
    #[arg(long, value_name = "CLASS", value_parser = class)]
    pub class: Option<ImpulseClass>,
    /// Only motors of this type: reload, single_use (SU), hybrid
    #[arg(long = "type", value_name = "TYPE", value_parser = motor_type)]
    pub motor_type: Option<MotorType>,
    /// Only this motor (designation or common name; repeat for several)
    #[arg(long, value_name = "NAME")]
    pub motor: Vec<String>,
    /// Lowest acceptable liftoff thrust-to-weight
    #[arg(long, value_name = "RATIO", value_parser = units::number, default_value_t = rocketgram_core::flight::MIN_THRUST_TO_WEIGHT)]
    pub min_thrust_to_weight: f64,
    /// Slowest acceptable velocity off the rail: `15m/s`, `50ft/s`
    #[arg(long, value_name = "SPEED", value_parser = units::speed_m_s, default_value = "15m/s")]
    pub min_rail_speed: f64,
    /// Largest acceptable gap between the ideal and the nearest delay, s
    #[arg(long, value_name = "S", value_parser = units::duration_s, default_value = "1s")]
    pub delay_tolerance: f64,
    /// Monte Carlo samples per motor (seeded, reproducible)
    #[arg(long, value_name = "N")]
    pub monte_carlo: Option<usize>,
    /// Seed of the Monte Carlo samples
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u64,
    /// Monte Carlo total-impulse uncertainty: `5%` (default: the spread of the data files, at least 5 %)
    #[arg(long, value_name = "PERCENT", value_parser = percent)]
    pub impulse_uncertainty: Option<f64>,
    /// Monte Carlo temperature uncertainty: `5K`, `9F`
    #[arg(long, value_name = "KELVIN", value_parser = units::temperature_difference_k, default_value = "0")]
    pub temperature_uncertainty: f64,
    /// Monte Carlo delay-time uncertainty: `1s`
    #[arg(long, value_name = "S", value_parser = units::duration_s, default_value = "1s")]
    pub delay_time_uncertainty: f64,
    /// Order of the motors
    #[arg(long, value_name = "KEY", value_parser = named::<GuideSort>(), default_value = "apogee")]
    pub sort: GuideSort,
    /// Only motors without any concern
    #[arg(long)]
    pub ok_only: bool,
    /// Units of the table and the CSV (JSON is always SI)
    #[arg(long, value_name = "SYSTEM", value_parser = named::<UnitSystem>(), default_value = "metric")]
    pub units: UnitSystem,
    /// Print JSON instead of the table
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV instead of the table
    #[arg(long)]
    pub csv: bool,
}

impl GuideArgs {
    fn overrides(&self) -> RocketOverrides {
        RocketOverrides {
            name: self.name.clone(),
            dry_mass_kg: self.dry_mass,
            diameter_m: self.diameter,
            cd: self.cd,
            cd_table: self.cd_table.clone(),
            cd_table_format: self.cd_table_format,
            mount_diameter_m: self.mount_diameter,
            max_motor_length_m: self.max_motor_length,
            rail_length_m: self.rail_length,
            cd_uncertainty: self.cd_uncertainty,
            dry_mass_uncertainty: self.mass_uncertainty,
        }
    }

    fn options(&self) -> GuideOptions {
        GuideOptions {
            limits: Limits {
                min_thrust_to_weight: self.min_thrust_to_weight,
                min_rail_speed_m_s: self.min_rail_speed,
                delay_tolerance_s: self.delay_tolerance,
            },
            sort: self.sort,
            monte_carlo: self.monte_carlo.map(|samples| MonteCarloOptions {
                samples,
                seed: self.seed,
                impulse_fraction: self.impulse_uncertainty,
                temperature_k: self.temperature_uncertainty,
                delay_time_s: self.delay_time_uncertainty,
            }),
        }
    }
}

/// Runs `rocketgram guide`.
///
/// # Errors
/// A bad rocket file or drag table (naming the file, line and key), no motor that fits, an
/// invalid value (naming it and its range).
pub fn run(
    args: &GuideArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
    host: &mut dyn Host,
) -> anyhow::Result<Exit> {
    let input = rocket_input(args.rocket.as_deref(), &args.overrides())?;
    let launch = launch_conditions(&input.launch, &args.launch.overrides())?;
    let cat = catalog::open(catalog_dir)?;
    let filter = GuideFilter {
        manufacturer: args.manufacturer.clone(),
        class: args.class,
        motor_type: args.motor_type,
        motors: args.motor.clone(),
    };
    let motors = guide_motors(&cat, &input.rocket, &filter)?;
    let config = FlightConfig::new(args.model);
    let options = args.options();
    // Stops between motors on SIGINT/SIGTERM (exit 130/143, nothing printed).
    let mut report = run_stoppable(host, |stop| {
        Ok(rocketgram_core::guide::guide_until(
            &motors,
            &input.rocket,
            &launch,
            &config,
            &options,
            stop,
        )?)
    })?;
    if args.ok_only {
        report
            .entries
            .retain(rocketgram_core::guide::GuideEntry::is_ok);
    }
    let src = ReportSource {
        rocket_file: args.rocket.as_deref(),
        drag_table: input.drag_table.as_ref(),
        catalogue_motors: Some(cat.motors().len()),
    };
    if args.json {
        write_json(&report, &src, out)?;
    } else if args.csv {
        write_csv(&report, args.units, out)?;
    } else {
        write_table(&report, args.units, &src, out)?;
    }
    Ok(Exit::Success)
}
