//! The motor guide's outputs: a readable table, CSV and JSON ([`GuideReport`] of the core).
//!
//! SI inside; the table and the CSV show heights, masses, diameters and speeds in the chosen
//! [`UnitSystem`] (`--units imperial`: ft, lb, oz, in, ft/s; accelerations in g either way).
//! JSON is always SI, the core's field names with their unit suffixes.

use std::io::Write;

use rocketgram_core::guide::{Concern, GuideEntry, GuideReport, RangeMethod};
use rocketgram_core::{DelayKind, FlightStatus, Named, STANDARD_GRAVITY};
use serde::Serialize;

use crate::drag_table::DragTableFile;
use crate::units::{Quantity, UnitSystem};

/// Version of the guide's JSON layout.
pub const GUIDE_JSON_VERSION: u32 = 1;

/// A short status label for the table.
fn short(c: &Concern, u: UnitSystem) -> String {
    match c {
        Concern::NoLiftoff { .. } => "no liftoff".to_owned(),
        Concern::SinksBeforeBurnout => "sinks".to_owned(),
        Concern::LowThrustToWeight { ratio, .. } => format!("T/W {ratio:.1}"),
        Concern::SlowOffRail { speed_m_s, .. } => format!(
            "rail {:.1} {}",
            u.convert(Quantity::Speed, *speed_m_s),
            u.symbol(Quantity::Speed)
        ),
        Concern::NeverLeavesRail { .. } => "stays on rail".to_owned(),
        Concern::OverCeiling { .. } => "over ceiling".to_owned(),
        Concern::MayExceedCeiling { .. } => "may pass ceiling".to_owned(),
        Concern::HighMachConstantCd { mach, .. } => format!("Mach {mach:.2}"),
        Concern::NoDelayNear {
            ideal_s, nearest_s, ..
        } => format!("delay {:+.1} s", nearest_s - ideal_s),
        Concern::PluggedOnly => "plugged".to_owned(),
        Concern::NoDelays => "no delays".to_owned(),
        Concern::Failed { .. } => "failed".to_owned(),
    }
}

/// `1234` with thousands separators.
fn thousands(v: f64) -> String {
    let r = v.round();
    // Guide values are far below 2^53.
    #[allow(clippy::cast_possible_truncation)]
    let n = r.abs() as i64;
    let digits = n.to_string();
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(ch);
    }
    if r < 0.0 { format!("-{out}") } else { out }
}

fn seconds(list: &[f64]) -> String {
    list.iter()
        .map(|d| format!("{d}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The usable delays as the table shows them: sold ones, then `+` the drilled ones; a list
/// that may include drilled delays ends with `~`.
fn delays_text(e: &GuideEntry) -> String {
    let d = &e.delays;
    let mut s = match (&d.sold_s, d.origin) {
        _ if d.delays_s.is_empty() => String::new(),
        (Some(sold), _) => {
            let drilled: Vec<f64> = d
                .delays_s
                .iter()
                .copied()
                .filter(|x| !sold.iter().any(|s| (s - x).abs() < 1e-9))
                .collect();
            if drilled.is_empty() {
                seconds(sold)
            } else {
                format!("{} +{}", seconds(sold), seconds(&drilled))
            }
        }
        (None, _) => format!("{}~", seconds(&d.delays_s)),
    };
    if d.plugged {
        if !s.is_empty() {
            s.push(',');
        }
        s.push('P');
    }
    s
}

fn kind_mark(k: DelayKind) -> &'static str {
    match k {
        DelayKind::Sold => "",
        DelayKind::Drilled => "+",
        DelayKind::Listed => "~",
    }
}

fn method_mark(m: RangeMethod) -> &'static str {
    match m {
        RangeMethod::Corners => "",
        RangeMethod::EdgeSearch => "e",
        RangeMethod::Sampled => "s",
    }
}

/// What the table and the JSON say about where the rocket came from.
#[derive(Debug, Clone, Default)]
pub struct ReportSource<'a> {
    /// The rocket file, if any.
    pub rocket_file: Option<&'a std::path::Path>,
    /// The drag table, if any.
    pub drag_table: Option<&'a DragTableFile>,
    /// Motors considered (fitting and passing the filters), and in the catalogue.
    pub catalogue_motors: Option<usize>,
}

/// The header lines: rocket, site, limits, drag table notes.
fn header(r: &GuideReport, u: UnitSystem, src: &ReportSource<'_>) -> Vec<String> {
    let rk = &r.rocket;
    let h = |m: f64| u.convert(Quantity::Height, m);
    let hu = u.symbol(Quantity::Height);
    let mass = |kg: f64| {
        format!(
            "{:.3} {}",
            u.convert(Quantity::Mass, kg),
            u.symbol(Quantity::Mass)
        )
    };
    let dia = |m: f64| {
        format!(
            "{:.1} {}",
            u.convert(Quantity::Diameter, m),
            u.symbol(Quantity::Diameter)
        )
    };
    let mut lines = Vec::new();
    let name = rk
        .name
        .as_deref()
        .map_or_else(String::new, |n| format!(" \"{n}\""));
    let cd = match &rk.drag {
        rocketgram_core::RocketDrag::Constant { cd } => format!("Cd {cd}"),
        rocketgram_core::RocketDrag::Table { power_off, .. } => format!(
            "Cd table ({} points to Mach {}, {} at low Mach)",
            power_off.len(),
            power_off.end_mach(),
            power_off.cd_low_mach()
        ),
    };
    let mut unc = Vec::new();
    if rk.cd_uncertainty > 0.0 {
        unc.push(format!("Cd ±{:.3}", rk.cd_uncertainty));
    }
    if rk.dry_mass_uncertainty_kg > 0.0 {
        unc.push(format!(
            "dry mass ±{:.0} {}",
            u.convert(Quantity::SmallMass, rk.dry_mass_uncertainty_kg),
            u.symbol(Quantity::SmallMass)
        ));
    }
    lines.push(format!(
        "rocket{name}: dry {}, body {}, {cd}{}, mount {}{}, rail {:.2} {hu}",
        mass(rk.dry_mass_kg),
        dia(rk.diameter_m),
        if unc.is_empty() {
            String::new()
        } else {
            format!(" ({})", unc.join(", "))
        },
        dia(rk.mount_diameter_m),
        rk.max_motor_length_m
            .map_or_else(String::new, |l| format!(" (motors up to {})", dia(l))),
        h(rk.rail_length_m)
    ));
    if let Some(f) = src.rocket_file {
        lines.push(format!("from {}", f.display()));
    }
    let site = &r.launch.site;
    lines.push(format!(
        "site {:.0} {hu}, temperature offset {:+.1} K{}, model {}{}; K = {}",
        h(site.altitude_m),
        site.temperature_offset_k,
        r.site_density_kg_m3
            .map_or_else(String::new, |rho| format!(", air {rho:.4} kg/m^3")),
        r.model,
        r.launch.ceiling_agl_m.map_or_else(String::new, |c| format!(
            ", ceiling {:.0} {hu} above ground",
            h(c)
        )),
        r.k_site_kg_m
            .map_or_else(|| "-".to_owned(), |k| format!("{k:.5} kg/m")),
    ));
    lines.push(format!(
        "limits: thrust-to-weight at least {}, off the rail at least {:.1} {}, delay within ±{} s",
        r.limits.min_thrust_to_weight,
        u.convert(Quantity::Speed, r.limits.min_rail_speed_m_s),
        u.symbol(Quantity::Speed),
        r.limits.delay_tolerance_s
    ));
    if let Some(t) = src.drag_table {
        lines.push(format!("drag table {} ({})", t.path.display(), t.format));
        for n in t.describe() {
            lines.push(format!("  {n}"));
        }
        if t.power_on.is_some() {
            lines.push(
                "  the file has a power-on table; the engine flies the power-off table in the \
                 burn too"
                    .to_owned(),
            );
        }
    }
    lines
}

/// Writes the readable table.
///
/// # Errors
/// Writing to `out`.
pub fn write_table(
    r: &GuideReport,
    u: UnitSystem,
    src: &ReportSource<'_>,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    for l in header(r, u, src) {
        writeln!(out, "{l}")?;
    }
    let n = r.entries.len();
    writeln!(
        out,
        "{n} motor{} fit{}{}; {} ok; sorted by {}",
        if n == 1 { "" } else { "s" },
        if n == 1 { "s" } else { "" },
        src.catalogue_motors
            .map_or_else(String::new, |c| format!(" (of {c} in the catalogue)")),
        r.ok_count(),
        r.sort
    )?;
    writeln!(out)?;
    let hu = u.symbol(Quantity::Height);
    let mu = u.symbol(Quantity::Mass);
    let vu = u.symbol(Quantity::Speed);
    let mc = r.entries.iter().any(|e| e.monte_carlo.is_some());
    let ranged = r.entries.iter().any(|e| e.range.is_some());
    let mut head = vec![
        "motor".to_owned(),
        "class".to_owned(),
        format!("mass {mu}"),
        "T/W".to_owned(),
        format!("rail {vu}"),
        format!("v max {vu}"),
        "a max g".to_owned(),
        format!("burnout s/{hu}"),
        if ranged {
            format!("apogee {hu} [range]")
        } else {
            format!("apogee {hu}")
        },
        if ranged {
            "apex s [range]".to_owned()
        } else {
            "apex s".to_owned()
        },
        "delay s: ideal, nearest".to_owned(),
        "delays s".to_owned(),
        format!("files: apogee {hu}"),
    ];
    if mc {
        head.push(format!("MC apogee 5-95% {hu}"));
        head.push("MC eject-apex s".to_owned());
    }
    head.push("status".to_owned());
    let mut rows: Vec<Vec<String>> = Vec::with_capacity(r.entries.len());
    for e in &r.entries {
        rows.push(row(e, u, ranged, mc));
    }
    // Column widths; numbers right-aligned, the first two and the last three columns left.
    let cols = head.len();
    let mut width = vec![0usize; cols];
    for (i, h) in head.iter().enumerate() {
        width[i] = h.chars().count();
    }
    for row in &rows {
        for (i, c) in row.iter().enumerate() {
            width[i] = width[i].max(c.chars().count());
        }
    }
    let left = |i: usize| i < 2 || i + 1 == cols || head[i].starts_with("delay");
    let line = |cells: &[String]| -> String {
        let mut s = String::new();
        for (i, c) in cells.iter().enumerate() {
            let pad = width[i].saturating_sub(c.chars().count());
            if i > 0 {
                s.push_str("  ");
            }
            if left(i) {
                s.push_str(c);
                if i + 1 < cols {
                    s.push_str(&" ".repeat(pad));
                }
            } else {
                s.push_str(&" ".repeat(pad));
                s.push_str(c);
            }
        }
        s.trim_end().to_owned()
    };
    writeln!(out, "{}", line(&head))?;
    for row in &rows {
        writeln!(out, "{}", line(row))?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "delays: sold, then +drilled (AeroTech's drilling tool); a list ending in ~ includes \
         drilled delays without saying which (ThrustCurve.org's list); P: sold plugged. \
         nearest: + drilled, ~ from such a list; sign: after (+) or before (-) the apex."
    )?;
    if ranged {
        writeln!(
            out,
            "range: over the stated Cd and dry-mass uncertainty, from the corner flights (exact; \
             monotone, checked), e: edge search (exact to 1e-9), s: sampled grid (not exact)."
        )?;
    }
    if mc {
        writeln!(
            out,
            "MC: Monte Carlo 5th-95th percentiles; eject-apex: ejection minus apex time, 5th / \
             50th / 95th percentile (+: after the apex)."
        )?;
    }
    for e in r
        .entries
        .iter()
        .filter(|e| !e.is_ok() || !e.warnings.is_empty())
    {
        let name = format!("{} {}", e.motor.manufacturer_abbrev, e.motor.designation);
        for c in &e.concerns {
            if matches!(c, Concern::Failed { .. }) {
                writeln!(out, "{name}: {}", c.describe())?;
            }
        }
        for w in &e.warnings {
            writeln!(out, "{name}: {}", w.describe())?;
        }
    }
    Ok(())
}

fn row(e: &GuideEntry, u: UnitSystem, ranged: bool, mc: bool) -> Vec<String> {
    let h = |m: f64| thousands(u.convert(Quantity::Height, m));
    let v = |m_s: f64| format!("{:.0}", u.convert(Quantity::Speed, m_s));
    let dash = || "-".to_owned();
    let mut cells = vec![
        format!("{} {}", e.motor.manufacturer_abbrev, e.motor.designation),
        e.motor.impulse_class.to_string(),
        format!("{:.3}", u.convert(Quantity::Mass, e.liftoff_mass_kg)),
    ];
    let f = e.flight;
    let flying = f.filter(|f| f.status == FlightStatus::Apex);
    cells.push(f.map_or_else(dash, |f| format!("{:.1}", f.thrust_to_weight)));
    cells.push(
        f.and_then(|f| f.rail_exit_velocity_m_s)
            .map_or_else(dash, v),
    );
    match flying {
        Some(f) => {
            cells.push(format!("{} M{:.2}", v(f.max_velocity_m_s), f.max_mach));
            cells.push(format!("{:.1}", f.max_acceleration_m_s2 / STANDARD_GRAVITY));
            cells.push(format!("{:.2}/{}", f.burnout_time_s, h(f.burnout_height_m)));
            cells.push(match e.range {
                Some(r) => format!(
                    "{} [{}-{}]{}",
                    h(f.apogee_m),
                    h(r.apogee_m.low),
                    h(r.apogee_m.high),
                    method_mark(r.apogee_m.method)
                ),
                None => h(f.apogee_m),
            });
            cells.push(match e.range {
                Some(r) => format!(
                    "{:.1} [{:.1}-{:.1}]{}",
                    f.apex_time_s,
                    r.apex_time_s.low,
                    r.apex_time_s.high,
                    method_mark(r.apex_time_s.method)
                ),
                None => format!("{:.1}", f.apex_time_s),
            });
        }
        None => cells.extend(std::iter::repeat_n(dash(), 5)),
    }
    let ideal = f.and_then(|f| f.ideal_delay_s);
    cells.push(match (ideal, e.nearest_delay) {
        (Some(i), Some(p)) => {
            let sold = match (p.kind, e.nearest_sold_delay) {
                (DelayKind::Drilled, Some(s)) => format!(", sold {}", s.delay_s),
                _ => String::new(),
            };
            format!(
                "{i:.1}, {}{} {:+.1}{sold}",
                p.delay_s,
                kind_mark(p.kind),
                p.error_s
            )
        }
        (Some(i), None) => format!("{i:.1}, -"),
        _ => dash(),
    });
    cells.push(delays_text(e));
    cells.push(match &e.spread {
        Some(s) if s.apogee_m.1 > 0.0 => format!(
            "{}: {}-{}",
            s.flights.len(),
            h(s.apogee_m.0),
            h(s.apogee_m.1)
        ),
        Some(s) => format!("{}: -", s.flights.len()),
        None => "1".to_owned(),
    });
    if mc {
        let m = e.monte_carlo.as_ref();
        cells.push(
            m.and_then(|m| m.apogee_m)
                .map_or_else(dash, |p| format!("{}-{}", h(p.p5), h(p.p95))),
        );
        cells.push(
            m.and_then(|m| m.ejection_after_apex_s)
                .map_or_else(dash, |p| {
                    format!("{:+.1}/{:+.1}/{:+.1}", p.p5, p.p50, p.p95)
                }),
        );
    }
    cells.push(if e.is_ok() {
        "ok".to_owned()
    } else {
        e.concerns
            .iter()
            .map(|c| short(c, u))
            .collect::<Vec<_>>()
            .join(", ")
    });
    let _ = ranged;
    cells
}

/// A CSV field, quoted when needed.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// One cell of the guide's flat table (CSV, Python records).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number.
    Number(f64),
    /// Text.
    Text(String),
    /// A flag.
    Flag(bool),
    /// Nothing (not applicable).
    Empty,
}

impl Cell {
    fn csv(&self) -> String {
        match self {
            Self::Number(v) => format!("{v}"),
            Self::Text(t) => csv_field(t),
            Self::Flag(b) => b.to_string(),
            Self::Empty => String::new(),
        }
    }
}

fn num(v: Option<f64>) -> Cell {
    v.map_or(Cell::Empty, Cell::Number)
}

fn text(s: impl Into<String>) -> Cell {
    Cell::Text(s.into())
}

/// The flat table of the guide: column names with their units, then one row per motor.
/// Heights, masses, diameters and speeds in `u`; times in s, accelerations in g, `K` in kg/m.
#[must_use]
pub fn records(r: &GuideReport, u: UnitSystem) -> (Vec<String>, Vec<Vec<Cell>>) {
    let hu = u.symbol(Quantity::Height).replace('/', "_");
    let mu = u.symbol(Quantity::Mass);
    let du = u.symbol(Quantity::Diameter);
    let vu = u.symbol(Quantity::Speed).replace('/', "_");
    let head = vec![
        "manufacturer".to_owned(),
        "designation".to_owned(),
        "common_name".to_owned(),
        "impulse_class".to_owned(),
        "motor_type".to_owned(),
        format!("diameter_{du}"),
        format!("length_{du}"),
        "data_files".to_owned(),
        "total_impulse_ns".to_owned(),
        "burn_time_s".to_owned(),
        format!("liftoff_mass_{mu}"),
        "k_site_kg_m".to_owned(),
        "status".to_owned(),
        "thrust_to_weight".to_owned(),
        format!("rail_exit_velocity_{vu}"),
        format!("max_velocity_{vu}"),
        "max_mach".to_owned(),
        "max_acceleration_g".to_owned(),
        "burnout_time_s".to_owned(),
        format!("burnout_height_{hu}"),
        format!("apogee_{hu}"),
        "apex_time_s".to_owned(),
        "ideal_delay_s".to_owned(),
        "nearest_delay_s".to_owned(),
        "nearest_delay_error_s".to_owned(),
        "nearest_delay_kind".to_owned(),
        "nearest_sold_delay_s".to_owned(),
        "delays_s".to_owned(),
        "sold_delays_s".to_owned(),
        "delay_origin".to_owned(),
        "plugged".to_owned(),
        format!("apogee_low_{hu}"),
        format!("apogee_high_{hu}"),
        "apogee_range_method".to_owned(),
        "apex_time_low_s".to_owned(),
        "apex_time_high_s".to_owned(),
        "apex_time_range_method".to_owned(),
        format!("files_apogee_low_{hu}"),
        format!("files_apogee_high_{hu}"),
        "files_apex_time_low_s".to_owned(),
        "files_apex_time_high_s".to_owned(),
        format!("mc_apogee_p5_{hu}"),
        format!("mc_apogee_p50_{hu}"),
        format!("mc_apogee_p95_{hu}"),
        "mc_ejection_after_apex_p5_s".to_owned(),
        "mc_ejection_after_apex_p50_s".to_owned(),
        "mc_ejection_after_apex_p95_s".to_owned(),
        "notes".to_owned(),
    ];
    let h = |m: f64| u.convert(Quantity::Height, m);
    let rows = r
        .entries
        .iter()
        .map(|e| {
            let f = e.flight;
            let fly = f.filter(|f| f.status == FlightStatus::Apex);
            let status = if e.is_ok() {
                "ok".to_owned()
            } else {
                e.concerns
                    .iter()
                    .map(Concern::name)
                    .collect::<Vec<_>>()
                    .join(";")
            };
            let mut notes: Vec<String> = e.concerns.iter().map(Concern::describe).collect();
            notes.extend(
                e.warnings
                    .iter()
                    .map(rocketgram_core::guide::GuideWarning::describe),
            );
            let range = e.range;
            let spread = e.spread.as_ref().filter(|s| s.apogee_m.1 > 0.0);
            let mc = e.monte_carlo.as_ref();
            let mc_h = mc.and_then(|m| m.apogee_m);
            let mc_e = mc.and_then(|m| m.ejection_after_apex_s);
            vec![
                text(e.motor.manufacturer.clone()),
                text(e.motor.designation.clone()),
                text(e.motor.common_name.clone()),
                text(e.motor.impulse_class.to_string()),
                e.motor.motor_type.map_or(Cell::Empty, |t| text(t.name())),
                Cell::Number(u.convert(Quantity::Diameter, e.motor.diameter_m)),
                Cell::Number(u.convert(Quantity::Diameter, e.motor.length_m)),
                Cell::Number(e.curves as f64),
                Cell::Number(e.total_impulse_ns),
                Cell::Number(e.burn_time_s),
                Cell::Number(u.convert(Quantity::Mass, e.liftoff_mass_kg)),
                Cell::Number(e.k_site_kg_m),
                text(status),
                num(f.map(|f| f.thrust_to_weight)),
                num(f
                    .and_then(|f| f.rail_exit_velocity_m_s)
                    .map(|v| u.convert(Quantity::Speed, v))),
                num(fly.map(|f| u.convert(Quantity::Speed, f.max_velocity_m_s))),
                num(fly.map(|f| f.max_mach)),
                num(fly.map(|f| f.max_acceleration_m_s2 / STANDARD_GRAVITY)),
                num(f.map(|f| f.burnout_time_s)),
                num(fly.map(|f| h(f.burnout_height_m))),
                num(fly.map(|f| h(f.apogee_m))),
                num(fly.map(|f| f.apex_time_s)),
                num(f.and_then(|f| f.ideal_delay_s)),
                num(e.nearest_delay.map(|p| p.delay_s)),
                num(e.nearest_delay.map(|p| p.error_s)),
                e.nearest_delay.map_or(Cell::Empty, |p| text(p.kind.name())),
                num(e.nearest_sold_delay.map(|p| p.delay_s)),
                text(seconds_space(&e.delays.delays_s)),
                e.delays
                    .sold_s
                    .as_deref()
                    .map_or(Cell::Empty, |s| text(seconds_space(s))),
                text(e.delays.origin.name()),
                Cell::Flag(e.delays.plugged),
                num(range.map(|r| h(r.apogee_m.low))),
                num(range.map(|r| h(r.apogee_m.high))),
                range.map_or(Cell::Empty, |r| text(r.apogee_m.method.name())),
                num(range.map(|r| r.apex_time_s.low)),
                num(range.map(|r| r.apex_time_s.high)),
                range.map_or(Cell::Empty, |r| text(r.apex_time_s.method.name())),
                num(spread.map(|s| h(s.apogee_m.0))),
                num(spread.map(|s| h(s.apogee_m.1))),
                num(spread.map(|s| s.apex_time_s.0)),
                num(spread.map(|s| s.apex_time_s.1)),
                num(mc_h.map(|p| h(p.p5))),
                num(mc_h.map(|p| h(p.p50))),
                num(mc_h.map(|p| h(p.p95))),
                num(mc_e.map(|p| p.p5)),
                num(mc_e.map(|p| p.p50)),
                num(mc_e.map(|p| p.p95)),
                text(notes.join("; ")),
            ]
        })
        .collect();
    (head, rows)
}

/// Writes [`records`] as CSV: a header naming every column and its unit, one row per motor.
///
/// # Errors
/// Writing to `out`.
pub fn write_csv(r: &GuideReport, u: UnitSystem, out: &mut dyn Write) -> std::io::Result<()> {
    let (head, rows) = records(r, u);
    writeln!(out, "{}", head.join(","))?;
    for row in rows {
        let cells: Vec<String> = row.iter().map(Cell::csv).collect();
        writeln!(out, "{}", cells.join(","))?;
    }
    Ok(())
}

fn seconds_space(list: &[f64]) -> String {
    list.iter()
        .map(|d| format!("{d}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The JSON document: the report with its provenance.
#[derive(Debug, Serialize)]
pub struct GuideJson<'a> {
    /// [`GUIDE_JSON_VERSION`].
    pub version: u32,
    /// The rocket file, if any.
    pub rocket_file: Option<String>,
    /// The drag table, if any: its file, layout and what was done to it.
    pub drag_table: Option<DragTableJson>,
    /// The report (SI units).
    #[serde(flatten)]
    pub report: &'a GuideReport,
}

/// A drag table's provenance in the JSON document.
#[derive(Debug, Serialize)]
pub struct DragTableJson {
    /// The file.
    pub path: String,
    /// Its layout.
    pub format: String,
    /// What was read, sorted and merged.
    pub notes: Vec<String>,
    /// Whether the file has a power-on table (not flown).
    pub power_on: bool,
}

/// Writes the JSON document (pretty-printed, SI units).
///
/// # Errors
/// Writing to `out`.
pub fn write_json(
    r: &GuideReport,
    src: &ReportSource<'_>,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let doc = GuideJson {
        version: GUIDE_JSON_VERSION,
        rocket_file: src.rocket_file.map(|p| p.display().to_string()),
        drag_table: src.drag_table.map(|t| DragTableJson {
            path: t.path.display().to_string(),
            format: t.format.name().to_owned(),
            notes: t.describe(),
            power_on: t.power_on.is_some(),
        }),
        report: r,
    };
    serde_json::to_writer_pretty(&mut *out, &doc).map_err(std::io::Error::other)?;
    writeln!(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_and_csv_quoting() {
        assert_eq!(thousands(1234.4), "1,234");
        assert_eq!(thousands(999.6), "1,000");
        assert_eq!(thousands(-12_345.0), "-12,345");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
