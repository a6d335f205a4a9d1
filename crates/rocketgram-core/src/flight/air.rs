//! The air and gravity a rocket flies through: gravity `g(h)` and the drag factor `kd(h, v)`
//! (drag force `kd v|v|`, so `kd = K rho(h) / (2 rho(site)) f(M)`), exact or linearised about a
//! height for the RK4 stages.

use crate::atmosphere::{DensityTable, EARTH_RADIUS_US76_M};
use crate::flight::inputs::DragShape;

/// Gravity and drag of one rocket (one `K`) at one site. `STANDARD_AIR`: the density follows
/// the tabulated U.S. Standard Atmosphere 1976 (the `atmosphere` model); otherwise it is the
/// site's everywhere. A compile-time flag, so each model's integrator is compiled without the
/// other's branches.
pub(super) struct Environment<'a, const STANDARD_AIR: bool> {
    /// `K / 2`: the drag factor in constant air without a drag shape, kg/m.
    pub(super) drag_factor: f64,
    /// `K / (2 rho(site))`: multiplies the tabulated density in the standard atmosphere.
    pub(super) drag_factor_per_density: f64,
    /// Site altitude above sea level, m.
    pub(super) z_site: f64,
    pub(super) g0: f64,
    pub(super) inverse_square: bool,
    pub(super) table: &'a DensityTable,
    /// `1 / a(site)`, s/m.
    pub(super) inv_speed_of_sound_site: f64,
    pub(super) shape: Option<&'a DragShape>,
}

/// How the RK4 stages of an [`Environment`] evaluate the air, decided once per rocket.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum StageAir {
    /// Constant air and gravity, no drag shape: nothing depends on the height (and the coast
    /// has a closed form, [`Environment::constant_air`]).
    Constant,
    /// No drag shape, and a tabulated atmosphere or inverse-square gravity: gravity and density
    /// linearised about predicted stage heights ([`super::rk4::StepAir::step`]).
    Linearised,
    /// A drag shape: every stage evaluated exactly ([`Environment::step_exact`]).
    Exact,
}

/// Gravity and the drag factor linearised about a height `h`: `g + dg (x - h)` and
/// `kd + dkd (x - h)` at height `x` (see [`super::rk4::StepAir::step`]).
#[derive(Clone, Copy)]
pub(super) struct LinearAir {
    pub(super) h: f64,
    pub(super) g: f64,
    pub(super) dg: f64,
    pub(super) kd: f64,
    pub(super) dkd: f64,
}

impl<const STANDARD_AIR: bool> Environment<'_, STANDARD_AIR> {
    /// Gravity (m/s^2) and the drag factor `kd` (kg/m) at height `h` above the site and
    /// velocity `v`.
    #[inline(always)]
    pub(super) fn air(&self, h: f64, v: f64) -> (f64, f64) {
        let z = self.z_site + h;
        let g = if self.inverse_square {
            self.inverse_square_gravity(z).0
        } else {
            self.g0
        };
        if STANDARD_AIR {
            let mut kd = self.drag_factor_per_density * self.table.density(z);
            if let Some(s) = self.shape {
                kd *= s.factor_at(v.abs() / self.table.speed_of_sound(z));
            }
            (g, kd)
        } else {
            let mut kd = self.drag_factor;
            if let Some(s) = self.shape {
                kd *= s.factor_at(v.abs() * self.inv_speed_of_sound_site);
            }
            (g, kd)
        }
    }

    /// How the stages evaluate this air.
    #[inline(always)]
    pub(super) fn stage_air(&self) -> StageAir {
        if self.shape.is_some() {
            StageAir::Exact
        } else if STANDARD_AIR || self.inverse_square {
            StageAir::Linearised
        } else {
            StageAir::Constant
        }
    }

    /// Whether air and gravity are constant and there is no drag shape: the coast then has a
    /// closed form and is never integrated ([`super::drive`]).
    #[inline(always)]
    pub(super) fn constant_air(&self) -> bool {
        self.stage_air() == StageAir::Constant
    }

    /// Inverse-square gravity `g0 R^2 / (R + z)^2` and its height derivative `-2 g / (R + z)`
    /// at altitude `z`, with two multiplications after the division for `g` and three for the
    /// derivative (the chain of dependent operations of a stage is what bounds a flight).
    #[inline(always)]
    pub(super) fn inverse_square_gravity(&self, z: f64) -> (f64, f64) {
        let q = 1.0 / (EARTH_RADIUS_US76_M + z);
        let g = (self.g0 * (EARTH_RADIUS_US76_M * EARTH_RADIUS_US76_M)) * (q * q);
        (g, g * (-2.0 * q))
    }

    /// Without a drag shape: gravity, the drag factor and their height derivatives at height
    /// `h` above the site.
    #[inline(always)]
    pub(super) fn linear_air(&self, h: f64) -> LinearAir {
        let z = self.z_site + h;
        let (g, dg) = if self.inverse_square {
            self.inverse_square_gravity(z)
        } else {
            (self.g0, 0.0)
        };
        let (kd, dkd) = if STANDARD_AIR {
            let (rho, drho) = self.table.density_slope(z);
            (
                self.drag_factor_per_density * rho,
                self.drag_factor_per_density * drho,
            )
        } else {
            (self.drag_factor, 0.0)
        };
        LinearAir { h, g, dg, kd, dkd }
    }

    /// Mach number at height `h` and velocity `v`.
    #[inline(always)]
    pub(super) fn mach(&self, h: f64, v: f64) -> f64 {
        if STANDARD_AIR {
            v.abs() / self.table.speed_of_sound(self.z_site + h)
        } else {
            v.abs() * self.inv_speed_of_sound_site
        }
    }

    /// Gravity at height `h` above the site.
    pub(super) fn gravity(&self, h: f64) -> f64 {
        self.air(h, 0.0).0
    }

    /// Acceleration at height `h` and velocity `v` for the stage mass `mass`.
    #[inline(always)]
    pub(super) fn accel(&self, h: f64, v: f64, mass: StageMass) -> f64 {
        acceleration(self.air(h, v), mass, v)
    }
}

/// Thrust per mass `F/m` (m/s^2) and inverse mass `1/m` (1/kg) at one RK4 stage: what the
/// motor contributes to the acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StageMass {
    pub(super) thrust_per_mass: f64,
    pub(super) inv_mass: f64,
}

impl StageMass {
    /// The coast: no thrust, mass `m0`.
    pub(super) fn coast(m0: f64) -> Self {
        Self {
            thrust_per_mass: 0.0,
            inv_mass: 1.0 / m0,
        }
    }
}

/// `F/m - g - (kd/m) v|v|` from `(g, kd)` and the stage mass: the velocity enters through one
/// multiply-add at the end (the RK4 stages are latency-bound).
#[inline(always)]
pub(super) fn acceleration((g, kd): (f64, f64), mass: StageMass, v: f64) -> f64 {
    (mass.thrust_per_mass - g) - (kd * mass.inv_mass) * (v * v.abs())
}
