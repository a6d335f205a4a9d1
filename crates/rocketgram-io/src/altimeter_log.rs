//! Altimeter logs: a CSV (or blank-separated) table of time and altitude, as flight computers
//! export it, for the calibration fit ([`rocketgram_core::calibrate`]).
//!
//! What is read (the common shape of the exports, not every brand's every option):
//!
//! - **Rows.** Cells separated by `,`, `;`, tabs or blanks (the drag tables' rule), quotes
//!   around cells removed, blank lines skipped; a UTF-8 byte-order mark is accepted. The data
//!   start at the first row (not a `#` comment) whose first cell is a number; `#` lines among
//!   the data (OpenRocket's event comments) are skipped.
//! - **Header.** The line just before the data, if its first cell is not a number (a leading
//!   `#` removed: OpenRocket writes its field names as a comment). Lines before it (a summary
//!   such as Eggtimer's `Apogee: 5477 ft`, AltOS's comments) are skipped and counted.
//! - **Columns.** Time: the first header cell named `time`, `t` or `elapsed` (after the unit is
//!   taken off); altitude: the first named `height` or `agl` (AltOS's `height` is above the
//!   pad, its `altitude` above sea level), else `altitude` or `alt`, else the first containing
//!   `alt` or `height`. Without a header: the first two columns. [`LogFormat`] names them
//!   instead.
//! - **Units.** From the header cell: `Time (s)`, `time_ms`, `Altitude (ft)`, `alt_m`,
//!   `Height [m AGL]` (in brackets, or the last `_`/blank-separated word: `s`, `sec`, `ms`,
//!   `m`, `meters`, `ft`, `feet`), or from [`LogFormat`] (for a header that says none; one
//!   that contradicts the header's is an error). A time column without a
//!   unit is seconds unless its samples are more than [`MAX_SECONDS_SPACING`] apart (then it
//!   is refused: Eggtimer's `T` counts milliseconds); an altitude column without a unit is
//!   refused ([`Error::LogUnitMissing`]): feet and metres are equally common.
//! - **Checks.** A cell that is not a number, a missing cell, time that does not increase:
//!   [`Error::Input`] naming the file, the line and the column. At most [`MAX_LOG_BYTES`] and
//!   [`MAX_LOG_SAMPLES`] rows, at least [`MIN_LOG_SAMPLES`].
//!
//! Heights are taken as logged: above the pad, as barometric altimeters zero them. The
//! fixtures of `tests/it/calibrate.rs` are written by hand in these layouts.

use std::path::{Path, PathBuf};

pub use rocketgram_core::calibrate::{MAX_LOG_SAMPLES, MIN_LOG_SAMPLES};
use serde::{Deserialize, Serialize};

use crate::drag_table::split_cells;
use crate::error::{Error, Result};
use crate::motor_file::{decode_text, read_capped};
use crate::number::parse_number;
use crate::units::FOOT_M;

/// The largest altimeter log read, 64 MiB: a million rows of a wide export (AltOS writes about
/// 40 columns), far more than any flight; a larger file is refused before it is parsed (test
/// `log_size_is_bounded` in `tests/it/calibrate.rs`).
pub const MAX_LOG_BYTES: u64 = 64 << 20;

/// Median spacing of samples above which a time column without a unit is refused rather than
/// read as seconds, s: altimeters sample at 10 to 100 Hz, so samples 2 "seconds" apart are
/// milliseconds (or a very slow logger that should say so).
pub const MAX_SECONDS_SPACING: f64 = 2.0;

/// The unit of a log's time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
}

rocketgram_core::named_enum!(TimeUnit, "log time unit", [
    S => "s": "seconds",
    Ms => "ms": "milliseconds",
]);

impl TimeUnit {
    fn to_s(self) -> f64 {
        match self {
            Self::S => 1.0,
            Self::Ms => 1e-3,
        }
    }

    fn from_word(word: &str) -> Option<Self> {
        match word {
            "s" | "sec" | "secs" | "second" | "seconds" => Some(Self::S),
            "ms" | "msec" | "millis" | "millisecond" | "milliseconds" => Some(Self::Ms),
            _ => None,
        }
    }
}

/// The unit of a log's altitude column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeightUnit {
    /// Metres.
    M,
    /// International feet.
    Ft,
}

rocketgram_core::named_enum!(HeightUnit, "log altitude unit", [
    M => "m": "metres",
    Ft => "ft": "feet",
]);

impl HeightUnit {
    fn to_m(self) -> f64 {
        match self {
            Self::M => 1.0,
            Self::Ft => FOOT_M,
        }
    }

    fn from_word(word: &str) -> Option<Self> {
        match word {
            "m" | "meter" | "meters" | "metre" | "metres" => Some(Self::M),
            "ft" | "feet" | "foot" => Some(Self::Ft),
            _ => None,
        }
    }
}

/// What the caller says about a log instead of (or besides) its header.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LogFormat {
    /// The time column's header name (case ignored).
    pub time_column: Option<String>,
    /// The altitude column's header name (case ignored).
    pub altitude_column: Option<String>,
    /// The time unit, for a header that names none (one that contradicts the header's is an
    /// error).
    pub time_unit: Option<TimeUnit>,
    /// The altitude unit, as `time_unit`.
    pub altitude_unit: Option<HeightUnit>,
}

/// Where a column's unit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitSource {
    /// The header cell.
    Header,
    /// The caller ([`LogFormat`]).
    Given,
    /// Neither: the default (seconds).
    Default,
}

/// One column of a log as it was read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogColumn {
    /// The header cell (`column 2` without a header).
    pub name: String,
    /// 0-based index.
    pub index: usize,
    /// The unit's name (`s`, `ms`, `m`, `ft`).
    pub unit: &'static str,
    /// Where the unit came from.
    pub unit_from: UnitSource,
}

/// An altimeter log read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct AltimeterLog {
    /// The file.
    pub path: PathBuf,
    /// Times, s, strictly increasing.
    pub times_s: Vec<f64>,
    /// Heights, m.
    pub heights_m: Vec<f64>,
    /// The time column.
    pub time_column: LogColumn,
    /// The altitude column.
    pub altitude_column: LogColumn,
    /// The header's line (1-based), if there is one.
    pub header_line: Option<usize>,
    /// Lines before the header (a summary, comments).
    pub preamble_lines: usize,
}

impl AltimeterLog {
    /// What was read, as one sentence.
    #[must_use]
    pub fn describe(&self) -> String {
        let col = |c: &LogColumn| {
            let from = match c.unit_from {
                UnitSource::Header => "",
                UnitSource::Given => ", as given",
                UnitSource::Default => ", no unit in the header",
            };
            format!("`{}` in {}{from}", c.name, c.unit)
        };
        format!(
            "{} samples, time {}, altitude {}{}",
            self.times_s.len(),
            col(&self.time_column),
            col(&self.altitude_column),
            match (self.header_line, self.preamble_lines) {
                (Some(l), 0) => format!("; header on line {l}"),
                (Some(l), n) => format!("; header on line {l} after {n} other lines"),
                (None, _) => "; no header".to_owned(),
            }
        )
    }
}

/// Reads an altimeter log (see the module docs).
///
/// # Errors
/// [`Error::Io`] if it cannot be read, [`Error::Skipped`] for a FIFO or device,
/// [`Error::Input`] for a file above [`MAX_LOG_BYTES`] or a malformed one (naming the line and
/// the column), [`Error::LogUnitMissing`] for a column whose unit is unknown,
/// [`Error::Parse`] for UTF-16 text.
pub fn read_altimeter_log(path: &Path, format: &LogFormat) -> Result<AltimeterLog> {
    let bytes = read_capped(path, MAX_LOG_BYTES, || Error::Input {
        path: path.to_owned(),
        line: None,
        field: None,
        reason: format!(
            "more than {MAX_LOG_BYTES} bytes, too large for an altimeter log; not read"
        ),
    })?;
    let text = decode_text(&bytes, path)?;
    parse_altimeter_log(&text, path, format)
}

/// A header cell split into its lower-case name and its unit word: `Altitude (ft)` is
/// `("altitude", Some("ft"))`, `alt_m` is `("alt", Some("m"))`, `Time` is `("time", None)`.
fn name_and_unit(cell: &str) -> (String, Option<String>) {
    let lower = cell.trim().to_ascii_lowercase();
    if let Some(open) = lower.find(['(', '[']) {
        let inside = lower[open + 1..].trim_end_matches([')', ']']);
        let word = inside.split_whitespace().next().map(str::to_owned);
        return (lower[..open].trim().to_owned(), word);
    }
    let known = |w: &str| TimeUnit::from_word(w).is_some() || HeightUnit::from_word(w).is_some();
    if let Some(cut) = lower.rfind(['_', ' ']) {
        let (name, word) = (lower[..cut].trim(), &lower[cut + 1..]);
        if known(word) && !name.is_empty() {
            return (name.replace('_', " "), Some(word.to_owned()));
        }
    }
    (lower.replace('_', " "), None)
}

/// The index of the time column among the header's names.
fn time_index(names: &[(String, Option<String>)]) -> Option<usize> {
    names
        .iter()
        .position(|(n, _)| n == "t" || n.starts_with("time") || n == "elapsed")
}

/// The index of the altitude column among the header's names (see the module docs).
fn altitude_index(names: &[(String, Option<String>)]) -> Option<usize> {
    let first = |pred: &dyn Fn(&str) -> bool| names.iter().position(|(n, _)| pred(n));
    first(&|n| matches!(n, "height" | "agl" | "height agl" | "altitude agl"))
        .or_else(|| first(&|n| matches!(n, "altitude" | "alt")))
        .or_else(|| first(&|n| n.contains("alt") || n.contains("height")))
}

/// Parses the text of an altimeter log (see [`read_altimeter_log`]); `path` names it in errors.
///
/// # Errors
/// As [`read_altimeter_log`].
pub fn parse_altimeter_log(text: &str, path: &Path, format: &LogFormat) -> Result<AltimeterLog> {
    let input = |line: Option<usize>, field: Option<&str>, reason: String| Error::Input {
        path: path.to_owned(),
        line,
        field: field.map(str::to_owned),
        reason,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let clean = |cell: &str| cell.trim().trim_matches('"').trim().to_owned();
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let first_cell = |l: &str| split_cells(l).first().and_then(|c| parse_number(&clean(c)));
    let Some(start) = lines
        .iter()
        .position(|(_, l)| !l.starts_with('#') && first_cell(l).is_some())
    else {
        return Err(input(
            None,
            None,
            "no data rows: no line starts with a number".to_owned(),
        ));
    };
    let header = start
        .checked_sub(1)
        .map(|i| lines[i])
        .map(|(n, l)| (n, l.trim_start_matches('#').trim()))
        .filter(|(_, l)| first_cell(l).is_none());
    let preamble_lines = match header {
        Some(_) => start - 1,
        None => start,
    };
    let names: Vec<(String, Option<String>)> = header
        .map(|(_, l)| {
            split_cells(l)
                .iter()
                .map(|c| name_and_unit(&clean(c)))
                .collect()
        })
        .unwrap_or_default();
    let header_cells: Vec<String> = header
        .map(|(_, l)| split_cells(l).iter().map(|c| clean(c)).collect())
        .unwrap_or_default();
    let header_line = header.map(|(n, _)| n);
    // The column `given` by name, else the one found in the header, else (no header) `bare`.
    let named =
        |given: &Option<String>, found: Option<usize>, what: &str, bare: usize| -> Result<usize> {
            match given {
                Some(g) => header_cells
                    .iter()
                    .position(|c| c.eq_ignore_ascii_case(g.trim()))
                    .ok_or_else(|| {
                        input(
                            header_line,
                            Some(g),
                            format!(
                                "no {what} column `{g}` in the header; it has: {}",
                                header_cells.join(", ")
                            ),
                        )
                    }),
                None if header.is_none() => Ok(bare),
                None => found.ok_or_else(|| {
                    input(
                        header_line,
                        None,
                        format!(
                            "no {what} column in the header (it has: {}); name it",
                            header_cells.join(", ")
                        ),
                    )
                }),
            }
        };
    let it = named(&format.time_column, time_index(&names), "time", 0)?;
    let ia = named(
        &format.altitude_column,
        altitude_index(&names),
        "altitude",
        1,
    )?;
    if it == ia {
        return Err(input(
            header_line,
            header_cells.get(it).map(String::as_str),
            format!(
                "the time and altitude columns are the same column ({})",
                it + 1
            ),
        ));
    }
    let column_name = |i: usize| {
        header_cells
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("column {}", i + 1))
    };
    let header_unit = |i: usize| names.get(i).and_then(|(_, u)| u.clone());
    let (time_name, alt_name) = (column_name(it), column_name(ia));
    let contradicts = |column: &str, header: &str, given: &str| {
        input(
            header_line,
            Some(column),
            format!(
                "the header gives column `{column}` the unit `{header}`, but `{given}` was \
                 given: give no unit (the header's is used) or fix the header"
            ),
        )
    };
    // Units: the caller's, else the header's (a caller's unit that contradicts the header's is
    // an error); a unit word the header gives but that is not a
    // unit of the quantity is an error naming it.
    let (time_unit, time_from) = match (format.time_unit, header_unit(it)) {
        (Some(u), Some(w)) if TimeUnit::from_word(&w).is_some_and(|h| h != u) => {
            return Err(contradicts(&time_name, &w, rocketgram_core::Named::name(u)));
        }
        (Some(u), _) => (u, UnitSource::Given),
        (None, Some(w)) => match TimeUnit::from_word(&w) {
            Some(u) => (u, UnitSource::Header),
            None => {
                return Err(unit_missing(
                    path,
                    header_line,
                    &time_name,
                    LogQuantity::Time,
                    format!("has the unit `{w}`, which is not a time unit (s or ms)"),
                ));
            }
        },
        (None, None) => (TimeUnit::S, UnitSource::Default),
    };
    let (alt_unit, alt_from) = match (format.altitude_unit, header_unit(ia)) {
        (Some(u), Some(w)) if HeightUnit::from_word(&w).is_some_and(|h| h != u) => {
            return Err(contradicts(&alt_name, &w, rocketgram_core::Named::name(u)));
        }
        (Some(u), _) => (u, UnitSource::Given),
        (None, Some(w)) => match HeightUnit::from_word(&w) {
            Some(u) => (u, UnitSource::Header),
            None => {
                return Err(unit_missing(
                    path,
                    header_line,
                    &alt_name,
                    LogQuantity::Altitude,
                    format!("has the unit `{w}`, which is not ft or m"),
                ));
            }
        },
        (None, None) => {
            return Err(unit_missing(
                path,
                header_line,
                &alt_name,
                LogQuantity::Altitude,
                "does not say its unit, and feet and metres are both common: give it (ft or m)"
                    .to_owned(),
            ));
        }
    };
    let mut times = Vec::new();
    let mut heights = Vec::new();
    let mut last: Option<(usize, f64)> = None;
    for &(n, l) in &lines[start..] {
        if l.starts_with('#') {
            continue;
        }
        if times.len() == MAX_LOG_SAMPLES {
            return Err(input(
                Some(n),
                None,
                format!("more than {MAX_LOG_SAMPLES} samples, too many for an altimeter log"),
            ));
        }
        let cells: Vec<String> = split_cells(l).iter().map(|c| clean(c)).collect();
        let number = |i: usize, name: &str| -> Result<f64> {
            let Some(cell) = cells.get(i) else {
                return Err(input(
                    Some(n),
                    Some(name),
                    format!(
                        "column `{name}` (column {}) is missing: the line has {} cells",
                        i + 1,
                        cells.len()
                    ),
                ));
            };
            parse_number(cell).ok_or_else(|| {
                input(
                    Some(n),
                    Some(name),
                    format!(
                        "column `{name}` (column {}): `{cell}` is not a number",
                        i + 1
                    ),
                )
            })
        };
        let t = number(it, &time_name)? * time_unit.to_s();
        let h = number(ia, &alt_name)? * alt_unit.to_m();
        if let Some((ln, prev)) = last
            && t <= prev
        {
            return Err(input(
                Some(n),
                Some(&time_name),
                if t < prev {
                    format!(
                        "time runs backwards: {} s after {} s on line {ln}",
                        rocketgram_core::error::Num(t),
                        rocketgram_core::error::Num(prev)
                    )
                } else {
                    format!(
                        "time does not advance: {} s again (line {ln})",
                        rocketgram_core::error::Num(t)
                    )
                },
            ));
        }
        last = Some((n, t));
        times.push(t);
        heights.push(h);
    }
    if times.len() < MIN_LOG_SAMPLES {
        return Err(input(
            None,
            None,
            format!(
                "only {} samples: an altimeter log needs at least {MIN_LOG_SAMPLES}",
                times.len()
            ),
        ));
    }
    if time_from == UnitSource::Default {
        let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(f64::total_cmp);
        let median = gaps[gaps.len() / 2];
        if median > MAX_SECONDS_SPACING {
            return Err(unit_missing(
                path,
                header_line,
                &time_name,
                LogQuantity::Time,
                format!(
                    "does not say its unit, and read as seconds its samples are {} s apart: \
                     give it (ms if it counts milliseconds)",
                    rocketgram_core::error::Num(median)
                ),
            ));
        }
    }
    Ok(AltimeterLog {
        path: path.to_owned(),
        times_s: times,
        heights_m: heights,
        time_column: LogColumn {
            name: time_name,
            index: it,
            unit: rocketgram_core::Named::name(time_unit),
            unit_from: time_from,
        },
        altitude_column: LogColumn {
            name: alt_name,
            index: ia,
            unit: rocketgram_core::Named::name(alt_unit),
            unit_from: alt_from,
        },
        header_line,
        preamble_lines,
    })
}

/// The quantity of a log column whose unit is missing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogQuantity {
    /// The time column.
    Time,
    /// The altitude column.
    Altitude,
}

impl std::fmt::Display for LogQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Time => "time",
            Self::Altitude => "altitude",
        })
    }
}

fn unit_missing(
    path: &Path,
    line: Option<usize>,
    column: &str,
    quantity: LogQuantity,
    why: String,
) -> Error {
    Error::LogUnitMissing {
        path: path.to_owned(),
        line,
        column: column.to_owned(),
        quantity,
        why,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_cells_give_name_and_unit() {
        for (cell, name, unit) in [
            ("Altitude (ft)", "altitude", Some("ft")),
            ("Time (s)", "time", Some("s")),
            ("alt_m", "alt", Some("m")),
            ("time_ms", "time", Some("ms")),
            ("Height [m AGL]", "height", Some("m")),
            ("Alt", "alt", None),
            ("Filt_Alt", "filt alt", None),
            ("T", "t", None),
        ] {
            assert_eq!(
                name_and_unit(cell),
                (name.to_owned(), unit.map(str::to_owned)),
                "{cell}"
            );
        }
    }
}
