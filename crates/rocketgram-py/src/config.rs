//! The flight settings shared by `flight()`, `surface()`, `nomogram()` and
//! `write_nomograms()`: one type, read from the functions' `**settings` keyword arguments and
//! converted to the core's launch site and flight configuration. Names are read with the core's
//! name tables ([`Named`]); values are checked by the core when a motor is prepared.

use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::{FlightConfig, GravityModel, LaunchSite, Model, Named};

use crate::error::PyRocketgramError;

/// How a flight is computed, as the keyword arguments give it.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The launch site.
    pub site: LaunchSite,
    /// The flight model.
    pub config: FlightConfig,
}

/// The keyword arguments [`Settings`] reads (documented with `flight()`).
pub const KEYS: [&str; 8] = [
    "site_altitude",
    "model",
    "temperature_offset",
    "g0",
    "gravity",
    "rho",
    "steps",
    "segment_steps",
];

/// The value of a keyword argument, or a `TypeError` naming it.
fn value<'py, T: FromPyObjectOwned<'py>>(key: &str, v: &Bound<'py, PyAny>) -> PyResult<T> {
    v.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        PyTypeError::new_err(format!("{key}: {}", e.value(v.py())))
    })
}

/// A named option (`model`, `gravity`) by the core's name table.
fn name_of<T: Named>(key: &str, v: &Bound<'_, PyAny>) -> PyResult<T> {
    let text: String = value(key, v)?;
    T::from_name(&text).map_err(|e| PyRocketgramError::Core(e).into())
}

impl Settings {
    /// Reads the settings from the `**settings` of `function`: every key of [`KEYS`] is
    /// optional (default: sea level, standard day, the `atmosphere` model with the engine's
    /// gravity and steps); any other key is a `TypeError` naming the function and listing the
    /// accepted ones, as Python does for an unknown keyword.
    ///
    /// # Errors
    /// `TypeError` for an unknown key or a value of the wrong type; `InvalidValueError` for an
    /// unknown model or gravity name.
    pub fn from_kwargs(function: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut model = Model::Atmosphere;
        let mut site = LaunchSite::default();
        let mut g0 = None;
        let mut gravity = None;
        let mut rho = None;
        let mut steps = None;
        let mut segment_steps = None;
        for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
            let key: String = k.extract()?;
            match key.as_str() {
                "site_altitude" => site.altitude_m = value(&key, &v)?,
                "temperature_offset" => site.temperature_offset_k = value(&key, &v)?,
                "model" => model = name_of(&key, &v)?,
                "g0" => g0 = Some(value::<f64>(&key, &v)?),
                "gravity" => {
                    gravity = if v.is_none() {
                        None
                    } else {
                        Some(name_of::<GravityModel>(&key, &v)?)
                    };
                }
                "rho" => rho = value::<Option<f64>>(&key, &v)?,
                "steps" => steps = value::<Option<u32>>(&key, &v)?,
                "segment_steps" => segment_steps = value::<Option<u32>>(&key, &v)?,
                _ => {
                    return Err(PyTypeError::new_err(format!(
                        "{function}() got an unexpected keyword argument '{key}'; its flight \
                         settings are {}",
                        KEYS.join(", ")
                    )));
                }
            }
        }
        let mut config = FlightConfig::new(model);
        if let Some(g0) = g0 {
            config.gravity.g0_m_s2 = g0;
        }
        if let Some(g) = gravity {
            config.gravity.model = g;
        }
        config.density_kg_m3 = rho;
        if let Some(n) = steps {
            config.steps.coast = n;
        }
        if let Some(n) = segment_steps {
            config.steps.per_segment = n;
        }
        Ok(Self { site, config })
    }
}
