//! What a flight computation is given: the model level, the rocket, the launch site, the drag
//! shape, the step counts and the configuration that bundles them (`physics.md` §2–4).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::gravity::{Gravity, GravityModel, STANDARD_GRAVITY};

/// The model level (`physics.md` §3).
///
/// Serialised by its [`Named`](crate::names::Named) name; the aliases read results files of
/// schema version 1, which spelled the variants in `CamelCase`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Fehskens–Malewicki closed form: `F_avg`, `m* = m0 + m_p/2`, constant `rho` and `g`.
    #[serde(alias = "Fm")]
    Fm,
    /// The real thrust curve and mass law; constant `rho` and `g`.
    #[serde(alias = "Curve")]
    Curve,
    /// `Curve` plus the standard atmosphere above the site and inverse-square gravity.
    #[serde(alias = "Atmosphere")]
    Atmosphere,
}

crate::named_enum!(Model, "model", [
    Fm => "fm": "Fehskens-Malewicki closed form: average thrust, mean mass, constant density and gravity",
    Curve => "curve": "the real thrust curve and mass law; constant density and gravity",
    Atmosphere => "atmosphere": "the thrust curve plus the standard atmosphere and inverse-square gravity",
]);

impl Model {
    /// The gravity model this level uses by default.
    #[must_use]
    pub fn default_gravity(self) -> GravityModel {
        match self {
            Self::Fm | Self::Curve => GravityModel::Constant,
            Self::Atmosphere => GravityModel::InverseSquare,
        }
    }
}

/// How the rocket's drag is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Drag {
    /// The drag parameter at the launch site `K = rho(site) A Cd`, kg/m.
    K(f64),
    /// Body diameter (m) and drag coefficient `Cd` (the paper's `c_w`); `K` follows with the
    /// site density ([`drag_parameter_kg_m`]).
    Body {
        /// Reference diameter, m (`A = pi d^2 / 4`).
        diameter_m: f64,
        /// Drag coefficient `Cd` at low Mach number.
        cd: f64,
    },
}

/// The drag parameter `K = rho A Cd` of a body of diameter `d` (`A = pi d^2 / 4`), kg/m: the
/// one place this formula is written (the chart's `K` axis and its diameter × `Cd` helper use
/// it too).
#[must_use]
pub fn drag_parameter_kg_m(density_kg_m3: f64, diameter_m: f64, cd: f64) -> f64 {
    density_kg_m3 * std::f64::consts::PI * diameter_m * diameter_m / 4.0 * cd
}

/// The drag coefficient `Cd = K / (rho pi d^2 / 4)` of a body of diameter `d` with drag
/// parameter `K` (kg/m): the inverse of [`drag_parameter_kg_m`] (calibration turns a fitted `K`
/// into the `Cd` that `flight` and `guide` take).
#[must_use]
pub fn drag_coefficient(density_kg_m3: f64, diameter_m: f64, k_kg_m: f64) -> f64 {
    k_kg_m / drag_parameter_kg_m(density_kg_m3, diameter_m, 1.0)
}

/// The lightest rocket of a chart's default mass axis, as a multiple of the loaded motor's mass
/// (`nomogram::default_ranges`); the burn steps are spread for it ([`Steps::burn_min`]).
pub const LIGHTEST_CHART_ROCKET: f64 = 1.2;

/// Liftoff thrust-to-weight below which a flight is flagged (the usual safety minimum).
pub const MIN_THRUST_TO_WEIGHT: f64 = 5.0;
/// Mach number above which a constant `Cd` stops being credible and a flight is flagged.
pub const MAX_CREDIBLE_MACH: f64 = 0.8;

/// The rocket: what the flyer weighs at the pad and how it drags.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rocket {
    /// Liftoff mass `m`: rocket ready to fly with the motor loaded, kg.
    pub liftoff_mass_kg: f64,
    /// Drag.
    pub drag: Drag,
}

/// Where the rocket is launched.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct LaunchSite {
    /// Geometric altitude above sea level, m.
    pub altitude_m: f64,
    /// Temperature offset from the standard day, K (see [`crate::atmosphere`]).
    pub temperature_offset_k: f64,
}

impl LaunchSite {
    /// Checks the altitude (the offset is checked by [`StandardAtmosphere::new`]).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless the altitude is finite and within -1000..=20000 m.
    pub fn validate(&self) -> Result<()> {
        if self.altitude_m.is_finite() && (-1000.0..=20_000.0).contains(&self.altitude_m) {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name: "site altitude",
                value: self.altitude_m,
                allowed: "finite, -1000 m to 20000 m",
            })
        }
    }
}

/// Drag shape `f(M) = Cd(M)/Cd` over Mach number: sorted points, linear in between, constant
/// beyond the ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct DragShape {
    mach: Vec<f64>,
    factor: Vec<f64>,
}

impl DragShape {
    /// Builds the table from `(Mach, factor)` points.
    ///
    /// # Errors
    /// [`Error::InvalidDragTable`] naming the point unless the table is non-empty, Mach numbers
    /// are finite, `>= 0` and strictly increasing, and factors finite and `> 0`.
    pub fn new(points: &[(f64, f64)]) -> Result<Self> {
        let bad = |index: usize, reason: String| Err(Error::InvalidDragTable { index, reason });
        if points.is_empty() {
            return bad(0, "the table is empty".to_owned());
        }
        for (i, &(m, f)) in points.iter().enumerate() {
            if !(m.is_finite() && m >= 0.0) {
                return bad(i, format!("Mach number {m} must be finite and >= 0"));
            }
            if !(f.is_finite() && f > 0.0) {
                return bad(i, format!("factor {f} must be finite and > 0"));
            }
            if i > 0 && m <= points[i - 1].0 {
                return bad(
                    i,
                    format!(
                        "Mach {m} is not above the previous {}: the table must be sorted by Mach",
                        points[i - 1].0
                    ),
                );
            }
        }
        Ok(Self {
            mach: points.iter().map(|p| p.0).collect(),
            factor: points.iter().map(|p| p.1).collect(),
        })
    }

    /// The table's Mach numbers, ascending (where `Cd(M)` has its kinks).
    #[must_use]
    pub fn machs(&self) -> &[f64] {
        &self.mach
    }

    /// The `(Mach, factor)` points.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.mach.iter().copied().zip(self.factor.iter().copied())
    }

    /// `f(M)`: linear interpolation, constant beyond the ends.
    #[must_use]
    #[inline]
    pub fn factor_at(&self, mach: f64) -> f64 {
        let n = self.mach.len();
        if mach.is_nan() || mach <= self.mach[0] {
            return self.factor[0];
        }
        if mach >= self.mach[n - 1] {
            return self.factor[n - 1];
        }
        let i = self.mach.partition_point(|&m| m <= mach);
        let (m0, m1) = (self.mach[i - 1], self.mach[i]);
        let (f0, f1) = (self.factor[i - 1], self.factor[i]);
        f0 + (f1 - f0) * (mach - m0) / (m1 - m0)
    }
}

/// Fixed numbers of RK4 steps per phase (`physics.md` §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Steps {
    /// Steps on every linear segment of the thrust curve (also on the partial segment after
    /// liftoff), so every breakpoint is a step boundary.
    pub per_segment: u32,
    /// At least this many steps over the whole burn, spread in proportion to the square root
    /// of the thrust over the mass: a segment of duration `dt` and mean thrust `F` gets
    /// `max(per_segment, ceil(burn_min w / sum(w)))` steps, `w = sqrt(max(F, F_avg/16)) dt / m`,
    /// `m` the mass of the lightest chart rocket ([`LIGHTEST_CHART_ROCKET`]) at the segment, so
    /// long segments are subdivided, the thrust peak gets more steps than the tail, a motor whose
    /// propellant is much of the rocket's mass gets more steps late in the burn, and a gap
    /// between two pulses still gets its share. The allocation depends on the motor only, so
    /// `h_S` and `t_S` stay smooth in `(m, K)` and lanes of one mass share the steps.
    pub burn_min: u32,
    /// Steps of the coast from burnout to the apex. They grow geometrically with the rocket's
    /// drag time scale at burnout (short steps where drag slows the rocket fast, see the coast
    /// mesh in `flight/mesh.rs`).
    pub coast: u32,
}

impl Default for Steps {
    /// The counts that keep every flight a chart can contain within 1e-7 relative of the
    /// adaptive reference (`tests/src/reference.rs`) in `h_S` and `t_S`, up to Mach 5 and
    /// 80 km (the reference tests of `tests/it/flight.rs`): 3 steps per segment, at least 70
    /// over the burn, 88 coast steps.
    /// `burn_min` is what makes the bound hold for curves with long segments; measurements in
    /// `benches/README.md`.
    fn default() -> Self {
        Self {
            per_segment: 3,
            burn_min: 70,
            coast: 88,
        }
    }
}

impl Steps {
    /// Checks the counts.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless `per_segment` is 1..=10000, `burn_min` 0..=1000000 and
    /// `coast` 1..=1000000.
    pub fn validate(&self) -> Result<()> {
        if !(1..=10_000).contains(&self.per_segment) {
            return Err(Error::OutOfRange {
                name: "steps per segment",
                value: f64::from(self.per_segment),
                allowed: "1 to 10000",
            });
        }
        if self.burn_min > 1_000_000 {
            return Err(Error::OutOfRange {
                name: "minimum burn steps",
                value: f64::from(self.burn_min),
                allowed: "0 to 1000000",
            });
        }
        if !(1..=1_000_000).contains(&self.coast) {
            return Err(Error::OutOfRange {
                name: "coast steps",
                value: f64::from(self.coast),
                allowed: "1 to 1000000",
            });
        }
        Ok(())
    }
}

/// Everything about a flight computation that is not the motor, the site or the rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FlightConfig {
    /// Model level.
    pub model: Model,
    /// Gravity (`fm` needs [`GravityModel::Constant`]).
    pub gravity: Gravity,
    /// Density used to turn a diameter and `Cd` into `K`, kg/m^3; `None`: the standard
    /// atmosphere at the site (1.225 at sea level on a standard day).
    pub density_kg_m3: Option<f64>,
    /// Drag shape `Cd(M)/Cd`; `None`: constant `Cd`. Not available with `fm`.
    pub drag_shape: Option<DragShape>,
    /// Integration steps (not used by `fm`).
    pub steps: Steps,
}

impl FlightConfig {
    /// The defaults of a model level: its gravity model with `g0 = 9.80665`, site density,
    /// constant `Cd`, default steps.
    #[must_use]
    pub fn new(model: Model) -> Self {
        Self {
            model,
            gravity: Gravity {
                model: model.default_gravity(),
                g0_m_s2: STANDARD_GRAVITY,
            },
            density_kg_m3: None,
            drag_shape: None,
            steps: Steps::default(),
        }
    }
}

impl Default for FlightConfig {
    /// The atmosphere model, the default of surfaces and nomograms.
    fn default() -> Self {
        Self::new(Model::Atmosphere)
    }
}
