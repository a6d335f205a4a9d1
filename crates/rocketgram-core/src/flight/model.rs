//! The prepared flight model: a motor, a launch site and a configuration, with everything
//! that depends only on them hoisted out of the per-rocket work, and its public calls
//! ([`FlightModel::apex`], [`FlightModel::apex_lanes`], [`FlightModel::simulate`]).

use std::sync::Arc;

use super::air::{Environment, StageAir};
use super::drive::{ConstantAirSteps, ExactAirSteps, LinearisedAirSteps, Recorder};
use super::inputs::{
    Drag, DragShape, FlightConfig, LIGHTEST_CHART_ROCKET, LaunchSite, MAX_CREDIBLE_MACH,
    MIN_THRUST_TO_WEIGHT, Model, Rocket, Steps, drag_parameter_kg_m,
};
use super::mesh::Segment;
use super::outputs::{Apex, Flight, FlightStatus, FlightWarning, Sample};
use crate::atmosphere::{
    DensityTable, StandardAtmosphere, TROPOPAUSE_GEOPOTENTIAL_M, geometric_height_m,
    layer_boundaries_geometric_m, speed_of_sound,
};
use crate::closed_form;
use crate::error::{Error, Result};
use crate::gravity::{Gravity, GravityModel};
use crate::motor::{Delays, Motor};

/// A motor, site and configuration prepared for many apex evaluations.
#[derive(Debug, Clone)]
pub struct FlightModel {
    pub(super) model: Model,
    pub(super) gravity: Gravity,
    pub(super) steps: Steps,
    pub(super) segments: Vec<Segment>,
    pub(super) loaded_mass_kg: f64,
    pub(super) propellant_mass_kg: f64,
    pub(super) total_impulse_ns: f64,
    pub(super) burn_time_s: f64,
    pub(super) average_thrust_n: f64,
    /// `m_p / I_tot`, kg/(N s).
    pub(super) mass_per_impulse: f64,
    pub(super) delays: Delays,
    pub(super) site_altitude_m: f64,
    /// Density that converts a diameter and `Cd` into `K`, kg/m^3.
    pub(super) site_density_kg_m3: f64,
    /// Speed of sound at the site, m/s.
    pub(super) site_speed_of_sound_m_s: f64,
    /// A lower bound of the speed of sound anywhere, m/s (skips Mach evaluations).
    pub(super) min_speed_of_sound_m_s: f64,
    /// Height above the site of the tropopause (11 km geopotential), m: below it the speed of
    /// sound falls with height, so a faster and higher node has the larger Mach number.
    pub(super) tropopause_h_m: f64,
    /// Heights above the site of the layer boundaries, where the density's slope jumps (see
    /// the coast's layer split in `drive.rs`), m, ascending.
    pub(super) layer_boundaries_h_m: [f64; 7],
    pub(super) atmosphere: StandardAtmosphere,
    /// Shared between models of the same temperature offset ([`DensityTable::shared`]).
    pub(super) table: Arc<DensityTable>,
    /// The table's density at the site, kg/m^3 (the reference of the density ratio).
    pub(super) table_site_density_kg_m3: f64,
    pub(super) drag_shape: Option<DragShape>,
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
        // The lightest rocket a chart holds by default (`nomogram::default_ranges`): where the
        // propellant is a large share of the mass, the acceleration grows through the burn.
        let m_light = LIGHTEST_CHART_ROCKET * motor.loaded_mass_kg;
        let mass_at = |i: usize| {
            let delivered = 0.5 * (imp[i] + imp[i + 1]) / curve.total_impulse_ns();
            m_light - motor.propellant_mass_kg * delivered
        };
        let weight =
            |i: usize| (0.5 * (f[i] + f[i + 1])).max(floor).sqrt() / mass_at(i) * (t[i + 1] - t[i]);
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

    /// The air and gravity of a rocket with site drag parameter `k`.
    fn environment<const STANDARD_AIR: bool>(&self, k: f64) -> Environment<'_, STANDARD_AIR> {
        Environment {
            drag_factor: 0.5 * k,
            drag_factor_per_density: 0.5 * k / self.table_site_density_kg_m3,
            z_site: self.site_altitude_m,
            g0: self.gravity.g0_m_s2,
            inverse_square: self.gravity.model == GravityModel::InverseSquare,
            table: &self.table,
            inv_speed_of_sound_site: 1.0 / self.site_speed_of_sound_m_s,
            shape: self.drag_shape.as_ref(),
        }
    }

    /// The apexes of `N` validated rockets of liftoff masses `m` and site drag parameters `ks`
    /// (the closed form for `fm`, else [`Self::fly`] compiled for the model's air), with the
    /// trajectory of a single flight recorded into `rec`.
    fn fly_validated<const N: usize, R: Recorder>(
        &self,
        m: [f64; N],
        ks: [f64; N],
        rec: &mut R,
    ) -> [Result<Apex>; N] {
        match self.model {
            Model::Fm => std::array::from_fn(|l| Ok(self.fm_apex(m[l], ks[l]))),
            Model::Curve => {
                let envs = ks.map(|k| self.environment::<false>(k));
                self.fly_in(&envs, m, rec)
            }
            Model::Atmosphere => {
                let envs = ks.map(|k| self.environment::<true>(k));
                self.fly_in(&envs, m, rec)
            }
        }
    }

    /// [`Self::fly`] with the stage kernel of the rockets' air (the same for every lane: it
    /// depends on the model and the drag shape, not on `K`).
    fn fly_in<const STANDARD_AIR: bool, const N: usize, R: Recorder>(
        &self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        m: [f64; N],
        rec: &mut R,
    ) -> [Result<Apex>; N] {
        match envs[0].stage_air() {
            StageAir::Constant => self.fly::<STANDARD_AIR, ConstantAirSteps, N, R>(envs, m, rec),
            StageAir::Linearised => {
                self.fly::<STANDARD_AIR, LinearisedAirSteps, N, R>(envs, m, rec)
            }
            StageAir::Exact => self.fly::<STANDARD_AIR, ExactAirSteps, N, R>(envs, m, rec),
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
        let [apex] = self.fly_validated([liftoff_mass_kg], [k_site_kg_m], &mut ());
        apex
    }

    /// The apexes of `N` rockets of the same liftoff mass `m` and site drag parameters `ks`,
    /// integrated in lockstep (see [`super::drive`]): the same liftoff, steps and thrust per
    /// mass for all, each lane with its own drag, coast steps and Newton iterations. Every
    /// lane is bit-identical to [`FlightModel::apex`] for its `(m, K)`.
    ///
    /// # Errors
    /// Per lane, as [`FlightModel::apex`].
    pub fn apex_lanes<const N: usize>(
        &self,
        liftoff_mass_kg: f64,
        ks: [f64; N],
    ) -> [Result<Apex>; N] {
        self.apex_lanes_of([liftoff_mass_kg; N], ks)
    }

    /// The apexes of `N` rockets of liftoff masses `masses` and site drag parameters `ks`,
    /// integrated in lockstep where their burns take the same steps (they lift off on the same
    /// thrust segment, which holds for all but the heaviest rockets of a chart), else one by
    /// one: each lane with its own liftoff, burn steps, stage masses, drag, coast steps and
    /// Newton iterations. Every lane is bit-identical to [`FlightModel::apex`] for its
    /// `(m, K)` (test `lanes_of_different_masses_are_bit_identical_to_single_apex_calls`).
    ///
    /// # Errors
    /// Per lane, as [`FlightModel::apex`].
    pub fn apex_lanes_of<const N: usize>(
        &self,
        masses: [f64; N],
        ks: [f64; N],
    ) -> [Result<Apex>; N] {
        let valid = |l: usize| self.check_mass(masses[l]).is_ok() && check_k(ks[l]).is_ok();
        if (0..N).all(valid) {
            self.fly_validated(masses, ks, &mut ())
        } else {
            std::array::from_fn(|l| self.apex(masses[l], ks[l]))
        }
    }

    /// The apexes of the rockets `(masses[i], ks[i])` (slices of equal length) on this thread,
    /// in order, as lockstep lanes of [`BATCH_LANES`] ([`FlightModel::apex_lanes_of`]); a last,
    /// shorter group takes as many lanes as it has rockets.
    pub(crate) fn apexes_in_lanes(&self, masses: &[f64], ks: &[f64]) -> Vec<Result<Apex>> {
        debug_assert_eq!(masses.len(), ks.len());
        let mut out = Vec::with_capacity(masses.len());
        for (m, k) in masses.chunks(BATCH_LANES).zip(ks.chunks(BATCH_LANES)) {
            match (m, k) {
                (&[m], &[k]) => out.push(self.apex(m, k)),
                (&[m0, m1], &[k0, k1]) => out.extend(self.apex_lanes_of([m0, m1], [k0, k1])),
                (&[m0, m1, m2], &[k0, k1, k2]) => {
                    out.extend(self.apex_lanes_of([m0, m1, m2], [k0, k1, k2]));
                }
                _ => out.extend(self.apex_lanes_of::<BATCH_LANES>(
                    std::array::from_fn(|l| m[l]),
                    std::array::from_fn(|l| k[l]),
                )),
            }
        }
        out
    }

    /// The apexes of many rockets `(masses[i], ks[i])` in parallel (rayon's current pool), in
    /// lockstep lanes of [`BATCH_LANES`] rockets of neighbouring masses
    /// ([`FlightModel::apex_lanes_of`]). Each result is bit-identical to [`FlightModel::apex`]
    /// of its rocket (test `batch_apexes_equal_single_calls`).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] if the two slices differ in length; per rocket, as
    /// [`FlightModel::apex`].
    pub fn apexes(&self, masses: &[f64], ks: &[f64]) -> Result<Vec<Result<Apex>>> {
        use rayon::prelude::*;
        if masses.len() != ks.len() {
            return Err(Error::InvalidConfig {
                parameter: "k",
                reason: format!(
                    "{} masses but {} values of K: give one K per mass",
                    masses.len(),
                    ks.len()
                ),
            });
        }
        let mut order: Vec<usize> = (0..masses.len()).collect();
        order.sort_by(|&a, &b| masses[a].total_cmp(&masses[b]));
        let mut solved: Vec<(usize, Result<Apex>)> = order
            .par_chunks(BATCH_LANES)
            .flat_map_iter(|chunk| {
                let m: Vec<f64> = chunk.iter().map(|&i| masses[i]).collect();
                let k: Vec<f64> = chunk.iter().map(|&i| ks[i]).collect();
                chunk.iter().copied().zip(self.apexes_in_lanes(&m, &k))
            })
            .collect();
        solved.sort_unstable_by_key(|(i, _)| *i);
        Ok(solved.into_iter().map(|(_, r)| r).collect())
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
        let [apex] = match (self.model, trajectory) {
            (Model::Fm, true) => {
                let apex = self.fm_apex(m, k);
                self.fm_trajectory(m, k, &apex, &mut samples);
                [Ok(apex)]
            }
            (_, true) => self.fly_validated([m], [k], &mut samples),
            (_, false) => self.fly_validated([m], [k], &mut ()),
        };
        let apex = apex?;
        let flies = apex.status == FlightStatus::Apex;
        let ideal_delay_s = if flies { apex.coast_time_s() } else { 0.0 };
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

    /// Liftoff thrust-to-weight `F_avg / (m g(site))` of a rocket of liftoff mass `m` (kg).
    #[must_use]
    pub fn thrust_to_weight(&self, m: f64) -> f64 {
        self.average_thrust_n / (m * self.gravity.at(self.site_altitude_m))
    }

    /// The heaviest liftoff mass that lifts off, kg: thrust exceeds weight at some time `t`
    /// exactly when `m < F(t) / g + (m_p / I_tot) I(t)`, whose largest value over the curve this
    /// is (on each linear segment a quadratic in `t`: its ends or its vertex). Heavier rockets
    /// have the status [`FlightStatus::NoLiftoff`] (test
    /// `heaviest_liftoff_mass_separates_liftoff_from_none`).
    #[must_use]
    pub fn heaviest_liftoff_mass_kg(&self) -> f64 {
        let g = self.gravity.at(self.site_altitude_m);
        let c = self.mass_per_impulse;
        let mut best = 0.0_f64;
        for s in &self.segments {
            let at = |tau: f64| {
                let (f, i) = s.thrust_impulse(tau);
                f / g + c * i
            };
            best = best.max(at(0.0)).max(at(s.dt));
            // d/dtau = slope / g + c F(tau): zero inside the segment only where F falls.
            if s.slope < 0.0 && c > 0.0 {
                let vertex = -(s.slope / g + c * s.f0) / (c * s.slope);
                if vertex > 0.0 && vertex < s.dt {
                    best = best.max(at(vertex));
                }
            }
        }
        best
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
                time_s: t,
                h_m: h,
                v_m_s: v,
                a_m_s2: (f - 0.5 * k * v * v) / m_star - g,
                mass_kg: m_star,
                mach: v * inv_a,
            });
        }
        let coast = apex.coast_time_s();
        for i in 1..=50 {
            let tau = coast * f64::from(i) / 50.0;
            let (v, dh) = closed_form::coast_state(apex.v_b, m0, k, g, tau);
            out.push(Sample {
                time_s: apex.t_b + tau,
                h_m: apex.h_b + dh,
                v_m_s: v,
                a_m_s2: -0.5 * k * v * v / m0 - g,
                mass_kg: m0,
                mach: v * inv_a,
            });
        }
    }

    /// Impulse delivered by time `t`, N s.
    pub(super) fn impulse_at(&self, t: f64) -> f64 {
        let j = self
            .segments
            .partition_point(|s| s.t0 <= t)
            .saturating_sub(1);
        match self.segments.get(j) {
            Some(s) => s.thrust_impulse((t - s.t0).clamp(0.0, s.dt)).1,
            None => 0.0,
        }
    }
}

/// Lanes of [`FlightModel::apexes`] (and of the surface grids): four independent flights fill
/// the pipeline of one core.
pub const BATCH_LANES: usize = 4;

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
