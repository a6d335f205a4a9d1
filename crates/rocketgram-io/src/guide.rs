//! The catalogue's side of the motor guide: the motors that fit a rocket's mount, with every
//! data file and their delays, as the core's [`GuideMotor`]s.
//!
//! A motor fits when its diameter is the mount's within [`DIAMETER_TOLERANCE_MM`] (files say
//! `38`, `38.1` or `1.5in` for one mount) and, with a length limit, it is not longer than the
//! limit. Every data file becomes a [`GuideCurve`] with its own file's masses. The delays are
//! [`delay_options`] of the catalogue's list: an AeroTech metadata list is already expanded by
//! the drilling rule (see [`rocketgram_core::delay_options`]), a list from a data file is not.

use rocketgram_core::delay_options::{aerotech_drill_rule, delay_options};
use rocketgram_core::guide::{GuideCurve, GuideMotor, MotorIdentity};
use rocketgram_core::{ImpulseClass, MotorType, RocketDescription};

use crate::catalog::{Catalog, CatalogMotor, DIAMETER_TOLERANCE_MM};
use crate::error::{Error, Result};

/// The manufacturer whose delay lists ThrustCurve.org expanded (its `manufacturer` field).
const AEROTECH: &str = "AeroTech";

/// Which catalogue motors a guide considers, besides the fit.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GuideFilter {
    /// Manufacturer name, abbreviation or folder.
    pub manufacturer: Option<String>,
    /// Impulse class.
    pub class: Option<ImpulseClass>,
    /// Reload, single-use or hybrid (motors of unknown type are left out).
    pub motor_type: Option<MotorType>,
    /// Only these motors (designations or common names), when not empty.
    pub motors: Vec<String>,
}

impl GuideFilter {
    fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(m) = &self.manufacturer {
            parts.push(format!("manufacturer {m}"));
        }
        if let Some(c) = self.class {
            parts.push(format!("class {c}"));
        }
        if let Some(t) = self.motor_type {
            parts.push(format!("type {t}"));
        }
        if !self.motors.is_empty() {
            parts.push(format!("motors {}", self.motors.join(", ")));
        }
        parts.join(", ")
    }

    fn matches(&self, m: &CatalogMotor) -> bool {
        self.manufacturer
            .as_deref()
            .is_none_or(|name| m.has_manufacturer(name))
            && self.class.is_none_or(|c| m.impulse_class == c)
            && self.motor_type.is_none_or(|t| motor_type(m) == Some(t))
    }
}

fn motor_type(m: &CatalogMotor) -> Option<MotorType> {
    m.motor_type.as_deref().and_then(MotorType::from_metadata)
}

/// Whether `m` fits the rocket's mount.
#[must_use]
pub fn fits(m: &CatalogMotor, rocket: &RocketDescription) -> bool {
    let mount_mm = rocket.mount_diameter_m * 1e3;
    (m.diameter_mm - mount_mm).abs() <= DIAMETER_TOLERANCE_MM
        && rocket
            .max_motor_length_m
            .is_none_or(|l| m.length_mm <= l * 1e3 + 1e-6)
}

/// The guide's motor of a catalogue motor: every data file flown with its own masses, the
/// catalogue's designation, diameter, length and delays.
#[must_use]
pub fn guide_motor(m: &CatalogMotor) -> GuideMotor {
    let selected = m.to_motor();
    let curves: Vec<GuideCurve> = m
        .curves()
        .iter()
        .map(|c| {
            let mut motor = c.file.to_motor(&m.designation, &m.manufacturer);
            motor.diameter_m = selected.diameter_m;
            motor.length_m = selected.length_m;
            motor.delays = selected.delays.clone();
            GuideCurve {
                label: c.path.file_name().map_or_else(
                    || c.path.display().to_string(),
                    |f| f.to_string_lossy().into_owned(),
                ),
                source: c.source.name().to_owned(),
                motor,
            }
        })
        .collect();
    let kind = motor_type(m);
    let aerotech = m.manufacturer == AEROTECH;
    let rule = if aerotech {
        aerotech_drill_rule(kind, selected.diameter_m)
    } else {
        None
    };
    let from_metadata = m
        .metadata
        .as_ref()
        .is_some_and(|meta| meta.delays.is_some());
    let file_lists: Vec<_> = m.curves().iter().map(|c| c.file.delays.clone()).collect();
    GuideMotor {
        identity: MotorIdentity {
            designation: m.designation.clone(),
            manufacturer: m.manufacturer.clone(),
            manufacturer_abbrev: m.manufacturer_abbrev.clone(),
            common_name: m.common_name.clone(),
            impulse_class: m.impulse_class,
            motor_type: kind,
            diameter_m: selected.diameter_m,
            length_m: selected.length_m,
        },
        delays: delay_options(&m.delays, aerotech && from_metadata, &file_lists, rule),
        curves,
    }
}

/// The motors of `catalog` that fit `rocket` and pass `filter`, in catalogue order.
///
/// # Errors
/// [`Error::MotorLookup`] when none does, saying which mount diameters the catalogue (with the
/// filter) does have, or naming a motor of `filter.motors` that is not in the catalogue or does
/// not fit.
pub fn guide_motors(
    catalog: &Catalog,
    rocket: &RocketDescription,
    filter: &GuideFilter,
) -> Result<Vec<GuideMotor>> {
    let candidates: Vec<&CatalogMotor> = if filter.motors.is_empty() {
        catalog.motors().iter().collect()
    } else {
        let mut chosen: Vec<&CatalogMotor> = Vec::new();
        for name in &filter.motors {
            let m = catalog.find_in(name, filter.manufacturer.as_deref())?;
            if !fits(m, rocket) {
                return Err(Error::MotorDoesNotFit {
                    manufacturer: m.manufacturer.clone(),
                    designation: m.designation.clone(),
                    diameter_mm: m.diameter_mm,
                    length_mm: m.length_mm,
                    mount_mm: rocket.mount_diameter_m * 1e3,
                    max_length_mm: rocket.max_motor_length_m.map(|l| l * 1e3),
                });
            }
            if !chosen.iter().any(|c| std::ptr::eq(*c, m)) {
                chosen.push(m);
            }
        }
        chosen
    };
    let passing: Vec<&CatalogMotor> = candidates
        .into_iter()
        .filter(|m| filter.matches(m))
        .collect();
    let fitting: Vec<GuideMotor> = passing
        .iter()
        .filter(|m| fits(m, rocket))
        .map(|m| guide_motor(m))
        .collect();
    if fitting.is_empty() {
        return Err(no_fit(&passing, rocket, filter));
    }
    Ok(fitting)
}

/// The error for a mount no motor fits: the mount diameters that the filtered catalogue has.
fn no_fit(passing: &[&CatalogMotor], rocket: &RocketDescription, filter: &GuideFilter) -> Error {
    let mount_mm = rocket.mount_diameter_m * 1e3;
    let mut sizes: Vec<(f64, usize)> = Vec::new();
    for m in passing {
        let d = (m.diameter_mm * 10.0).round() / 10.0;
        match sizes
            .iter_mut()
            .find(|(s, _)| (*s - d).abs() <= DIAMETER_TOLERANCE_MM)
        {
            Some(e) => e.1 += 1,
            None => sizes.push((d, 1)),
        }
    }
    sizes.sort_by(|a, b| (a.0 - mount_mm).abs().total_cmp(&(b.0 - mount_mm).abs()));
    sizes.truncate(5);
    let filtered = filter.describe();
    let scope = if filtered.is_empty() {
        "the catalogue".to_owned()
    } else {
        format!("the catalogue ({filtered})")
    };
    Error::NoMotorFits {
        scope,
        mount_mm,
        max_length_mm: rocket.max_motor_length_m.map(|l| l * 1e3),
        tolerance_mm: DIAMETER_TOLERANCE_MM,
        nearest: sizes,
    }
}
