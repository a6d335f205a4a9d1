//! `rocketgram flight`: apogee and time to apogee of one rocket on one motor.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use rocketgram_core::error::Num;
use rocketgram_core::guide::ApexRange;
use rocketgram_core::{
    Drag, Flight, FlightModel, FlightStatus, FlightWarning, LaunchSite, Motor, Named, Rocket,
};
use rocketgram_io::Warning;
use serde::Serialize;

use super::catalog;
use super::setup::SetupArgs;
use crate::host::Exit;
use crate::units;

/// Arguments of `rocketgram flight`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("motor_source").required(true).args(["motor", "motor_file"])))]
#[command(group(clap::ArgGroup::new("drag").required(true).args(["k", "diameter"])))]
#[command(group(clap::ArgGroup::new("coefficient").args(["cd", "cd_table"])))]
pub struct FlightArgs {
    /// The motor.
    #[command(flatten)]
    pub motor: MotorSource,
    /// Liftoff mass, motor loaded: `4.5kg`, `4500g`, `9.9lb`, `160oz` (bare number: kg)
    #[arg(long, value_name = "MASS", value_parser = units::mass_kg)]
    pub mass: f64,
    /// Body diameter: `120mm`, `4.75in` (bare number: mm); needs --cd or --cd-table
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m, requires = "coefficient")]
    pub diameter: Option<f64>,
    /// Drag coefficient Cd of the body
    #[arg(long, value_name = "CD", value_parser = units::number, requires = "diameter")]
    pub cd: Option<f64>,
    /// Cd(Mach) table instead of --cd: a Mach/Cd CSV, a RASAero II or OpenRocket export (K uses
    /// its low-Mach Cd)
    #[arg(long, value_name = "FILE", requires = "diameter")]
    pub cd_table: Option<PathBuf>,
    /// Uncertainty of Cd (or of K): `10%` or an absolute `0.05`; adds the apogee and time range
    #[arg(long, value_name = "AMOUNT", value_parser = fraction)]
    pub cd_uncertainty: Option<units::Amount>,
    /// Uncertainty of the mass: `50g`, `2oz` or `2%`; adds the apogee and time range
    #[arg(long, value_name = "AMOUNT", value_parser = mass_amount)]
    pub mass_uncertainty: Option<units::Amount>,
    /// Drag parameter K = rho A Cd at the launch site, kg/m (instead of --diameter and --cd)
    #[arg(long, value_name = "K", value_parser = units::number)]
    pub k: Option<f64>,
    /// Site and model.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Also print the sampled trajectory (t, h, v, a, m, Mach)
    #[arg(long)]
    pub trajectory: bool,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

fn fraction(s: &str) -> Result<units::Amount, String> {
    units::amount(s, units::number)
}

fn mass_amount(s: &str) -> Result<units::Amount, String> {
    units::amount(s, units::mass_kg)
}

/// The motor a one-rocket command flies (`flight`, `calibrate`): from the catalogue or a data
/// file. The command requires one of `--motor` and `--motor-file` (its `motor_source` group).
#[derive(Debug, Args)]
pub struct MotorSource {
    /// Motor from the catalogue: designation (`J350W`), common name or start of a designation
    #[arg(long, value_name = "MOTOR")]
    pub motor: Option<String>,
    /// Manufacturer, to choose between motors of the same name
    #[arg(long, value_name = "NAME", requires = "motor")]
    pub manufacturer: Option<String>,
    /// A motor data file (.eng or .rse) instead of a catalogue motor
    #[arg(long, value_name = "FILE")]
    pub motor_file: Option<PathBuf>,
}

impl MotorSource {
    /// The motor from `--motor-file` (with the parser's warnings about the file, also printed
    /// on stderr: the flight uses the file as it was accepted, so the user must see what was
    /// changed or looks wrong) or the catalogue (`--motor`, `--manufacturer`).
    ///
    /// # Errors
    /// A file that cannot be read or parsed; no catalogue; an unknown or ambiguous motor.
    pub(crate) fn load(&self, catalog_dir: Option<&Path>) -> anyhow::Result<(Motor, Vec<Warning>)> {
        motor_of(
            self.motor.as_deref(),
            self.manufacturer.as_deref(),
            self.motor_file.as_deref(),
            catalog_dir,
        )
    }
}

fn motor_of(
    motor: Option<&str>,
    manufacturer: Option<&str>,
    motor_file: Option<&Path>,
    catalog_dir: Option<&Path>,
) -> anyhow::Result<(Motor, Vec<Warning>)> {
    if let Some(path) = motor_file {
        let file = rocketgram_io::read_motor_file(path)?;
        let name = file.name.clone();
        let manufacturer = file.manufacturer.clone();
        let warnings = file.warnings.clone();
        for w in &warnings {
            eprintln!("warning: {}: {}", path.display(), w.message);
        }
        return Ok((file.to_motor(&name, &manufacturer), warnings));
    }
    let cat = catalog::open(catalog_dir)?;
    let found = cat.find_in(motor.unwrap_or_default(), manufacturer);
    Ok((found?.to_motor(), Vec::new()))
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Report<'a> {
    motor: MotorSummary<'a>,
    model: &'static str,
    site_altitude_m: f64,
    site_density_kg_m3: f64,
    #[serde(flatten)]
    flight: &'a Flight,
    /// The range over the stated uncertainty (`--cd-uncertainty`, `--mass-uncertainty`).
    range: Option<ApexRange>,
    /// The parser's warnings about `--motor-file` (kind and message); empty for a catalogue
    /// motor.
    warnings: &'a [Warning],
}

/// The motor's numbers in `--json` (`flight`, `calibrate`).
#[derive(Debug, Serialize)]
pub(crate) struct MotorSummary<'a> {
    designation: &'a str,
    manufacturer: &'a str,
    total_impulse_ns: f64,
    average_thrust_n: f64,
    burn_time_s: f64,
    propellant_mass_kg: f64,
    loaded_mass_kg: f64,
    delays_s: &'a [f64],
    plugged: bool,
}

impl<'a> MotorSummary<'a> {
    pub(crate) fn of(motor: &'a Motor) -> Self {
        Self {
            designation: &motor.designation,
            manufacturer: &motor.manufacturer,
            total_impulse_ns: motor.curve.total_impulse_ns(),
            average_thrust_n: motor.curve.average_thrust_n(),
            burn_time_s: motor.curve.burn_time_s(),
            propellant_mass_kg: motor.propellant_mass_kg,
            loaded_mass_kg: motor.loaded_mass_kg,
            delays_s: &motor.delays.seconds,
            plugged: motor.delays.plugged,
        }
    }
}

/// Runs `rocketgram flight`.
///
/// # Errors
/// Unknown motor, invalid values (naming the parameter and its allowed range), numerical
/// failure.
pub fn run(
    args: &FlightArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
) -> anyhow::Result<Exit> {
    let (motor, warnings) = args.motor.load(catalog_dir)?;
    let (site, mut config) = args.setup.site_and_config();
    let model = config.model;
    let table = args
        .cd_table
        .as_deref()
        .map(|p| rocketgram_io::drag_table::read_drag_table(p, None))
        .transpose()?;
    let drag = match (args.k, args.diameter, args.cd, &table) {
        (Some(k), _, _, _) => Drag::K(k),
        (None, Some(diameter_m), Some(cd), _) => Drag::Body { diameter_m, cd },
        (None, Some(diameter_m), None, Some(t)) => {
            config.drag_shape = Some(t.power_off.shape());
            Drag::Body {
                diameter_m,
                cd: t.power_off.cd_low_mach(),
            }
        }
        _ => anyhow::bail!("give the drag as --k, or as --diameter with --cd or --cd-table"),
    };
    let rocket = Rocket {
        liftoff_mass_kg: args.mass,
        drag,
    };
    let prepared = FlightModel::new(&motor, &site, &config)?;
    let flight = prepared.simulate(&rocket, args.trajectory)?;
    let range = uncertainty_range(args, &prepared, &rocket, &flight)?;
    if args.json {
        let report = Report {
            motor: MotorSummary::of(&motor),
            model: model.name(),
            site_altitude_m: site.altitude_m,
            site_density_kg_m3: prepared.site_density_kg_m3(),
            flight: &flight,
            range,
            warnings: &warnings,
        };
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        print_text(out, &motor, &args.drag_text(), &prepared, &site, &flight)?;
        if let Some(r) = &range {
            print_range(out, r)?;
        }
        if let Some(t) = &table {
            writeln!(out, "drag table {} ({}):", t.path.display(), t.format)?;
            for note in t.describe() {
                writeln!(out, "  {note}")?;
            }
            if flight.apex.max_mach > t.power_off.end_mach() {
                writeln!(
                    out,
                    "warning: the flight reaches Mach {:.2}, beyond the table's last Mach {}: its last Cd was held",
                    flight.apex.max_mach,
                    t.power_off.end_mach()
                )?;
            }
        }
    }
    Ok(Exit::Success)
}

/// The range over `--cd-uncertainty` and `--mass-uncertainty`, if either is given.
fn uncertainty_range(
    args: &FlightArgs,
    model: &FlightModel,
    rocket: &Rocket,
    flight: &Flight,
) -> anyhow::Result<Option<ApexRange>> {
    let Some((mass, k)) = rocketgram_io::rocket_file::uncertainty_box(
        rocket,
        flight.k_site_kg_m,
        args.cd_uncertainty,
        args.mass_uncertainty,
    )?
    else {
        return Ok(None);
    };
    if flight.apex.status != FlightStatus::Apex {
        anyhow::bail!("no uncertainty range: the rocket reaches no apex");
    }
    Ok(rocketgram_core::guide::apex_range(model, mass, k)?)
}

fn print_range(out: &mut dyn Write, r: &ApexRange) -> std::io::Result<()> {
    writeln!(
        out,
        "  range         over mass {:.3}..{:.3} kg and K {:.5}..{:.5} kg/m ({} flights):",
        r.liftoff_mass_kg.0, r.liftoff_mass_kg.1, r.k_kg_m.0, r.k_kg_m.1, r.flights
    )?;
    for (name, iv, unit) in [
        ("apogee", r.apogee_m, "m"),
        ("apex time", r.apex_time_s, "s"),
        ("ideal delay", r.coast_time_s, "s"),
    ] {
        writeln!(
            out,
            "    {name:<12} {:.2} to {:.2} {unit} ({}: {})",
            iv.low,
            iv.high,
            iv.method,
            rocketgram_core::Named::description(iv.method)
        )?;
    }
    Ok(())
}

impl FlightArgs {
    fn drag_text(&self) -> String {
        match (self.k, self.diameter, self.cd) {
            (Some(_), _, _) => "K given".to_owned(),
            (None, Some(d), Some(cd)) => format!("{:.1} mm body, Cd {cd}", d * 1e3),
            (None, Some(d), None) => format!("{:.1} mm body, Cd table", d * 1e3),
            _ => String::new(),
        }
    }
}

/// `x` with `decimals` decimals, or by the messages' rule ([`Num`]) when it is huge (a mass of
/// 1e300 kg is not 301 digits).
fn fixed(x: f64, decimals: usize) -> String {
    if x.abs() < 1e9 {
        format!("{x:.decimals$}")
    } else {
        Num(x).to_string()
    }
}

/// The motor's line of the text output (`flight`, `calibrate`).
pub(crate) fn print_motor(out: &mut dyn Write, motor: &Motor) -> std::io::Result<()> {
    let c = &motor.curve;
    writeln!(
        out,
        "{} ({}): I_tot {:.1} N s, F_avg {:.1} N, t_B {:.2} s, propellant {:.0} g, loaded {:.0} g",
        motor.designation,
        motor.manufacturer,
        c.total_impulse_ns(),
        c.average_thrust_n(),
        c.burn_time_s(),
        motor.propellant_mass_kg * 1e3,
        motor.loaded_mass_kg * 1e3
    )
}

fn print_text(
    out: &mut dyn Write,
    motor: &Motor,
    drag_text: &str,
    prepared: &FlightModel,
    site: &LaunchSite,
    flight: &Flight,
) -> std::io::Result<()> {
    let a = &flight.apex;
    print_motor(out, motor)?;
    writeln!(
        out,
        "rocket: liftoff mass {} kg, K = {} kg/m ({drag_text}); site {:.0} m, rho {:.4} kg/m^3; model {}",
        fixed(flight.liftoff_mass_kg, 3),
        fixed(flight.k_site_kg_m, 5),
        site.altitude_m,
        prepared.site_density_kg_m3(),
        prepared.model()
    )?;
    writeln!(out)?;
    match a.status {
        FlightStatus::NoLiftoff => {
            writeln!(
                out,
                "DOES NOT LIFT OFF: thrust never exceeds the weight (thrust-to-weight {:.2})",
                a.thrust_to_weight
            )?;
            return Ok(());
        }
        FlightStatus::SinksBeforeBurnout => {
            writeln!(
                out,
                "SINKS BACK: the rocket stops climbing before burnout (highest point {:.1} m at {:.2} s)",
                a.h_s, a.t_s
            )?;
            return Ok(());
        }
        FlightStatus::Apex => {}
    }
    writeln!(
        out,
        "  liftoff       t_0 = {:8.3} s    thrust/weight {:.1}",
        a.t_0, a.thrust_to_weight
    )?;
    writeln!(
        out,
        "  burnout       t_B = {:8.3} s    h_B = {:8.1} m    v_B = {:.1} m/s",
        a.t_b, a.h_b, a.v_b
    )?;
    writeln!(
        out,
        "  apex          t_S = {:8.3} s    h_S = {:8.1} m",
        a.t_s, a.h_s
    )?;
    writeln!(
        out,
        "  max velocity  {:.1} m/s (Mach {:.2})",
        a.max_velocity_m_s, a.max_mach
    )?;
    let delay = match (flight.nearest_delay_s, flight.delay_error_s) {
        (Some(d), Some(e)) if e.abs() < 0.05 => {
            format!("nearest sold delay {d} s fires at the apex")
        }
        (Some(d), Some(e)) if e > 0.0 => {
            format!("nearest sold delay {d} s fires {e:.1} s after the apex")
        }
        (Some(d), Some(e)) => format!("nearest sold delay {d} s fires {:.1} s before the apex", -e),
        _ if motor.delays.plugged => "the motor is sold plugged only (no delays)".to_owned(),
        _ => "no delays known for this motor".to_owned(),
    };
    writeln!(
        out,
        "  ideal delay   t_S - t_B = {:.1} s; {delay}",
        flight.ideal_delay_s
    )?;
    for w in &flight.warnings {
        match w {
            FlightWarning::LowThrustToWeight { ratio } => writeln!(
                out,
                "warning: liftoff thrust-to-weight {ratio:.1} is below 5, the usual safety minimum"
            )?,
            FlightWarning::HighMachConstantDrag { mach } => writeln!(
                out,
                "warning: maximum Mach {mach:.2} is above 0.8, where a constant Cd is not credible"
            )?,
        }
    }
    if !flight.trajectory.is_empty() {
        writeln!(out)?;
        writeln!(
            out,
            "{:>9} {:>10} {:>9} {:>9} {:>8} {:>6}",
            "t s", "h m", "v m/s", "a m/s2", "m kg", "Mach"
        )?;
        for s in &flight.trajectory {
            writeln!(
                out,
                "{:9.4} {:10.2} {:9.2} {:9.2} {:8.4} {:6.3}",
                s.time_s, s.h_m, s.v_m_s, s.a_m_s2, s.mass_kg, s.mach
            )?;
        }
    }
    Ok(())
}
