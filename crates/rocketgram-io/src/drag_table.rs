//! Drag tables `Cd(Mach)` from CSV files: a two-column Mach/Cd table, RASAero II's aero data
//! export and OpenRocket's exported simulation data.
//!
//! | format | layout (as the programs write it) | what is read |
//! |---|---|---|
//! | [`DragTableFormat::TwoColumn`] | rows `Mach, Cd` separated by `,`, `;`, a tab or blanks; an optional header row (if it names the columns `Cd, Mach` they are swapped); `#` comment lines | every row |
//! | [`DragTableFormat::RasAero`] | RASAero II, Aero Plots, File, Export, To CSV File: a header row `Mach,Alpha,CD,CD Power-Off,CD Power-On,CA Power-Off,CA Power-On,CL,CN,...,Reynolds Number`, then one row per Mach number and angle of attack | the rows at `Alpha = 0` (the smallest angle if none is 0): `CD Power-Off` (else `CD`) as the table, `CD Power-On` as the power-on table |
//! | [`DragTableFormat::OpenRocket`] | OpenRocket, Export as CSV: comment lines starting with `#` (the simulation's name, `N data points written for M variables.`, warnings), the field names as a comment `# Time (s),Altitude (m),...,Mach number (),Drag coefficient (),...`, event comments `# Event APOGEE occurred at t=12.3 seconds` among the rows | `Mach number` and `Drag coefficient` of the climb (up to the `APOGEE` event, else while `Vertical velocity` is positive, else every row); rows with thrust (`Thrust` above 0, else before the `BURNOUT` event) make the power-on table; rows with `NaN` are left out; the rest binned into 0.01-Mach bins (mean Mach and mean Cd per bin) |
//!
//! The format is recognised from the file ([`detect`]) unless given. The table is then sorted
//! and repeated Mach numbers merged ([`CdTable::from_points`]; [`DragTableFile::cleanup`] says
//! what was done). A cell that is not a number is an [`Error::Input`] naming the file, the line
//! and the column. The fixtures `tests/it/fixtures/handmade/drag_*.csv` are written by hand from
//! these layouts.

use std::path::{Path, PathBuf};

use rocketgram_core::rocket::{CdTable, TableCleanup};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::number::parse_number;

/// Width of OpenRocket's Mach bins.
pub const OPENROCKET_BIN_MACH: f64 = 0.01;

/// A drag table's file layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragTableFormat {
    /// Mach and Cd columns.
    TwoColumn,
    /// RASAero II's aero data export.
    RasAero,
    /// OpenRocket's exported simulation data.
    OpenRocket,
}

rocketgram_core::named_enum!(DragTableFormat, "drag table format", [
    TwoColumn => "two_column": "two columns, Mach and Cd",
    RasAero => "rasaero": "RASAero II's aero data export (Mach, Alpha, CD Power-Off, CD Power-On, ...)",
    OpenRocket => "openrocket": "OpenRocket's exported simulation data (Mach number, Drag coefficient)",
]);

/// A drag table read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct DragTableFile {
    /// The file.
    pub path: PathBuf,
    /// Its layout.
    pub format: DragTableFormat,
    /// The (power-off) table flown.
    pub power_off: CdTable,
    /// The power-on table, when the file has one.
    pub power_on: Option<CdTable>,
    /// What sorting and merging did to the power-off table.
    pub cleanup: TableCleanup,
    /// What was read and how (rows used, binning).
    pub notes: Vec<String>,
}

impl DragTableFile {
    /// Every note and the cleanup, as sentences.
    #[must_use]
    pub fn describe(&self) -> Vec<String> {
        let mut v = self.notes.clone();
        if let Some(c) = self.cleanup.describe() {
            v.push(c);
        }
        v
    }
}

/// One line of the file: its 1-based number and text.
type Line<'a> = (usize, &'a str);

/// The layout of `text` (see the module docs): OpenRocket when a `#` comment line names a
/// `Mach number` or `Time (s)` field, RASAero II when the first row names `Mach` and `Alpha`
/// columns, else two columns.
#[must_use]
pub fn detect(text: &str) -> DragTableFormat {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let comments = lines.iter().take_while(|l| l.starts_with('#'));
    if comments
        .clone()
        .any(|l| l.contains("Mach number") || l.contains("Time (s)"))
    {
        return DragTableFormat::OpenRocket;
    }
    match lines.iter().find(|l| !l.starts_with('#')) {
        Some(first) => {
            let cells: Vec<String> = split_cells(first)
                .iter()
                .map(|c| c.to_ascii_lowercase())
                .collect();
            if cells.iter().any(|c| c == "mach") && cells.iter().any(|c| c == "alpha") {
                DragTableFormat::RasAero
            } else {
                DragTableFormat::TwoColumn
            }
        }
        None => DragTableFormat::TwoColumn,
    }
}

/// Reads a drag table; `format` `None` recognises it.
///
/// # Errors
/// [`Error::Io`] if it cannot be read, [`Error::Input`] for a malformed file (naming the line
/// and the column), and the core's [`rocketgram_core::Error::InvalidDragTable`] rewritten as
/// [`Error::Input`] with the line of the bad point.
pub fn read_drag_table(path: &Path, format: Option<DragTableFormat>) -> Result<DragTableFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_drag_table(&text, path, format)
}

/// Splits a row at `,`, `;` or tabs, else at blanks; cells trimmed (drag tables and altimeter
/// logs).
pub(crate) fn split_cells(line: &str) -> Vec<&str> {
    let line = line.trim();
    if line.contains(',') {
        line.split(',').map(str::trim).collect()
    } else if line.contains(';') {
        line.split(';').map(str::trim).collect()
    } else if line.contains('\t') {
        line.split('\t').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

struct Parser<'a> {
    path: &'a Path,
}

impl Parser<'_> {
    fn error(&self, line: Option<usize>, column: Option<&str>, reason: String) -> Error {
        Error::Input {
            path: self.path.to_owned(),
            line,
            field: column.map(str::to_owned),
            reason,
        }
    }

    fn number(&self, (n, _): Line<'_>, cells: &[&str], index: usize, column: &str) -> Result<f64> {
        let cell = cells.get(index).copied().unwrap_or("");
        parse_number(cell).ok_or_else(|| {
            self.error(
                Some(n),
                Some(column),
                format!(
                    "column `{column}` (column {}): `{cell}` is not a number",
                    index + 1
                ),
            )
        })
    }

    /// A table from points with their lines; a bad point's error names its line.
    fn table(
        &self,
        points: &[(f64, f64)],
        lines: &[usize],
        what: &str,
    ) -> Result<(CdTable, TableCleanup)> {
        if points.is_empty() {
            return Err(self.error(None, None, format!("no {what} rows in the file")));
        }
        CdTable::from_points(points).map_err(|e| match e {
            rocketgram_core::Error::InvalidDragTable { index, reason } => {
                self.error(lines.get(index).copied(), None, reason)
            }
            other => Error::Core(other),
        })
    }
}

/// Parses the text of a drag table (see [`read_drag_table`]).
///
/// # Errors
/// As [`read_drag_table`].
pub fn parse_drag_table(
    text: &str,
    path: &Path,
    format: Option<DragTableFormat>,
) -> Result<DragTableFile> {
    let p = Parser { path };
    let format = format.unwrap_or_else(|| detect(text));
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<Line<'_>> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let (off, on, notes) = match format {
        DragTableFormat::TwoColumn => two_column(&p, &lines)?,
        DragTableFormat::RasAero => rasaero(&p, &lines)?,
        DragTableFormat::OpenRocket => openrocket(&p, &lines)?,
    };
    let (power_off, cleanup) = p.table(&off.0, &off.1, "power-off")?;
    let power_on = match on {
        Some((pts, ls)) if !pts.is_empty() => Some(p.table(&pts, &ls, "power-on")?.0),
        _ => None,
    };
    Ok(DragTableFile {
        path: path.to_owned(),
        format,
        power_off,
        power_on,
        cleanup,
        notes,
    })
}

/// Points with the line each came from.
type Points = (Vec<(f64, f64)>, Vec<usize>);
type Parsed = (Points, Option<Points>, Vec<String>);

fn two_column(p: &Parser<'_>, lines: &[Line<'_>]) -> Result<Parsed> {
    let rows: Vec<Line<'_>> = lines
        .iter()
        .copied()
        .filter(|(_, l)| !l.starts_with('#'))
        .collect();
    let mut points = (Vec::new(), Vec::new());
    let mut names = ("Mach".to_owned(), "Cd".to_owned());
    let mut swap = false;
    for (i, &(n, l)) in rows.iter().enumerate() {
        let cells = split_cells(l);
        if i == 0 && cells.first().is_some_and(|c| parse_number(c).is_none()) {
            // A header row: remember the names; `Cd, Mach` swaps the columns.
            let lower: Vec<String> = cells.iter().map(|c| c.to_ascii_lowercase()).collect();
            if lower.len() == 2 && lower[0].starts_with("cd") && lower[1].starts_with("mach") {
                swap = true;
            }
            if cells.len() == 2 {
                names = (cells[0].to_owned(), cells[1].to_owned());
                if swap {
                    names = (names.1, names.0);
                }
            }
            continue;
        }
        if cells.len() != 2 {
            return Err(p.error(
                Some(n),
                None,
                format!(
                    "expected 2 columns (Mach and Cd), found {}: `{l}`",
                    cells.len()
                ),
            ));
        }
        let (im, ic) = if swap { (1, 0) } else { (0, 1) };
        let mach = p.number((n, l), &cells, im, &names.0)?;
        let cd = p.number((n, l), &cells, ic, &names.1)?;
        points.0.push((mach, cd));
        points.1.push(n);
    }
    Ok((points, None, Vec::new()))
}

/// The index of a named column (case and surrounding blanks ignored).
fn column(header: &[&str], name: &str) -> Option<usize> {
    header
        .iter()
        .position(|h| h.trim().eq_ignore_ascii_case(name))
}

fn rasaero(p: &Parser<'_>, lines: &[Line<'_>]) -> Result<Parsed> {
    let rows: Vec<Line<'_>> = lines
        .iter()
        .copied()
        .filter(|(_, l)| !l.starts_with('#'))
        .collect();
    let Some(&(hn, head)) = rows.first() else {
        return Err(p.error(None, None, "the file is empty".to_owned()));
    };
    let header = split_cells(head);
    let need = |name: &str| {
        column(&header, name).ok_or_else(|| {
            p.error(
                Some(hn),
                Some(name),
                format!("no `{name}` column in the header `{head}`"),
            )
        })
    };
    let mach_i = need("Mach")?;
    let alpha_i = need("Alpha")?;
    let (off_i, off_name) = match column(&header, "CD Power-Off") {
        Some(i) => (i, "CD Power-Off"),
        None => (need("CD")?, "CD"),
    };
    let on_i = column(&header, "CD Power-On");
    let mut parsed = Vec::new();
    for &(n, l) in &rows[1..] {
        let cells = split_cells(l);
        let mach = p.number((n, l), &cells, mach_i, "Mach")?;
        let alpha = p.number((n, l), &cells, alpha_i, "Alpha")?;
        let off = p.number((n, l), &cells, off_i, off_name)?;
        let on = on_i
            .map(|i| p.number((n, l), &cells, i, "CD Power-On"))
            .transpose()?;
        parsed.push((n, mach, alpha, off, on));
    }
    let alpha0 = parsed
        .iter()
        .map(|r| r.2.abs())
        .fold(f64::INFINITY, f64::min);
    let chosen: Vec<_> = parsed.iter().filter(|r| r.2.abs() == alpha0).collect();
    let off = (
        chosen.iter().map(|r| (r.1, r.3)).collect(),
        chosen.iter().map(|r| r.0).collect(),
    );
    let on = on_i.map(|_| {
        (
            chosen.iter().map(|r| (r.1, r.4.unwrap_or(r.3))).collect(),
            chosen.iter().map(|r| r.0).collect(),
        )
    });
    let mut notes = vec![format!(
        "RASAero II export: {} of {} rows, at Alpha {alpha0}, column `{off_name}`{}",
        chosen.len(),
        parsed.len(),
        if on_i.is_some() {
            " (power-on: `CD Power-On`)"
        } else {
            ""
        }
    )];
    if alpha0 != 0.0 && alpha0.is_finite() {
        notes.push(format!(
            "no rows at Alpha 0: the smallest angle, {alpha0} deg, was used"
        ));
    }
    Ok((off, on, notes))
}

/// `# Event NAME occurred at t=12.3 seconds` → (`NAME`, 12.3).
fn event(comment: &str) -> Option<(&str, f64)> {
    let rest = comment
        .trim_start_matches('#')
        .trim()
        .strip_prefix("Event ")?;
    let (name, rest) = rest.split_once(" occurred at t=")?;
    let t = rest.split_whitespace().next()?;
    Some((name.trim(), parse_number(t)?))
}

/// The name of an OpenRocket field `Mach number ()` → `Mach number`.
fn field_name(cell: &str) -> &str {
    let cell = cell.trim();
    match cell.rfind(" (") {
        Some(i) if cell.ends_with(')') => cell[..i].trim(),
        _ => cell,
    }
}

/// One data row of an OpenRocket export (`None`: `NaN` or a field not exported).
#[derive(Debug, Clone, Copy)]
struct OrRow {
    line: usize,
    mach: Option<f64>,
    cd: Option<f64>,
    time: Option<f64>,
    vertical_velocity: Option<f64>,
    thrust: Option<f64>,
}

/// Mean Mach and Cd per [`OPENROCKET_BIN_MACH`] bin of the rows with both, each with the line
/// of the bin's first row.
fn bin(rows: &[OrRow]) -> Points {
    let mut bins: std::collections::BTreeMap<i64, (f64, f64, usize, usize)> =
        std::collections::BTreeMap::new();
    for r in rows {
        let (Some(m), Some(c)) = (r.mach, r.cd) else {
            continue;
        };
        // Mach numbers are checked finite and small, far below 2^53 bins.
        #[allow(clippy::cast_possible_truncation)]
        let key = (m / OPENROCKET_BIN_MACH).floor() as i64;
        let e = bins.entry(key).or_insert((0.0, 0.0, 0, r.line));
        e.0 += m;
        e.1 += c;
        e.2 += 1;
    }
    bins.values()
        .map(|&(m, c, k, line)| ((m / k as f64, c / k as f64), line))
        .unzip()
}

fn openrocket(p: &Parser<'_>, lines: &[Line<'_>]) -> Result<Parsed> {
    // The field names: the last comment line before the first data row that names several
    // fields with their units.
    let first_data = lines.iter().position(|(_, l)| !l.starts_with('#'));
    let header = lines[..first_data.unwrap_or(lines.len())]
        .iter()
        .rev()
        .find(|(_, l)| {
            event(l).is_none()
                && l.contains(" (")
                && split_cells(l.trim_start_matches('#')).len() > 1
        })
        .copied();
    let Some((hn, head)) = header else {
        return Err(p.error(
            None,
            None,
            "no field names: export from OpenRocket with \"Include field descriptions\" (a \
             comment line such as `# Time (s),Mach number (),Drag coefficient ()`)"
                .to_owned(),
        ));
    };
    let head = head.trim_start_matches('#').trim();
    let fields: Vec<&str> = split_cells(head).into_iter().map(field_name).collect();
    let find = |name: &str| column(&fields, name);
    let need = |name: &str| {
        find(name).ok_or_else(|| {
            p.error(
                Some(hn),
                Some(name),
                format!(
                    "no `{name}` field among the exported fields ({}): export it from OpenRocket",
                    fields.join(", ")
                ),
            )
        })
    };
    let mach_i = need("Mach number")?;
    let cd_i = need("Drag coefficient")?;
    let time_i = find("Time");
    let vz_i = find("Vertical velocity");
    let thrust_i = find("Thrust");
    let mut apogee_t = None;
    let mut burnout_t = None;
    let mut rows = Vec::new();
    for &(n, l) in lines {
        if l.starts_with('#') {
            match event(l) {
                Some(("APOGEE", t)) if apogee_t.is_none() => apogee_t = Some(t),
                Some(("BURNOUT", t)) if burnout_t.is_none() => burnout_t = Some(t),
                _ => {}
            }
            continue;
        }
        let cells = split_cells(l);
        if cells.len() != fields.len() {
            return Err(p.error(
                Some(n),
                None,
                format!(
                    "expected {} fields as named on line {hn}, found {}",
                    fields.len(),
                    cells.len()
                ),
            ));
        }
        // OpenRocket writes `NaN` where a value is undefined.
        let value = |i: Option<usize>, name: &str| -> Result<Option<f64>> {
            match i {
                None => Ok(None),
                Some(i) if cells[i].eq_ignore_ascii_case("nan") => Ok(None),
                Some(i) => p.number((n, l), &cells, i, name).map(Some),
            }
        };
        rows.push(OrRow {
            line: n,
            mach: value(Some(mach_i), "Mach number")?,
            cd: value(Some(cd_i), "Drag coefficient")?,
            time: value(time_i, "Time")?,
            vertical_velocity: value(vz_i, "Vertical velocity")?,
            thrust: value(thrust_i, "Thrust")?,
        });
    }
    let total = rows.len();
    let (climb, climb_rule): (Vec<OrRow>, String) = match (apogee_t, time_i, vz_i) {
        (Some(ta), Some(_), _) => (
            rows.iter()
                .copied()
                .filter(|r| r.time.is_some_and(|t| t <= ta))
                .collect(),
            format!("up to the APOGEE event at t = {ta} s"),
        ),
        (_, _, Some(_)) => (
            rows.iter()
                .copied()
                .take_while(|r| r.vertical_velocity.is_none_or(|v| v >= 0.0))
                .collect(),
            "while the vertical velocity is positive".to_owned(),
        ),
        _ => (
            rows.clone(),
            "all rows: no apogee event, no vertical velocity".to_owned(),
        ),
    };
    let powered = |r: &OrRow| match (thrust_i, burnout_t) {
        (Some(_), _) => r.thrust.is_some_and(|f| f > 0.0),
        (None, Some(tb)) => r.time.is_some_and(|t| t < tb),
        (None, None) => false,
    };
    let (on_rows, off_rows): (Vec<OrRow>, Vec<OrRow>) = climb.iter().partition(|r| powered(r));
    let usable = |v: &[OrRow]| {
        v.iter()
            .filter(|r| r.mach.is_some() && r.cd.is_some())
            .count()
    };
    let (off, on) = if usable(&off_rows) == 0 {
        // No coast in the file: fly the thrusting rows.
        (bin(&on_rows), None)
    } else {
        (bin(&off_rows), Some(bin(&on_rows)))
    };
    let notes = vec![format!(
        "OpenRocket export: {} of {total} rows of the climb ({climb_rule}), {} coasting and {} \
         thrusting with Mach and Cd, binned into {}-Mach bins: {} power-off points{}",
        climb.len(),
        usable(&off_rows),
        usable(&on_rows),
        OPENROCKET_BIN_MACH,
        off.0.len(),
        on.as_ref()
            .map_or_else(String::new, |o| format!(", {} power-on points", o.0.len()))
    )];
    Ok((off, on, notes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<DragTableFile> {
        parse_drag_table(text, Path::new("cd.csv"), None)
    }

    #[test]
    fn two_columns_with_header_comments_and_blanks() {
        let t = parse("# Cd of my rocket\nMach,Cd\n0.1,0.50\n0.5,0.52\n\n0.9,0.61\n").unwrap();
        assert_eq!(t.format, DragTableFormat::TwoColumn);
        assert_eq!(
            t.power_off.points().collect::<Vec<_>>(),
            vec![(0.1, 0.5), (0.5, 0.52), (0.9, 0.61)]
        );
        let swapped = parse("Cd;Mach\n0.5;0.1\n0.6;0.9\n").unwrap();
        assert_eq!(swapped.power_off.points().next(), Some((0.1, 0.5)));
        let blanks = parse("0.1 0.5\n0.9\t0.6\n").unwrap();
        assert_eq!(blanks.power_off.len(), 2);
    }

    #[test]
    fn text_in_a_number_column_names_line_and_column() {
        let e = parse("Mach,Cd\n0.1,0.5\n0.5,abc\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "cd.csv:3: column `Cd` (column 2): `abc` is not a number"
        );
        let e = parse("0.1,0.5,7\n").unwrap_err();
        assert!(
            e.to_string().starts_with("cd.csv:1: expected 2 columns"),
            "{e}"
        );
        let e = parse("Mach,Cd\n0.1,-0.5\n").unwrap_err();
        assert!(
            e.to_string().starts_with("cd.csv:2: Cd -0.5 must be"),
            "{e}"
        );
    }

    #[test]
    fn formats_are_recognised() {
        assert_eq!(
            detect("Mach,Alpha,CD,CD Power-Off\n"),
            DragTableFormat::RasAero
        );
        assert_eq!(
            detect("# Sim (Up to date)\n# Time (s),Mach number (),Drag coefficient ()\n0,0,0.5\n"),
            DragTableFormat::OpenRocket
        );
        assert_eq!(detect("0.1,0.5\n"), DragTableFormat::TwoColumn);
        assert_eq!(
            event("# Event APOGEE occurred at t=12.345 seconds"),
            Some(("APOGEE", 12.345))
        );
        assert_eq!(field_name("Mach number (\u{200b})"), "Mach number");
        assert_eq!(field_name("Altitude (m)"), "Altitude");
    }
}
