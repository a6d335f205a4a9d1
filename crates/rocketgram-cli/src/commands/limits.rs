//! `rocketgram limits`: the safety limits of one motor under a waiver ceiling: the lightest
//! liftoff mass that stays under it per `Cd` (at a body diameter) or `K`, the ceiling's line
//! as Bézier control points (JSON), a delay's band, and a rocket's drag margin
//! ([`rocketgram_core::ceiling`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use rocketgram_core::ceiling::{CeilingLimits, CeilingOptions, MassWindow, ceiling_limits};
use rocketgram_core::nomogram::NomogramOptions;
use rocketgram_core::{FlightConfig, FlightModel, Model, Motor, Named};
use rocketgram_io::rocket_file::{
    RocketValues, launch_conditions, read_rocket_file, rocket_on_motor,
};
use rocketgram_io::units::{self, Quantity, UnitSystem};
use serde::Serialize;

use super::catalog;
use super::setup::{LaunchArgs, named};
use crate::host::Exit;

/// Arguments of `rocketgram limits`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("liftoff").args(["mass", "dry_mass"])))]
pub struct LimitsArgs {
    /// Motor from the catalogue: designation (`J350W`), common name or start of a designation
    #[arg(long, value_name = "MOTOR")]
    pub motor: String,
    /// Manufacturer, to choose between motors of the same name
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// The rocket as a rocket.toml file (its dry mass, body, Cd or Cd table, and its [launch]
    /// site and ceiling); the flags below replace its values
    #[arg(long, value_name = "FILE")]
    pub rocket: Option<PathBuf>,
    /// Liftoff mass, motor loaded: `2.4kg`, `85oz` (bare number: kg)
    #[arg(long, value_name = "MASS", value_parser = units::mass_kg)]
    pub mass: Option<f64>,
    /// Dry mass, without motor (the motor's loaded mass is added): `1.2kg` (bare number: kg)
    #[arg(long, value_name = "MASS", value_parser = units::mass_kg)]
    pub dry_mass: Option<f64>,
    /// Body diameter: `54mm`, `2.6in` (bare number: mm); the table is then by Cd
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub diameter: Option<f64>,
    /// Drag coefficient Cd of the body (needs --diameter or a rocket file)
    #[arg(long, value_name = "CD", value_parser = units::number, conflicts_with = "k")]
    pub cd: Option<f64>,
    /// Drag parameter K = rho A Cd at the launch site, kg/m (instead of --diameter and --cd)
    #[arg(long, value_name = "K", value_parser = units::number, conflicts_with_all = ["diameter", "rocket"], allow_hyphen_values = true)]
    pub k: Option<f64>,
    /// A delay whose band to show: where it fires within the tolerance of the apex: `10s`
    #[arg(long, value_name = "S", value_parser = units::duration_s, allow_hyphen_values = true)]
    pub delay: Option<f64>,
    /// Half width of the delay band, s
    #[arg(long, value_name = "S", value_parser = units::duration_s, default_value_t = rocketgram_core::guide::DELAY_TOLERANCE_S)]
    pub delay_tolerance: f64,
    /// The day's conditions (the ceiling is required here, unless the rocket file has one).
    #[command(flatten)]
    pub launch: LaunchArgs,
    /// Model level
    #[arg(long, value_name = "MODEL", value_parser = named::<Model>(), default_value = "atmosphere")]
    pub model: Model,
    /// Units of the text (JSON is always SI)
    #[arg(long, value_name = "SYSTEM", value_parser = named::<UnitSystem>(), default_value = "metric")]
    pub units: UnitSystem,
    /// Print JSON (with the ceiling line's Bézier control points) instead of text
    #[arg(long)]
    pub json: bool,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Report<'a> {
    motor: MotorSummary<'a>,
    model: &'static str,
    site_altitude_m: f64,
    temperature_offset_k: f64,
    site_density_kg_m3: f64,
    delay_tolerance_s: f64,
    /// The limits: the ceiling's level line with the Bézier control points of each piece, the
    /// table, the delay's band and the rocket's drag margin.
    #[serde(flatten)]
    limits: &'a CeilingLimits,
}

#[derive(Debug, Serialize)]
struct MotorSummary<'a> {
    designation: &'a str,
    manufacturer: &'a str,
    total_impulse_ns: f64,
    loaded_mass_kg: f64,
    delays_s: &'a [f64],
}

/// Runs `rocketgram limits`.
///
/// # Errors
/// No ceiling, an unknown motor, a bad rocket file (naming the file, line and key), a value out
/// of range (naming it and the range), a motor that cannot lift the rocket.
pub fn run(
    args: &LimitsArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
) -> anyhow::Result<Exit> {
    let cat = catalog::open(catalog_dir)?;
    let motor = cat
        .find_in(&args.motor, args.manufacturer.as_deref())?
        .to_motor();
    let base = FlightConfig::new(args.model);
    let file = args.rocket.as_deref().map(read_rocket_file).transpose()?;
    let values = RocketValues {
        liftoff_mass_kg: args.mass,
        dry_mass_kg: args.dry_mass,
        diameter_m: args.diameter,
        cd: args.cd,
        k_kg_m: args.k,
    };
    let given = rocket_on_motor(
        file.as_ref().map(|f| &f.rocket),
        &values,
        motor.loaded_mass_kg,
        &base,
    )?;
    let file_launch = file.as_ref().map(|f| f.launch).unwrap_or_default();
    let launch = launch_conditions(&file_launch, &args.launch.overrides())?;
    let Some(ceiling_m) = launch.ceiling_agl_m else {
        anyhow::bail!(
            "no ceiling: give --ceiling (above the pad: `1500m`, `5000ft`), or a rocket file \
             with `ceiling` in its [launch] table"
        );
    };
    let model = FlightModel::new(&motor, &launch.site, &given.config)?;
    let options = CeilingOptions {
        ceiling_m,
        k_values_kg_m: None,
        diameter_m: given.diameter_m,
        delay_s: args.delay,
        chart: NomogramOptions {
            delay_tolerance_s: args.delay_tolerance,
            ..NomogramOptions::default()
        },
    };
    let limits = ceiling_limits(&motor, &model, &options, given.rocket.as_ref())?;
    let own_k = limits.rocket.map(|r| r.k_kg_m);
    if args.json {
        let report = Report {
            motor: MotorSummary {
                designation: &motor.designation,
                manufacturer: &motor.manufacturer,
                total_impulse_ns: motor.curve.total_impulse_ns(),
                loaded_mass_kg: motor.loaded_mass_kg,
                delays_s: &motor.delays.seconds,
            },
            model: model.model().name(),
            site_altitude_m: launch.site.altitude_m,
            temperature_offset_k: launch.site.temperature_offset_k,
            site_density_kg_m3: model.site_density_kg_m3(),
            delay_tolerance_s: args.delay_tolerance,
            limits: &limits,
        };
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        let text = Text {
            u: args.units,
            motor: &motor,
            model: &model,
            limits: &limits,
            own_k,
            delay_tolerance_s: args.delay_tolerance,
        };
        text.write(out, &launch)?;
    }
    Ok(Exit::Success)
}

/// The text a flyer reads.
struct Text<'a> {
    u: UnitSystem,
    motor: &'a Motor,
    model: &'a FlightModel,
    limits: &'a CeilingLimits,
    own_k: Option<f64>,
    delay_tolerance_s: f64,
}

impl Text<'_> {
    fn height(&self, m: f64) -> String {
        format!(
            "{:.0} {}",
            self.u.convert(Quantity::Height, m),
            self.u.symbol(Quantity::Height)
        )
    }

    fn mass(&self, kg: f64) -> String {
        format!(
            "{:.3} {}",
            self.u.convert(Quantity::Mass, kg),
            self.u.symbol(Quantity::Mass)
        )
    }

    fn windows(&self, w: &[MassWindow]) -> String {
        if w.is_empty() {
            return "none in the chart".to_owned();
        }
        w.iter()
            .map(|w| format!("{} to {}", self.mass(w.from_kg), self.mass(w.to_kg)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn write(
        &self,
        out: &mut dyn Write,
        launch: &rocketgram_core::LaunchConditions,
    ) -> std::io::Result<()> {
        let l = self.limits;
        let (m, u) = (self.motor, self.u);
        writeln!(
            out,
            "{} ({}): I_tot {:.1} N s, loaded {}; ceiling {} above the pad",
            m.designation,
            m.manufacturer,
            m.curve.total_impulse_ns(),
            self.mass(m.loaded_mass_kg),
            self.height(l.ceiling_m)
        )?;
        writeln!(
            out,
            "site {}, temperature offset {:+.1} K, air {:.4} kg/m^3, model {}; chart: liftoff \
             mass {} to {}, K {:.5} to {:.5} kg/m",
            self.height(launch.site.altitude_m),
            launch.site.temperature_offset_k,
            self.model.site_density_kg_m3(),
            self.model.model(),
            self.mass(l.mass.min),
            self.mass(l.mass.max),
            l.k.min,
            l.k.max
        )?;
        writeln!(out)?;
        let delay = l.delay.as_ref().map(|d| d.delay_s);
        let by_cd = l.diameter_m;
        writeln!(
            out,
            "Lightest liftoff mass that stays under the ceiling: every heavier rocket of the \
             chart (up to {}) stays under.",
            self.mass(l.mass.max)
        )?;
        let mut head = Vec::new();
        if let Some(d) = by_cd {
            head.push(format!(
                "Cd at {:.1} {}",
                u.convert(Quantity::Diameter, d),
                u.symbol(Quantity::Diameter)
            ));
        }
        head.push("K kg/m".to_owned());
        head.push("lightest safe mass".to_owned());
        head.push("also under (light rockets)".to_owned());
        if let Some(d) = delay {
            head.push(format!(
                "delay {d} s within ±{} s: mass",
                self.delay_tolerance_s
            ));
        }
        let mut rows = Vec::new();
        for r in &l.table {
            let mut row = Vec::new();
            let own = self.own_k == Some(r.k_kg_m);
            if let Some(cd) = r.cd {
                row.push(format!("{cd:.2}{}", if own { " *" } else { "" }));
                row.push(format!("{:.5}", r.k_kg_m));
            } else {
                row.push(format!("{:.5}{}", r.k_kg_m, if own { " *" } else { "" }));
            }
            row.push(match r.lightest_kg {
                _ if r.every_mass_under => "any mass of the chart".to_owned(),
                Some(kg) => self.mass(kg),
                None => "none in the chart".to_owned(),
            });
            // A window of the light branch: under while lighter than its end.
            let light = r
                .under_kg
                .iter()
                .filter(|w| r.lightest_kg != Some(w.from_kg))
                .map(|w| format!("below {}", self.mass(w.to_kg)))
                .collect::<Vec<_>>();
            row.push(if light.is_empty() {
                "-".to_owned()
            } else {
                light.join(", ")
            });
            if delay.is_some() {
                row.push(self.windows(&r.delay_window_kg));
            }
            rows.push(row);
        }
        write_columns(out, &head, &rows)?;
        if self.own_k.is_some() {
            writeln!(out, "  * the rocket's own drag")?;
        }
        if let Some(r) = &l.rocket {
            writeln!(out)?;
            let drag = match r.cd {
                Some(cd) => format!("Cd {cd} (K {:.5} kg/m)", r.k_kg_m),
                None => format!("K {:.5} kg/m", r.k_kg_m),
            };
            let (side, by) = if r.over {
                ("OVER", r.apogee_m - l.ceiling_m)
            } else {
                ("under", l.ceiling_m - r.apogee_m)
            };
            writeln!(
                out,
                "Rocket: liftoff mass {}, {drag}: apogee {}, {} {side} the ceiling.",
                self.mass(r.liftoff_mass_kg),
                self.height(r.apogee_m),
                self.height(by)
            )?;
            let at = |k: f64| match r.cd_at_ceiling {
                Some(cd) => format!("Cd {cd:.3} (K {k:.5} kg/m)"),
                None => format!("K {k:.5} kg/m"),
            };
            match (r.k_at_ceiling_kg_m, r.relative_error) {
                (None, _) => writeln!(
                    out,
                    "  Any Cd stays under: even without drag the apogee is {}.",
                    self.height(r.vacuum_apogee_m)
                )?,
                (Some(k), Some(e)) if r.over => writeln!(
                    out,
                    "  It reaches the ceiling at {}: the drag would have to be {:.1} % higher \
                     to stay under.",
                    at(k),
                    100.0 * e
                )?,
                (Some(k), Some(e)) => writeln!(
                    out,
                    "  It reaches the ceiling at {}: the Cd may be up to {:.1} % lower than \
                     stated and still stay under.",
                    at(k),
                    -100.0 * e
                )?,
                (Some(k), None) => writeln!(out, "  It reaches the ceiling at {}.", at(k))?,
            }
        }
        if let Some(d) = &l.delay {
            writeln!(
                out,
                "\nDelay {} s: fires within ±{} s of the apex between the coast-time lines {} s \
                 and {} s (--json has their Bézier control points).",
                d.delay_s, d.tolerance_s, d.early_edge.target, d.late_edge.target
            )?;
        }
        writeln!(
            out,
            "\nThe ceiling's line on the chart has {} piece{}; --json gives its Bézier control \
             points.",
            l.line.pieces.len(),
            if l.line.pieces.len() == 1 { "" } else { "s" }
        )?;
        Ok(())
    }
}

/// Writes `rows` under `head` in columns, left-aligned.
fn write_columns(
    out: &mut dyn Write,
    head: &[String],
    rows: &[Vec<String>],
) -> std::io::Result<()> {
    let mut width: Vec<usize> = head.iter().map(|h| h.chars().count()).collect();
    for row in rows {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::from("  ");
        for (i, c) in cells.iter().enumerate() {
            s.push_str(c);
            s.push_str(&" ".repeat(width[i].saturating_sub(c.chars().count()) + 2));
        }
        s.trim_end().to_owned()
    };
    writeln!(out, "{}", line(head))?;
    for row in rows {
        writeln!(out, "{}", line(row))?;
    }
    Ok(())
}
