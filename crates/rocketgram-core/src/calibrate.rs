//! Calibration from a flight that happened (issue 17): the drag parameter `K` (and the `Cd` of
//! a body of given diameter) with which the engine reproduces what was measured.
//!
//! - [`calibrate_apogee`]: the `K` whose apex is an observed apogee. The apogee falls with `K`
//!   for a rocket that reaches an apex, so the root is bracketed between `K = 0` (the vacuum
//!   apogee; a higher apogee is [`CalibrationError::AboveVacuumApogee`]) and `K` growing by 4
//!   from 1e-3 kg/m up to [`MAX_K_KG_M`] (a lower apogee than that `K` gives is
//!   [`CalibrationError::BelowLargestK`]), then refined by regula falsi (Anderson–Björck, the
//!   level-line tracer's solver) to [`APOGEE_TOLERANCE`] of the apogee. Tests
//!   `apogee_calibration_recovers_k` and `apogee_calibration_errors_at_both_ends` in
//!   `tests/it/calibrate.rs` (against the adaptive reference).
//! - [`calibrate_log`]: a least-squares fit of `K`, a time offset and optionally a thrust
//!   scale to an altimeter's `(t, h)` samples over the coast (see [`calibrate_log`] for the
//!   phase, the alignment and the uncertainty). Test `log_fit_recovers_k_within_its_uncertainty`
//!   (noisy synthetic barometric logs written from the adaptive reference, several seeds).
//!
//! `Cd` follows from `K` with the site density the engine uses for a diameter and `Cd`
//! ([`FlightModel::site_density_kg_m3`], [`drag_coefficient`]), so the `Cd` printed here gives
//! the same `K` back in `flight` and `guide` at the same site and settings.

use std::cell::Cell;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::contour::bracketed_root;
use crate::error::{Error, Num, Result};
use crate::flight::{
    Drag, Flight, FlightConfig, FlightModel, FlightStatus, LaunchSite, Rocket, Sample,
    drag_coefficient,
};
use crate::guide::track::{climb_through, state_between};
use crate::motor::Motor;

/// The largest `K` a calibration searches, kg/m: a 1 m body with `Cd` 1.04 at sea level, far
/// beyond any model or high-power rocket (a 300 mm body with `Cd` 1 has 0.087). An apogee below
/// the one this `K` gives is [`CalibrationError::BelowLargestK`].
pub const MAX_K_KG_M: f64 = 1.0;

/// The first `K` of the bracket search, kg/m (a 38 mm body with `Cd` 0.7 has 9e-4).
const FIRST_K_KG_M: f64 = 1e-3;

/// Relative tolerance of the apogee match: the calibrated `K` flies to within this fraction of
/// the observed apogee (64 µm on 640 m; the engine itself is within 1e-7 of the reference).
pub const APOGEE_TOLERANCE: f64 = 1e-7;

/// Fewest samples an altimeter log must have.
pub const MIN_LOG_SAMPLES: usize = 10;

/// Most samples of an altimeter log: a day of 10 Hz data, or 14 hours at 20 Hz (a flight
/// computer logging at 100 Hz fills it in under 3 hours); the fit's Jacobian has a row per
/// coast sample, 24 bytes each. Checked by `log_size_is_bounded` in `tests/it/calibrate.rs`.
pub const MAX_LOG_SAMPLES: usize = 1_000_000;

/// Fewest coast samples the fit needs (it has up to 3 parameters).
pub const MIN_COAST_SAMPLES: usize = 8;

/// The coast window starts this long after the model's burnout, s: a real motor's tail-off
/// and a barometric sensor's settling after the burn are not in the model.
pub const BURNOUT_GUARD_S: f64 = 0.25;

/// A log must come down to within this height of the pad before its apogee, m, or within
/// [`NEAR_PAD_FRACTION`] of its apogee if that is more (a log that starts at launch detection
/// starts a few metres up; one above sea level or cut in flight does not):
/// [`CalibrationError::NotFromThePad`].
pub const NEAR_PAD_M: f64 = 30.0;

/// See [`NEAR_PAD_M`].
pub const NEAR_PAD_FRACTION: f64 = 0.1;

/// Thrust scales the fit may try: a motor delivering a quarter or four times its data file's
/// impulse is another motor.
pub const THRUST_SCALE_RANGE: (f64, f64) = (0.25, 4.0);

/// Levenberg–Marquardt iterations before [`CalibrationError::FitNotConverged`].
const MAX_ITERATIONS: u32 = 100;

/// What can go wrong in a calibration, with the numbers that explain it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The observed apogee is higher than the rocket flies without any drag.
    #[error(
        "apogee = {} m is above the vacuum apogee {} m of this rocket (K = 0): no drag reaches \
         it; check the motor, the liftoff mass and the apogee's unit (ft or m)",
        Num(*apogee_m),
        Num(*vacuum_apogee_m)
    )]
    AboveVacuumApogee {
        /// The observed apogee, m.
        apogee_m: f64,
        /// The apex at `K = 0`, m.
        vacuum_apogee_m: f64,
    },
    /// The observed apogee is lower than the largest `K` searched gives.
    #[error(
        "apogee = {} m is below the apogee {} m of the largest K searched ({} kg/m): no \
         credible drag brings the rocket that low; check the motor, the liftoff mass and the \
         apogee's unit (ft or m)",
        Num(*apogee_m),
        Num(*apogee_at_k_max_m),
        Num(*k_max_kg_m)
    )]
    BelowLargestK {
        /// The observed apogee, m.
        apogee_m: f64,
        /// [`MAX_K_KG_M`].
        k_max_kg_m: f64,
        /// The apex at that `K`, m.
        apogee_at_k_max_m: f64,
    },
    /// The rocket reaches no apex even without drag.
    #[error(
        "the rocket of liftoff mass {} kg reaches no apex on this motor ({}): {}",
        Num(*liftoff_mass_kg),
        status,
        if *status == FlightStatus::NoLiftoff {
            format!(
                "its thrust never exceeds its weight; it lifts off up to {} kg",
                Num(*heaviest_liftoff_mass_kg)
            )
        } else {
            "it stops climbing before burnout".to_owned()
        }
    )]
    NoApex {
        /// The liftoff mass, kg.
        liftoff_mass_kg: f64,
        /// How the flight ends at `K = 0`.
        status: FlightStatus,
        /// The heaviest liftoff mass that lifts off, kg.
        heaviest_liftoff_mass_kg: f64,
    },
    /// The times and heights of a log differ in number.
    #[error("the log has {times} times but {heights} heights: give one height per time")]
    LengthMismatch {
        /// Times given.
        times: usize,
        /// Heights given.
        heights: usize,
    },
    /// A sample of a log is not finite, or its time does not follow the previous one.
    #[error("log sample {index} (t = {} s, h = {} m): {problem}", Num(*time_s), Num(*height_m))]
    InvalidSample {
        /// 0-based index of the sample.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// Its height, m.
        height_m: f64,
        /// What is wrong.
        problem: SampleProblem,
    },
    /// A log with fewer than [`MIN_LOG_SAMPLES`] or more than [`MAX_LOG_SAMPLES`] samples.
    #[error(
        "the log has {found} samples: allowed {} to {}",
        MIN_LOG_SAMPLES,
        MAX_LOG_SAMPLES
    )]
    LogSize {
        /// Samples in the log.
        found: usize,
    },
    /// The log never climbs above the pad.
    #[error(
        "the log never climbs: its highest sample is {} m (heights must be above the pad, as \
         altimeters log them)",
        Num(*highest_m)
    )]
    NoClimb {
        /// The highest height of the log, m.
        highest_m: f64,
    },
    /// The log does not start near the pad: its heights are above sea level, or it starts in
    /// flight.
    #[error(
        "the log's lowest height before its apogee is {} m (its highest {} m): heights must be \
         above the pad, as altimeters log them; is this the altitude above sea level (choose \
         the height above the pad), or a log that starts in flight?",
        Num(*lowest_m),
        Num(*highest_m)
    )]
    NotFromThePad {
        /// The lowest height up to the highest sample, m.
        lowest_m: f64,
        /// The highest, m.
        highest_m: f64,
    },
    /// Too few samples between burnout and the apex.
    #[error(
        "only {found} log samples between burnout and the apex (t = {} s to {} s of the log): \
         the fit needs at least {needed}; is the sample rate that low, or the burn that long?",
        Num(*from_s),
        Num(*to_s)
    )]
    TooFewCoastSamples {
        /// Samples found in the window.
        found: usize,
        /// [`MIN_COAST_SAMPLES`].
        needed: usize,
        /// Start of the window, log time, s.
        from_s: f64,
        /// End of the window, log time, s.
        to_s: f64,
    },
    /// The least-squares fit did not converge, or its parameters cannot be told apart.
    #[error("the fit of the log {reason}")]
    FitFailed {
        /// Why.
        reason: FitProblem,
    },
}

/// What is wrong with one sample of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleProblem {
    /// Its time or height is not finite.
    NotFinite,
    /// Its time is not after the previous sample's.
    TimeNotIncreasing,
}

impl std::fmt::Display for SampleProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::NotFinite => "time and height must be finite numbers",
            Self::TimeNotIncreasing => "the time is not after the previous sample's",
        })
    }
}

/// Why a fit failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitProblem {
    /// No convergence within the iteration limit.
    NotConverged,
    /// `J^T J` is singular: the samples do not determine the parameters.
    Singular,
}

impl std::fmt::Display for FitProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::NotConverged => {
                return write!(
                    f,
                    "did not converge in {MAX_ITERATIONS} Levenberg-Marquardt iterations"
                );
            }
            Self::Singular => {
                "cannot tell its parameters apart (J^T J is singular); fit fewer (no thrust \
                 scale), or give a log with more of the coast"
            }
        })
    }
}

/// An estimate and its standard uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard uncertainty (one sigma).
    pub sigma: f64,
}

/// The result of [`calibrate_apogee`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApogeeCalibration {
    /// The apogee matched, m above the site.
    pub observed_apogee_m: f64,
    /// The drag parameter at the site that reproduces it, kg/m.
    pub k_site_kg_m: f64,
    /// The body diameter given, m.
    pub diameter_m: Option<f64>,
    /// `Cd` of that diameter for this `K` (with [`Self::site_density_kg_m3`]).
    pub cd: Option<f64>,
    /// The density that converts between `K` and `Cd`, kg/m^3.
    pub site_density_kg_m3: f64,
    /// The apex without drag, m.
    pub vacuum_apogee_m: f64,
    /// Flights the search took.
    pub flights: u32,
    /// The engine's flight at the calibrated `K`.
    pub flight: Flight,
}

/// A sample of the fit: the log's time and height and the model's height there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Log time, s.
    pub time_s: f64,
    /// Logged height, m.
    pub observed_m: f64,
    /// The fitted model's height, m.
    pub model_m: f64,
}

/// The result of [`calibrate_log`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogCalibration {
    /// The drag parameter at the site, kg/m.
    pub k_site_kg_m: Estimate,
    /// The body diameter given, m.
    pub diameter_m: Option<f64>,
    /// `Cd` of that diameter (its sigma is `K`'s, scaled).
    pub cd: Option<Estimate>,
    /// The thrust scale, if fitted (1 = the data file's curve).
    pub thrust_scale: Option<Estimate>,
    /// Engine time (from ignition) of the log's `t = 0`, s.
    pub time_offset_s: Estimate,
    /// Correlation of `K` with the thrust scale, if fitted.
    pub k_thrust_correlation: Option<f64>,
    /// The density that converts between `K` and `Cd`, kg/m^3.
    pub site_density_kg_m3: f64,
    /// The log's highest height, m above the pad.
    pub observed_apogee_m: f64,
    /// Its log time, s.
    pub observed_apogee_time_s: f64,
    /// First and last log time of the fitted window, s.
    pub window_s: (f64, f64),
    /// Root mean square of the residuals, m.
    pub rms_m: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: u32,
    /// Every sample of the window with the model's height.
    pub residuals: Vec<Residual>,
    /// The engine's flight at the fitted parameters (thrust scaled if fitted).
    pub flight: Flight,
}

/// What [`calibrate_log`] fits besides `K` and the time offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LogFitOptions {
    /// Also fit a factor on the thrust curve (the motor's impulse as flown).
    pub fit_thrust: bool,
}

/// The `K` (and `Cd` for `diameter_m`) with which a rocket of liftoff mass `liftoff_mass_kg`
/// on `model` reaches `apogee_m` (m above the site), by the bracketing search of the module
/// docs.
///
/// # Errors
/// [`Error::OutOfRange`] for an apogee that is not finite and `> 0`, a bad mass or diameter;
/// [`CalibrationError::NoApex`], [`CalibrationError::AboveVacuumApogee`],
/// [`CalibrationError::BelowLargestK`]; the engine's numerical errors.
pub fn calibrate_apogee(
    model: &FlightModel,
    liftoff_mass_kg: f64,
    apogee_m: f64,
    diameter_m: Option<f64>,
) -> Result<ApogeeCalibration> {
    if !(apogee_m.is_finite() && apogee_m > 0.0) {
        return Err(Error::OutOfRange {
            name: "apogee",
            value: apogee_m,
            allowed: "finite and > 0 m",
        });
    }
    check_diameter(diameter_m)?;
    let (k, vacuum_apogee_m, flights) = k_for_apogee(model, liftoff_mass_kg, apogee_m)?;
    let flight = model.simulate(
        &Rocket {
            liftoff_mass_kg,
            drag: Drag::K(k),
        },
        false,
    )?;
    let rho = model.site_density_kg_m3();
    Ok(ApogeeCalibration {
        observed_apogee_m: apogee_m,
        k_site_kg_m: k,
        diameter_m,
        cd: diameter_m.map(|d| drag_coefficient(rho, d, k)),
        site_density_kg_m3: rho,
        vacuum_apogee_m,
        flights,
        flight,
    })
}

fn check_diameter(diameter_m: Option<f64>) -> Result<()> {
    match diameter_m {
        Some(d) if !(d.is_finite() && d > 0.0) => Err(Error::OutOfRange {
            name: "diameter",
            value: d,
            allowed: "finite and > 0 m",
        }),
        _ => Ok(()),
    }
}

/// `(K, vacuum apogee, flights)` for an apogee (validated by the caller).
fn k_for_apogee(model: &FlightModel, m: f64, apogee_m: f64) -> Result<(f64, f64, u32)> {
    let vacuum = model.apex(m, 0.0)?;
    if vacuum.status != FlightStatus::Apex {
        return Err(CalibrationError::NoApex {
            liftoff_mass_kg: m,
            status: vacuum.status,
            heaviest_liftoff_mass_kg: model.heaviest_liftoff_mass_kg(),
        }
        .into());
    }
    if apogee_m > vacuum.h_s {
        return Err(CalibrationError::AboveVacuumApogee {
            apogee_m,
            vacuum_apogee_m: vacuum.h_s,
        }
        .into());
    }
    let flights = Cell::new(1_u32);
    // A flight that stops climbing before burnout counts as apogee 0: below any target.
    let height = |k: f64| -> Result<f64> {
        flights.set(flights.get() + 1);
        Ok(model.apex(m, k)?.apogee_or_zero())
    };
    let tol = APOGEE_TOLERANCE * apogee_m;
    if vacuum.h_s - apogee_m <= tol {
        return Ok((0.0, vacuum.h_s, flights.get()));
    }
    let (mut k_lo, mut g_lo) = (0.0, vacuum.h_s - apogee_m);
    let mut k_hi = FIRST_K_KG_M;
    let g_hi = loop {
        let g = height(k_hi)? - apogee_m;
        if g <= 0.0 {
            break g;
        }
        if k_hi >= MAX_K_KG_M {
            return Err(CalibrationError::BelowLargestK {
                apogee_m,
                k_max_kg_m: MAX_K_KG_M,
                apogee_at_k_max_m: g + apogee_m,
            }
            .into());
        }
        (k_lo, g_lo) = (k_hi, g);
        k_hi = (4.0 * k_hi).min(MAX_K_KG_M);
    };
    if g_hi.abs() <= tol {
        return Ok((k_hi, vacuum.h_s, flights.get()));
    }
    let g = |k: f64| Ok(height(k)? - apogee_m);
    let k = bracketed_root(
        "K",
        "apogee = the observed apogee",
        &g,
        (k_lo, g_lo),
        (k_hi, g_hi),
        tol,
    )?;
    Ok((k, vacuum.h_s, flights.get()))
}

/// Height and velocity of a sampled trajectory at engine time `t`: the cubic Hermite
/// interpolants of `(h, v)` and `(v, a)` between its nodes (as [`crate::guide::track`]), 0 on
/// the pad before the first node, and past the last node (the apex, `v = 0`) its Taylor
/// parabola `h_S + a_S (t - t_S)^2 / 2`, whose error is `O((t - t_S)^4)` because the drag's
/// change vanishes with `v` (under a millimetre 0.5 s from the apex of a model rocket).
fn state_at(trajectory: &[Sample], t: f64) -> (f64, f64) {
    let (Some(first), Some(last)) = (trajectory.first(), trajectory.last()) else {
        return (0.0, 0.0);
    };
    if t <= first.time_s {
        return (first.h_m, first.v_m_s);
    }
    if t >= last.time_s {
        let d = t - last.time_s;
        return (
            last.h_m + last.v_m_s * d + 0.5 * last.a_m_s2 * d * d,
            last.v_m_s + last.a_m_s2 * d,
        );
    }
    let i = trajectory.partition_point(|s| s.time_s <= t);
    state_between(
        &trajectory[i - 1],
        &trajectory[i],
        t - trajectory[i - 1].time_s,
    )
}

/// The first engine time the trajectory climbs through `height` ([`climb_through`]), `None`
/// if it never does.
fn time_at_height(trajectory: &[Sample], height: f64) -> Option<f64> {
    let (i, tau) = climb_through(trajectory, height)?;
    Some(if i == 0 {
        trajectory[0].time_s
    } else {
        trajectory[i - 1].time_s + tau
    })
}

/// Checks a log: as many heights as times, [`MIN_LOG_SAMPLES`] to [`MAX_LOG_SAMPLES`],
/// finite values and strictly increasing times.
///
/// # Errors
/// [`CalibrationError::LengthMismatch`], [`CalibrationError::LogSize`],
/// [`CalibrationError::InvalidSample`] naming the first bad sample.
pub fn validate_log(times_s: &[f64], heights_m: &[f64]) -> Result<()> {
    if times_s.len() != heights_m.len() {
        return Err(CalibrationError::LengthMismatch {
            times: times_s.len(),
            heights: heights_m.len(),
        }
        .into());
    }
    if !(MIN_LOG_SAMPLES..=MAX_LOG_SAMPLES).contains(&times_s.len()) {
        return Err(CalibrationError::LogSize {
            found: times_s.len(),
        }
        .into());
    }
    for (i, (&t, &h)) in times_s.iter().zip(heights_m).enumerate() {
        let problem = if !(t.is_finite() && h.is_finite()) {
            Some(SampleProblem::NotFinite)
        } else if i > 0 && t <= times_s[i - 1] {
            Some(SampleProblem::TimeNotIncreasing)
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(CalibrationError::InvalidSample {
                index: i,
                time_s: t,
                height_m: h,
                problem,
            }
            .into());
        }
    }
    Ok(())
}

/// The fit's model: the engine's flight for `(K, thrust scale)` sampled at shifted log times.
struct LogModel<'a> {
    motor: &'a Motor,
    site: &'a LaunchSite,
    config: &'a FlightConfig,
    base: &'a FlightModel,
    mass_kg: f64,
}

impl LogModel<'_> {
    /// The flight (with its trajectory) at `K` and thrust scale `s`.
    fn flight(&self, k: f64, s: f64, trajectory: bool) -> Result<Flight> {
        let rocket = Rocket {
            liftoff_mass_kg: self.mass_kg,
            drag: Drag::K(k),
        };
        if s == 1.0 {
            self.base.simulate(&rocket, trajectory)
        } else {
            let motor = self.motor.with_thrust_scaled(s)?;
            FlightModel::new(&motor, self.site, self.config)?.simulate(&rocket, trajectory)
        }
    }

    /// The trajectory at `K` and `s`, or `None` if that rocket reaches no apex.
    fn trajectory(&self, k: f64, s: f64) -> Result<Option<Vec<Sample>>> {
        let f = self.flight(k, s, true)?;
        Ok((f.apex.status == FlightStatus::Apex).then_some(f.trajectory))
    }
}

/// The parameters of the fit: `K`, the thrust scale (fixed at 1 unless fitted) and the time
/// offset (engine time of the log's `t = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Params {
    k: f64,
    s: f64,
    offset: f64,
}

/// Log samples `(t, h)` in the fit window.
struct Window {
    /// Index of the first sample in the log.
    from: usize,
    times: Vec<f64>,
    heights: Vec<f64>,
}

impl Window {
    /// The samples from [`BURNOUT_GUARD_S`] after the model's burnout `t_b` (engine time; log
    /// time `t_b - offset`) to the log's highest sample `i_top`.
    fn select(times: &[f64], heights: &[f64], i_top: usize, t_b: f64, offset: f64) -> Self {
        let start = t_b + BURNOUT_GUARD_S - offset;
        let from = times[..=i_top].partition_point(|&t| t < start);
        Self {
            from,
            times: times[from..=i_top].to_vec(),
            heights: heights[from..=i_top].to_vec(),
        }
    }
}

/// Residuals `model - observed` over the window and the columns of their Jacobian.
struct Evaluation {
    residuals: DVector<f64>,
    model: Vec<f64>,
    velocity: Vec<f64>,
}

impl LogModel<'_> {
    fn evaluate(&self, p: Params, w: &Window) -> Result<Option<Evaluation>> {
        let Some(traj) = self.trajectory(p.k, p.s)? else {
            return Ok(None);
        };
        let states: Vec<(f64, f64)> = w
            .times
            .iter()
            .map(|&t| state_at(&traj, t + p.offset))
            .collect();
        let model: Vec<f64> = states.iter().map(|s| s.0).collect();
        let residuals = DVector::from_iterator(
            model.len(),
            model.iter().zip(&w.heights).map(|(m, h)| m - h),
        );
        Ok(Some(Evaluation {
            residuals,
            velocity: states.iter().map(|s| s.1).collect(),
            model,
        }))
    }

    /// The heights over the window at `p`, for a finite difference.
    fn heights(&self, p: Params, w: &Window) -> Result<Vec<f64>> {
        match self.evaluate(p, w)? {
            Some(e) => Ok(e.model),
            None => Err(CalibrationError::FitFailed {
                reason: FitProblem::NotConverged,
            }
            .into()),
        }
    }

    /// The Jacobian at `p` (columns `K`, `s` if fitted, offset): `K` and `s` by central
    /// differences of the engine (steps 1e-3 relative, forward at `K = 0`), the offset from
    /// the interpolated velocity.
    fn jacobian(
        &self,
        p: Params,
        e: &Evaluation,
        w: &Window,
        fit_thrust: bool,
    ) -> Result<DMatrix<f64>> {
        let n = w.times.len();
        let cols = if fit_thrust { 3 } else { 2 };
        let mut j = DMatrix::zeros(n, cols);
        let dk = 1e-3 * p.k.max(1e-6);
        let (k_lo, k_hi) = if p.k > dk {
            (p.k - dk, p.k + dk)
        } else {
            (p.k, p.k + dk)
        };
        let up = self.heights(Params { k: k_hi, ..p }, w)?;
        let down = self.heights(Params { k: k_lo, ..p }, w)?;
        for i in 0..n {
            j[(i, 0)] = (up[i] - down[i]) / (k_hi - k_lo);
        }
        if fit_thrust {
            let ds = 1e-3 * p.s;
            let up = self.heights(Params { s: p.s + ds, ..p }, w)?;
            let down = self.heights(Params { s: p.s - ds, ..p }, w)?;
            for i in 0..n {
                j[(i, 1)] = (up[i] - down[i]) / (2.0 * ds);
            }
        }
        for i in 0..n {
            j[(i, cols - 1)] = e.velocity[i];
        }
        Ok(j)
    }
}

/// The outcome of the Levenberg–Marquardt iterations on one window.
struct Solved {
    p: Params,
    eval: Evaluation,
    jacobian: DMatrix<f64>,
    iterations: u32,
}

/// Levenberg–Marquardt (Marquardt's scaling `lambda diag(J^T J)`) from `p`: a step is taken if
/// it lowers the sum of squares, else `lambda` grows tenfold; converged when no parameter
/// moves by more than 1e-10 of its size.
fn levenberg_marquardt(
    model: &LogModel<'_>,
    w: &Window,
    start: Params,
    fit_thrust: bool,
) -> Result<Solved> {
    let unfit = || -> Error {
        CalibrationError::FitFailed {
            reason: FitProblem::NotConverged,
        }
        .into()
    };
    let mut p = start;
    let mut eval = model.evaluate(p, w)?.ok_or_else(unfit)?;
    let mut lambda = 1e-3;
    for iteration in 1..=MAX_ITERATIONS {
        let j = model.jacobian(p, &eval, w, fit_thrust)?;
        let jtj = j.transpose() * &j;
        let grad = j.transpose() * &eval.residuals;
        let cost = eval.residuals.norm_squared();
        let converged;
        loop {
            let mut a = jtj.clone();
            for d in 0..a.nrows() {
                a[(d, d)] *= 1.0 + lambda;
            }
            let Some(step) = a.lu().solve(&(-&grad)) else {
                return Err(CalibrationError::FitFailed {
                    reason: FitProblem::Singular,
                }
                .into());
            };
            let mut next = Params {
                k: p.k + step[0],
                s: if fit_thrust { p.s + step[1] } else { p.s },
                offset: p.offset + step[step.len() - 1],
            };
            // K stays >= 0 and the scale inside its range: a step past a bound goes a tenth of
            // the way to it instead.
            if next.k < 0.0 {
                next.k = 0.1 * p.k;
            }
            let (s_lo, s_hi) = THRUST_SCALE_RANGE;
            if next.s < s_lo || next.s > s_hi {
                next.s = p.s + 0.1 * (next.s.clamp(s_lo, s_hi) - p.s);
            }
            let small = (next.k - p.k).abs() <= 1e-10 * p.k.max(1e-9)
                && (next.s - p.s).abs() <= 1e-10
                && (next.offset - p.offset).abs() <= 1e-10;
            let trial = match model.evaluate(next, w) {
                Ok(Some(e)) => Some(e),
                // A trial the engine cannot fly (too stiff) or that reaches no apex: shorter.
                Ok(None) | Err(Error::TooStiff { .. } | Error::Diverged { .. }) => None,
                Err(e) => return Err(e),
            };
            match trial {
                Some(e) if e.residuals.norm_squared() <= cost => {
                    p = next;
                    eval = e;
                    lambda = (lambda / 10.0).max(1e-12);
                    converged = small;
                    break;
                }
                _ if small || lambda > 1e12 => {
                    converged = true;
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if converged {
            let jacobian = model.jacobian(p, &eval, w, fit_thrust)?;
            return Ok(Solved {
                p,
                eval,
                jacobian,
                iterations: iteration,
            });
        }
    }
    Err(unfit())
}

/// Fits the engine's flight to an altimeter log: `K` (kg/m at the site), the time offset of
/// the log and, with [`LogFitOptions::fit_thrust`], a thrust scale (the curve times `s`,
/// masses kept).
///
/// - **Heights** are above the pad, as altimeters log them (zeroed at the pad); a log whose
///   lowest height before its apogee is above [`NEAR_PAD_M`] and a tenth of the apogee is
///   refused ([`CalibrationError::NotFromThePad`]).
/// - **Time origin.** An altimeter's `t = 0` is its launch detection (some log the pad before
///   it at negative times), not ignition, so the offset `tau` (engine time = log time +
///   `tau`) is a parameter of the fit. It starts where the log and the engine's flight first
///   climb through half the log's highest height (linear between log samples, the engine's
///   height interpolant), with `K` first matched to that height ([`calibrate_apogee`]).
/// - **Coast phase.** The samples from [`BURNOUT_GUARD_S`] after the model's burnout to the
///   log's highest sample (the apogee as logged; after it the descent is under recovery). The
///   window is chosen with the starting offset and chosen again once from the fitted one (and
///   refitted if it changed). The engine's height at a log time is the cubic Hermite
///   interpolant of its trajectory nodes, continued past the apex by its Taylor parabola.
/// - **Fit.** Levenberg–Marquardt on the residuals `h_model(t_i + tau) - h_i`, derivatives by
///   central differences of the engine (`K`, `s`) and from the velocity (`tau`).
/// - **Uncertainty.** The covariance `s^2 (J^T J)^-1` with `s^2 = RSS / (n - p)`: standard
///   uncertainties for independent noise of equal variance (a barometric sensor's noise; a
///   lag or a model error shows as residuals with structure, not as a larger sigma).
///
/// # Errors
/// [`validate_log`]'s errors; [`CalibrationError::NoClimb`],
/// [`CalibrationError::NotFromThePad`], [`CalibrationError::TooFewCoastSamples`], [`CalibrationError::FitFailed`];
/// [`calibrate_apogee`]'s errors for the starting `K` (the log's apogee above the vacuum
/// apogee without a thrust scale); invalid mass, diameter, motor or settings.
pub fn calibrate_log(
    motor: &Motor,
    site: &LaunchSite,
    config: &FlightConfig,
    liftoff_mass_kg: f64,
    (times_s, heights_m): (&[f64], &[f64]),
    options: LogFitOptions,
    diameter_m: Option<f64>,
) -> Result<LogCalibration> {
    validate_log(times_s, heights_m)?;
    check_diameter(diameter_m)?;
    let base = FlightModel::new(motor, site, config)?;
    let i_top = (0..heights_m.len())
        .max_by(|&a, &b| heights_m[a].total_cmp(&heights_m[b]))
        .unwrap_or(0);
    let top = heights_m[i_top];
    if top <= 0.0 {
        return Err(CalibrationError::NoClimb { highest_m: top }.into());
    }
    let lowest = heights_m[..=i_top]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if lowest > NEAR_PAD_M.max(NEAR_PAD_FRACTION * top) {
        return Err(CalibrationError::NotFromThePad {
            lowest_m: lowest,
            highest_m: top,
        }
        .into());
    }
    let model = LogModel {
        motor,
        site,
        config,
        base: &base,
        mass_kg: liftoff_mass_kg,
    };
    // The start: K matched to the logged apogee (with a thrust scale, a log above the vacuum
    // apogee starts from a stronger motor).
    let mut s0 = 1.0;
    let k0 = loop {
        let start = if s0 == 1.0 {
            k_for_apogee(&base, liftoff_mass_kg, top)
        } else {
            let scaled = FlightModel::new(&motor.with_thrust_scaled(s0)?, site, config)?;
            k_for_apogee(&scaled, liftoff_mass_kg, top)
        };
        match start {
            Ok((k, _, _)) => break k,
            Err(Error::Calibration(CalibrationError::AboveVacuumApogee {
                apogee_m,
                vacuum_apogee_m,
            })) if options.fit_thrust && s0 < THRUST_SCALE_RANGE.1 => {
                s0 = (s0 * 1.25 * (apogee_m / vacuum_apogee_m)).min(THRUST_SCALE_RANGE.1);
            }
            Err(e) => return Err(e),
        }
    };
    let traj = model
        .trajectory(k0, s0)?
        .ok_or(CalibrationError::FitFailed {
            reason: FitProblem::NotConverged,
        })?;
    let half = 0.5 * top;
    let i_half = heights_m.iter().position(|&h| h >= half).unwrap_or(i_top);
    let log_half = if i_half == 0 {
        times_s[0]
    } else {
        let (t0, t1) = (times_s[i_half - 1], times_s[i_half]);
        let (h0, h1) = (heights_m[i_half - 1], heights_m[i_half]);
        t0 + (t1 - t0) * (half - h0) / (h1 - h0)
    };
    let engine_half = time_at_height(&traj, half).unwrap_or(0.0);
    // Burnout is the end of the thrust curve for every rocket (a thrust scale keeps it).
    let t_b = motor.curve.burn_time_s();
    let mut p = Params {
        k: k0,
        s: s0,
        offset: engine_half - log_half,
    };
    let mut window = Window::select(times_s, heights_m, i_top, t_b, p.offset);
    let mut solved = None;
    for _ in 0..2 {
        if window.times.len() < MIN_COAST_SAMPLES {
            return Err(CalibrationError::TooFewCoastSamples {
                found: window.times.len(),
                needed: MIN_COAST_SAMPLES,
                from_s: t_b + BURNOUT_GUARD_S - p.offset,
                to_s: times_s[i_top],
            }
            .into());
        }
        let s = levenberg_marquardt(&model, &window, p, options.fit_thrust)?;
        p = s.p;
        let again = Window::select(times_s, heights_m, i_top, t_b, p.offset);
        let same = again.from == window.from;
        solved = Some(s);
        if same {
            break;
        }
        window = again;
    }
    let Some(solved) = solved else {
        return Err(CalibrationError::FitFailed {
            reason: FitProblem::NotConverged,
        }
        .into());
    };
    let n = window.times.len();
    let j = &solved.jacobian;
    let cols = j.ncols();
    let rss = solved.eval.residuals.norm_squared();
    let s2 = rss / (n - cols) as f64;
    let cov = (j.transpose() * j)
        .try_inverse()
        .ok_or(CalibrationError::FitFailed {
            reason: FitProblem::Singular,
        })?
        * s2;
    let sigma = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let k = Estimate {
        value: p.k,
        sigma: sigma(0),
    };
    let rho = base.site_density_kg_m3();
    let flight = model.flight(p.k, p.s, false)?;
    Ok(LogCalibration {
        k_site_kg_m: k,
        diameter_m,
        cd: diameter_m.map(|d| Estimate {
            value: drag_coefficient(rho, d, k.value),
            sigma: drag_coefficient(rho, d, k.sigma),
        }),
        thrust_scale: options.fit_thrust.then(|| Estimate {
            value: p.s,
            sigma: sigma(1),
        }),
        time_offset_s: Estimate {
            value: p.offset,
            sigma: sigma(cols - 1),
        },
        // 0 where a sigma is 0 (a log the model fits exactly): never NaN.
        k_thrust_correlation: options.fit_thrust.then(|| {
            let scale = sigma(0) * sigma(1);
            if scale > 0.0 {
                cov[(0, 1)] / scale
            } else {
                0.0
            }
        }),
        site_density_kg_m3: rho,
        observed_apogee_m: top,
        observed_apogee_time_s: times_s[i_top],
        window_s: (window.times[0], window.times[n - 1]),
        rms_m: (rss / n as f64).sqrt(),
        iterations: solved.iterations,
        residuals: window
            .times
            .iter()
            .zip(&window.heights)
            .zip(&solved.eval.model)
            .map(|((&t, &h), &m)| Residual {
                time_s: t,
                observed_m: h,
                model_m: m,
            })
            .collect(),
        flight,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, h: f64, v: f64, a: f64) -> Sample {
        Sample {
            time_s: t,
            h_m: h,
            v_m_s: v,
            a_m_s2: a,
            mass_kg: 1.0,
            mach: 0.0,
        }
    }

    /// A vacuum coast `h = 100 t - g t^2 / 2` sampled every 0.5 s to its apex: the height
    /// interpolant is exact for it (a quadratic), and so is the parabola beyond the apex.
    #[test]
    fn state_at_is_exact_on_a_vacuum_coast() {
        let g = 9.80665;
        let t_s = 100.0 / g;
        let mut traj: Vec<Sample> = (0..20)
            .map(f64::from)
            .map(|i| 0.5 * i)
            .filter(|&t| t < t_s)
            .map(|t| sample(t, 100.0 * t - 0.5 * g * t * t, 100.0 - g * t, -g))
            .collect();
        traj.push(sample(t_s, 0.5 * 100.0 * t_s, 0.0, -g));
        for t in [0.25, 3.3, 7.77, t_s - 0.01, t_s + 0.4, t_s + 1.5] {
            let (h, v) = state_at(&traj, t);
            assert!((h - (100.0 * t - 0.5 * g * t * t)).abs() < 1e-9, "{t}: {h}");
            assert!((v - (100.0 - g * t)).abs() < 1e-9, "{t}: {v}");
        }
        let t = time_at_height(&traj, 300.0).unwrap();
        let exact = (100.0 - (100.0f64 * 100.0 - 2.0 * g * 300.0).sqrt()) / g;
        assert!((t - exact).abs() < 1e-9, "{t} {exact}");
        assert_eq!(time_at_height(&traj, 1e4), None);
    }

    #[test]
    fn logs_are_checked() {
        let t: Vec<f64> = (0..12).map(f64::from).collect();
        let h = vec![1.0; 12];
        assert_eq!(validate_log(&t, &h), Ok(()));
        let short = validate_log(&t[..9], &h[..9]).unwrap_err();
        assert_eq!(
            short.to_string(),
            format!("the log has 9 samples: allowed 10 to {MAX_LOG_SAMPLES}")
        );
        let mut back = t.clone();
        back[5] = 3.5;
        assert_eq!(
            validate_log(&back, &h).unwrap_err(),
            Error::Calibration(CalibrationError::InvalidSample {
                index: 5,
                time_s: 3.5,
                height_m: 1.0,
                problem: SampleProblem::TimeNotIncreasing,
            })
        );
        let mut nan = h.clone();
        nan[2] = f64::NAN;
        assert!(
            validate_log(&t, &nan)
                .unwrap_err()
                .to_string()
                .starts_with("log sample 2 (t = 2 s, h = NaN m): time and height must be finite")
        );
        assert!(matches!(
            validate_log(&t, &h[..11]),
            Err(Error::Calibration(CalibrationError::LengthMismatch {
                times: 12,
                heights: 11
            }))
        ));
    }
}
