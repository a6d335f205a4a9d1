//! RockSim `.rse` parser.
//!
//! An `.rse` file is XML: `engine-database/engine-list/engine`, whose attributes give the motor
//! (`code`, `mfg`, `dia` and `len` in mm, `initWt` and `propWt` in g, `delays`, `Itot` in N s,
//! plus RockSim display settings that are ignored), and `engine/data/eng-data` elements with the
//! points: `t` s, `f` N, `m` propellant remaining in g, `cg` mm (ignored), in any attribute
//! order.
//!
//! The `m` column becomes the [`MassCurve`] in kg. The motor's propellant mass is `propWt`, the
//! figure the `.eng` twin and the ThrustCurve.org metadata agree with; in the few files whose
//! `m` starts elsewhere (`m(t0) != propWt`, e.g. a tenth of it or `100182` for 182 g), the
//! shape of the `m` column is still RockSim's `m0 (1 - I(t)/I_tot)`, so it is scaled to start
//! at `propWt`, with a warning. A column that is all zero, negative, or increasing is dropped
//! with a [`WarningKind::MassCurveDropped`] warning.

use std::path::Path;

use rocketgram_core::MassCurve;
use roxmltree::{Document, Node};

use crate::checks::suspicions;
use crate::curve::{Point, build_curve};
use crate::delays::parse_delays_checked;
use crate::error::{Error, Location, Result};
use crate::number::parse_number;
use crate::parsed::{FileFormat, MotorFile, Warning, WarningKind};

/// Relative difference between `m(t0)` and `propWt` above which the mass curve is rescaled
/// (below it, e.g. `propWt="205.999"` with `m="206."`, the two are the same figure rounded).
const MASS_START_TOLERANCE: f64 = 0.01;

/// Parses the text of a RockSim `.rse` file read from `path` (used in error messages): its first
/// `<engine>`; further ones are reported with a [`WarningKind::Other`] warning.
///
/// # Errors
/// [`Error::Parse`] with the element and its line ([`Location::Element`]), or the line of an XML
/// syntax error ([`Location::Line`]).
pub fn parse_rse(text: &str, path: &Path) -> Result<MotorFile> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let doc = Document::parse(text).map_err(|e| {
        Error::parse(
            path,
            Location::Line(e.pos().row as usize),
            format!("invalid XML: {e}"),
        )
    })?;
    let at = |node: Node, reason: String| {
        Error::parse(
            path,
            Location::Element {
                name: node.tag_name().name().to_owned(),
                line: doc.text_pos_at(node.range().start).row as usize,
            },
            reason,
        )
    };
    let root = doc.root_element();
    if root.tag_name().name() != "engine-database" {
        return Err(at(
            root,
            "the root element must be <engine-database>".to_owned(),
        ));
    }
    let list = child(root, "engine-list")
        .ok_or_else(|| at(root, "no <engine-list> element".to_owned()))?;
    let engines: Vec<Node> = list
        .children()
        .filter(|n| n.has_tag_name("engine"))
        .collect();
    let engine = *engines
        .first()
        .ok_or_else(|| at(list, "no <engine> element".to_owned()))?;

    let text_attr = |name: &str| -> Result<String> {
        engine
            .attribute(name)
            .map(|v| v.trim().to_owned())
            .ok_or_else(|| at(engine, format!("attribute `{name}` is missing")))
    };
    let number_attr = |name: &str, meaning: &str, positive: bool| -> Result<f64> {
        let raw = engine
            .attribute(name)
            .ok_or_else(|| at(engine, format!("attribute `{name}` ({meaning}) is missing")))?;
        let value = parse_number(raw.trim()).ok_or_else(|| {
            at(
                engine,
                format!("attribute `{name}` ({meaning}): `{raw}` is not a number"),
            )
        })?;
        if value > 0.0 || (!positive && value == 0.0) {
            Ok(value)
        } else {
            let allowed = if positive { "> 0" } else { ">= 0" };
            Err(at(
                engine,
                format!(
                    "attribute `{name}` ({meaning}): {value} is out of range, must be {allowed}"
                ),
            ))
        }
    };
    let name = text_attr("code")?;
    let manufacturer = text_attr("mfg")?;
    let diameter_mm = number_attr("dia", "diameter, mm", true)?;
    let length_mm = number_attr("len", "length, mm", false)?;
    let total_g = number_attr("initWt", "loaded motor mass, g", true)?;
    let propellant_g = number_attr("propWt", "propellant mass, g", false)?;
    if propellant_g > total_g {
        return Err(at(
            engine,
            format!(
                "attribute `propWt` (propellant mass, g) {propellant_g} exceeds `initWt` (loaded \
                 motor mass, g) {total_g}"
            ),
        ));
    }
    let header_impulse_ns = match engine.attribute("Itot") {
        Some(_) => Some(number_attr("Itot", "total impulse, N s", false)?),
        None => None,
    };
    let delays_raw = engine.attribute("delays").unwrap_or("").trim().to_owned();

    let data = child(engine, "data").ok_or_else(|| at(engine, "no <data> element".to_owned()))?;
    let mut points = Vec::new();
    for point in data.children().filter(|n| n.has_tag_name("eng-data")) {
        let value = |name: &str, meaning: &str| -> Result<Option<f64>> {
            let Some(raw) = point.attribute(name) else {
                return Ok(None);
            };
            let v = parse_number(raw.trim()).ok_or_else(|| {
                at(
                    point,
                    format!("attribute `{name}` ({meaning}): `{raw}` is not a number"),
                )
            })?;
            Ok(Some(v))
        };
        let required = |name: &str, meaning: &str| -> Result<f64> {
            let v = value(name, meaning)?
                .ok_or_else(|| at(point, format!("attribute `{name}` ({meaning}) is missing")))?;
            if v < 0.0 {
                return Err(at(
                    point,
                    format!("attribute `{name}` ({meaning}): {v} is negative"),
                ));
            }
            Ok(v)
        };
        points.push(Point {
            t: required("t", "time, s")?,
            f: required("f", "thrust, N")?,
            m: value("m", "propellant remaining, g")?,
        });
    }
    if points.is_empty() {
        return Err(at(data, "no <eng-data> points".to_owned()));
    }
    let (curve, points, mut warnings) = build_curve(points, path, element_location(&doc, data))?;
    let propellant_kg = propellant_g * 1e-3;
    let mass_curve = mass_curve(&points, propellant_g, &mut warnings);
    if engines.len() > 1 {
        warnings.push(Warning {
            kind: WarningKind::Other,
            message: format!(
                "the file holds {} <engine> elements; only the first (`{name}`) is used",
                engines.len()
            ),
        });
    }
    let (delays, delay_warnings) = parse_delays_checked(&delays_raw);
    warnings.extend(delay_warnings);
    warnings.extend(suspicions(&name, &curve, propellant_kg, header_impulse_ns));
    Ok(MotorFile {
        path: path.to_owned(),
        format: FileFormat::RockSim,
        name,
        manufacturer,
        diameter_mm,
        length_mm,
        delays_raw,
        delays,
        propellant_mass_kg: propellant_kg,
        total_mass_kg: total_g * 1e-3,
        curve,
        mass_curve,
        header_impulse_ns,
        warnings,
    })
}

/// The first child element of `node` named `name`.
fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|n| n.has_tag_name(name))
}

fn element_location(doc: &Document, node: Node) -> Location {
    Location::Element {
        name: node.tag_name().name().to_owned(),
        line: doc.text_pos_at(node.range().start).row as usize,
    }
}

/// The `m` column as a [`MassCurve`] in kg, scaled to start at `propWt`; `None` (with a
/// [`WarningKind::MassCurveDropped`] warning) when it is missing or unusable.
fn mass_curve(
    points: &[Point],
    propellant_g: f64,
    warnings: &mut Vec<Warning>,
) -> Option<MassCurve> {
    let mut drop = |why: String| {
        warnings.push(Warning {
            kind: WarningKind::MassCurveDropped,
            message: format!("mass curve dropped: {why}"),
        });
        None
    };
    let Some(grams) = points.iter().map(|p| p.m).collect::<Option<Vec<f64>>>() else {
        return drop("not every <eng-data> has an `m` attribute".to_owned());
    };
    if let Some(p) = points.iter().find(|p| p.m.is_some_and(|m| m < 0.0)) {
        return drop(format!(
            "negative propellant mass m = {} g at t = {} s",
            p.m.unwrap_or(0.0),
            p.t
        ));
    }
    let m0 = grams.first().copied().unwrap_or(0.0);
    if grams.iter().all(|&m| m == 0.0) {
        return drop("m is 0 at every point".to_owned());
    }
    if m0 == 0.0 {
        return drop("m is 0 at ignition".to_owned());
    }
    if let Some(i) = grams.windows(2).position(|w| w[1] > w[0] + 1e-9 * m0) {
        return drop(format!(
            "propellant mass increases from {} g to {} g at t = {} s",
            grams[i],
            grams[i + 1],
            points[i + 1].t
        ));
    }
    if propellant_g == 0.0 {
        return drop("propWt is 0 g, so the m column cannot be checked".to_owned());
    }
    let mut scale = 1e-3;
    if (m0 - propellant_g).abs() > MASS_START_TOLERANCE * propellant_g {
        scale = 1e-3 * propellant_g / m0;
        warnings.push(Warning {
            kind: WarningKind::Other,
            message: format!(
                "the mass curve starts at m = {m0} g but propWt is {propellant_g} g; scaled by \
                 {:.4} to start at propWt",
                propellant_g / m0
            ),
        });
    }
    Some(MassCurve {
        time_s: points.iter().map(|p| p.t).collect(),
        propellant_kg: grams.iter().map(|m| m * scale).collect(),
    })
}
