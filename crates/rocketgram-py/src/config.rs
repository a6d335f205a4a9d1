//! The flight settings shared by `flight()`, `surface()` and `nomogram()`, parsed from their
//! Python keyword arguments.

use rocketgram_core::axis::Scale;
use rocketgram_core::{FlightConfig, GravityModel, LaunchSite, Model};

use crate::error::{Result, invalid};

/// The keyword arguments that say how a flight is computed.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Site altitude, m.
    pub site_altitude_m: f64,
    /// `fm`, `curve` or `atmosphere`.
    pub model: String,
    /// Temperature offset of the day, K.
    pub temperature_offset_k: f64,
    /// Standard gravity, m/s^2.
    pub g0_m_s2: f64,
    /// `constant`, `inverse_square` or `None` (the model's default).
    pub gravity: Option<String>,
    /// Density for `K` from a diameter and `c_w`, kg/m^3 (`None`: the standard atmosphere).
    pub rho_kg_m3: Option<f64>,
}

/// The model level named by `name`.
pub fn model_of(name: &str) -> Result<Model> {
    match name {
        "fm" => Ok(Model::Fm),
        "curve" => Ok(Model::Curve),
        "atmosphere" => Ok(Model::Atmosphere),
        other => Err(invalid(
            "model",
            format!(
                "model = {other:?} is not a model level; allowed: \"fm\", \"curve\", \"atmosphere\""
            ),
        )),
    }
}

/// The name of a model level, as `model_of` reads it.
pub fn model_name(model: Model) -> &'static str {
    match model {
        Model::Fm => "fm",
        Model::Curve => "curve",
        Model::Atmosphere => "atmosphere",
    }
}

/// The `K` axis scale named by `name`.
pub fn scale_of(name: &str) -> Result<Scale> {
    match name {
        "log" => Ok(Scale::Log),
        "linear" => Ok(Scale::Linear),
        other => Err(invalid(
            "k_scale",
            format!("k_scale = {other:?} is not a scale; allowed: \"log\", \"linear\""),
        )),
    }
}

/// The name of a scale.
pub fn scale_name(scale: Scale) -> &'static str {
    match scale {
        Scale::Log => "log",
        Scale::Linear => "linear",
    }
}

impl Setup {
    /// The engine's configuration and launch site.
    pub fn build(&self) -> Result<(FlightConfig, LaunchSite)> {
        let model = model_of(&self.model)?;
        let mut config = FlightConfig::new(model);
        config.gravity.g0_m_s2 = self.g0_m_s2;
        if let Some(g) = &self.gravity {
            config.gravity.model = match g.as_str() {
                "constant" => GravityModel::Constant,
                "inverse_square" => GravityModel::InverseSquare,
                other => {
                    return Err(invalid(
                        "gravity",
                        format!(
                            "gravity = {other:?} is not a gravity model; allowed: \"constant\", \"inverse_square\", None"
                        ),
                    ));
                }
            };
        }
        config.density_kg_m3 = self.rho_kg_m3;
        let site = LaunchSite {
            altitude_m: self.site_altitude_m,
            temperature_offset_k: self.temperature_offset_k,
        };
        Ok((config, site))
    }
}
