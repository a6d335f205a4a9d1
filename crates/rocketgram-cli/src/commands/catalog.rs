//! `rocketgram catalog list|show|check|fetch`.

use std::io::Write;
use std::path::Path;

use clap::{Args, Subcommand};
use rocketgram_core::ImpulseClass;
use rocketgram_io::catalog::{
    Catalog, CatalogCurve, CatalogMotor, DIAMETER_TOLERANCE_MM, Filter, locate,
};
use rocketgram_io::{FileFormat, WarningKind};
use serde::Serialize;

use super::fetch;
use crate::host::Exit;
use crate::units;

/// Arguments of `rocketgram catalog`.
#[derive(Debug, Args)]
pub struct CatalogArgs {
    /// What to do with the catalogue.
    #[command(subcommand)]
    pub command: CatalogCommand,
}

/// `rocketgram catalog` subcommands.
#[derive(Debug, Subcommand)]
pub enum CatalogCommand {
    /// List motors as a table, optionally filtered
    List(ListArgs),
    /// Everything about one motor: metadata, delays, every data file and which one is used
    Show(ShowArgs),
    /// Load the whole catalogue and report counts, warnings and the entries not used (exit
    /// status 1 if any file was rejected or skipped)
    Check,
    /// Download motor files from ThrustCurve.org
    Fetch(fetch::FetchArgs),
}

/// Arguments of `rocketgram catalog list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// Only this manufacturer (name or abbreviation, case-insensitive: `AeroTech`, `CTI`... as
    /// `rocketgram catalog list` shows them)
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// Only this impulse class (`A`..`O`, `1/2A`, ...)
    #[arg(long, value_name = "CLASS", value_parser = parse_class)]
    pub class: Option<ImpulseClass>,
    /// Only this motor diameter, ±0.6 mm: `38`, `38mm`, `1.5in`, `2.9cm` (a bare number is mm,
    /// as motor diameters are quoted)
    #[arg(long, value_name = "LENGTH", value_parser = units::diameter_m)]
    pub diameter: Option<f64>,
    /// Print JSON (an array of rows) instead of a table
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rocketgram catalog show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Designation (`J350W`), common name (`J350`) or the start of a designation
    #[arg(value_name = "MOTOR")]
    pub motor: String,
    /// Manufacturer, to choose between motors of the same name
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// Print the motor as JSON
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn parse_class(s: &str) -> Result<ImpulseClass, String> {
    s.parse().map_err(|e: rocketgram_core::Error| e.to_string())
}

/// Runs `rocketgram catalog ...`.
///
/// # Errors
/// Whatever the subcommand fails with.
pub fn run(args: CatalogArgs, catalog: Option<&Path>, out: &mut dyn Write) -> anyhow::Result<Exit> {
    match args.command {
        CatalogCommand::List(a) => list(&a, &open(catalog)?, out),
        CatalogCommand::Show(a) => show(&a, &open(catalog)?, out),
        CatalogCommand::Check => check(&open(catalog)?, out),
        CatalogCommand::Fetch(f) => fetch::run(f, catalog, out),
    }
}

/// Finds (`--catalog`, `$ROCKETGRAM_CATALOG`, `./catalog`: [`locate`]) and loads the
/// catalogue.
///
/// # Errors
/// No catalogue found, or it cannot be read.
pub fn open(catalog: Option<&Path>) -> anyhow::Result<Catalog> {
    Ok(Catalog::open(&locate(catalog)?)?)
}

/// One line of `catalog list`.
#[derive(Debug, Serialize)]
struct Row<'a> {
    designation: &'a str,
    manufacturer: &'a str,
    manufacturer_abbrev: &'a str,
    common_name: &'a str,
    motor_id: Option<&'a str>,
    class: ImpulseClass,
    diameter_mm: f64,
    total_impulse_ns: f64,
    average_thrust_n: f64,
    burn_time_s: f64,
    delays: String,
    curves: usize,
}

impl<'a> Row<'a> {
    fn new(m: &'a CatalogMotor) -> Self {
        let c = m.selected();
        Self {
            designation: &m.designation,
            manufacturer: &m.manufacturer,
            manufacturer_abbrev: &m.manufacturer_abbrev,
            common_name: &m.common_name,
            motor_id: m.motor_id.as_deref(),
            class: m.impulse_class,
            diameter_mm: m.diameter_mm,
            total_impulse_ns: c.total_impulse_ns,
            average_thrust_n: c.average_thrust_n,
            burn_time_s: c.burn_time_s,
            delays: m.delays.list(),
            curves: m.curves().len(),
        }
    }
}

fn list(args: &ListArgs, cat: &Catalog, out: &mut dyn Write) -> anyhow::Result<Exit> {
    let filter = Filter {
        manufacturer: args.manufacturer.clone(),
        class: args.class,
        diameter_mm: args.diameter.map(|d| d * 1e3),
    };
    if let Some(m) = &args.manufacturer {
        cat.check_manufacturer(m)?;
    }
    let motors = cat.select(&filter);
    let rows: Vec<Row> = motors.iter().map(|m| Row::new(m)).collect();
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &rows)?;
        writeln!(out)?;
        return Ok(Exit::Success);
    }
    let header = [
        "designation",
        "manufacturer",
        "class",
        "dia mm",
        "I_tot N s",
        "F_avg N",
        "t_B s",
        "delays s",
        "curves",
    ];
    let cells: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            [
                r.designation.to_owned(),
                r.manufacturer.to_owned(),
                r.class.to_string(),
                format!("{:.1}", r.diameter_mm),
                format!("{:.1}", r.total_impulse_ns),
                format!("{:.1}", r.average_thrust_n),
                format!("{:.2}", r.burn_time_s),
                r.delays.clone(),
                r.curves.to_string(),
            ]
        })
        .collect();
    let mut width = header.map(str::len);
    for row in &cells {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    // Text columns left-aligned, numbers right-aligned.
    let numeric = [false, false, false, true, true, true, true, false, true];
    let line = |cells: &[String]| -> String {
        let parts: Vec<String> = cells
            .iter()
            .zip(width)
            .zip(numeric)
            .map(|((c, w), num)| {
                if num {
                    format!("{c:>w$}")
                } else {
                    format!("{c:<w$}")
                }
            })
            .collect();
        parts.join("  ").trim_end().to_owned()
    };
    writeln!(out, "{}", line(&header.map(str::to_owned)))?;
    for row in &cells {
        writeln!(out, "{}", line(row))?;
    }
    let curves: usize = rows.iter().map(|r| r.curves).sum();
    let mut makers: Vec<&str> = rows.iter().map(|r| r.manufacturer).collect();
    makers.sort_unstable();
    makers.dedup();
    writeln!(
        out,
        "{} motors ({} curves, {} manufacturers) of {} in {}",
        rows.len(),
        curves,
        makers.len(),
        cat.motors().len(),
        cat.root().display()
    )?;
    if let Some(d) = filter.diameter_mm {
        writeln!(out, "diameter {d:.1} mm ± {DIAMETER_TOLERANCE_MM} mm")?;
    }
    let rejected = cat.stats().rejected_motor_files;
    if rejected > 0 {
        writeln!(
            out,
            "{rejected} files could not be read; `rocketgram catalog check` lists them"
        )?;
    }
    Ok(Exit::Success)
}

fn show(args: &ShowArgs, cat: &Catalog, out: &mut dyn Write) -> anyhow::Result<Exit> {
    let m = cat.find_in(&args.motor, args.manufacturer.as_deref())?;
    if args.json {
        serde_json::to_writer_pretty(&mut *out, m)?;
        writeln!(out)?;
        return Ok(Exit::Success);
    }
    writeln!(
        out,
        "{} ({}, {})",
        m.designation, m.manufacturer, m.manufacturer_abbrev
    )?;
    let field = |out: &mut dyn Write, k: &str, v: &str| writeln!(out, "  {k:<14} {v}");
    field(
        out,
        "motor id",
        m.motor_id.as_deref().unwrap_or("- (no metadata)"),
    )?;
    field(out, "common name", &m.common_name)?;
    field(out, "class", &m.impulse_class.to_string())?;
    field(
        out,
        "size",
        &format!("{} mm x {} mm", m.diameter_mm, m.length_mm),
    )?;
    field(out, "type", m.motor_type.as_deref().unwrap_or("-"))?;
    field(
        out,
        "delays",
        &format!("{} (from \"{}\")", m.delays.text(), m.delays_raw),
    )?;
    field(out, "folder", &m.folder)?;
    if let Some(meta) = &m.metadata {
        let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |v| format!("{v} {unit}"));
        field(
            out,
            "metadata",
            &format!(
                "I_tot {} N s, t_B {} s, F_avg {} N, F_max {}, propellant {}, total {}",
                meta.tot_impulse_ns,
                meta.burn_time_s,
                meta.avg_thrust_n,
                opt(meta.max_thrust_n, "N"),
                opt(meta.prop_weight_g, "g"),
                opt(meta.total_weight_g, "g"),
            ),
        )?;
        if let Some(case) = &meta.case_info {
            field(out, "case", case)?;
        }
        if let Some(prop) = &meta.prop_info {
            field(out, "propellant", prop)?;
        }
    }
    writeln!(
        out,
        "  curves ({}; * = selected: certified > manufacturer > user data, then RockSim, then \
         simfile id)",
        m.curves().len()
    )?;
    for c in m.curves() {
        show_curve(c, out)?;
    }
    Ok(Exit::Success)
}

fn show_curve(c: &CatalogCurve, out: &mut dyn Write) -> std::io::Result<()> {
    let f = &c.file;
    writeln!(
        out,
        "  {} {:<7} {:<7} {}",
        if c.selected { "*" } else { " " },
        c.format.name(),
        c.source.name(),
        c.path.display()
    )?;
    writeln!(
        out,
        "      I_tot {:.2} N s (class {}), t_B {:.3} s, F_avg {:.1} N, F_max {:.1} N, {} points",
        c.total_impulse_ns,
        c.impulse_class,
        c.burn_time_s,
        c.average_thrust_n,
        c.peak_thrust_n,
        f.curve.times_s().len()
    )?;
    writeln!(
        out,
        "      file says: name {}, manufacturer {}, {} mm x {} mm, propellant {:.1} g, loaded {:.1} g, \
         delays \"{}\" ({}){}",
        f.name,
        f.manufacturer,
        f.diameter_mm,
        f.length_mm,
        f.propellant_mass_kg * 1e3,
        f.total_mass_kg * 1e3,
        f.delays_raw,
        f.delays.text(),
        if f.mass_curve.is_some() {
            ", mass curve"
        } else {
            ""
        }
    )?;
    for w in c.warnings() {
        writeln!(out, "      warning {}: {}", kind_name(w.kind), w.message)?;
    }
    Ok(())
}

fn check(cat: &Catalog, out: &mut dyn Write) -> anyhow::Result<Exit> {
    let s = cat.stats();
    let (mut eng, mut rse) = (0, 0);
    for c in cat.motors().iter().flat_map(CatalogMotor::curves) {
        match c.format {
            FileFormat::Rasp => eng += 1,
            FileFormat::RockSim => rse += 1,
        }
    }
    writeln!(out, "catalogue {}", cat.root().display())?;
    writeln!(out, "  motor files found   {}", s.motor_files)?;
    writeln!(
        out,
        "  loaded              {} (.eng {eng}, .rse {rse})",
        s.loaded
    )?;
    writeln!(out, "  rejected            {}", s.rejected_motor_files)?;
    if s.skipped_entries > 0 {
        writeln!(
            out,
            "  skipped             {} (links, not regular files, unreadable folders: not read)",
            s.skipped_entries
        )?;
    }
    if s.rejected_metadata_files > 0 {
        writeln!(
            out,
            "  metadata rejected   {} (loaded without it)",
            s.rejected_metadata_files
        )?;
    }
    writeln!(
        out,
        "  motors              {} ({} with metadata, {} from their files only)",
        s.motors,
        s.motors_with_metadata,
        s.motors - s.motors_with_metadata
    )?;
    let total = |v: &[(WarningKind, usize)]| v.iter().map(|(_, n)| n).sum::<usize>();
    writeln!(out, "  file warnings       {}", total(&s.file_warnings))?;
    for (kind, n) in &s.file_warnings {
        writeln!(out, "    {:<26} {n}", kind_name(*kind))?;
    }
    writeln!(
        out,
        "  catalogue warnings  {} (curve vs metadata)",
        total(&s.catalog_warnings)
    )?;
    for (kind, n) in &s.catalog_warnings {
        writeln!(out, "    {:<26} {n}", kind_name(*kind))?;
    }
    if !cat.rejected().is_empty() {
        writeln!(out, "not used (rejected or skipped):")?;
        for r in cat.rejected() {
            writeln!(out, "  {}", r.error)?;
        }
    }
    Ok(if cat.rejected().is_empty() {
        Exit::Success
    } else {
        Exit::Failure
    })
}

fn kind_name(k: WarningKind) -> String {
    format!("{k:?}")
}
