//! Vertical flight of one rocket on one motor: inputs, the prepared [`FlightModel`] and results.
//!
//! The physics is `physics.md` §2–4: `m(t) dv/dt = F(t) - (K/2) rho(h)/rho(site) v|v| f(M)
//! - m(t) g(h)`, `dh/dt = v`, with `m(t) = m0 + m_p (1 - I(t)/I_tot)`. Three model levels:
//! [`Model::Fm`] (closed form), [`Model::Curve`] (real curve, constant `rho` and `g`) and
//! [`Model::Atmosphere`] (real curve, U.S. Standard Atmosphere 1976, inverse-square gravity).
//!
//! `K` is always the drag parameter **at the launch site**, `rho(site) A c_w`, kg/m. The density
//! setting of [`FlightConfig`] only converts a diameter and `c_w` into `K`; in the atmosphere
//! model the drag at height `h` scales with the standard atmosphere's own `rho(h)/rho(site)`.
//!
//! [`FlightModel::new`] hoists everything that depends only on the motor, the site and the
//! configuration (segment slopes, cumulative impulses, step counts, the density table), so that
//! [`FlightModel::apex`] — the call a surface grid makes thousands of times — allocates nothing.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::atmosphere::{
    DensityTable, EARTH_RADIUS_US76_M, StandardAtmosphere, TROPOPAUSE_GEOPOTENTIAL_M,
    geometric_height_m, layer_boundaries_geometric_m, speed_of_sound,
};
use crate::closed_form;
use crate::error::{Error, Result};
use crate::gravity::{Gravity, GravityModel, STANDARD_GRAVITY};
use crate::motor::{Delays, Motor};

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
    /// The drag parameter at the launch site `K = rho(site) A c_w`, kg/m.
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

/// Drag shape `f(M) = Cd(M)/c_w` over Mach number: sorted points, linear in between, constant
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
    /// of the thrust: a segment of duration `dt` and mean thrust `F` gets
    /// `max(per_segment, ceil(burn_min w / sum(w)))` steps, `w = sqrt(max(F, F_avg/16)) dt`, so
    /// long segments are subdivided, the thrust peak gets more steps than the tail, and a gap
    /// between two pulses still gets its share.
    pub burn_min: u32,
    /// Steps of the coast from burnout to the apex. They are graded: the first takes half the
    /// mean length, and they grow evenly to 1.5 times it at the apex (the drag, and with it the
    /// error per step, is largest right after burnout).
    pub coast: u32,
}

impl Default for Steps {
    /// Chosen by measurement against the adaptive reference (`tests/it/reference.rs`) over
    /// 120 rockets on 60 catalogue motors of classes A–O: worst relative error in `h_S` /
    /// `t_S` 3.9e-8 / 1.4e-8 (`curve`) and 3.9e-8 / 4.8e-8 (`atmosphere`). Without `burn_min`
    /// no per-segment count reaches 1e-7 (5 per segment: 4e-5), because some curves have long
    /// segments. Spread by `sqrt(F)`, 70 burn steps give the `atmosphere` worst error of 100
    /// spread by time (`h_S` 3.9e-8 against 3.3e-8; 70 by time gives 9.8e-8, by `F` 7.1e-8;
    /// `curve` `h_S` went from 2.5e-8 to 3.9e-8): 97 instead of 119 burn steps on average. The
    /// coast steps grow from half the mean at burnout (see `CoastMesh`): 56 graded steps are
    /// as accurate as 80 equal ones (60 equal: 1.2e-7).
    fn default() -> Self {
        Self {
            per_segment: 3,
            burn_min: 70,
            coast: 56,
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
    /// Density used to turn a diameter and `c_w` into `K`, kg/m^3; `None`: the standard
    /// atmosphere at the site (1.225 at sea level on a standard day).
    pub density_kg_m3: Option<f64>,
    /// Drag shape `Cd(M)/c_w`; `None`: constant `c_w`. Not available with `fm`.
    pub drag_shape: Option<DragShape>,
    /// Integration steps (not used by `fm`).
    pub steps: Steps,
}

impl FlightConfig {
    /// The defaults of a model level: its gravity model with `g0 = 9.80665`, site density,
    /// constant `c_w`, default steps.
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

/// How the flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightStatus {
    /// Lifted off, still climbing at burnout, apex found.
    Apex,
    /// Thrust never exceeds weight: the rocket stays on the pad. All heights are 0.
    NoLiftoff,
    /// Lifted off but stopped climbing before burnout (back on the pad, or descending at
    /// burnout). `h_s`, `t_s` are then the highest integration node, not a refined apex.
    SinksBeforeBurnout,
}

crate::named_enum!(FlightStatus, "flight status", [
    Apex => "apex": "lifted off, still climbing at burnout, apex found",
    NoLiftoff => "no_liftoff": "thrust never exceeds weight: the rocket stays on the pad",
    SinksBeforeBurnout => "sinks_before_burnout": "lifted off but stopped climbing before burnout",
]);

/// The apex of one flight: the numbers a surface grid needs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Apex {
    /// How the flight ended; the other fields are 0 where they do not apply.
    pub status: FlightStatus,
    /// `t_0`: liftoff time (thrust first exceeds weight), s.
    pub t_0: f64,
    /// `t_B`: burnout time (end of the thrust curve), s.
    pub t_b: f64,
    /// `h_B`: height above the site at burnout, m.
    pub h_b: f64,
    /// `v_B`: velocity at burnout, m/s.
    pub v_b: f64,
    /// `t_S`: time of the apex, s from ignition.
    pub t_s: f64,
    /// `h_S`: apex height above the site, m.
    pub h_s: f64,
    /// Largest velocity at an integration node (at burnout for `fm`), m/s.
    pub max_velocity_m_s: f64,
    /// Largest Mach number at an integration node.
    pub max_mach: f64,
    /// Liftoff thrust-to-weight `F_avg / (m g(site))`.
    pub thrust_to_weight: f64,
}

impl Apex {
    fn grounded(status: FlightStatus, t_b: f64, thrust_to_weight: f64) -> Self {
        Self {
            status,
            t_0: 0.0,
            t_b,
            h_b: 0.0,
            v_b: 0.0,
            t_s: 0.0,
            h_s: 0.0,
            max_velocity_m_s: 0.0,
            max_mach: 0.0,
            thrust_to_weight,
        }
    }
}

/// Something about a flight that deserves the flyer's attention.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightWarning {
    /// Liftoff thrust-to-weight below [`MIN_THRUST_TO_WEIGHT`], the usual safety minimum.
    LowThrustToWeight {
        /// `F_avg / (m g)`.
        ratio: f64,
    },
    /// Maximum Mach number above [`MAX_CREDIBLE_MACH`] with a constant `Cd`, which stops being
    /// credible there.
    HighMachConstantDrag {
        /// The maximum Mach number.
        mach: f64,
    },
}

/// One point of a sampled trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time from ignition, s.
    pub t_s: f64,
    /// Height above the site, m.
    pub h_m: f64,
    /// Velocity, m/s.
    pub v_m_s: f64,
    /// Acceleration, m/s^2.
    pub a_m_s2: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mach number.
    pub mach: f64,
}

/// The full result for one rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// The apex and burnout numbers.
    pub apex: Apex,
    /// Liftoff mass, kg.
    pub liftoff_mass_kg: f64,
    /// `K` at the site, kg/m.
    pub k_site_kg_m: f64,
    /// Ideal ejection delay `t_S - t_B`, s (0 unless the status is [`FlightStatus::Apex`]).
    pub ideal_delay_s: f64,
    /// The nearest delay the motor is sold with, s.
    pub nearest_delay_s: Option<f64>,
    /// `nearest - ideal`, s: positive means the charge fires after the apex.
    pub delay_error_s: Option<f64>,
    /// Warnings.
    pub warnings: Vec<FlightWarning>,
    /// Sampled trajectory (empty unless requested): every integration node, including the pad
    /// phase before liftoff and the final coast to the apex.
    pub trajectory: Vec<Sample>,
}

/// Maximum Newton iterations of the apex search.
const MAX_NEWTON: u32 = 50;
/// Convergence of the apex time, s.
const APEX_TOL_S: f64 = 1e-10;
/// Largest accepted drag rate `K |v| dt / m` of one RK4 step. RK4 is stable on the negative
/// real axis up to 2.785; beyond 1 its error is no longer small, and a rocket this draggy is no
/// model rocket (K = 20 kg/m on 0.7 kg reaches it). Densities above the site are lower than at
/// the site, so the site `K` bounds the rate in every model.
const MAX_DRAG_RATE: f64 = 1.0;

/// [`FlightModel::fine_next`] accepts a fine coast once the rest to the apex is at most this
/// share of the coast. Against the earlier fixed-point search over every catalogue motor
/// (three rockets each): results move below 1.2e-8 at thrust-to-weight 5 and 8, and up to
/// 1.2e-6 on Mach 3 flights, whose RK4 error (against the adaptive reference) is of that
/// size itself and unchanged.
const ACCEPT_SHARE: f64 = 0.03;

/// One linear segment of the thrust curve, with its hoisted constants.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Start time, s.
    t0: f64,
    /// Duration, s (> 0; vertical steps are dropped).
    dt: f64,
    /// Thrust at the start, N.
    f0: f64,
    /// `dF/dt`, N/s.
    slope: f64,
    /// Impulse delivered before the segment, N s.
    i0: f64,
    /// RK4 steps on the segment.
    steps: u32,
}

impl Segment {
    /// Thrust and delivered impulse at `tau` into the segment.
    #[inline(always)]
    fn thrust_impulse(&self, tau: f64) -> (f64, f64) {
        (
            self.f0 + self.slope * tau,
            self.i0 + tau * (self.f0 + 0.5 * self.slope * tau),
        )
    }
}

/// A motor, site and configuration prepared for many apex evaluations.
#[derive(Debug, Clone)]
pub struct FlightModel {
    model: Model,
    gravity: Gravity,
    steps: Steps,
    segments: Vec<Segment>,
    loaded_mass_kg: f64,
    propellant_mass_kg: f64,
    total_impulse_ns: f64,
    burn_time_s: f64,
    average_thrust_n: f64,
    /// `m_p / I_tot`, kg/(N s).
    mass_per_impulse: f64,
    delays: Delays,
    site_altitude_m: f64,
    /// Density that converts a diameter and `c_w` into `K`, kg/m^3.
    site_density_kg_m3: f64,
    /// Speed of sound at the site, m/s.
    site_speed_of_sound_m_s: f64,
    /// A lower bound of the speed of sound anywhere, m/s (skips Mach evaluations).
    min_speed_of_sound_m_s: f64,
    /// Height above the site of the tropopause (11 km geopotential), m: below it the speed of
    /// sound falls with height, so a faster and higher node has the larger Mach number.
    tropopause_h_m: f64,
    /// Heights above the site of the layer boundaries, where the density's slope jumps (see
    /// [`FlightModel::coast_step`]), m, ascending.
    layer_boundaries_h_m: [f64; 7],
    atmosphere: StandardAtmosphere,
    /// Shared between models of the same temperature offset ([`DensityTable::shared`]).
    table: Arc<DensityTable>,
    /// The table's density at the site, kg/m^3 (the reference of the density ratio).
    table_site_density_kg_m3: f64,
    drag_shape: Option<DragShape>,
}

/// What the integrator evaluates the air and gravity with.
struct Env<'a, const ATM: bool> {
    k_half: f64,
    /// `K / (2 rho(site))`: multiplies the tabulated density in the atmosphere model.
    k_half_per_rho: f64,
    z_site: f64,
    g0: f64,
    inverse_square: bool,
    table: &'a DensityTable,
    inv_a_site: f64,
    shape: Option<&'a DragShape>,
}

impl<const ATM: bool> Env<'_, ATM> {
    /// Gravity (m/s^2) and the drag factor `kd` (kg/m, drag force `kd v|v|`) at height `h`
    /// above the site and velocity `v`.
    #[inline(always)]
    fn air(&self, h: f64, v: f64) -> (f64, f64) {
        let z = self.z_site + h;
        let g = if self.inverse_square {
            self.inverse_square_gravity(z).0
        } else {
            self.g0
        };
        if ATM {
            let mut kd = self.k_half_per_rho * self.table.density(z);
            if let Some(s) = self.shape {
                kd *= s.factor_at(v.abs() / self.table.speed_of_sound(z));
            }
            (g, kd)
        } else {
            let mut kd = self.k_half;
            if let Some(s) = self.shape {
                kd *= s.factor_at(v.abs() * self.inv_a_site);
            }
            (g, kd)
        }
    }

    /// Whether air and gravity are constant and there is no drag shape: the coast then has a
    /// closed form ([`FlightModel::exact_coast`]) and [`Self::step`] the short-chain form.
    #[inline(always)]
    fn constant_air(&self) -> bool {
        !ATM && !self.inverse_square && self.shape.is_none()
    }

    /// Whether [`Self::step`] takes the linearised-air branch (no drag shape, and a tabulated
    /// atmosphere or inverse-square gravity).
    #[inline(always)]
    fn linearised_air(&self) -> bool {
        self.shape.is_none() && (ATM || self.inverse_square)
    }

    /// Inverse-square gravity `g0 R^2 / (R + z)^2` and its height derivative `-2 g / (R + z)` at
    /// altitude `z`, written so that two multiplications follow the division for `g` and three
    /// for its derivative (`g0 (R / (R + z))^2` had a chain of five).
    #[inline(always)]
    fn inverse_square_gravity(&self, z: f64) -> (f64, f64) {
        let q = 1.0 / (EARTH_RADIUS_US76_M + z);
        let g = (self.g0 * (EARTH_RADIUS_US76_M * EARTH_RADIUS_US76_M)) * (q * q);
        (g, g * (-2.0 * q))
    }

    /// Without a drag shape: gravity, the drag factor `kd` and their height derivatives at
    /// height `h` above the site.
    #[inline(always)]
    fn air_linear(&self, h: f64) -> Air {
        let z = self.z_site + h;
        let (g, dg) = if self.inverse_square {
            self.inverse_square_gravity(z)
        } else {
            (self.g0, 0.0)
        };
        let (kd, dkd) = if ATM {
            let (rho, drho) = self.table.density_slope(z);
            (self.k_half_per_rho * rho, self.k_half_per_rho * drho)
        } else {
            (self.k_half, 0.0)
        };
        Air { h, g, dg, kd, dkd }
    }

    /// One RK4 step of `h' = v`, `v' = F/m - g(h) - kd(h) v|v| / m` from `(h, v)` over `dt`,
    /// with `(F/m, 1/m)` at the start, middle and end of the step; the next step is `dt_next`
    /// long. `air` carries the air data of this step and is updated for the next one.
    ///
    /// Without a drag shape, gravity and density are linearised about the middle and the end
    /// of the step (`h + v dt/2`, `h + v dt`), and the start takes the previous step's end
    /// linearisation at the new height (evaluated as that step finishes). The two lookups
    /// happen one step **ahead**, at heights predicted from the previous step's start and first
    /// stage (`h + dt v + dt^2 k1 / 2` and so on), which miss by `O(dt^3 da/dt)`, millimetres;
    /// stage 3 sits `dt^2 k1 / 4` and stage 4 `dt^2 k2 / 2` above them. The neglected
    /// second-order term is below 1e-9 relative in `rho`, and the result stays a smooth
    /// function of the inputs. The point: a lookup needs only the first stage, so it overlaps
    /// the rest of the step instead of sitting on the chain of dependent stages that bounds a
    /// single flight (measured when it came: 7.5 to 5.9 µs per `atmosphere` apex together
    /// with the graded coast, and no change against the reference; with today's steps the
    /// worst errors are those of [`Steps::default`], and 5.7e-6 on light Mach 2–4.5 rockets).
    /// With a drag shape every stage is exact.
    #[inline(always)]
    fn step(
        &self,
        (h, v): (f64, f64),
        (dt, dt_next): (f64, f64),
        air: &mut LaneAir<1>,
        start: (f64, f64),
        mid: (f64, f64),
        end: (f64, f64),
    ) -> (f64, f64) {
        if self.shape.is_some() {
            self.step_exact((h, v), dt, start, mid, end)
        } else if self.linearised_air() {
            let (mut h, mut v) = ([h], [v]);
            let envs = std::array::from_ref(self);
            air.step(
                envs,
                (&mut h, &mut v),
                (&[dt], &[dt_next]),
                [start, mid, end],
            );
            (h[0], v[0])
        } else {
            self.step_constant_air((h, v), dt, start, mid, end)
        }
    }

    /// Classic RK4 with the air evaluated exactly at every stage: with a drag shape, and for
    /// the two parts of a coast step split at a layer boundary ([`FlightModel::coast_step`]).
    #[inline(always)]
    fn step_exact(
        &self,
        (h, v): (f64, f64),
        dt: f64,
        start: (f64, f64),
        mid: (f64, f64),
        end: (f64, f64),
    ) -> (f64, f64) {
        let hd = 0.5 * dt;
        let k1 = self.accel(h, v, start.0, start.1);
        let v2 = v + hd * k1;
        let k2 = self.accel(h + hd * v, v2, mid.0, mid.1);
        let v3 = v + hd * k2;
        let k3 = self.accel(h + hd * v2, v3, mid.0, mid.1);
        let v4 = v + dt * k3;
        let k4 = self.accel(h + dt * v3, v4, end.0, end.1);
        (
            h + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
            v + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4),
        )
    }

    /// [`Self::step`] in constant air and gravity, where nothing depends on the height and the
    /// four stages form one chain of dependent operations through the velocity. Each stage's
    /// velocity is written as `(v + c a) - (c kd/m) v|v|` with `a = F/m - g`: the thrust, gravity
    /// and drag terms are ready before the velocity they multiply, so a stage adds four
    /// dependent operations (`|v|`, two multiplications, a subtraction) instead of seven.
    /// Measured: 25 % less time per `curve` apex. (With a tabulated atmosphere the step is
    /// bound by its operation count instead, and the extra operations of this form cost more
    /// than the shorter chain saves, measured too.)
    #[inline(always)]
    fn step_constant_air(
        &self,
        (h, v): (f64, f64),
        dt: f64,
        start: (f64, f64),
        mid: (f64, f64),
        end: (f64, f64),
    ) -> (f64, f64) {
        let (hd, sixth) = (0.5 * dt, dt / 6.0);
        // `(F/m - g, kd/m)` of a stage.
        let terms = |(f_m, inv_m): (f64, f64)| (f_m - self.g0, self.k_half * inv_m);
        let sq = |v: f64| v * v.abs();
        let ((a1, c1), (a2, c2), (a4, c4)) = (terms(start), terms(mid), terms(end));
        let s1 = sq(v);
        let v2 = (v + hd * a1) - (hd * c1) * s1;
        let s2 = sq(v2);
        let v3 = (v + hd * a2) - (hd * c2) * s2;
        let s3 = sq(v3);
        let v4 = (v + dt * a2) - (dt * c2) * s3;
        let s4 = sq(v4);
        let (k1, k2, k3) = (a1 - c1 * s1, a2 - c2 * s2, a2 - c2 * s3);
        (
            h + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4),
            (v + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + a4)) - (sixth * c4) * s4,
        )
    }

    /// Mach number at height `h` and velocity `v` (inlined: the burn checks it every step).
    #[inline(always)]
    fn mach(&self, h: f64, v: f64) -> f64 {
        if ATM {
            v.abs() / self.table.speed_of_sound(self.z_site + h)
        } else {
            v.abs() * self.inv_a_site
        }
    }

    /// Gravity at height `h` above the site.
    fn gravity(&self, h: f64) -> f64 {
        self.air(h, 0.0).0
    }

    /// Acceleration at height `h` with thrust per mass `f_m = F/m` and inverse mass `inv_m`.
    #[inline(always)]
    fn accel(&self, h: f64, v: f64, f_m: f64, inv_m: f64) -> f64 {
        acceleration(self.air(h, v), (f_m, inv_m), v)
    }
}

/// `F/m - g - (kd/m) v|v|` from `(g, kd)` and `(F/m, 1/m)`: the velocity enters through one
/// multiply-add at the end (the RK4 stages are latency-bound).
#[inline(always)]
fn acceleration((g, kd): (f64, f64), (f_m, inv_m): (f64, f64), v: f64) -> f64 {
    (f_m - g) - (kd * inv_m) * (v * v.abs())
}

/// Share of the mean step the first coast step takes; the steps then grow linearly to
/// `2 - COAST_GRADE` times the mean at the apex. Measured over the reference set at 56 steps:
/// 0.5 gives the smallest worst error (3.9e-8 in `h_S`, 4.8e-8 in `t_S`; 0.35: 3.8e-8 and
/// 5.6e-8, 0.65: 5.5e-8 and 4.0e-8; equal steps, 1: 1.2e-7 at 60 steps, 2.6e-7 at 50).
const COAST_GRADE: f64 = 0.5;

/// The RK4 steps of a coast of duration `span` in `n` steps, short where the rocket is fast:
/// the drag, and with it the RK4 error per step, is largest right after burnout, while near
/// the apex the speed is small and the motion nearly free fall.
#[derive(Clone, Copy)]
struct CoastMesh {
    first: f64,
    growth: f64,
}

impl CoastMesh {
    fn new(span: f64, n: u32) -> Self {
        let mean = span / f64::from(n);
        let growth = 2.0 * (1.0 - COAST_GRADE) * mean / f64::from(n);
        Self {
            first: COAST_GRADE * mean + 0.5 * growth,
            growth,
        }
    }

    /// Length of step `k` (0-based).
    #[inline(always)]
    fn dt(&self, k: u32) -> f64 {
        self.first + self.growth * f64::from(k)
    }

    /// Time from the start to the end of the first `k` steps.
    fn elapsed(&self, k: u32) -> f64 {
        let k = f64::from(k);
        k * self.first + 0.5 * self.growth * k * (k - 1.0)
    }
}

/// Gravity and drag factor linearised about a height (see [`Env::step`]).
#[derive(Clone, Copy)]
struct Air {
    h: f64,
    g: f64,
    dg: f64,
    kd: f64,
    dkd: f64,
}

/// `Air` of `N` lanes as structure of arrays: `[h, g, dg, kd, dkd]`, each `[f64; N]`.
type AirArrays<const N: usize> = [[f64; N]; 5];

/// The air of the current RK4 step of `N` lanes, as structure of arrays (see [`Env::step`]):
/// `(g, kd)` at the start, and the linearisations about the (predicted) heights of the middle
/// and end stages. A single flight carries `N = 1`.
#[derive(Clone, Copy)]
struct LaneAir<const N: usize> {
    /// `(g, kd)` at the start of the step.
    start: [(f64, f64); N],
    mid: AirArrays<N>,
    end: AirArrays<N>,
}

impl<const N: usize> LaneAir<N> {
    fn arrays(air: [Air; N]) -> AirArrays<N> {
        [
            air.map(|a| a.h),
            air.map(|a| a.g),
            air.map(|a| a.dg),
            air.map(|a| a.kd),
            air.map(|a| a.dkd),
        ]
    }

    /// The air of first steps from `(h, v)` over `dt`, exact at the stage heights.
    fn new<const ATM: bool>(
        envs: &[Env<'_, ATM>; N],
        h: &[f64; N],
        v: &[f64; N],
        dt: &[f64; N],
    ) -> Self {
        let start: [Air; N] = std::array::from_fn(|l| envs[l].air_linear(h[l]));
        Self {
            start: start.map(|a| (a.g, a.kd)),
            mid: Self::arrays(std::array::from_fn(|l| {
                envs[l].air_linear(h[l] + 0.5 * dt[l] * v[l])
            })),
            end: Self::arrays(std::array::from_fn(|l| {
                envs[l].air_linear(h[l] + dt[l] * v[l])
            })),
        }
    }

    /// Lane `l` copied from `other` (to park a lane whose flight has ended).
    fn set_lane(&mut self, l: usize, other: &Self) {
        self.set_lane_from(l, other, l);
    }

    /// Lane `l` copied from lane `from` of `other`.
    fn set_lane_from<const M: usize>(&mut self, l: usize, other: &LaneAir<M>, from: usize) {
        self.start[l] = other.start[from];
        for q in 0..5 {
            self.mid[q][l] = other.mid[q][from];
            self.end[q][l] = other.end[q][from];
        }
    }

    /// The linearised-air step of [`Env::step`] for `N` lanes at once (`N = 1` is
    /// [`Env::step`] itself, so each lane is bit-identical to a single flight). The lanes'
    /// arithmetic runs in plain loops over arrays, which the compiler partly vectorises, and
    /// only the table lookups go lane by lane. Measured on the J350W grid against the
    /// previous lanes (one scalar step per lane, each with its own air): 3.84 to 3.00 µs per
    /// apex, 55,800 to 43,200 instructions (44,100 with today's burn loop).
    #[inline(always)]
    fn step<const ATM: bool>(
        &mut self,
        envs: &[Env<'_, ATM>; N],
        (h, v): (&mut [f64; N], &mut [f64; N]),
        (dt, dt_next): (&[f64; N], &[f64; N]),
        [start, mid, end]: [(f64, f64); 3],
    ) {
        let acc = acceleration;
        let at = |a: &AirArrays<N>, l: usize, x: f64| {
            let d = x - a[0][l];
            (a[1][l] + a[2][l] * d, a[3][l] + a[4][l] * d)
        };
        let (mut z_mid, mut z_end) = ([0.0; N], [0.0; N]);
        for l in 0..N {
            let (h0, v0, dt, hd) = (h[l], v[l], dt[l], 0.5 * dt[l]);
            let k1 = acc(self.start[l], start, v0);
            let h_pred = (dt * v0 + (hd * dt) * k1) + h0;
            let v_pred = v0 + dt * k1;
            z_mid[l] = h_pred + (0.5 * dt_next[l]) * v_pred;
            z_end[l] = h_pred + dt_next[l] * v_pred;
            let p2 = h0 + hd * v0;
            let p4 = h0 + dt * v0;
            let v2 = v0 + hd * k1;
            let k2 = acc(at(&self.mid, l, p2), mid, v2);
            let v3 = v0 + hd * k2;
            let k3 = acc(at(&self.mid, l, p2 + hd * hd * k1), mid, v3);
            let v4 = v0 + dt * k3;
            let k4 = acc(at(&self.end, l, p4 + dt * hd * k2), end, v4);
            h[l] = h0 + dt / 6.0 * (v0 + 2.0 * v2 + 2.0 * v3 + v4);
            v[l] = v0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            self.start[l] = at(&self.end, l, h[l]);
        }
        self.mid = Self::arrays(std::array::from_fn(|l| envs[l].air_linear(z_mid[l])));
        self.end = Self::arrays(std::array::from_fn(|l| envs[l].air_linear(z_end[l])));
    }
}

/// Collects trajectory samples, or nothing (the hot path).
trait Recorder {
    const ON: bool;
    fn push(&mut self, s: Sample);
}

impl Recorder for () {
    const ON: bool = false;
    fn push(&mut self, _: Sample) {}
}

impl Recorder for Vec<Sample> {
    const ON: bool = true;
    fn push(&mut self, s: Sample) {
        Vec::push(self, s);
    }
}

/// Maxima of the burn so far.
#[derive(Debug, Clone, Copy, Default)]
struct BurnMax {
    max_v: f64,
    /// Largest Mach number of the nodes evaluated so far (see [`BurnMax::settled`]).
    max_mach: f64,
    max_h: f64,
    t_max_h: f64,
    /// `(h, v)` of the latest candidate node whose Mach number is not evaluated yet; it is at
    /// least that of every candidate dropped unevaluated since the last evaluation.
    pending: (f64, f64),
}

impl BurnMax {
    /// The maxima with the pending node's Mach number included (the burn is over).
    #[inline(always)]
    fn settled<const ATM: bool>(mut self, env: &Env<'_, ATM>) -> Self {
        let (h, v) = self.pending;
        self.max_mach = self.max_mach.max(env.mach(h, v));
        self
    }
}

/// One step of the burn ([`FlightModel::burn_steps`]).
struct BurnStep {
    /// Start and end of the step, s from ignition.
    t_begin: f64,
    t_end: f64,
    /// Length of this step and of the one after it, s.
    dt: f64,
    dt_next: f64,
    /// `(F/m, 1/m)` at the start, middle and end of the step.
    stages: [(f64, f64); 3],
}

/// The steps of a burn ([`FlightModel::burn_steps`]): step `k` of `n` on segment `j`.
struct BurnSteps<'a> {
    model: &'a FlightModel,
    m: f64,
    j: usize,
    k: u32,
    n: u32,
    /// Where the steps of segment `j` start (s into it), their length, and the first step's
    /// length after the segment.
    start: f64,
    dt: f64,
    dt_after: f64,
    /// `(F/m, 1/m)` at the start of step `k`.
    at_start: (f64, f64),
}

impl BurnSteps<'_> {
    /// Starts segment `j` at `start` into it (no steps if it has no length left).
    #[inline(always)]
    fn enter(&mut self, j: usize, start: f64) {
        self.j = j;
        self.k = 0;
        self.n = 0;
        let Some(s) = self.model.segments.get(j) else {
            return;
        };
        let dt = (s.dt - start) / f64::from(s.steps);
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        self.n = s.steps;
        self.start = start;
        self.dt = dt;
        self.dt_after = self.model.first_step_after(j, dt);
        self.at_start = self.model.mass_at(self.m, s, start);
    }
}

impl Iterator for BurnSteps<'_> {
    type Item = BurnStep;

    #[inline(always)]
    fn next(&mut self) -> Option<BurnStep> {
        while self.k == self.n {
            if self.j >= self.model.segments.len() {
                return None;
            }
            self.enter(self.j + 1, 0.0);
        }
        let s = &self.model.segments[self.j];
        let (k, start, dt) = (self.k, self.start, self.dt);
        let tau = start + f64::from(k) * dt;
        let (tau_e, dt_next) = if k + 1 == s.steps {
            (s.dt, self.dt_after)
        } else {
            (start + f64::from(k + 1) * dt, dt)
        };
        let end = self.model.mass_at(self.m, s, tau_e);
        let stages = [
            self.at_start,
            self.model.mass_at(self.m, s, tau + 0.5 * dt),
            end,
        ];
        self.at_start = end;
        self.k += 1;
        Some(BurnStep {
            t_begin: s.t0 + tau,
            t_end: s.t0 + tau_e,
            dt,
            dt_next,
            stages,
        })
    }
}

/// State at the end of the burn phase.
#[derive(Debug, Clone, Copy)]
struct Burnout {
    status: FlightStatus,
    h: f64,
    v: f64,
    max: BurnMax,
}

impl Burnout {
    /// Burnout reached at `(h, v)`: an apex follows if the rocket is still climbing.
    fn at_end(h: f64, v: f64, max: BurnMax) -> Self {
        let status = if v > 0.0 {
            FlightStatus::Apex
        } else {
            FlightStatus::SinksBeforeBurnout
        };
        Self { status, h, v, max }
    }
}

/// The outcome of one fine Newton pass of the apex search.
enum FineStep {
    /// Integrate again to this end time.
    Again(f64),
    /// Converged (or failed).
    Done(Result<(f64, f64, f64)>),
}

/// The first `tau` in `[0, len]` where `a tau^2 + b tau + c` crosses zero upwards (`c <= 0`).
fn first_upward_root(a: f64, b: f64, c: f64, len: f64) -> Option<f64> {
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let (r1, r2) = (q / a, c / q);
    let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
    let upward = |r: f64| 2.0 * a * r + b > 0.0;
    let slack = 1e-12 * len;
    [lo, hi]
        .into_iter()
        .find(|&r| r >= -slack && r <= len + slack && upward(r))
        .map(|r| r.clamp(0.0, len))
}

impl FlightModel {
    /// Prepares a motor at a site with a configuration.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for an invalid motor field, site altitude, temperature offset,
    /// `g0`, density or step count; [`Error::InvalidConfig`] for `fm` with inverse-square
    /// gravity or a drag shape.
    pub fn new(motor: &Motor, site: &LaunchSite, config: &FlightConfig) -> Result<Self> {
        motor.validate()?;
        site.validate()?;
        config.gravity.validate()?;
        config.steps.validate()?;
        if config.model == Model::Fm {
            if config.gravity.model != GravityModel::Constant {
                return Err(Error::InvalidConfig {
                    parameter: "gravity",
                    reason: "the fm closed form needs constant gravity".to_owned(),
                });
            }
            if config.drag_shape.is_some() {
                return Err(Error::InvalidConfig {
                    parameter: "drag shape",
                    reason: "the fm closed form needs a constant Cd".to_owned(),
                });
            }
        }
        let atmosphere = StandardAtmosphere::new(site.temperature_offset_k)?;
        let site_state = atmosphere.at(site.altitude_m);
        let site_density_kg_m3 = match config.density_kg_m3 {
            None => site_state.density_kg_m3,
            Some(rho) if rho.is_finite() && rho > 0.0 && rho <= 10.0 => rho,
            Some(rho) => {
                return Err(Error::OutOfRange {
                    name: "density",
                    value: rho,
                    allowed: "finite, > 0 and <= 10 kg/m^3",
                });
            }
        };
        let curve = &motor.curve;
        let (t, f, imp) = (
            curve.times_s(),
            curve.thrusts_n(),
            curve.cumulative_impulse_ns(),
        );
        let steps = config.steps;
        let burning = || (0..t.len() - 1).filter(|&i| t[i + 1] > t[i]);
        // A gap without thrust between two pulses still needs steps: the weight's thrust is at
        // least 1/16 of the average (no catalogue curve changes by it).
        let floor = curve.average_thrust_n() / 16.0;
        let weight = |i: usize| (0.5 * (f[i] + f[i + 1])).max(floor).sqrt() * (t[i + 1] - t[i]);
        let total_weight: f64 = burning().map(weight).sum();
        let segments = burning()
            .map(|i| {
                let dt = t[i + 1] - t[i];
                let share = (f64::from(steps.burn_min) * weight(i) / total_weight).ceil();
                // `share` is at most burn_min (<= 1e6), so the conversion is exact.
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let share = share as u32;
                Segment {
                    t0: t[i],
                    dt,
                    f0: f[i],
                    slope: (f[i + 1] - f[i]) / dt,
                    i0: imp[i],
                    steps: steps.per_segment.max(share),
                }
            })
            .collect();
        let table = DensityTable::shared(&atmosphere);
        let table_site_density_kg_m3 = table.density(site.altitude_m);
        // The coldest standard temperature is 186.87 K at the top of layer 7, isothermal above.
        let min_speed_of_sound_m_s = 0.999 * speed_of_sound(186.8 + site.temperature_offset_k);
        Ok(Self {
            model: config.model,
            gravity: config.gravity,
            steps: config.steps,
            segments,
            loaded_mass_kg: motor.loaded_mass_kg,
            propellant_mass_kg: motor.propellant_mass_kg,
            total_impulse_ns: curve.total_impulse_ns(),
            burn_time_s: curve.burn_time_s(),
            average_thrust_n: curve.average_thrust_n(),
            mass_per_impulse: motor.propellant_mass_kg / curve.total_impulse_ns(),
            delays: motor.delays.clone(),
            site_altitude_m: site.altitude_m,
            site_density_kg_m3,
            site_speed_of_sound_m_s: site_state.speed_of_sound_m_s,
            min_speed_of_sound_m_s,
            tropopause_h_m: geometric_height_m(TROPOPAUSE_GEOPOTENTIAL_M) - site.altitude_m,
            layer_boundaries_h_m: layer_boundaries_geometric_m().map(|z| z - site.altitude_m),
            atmosphere,
            table,
            table_site_density_kg_m3,
            drag_shape: config.drag_shape.clone(),
        })
    }

    /// Gravity at the site level `g0`, m/s^2.
    #[must_use]
    pub fn g0_m_s2(&self) -> f64 {
        self.gravity.g0_m_s2
    }

    /// The model level.
    #[must_use]
    pub fn model(&self) -> Model {
        self.model
    }

    /// The density that converts a diameter and `c_w` into `K`, kg/m^3.
    #[must_use]
    pub fn site_density_kg_m3(&self) -> f64 {
        self.site_density_kg_m3
    }

    /// Speed of sound at the site, m/s.
    #[must_use]
    pub fn site_speed_of_sound_m_s(&self) -> f64 {
        self.site_speed_of_sound_m_s
    }

    /// The atmosphere of the site (standard day shifted by the site's temperature offset).
    #[must_use]
    pub fn atmosphere(&self) -> &StandardAtmosphere {
        &self.atmosphere
    }

    /// `K` at the site for a drag description, kg/m.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for a negative or non-finite `K`, diameter or `c_w`.
    pub fn k_site(&self, drag: &Drag) -> Result<f64> {
        match *drag {
            Drag::K(k) => check_k(k),
            Drag::Body { diameter_m, cd } => {
                if !(diameter_m.is_finite() && diameter_m >= 0.0) {
                    return Err(Error::OutOfRange {
                        name: "diameter",
                        value: diameter_m,
                        allowed: "finite and >= 0 m",
                    });
                }
                if !(cd.is_finite() && cd >= 0.0) {
                    return Err(Error::OutOfRange {
                        name: "Cd",
                        value: cd,
                        allowed: "finite and >= 0",
                    });
                }
                check_k(drag_parameter_kg_m(self.site_density_kg_m3, diameter_m, cd))
            }
        }
    }

    fn check_mass(&self, liftoff_mass_kg: f64) -> Result<()> {
        if !liftoff_mass_kg.is_finite() || liftoff_mass_kg <= 0.0 {
            return Err(Error::OutOfRange {
                name: "liftoff mass",
                value: liftoff_mass_kg,
                allowed: "finite and > 0 kg",
            });
        }
        if liftoff_mass_kg < self.loaded_mass_kg {
            return Err(Error::LiftoffMassBelowMotor {
                liftoff_mass_kg,
                motor_loaded_mass_kg: self.loaded_mass_kg,
            });
        }
        if liftoff_mass_kg - self.propellant_mass_kg <= 0.0 {
            return Err(Error::OutOfRange {
                name: "liftoff mass",
                value: liftoff_mass_kg,
                allowed: "above the propellant mass (the burnt-out mass must be > 0)",
            });
        }
        Ok(())
    }

    fn env(&self, k: f64) -> Env<'_, false> {
        self.env_generic(k)
    }

    fn env_generic<const ATM: bool>(&self, k: f64) -> Env<'_, ATM> {
        Env {
            k_half: 0.5 * k,
            k_half_per_rho: 0.5 * k / self.table_site_density_kg_m3,
            z_site: self.site_altitude_m,
            g0: self.gravity.g0_m_s2,
            inverse_square: self.gravity.model == GravityModel::InverseSquare,
            table: &self.table,
            inv_a_site: 1.0 / self.site_speed_of_sound_m_s,
            shape: self.drag_shape.as_ref(),
        }
    }

    /// The apex of a rocket of liftoff mass `m` (kg) and site drag parameter `K` (kg/m):
    /// the hot call of surface grids; allocates nothing.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::LiftoffMassBelowMotor`] for invalid inputs;
    /// [`Error::ApexNotConverged`] or [`Error::Diverged`] if the numerics fail (never a silent
    /// result). A rocket that stays on the pad or sinks back is a status, not an error.
    pub fn apex(&self, liftoff_mass_kg: f64, k_site_kg_m: f64) -> Result<Apex> {
        self.check_mass(liftoff_mass_kg)?;
        check_k(k_site_kg_m)?;
        match self.model {
            Model::Fm => Ok(self.fm_apex(liftoff_mass_kg, k_site_kg_m)),
            Model::Curve => self.run(&self.env(k_site_kg_m), liftoff_mass_kg, &mut ()),
            Model::Atmosphere => {
                let env = self.env_generic::<true>(k_site_kg_m);
                self.run(&env, liftoff_mass_kg, &mut ())
            }
        }
    }

    /// The full result for one rocket, with the sampled trajectory if `trajectory` is set.
    ///
    /// # Errors
    /// As [`FlightModel::apex`], plus invalid drag inputs (see [`FlightModel::k_site`]).
    pub fn simulate(&self, rocket: &Rocket, trajectory: bool) -> Result<Flight> {
        let k = self.k_site(&rocket.drag)?;
        let m = rocket.liftoff_mass_kg;
        self.check_mass(m)?;
        let mut samples = Vec::new();
        let apex = match (self.model, trajectory) {
            (Model::Fm, _) => {
                let apex = self.fm_apex(m, k);
                if trajectory {
                    self.fm_trajectory(m, k, &apex, &mut samples);
                }
                apex
            }
            (Model::Curve, false) => self.run(&self.env(k), m, &mut ())?,
            (Model::Curve, true) => self.run(&self.env(k), m, &mut samples)?,
            (Model::Atmosphere, false) => self.run(&self.env_generic::<true>(k), m, &mut ())?,
            (Model::Atmosphere, true) => self.run(&self.env_generic::<true>(k), m, &mut samples)?,
        };
        let flies = apex.status == FlightStatus::Apex;
        let ideal_delay_s = if flies { apex.t_s - apex.t_b } else { 0.0 };
        let nearest_delay_s = if flies {
            self.delays.nearest(ideal_delay_s)
        } else {
            None
        };
        let mut warnings = Vec::new();
        if apex.thrust_to_weight < MIN_THRUST_TO_WEIGHT {
            warnings.push(FlightWarning::LowThrustToWeight {
                ratio: apex.thrust_to_weight,
            });
        }
        if self.drag_shape.is_none() && apex.max_mach > MAX_CREDIBLE_MACH {
            warnings.push(FlightWarning::HighMachConstantDrag {
                mach: apex.max_mach,
            });
        }
        Ok(Flight {
            apex,
            liftoff_mass_kg: m,
            k_site_kg_m: k,
            ideal_delay_s,
            nearest_delay_s,
            delay_error_s: nearest_delay_s.map(|d| d - ideal_delay_s),
            warnings,
            trajectory: samples,
        })
    }

    fn thrust_to_weight(&self, m: f64) -> f64 {
        self.average_thrust_n / (m * self.gravity.at(self.site_altitude_m))
    }

    fn fm_apex(&self, m: f64, k: f64) -> Apex {
        let g = self.gravity.g0_m_s2;
        let ttw = self.thrust_to_weight(m);
        match closed_form::fm_flight(
            m,
            self.propellant_mass_kg,
            self.total_impulse_ns,
            self.burn_time_s,
            k,
            g,
        ) {
            None => Apex::grounded(FlightStatus::NoLiftoff, self.burn_time_s, ttw),
            Some((v_b, h_b, t_s, h_s)) => Apex {
                status: FlightStatus::Apex,
                t_0: 0.0,
                t_b: self.burn_time_s,
                h_b,
                v_b,
                t_s,
                h_s,
                max_velocity_m_s: v_b,
                max_mach: v_b / self.site_speed_of_sound_m_s,
                thrust_to_weight: ttw,
            },
        }
    }

    /// Samples of the `fm` closed-form trajectory: 50 points per phase.
    fn fm_trajectory(&self, m: f64, k: f64, apex: &Apex, out: &mut Vec<Sample>) {
        let g = self.gravity.g0_m_s2;
        let m_star = m - 0.5 * self.propellant_mass_kg;
        let m0 = m - self.propellant_mass_kg;
        let inv_a = 1.0 / self.site_speed_of_sound_m_s;
        if apex.status != FlightStatus::Apex {
            return;
        }
        let f = self.average_thrust_n;
        for i in 0..=50 {
            let t = self.burn_time_s * f64::from(i) / 50.0;
            let (v, h) = closed_form::burn(f, m_star, k, g, t).unwrap_or((0.0, 0.0));
            out.push(Sample {
                t_s: t,
                h_m: h,
                v_m_s: v,
                a_m_s2: (f - 0.5 * k * v * v) / m_star - g,
                mass_kg: m_star,
                mach: v * inv_a,
            });
        }
        let coast = apex.t_s - apex.t_b;
        for i in 1..=50 {
            let tau = coast * f64::from(i) / 50.0;
            let (v, dh) = closed_form::coast_state(apex.v_b, m0, k, g, tau);
            out.push(Sample {
                t_s: apex.t_b + tau,
                h_m: apex.h_b + dh,
                v_m_s: v,
                a_m_s2: -0.5 * k * v * v / m0 - g,
                mass_kg: m0,
                mach: v * inv_a,
            });
        }
    }

    /// Liftoff: the segment and the time into it where thrust first exceeds weight.
    ///
    /// On a linear segment `F - m g = a tau^2 + b tau + c` exactly (the mass is quadratic).
    fn liftoff(&self, m: f64, g_pad: f64) -> Option<(usize, f64)> {
        let cm = self.mass_per_impulse;
        for (j, s) in self.segments.iter().enumerate() {
            let c = s.f0 - g_pad * (m - cm * s.i0);
            if c > 0.0 {
                return Some((j, 0.0));
            }
            let a = 0.5 * g_pad * cm * s.slope;
            let b = s.slope + g_pad * cm * s.f0;
            if let Some(tau) = first_upward_root(a, b, c, s.dt) {
                return Some((j, tau));
            }
        }
        None
    }

    /// The fixed-step flight: liftoff, burn, Newton apex search.
    fn run<const ATM: bool, R: Recorder>(
        &self,
        env: &Env<'_, ATM>,
        m: f64,
        rec: &mut R,
    ) -> Result<Apex> {
        let ttw = self.thrust_to_weight(m);
        let g_pad = env.gravity(0.0);
        let Some((j0, tau0)) = self.liftoff(m, g_pad) else {
            if R::ON {
                self.pad_samples(m, self.burn_time_s, rec);
            }
            return Ok(Apex::grounded(
                FlightStatus::NoLiftoff,
                self.burn_time_s,
                ttw,
            ));
        };
        let t_0 = self.segments[j0].t0 + tau0;
        if R::ON {
            self.pad_samples(m, t_0, rec);
        }
        let b = self.burn(env, m, j0, tau0, rec)?;
        let mut apex = self.apex_at_burnout(t_0, ttw, &b);
        if b.status != FlightStatus::Apex {
            return Ok(apex);
        }
        let m0 = m - self.propellant_mass_kg;
        let (t_s, h_s, t_fine) = self.apex_search(env, m0, b.h, b.v)?;
        if R::ON {
            self.coast_samples(env, m0, (b.h, b.v), (t_fine, t_s, h_s), rec)?;
        }
        apex.t_s = t_s;
        apex.h_s = h_s;
        Ok(apex)
    }

    /// The apex record at burnout (`t_s`, `h_s`: the highest node so far).
    fn apex_at_burnout(&self, t_0: f64, thrust_to_weight: f64, b: &Burnout) -> Apex {
        Apex {
            status: b.status,
            t_0,
            t_b: self.burn_time_s,
            h_b: b.h,
            v_b: b.v,
            t_s: b.max.t_max_h,
            h_s: b.max.max_h,
            max_velocity_m_s: b.max.max_v,
            max_mach: b.max.max_mach,
            thrust_to_weight,
        }
    }

    /// Samples of the rocket resting on the pad from ignition to `t_end`.
    fn pad_samples<R: Recorder>(&self, m: f64, t_end: f64, rec: &mut R) {
        let mut push = |t: f64| {
            rec.push(Sample {
                t_s: t,
                h_m: 0.0,
                v_m_s: 0.0,
                a_m_s2: 0.0,
                mass_kg: m - self.mass_per_impulse * self.impulse_at(t),
                mach: 0.0,
            });
        };
        push(0.0);
        if t_end > 0.0 {
            push(t_end);
        }
    }

    fn impulse_at(&self, t: f64) -> f64 {
        let j = self
            .segments
            .partition_point(|s| s.t0 <= t)
            .saturating_sub(1);
        match self.segments.get(j) {
            Some(s) => s.thrust_impulse((t - s.t0).clamp(0.0, s.dt)).1,
            None => 0.0,
        }
    }

    /// The step length of the burn after segment `j` (whose steps are `dt` long): that of
    /// segment `j + 1`, or `dt` after the last one (the coast then starts afresh).
    #[inline(always)]
    fn first_step_after(&self, j: usize, dt: f64) -> f64 {
        self.segments
            .get(j + 1)
            .map_or(dt, |s| s.dt / f64::from(s.steps))
    }

    /// The burn's steps for liftoff mass `m` from liftoff (segment `j0`, `tau0` into it), shared
    /// by [`Self::burn`] and [`Self::burn_lanes`]: `steps` equal steps per segment (on the
    /// first, over the part after liftoff), the last ending exactly at the segment's end.
    #[inline(always)]
    fn burn_steps(&self, m: f64, j0: usize, tau0: f64) -> BurnSteps<'_> {
        let mut steps = BurnSteps {
            model: self,
            m,
            j: j0,
            k: 0,
            n: 0,
            start: tau0,
            dt: 0.0,
            dt_after: 0.0,
            at_start: (0.0, 0.0),
        };
        steps.enter(j0, tau0);
        steps
    }

    /// `(F/m, 1/m)` at `tau` into segment `s` for liftoff mass `m`.
    #[inline(always)]
    fn mass_at(&self, m: f64, s: &Segment, tau: f64) -> (f64, f64) {
        let (f, i) = s.thrust_impulse(tau);
        let inv_m = 1.0 / (m - self.mass_per_impulse * i);
        (f * inv_m, inv_m)
    }

    /// The checks after one burn step that ended at `(h, v)` at time `t` (the step began at
    /// `t_begin`): an error, the end of the flight (sinking), or `None` to go on; updates the
    /// maxima. Shared by [`Self::burn`] and [`Self::burn_lanes`] so both decide alike.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn burn_check<const ATM: bool>(
        &self,
        env: &Env<'_, ATM>,
        max: &mut BurnMax,
        (h, v): (f64, f64),
        (t_begin, t): (f64, f64),
        dt: f64,
        im_e: f64,
    ) -> Option<Result<Burnout>> {
        if !(h.is_finite() && v.is_finite()) {
            return Some(Err(Error::Diverged {
                phase: "burn",
                time_s: t_begin,
            }));
        }
        let drag_rate = 2.0 * env.k_half * v.abs() * im_e * dt;
        if drag_rate > MAX_DRAG_RATE {
            return Some(Err(Error::TooStiff {
                phase: "burn",
                time_s: t,
                stiffness: drag_rate,
                limit: MAX_DRAG_RATE,
            }));
        }
        if h < 0.0 {
            return Some(Ok(Burnout {
                status: FlightStatus::SinksBeforeBurnout,
                h: 0.0,
                v: 0.0,
                max: max.settled(env),
            }));
        }
        if h > max.max_h {
            max.max_h = h;
            max.t_max_h = t;
        }
        if v > max.max_v {
            max.max_v = v;
        }
        // Mach only where it can beat the maximum so far (a >= min_speed_of_sound), and lazily:
        // a candidate replaces the pending one unevaluated if it is at least as fast and as high
        // below the tropopause (the speed of sound falls with height there; constant in the
        // curve model), which holds at nearly every step while the rocket accelerates.
        if v > max.max_mach * self.min_speed_of_sound_m_s {
            let (h_p, v_p) = max.pending;
            let dominates = v >= v_p && h >= h_p && (!ATM || h <= self.tropopause_h_m);
            if !dominates {
                max.max_mach = max.max_mach.max(env.mach(h_p, v_p));
            }
            max.pending = (h, v);
        }
        None
    }

    /// RK4 over the burn from liftoff (segment `j0`, `tau0` into it) to burnout.
    fn burn<const ATM: bool, R: Recorder>(
        &self,
        env: &Env<'_, ATM>,
        m: f64,
        j0: usize,
        tau0: f64,
        rec: &mut R,
    ) -> Result<Burnout> {
        let (mut h, mut v) = (0.0_f64, 0.0_f64);
        let mut max = BurnMax::default();
        // At rest on the pad: every stage of the first step is at the ground.
        let mut air = LaneAir::new(std::array::from_ref(env), &[0.0], &[0.0], &[0.0]);
        for step in self.burn_steps(m, j0, tau0) {
            let [start, mid, (f_e, im_e)] = step.stages;
            let dts = (step.dt, step.dt_next);
            (h, v) = env.step((h, v), dts, &mut air, start, mid, (f_e, im_e));
            let times = (step.t_begin, step.t_end);
            if let Some(end) = self.burn_check(env, &mut max, (h, v), times, step.dt, im_e) {
                return end;
            }
            if R::ON {
                rec.push(Sample {
                    t_s: step.t_end,
                    h_m: h,
                    v_m_s: v,
                    a_m_s2: env.accel(h, v, f_e, im_e),
                    mass_kg: 1.0 / im_e,
                    mach: env.mach(h, v),
                });
            }
        }
        Ok(Burnout::at_end(h, v, max.settled(env)))
    }

    /// Samples of the coast: the nodes of the last RK4 coast (ending at `t_fine`; none if the
    /// coast was exact) or, for an exact coast, 80 points of the closed form; those up to the
    /// apex, then the apex `(t_s, h_s)` itself.
    fn coast_samples<const ATM: bool, R: Recorder>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        (h_b, v_b): (f64, f64),
        (t_fine, t_s, h_s): (f64, f64, f64),
        rec: &mut R,
    ) -> Result<()> {
        let inv_m = 1.0 / m0;
        let mut nodes: Vec<Sample> = Vec::new();
        if Self::exact_coast(env) {
            let (g, kd) = env.air(h_b, v_b);
            for i in 1..80 {
                let tau = (t_s - self.burn_time_s) * f64::from(i) / 80.0;
                let (v, dh) = closed_form::coast_state(v_b, m0, 2.0 * kd, g, tau);
                let h = h_b + dh;
                nodes.push(Sample {
                    t_s: self.burn_time_s + tau,
                    h_m: h,
                    v_m_s: v,
                    a_m_s2: env.accel(h, v, 0.0, inv_m),
                    mass_kg: m0,
                    mach: env.mach(h, v),
                });
            }
        } else {
            self.coast_to(env, m0, (h_b, v_b), t_fine, self.steps.coast, &mut nodes)?;
        }
        for s in nodes.into_iter().take_while(|s| s.t_s < t_s) {
            rec.push(s);
        }
        rec.push(Sample {
            t_s,
            h_m: h_s,
            v_m_s: 0.0,
            a_m_s2: env.accel(h_s, 0.0, 0.0, inv_m),
            mass_kg: m0,
            mach: 0.0,
        });
        Ok(())
    }

    /// RK4 over the coast from burnout `(h_b, v_b)` to time `t_end` in exactly `n` steps.
    #[allow(clippy::too_many_arguments)]
    fn coast_to<const ATM: bool, R: Recorder>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        (h_b, v_b): (f64, f64),
        t_end: f64,
        n: u32,
        rec: &mut R,
    ) -> Result<(f64, f64)> {
        let mesh = CoastMesh::new(t_end - self.burn_time_s, n);
        let inv_m = 1.0 / m0;

        let coast = (0.0, inv_m);
        let (mut h, mut v) = (h_b, v_b);
        let mut air = LaneAir::new(std::array::from_ref(env), &[h], &[v], &[mesh.dt(0)]);
        let mut layer = [self.layer_of(h)];
        for k in 0..n {
            let dts = (mesh.dt(k), mesh.dt(k + 1));
            if env.linearised_air() {
                let (mut hs, mut vs) = ([h], [v]);
                let envs = std::array::from_ref(env);
                let lanes = (&mut hs, &mut vs);
                self.coast_step(
                    envs,
                    &mut air,
                    lanes,
                    (&[dts.0], &[dts.1]),
                    coast,
                    &mut layer,
                );
                (h, v) = (hs[0], vs[0]);
            } else {
                (h, v) = env.step((h, v), dts, &mut air, coast, coast, coast);
            }
            if R::ON {
                rec.push(Sample {
                    t_s: self.burn_time_s + mesh.elapsed(k + 1),
                    h_m: h,
                    v_m_s: v,
                    a_m_s2: env.accel(h, v, 0.0, inv_m),
                    mass_kg: m0,
                    mach: env.mach(h, v),
                });
            }
        }
        self.coast_end(h, v)
    }

    /// The layer bracket `(below, above)` of height `h`: the nearest boundaries below and
    /// above it (infinite past the last), see [`Self::coast_step`].
    fn layer_of(&self, h: f64) -> (f64, f64) {
        let b = &self.layer_boundaries_h_m;
        let i = b.partition_point(|&x| x <= h);
        (
            i.checked_sub(1).map_or(f64::NEG_INFINITY, |j| b[j]),
            b.get(i).copied().unwrap_or(f64::INFINITY),
        )
    }

    /// One linearised-air coast step of `N` lanes (`N = 1`: a single flight), as
    /// [`LaneAir::step`], except that a lane whose step crossed a layer boundary of the
    /// atmosphere takes it again as two exact-air steps, split where it reaches the boundary
    /// (the check after the step costs two comparisons; the redo is rare).
    ///
    /// The density's slope jumps at a boundary (the lapse rate changes), and an RK4 step across
    /// the jump loses its order, by an amount that depends on where in the step the jump falls:
    /// a light rocket on the Cesaroni N1975 (Mach 3, apex 18.8 km) missed the reference by
    /// 4.7e-6, 2.3e-6, 6.2e-6, 5.1e-7, 4.5e-7, 8.1e-8 and 1.5e-7 with 28, 40, 56, 80, 112, 160
    /// and 224 coast steps. Split, it converges at fourth order: 1.5e-5, 3.4e-6, 8.5e-7,
    /// 2.0e-7, 6.2e-8, 2.6e-8, 1.7e-8. The split time comes from the quadratic
    /// `h + v t + a t^2 / 2`, and the jump then falls within the quadratic's miss of a node,
    /// where its effect is third order in the miss. The lane's air for the next step is looked
    /// up afresh (exact at the next step's Euler-predicted stage heights). `layer` carries each
    /// lane's bracket ([`Self::layer_of`]).
    #[inline(always)]
    fn coast_step<const ATM: bool, const N: usize>(
        &self,
        envs: &[Env<'_, ATM>; N],
        air: &mut LaneAir<N>,
        (h, v): (&mut [f64; N], &mut [f64; N]),
        (dt, dt_next): (&[f64; N], &[f64; N]),
        coast: (f64, f64),
        layer: &mut [(f64, f64); N],
    ) {
        let (h0, v0) = (*h, *v);
        air.step(envs, (h, v), (dt, dt_next), [coast; 3]);
        if !ATM {
            return;
        }
        for l in 0..N {
            let (below, above) = layer[l];
            if h[l] < above && h[l] >= below {
                continue;
            }
            // Crossed in this step (or already passed by a hair in the last one): where the
            // quadratic reaches the boundary, rising or falling.
            let env = &envs[l];
            let (h0, v0, dt) = (h0[l], v0[l], dt[l]);
            let b = if h[l] >= above { above } else { below };
            let a = acceleration(env.air(h0, v0), coast, v0);
            let t = first_upward_root(0.5 * a, v0, h0 - b, dt)
                .or_else(|| first_upward_root(-0.5 * a, -v0, b - h0, dt));
            if let Some(t) = t.filter(|&t| t > 0.0 && t < dt) {
                let hv = env.step_exact((h0, v0), t, coast, coast, coast);
                (h[l], v[l]) = env.step_exact(hv, dt - t, coast, coast, coast);
                let envs = std::array::from_ref(env);
                let fresh = LaneAir::new(envs, &[h[l]], &[v[l]], &[dt_next[l]]);
                air.set_lane_from(l, &fresh, 0);
            }
            layer[l] = self.layer_of(h[l]);
        }
    }

    /// The end of a coast integration, or the error if it diverged.
    fn coast_end(&self, h: f64, v: f64) -> Result<(f64, f64)> {
        if h.is_finite() && v.is_finite() {
            Ok((h, v))
        } else {
            Err(Error::Diverged {
                phase: "coast",
                time_s: self.burn_time_s,
            })
        }
    }

    /// The rest of the coast from `(h, v)` to the apex, `(t_S - t, h_S - h)` (negative time if
    /// the apex was passed, `v < 0`), by the closed form of a coast at constant drag and
    /// gravity, both taken halfway up the remaining arc; `None` if falling at or above the
    /// terminal speed. Exact in the `curve` model with constant gravity and `c_w`. Elsewhere
    /// its error is second order in the arc: the density's and gravity's change over the arc
    /// is linear to first order and the midpoint cancels that (see [`Self::fine_next`]).
    #[inline(always)]
    fn local_coast<const ATM: bool>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        h: f64,
        v: f64,
    ) -> Option<(f64, f64)> {
        let arc = |h_air: f64| {
            let (g, kd) = env.air(h_air, 0.5 * v);
            let k = 2.0 * kd;
            if v >= 0.0 {
                Some(closed_form::coast(v, m0, k, g))
            } else {
                closed_form::fall_since_apex(-v, m0, k, g).map(|(dt, dh)| (-dt, dh))
            }
        };
        let first = arc(h)?;
        if env.constant_air() {
            return Some(first);
        }
        arc(h + 0.5 * first.1)
    }

    /// Whether the coast needs no integration: constant air and gravity, no drag shape, where
    /// [`Self::local_coast`] from burnout is the exact solution.
    fn exact_coast<const ATM: bool>(env: &Env<'_, ATM>) -> bool {
        env.constant_air()
    }

    /// The first estimate of the apex time: [`Self::local_coast`] from burnout.
    fn coast_start<const ATM: bool>(&self, env: &Env<'_, ATM>, m0: f64, h_b: f64, v_b: f64) -> f64 {
        let d = self
            .local_coast(env, m0, h_b, v_b)
            .map_or_else(|| v_b / env.gravity(h_b), |c| c.0);
        self.burn_time_s + d
    }

    /// The next coast end time `t_end + d`, kept after burnout.
    #[inline(always)]
    fn next_end(&self, t_end: f64, d: f64) -> f64 {
        let t_b = self.burn_time_s;
        let next = t_end + d;
        if next.is_nan() || next <= t_b {
            t_b + 0.5 * (t_end - t_b)
        } else {
            next
        }
    }

    /// One fine pass of the apex search ended at `(h, v)` at `t_end`: done once the rest of
    /// the coast to the apex is short enough for [`Self::local_coast`], else the next end
    /// time; `last` keeps the last correction for the error message.
    ///
    /// The result is the RK4 coast to `t_end` continued by the closed form, not a fixed point
    /// `t_end = t_S`: the step size then differs by `|d| / T` (`T` the coast) from the one
    /// ending at the apex, which changes the RK4 error `E` by about `4 E |d| / T`, a small
    /// fraction of the error itself. The closed form's own error is second order in the arc
    /// height `dh`: about `|d| y^2 (dh / H_rho)^2 + |d| (dh / R)^2`, `y^2` the drag-to-weight
    /// ratio of the arc, below 1e-12 s for the accepted `|d| <= 3 %` of the coast.
    #[inline(always)]
    fn fine_next<const ATM: bool>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        v_b: f64,
        t_end: f64,
        (h, v): (f64, f64),
        last: &mut f64,
    ) -> FineStep {
        let t_b = self.burn_time_s;
        let local = self.local_coast(env, m0, h, v);
        let d = local.map_or_else(|| v / env.gravity(h), |c| c.0);
        *last = d;
        if let Some((d, dh)) = local
            && (d.abs() < APEX_TOL_S || d.abs() <= ACCEPT_SHARE * (t_end - t_b))
        {
            // The drag rate of step k is `K v_k dt_k / m`: the speed only falls and the steps
            // grow (at most 3x, see `CoastMesh`), so a later step can exceed the first only
            // where the drag barely slows the rocket over the first steps, that is where the
            // first rate is below about 1/28 and every rate below 0.11; wherever the bound
            // matters, the first step has the largest rate (checked on the last pass only).
            let dt = CoastMesh::new(t_end - t_b, self.steps.coast).dt(0);
            let drag_rate = 2.0 * env.k_half * v_b.abs() * dt / m0;
            if drag_rate > MAX_DRAG_RATE {
                return FineStep::Done(Err(Error::TooStiff {
                    phase: "coast",
                    time_s: t_b,
                    stiffness: drag_rate,
                    limit: MAX_DRAG_RATE,
                }));
            }
            return FineStep::Done(Ok((t_end + d, h + dh, t_end)));
        }
        FineStep::Again(self.next_end(t_end, d))
    }

    /// The apex `(t_S, h_S)` and the end time of the last integrated coast (`t_B` if none):
    /// the closed form where exact, else RK4 coasts from the closed-form estimate, each
    /// continued by [`Self::local_coast`], until the rest is short (see [`Self::fine_next`]).
    fn apex_search<const ATM: bool>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        h_b: f64,
        v_b: f64,
    ) -> Result<(f64, f64, f64)> {
        if Self::exact_coast(env) {
            return self.exact_apex(env, m0, h_b, v_b);
        }
        let mut t_end = self.coast_start(env, m0, h_b, v_b);
        let mut last = f64::INFINITY;
        for _ in 0..MAX_NEWTON {
            let hv = self.coast_to(env, m0, (h_b, v_b), t_end, self.steps.coast, &mut ())?;
            match self.fine_next(env, m0, v_b, t_end, hv, &mut last) {
                FineStep::Again(next) => t_end = next,
                FineStep::Done(result) => return result,
            }
        }
        Err(Error::ApexNotConverged {
            iterations: MAX_NEWTON,
            last_step_s: last,
        })
    }

    /// The exact apex of [`Self::exact_coast`] (burnout has `v_b > 0`).
    fn exact_apex<const ATM: bool>(
        &self,
        env: &Env<'_, ATM>,
        m0: f64,
        h_b: f64,
        v_b: f64,
    ) -> Result<(f64, f64, f64)> {
        match self.local_coast(env, m0, h_b, v_b) {
            Some((dt, dh)) if dt.is_finite() && dh.is_finite() => {
                Ok((self.burn_time_s + dt, h_b + dh, self.burn_time_s))
            }
            _ => Err(Error::Diverged {
                phase: "coast",
                time_s: self.burn_time_s,
            }),
        }
    }

    /// The apexes of `N` rockets of the same liftoff mass `m` and site drag parameters `ks`,
    /// integrated in lockstep: the same liftoff, steps and thrust per mass for all, each lane
    /// with its own drag, coast step and Newton iterations. The RK4 chain of one flight is
    /// latency-bound; `N` independent chains interleave and fill the pipeline. Every lane is
    /// bit-identical to [`FlightModel::apex`] for its `(m, K)` (the same operations in the same
    /// order); a drag shape or the `fm` model fall back to one [`FlightModel::apex`] per lane.
    ///
    /// # Errors
    /// Per lane, as [`FlightModel::apex`].
    pub fn apex_lanes<const N: usize>(
        &self,
        liftoff_mass_kg: f64,
        ks: [f64; N],
    ) -> [Result<Apex>; N] {
        let m = liftoff_mass_kg;
        let lockstep = self.drag_shape.is_none()
            && self.model != Model::Fm
            && self.check_mass(m).is_ok()
            && ks.iter().all(|&k| check_k(k).is_ok());
        match (lockstep, self.model) {
            (true, Model::Curve) => {
                let envs = std::array::from_fn(|l| self.env_generic::<false>(ks[l]));
                self.run_lanes(&envs, m)
            }
            (true, Model::Atmosphere) => {
                let envs = std::array::from_fn(|l| self.env_generic::<true>(ks[l]));
                self.run_lanes(&envs, m)
            }
            _ => std::array::from_fn(|l| self.apex(m, ks[l])),
        }
    }

    /// [`Self::run`] for `N` lanes of the same mass (no trajectory).
    fn run_lanes<const ATM: bool, const N: usize>(
        &self,
        envs: &[Env<'_, ATM>; N],
        m: f64,
    ) -> [Result<Apex>; N] {
        let ttw = self.thrust_to_weight(m);
        // Liftoff depends on the mass and the pad gravity only: the same for every lane.
        let g_pad = envs[0].gravity(0.0);
        let Some((j0, tau0)) = self.liftoff(m, g_pad) else {
            return std::array::from_fn(|_| {
                Ok(Apex::grounded(
                    FlightStatus::NoLiftoff,
                    self.burn_time_s,
                    ttw,
                ))
            });
        };
        let t_0 = self.segments[j0].t0 + tau0;
        let burns = if envs[0].linearised_air() {
            self.burn_lanes::<ATM, N, true>(envs, m, j0, tau0)
        } else {
            self.burn_lanes::<ATM, N, false>(envs, m, j0, tau0)
        };
        let m0 = m - self.propellant_mass_kg;
        let flying: [bool; N] =
            std::array::from_fn(|l| matches!(&burns[l], Ok(b) if b.status == FlightStatus::Apex));
        let hb: [f64; N] = std::array::from_fn(|l| burns[l].as_ref().map_or(0.0, |b| b.h));
        let vb: [f64; N] = std::array::from_fn(|l| burns[l].as_ref().map_or(0.0, |b| b.v));
        let mut searches = self.apex_search_lanes(envs, m0, &hb, &vb, flying);
        let mut out: [Result<Apex>; N] =
            std::array::from_fn(|_| Ok(Apex::grounded(FlightStatus::NoLiftoff, 0.0, 0.0)));
        for (l, (burn, o)) in burns.into_iter().zip(out.iter_mut()).enumerate() {
            *o = burn.and_then(|b| {
                let mut apex = self.apex_at_burnout(t_0, ttw, &b);
                if flying[l] {
                    let (t_s, h_s, _) = std::mem::replace(&mut searches[l], Ok((0.0, 0.0, 0.0)))?;
                    apex.t_s = t_s;
                    apex.h_s = h_s;
                }
                Ok(apex)
            });
        }
        out
    }

    /// [`Self::burn`] for `N` lanes of the same mass: the thrust per mass is shared.
    /// `LINEARISED`: [`Env::linearised_air`] (a constant, so each loop is compiled for one
    /// kind of step).
    fn burn_lanes<const ATM: bool, const N: usize, const LINEARISED: bool>(
        &self,
        envs: &[Env<'_, ATM>; N],
        m: f64,
        j0: usize,
        tau0: f64,
    ) -> [Result<Burnout>; N] {
        let mut h = [0.0_f64; N];
        let mut v = [0.0_f64; N];
        let mut max = [BurnMax::default(); N];
        let pad = LaneAir::new(envs, &h, &v, &[0.0; N]);
        let mut air = pad;
        let mut ended: [Option<Result<Burnout>>; N] = std::array::from_fn(|_| None);
        let mut running = N;
        for step in self.burn_steps(m, j0, tau0) {
            let (dt, im_e) = (step.dt, step.stages[2].1);
            if LINEARISED {
                let dts = (&[dt; N], &[step.dt_next; N]);
                air.step(envs, (&mut h, &mut v), dts, step.stages);
            } else {
                for l in 0..N {
                    if ended[l].is_none() {
                        let [a, b, c] = step.stages;
                        (h[l], v[l]) = envs[l].step_constant_air((h[l], v[l]), dt, a, b, c);
                    }
                }
            }
            for l in 0..N {
                if ended[l].is_none() {
                    let check = (step.t_begin, step.t_end);
                    if let Some(end) =
                        self.burn_check(&envs[l], &mut max[l], (h[l], v[l]), check, dt, im_e)
                    {
                        ended[l] = Some(end);
                        running -= 1;
                    }
                }
                // Ended lanes are parked on the pad, air included: their values are not used,
                // and garbage (NaN after a divergence, or an unstable stiff lane) would take
                // the slow path of every lookup.
                if LINEARISED && ended[l].is_some() {
                    (h[l], v[l]) = (0.0, 0.0);
                    air.set_lane(l, &pad);
                }
            }
            if running == 0 {
                break;
            }
        }
        std::array::from_fn(|l| {
            ended[l]
                .take()
                .unwrap_or_else(|| Ok(Burnout::at_end(h[l], v[l], max[l].settled(&envs[l]))))
        })
    }

    /// `N` coasts in lockstep over `n` steps each, as structure-of-arrays steps
    /// ([`LaneAir::step`]); lanes not `active` rest at `(0, 0)` with steps of zero length. Only
    /// for linearised air: a coast in constant air is exact and never integrated
    /// ([`Self::exact_coast`]), and lanes have no drag shape.
    #[allow(clippy::too_many_arguments)]
    fn coast_lanes<const ATM: bool, const N: usize>(
        &self,
        envs: &[Env<'_, ATM>; N],
        m0: f64,
        (hb, vb): (&[f64; N], &[f64; N]),
        t_end: &[f64; N],
        n: u32,
        active: &[bool; N],
    ) -> [Result<(f64, f64)>; N] {
        debug_assert!(envs.iter().all(Env::linearised_air));
        let mesh: [CoastMesh; N] = std::array::from_fn(|l| {
            if active[l] {
                CoastMesh::new(t_end[l] - self.burn_time_s, n)
            } else {
                CoastMesh {
                    first: 0.0,
                    growth: 0.0,
                }
            }
        });
        let coast = (0.0, 1.0 / m0);
        let mut h: [f64; N] = std::array::from_fn(|l| if active[l] { hb[l] } else { 0.0 });
        let mut v: [f64; N] = std::array::from_fn(|l| if active[l] { vb[l] } else { 0.0 });
        let mut air = LaneAir::new(envs, &h, &v, &std::array::from_fn(|l| mesh[l].dt(0)));
        let mut layer = h.map(|h| self.layer_of(h));
        for k in 0..n {
            let dt = std::array::from_fn(|l| mesh[l].dt(k));
            let dt_next = std::array::from_fn(|l| mesh[l].dt(k + 1));
            self.coast_step(
                envs,
                &mut air,
                (&mut h, &mut v),
                (&dt, &dt_next),
                coast,
                &mut layer,
            );
        }
        std::array::from_fn(|l| self.coast_end(h[l], v[l]))
    }

    /// [`Self::apex_search`] for `N` lanes; lanes not `flying` are left alone (their result
    /// is meaningless).
    fn apex_search_lanes<const ATM: bool, const N: usize>(
        &self,
        envs: &[Env<'_, ATM>; N],
        m0: f64,
        hb: &[f64; N],
        vb: &[f64; N],
        flying: [bool; N],
    ) -> [Result<(f64, f64, f64)>; N] {
        let mut done: [Option<Result<(f64, f64, f64)>>; N] = std::array::from_fn(|l| {
            if flying[l] {
                None
            } else {
                Some(Ok((0.0, 0.0, 0.0)))
            }
        });
        if Self::exact_coast(&envs[0]) {
            return std::array::from_fn(|l| {
                if flying[l] {
                    self.exact_apex(&envs[l], m0, hb[l], vb[l])
                } else {
                    Ok((0.0, 0.0, 0.0))
                }
            });
        }
        let mut t_end: [f64; N] = std::array::from_fn(|l| {
            if flying[l] {
                self.coast_start(&envs[l], m0, hb[l], vb[l])
            } else {
                0.0
            }
        });
        let mut last = [f64::INFINITY; N];
        for _ in 0..MAX_NEWTON {
            let active: [bool; N] = std::array::from_fn(|l| done[l].is_none());
            if !active.contains(&true) {
                break;
            }
            let ends = self.coast_lanes(envs, m0, (hb, vb), &t_end, self.steps.coast, &active);
            for (l, end) in ends.into_iter().enumerate() {
                if !active[l] {
                    continue;
                }
                match end {
                    Err(e) => done[l] = Some(Err(e)),
                    Ok(hv) => match self.fine_next(&envs[l], m0, vb[l], t_end[l], hv, &mut last[l])
                    {
                        FineStep::Again(next) => t_end[l] = next,
                        FineStep::Done(result) => done[l] = Some(result),
                    },
                }
            }
        }
        std::array::from_fn(|l| {
            done[l].take().unwrap_or(Err(Error::ApexNotConverged {
                iterations: MAX_NEWTON,
                last_step_s: last[l],
            }))
        })
    }
}

fn check_k(k: f64) -> Result<f64> {
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(Error::OutOfRange {
            name: "K",
            value: k,
            allowed: "finite and >= 0 kg/m",
        })
    }
}

/// One rocket on one motor at one site: [`FlightModel::new`] then [`FlightModel::simulate`].
///
/// # Errors
/// As [`FlightModel::new`] and [`FlightModel::simulate`].
pub fn simulate(
    motor: &Motor,
    rocket: &Rocket,
    site: &LaunchSite,
    config: &FlightConfig,
    trajectory: bool,
) -> Result<Flight> {
    FlightModel::new(motor, site, config)?.simulate(rocket, trajectory)
}
