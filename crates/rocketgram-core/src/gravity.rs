//! Gravity: constant `g0` or the inverse-square law `g0 (r0/(r0+z))^2`.
//!
//! `z` is the geometric height above sea level and `r0 = 6 356 766 m` is the radius of the
//! U.S. Standard Atmosphere 1976, so the inverse-square field is exactly the one whose
//! geopotential the standard atmosphere uses (`dissertation-digest.md` §1.3, §2.1).

use serde::{Deserialize, Serialize};

use crate::atmosphere::EARTH_RADIUS_US76_M;
use crate::error::{Error, Result};

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// How gravity varies with height.
///
/// Serialised by its [`Named`](crate::names::Named) name; the aliases read results files of
/// schema version 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum GravityModel {
    /// `g = g0` everywhere (the `fm` and `curve` models).
    #[serde(alias = "Constant")]
    Constant,
    /// `g = g0 (r0/(r0+z))^2` with `z` above sea level (the `atmosphere` model).
    #[serde(alias = "InverseSquare")]
    InverseSquare,
}

crate::named_enum!(GravityModel, "gravity", [
    Constant => "constant": "g0 everywhere",
    InverseSquare => "inverse_square": "g0 (r0 / (r0 + h))^2",
]);

/// Allowed standard gravity `g0`, m/s^2: from below the Moon's 1.62 to ten times Earth's. A
/// smaller `g0` gives flights too long for any step count (`g0 = 1e-300` would "diverge"), so
/// it is refused by name; tested by `g0_is_bounded` below.
pub const G0_M_S2: std::ops::RangeInclusive<f64> = 0.1..=100.0;

/// Gravity: the model and its sea-level value `g0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Gravity {
    /// How it varies with height.
    pub model: GravityModel,
    /// Sea-level value, m/s^2.
    pub g0_m_s2: f64,
}

impl Gravity {
    /// Checked constructor.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless `g0` is finite and within [`G0_M_S2`].
    pub fn new(model: GravityModel, g0_m_s2: f64) -> Result<Self> {
        let g = Self { model, g0_m_s2 };
        g.validate()?;
        Ok(g)
    }

    /// Checks `g0`.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless `g0` is finite and within [`G0_M_S2`].
    pub fn validate(&self) -> Result<()> {
        if G0_M_S2.contains(&self.g0_m_s2) {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name: "g0",
                value: self.g0_m_s2,
                allowed: "0.1 to 100 m/s^2",
            })
        }
    }

    /// Gravity at geometric height `altitude_m` above sea level, m/s^2.
    #[must_use]
    #[inline]
    pub fn at(&self, altitude_m: f64) -> f64 {
        match self.model {
            GravityModel::Constant => self.g0_m_s2,
            GravityModel::InverseSquare => {
                let q = EARTH_RADIUS_US76_M / (EARTH_RADIUS_US76_M + altitude_m);
                self.g0_m_s2 * q * q
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_square_values() {
        let g = Gravity::new(GravityModel::InverseSquare, STANDARD_GRAVITY).unwrap();
        assert_eq!(g.at(0.0), STANDARD_GRAVITY);
        // At z = r0 the distance doubles: a quarter of g0.
        assert!((g.at(EARTH_RADIUS_US76_M) - STANDARD_GRAVITY / 4.0).abs() < 1e-15);
        let c = Gravity::new(GravityModel::Constant, 9.81).unwrap();
        assert_eq!(c.at(10_000.0), 9.81);
        assert!(Gravity::new(GravityModel::Constant, 0.0).is_err());
        assert!(Gravity::new(GravityModel::Constant, f64::INFINITY).is_err());
    }

    #[test]
    fn g0_is_bounded() {
        for g0 in [1e-300, 0.0, 0.09, -9.8, 100.1, f64::NAN, f64::INFINITY] {
            let e = Gravity::new(GravityModel::Constant, g0).unwrap_err();
            assert!(e.to_string().contains("0.1 to 100 m/s^2"), "{e}");
        }
        assert_eq!(
            Gravity::new(GravityModel::Constant, 1e-300)
                .unwrap_err()
                .to_string(),
            "g0 = 1e-300 is out of range: 0.1 to 100 m/s^2"
        );
        for g0 in [0.1, 1.62, 9.80665, 100.0] {
            assert!(Gravity::new(GravityModel::Constant, g0).is_ok());
        }
    }
}
