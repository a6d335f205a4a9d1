//! `rocket.toml`: a rocket description for the motor guide, with units in the values.
//!
//! ```toml
//! name = "Mongoose 54"
//! dry_mass = "1.45kg"            # ready to fly, without the motor
//! diameter = "54mm"              # body (reference) diameter
//! cd = 0.55                      # constant Cd ... or a table:
//! # cd_table = "mongoose.csv"    # Mach/Cd CSV, RASAero II or OpenRocket export (relative path)
//! # cd_table_format = "rasaero"  # two_column, rasaero or openrocket (default: recognised)
//! mount_diameter = "38mm"        # motor mount
//! max_motor_length = "250mm"     # optional
//! rail_length = "1.5m"           # launch rail or rod (default 1 m)
//! cd_uncertainty = "10%"         # or an absolute 0.05
//! dry_mass_uncertainty = "50g"   # or "5%"
//!
//! [launch]                       # optional: the day's conditions
//! site_altitude = "1400m"
//! temperature = "30C"            # or temperature_offset = "5K" (from the standard day)
//! ceiling = "3000ft"             # waiver ceiling above ground level
//! ```
//!
//! Values are strings with a unit (`units`: `kg`, `g`, `lb`, `oz`; `mm`, `cm`, `m`, `in`,
//! `ft`; `C`, `F`, `K`) or plain numbers in SI units (a bare diameter is mm, as on the command
//! line). `cd` and `cd_table` exclude each other; `dry_mass`, `diameter`, `mount_diameter` and
//! one of them are required. Unknown keys, bad values and missing keys are
//! [`Error::Input`] naming the file, the line and the key (a key close to a known one is
//! suggested).

use std::path::{Path, PathBuf};

use rocketgram_core::LaunchSite;
use rocketgram_core::rocket::{
    DEFAULT_RAIL_LENGTH_M, LaunchConditions, RocketDescription, RocketDrag,
};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::drag_table::{DragTableFile, DragTableFormat, read_drag_table};
use crate::error::{Error, Result};
use crate::units::{self, Amount};

/// Keys of the top-level table.
const ROCKET_KEYS: [&str; 12] = [
    "name",
    "dry_mass",
    "diameter",
    "cd",
    "cd_table",
    "cd_table_format",
    "mount_diameter",
    "max_motor_length",
    "rail_length",
    "cd_uncertainty",
    "dry_mass_uncertainty",
    "launch",
];

/// Keys of `[launch]`.
const LAUNCH_KEYS: [&str; 4] = [
    "site_altitude",
    "temperature",
    "temperature_offset",
    "ceiling",
];

/// The day's conditions a rocket file may give (each may be overridden by the caller).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LaunchFile {
    /// Site altitude, m.
    pub site_altitude_m: Option<f64>,
    /// Temperature of the day at the site, K.
    pub temperature_k: Option<f64>,
    /// Temperature offset from the standard day, K.
    pub temperature_offset_k: Option<f64>,
    /// Ceiling above ground level, m.
    pub ceiling_agl_m: Option<f64>,
}

/// A rocket file, read.
#[derive(Debug, Clone, PartialEq)]
pub struct RocketFile {
    /// The file.
    pub path: PathBuf,
    /// The rocket.
    pub rocket: RocketDescription,
    /// Its drag table, when it gives one (with what was done to it).
    pub drag_table: Option<DragTableFile>,
    /// The `[launch]` table.
    pub launch: LaunchFile,
}

/// Reads a rocket file.
///
/// # Errors
/// [`Error::Io`] if it cannot be read; [`Error::Input`] for bad TOML, an unknown key, a bad or
/// missing value (naming the line and the key); the drag table's errors.
pub fn read_rocket_file(path: &Path) -> Result<RocketFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_rocket_file(&text, path)
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Levenshtein distance, for "did you mean".
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            let cost = usize::from(ca != cb);
            cur[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Reading one file: its text and path for messages.
struct Reader<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Reader<'_> {
    fn error(
        &self,
        span: Option<std::ops::Range<usize>>,
        key: Option<&str>,
        reason: String,
    ) -> Error {
        Error::Input {
            path: self.path.to_owned(),
            line: span.map(|s| line_of(self.text, s.start)),
            field: key.map(str::to_owned),
            reason,
        }
    }

    /// Unknown keys of a table are errors, with a suggestion.
    fn check_keys(&self, table: &DeTable<'_>, known: &[&str], section: &str) -> Result<()> {
        for (key, _) in table {
            let name = key.get_ref().as_ref();
            if known.contains(&name) {
                continue;
            }
            let near = known
                .iter()
                .map(|k| (distance(name, k), *k))
                .min()
                .filter(|(d, _)| *d <= 3);
            let hint = near.map_or_else(String::new, |(_, k)| format!(" (did you mean `{k}`?)"));
            return Err(self.error(
                Some(key.span()),
                Some(name),
                format!(
                    "unknown key `{name}`{section}{hint}; known keys: {}",
                    known.join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// The text of a value: a string as it is, a number as written.
    fn value_text(&self, key: &str, v: &Spanned<DeValue<'_>>) -> Result<String> {
        match v.get_ref() {
            DeValue::String(s) => Ok(s.to_string()),
            DeValue::Integer(i) if i.radix() == 10 => Ok(i.as_str().replace('_', "")),
            DeValue::Float(f) => Ok(f.as_str().replace('_', "")),
            other => Err(self.error(
                Some(v.span()),
                Some(key),
                format!(
                    "`{key}` must be a number or a string with a unit, not a {}",
                    other.type_str()
                ),
            )),
        }
    }

    /// A value converted by a unit-aware parser, `None` when the key is absent.
    fn get<T>(
        &self,
        table: &DeTable<'_>,
        key: &str,
        parse: impl Fn(&str) -> std::result::Result<T, String>,
    ) -> Result<Option<T>> {
        let Some(v) = table.get(key) else {
            return Ok(None);
        };
        let text = self.value_text(key, v)?;
        parse(&text)
            .map(Some)
            .map_err(|e| self.error(Some(v.span()), Some(key), format!("{key}: {e}")))
    }

    fn required<T>(
        &self,
        table: &DeTable<'_>,
        key: &str,
        what: &str,
        parse: impl Fn(&str) -> std::result::Result<T, String>,
    ) -> Result<T> {
        self.get(table, key, parse)?
            .ok_or_else(|| self.error(None, Some(key), format!("missing key `{key}` ({what})")))
    }

    fn string(
        &self,
        table: &DeTable<'_>,
        key: &str,
    ) -> Result<Option<(String, std::ops::Range<usize>)>> {
        match table.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::String(s) => Ok(Some((s.to_string(), v.span()))),
                other => Err(self.error(
                    Some(v.span()),
                    Some(key),
                    format!("`{key}` must be a string, not a {}", other.type_str()),
                )),
            },
        }
    }
}

/// Parses the text of a rocket file; `path` names it in messages and anchors a relative
/// `cd_table` path.
///
/// # Errors
/// As [`read_rocket_file`].
pub fn parse_rocket_file(text: &str, path: &Path) -> Result<RocketFile> {
    let r = Reader { text, path };
    let doc = DeTable::parse(text).map_err(|e| {
        r.error(
            e.span(),
            None,
            format!("not valid TOML: {}", e.message().trim()),
        )
    })?;
    let table = doc.get_ref();
    r.check_keys(table, &ROCKET_KEYS, "")?;
    let name = r.string(table, "name")?.map(|(s, _)| s);
    let dry_mass_kg = r.required(
        table,
        "dry_mass",
        "the rocket's mass without motor, e.g. \"1.2kg\"",
        units::mass_kg,
    )?;
    let diameter_m = r.required(
        table,
        "diameter",
        "the body diameter, e.g. \"54mm\"",
        units::diameter_m,
    )?;
    let mount_diameter_m = r.required(
        table,
        "mount_diameter",
        "the motor mount diameter, e.g. \"38mm\"",
        units::diameter_m,
    )?;
    let max_motor_length_m = r.get(table, "max_motor_length", units::diameter_m)?;
    let rail_length_m = r.get(table, "rail_length", units::length_m)?;
    let cd = r.get(table, "cd", units::number)?;
    let table_path = r.string(table, "cd_table")?;
    let format = match r.string(table, "cd_table_format")? {
        None => None,
        Some((s, span)) => Some(s.parse::<DragTableFormat>().map_err(|e| {
            r.error(
                Some(span),
                Some("cd_table_format"),
                format!("cd_table_format: {e}"),
            )
        })?),
    };
    let (drag, drag_table) = match (cd, table_path) {
        (Some(_), Some((_, span))) => {
            return Err(r.error(
                Some(span),
                Some("cd_table"),
                "give either `cd` or `cd_table`, not both".to_owned(),
            ));
        }
        (None, None) => {
            return Err(r.error(
                None,
                Some("cd"),
                "missing key `cd` (the drag coefficient, e.g. 0.55) or `cd_table` (a Mach/Cd \
                 CSV file)"
                    .to_owned(),
            ));
        }
        (Some(cd), None) => (RocketDrag::Constant { cd }, None),
        (None, Some((file, _))) => {
            let file = PathBuf::from(file);
            let full = if file.is_absolute() {
                file
            } else {
                path.parent().unwrap_or(Path::new(".")).join(file)
            };
            let t = read_drag_table(&full, format)?;
            (t.drag(), Some(t))
        }
    };
    let cd0 = drag.cd_low_mach();
    let cd_uncertainty = r
        .get(table, "cd_uncertainty", |s| units::amount(s, units::number))?
        .map_or(0.0, |a: Amount| a.of(cd0));
    let dry_mass_uncertainty_kg = r
        .get(table, "dry_mass_uncertainty", |s| {
            units::amount(s, units::mass_kg)
        })?
        .map_or(0.0, |a: Amount| a.of(dry_mass_kg));
    let rocket = RocketDescription {
        name,
        dry_mass_kg,
        diameter_m,
        drag,
        mount_diameter_m,
        max_motor_length_m,
        rail_length_m: rail_length_m.unwrap_or(DEFAULT_RAIL_LENGTH_M),
        cd_uncertainty,
        dry_mass_uncertainty_kg,
    };
    rocket.validate().map_err(|e| {
        let key = core_key(&e);
        let span = key.and_then(|k| table.get(k)).map(Spanned::span);
        r.error(span, key, e.to_string())
    })?;
    let launch = match table.get("launch") {
        None => LaunchFile::default(),
        Some(v) => {
            let DeValue::Table(t) = v.get_ref() else {
                return Err(r.error(
                    Some(v.span()),
                    Some("launch"),
                    "`launch` must be a table: [launch]".to_owned(),
                ));
            };
            r.check_keys(t, &LAUNCH_KEYS, " in [launch]")?;
            let temperature_k = r.get(t, "temperature", units::temperature_k)?;
            let temperature_offset_k =
                r.get(t, "temperature_offset", units::temperature_difference_k)?;
            if temperature_k.is_some() && temperature_offset_k.is_some() {
                return Err(r.error(
                    t.get("temperature_offset").map(Spanned::span),
                    Some("temperature_offset"),
                    "give either `temperature` or `temperature_offset`, not both".to_owned(),
                ));
            }
            LaunchFile {
                site_altitude_m: r.get(t, "site_altitude", units::length_m)?,
                temperature_k,
                temperature_offset_k,
                ceiling_agl_m: r.get(t, "ceiling", units::length_m)?,
            }
        }
    };
    Ok(RocketFile {
        path: path.to_owned(),
        rocket,
        drag_table,
        launch,
    })
}

/// Values given besides (or instead of) a rocket file, by the command line or Python: each
/// replaces the file's value. Units are SI; amounts may be fractions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RocketOverrides {
    /// A name.
    pub name: Option<String>,
    /// Dry mass, kg.
    pub dry_mass_kg: Option<f64>,
    /// Body diameter, m.
    pub diameter_m: Option<f64>,
    /// A constant `Cd` (replaces a file's table).
    pub cd: Option<f64>,
    /// A drag table file (replaces a file's `cd`).
    pub cd_table: Option<PathBuf>,
    /// Its layout (`None`: recognised).
    pub cd_table_format: Option<DragTableFormat>,
    /// Motor mount diameter, m.
    pub mount_diameter_m: Option<f64>,
    /// Longest motor, m.
    pub max_motor_length_m: Option<f64>,
    /// Rail length, m.
    pub rail_length_m: Option<f64>,
    /// `Cd` uncertainty (absolute, or a fraction of the low-Mach `Cd`).
    pub cd_uncertainty: Option<Amount>,
    /// Dry-mass uncertainty (kg, or a fraction of the dry mass).
    pub dry_mass_uncertainty: Option<Amount>,
}

/// A rocket from an optional file and overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct RocketInput {
    /// The rocket.
    pub rocket: RocketDescription,
    /// The drag table flown, if any.
    pub drag_table: Option<DragTableFile>,
    /// The file's `[launch]` table (empty without a file).
    pub launch: LaunchFile,
}

/// The rocket of `file` (if any) with `over` applied.
///
/// # Errors
/// The file's errors; [`Error::Input`] naming the missing value (`dry_mass`, `diameter`,
/// `mount_diameter`, `cd` or `cd_table`) when neither the file nor `over` gives it; the drag
/// table's errors; the core's validation of the result.
pub fn rocket_input(file: Option<&Path>, over: &RocketOverrides) -> Result<RocketInput> {
    let base = file.map(read_rocket_file).transpose()?;
    let origin = file.map_or_else(|| PathBuf::from("<arguments>"), Path::to_owned);
    let missing = |key: &str, what: &str| Error::Input {
        path: origin.clone(),
        line: None,
        field: Some(key.to_owned()),
        reason: format!(
            "no {what}: give `{key}` in the rocket file or as an argument ({})",
            key.replace('_', "-")
        ),
    };
    let b = base.as_ref().map(|f| &f.rocket);
    let pick = |given: Option<f64>, from_file: Option<f64>, key: &str, what: &str| {
        given.or(from_file).ok_or_else(|| missing(key, what))
    };
    let dry_mass_kg = pick(
        over.dry_mass_kg,
        b.map(|r| r.dry_mass_kg),
        "dry_mass",
        "dry mass",
    )?;
    let diameter_m = pick(
        over.diameter_m,
        b.map(|r| r.diameter_m),
        "diameter",
        "body diameter",
    )?;
    let mount_diameter_m = pick(
        over.mount_diameter_m,
        b.map(|r| r.mount_diameter_m),
        "mount_diameter",
        "motor mount diameter",
    )?;
    let (drag, drag_table) = match (over.cd, &over.cd_table) {
        (Some(_), Some(_)) => {
            return Err(Error::Input {
                path: origin,
                line: None,
                field: Some("cd".to_owned()),
                reason: "give either a cd or a cd table, not both".to_owned(),
            });
        }
        (Some(cd), None) => (RocketDrag::Constant { cd }, None),
        (None, Some(t)) => {
            let table = read_drag_table(t, over.cd_table_format)?;
            (table.drag(), Some(table))
        }
        (None, None) => match &base {
            Some(f) => (f.rocket.drag.clone(), f.drag_table.clone()),
            None => return Err(missing("cd", "drag coefficient (cd, or cd_table)")),
        },
    };
    let cd0 = drag.cd_low_mach();
    // An amount given as a fraction follows the (possibly new) Cd and dry mass.
    let cd_uncertainty = match over.cd_uncertainty {
        Some(a) => a.of(cd0),
        None => b.map_or(0.0, |r| r.cd_uncertainty),
    };
    let dry_mass_uncertainty_kg = match over.dry_mass_uncertainty {
        Some(a) => a.of(dry_mass_kg),
        None => b.map_or(0.0, |r| r.dry_mass_uncertainty_kg),
    };
    let rocket = RocketDescription {
        name: over.name.clone().or_else(|| b.and_then(|r| r.name.clone())),
        dry_mass_kg,
        diameter_m,
        drag,
        mount_diameter_m,
        max_motor_length_m: over
            .max_motor_length_m
            .or_else(|| b.and_then(|r| r.max_motor_length_m)),
        rail_length_m: over
            .rail_length_m
            .or_else(|| b.map(|r| r.rail_length_m))
            .unwrap_or(DEFAULT_RAIL_LENGTH_M),
        cd_uncertainty,
        dry_mass_uncertainty_kg,
    };
    rocket.validate()?;
    Ok(RocketInput {
        rocket,
        drag_table,
        launch: base.map(|f| f.launch).unwrap_or_default(),
    })
}

/// The day's conditions given besides a rocket file's `[launch]`, each replacing the file's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LaunchOverrides {
    /// Site altitude, m.
    pub site_altitude_m: Option<f64>,
    /// Temperature at the site, K (replaces any offset).
    pub temperature_k: Option<f64>,
    /// Temperature offset from the standard day, K (replaces any temperature).
    pub temperature_offset_k: Option<f64>,
    /// Ceiling above ground level, m.
    pub ceiling_agl_m: Option<f64>,
}

/// The launch conditions of a file's `[launch]` with `over` applied: altitude 0 m, the
/// standard day and no ceiling unless given. A temperature is turned into the offset from the
/// standard day at the site ([`rocketgram_core::rocket::temperature_offset_for`]).
///
/// # Errors
/// The core's validation (altitude, ceiling, offset within +-100 K).
pub fn launch_conditions(file: &LaunchFile, over: &LaunchOverrides) -> Result<LaunchConditions> {
    let altitude_m = over.site_altitude_m.or(file.site_altitude_m).unwrap_or(0.0);
    let offset = match (over.temperature_k, over.temperature_offset_k) {
        (Some(t), _) => rocketgram_core::rocket::temperature_offset_for(altitude_m, t),
        (None, Some(o)) => o,
        (None, None) => match (file.temperature_k, file.temperature_offset_k) {
            (Some(t), _) => rocketgram_core::rocket::temperature_offset_for(altitude_m, t),
            (None, Some(o)) => o,
            (None, None) => 0.0,
        },
    };
    let launch = LaunchConditions {
        site: LaunchSite {
            altitude_m,
            temperature_offset_k: offset,
        },
        ceiling_agl_m: over.ceiling_agl_m.or(file.ceiling_agl_m),
    };
    launch.validate()?;
    rocketgram_core::StandardAtmosphere::new(offset)?;
    Ok(launch)
}

/// Lowest and highest liftoff mass (kg) and drag parameter (kg/m).
pub type UncertaintyBox = ((f64, f64), (f64, f64));

/// The box of liftoff masses and drag parameters of one flight with stated uncertainties: the
/// mass `m ± dm` (`dm` absolute, or a fraction of `m`), and `K ± dK` where a fraction scales
/// `K` and an absolute value is a `Cd` difference (`dK = K dCd/Cd`), or, for a drag given as
/// `K`, a `K` difference. `None` when neither is given.
///
/// # Errors
/// [`Error::Core`] ([`rocketgram_core::Error::OutOfRange`]) unless each half width is `>= 0`
/// and below its value.
pub fn uncertainty_box(
    rocket: &rocketgram_core::Rocket,
    k_kg_m: f64,
    cd_uncertainty: Option<Amount>,
    mass_uncertainty: Option<Amount>,
) -> Result<Option<UncertaintyBox>> {
    if cd_uncertainty.is_none() && mass_uncertainty.is_none() {
        return Ok(None);
    }
    let m = rocket.liftoff_mass_kg;
    let dm = mass_uncertainty.map_or(0.0, |a| a.of(m));
    let dk = match (cd_uncertainty, rocket.drag) {
        (None, _) => 0.0,
        (Some(Amount::Fraction(f)), _) => f * k_kg_m,
        (Some(Amount::Absolute(d)), rocketgram_core::Drag::Body { cd, .. }) => k_kg_m * d / cd,
        (Some(Amount::Absolute(d)), rocketgram_core::Drag::K(_)) => d,
    };
    let bad = |name, value, allowed| {
        Error::Core(rocketgram_core::Error::OutOfRange {
            name,
            value,
            allowed,
        })
    };
    if !(dm.is_finite() && dm >= 0.0 && dm < m) {
        return Err(bad("mass uncertainty", dm, ">= 0 and below the mass"));
    }
    if !(dk.is_finite() && dk >= 0.0 && dk < k_kg_m) {
        return Err(bad(
            "Cd uncertainty",
            dk,
            ">= 0 and below the value (as K, kg/m)",
        ));
    }
    Ok(Some(((m - dm, m + dm), (k_kg_m - dk, k_kg_m + dk))))
}

/// What a flyer gives of one rocket for one motor's questions (`rocketgram limits`): values
/// on their own, or over a rocket description (a rocket file's), each replacing its value.
/// Units are SI.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RocketValues {
    /// Liftoff mass, motor loaded, kg.
    pub liftoff_mass_kg: Option<f64>,
    /// Dry mass, kg (the motor's loaded mass is added).
    pub dry_mass_kg: Option<f64>,
    /// Body diameter, m.
    pub diameter_m: Option<f64>,
    /// A constant `Cd` (replaces a description's table).
    pub cd: Option<f64>,
    /// The drag parameter at the site, kg/m (instead of a body; not with a description).
    pub k_kg_m: Option<f64>,
}

/// One rocket on one motor, as far as it was given: the engine's rocket when both a mass and
/// a drag are known, the body diameter when one is, and the flight configuration with the
/// description's drag table.
#[derive(Debug, Clone, PartialEq)]
pub struct RocketOnMotor {
    /// Liftoff mass and drag, when both are known.
    pub rocket: Option<rocketgram_core::Rocket>,
    /// Body diameter, m.
    pub diameter_m: Option<f64>,
    /// `base` with the description's drag shape (a table that no `cd` replaced).
    pub config: rocketgram_core::FlightConfig,
}

/// The rocket of `values` over `description` on a motor of loaded mass `motor_loaded_kg`:
/// liftoff mass = the given liftoff mass, else the dry mass (given, else the description's)
/// plus the motor's; drag = `K`, else a body of the diameter with `Cd` (given, else the
/// description's low-Mach `Cd`, its table flown as the drag shape). The engine checks the
/// values' ranges when it flies them.
///
/// # Errors
/// [`Error::Input`] naming the argument for `k` with a description or with a diameter, a `cd`
/// without a diameter, and a mass without a drag.
pub fn rocket_on_motor(
    description: Option<&RocketDescription>,
    values: &RocketValues,
    motor_loaded_kg: f64,
    base: &rocketgram_core::FlightConfig,
) -> Result<RocketOnMotor> {
    let bad = |field: &str, reason: &str| Error::Input {
        path: PathBuf::from("<arguments>"),
        line: None,
        field: Some(field.to_owned()),
        reason: reason.to_owned(),
    };
    if values.k_kg_m.is_some() && (description.is_some() || values.diameter_m.is_some()) {
        return Err(bad(
            "k",
            "give the drag either as k, or as a body (a diameter with cd, or a rocket file), \
             not both",
        ));
    }
    let dry = values.dry_mass_kg.or(description.map(|r| r.dry_mass_kg));
    let liftoff_mass_kg = values.liftoff_mass_kg.or(dry.map(|d| d + motor_loaded_kg));
    let diameter_m = values.diameter_m.or(description.map(|r| r.diameter_m));
    let cd = values.cd.or(description.map(|r| r.drag.cd_low_mach()));
    let config = match description {
        Some(r) if values.cd.is_none() => r.flight_config(base),
        _ => base.clone(),
    };
    let drag = match (values.k_kg_m, diameter_m, cd) {
        (Some(k), _, _) => Some(rocketgram_core::Drag::K(k)),
        (None, Some(diameter_m), Some(cd)) => Some(rocketgram_core::Drag::Body { diameter_m, cd }),
        (None, None, Some(_)) => {
            return Err(bad(
                "cd",
                "cd needs the body diameter: give diameter too, or the drag as k",
            ));
        }
        (None, _, None) => None,
    };
    if liftoff_mass_kg.is_some() && drag.is_none() {
        return Err(bad(
            "cd",
            "a rocket's mass needs its drag: give the diameter with cd, or k, or a rocket file",
        ));
    }
    Ok(RocketOnMotor {
        rocket: liftoff_mass_kg
            .zip(drag)
            .map(|(liftoff_mass_kg, drag)| rocketgram_core::Rocket {
                liftoff_mass_kg,
                drag,
            }),
        diameter_m,
        config,
    })
}

/// The file key a core validation error is about.
fn core_key(e: &rocketgram_core::Error) -> Option<&'static str> {
    match e {
        rocketgram_core::Error::OutOfRange { name, .. } => Some(match *name {
            "dry mass" => "dry_mass",
            "diameter" => "diameter",
            "Cd" => "cd",
            "mount diameter" => "mount_diameter",
            "max motor length" => "max_motor_length",
            "rail length" => "rail_length",
            "Cd uncertainty" => "cd_uncertainty",
            "dry mass uncertainty" => "dry_mass_uncertainty",
            _ => return None,
        }),
        _ => None,
    }
}

impl DragTableFile {
    /// The rocket's drag from this table.
    #[must_use]
    pub fn drag(&self) -> RocketDrag {
        RocketDrag::Table {
            power_off: self.power_off.clone(),
            power_on: self.power_on.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<RocketFile> {
        parse_rocket_file(text, Path::new("rocket.toml"))
    }

    #[test]
    fn a_full_file_in_mixed_units() {
        let f = parse(
            "name = \"Mongoose\"\ndry_mass = \"3.2lb\"\ndiameter = 54\ncd = 0.55\n\
             mount_diameter = \"1.5in\"\nmax_motor_length = \"250mm\"\nrail_length = \"6ft\"\n\
             cd_uncertainty = \"10%\"\ndry_mass_uncertainty = \"2oz\"\n\n[launch]\n\
             site_altitude = \"4600ft\"\ntemperature = \"86F\"\nceiling = \"10000ft\"\n",
        )
        .unwrap();
        let r = &f.rocket;
        assert_eq!(r.name.as_deref(), Some("Mongoose"));
        assert!((r.dry_mass_kg - 3.2 * units::POUND_KG).abs() < 1e-12);
        assert!((r.diameter_m - 0.054).abs() < 1e-15);
        assert!((r.mount_diameter_m - 1.5 * units::INCH_M).abs() < 1e-15);
        assert_eq!(r.max_motor_length_m, Some(0.25));
        assert!((r.rail_length_m - 6.0 * units::FOOT_M).abs() < 1e-12);
        assert!((r.cd_uncertainty - 0.055).abs() < 1e-15);
        assert!((r.dry_mass_uncertainty_kg - 2.0 * units::OUNCE_KG).abs() < 1e-15);
        assert!((f.launch.site_altitude_m.unwrap() - 4600.0 * units::FOOT_M).abs() < 1e-9);
        assert!((f.launch.temperature_k.unwrap() - 303.15).abs() < 1e-12);
        assert!((f.launch.ceiling_agl_m.unwrap() - 3048.0).abs() < 1e-9);
    }

    #[test]
    fn errors_name_the_line_and_key() {
        let typo = parse("dry_mas = \"1kg\"\ndiameter = 54\n").unwrap_err();
        let text = typo.to_string();
        assert!(
            text.starts_with("rocket.toml:1: unknown key `dry_mas`"),
            "{text}"
        );
        assert!(text.contains("did you mean `dry_mass`"), "{text}");
        let unit = parse("dry_mass = \"1kg\"\ndiameter = \"54 mmm\"\n").unwrap_err();
        assert!(
            unit.to_string()
                .starts_with("rocket.toml:2: diameter: unknown length unit `mmm`"),
            "{unit}"
        );
        let missing = parse("dry_mass = \"1kg\"\ndiameter = 54\ncd = 0.5\n").unwrap_err();
        assert!(
            missing.to_string().contains("missing key `mount_diameter`"),
            "{missing}"
        );
        assert!(matches!(missing, Error::Input { line: None, .. }));
        let range = parse("dry_mass = \"1kg\"\ndiameter = 54\ncd = 0.5\nmount_diameter = 75\n")
            .unwrap_err();
        assert!(
            range
                .to_string()
                .starts_with("rocket.toml:4: mount diameter"),
            "{range}"
        );
        let launch =
            parse("dry_mass=1\ndiameter=54\ncd=0.5\nmount_diameter=38\n[launch]\nceilng=\"1km\"\n")
                .unwrap_err();
        assert!(
            launch
                .to_string()
                .contains(":6: unknown key `ceilng` in [launch] (did you mean `ceiling`?)"),
            "{launch}"
        );
        let toml = parse("dry_mass = \n").unwrap_err();
        assert!(
            toml.to_string()
                .starts_with("rocket.toml:1: not valid TOML"),
            "{toml}"
        );
        let both =
            parse("dry_mass=1\ndiameter=54\ncd=0.5\ncd_table=\"x.csv\"\nmount_diameter=38\n")
                .unwrap_err();
        assert!(
            both.to_string()
                .contains(":4: give either `cd` or `cd_table`"),
            "{both}"
        );
        let kind = parse("dry_mass=true\n").unwrap_err();
        assert!(
            kind.to_string()
                .contains("must be a number or a string with a unit, not a boolean"),
            "{kind}"
        );
    }
}
