//! `rocketgram calibrate`: the `K` (and `Cd`) that reproduces a flight that happened, from its
//! apogee or from an altimeter log (`rocketgram_core::calibrate`, `rocketgram_io::altimeter_log`).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use rocketgram_core::calibrate::{
    ApogeeCalibration, LogCalibration, LogFitOptions, calibrate_apogee, calibrate_log,
};
use rocketgram_core::{Flight, FlightModel, LaunchSite, Motor, Named};
use rocketgram_io::Warning;
use rocketgram_io::altimeter_log::{
    AltimeterLog, HeightUnit, LogColumn, LogFormat, TimeUnit, read_altimeter_log,
};
use rocketgram_io::units::{Quantity, UnitSystem};
use serde::Serialize;

use super::flight::{MotorSource, MotorSummary, print_motor};
use super::setup::{SetupArgs, named};
use crate::host::Exit;
use crate::units;

/// Arguments of `rocketgram calibrate`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("motor_source").required(true).args(["motor", "motor_file"])))]
#[command(group(clap::ArgGroup::new("observed").required(true).args(["apogee", "log"])))]
pub struct CalibrateArgs {
    /// The motor flown.
    #[command(flatten)]
    pub motor: MotorSource,
    /// Liftoff mass of the flight, motor loaded: `1.45kg`, `51oz` (bare number: kg)
    #[arg(long, value_name = "MASS", value_parser = units::mass_kg)]
    pub mass: f64,
    /// Observed apogee above the pad: `640m`, `2100ft` (bare number: m)
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m)]
    pub apogee: Option<f64>,
    /// Altimeter log: CSV of time and altitude above the pad (header units such as
    /// `Altitude (ft)`, `alt_m`, `Time (s)`)
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Unit of the log's time column when its header does not say (default s)
    #[arg(long, value_name = "UNIT", value_parser = named::<TimeUnit>(), conflicts_with = "apogee")]
    pub log_time_unit: Option<TimeUnit>,
    /// Unit of the log's altitude column when its header does not say
    #[arg(long, value_name = "UNIT", value_parser = named::<HeightUnit>(), conflicts_with = "apogee")]
    pub log_altitude_unit: Option<HeightUnit>,
    /// The log's time column, by its header name (default: `time`, `t`)
    #[arg(long, value_name = "NAME", conflicts_with = "apogee")]
    pub log_time_column: Option<String>,
    /// The log's altitude column, by its header name (default: `height`, else `altitude`)
    #[arg(long, value_name = "NAME", conflicts_with = "apogee")]
    pub log_altitude_column: Option<String>,
    /// Also fit a scale factor on the motor's thrust (its impulse as flown)
    #[arg(long, conflicts_with = "apogee")]
    pub fit_thrust: bool,
    /// Print every fitted sample with the model's height
    #[arg(long, conflicts_with = "apogee")]
    pub residuals: bool,
    /// Body diameter, for the Cd: `54mm`, `2.1in` (bare number: mm)
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub diameter: Option<f64>,
    /// Site and model (as in `flight`: the Cd holds for the same settings).
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Units of the text output (JSON is always SI)
    #[arg(long, value_name = "SYSTEM", value_parser = named::<UnitSystem>(), default_value = "metric")]
    pub units: UnitSystem,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Report<'a> {
    motor: MotorSummary<'a>,
    model: &'static str,
    site_altitude_m: f64,
    site_temperature_offset_k: f64,
    liftoff_mass_kg: f64,
    /// `apogee` or `log`.
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    apogee: Option<&'a ApogeeCalibration>,
    #[serde(skip_serializing_if = "Option::is_none")]
    log: Option<LogSummary<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fit: Option<&'a LogCalibration>,
    /// The calibrated `K`, kg/m, and `Cd` with the diameter (as printed after "use").
    k_site_kg_m: f64,
    cd: Option<f64>,
    warnings: &'a [Warning],
}

#[derive(Debug, Serialize)]
struct LogSummary<'a> {
    path: &'a Path,
    samples: usize,
    time_column: &'a LogColumn,
    altitude_column: &'a LogColumn,
    header_line: Option<usize>,
}

/// Runs `rocketgram calibrate`.
///
/// # Errors
/// Unknown motor, a bad log (naming the file, line and column), an apogee no `K` reaches,
/// invalid values (naming the parameter and its allowed range), a fit that fails.
pub fn run(
    args: &CalibrateArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
) -> anyhow::Result<Exit> {
    let (motor, warnings) = args.motor.load(catalog_dir)?;
    let (site, config) = args.setup.site_and_config();
    let model = FlightModel::new(&motor, &site, &config)?;
    let mut report = Report {
        motor: MotorSummary::of(&motor),
        model: config.model.name(),
        site_altitude_m: site.altitude_m,
        site_temperature_offset_k: site.temperature_offset_k,
        liftoff_mass_kg: args.mass,
        method: "apogee",
        apogee: None,
        log: None,
        fit: None,
        k_site_kg_m: 0.0,
        cd: None,
        warnings: &warnings,
    };
    let u = args.units;
    if let Some(apogee) = args.apogee {
        let c = calibrate_apogee(&model, args.mass, apogee, args.diameter)?;
        if args.json {
            report.apogee = Some(&c);
            report.k_site_kg_m = c.k_site_kg_m;
            report.cd = c.cd;
            return json(out, &report);
        }
        header(out, &motor, args.mass, &site, &model, u)?;
        writeln!(
            out,
            "observed apogee {}",
            show(u, Quantity::Height, apogee, 1)
        )?;
        writeln!(
            out,
            "  K  = {} kg/m reproduces it (vacuum apogee {}; {} flights)",
            significant(c.k_site_kg_m, 4),
            show(u, Quantity::Height, c.vacuum_apogee_m, 1),
            c.flights
        )?;
        if let (Some(cd), Some(d)) = (c.cd, c.diameter_m) {
            writeln!(
                out,
                "  Cd = {cd:.3} for a {} body",
                show(u, Quantity::Diameter, d, 1)
            )?;
        }
        print_flight(out, u, &c.flight)?;
        print_use(out, u, c.k_site_kg_m, c.cd, c.diameter_m)?;
        return Ok(Exit::Success);
    }
    let path = args.log.as_deref().unwrap_or(Path::new(""));
    let format = LogFormat {
        time_column: args.log_time_column.clone(),
        altitude_column: args.log_altitude_column.clone(),
        time_unit: args.log_time_unit,
        altitude_unit: args.log_altitude_unit,
    };
    let log = read_altimeter_log(path, &format)?;
    let options = LogFitOptions {
        fit_thrust: args.fit_thrust,
    };
    let fit = calibrate_log(
        &motor,
        &site,
        &config,
        args.mass,
        (&log.times_s, &log.heights_m),
        options,
        args.diameter,
    )?;
    if args.json {
        report.method = "log";
        report.log = Some(LogSummary {
            path: &log.path,
            samples: log.times_s.len(),
            time_column: &log.time_column,
            altitude_column: &log.altitude_column,
            header_line: log.header_line,
        });
        report.fit = Some(&fit);
        report.k_site_kg_m = fit.k_site_kg_m.value;
        report.cd = fit.cd.map(|c| c.value);
        return json(out, &report);
    }
    header(out, &motor, args.mass, &site, &model, u)?;
    print_fit(out, u, &log, &fit, args.residuals)?;
    print_use(
        out,
        u,
        fit.k_site_kg_m.value,
        fit.cd.map(|c| c.value),
        fit.diameter_m,
    )?;
    Ok(Exit::Success)
}

fn json(out: &mut dyn Write, report: &Report<'_>) -> anyhow::Result<Exit> {
    serde_json::to_writer_pretty(&mut *out, report)?;
    writeln!(out)?;
    Ok(Exit::Success)
}

/// `x` in the shown unit with `decimals` decimals and the unit's symbol.
fn show(u: UnitSystem, q: Quantity, si: f64, decimals: usize) -> String {
    format!("{:.decimals$} {}", u.convert(q, si), u.symbol(q))
}

/// `x` with `digits` significant digits, written plainly (`0.001587`).
fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = usize::try_from(digits - 1 - magnitude).unwrap_or(0);
    format!("{x:.decimals$}")
}

/// `value ± sigma`, both with the decimals that show two significant digits of `sigma`.
fn plus_minus(value: f64, sigma: f64) -> String {
    let decimals = if sigma > 0.0 && sigma.is_finite() {
        usize::try_from(1 - sigma.log10().floor() as i32).unwrap_or(0)
    } else {
        6
    };
    format!("{value:.decimals$} ± {sigma:.decimals$}")
}

fn header(
    out: &mut dyn Write,
    motor: &Motor,
    mass_kg: f64,
    site: &LaunchSite,
    model: &FlightModel,
    u: UnitSystem,
) -> std::io::Result<()> {
    print_motor(out, motor)?;
    writeln!(
        out,
        "rocket: liftoff mass {}; site {}, temperature offset {} K, rho {:.4} kg/m^3; model {}",
        show(u, Quantity::Mass, mass_kg, 3),
        show(u, Quantity::Height, site.altitude_m, 0),
        site.temperature_offset_k,
        model.site_density_kg_m3(),
        model.model()
    )?;
    writeln!(out)
}

fn print_flight(out: &mut dyn Write, u: UnitSystem, f: &Flight) -> std::io::Result<()> {
    let a = &f.apex;
    writeln!(
        out,
        "  the flight with it: apex {} at t_S = {:.2} s, ideal delay {:.1} s, max velocity {} \
         (Mach {:.2})",
        show(u, Quantity::Height, a.h_s, 1),
        a.t_s,
        f.ideal_delay_s,
        show(u, Quantity::Speed, a.max_velocity_m_s, 1),
        a.max_mach
    )
}

fn print_fit(
    out: &mut dyn Write,
    u: UnitSystem,
    log: &AltimeterLog,
    fit: &LogCalibration,
    residuals: bool,
) -> std::io::Result<()> {
    let (t_top, h_top) = (fit.observed_apogee_time_s, fit.observed_apogee_m);
    writeln!(out, "log {}: {}", log.path.display(), log.describe())?;
    writeln!(
        out,
        "  highest sample {} at t = {t_top:.2} s of the log",
        show(u, Quantity::Height, h_top, 1)
    )?;
    let what = if fit.thrust_scale.is_some() {
        "K, the thrust scale and the time offset"
    } else {
        "K and the time offset"
    };
    writeln!(
        out,
        "fit of {what} over the coast, t = {:.2} to {:.2} s of the log ({} samples, {} \
         iterations):",
        fit.window_s.0,
        fit.window_s.1,
        fit.residuals.len(),
        fit.iterations
    )?;
    let k = fit.k_site_kg_m;
    writeln!(
        out,
        "  K            = {} kg/m",
        plus_minus(k.value, k.sigma)
    )?;
    if let (Some(cd), Some(d)) = (fit.cd, fit.diameter_m) {
        writeln!(
            out,
            "  Cd           = {} ({} body)",
            plus_minus(cd.value, cd.sigma),
            show(u, Quantity::Diameter, d, 1)
        )?;
    }
    if let Some(s) = fit.thrust_scale {
        writeln!(
            out,
            "  thrust scale = {} (correlation with K {:.2})",
            plus_minus(s.value, s.sigma),
            fit.k_thrust_correlation.unwrap_or(0.0)
        )?;
    }
    let o = fit.time_offset_s;
    writeln!(
        out,
        "  time offset  = {} s (the log's t = 0 is {:.3} s {} ignition)",
        plus_minus(o.value, o.sigma),
        o.value.abs(),
        if o.value < 0.0 { "before" } else { "after" }
    )?;
    let worst = fit
        .residuals
        .iter()
        .map(|r| (r.model_m - r.observed_m).abs())
        .fold(0.0, f64::max);
    writeln!(
        out,
        "  residuals    RMS {}, largest {}",
        show(u, Quantity::Height, fit.rms_m, 2),
        show(u, Quantity::Height, worst, 2)
    )?;
    print_flight(out, u, &fit.flight)?;
    if residuals {
        let unit = u.symbol(Quantity::Height);
        writeln!(out)?;
        writeln!(
            out,
            "{:>9} {:>10} {:>10} {:>9}",
            "t s",
            format!("log {unit}"),
            format!("model {unit}"),
            format!("resid {unit}")
        )?;
        for r in &fit.residuals {
            let (h, m) = (
                u.convert(Quantity::Height, r.observed_m),
                u.convert(Quantity::Height, r.model_m),
            );
            writeln!(out, "{:9.3} {h:10.2} {m:10.2} {:9.2}", r.time_s, m - h)?;
        }
    }
    Ok(())
}

/// The closing line: the value to give `flight` and `guide`.
fn print_use(
    out: &mut dyn Write,
    u: UnitSystem,
    k: f64,
    cd: Option<f64>,
    diameter_m: Option<f64>,
) -> std::io::Result<()> {
    writeln!(out)?;
    match (cd, diameter_m) {
        (Some(cd), Some(d)) => {
            let unit = u.symbol(Quantity::Diameter);
            let shown = format!("{:.2}", u.convert(Quantity::Diameter, d));
            let shown = shown.trim_end_matches('0').trim_end_matches('.');
            writeln!(
                out,
                "use --cd {cd:.3} (with --diameter {shown}{unit}) in `rocketgram flight` and \
                 `guide`, at this site and model"
            )
        }
        _ => writeln!(
            out,
            "use --k {} in `rocketgram flight`, at this site and model (give --diameter for the \
             Cd that `guide` takes)",
            significant(k, 4)
        ),
    }
}
