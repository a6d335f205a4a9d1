//! The motor guide: one rocket on every motor that fits it (issue 16).
//!
//! [`guide`] flies a [`RocketDescription`] on a set of [`GuideMotor`]s (the catalogue's motors
//! that fit its mount, chosen by `rocketgram-io`), each with liftoff mass = dry mass + that
//! motor's loaded mass and `K = rho(site) A Cd0`, in parallel, and reports per motor
//! ([`GuideEntry`]):
//!
//! - the flight of its selected data file ([`GuideFlight`]): apogee, apex time, burnout time
//!   and height, maximum velocity, Mach and acceleration, velocity off the rail (from the
//!   trajectory, [`track`]), liftoff thrust-to-weight, the ideal delay `t_S - t_B`;
//! - the usable delays ([`DelayOptions`]), the nearest one and the nearest sold one with their
//!   errors ([`DelayPick`]);
//! - every concern that applies ([`Concern`]; none means ok), with thresholds
//!   [`Limits`] (defaults [`MIN_THRUST_TO_WEIGHT`], [`MIN_RAIL_SPEED_M_S`],
//!   [`DELAY_TOLERANCE_S`], [`MAX_CREDIBLE_MACH`]);
//! - the spread between its data files ([`Spread`]): every curve flown with its own file's
//!   masses;
//! - with a stated uncertainty, the exact range of apogee and times ([`range`]), and with
//!   [`GuideOptions::monte_carlo`] percentile bands ([`monte_carlo`]).
//!
//! Every number of the selected curve is the engine's own: the entry's flight is
//! [`FlightModel::simulate`] of the same rocket (test `guide_entries_are_single_flights` in
//! `tests/it/guide.rs`).

pub mod monte_carlo;
pub mod range;
pub mod track;

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::delay_options::{DelayKind, DelayOptions, MotorType};
use crate::error::{Error, Result};
use crate::flight::{
    Drag, FlightConfig, FlightModel, FlightStatus, MAX_CREDIBLE_MACH, MIN_THRUST_TO_WEIGHT, Model,
};
use crate::motor::{ImpulseClass, Motor};
use crate::rocket::{LaunchConditions, RocketDescription};
use crate::stop;

pub use monte_carlo::{MonteCarloOptions, MonteCarloSummary, Percentiles};
pub use range::{ApexRange, Interval, RangeMethod};

/// Slowest acceptable velocity off the rail, m/s (ThrustCurve.org's default "stable velocity").
pub const MIN_RAIL_SPEED_M_S: f64 = 15.0;
/// Largest acceptable gap between the ideal delay and a usable one, s (the nomograms' delay
/// bands have the same half width).
pub const DELAY_TOLERANCE_S: f64 = 1.0;

/// The identity of a motor of the guide.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorIdentity {
    /// Designation, e.g. `J350W`.
    pub designation: String,
    /// Manufacturer.
    pub manufacturer: String,
    /// Manufacturer abbreviation.
    pub manufacturer_abbrev: String,
    /// Common name, e.g. `J350`.
    pub common_name: String,
    /// Impulse class.
    pub impulse_class: ImpulseClass,
    /// Reload, single-use or hybrid, when known.
    pub motor_type: Option<MotorType>,
    /// Diameter, m.
    pub diameter_m: f64,
    /// Length, m.
    pub length_m: f64,
}

/// One data file of a motor, as the engine flies it.
#[derive(Debug, Clone, PartialEq)]
pub struct GuideCurve {
    /// A name for reports (the file name).
    pub label: String,
    /// Where its numbers come from (`cert`, `mfr`, `user`, `unknown`).
    pub source: String,
    /// The motor with this file's curve and masses.
    pub motor: Motor,
}

/// A motor to fly: its identity, every data file (the selected one first), its delays.
#[derive(Debug, Clone, PartialEq)]
pub struct GuideMotor {
    /// Who it is.
    pub identity: MotorIdentity,
    /// Its data files, the selected one first (never empty).
    pub curves: Vec<GuideCurve>,
    /// The delays the flyer can use.
    pub delays: DelayOptions,
}

/// The thresholds of the concerns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Lowest acceptable liftoff thrust-to-weight.
    pub min_thrust_to_weight: f64,
    /// Slowest acceptable velocity off the rail, m/s.
    pub min_rail_speed_m_s: f64,
    /// Largest acceptable gap between the ideal and the nearest usable delay, s.
    pub delay_tolerance_s: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            min_thrust_to_weight: MIN_THRUST_TO_WEIGHT,
            min_rail_speed_m_s: MIN_RAIL_SPEED_M_S,
            delay_tolerance_s: DELAY_TOLERANCE_S,
        }
    }
}

impl Limits {
    /// Checks the thresholds.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless thrust-to-weight is within `0..=100`, the rail speed within
    /// `0..=500` m/s and the delay tolerance within `(0, 30]` s.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, allowed| {
            Err(Error::OutOfRange {
                name,
                value,
                allowed,
            })
        };
        let t = self.min_thrust_to_weight;
        if !(t.is_finite() && (0.0..=100.0).contains(&t)) {
            return bad("minimum thrust-to-weight", t, "0 to 100");
        }
        let v = self.min_rail_speed_m_s;
        if !(v.is_finite() && (0.0..=500.0).contains(&v)) {
            return bad("minimum rail speed", v, "0 to 500 m/s");
        }
        let d = self.delay_tolerance_s;
        if !(d.is_finite() && d > 0.0 && d <= 30.0) {
            return bad("delay tolerance", d, "above 0 and at most 30 s");
        }
        Ok(())
    }
}

/// The order of a guide's entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GuideSort {
    /// Apogee, lowest first (motors that do not fly last).
    #[default]
    Apogee,
    /// Manufacturer, then designation.
    Motor,
    /// Total impulse, lowest first.
    Impulse,
    /// Liftoff thrust-to-weight, highest first.
    ThrustToWeight,
    /// Velocity off the rail, fastest first.
    RailSpeed,
    /// Gap between the nearest usable delay and the ideal one, smallest first.
    DelayError,
    /// Liftoff mass, lightest first.
    Mass,
}

crate::named_enum!(GuideSort, "sort", [
    Apogee => "apogee": "apogee, lowest first",
    Motor => "motor": "manufacturer, then designation",
    Impulse => "impulse": "total impulse, lowest first",
    ThrustToWeight => "thrust_to_weight": "liftoff thrust-to-weight, highest first",
    RailSpeed => "rail_speed": "velocity off the rail, fastest first",
    DelayError => "delay_error": "gap between the nearest delay and the ideal one, smallest first",
    Mass => "mass": "liftoff mass, lightest first",
]);

/// How a guide runs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GuideOptions {
    /// The concerns' thresholds.
    pub limits: Limits,
    /// The order of the entries.
    pub sort: GuideSort,
    /// A Monte Carlo run per motor, if wanted.
    pub monte_carlo: Option<MonteCarloOptions>,
}

/// The flight of a motor's selected data file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuideFlight {
    /// How the flight ended.
    pub status: FlightStatus,
    /// Liftoff time (thrust first exceeds weight), s.
    pub liftoff_time_s: f64,
    /// Burnout time, s.
    pub burnout_time_s: f64,
    /// Height at burnout, m.
    pub burnout_height_m: f64,
    /// Velocity at burnout, m/s.
    pub burnout_velocity_m_s: f64,
    /// Apogee above the site, m.
    pub apogee_m: f64,
    /// Time of the apex from ignition, s.
    pub apex_time_s: f64,
    /// Largest velocity, m/s.
    pub max_velocity_m_s: f64,
    /// Largest Mach number.
    pub max_mach: f64,
    /// Largest acceleration at an integration node, m/s^2.
    pub max_acceleration_m_s2: f64,
    /// Velocity at the end of the rail, m/s (`None`: never gets there).
    pub rail_exit_velocity_m_s: Option<f64>,
    /// Liftoff thrust-to-weight `F_avg / (m g)`.
    pub thrust_to_weight: f64,
    /// Ideal delay `t_S - t_B`, s (`None` without an apex).
    pub ideal_delay_s: Option<f64>,
}

/// A usable delay chosen for a rocket.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DelayPick {
    /// The delay, s.
    pub delay_s: f64,
    /// `delay - ideal`, s: positive fires after the apex.
    pub error_s: f64,
    /// Sold, drilled, or from a list that may include drilled delays.
    pub kind: DelayKind,
}

/// One data file's flight, for the spread between files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveFlight {
    /// The file.
    pub label: String,
    /// Its data source.
    pub source: String,
    /// Its total impulse, N s.
    pub total_impulse_ns: f64,
    /// Liftoff mass with this file's loaded mass, kg.
    pub liftoff_mass_kg: f64,
    /// How its flight ended.
    pub status: FlightStatus,
    /// Apogee, m.
    pub apogee_m: f64,
    /// Apex time, s.
    pub apex_time_s: f64,
    /// Coast time `t_S - t_B`, s.
    pub coast_time_s: f64,
}

/// The spread of a motor's results between its data files: test-to-test and motor-to-motor
/// variation as the catalogue records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Lowest and highest apogee of the files that reach an apex, m.
    pub apogee_m: (f64, f64),
    /// Lowest and highest apex time, s.
    pub apex_time_s: (f64, f64),
    /// Lowest and highest coast time (ideal delay), s.
    pub coast_time_s: (f64, f64),
    /// Lowest and highest total impulse, N s.
    pub total_impulse_ns: (f64, f64),
    /// Every file's flight, the selected one first.
    pub flights: Vec<CurveFlight>,
}

/// Why a motor is not simply "ok" for the rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Concern {
    /// Thrust never exceeds the weight.
    NoLiftoff {
        /// Liftoff thrust-to-weight.
        thrust_to_weight: f64,
    },
    /// Stops climbing before burnout.
    SinksBeforeBurnout,
    /// Liftoff thrust-to-weight below the limit.
    LowThrustToWeight {
        /// `F_avg / (m g)`.
        ratio: f64,
        /// The limit.
        minimum: f64,
    },
    /// Off the rail slower than the limit.
    SlowOffRail {
        /// Velocity at the end of the rail, m/s.
        speed_m_s: f64,
        /// The limit, m/s.
        minimum_m_s: f64,
    },
    /// The apex is below the end of the rail.
    NeverLeavesRail {
        /// Apogee, m.
        apogee_m: f64,
        /// Rail length, m.
        rail_m: f64,
    },
    /// Apogee above the ceiling.
    OverCeiling {
        /// Apogee, m.
        apogee_m: f64,
        /// Ceiling above the site, m.
        ceiling_m: f64,
    },
    /// The nominal apogee is below the ceiling, but the uncertainty range, the spread between
    /// data files or the Monte Carlo 95th percentile reaches above it.
    MayExceedCeiling {
        /// The highest apogee of those, m.
        apogee_m: f64,
        /// Ceiling above the site, m.
        ceiling_m: f64,
    },
    /// Mach above the credible limit of a constant `Cd`.
    HighMachConstantCd {
        /// Largest Mach number.
        mach: f64,
        /// The limit.
        limit: f64,
    },
    /// No usable delay within the tolerance of the ideal one.
    NoDelayNear {
        /// Ideal delay, s.
        ideal_s: f64,
        /// Nearest usable delay, s.
        nearest_s: f64,
        /// The tolerance, s.
        tolerance_s: f64,
    },
    /// Sold plugged only: no ejection delay, electronic deployment needed.
    PluggedOnly,
    /// No delays known.
    NoDelays,
    /// The engine failed for this motor.
    Failed {
        /// The error.
        reason: String,
    },
}

impl Concern {
    /// The concern's name (snake case, as in JSON).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::NoLiftoff { .. } => "no_liftoff",
            Self::SinksBeforeBurnout => "sinks_before_burnout",
            Self::LowThrustToWeight { .. } => "low_thrust_to_weight",
            Self::SlowOffRail { .. } => "slow_off_rail",
            Self::NeverLeavesRail { .. } => "never_leaves_rail",
            Self::OverCeiling { .. } => "over_ceiling",
            Self::MayExceedCeiling { .. } => "may_exceed_ceiling",
            Self::HighMachConstantCd { .. } => "high_mach_constant_cd",
            Self::NoDelayNear { .. } => "no_delay_near",
            Self::PluggedOnly => "plugged_only",
            Self::NoDelays => "no_delays",
            Self::Failed { .. } => "failed",
        }
    }

    /// One sentence for a reader (values in SI units).
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::NoLiftoff { thrust_to_weight } => format!(
                "does not lift off: thrust never exceeds the weight (thrust-to-weight {thrust_to_weight:.2})"
            ),
            Self::SinksBeforeBurnout => "stops climbing before burnout".to_owned(),
            Self::LowThrustToWeight { ratio, minimum } => {
                format!("liftoff thrust-to-weight {ratio:.1} is below {minimum}")
            }
            Self::SlowOffRail {
                speed_m_s,
                minimum_m_s,
            } => format!("leaves the rail at {speed_m_s:.1} m/s, slower than {minimum_m_s} m/s"),
            Self::NeverLeavesRail { apogee_m, rail_m } => {
                format!("apogee {apogee_m:.1} m is below the end of the {rail_m} m rail")
            }
            Self::OverCeiling {
                apogee_m,
                ceiling_m,
            } => format!("apogee {apogee_m:.0} m is above the ceiling of {ceiling_m:.0} m"),
            Self::MayExceedCeiling {
                apogee_m,
                ceiling_m,
            } => format!(
                "apogee may reach {apogee_m:.0} m (uncertainty, data files), above the ceiling of {ceiling_m:.0} m"
            ),
            Self::HighMachConstantCd { mach, limit } => format!(
                "reaches Mach {mach:.2}, above {limit}, where a constant Cd is not credible (give a Cd table)"
            ),
            Self::NoDelayNear {
                ideal_s,
                nearest_s,
                tolerance_s,
            } => format!(
                "no usable delay within {tolerance_s} s of the ideal {ideal_s:.1} s (nearest {nearest_s} s)"
            ),
            Self::PluggedOnly => {
                "sold plugged only: no ejection delay, needs electronic deployment".to_owned()
            }
            Self::NoDelays => "no delays known for this motor".to_owned(),
            Self::Failed { reason } => format!("not computed: {reason}"),
        }
    }
}

/// Something worth knowing about a result that is not a concern.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GuideWarning {
    /// The flight goes faster than the drag table's last Mach number: the table's last value
    /// was held beyond it.
    BeyondDragTable {
        /// Largest Mach number of the flight.
        mach: f64,
        /// Last Mach number of the table.
        table_end_mach: f64,
    },
    /// No range is stated: a rocket of the uncertainty box reaches no apex.
    RangeNotStated,
}

impl GuideWarning {
    /// One sentence for a reader.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::BeyondDragTable {
                mach,
                table_end_mach,
            } => format!(
                "reaches Mach {mach:.2}, beyond the drag table's last Mach {table_end_mach}: its last Cd was held"
            ),
            Self::RangeNotStated => {
                "no uncertainty range: some rockets of the uncertainty box reach no apex".to_owned()
            }
        }
    }
}

/// One motor's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuideEntry {
    /// The motor.
    pub motor: MotorIdentity,
    /// The selected data file.
    pub curve: String,
    /// Data files of the motor.
    pub curves: usize,
    /// Total impulse of the selected file, N s.
    pub total_impulse_ns: f64,
    /// Average thrust of the selected file, N.
    pub average_thrust_n: f64,
    /// Burn time of the selected file, s.
    pub burn_time_s: f64,
    /// Loaded motor mass of the selected file, kg.
    pub loaded_mass_kg: f64,
    /// Propellant mass of the selected file, kg.
    pub propellant_mass_kg: f64,
    /// Liftoff mass, kg.
    pub liftoff_mass_kg: f64,
    /// `K` at the site, kg/m.
    pub k_site_kg_m: f64,
    /// The flight (`None` when the engine failed: see the concerns).
    pub flight: Option<GuideFlight>,
    /// The usable delays.
    pub delays: DelayOptions,
    /// The usable delay nearest to the ideal one.
    pub nearest_delay: Option<DelayPick>,
    /// The sold delay nearest to the ideal one, when the sold ones are known.
    pub nearest_sold_delay: Option<DelayPick>,
    /// Everything that is not ok (empty: ok).
    pub concerns: Vec<Concern>,
    /// Warnings that do not make the motor less ok.
    pub warnings: Vec<GuideWarning>,
    /// The spread between data files (more than one file).
    pub spread: Option<Spread>,
    /// The range over the stated uncertainty.
    pub range: Option<ApexRange>,
    /// The Monte Carlo percentiles, if asked for.
    pub monte_carlo: Option<MonteCarloSummary>,
}

impl GuideEntry {
    /// Whether no concern applies.
    #[must_use]
    pub fn is_ok(&self) -> bool {
        self.concerns.is_empty()
    }

    /// The apogee, if the flight reaches an apex.
    #[must_use]
    pub fn apogee_m(&self) -> Option<f64> {
        self.flight
            .filter(|f| f.status == FlightStatus::Apex)
            .map(|f| f.apogee_m)
    }
}

/// The guide of one rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuideReport {
    /// The rocket.
    pub rocket: RocketDescription,
    /// The launch conditions.
    pub launch: LaunchConditions,
    /// The model level.
    pub model: Model,
    /// The thresholds.
    pub limits: Limits,
    /// The order of the entries.
    pub sort: GuideSort,
    /// Air density at the site, kg/m^3 (`None` without motors).
    pub site_density_kg_m3: Option<f64>,
    /// `K` of the rocket at the site, kg/m (`None` without motors).
    pub k_site_kg_m: Option<f64>,
    /// One entry per motor, in the order of `sort`.
    pub entries: Vec<GuideEntry>,
}

impl GuideReport {
    /// Entries with no concern.
    #[must_use]
    pub fn ok_count(&self) -> usize {
        self.entries.iter().filter(|e| e.is_ok()).count()
    }
}

/// Everything one motor's flights share.
struct Setup<'a> {
    rocket: &'a RocketDescription,
    launch: &'a LaunchConditions,
    config: FlightConfig,
    options: &'a GuideOptions,
}

/// Flies `rocket` on every motor of `motors` (in parallel) and sorts the entries.
///
/// # Errors
/// [`Error::OutOfRange`] for an invalid rocket, launch conditions, limits or Monte Carlo
/// options; [`Error::InvalidConfig`] for the `fm` model with a drag table. A motor the engine
/// cannot fly is an entry with a [`Concern::Failed`], not an error.
pub fn guide(
    motors: &[GuideMotor],
    rocket: &RocketDescription,
    launch: &LaunchConditions,
    config: &FlightConfig,
    options: &GuideOptions,
) -> Result<GuideReport> {
    guide_until(motors, rocket, launch, config, options, &stop::NEVER)
}

/// [`guide`], stopping with [`Error::Cancelled`] once `stop` is set: checked before each
/// motor (with a Monte Carlo run of at most [`monte_carlo::MAX_SAMPLES`] samples, a motor
/// takes at most a few seconds).
///
/// # Errors
/// [`guide`]'s errors; [`Error::Cancelled`].
pub fn guide_until(
    motors: &[GuideMotor],
    rocket: &RocketDescription,
    launch: &LaunchConditions,
    config: &FlightConfig,
    options: &GuideOptions,
    stop: &AtomicBool,
) -> Result<GuideReport> {
    rocket.validate()?;
    launch.validate()?;
    options.limits.validate()?;
    if let Some(mc) = &options.monte_carlo {
        mc.validate()?;
    }
    let config = rocket.flight_config(config);
    if config.model == Model::Fm && config.drag_shape.is_some() {
        return Err(Error::InvalidConfig {
            parameter: "drag",
            reason: "the fm closed form needs a constant Cd; give cd, or another model".to_owned(),
        });
    }
    let setup = Setup {
        rocket,
        launch,
        config,
        options,
    };
    let mut entries: Vec<GuideEntry> = motors
        .par_iter()
        .map(|m| stop::check(stop).map(|()| setup.entry(m)))
        .collect::<Result<_>>()?;
    sort_entries(&mut entries, options.sort);
    let site = entries
        .iter()
        .find_map(|e| (e.k_site_kg_m > 0.0).then_some(e.k_site_kg_m));
    let site_density_kg_m3 = match (setup.config.density_kg_m3, motors.first()) {
        (Some(rho), _) => Some(rho),
        (None, Some(m)) => FlightModel::new(&m.curves[0].motor, &launch.site, &setup.config)
            .ok()
            .map(|fm| fm.site_density_kg_m3()),
        (None, None) => None,
    };
    Ok(GuideReport {
        rocket: rocket.clone(),
        launch: *launch,
        model: setup.config.model,
        limits: options.limits,
        sort: options.sort,
        site_density_kg_m3,
        k_site_kg_m: site,
        entries,
    })
}

/// The apogee of an entry for sorting: entries without an apex after all others.
fn sort_entries(entries: &mut [GuideEntry], sort: GuideSort) {
    let key = |e: &GuideEntry| -> Option<f64> {
        let f = e.flight?;
        let flies = f.status == FlightStatus::Apex;
        match sort {
            GuideSort::Apogee => flies.then_some(f.apogee_m),
            GuideSort::Impulse => Some(e.total_impulse_ns),
            GuideSort::ThrustToWeight => Some(-f.thrust_to_weight),
            GuideSort::RailSpeed => f.rail_exit_velocity_m_s.map(|v| -v),
            GuideSort::DelayError => e.nearest_delay.map(|d| d.error_s.abs()),
            GuideSort::Mass => Some(e.liftoff_mass_kg),
            GuideSort::Motor => Some(0.0),
        }
    };
    entries.sort_by(|a, b| {
        let by_key = match (key(a), key(b)) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        };
        by_key
            .then_with(|| {
                a.motor
                    .manufacturer
                    .to_lowercase()
                    .cmp(&b.motor.manufacturer.to_lowercase())
            })
            .then_with(|| a.motor.designation.cmp(&b.motor.designation))
    });
}

impl Setup<'_> {
    fn entry(&self, gm: &GuideMotor) -> GuideEntry {
        let selected = &gm.curves[0];
        let motor = &selected.motor;
        let curve = &motor.curve;
        let mut entry = GuideEntry {
            motor: gm.identity.clone(),
            curve: selected.label.clone(),
            curves: gm.curves.len(),
            total_impulse_ns: curve.total_impulse_ns(),
            average_thrust_n: curve.average_thrust_n(),
            burn_time_s: curve.burn_time_s(),
            loaded_mass_kg: motor.loaded_mass_kg,
            propellant_mass_kg: motor.propellant_mass_kg,
            liftoff_mass_kg: self.rocket.liftoff_mass_kg(motor.loaded_mass_kg),
            k_site_kg_m: 0.0,
            flight: None,
            delays: gm.delays.clone(),
            nearest_delay: None,
            nearest_sold_delay: None,
            concerns: Vec::new(),
            warnings: Vec::new(),
            spread: None,
            range: None,
            monte_carlo: None,
        };
        if let Err(e) = self.fill(gm, &mut entry) {
            entry.concerns.push(Concern::Failed {
                reason: e.to_string(),
            });
        }
        entry
    }

    /// Flies the selected curve, the other curves, the range and the Monte Carlo run, and
    /// collects the concerns.
    fn fill(&self, gm: &GuideMotor, entry: &mut GuideEntry) -> Result<()> {
        let motor = &gm.curves[0].motor;
        let model = FlightModel::new(motor, &self.launch.site, &self.config)?;
        let rocket = self.rocket.flight_rocket(motor.loaded_mass_kg);
        entry.k_site_kg_m = model.k_site(&rocket.drag)?;
        let flight = model.simulate(&rocket, true)?;
        let a = flight.apex;
        let flies = a.status == FlightStatus::Apex;
        let ideal = flies.then_some(a.coast_time_s());
        entry.flight = Some(GuideFlight {
            status: a.status,
            liftoff_time_s: a.t_0,
            burnout_time_s: a.t_b,
            burnout_height_m: a.h_b,
            burnout_velocity_m_s: a.v_b,
            apogee_m: a.h_s,
            apex_time_s: a.t_s,
            max_velocity_m_s: a.max_velocity_m_s,
            max_mach: a.max_mach,
            max_acceleration_m_s2: track::max_acceleration_m_s2(&flight.trajectory),
            rail_exit_velocity_m_s: track::rail_exit_velocity_m_s(
                &flight.trajectory,
                self.rocket.rail_length_m,
            ),
            thrust_to_weight: a.thrust_to_weight,
            ideal_delay_s: ideal,
        });
        if let Some(ideal) = ideal {
            let pick = |d: f64| DelayPick {
                delay_s: d,
                error_s: d - ideal,
                kind: gm.delays.kind(d),
            };
            entry.nearest_delay = gm.delays.nearest(ideal).map(pick);
            entry.nearest_sold_delay = gm.delays.nearest_sold(ideal).map(pick);
        }
        if gm.curves.len() > 1 {
            entry.spread = Some(self.spread(gm, &flight.apex)?);
        }
        if flies && self.rocket.has_uncertainty() {
            let mass = self.rocket.liftoff_mass_range_kg(motor.loaded_mass_kg);
            let cd0 = self.rocket.drag.cd_low_mach();
            let k_of = |cd: f64| {
                model.k_site(&Drag::Body {
                    diameter_m: self.rocket.diameter_m,
                    cd,
                })
            };
            let k = (
                k_of(cd0 - self.rocket.cd_uncertainty)?,
                k_of(cd0 + self.rocket.cd_uncertainty)?,
            );
            entry.range = apex_range(&model, mass, k)?;
            if entry.range.is_none() {
                entry.warnings.push(GuideWarning::RangeNotStated);
            }
        }
        if let (Some(mc), true) = (&self.options.monte_carlo, flies) {
            let others: Vec<f64> = gm.curves[1..]
                .iter()
                .map(|c| c.motor.curve.total_impulse_ns())
                .collect();
            let run = monte_carlo::MonteCarloRun {
                motor,
                rocket: self.rocket,
                site: &self.launch.site,
                config: &self.config,
                delay_s: entry.nearest_delay.map(|d| d.delay_s),
                impulse: monte_carlo::impulse_fraction(
                    mc.impulse_fraction,
                    motor.curve.total_impulse_ns(),
                    &others,
                ),
                options: mc,
            };
            entry.monte_carlo = Some(run.run()?);
        }
        self.concerns(entry);
        Ok(())
    }

    fn spread(&self, gm: &GuideMotor, selected: &crate::flight::Apex) -> Result<Spread> {
        let mut flights = Vec::with_capacity(gm.curves.len());
        for (i, c) in gm.curves.iter().enumerate() {
            let m = self.rocket.liftoff_mass_kg(c.motor.loaded_mass_kg);
            let apex = if i == 0 {
                *selected
            } else {
                let model = FlightModel::new(&c.motor, &self.launch.site, &self.config)?;
                let k = model.k_site(&self.rocket.flight_rocket(c.motor.loaded_mass_kg).drag)?;
                model.apex(m, k)?
            };
            flights.push(CurveFlight {
                label: c.label.clone(),
                source: c.source.clone(),
                total_impulse_ns: c.motor.curve.total_impulse_ns(),
                liftoff_mass_kg: m,
                status: apex.status,
                apogee_m: apex.h_s,
                apex_time_s: apex.t_s,
                coast_time_s: if apex.status == FlightStatus::Apex {
                    apex.coast_time_s()
                } else {
                    0.0
                },
            });
        }
        let flying: Vec<&CurveFlight> = flights
            .iter()
            .filter(|f| f.status == FlightStatus::Apex)
            .collect();
        let span = |f: &dyn Fn(&CurveFlight) -> f64, list: &[&CurveFlight]| {
            list.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(f(c)), hi.max(f(c)))
                })
        };
        let all: Vec<&CurveFlight> = flights.iter().collect();
        let or_zero = |(lo, hi): (f64, f64)| if lo <= hi { (lo, hi) } else { (0.0, 0.0) };
        Ok(Spread {
            apogee_m: or_zero(span(&|c| c.apogee_m, &flying)),
            apex_time_s: or_zero(span(&|c| c.apex_time_s, &flying)),
            coast_time_s: or_zero(span(&|c| c.coast_time_s, &flying)),
            total_impulse_ns: or_zero(span(&|c| c.total_impulse_ns, &all)),
            flights,
        })
    }

    fn concerns(&self, entry: &mut GuideEntry) {
        let Some(f) = entry.flight else { return };
        let limits = &self.options.limits;
        let out = &mut entry.concerns;
        match f.status {
            FlightStatus::NoLiftoff => {
                out.push(Concern::NoLiftoff {
                    thrust_to_weight: f.thrust_to_weight,
                });
                return;
            }
            FlightStatus::SinksBeforeBurnout => out.push(Concern::SinksBeforeBurnout),
            FlightStatus::Apex => {}
        }
        if f.thrust_to_weight < limits.min_thrust_to_weight {
            out.push(Concern::LowThrustToWeight {
                ratio: f.thrust_to_weight,
                minimum: limits.min_thrust_to_weight,
            });
        }
        if self.rocket.rail_length_m > 0.0 {
            match f.rail_exit_velocity_m_s {
                Some(v) if v < limits.min_rail_speed_m_s => out.push(Concern::SlowOffRail {
                    speed_m_s: v,
                    minimum_m_s: limits.min_rail_speed_m_s,
                }),
                Some(_) => {}
                None => out.push(Concern::NeverLeavesRail {
                    apogee_m: f.apogee_m,
                    rail_m: self.rocket.rail_length_m,
                }),
            }
        }
        if let Some(ceiling) = self.launch.ceiling_agl_m {
            if f.apogee_m > ceiling {
                out.push(Concern::OverCeiling {
                    apogee_m: f.apogee_m,
                    ceiling_m: ceiling,
                });
            } else {
                let highs = [
                    entry.range.map(|r| r.apogee_m.high),
                    entry.spread.as_ref().map(|s| s.apogee_m.1),
                    entry
                        .monte_carlo
                        .as_ref()
                        .and_then(|m| m.apogee_m)
                        .map(|p| p.p95),
                ];
                let high = highs.into_iter().flatten().fold(f.apogee_m, f64::max);
                if high > ceiling {
                    out.push(Concern::MayExceedCeiling {
                        apogee_m: high,
                        ceiling_m: ceiling,
                    });
                }
            }
        }
        match self.rocket.drag.table_end_mach() {
            None if f.max_mach > MAX_CREDIBLE_MACH => out.push(Concern::HighMachConstantCd {
                mach: f.max_mach,
                limit: MAX_CREDIBLE_MACH,
            }),
            Some(end) if f.max_mach > end => entry.warnings.push(GuideWarning::BeyondDragTable {
                mach: f.max_mach,
                table_end_mach: end,
            }),
            _ => {}
        }
        match (f.ideal_delay_s, entry.nearest_delay) {
            (Some(ideal), Some(pick)) if pick.error_s.abs() > limits.delay_tolerance_s => {
                out.push(Concern::NoDelayNear {
                    ideal_s: ideal,
                    nearest_s: pick.delay_s,
                    tolerance_s: limits.delay_tolerance_s,
                });
            }
            (Some(_), None) if entry.delays.plugged => out.push(Concern::PluggedOnly),
            (Some(_), None) => out.push(Concern::NoDelays),
            _ => {}
        }
    }
}

/// The range over the box `mass x k` of one motor ([`range`]); `None` where a rocket of the box
/// reaches no apex. Grid rows are flown in lockstep lanes ([`FlightModel::apex_lanes`], the
/// same numbers as single flights).
///
/// # Errors
/// The engine's errors.
pub fn apex_range(
    model: &FlightModel,
    mass: (f64, f64),
    k: (f64, f64),
) -> Result<Option<ApexRange>> {
    struct Engine<'a>(&'a FlightModel, f64);

    fn values(apex: crate::flight::Apex, burn: &mut f64) -> range::Values {
        *burn = apex.t_b;
        (apex.status == FlightStatus::Apex).then_some([apex.h_s, apex.t_s])
    }

    impl range::Flyer for Engine<'_> {
        fn at(&mut self, m: f64, k: f64) -> Result<range::Values> {
            Ok(values(self.0.apex(m, k)?, &mut self.1))
        }

        fn row(
            &mut self,
            m: f64,
            ks: &[f64; range::CHECK_POINTS],
        ) -> Result<[range::Values; range::CHECK_POINTS]> {
            let lanes = self.0.apex_lanes(m, *ks);
            let mut out = [None; range::CHECK_POINTS];
            for (o, lane) in out.iter_mut().zip(lanes) {
                *o = values(lane?, &mut self.1);
            }
            Ok(out)
        }
    }

    let mut engine = Engine(model, 0.0);
    let found = range::range_of(&mut engine, mass, k)?;
    let t_b = engine.1;
    Ok(found.map(|([apogee, apex], flights)| ApexRange {
        liftoff_mass_kg: mass,
        k_kg_m: k,
        apogee_m: apogee,
        apex_time_s: apex,
        coast_time_s: Interval {
            low: apex.low - t_b,
            high: apex.high - t_b,
            method: apex.method,
        },
        flights,
    }))
}
