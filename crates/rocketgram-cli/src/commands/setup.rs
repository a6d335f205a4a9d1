//! Launch site and model flags shared by `rocketgram flight` and `rocketgram nomograms`.

use clap::{Args, ValueEnum};
use rocketgram_core::{FlightConfig, GravityModel, LaunchSite, Model};

use crate::units;

/// The model level, as typed on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// Fehskens–Malewicki closed form: average thrust, mean mass, constant density and gravity
    Fm,
    /// The real thrust curve and mass law; constant density and gravity
    Curve,
    /// The thrust curve plus the standard atmosphere and inverse-square gravity (default)
    Atmosphere,
}

impl From<ModelArg> for Model {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Fm => Self::Fm,
            ModelArg::Curve => Self::Curve,
            ModelArg::Atmosphere => Self::Atmosphere,
        }
    }
}

/// The gravity model, as typed on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GravityArg {
    /// g0 everywhere
    Constant,
    /// g0 (r0 / (r0 + h))^2
    InverseSquare,
}

/// Where the rocket flies and how its flight is modelled.
#[derive(Debug, Args)]
pub struct SetupArgs {
    /// Launch-site altitude above sea level: `1400m`, `4600ft` (bare number: m)
    #[arg(long, value_name = "LENGTH", value_parser = units::length_m, default_value = "0")]
    pub site_altitude: f64,
    /// Temperature offset of the day from the standard atmosphere, K
    #[arg(long, value_name = "KELVIN", value_parser = units::number, default_value = "0")]
    pub temperature_offset: f64,
    /// Model level
    #[arg(long, value_enum, default_value = "atmosphere")]
    pub model: ModelArg,
    /// Gravity model (default: inverse-square for `atmosphere`, constant otherwise)
    #[arg(long, value_enum)]
    pub gravity: Option<GravityArg>,
    /// Standard gravity g0, m/s^2
    #[arg(long = "g", value_name = "G0", value_parser = units::number, default_value = "9.80665")]
    pub g0: f64,
    /// Air density for K from a diameter and c_w, and for the constant-density models, kg/m^3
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
        let mut config = FlightConfig::new(self.model.into());
        config.gravity.g0_m_s2 = self.g0;
        if let Some(g) = self.gravity {
            config.gravity.model = match g {
                GravityArg::Constant => GravityModel::Constant,
                GravityArg::InverseSquare => GravityModel::InverseSquare,
            };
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
