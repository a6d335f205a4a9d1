//! Unit-aware parsing of typed values (`1400m`, `4600 ft`, `4.5kg`, `12oz`), the same parser as
//! the Rust command line's, for the Python command line and for users reading values from forms.

use pyo3::prelude::*;
use rocketgram_io::units;

use crate::error::invalid;

/// A length in metres from text with an optional unit: ``"1400m"``, ``"4600 ft"``, ``"3 km"``,
/// ``"12in"``; a bare number is metres.
///
/// Raises
/// ------
/// InvalidValueError
///     Not a number, an unknown unit (the message lists the accepted ones), not finite.
#[pyfunction]
pub fn parse_length(text: &str) -> PyResult<f64> {
    units::length_m(text).map_err(|e| invalid("length", e).into())
}

/// A diameter in metres: as :func:`parse_length`, but a bare number is millimetres (``"38"``
/// is 38 mm, as motor diameters are given).
///
/// Raises
/// ------
/// InvalidValueError
///     As for :func:`parse_length`.
#[pyfunction]
pub fn parse_diameter(text: &str) -> PyResult<f64> {
    units::diameter_m(text).map_err(|e| invalid("diameter", e).into())
}

/// A mass in kilograms: ``"4.5kg"``, ``"650 g"``, ``"12oz"``, ``"3.2 lb"``; a bare number is kg.
///
/// Raises
/// ------
/// InvalidValueError
///     As for :func:`parse_length`.
#[pyfunction]
pub fn parse_mass(text: &str) -> PyResult<f64> {
    units::mass_kg(text).map_err(|e| invalid("mass", e).into())
}
