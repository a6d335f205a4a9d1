//! RASP `.eng` parser.
//!
//! A RASP file is lines of text (CRLF, LF or CR; the last line may lack its newline). `;` starts
//! a comment, to the end of the line; blank lines are ignored. The first other line is the header
//! of an entry, seven whitespace-separated fields:
//!
//! `name diameter_mm length_mm delays propellant_kg total_kg manufacturer`
//!
//! and the lines after it are the points `time_s thrust_n`, until a line whose first field is not
//! a number starts the next entry. The curve implicitly starts at `(0, 0)` when the first point is
//! later than `t = 0`.

use std::path::Path;

use crate::checks::suspicions;
use crate::curve::{Point, build_curve};
use crate::delays::parse_delays_checked;
use crate::error::{Error, Location, Result};
use crate::number::parse_number;
use crate::parsed::{FileFormat, MotorFile, Warning, WarningKind};

/// The seven header fields, for messages: (name, unit).
const HEADER_FIELDS: [&str; 7] = [
    "name",
    "diameter, mm",
    "length, mm",
    "delays",
    "propellant mass, kg",
    "total mass, kg",
    "manufacturer",
];

/// Parses the text of a RASP `.eng` file read from `path` (used in error messages): its first
/// entry. Further entries are parsed too (so the whole file must be valid) and reported with a
/// [`WarningKind::Other`] warning.
///
/// # Errors
/// [`Error::Parse`] with the line and the field.
pub fn parse_eng(text: &str, path: &Path) -> Result<MotorFile> {
    let entries = parse_eng_entries(text, path)?;
    let count = entries.len();
    let mut first = entries
        .into_iter()
        .next()
        .ok_or_else(|| Error::parse(path, Location::File, "no engine entry"))?;
    if count > 1 {
        first.warnings.push(Warning {
            kind: WarningKind::Other,
            message: format!(
                "the file holds {count} engine entries; only the first (`{}`) is used",
                first.name
            ),
        });
    }
    Ok(first)
}

/// Parses every entry of a RASP `.eng` file, in file order (at least one).
///
/// # Errors
/// [`Error::Parse`] with the line and the field.
pub fn parse_eng_entries(text: &str, path: &Path) -> Result<Vec<MotorFile>> {
    // A byte-order mark (Windows editors write one) is no part of the header.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text = text.replace("\r\n", "\n").replace('\r', "\n");
    let mut entries = Vec::new();
    let mut current: Option<Entry> = None;
    for (index, raw_line) in text.split('\n').enumerate() {
        let line = index + 1;
        let content = raw_line.split(';').next().unwrap_or("").trim();
        let tokens: Vec<&str> = content.split_whitespace().collect();
        let Some(&first) = tokens.first() else {
            continue;
        };
        let starts_entry = match &current {
            None => true,
            Some(_) => parse_number(first).is_none() && tokens.len() >= 3,
        };
        if starts_entry {
            if let Some(done) = current.take() {
                entries.push(done.finish(path)?);
            }
            current = Some(Entry::from_header(&tokens, path, line)?);
        } else if let Some(entry) = current.as_mut() {
            entry.points.push(parse_point(&tokens, path, line)?);
        }
    }
    match current {
        Some(done) => entries.push(done.finish(path)?),
        None => {
            return Err(Error::parse(
                path,
                Location::File,
                "no engine entry: the file holds only comments and blank lines",
            ));
        }
    }
    Ok(entries)
}

/// An entry being read: its header and the points so far.
struct Entry {
    line: usize,
    name: String,
    diameter_mm: f64,
    length_mm: f64,
    delays_raw: String,
    propellant_kg: f64,
    total_kg: f64,
    manufacturer: String,
    points: Vec<Point>,
}

impl Entry {
    fn from_header(tokens: &[&str], path: &Path, line: usize) -> Result<Self> {
        let err = |reason: String| Error::parse(path, Location::Line(line), reason);
        if tokens.len() < HEADER_FIELDS.len() {
            let n = tokens.len();
            return Err(err(format!(
                "header field {} ({}) is missing: the header has {n} fields, expected 7 \
                 (name diameter length delays propellant-mass total-mass manufacturer)",
                n + 1,
                HEADER_FIELDS[n]
            )));
        }
        if tokens.len() > HEADER_FIELDS.len() {
            return Err(err(format!(
                "header has {} fields, expected 7 (name diameter length delays propellant-mass \
                 total-mass manufacturer); unexpected field 8 `{}`",
                tokens.len(),
                tokens[7]
            )));
        }
        let number = |i: usize| -> Result<f64> {
            parse_number(tokens[i]).ok_or_else(|| {
                err(format!(
                    "header field {} ({}): `{}` is not a number",
                    i + 1,
                    HEADER_FIELDS[i],
                    tokens[i]
                ))
            })
        };
        let at_least = |i: usize, value: f64, positive: bool| -> Result<f64> {
            if value > 0.0 || (!positive && value == 0.0) {
                Ok(value)
            } else {
                let allowed = if positive { "> 0" } else { ">= 0" };
                Err(err(format!(
                    "header field {} ({}): {value} is out of range, must be {allowed}",
                    i + 1,
                    HEADER_FIELDS[i]
                )))
            }
        };
        let diameter_mm = at_least(1, number(1)?, true)?;
        let length_mm = at_least(2, number(2)?, false)?;
        let propellant_kg = at_least(4, number(4)?, false)?;
        let total_kg = at_least(5, number(5)?, true)?;
        if propellant_kg > total_kg {
            return Err(err(format!(
                "header field 5 (propellant mass, kg) {propellant_kg} exceeds field 6 (total mass, \
                 kg) {total_kg}"
            )));
        }
        Ok(Self {
            line,
            name: tokens[0].to_owned(),
            diameter_mm,
            length_mm,
            delays_raw: tokens[3].to_owned(),
            propellant_kg,
            total_kg,
            manufacturer: tokens[6].to_owned(),
            points: Vec::new(),
        })
    }

    fn finish(self, path: &Path) -> Result<MotorFile> {
        let location = Location::Line(self.line);
        if self.points.is_empty() {
            return Err(Error::parse(
                path,
                location,
                format!(
                    "engine `{}` has no data points (expected lines `time_s thrust_n` after the \
                     header)",
                    self.name
                ),
            ));
        }
        let (curve, _, mut warnings) = build_curve(self.points, path, location)?;
        let (delays, delay_warnings) = parse_delays_checked(&self.delays_raw);
        warnings.extend(delay_warnings);
        warnings.extend(suspicions(&self.name, &curve, self.propellant_kg, None));
        Ok(MotorFile {
            path: path.to_owned(),
            format: FileFormat::Rasp,
            name: self.name,
            manufacturer: self.manufacturer,
            diameter_mm: self.diameter_mm,
            length_mm: self.length_mm,
            delays_raw: self.delays_raw,
            delays,
            propellant_mass_kg: self.propellant_kg,
            total_mass_kg: self.total_kg,
            curve,
            mass_curve: None,
            header_impulse_ns: None,
            warnings,
        })
    }
}

/// A data line: `time_s thrust_n`, both finite and `>= 0`.
fn parse_point(tokens: &[&str], path: &Path, line: usize) -> Result<Point> {
    let err = |reason: String| Error::parse(path, Location::Line(line), reason);
    if tokens.len() != 2 {
        return Err(err(format!(
            "data point has {} fields, expected 2 (time s, thrust N): `{}`",
            tokens.len(),
            tokens.join(" ")
        )));
    }
    let value = |i: usize, field: &str| -> Result<f64> {
        let v = parse_number(tokens[i])
            .ok_or_else(|| err(format!("{field}: `{}` is not a number", tokens[i])))?;
        if v < 0.0 {
            return Err(err(format!("{field}: {v} is negative")));
        }
        Ok(v)
    };
    Ok(Point {
        t: value(0, "time (s)")?,
        f: value(1, "thrust (N)")?,
        m: None,
    })
}
