//! Launch site and model flags shared by `rocketgram flight` and `rocketgram nomograms`, the
//! day's conditions shared by `rocketgram guide` and `rocketgram limits`, and the value parsers
//! built from the core's name tables.

use std::ffi::OsStr;
use std::marker::PhantomData;

use clap::Args;
use clap::builder::{PossibleValue, TypedValueParser};
use clap::error::{ContextKind, ContextValue, ErrorKind};
use rocketgram_core::limits::{THREADS, check_threads};
use rocketgram_core::nomogram::GRID_POINTS;
use rocketgram_core::{FlightConfig, GravityModel, LaunchSite, Model, Named};
use rocketgram_io::rocket_file::LaunchOverrides;

use crate::units;

/// The clap value parser of a [`Named`] option: its possible values and their help are the
/// core's name table ([`Named::ALL`]). The kebab-case spelling of earlier versions
/// (`inverse-square`) still reads, unlisted.
#[derive(Debug)]
pub struct NamedParser<T>(PhantomData<T>);

impl<T> Clone for NamedParser<T> {
    fn clone(&self) -> Self {
        Self(PhantomData)
    }
}

/// [`NamedParser`] for `T`.
#[must_use]
pub fn named<T: Named>() -> NamedParser<T> {
    NamedParser(PhantomData)
}

impl<T: Named + Send + Sync> TypedValueParser for NamedParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        T::from_name(&text.replace('-', "_")).map_err(|_| {
            let mut err = clap::Error::new(ErrorKind::InvalidValue).with_cmd(cmd);
            if let Some(arg) = arg {
                err.insert(
                    ContextKind::InvalidArg,
                    ContextValue::String(arg.to_string()),
                );
            }
            err.insert(
                ContextKind::InvalidValue,
                ContextValue::String(text.into_owned()),
            );
            err.insert(
                ContextKind::ValidValue,
                ContextValue::Strings(T::names().iter().map(|n| (*n).to_owned()).collect()),
            );
            err
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(T::ALL.iter().map(|(_, name, about)| {
            PossibleValue::new(*name).help(*about)
        })))
    }
}

/// Grid points per axis, within the core's [`GRID_POINTS`].
///
/// # Errors
/// Not a whole number, or outside the range (the message gives it).
pub fn grid_points(text: &str) -> Result<usize, String> {
    let n: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number"))?;
    if GRID_POINTS.contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{n} points: allowed {} to {} per axis",
            GRID_POINTS.start(),
            GRID_POINTS.end()
        ))
    }
}

/// The help of `--threads`, with the core's [`THREADS`] range.
#[must_use]
pub fn threads_help() -> String {
    format!(
        "Worker threads, {} to {} (default: all cores)",
        THREADS.start(),
        THREADS.end()
    )
}

/// Worker threads, within the core's [`THREADS`].
///
/// # Errors
/// Not a whole number, or outside the range (the message gives it).
pub fn threads(text: &str) -> Result<usize, String> {
    let n: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number"))?;
    check_threads(n).map_err(|_| {
        format!(
            "{n} threads: allowed {} to {}",
            THREADS.start(),
            THREADS.end()
        )
    })
}

/// Where the rocket flies and how its flight is modelled.
#[derive(Debug, Args)]
pub struct SetupArgs {
    /// Launch-site altitude above sea level: `1400m`, `4600ft` (bare number: m)
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m, default_value = "0", allow_hyphen_values = true)]
    pub site_altitude: f64,
    /// Temperature offset of the day from the standard atmosphere, K
    #[arg(long, value_name = "KELVIN", value_parser = units::number, default_value = "0", allow_hyphen_values = true)]
    pub temperature_offset: f64,
    /// Model level
    #[arg(long, value_name = "MODEL", value_parser = named::<Model>(), default_value = "atmosphere")]
    pub model: Model,
    /// Gravity model (default: inverse_square for `atmosphere`, constant otherwise)
    #[arg(long, value_name = "GRAVITY", value_parser = named::<GravityModel>())]
    pub gravity: Option<GravityModel>,
    /// Standard gravity g0, m/s^2
    #[arg(long = "g", value_name = "G0", value_parser = units::number, default_value = "9.80665")]
    pub g0: f64,
    /// Air density for K from a diameter and Cd, and for the constant-density models, kg/m^3
    /// (default: the standard atmosphere at the site)
    #[arg(long, value_name = "RHO", value_parser = units::number)]
    pub rho: Option<f64>,
    /// RK4 steps of the coast phase (default: the engine's, chosen for 1e-7 accuracy)
    #[arg(long, value_name = "N")]
    pub steps: Option<u32>,
    /// RK4 steps on every thrust-curve segment (default: the engine's)
    #[arg(long, value_name = "N")]
    pub segment_steps: Option<u32>,
}

impl SetupArgs {
    /// The launch site and the flight configuration these flags describe (validated by the
    /// engine when it prepares a motor).
    #[must_use]
    pub fn site_and_config(&self) -> (LaunchSite, FlightConfig) {
        let mut config = FlightConfig::new(self.model);
        config.gravity.g0_m_s2 = self.g0;
        if let Some(g) = self.gravity {
            config.gravity.model = g;
        }
        config.density_kg_m3 = self.rho;
        if let Some(n) = self.steps {
            config.steps.coast = n;
        }
        if let Some(n) = self.segment_steps {
            config.steps.per_segment = n;
        }
        let site = LaunchSite {
            altitude_m: self.site_altitude,
            temperature_offset_k: self.temperature_offset,
        };
        (site, config)
    }
}

/// The day's conditions of the commands that read a rocket file (`rocketgram guide`,
/// `rocketgram limits`): each replaces the file's `[launch]` value.
#[derive(Debug, Args)]
pub struct LaunchArgs {
    /// Launch-site altitude above sea level: `1400m`, `4600ft` (default: the file's, else 0)
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m, allow_hyphen_values = true)]
    pub site_altitude: Option<f64>,
    /// Temperature of the day at the site: `30C`, `86F`, `303K`
    #[arg(long, value_name = "TEMP", value_parser = units::temperature_k, conflicts_with = "temperature_offset", allow_hyphen_values = true)]
    pub temperature: Option<f64>,
    /// Temperature offset of the day from the standard atmosphere, K
    #[arg(long, value_name = "KELVIN", value_parser = units::temperature_difference_k, allow_hyphen_values = true)]
    pub temperature_offset: Option<f64>,
    /// Ceiling (waiver) above ground level: `3000m`, `10000ft`
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m, allow_hyphen_values = true)]
    pub ceiling: Option<f64>,
}

impl LaunchArgs {
    /// The flags as the io crate's overrides of a rocket file's `[launch]`.
    #[must_use]
    pub fn overrides(&self) -> LaunchOverrides {
        LaunchOverrides {
            site_altitude_m: self.site_altitude,
            temperature_k: self.temperature,
            temperature_offset_k: self.temperature_offset,
            ceiling_agl_m: self.ceiling,
        }
    }
}
