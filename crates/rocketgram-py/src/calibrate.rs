//! `calibrate()`: the `K` (and `Cd`) that reproduces a flight, from its apogee or an altimeter
//! log, as `Calibration` (the numbers of `rocketgram calibrate --json`).

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::Named;
use rocketgram_core::calibrate::{LogFitOptions, Residual, calibrate_apogee, calibrate_log};
use rocketgram_io::altimeter_log::{HeightUnit, LogFormat, TimeUnit, read_altimeter_log};

use crate::arrays::vector;
use crate::config::Settings;
use crate::error::{PyRocketgramError, invalid};
use crate::guide::Given;
use crate::motor::PyMotor;

/// An altimeter log as Python gives it: a file, or the times (s) and heights (m) as arrays.
#[derive(FromPyObject)]
pub enum LogGiven {
    /// `(times, heights)`.
    Arrays(Vec<f64>, Vec<f64>),
    /// A path.
    Path(PathBuf),
}

/// One quantity of the fitted samples as an array.
fn column(py: Python<'_>, residuals: &[Residual], f: fn(&Residual) -> f64) -> Py<PyArray1<f64>> {
    vector(py, &residuals.iter().map(f).collect::<Vec<_>>()).unbind()
}

/// The result of :func:`rocketgram.calibrate`.
#[pyclass(module = "rocketgram._core", name = "Calibration", frozen, get_all)]
pub struct PyCalibration {
    /// The motor's designation.
    designation: String,
    /// ``"fm"``, ``"curve"`` or ``"atmosphere"``.
    model: &'static str,
    /// ``"apogee"`` (matched to an observed apogee) or ``"log"`` (fitted to a log).
    method: &'static str,
    /// Liftoff mass, kg.
    liftoff_mass_kg: f64,
    /// Site altitude, m.
    site_altitude_m: f64,
    /// The density that converts between ``K`` and ``Cd``, kg/m³.
    site_density_kg_m3: f64,
    /// The calibrated drag parameter at the site, kg/m.
    k_site_kg_m: f64,
    /// Its standard uncertainty, kg/m (``None`` for an apogee match).
    k_sigma_kg_m: Option<f64>,
    /// The body diameter given, m.
    diameter_m: Option<f64>,
    /// ``Cd`` of that diameter (``None`` without a diameter): give it to ``flight`` and
    /// ``guide`` at the same site and settings.
    cd: Option<f64>,
    /// Its standard uncertainty (``None`` for an apogee match or without a diameter).
    cd_sigma: Option<f64>,
    /// The fitted thrust scale (``fit_thrust=True``), else ``None``.
    thrust_scale: Option<f64>,
    /// Its standard uncertainty.
    thrust_scale_sigma: Option<f64>,
    /// Engine time (s from ignition) of the log's ``t = 0`` (``None`` for an apogee match).
    time_offset_s: Option<f64>,
    /// Its standard uncertainty, s.
    time_offset_sigma_s: Option<f64>,
    /// The apogee matched, or the log's highest sample, m.
    observed_apogee_m: f64,
    /// The apex without drag, m (apogee match only).
    vacuum_apogee_m: Option<f64>,
    /// The engine's apogee at the calibrated values, m.
    apogee_m: f64,
    /// Its apex time, s from ignition.
    apex_time_s: f64,
    /// Its ideal ejection delay, s.
    ideal_delay_s: f64,
    /// Root mean square of the fit's residuals, m (log only).
    rms_m: Option<f64>,
    /// Levenberg–Marquardt iterations (log only).
    iterations: Option<u32>,
    /// First and last log time of the fitted coast window, s (log only).
    window_s: Option<(f64, f64)>,
    /// Log times of the fitted samples, s (empty for an apogee match).
    fit_t_s: Py<PyArray1<f64>>,
    /// Logged heights of the fitted samples, m.
    fit_observed_m: Py<PyArray1<f64>>,
    /// The fitted model's heights at those samples, m.
    fit_model_m: Py<PyArray1<f64>>,
}

#[pymethods]
impl PyCalibration {
    fn __repr__(&self) -> String {
        let cd = self.cd.map_or_else(String::new, |c| format!(", cd={c:.4}"));
        format!(
            "Calibration({:?}, method={:?}, k_site_kg_m={:.6}{cd})",
            self.designation, self.method, self.k_site_kg_m
        )
    }
}

/// The drag of a flight that happened: the ``K`` (and ``Cd`` for ``diameter``) with which the
/// engine reproduces an observed apogee, or that fits an altimeter log over the coast.
///
/// With ``apogee``: a bracketing root search on the apogee, which falls with ``K`` (errors when
/// the apogee is above the vacuum apogee or below what ``K`` = 1 kg/m gives). With ``log``: a
/// least-squares fit of ``K``, the log's time offset (its ``t = 0`` is launch detection, not
/// ignition) and, with ``fit_thrust``, a thrust scale, to the samples from burnout to the
/// log's highest one, with standard uncertainties from ``s² (JᵀJ)⁻¹``; the same computation
/// as ``rocketgram calibrate``.
///
/// Parameters
/// ----------
/// motor : Motor
///     The motor flown, from :meth:`Catalog.find` or :func:`read_motor_file`.
/// mass : float or str
///     Liftoff mass with the motor loaded: kg, or text with a unit (``"1.45kg"``, ``"51oz"``).
/// apogee : float or str, optional
///     Observed apogee above the pad: m, or text (``"2100ft"``).
/// log : str, os.PathLike or (array, array), optional
///     An altimeter log: a CSV file of time and altitude above the pad (header units such as
///     ``Altitude (ft)``), or the times (s) and heights (m) as two arrays.
/// diameter : float or str, optional
///     Body diameter for the ``Cd``: m, or text (``"54mm"``).
/// fit_thrust : bool, default False
///     Also fit a factor on the thrust curve (log only).
/// log_time_unit : {"s", "ms"}, optional
///     The log's time unit when its header does not say (default s).
/// log_altitude_unit : {"m", "ft"}, optional
///     The log's altitude unit when its header does not say.
/// site_altitude, model, temperature_offset, g0, gravity, rho, steps, segment_steps
///     The flight settings of :func:`flight`.
///
/// Returns
/// -------
/// Calibration
///
/// Raises
/// ------
/// InvalidValueError
///     A value out of range, an apogee no ``K`` reaches (``parameter`` ``"apogee"``), a rocket
///     that does not lift off (``"mass"``), a log the fit cannot use or a malformed log file
///     (naming the line and the column).
/// IntegrationError
///     The fit did not converge, or cannot tell its parameters apart.
///
/// Examples
/// --------
/// >>> c = rocketgram.calibrate(motor, mass="1.45kg", apogee="640m", diameter="54mm")  # doctest: +SKIP
/// >>> rocketgram.flight(other, mass=2.1, diameter=0.054, cd=c.cd)  # doctest: +SKIP
#[pyfunction]
#[pyo3(signature = (motor, *, mass, apogee = None, log = None, diameter = None,
    fit_thrust = false, log_time_unit = None, log_altitude_unit = None, **settings))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn calibrate(
    py: Python<'_>,
    motor: &PyMotor,
    mass: Given,
    apogee: Option<Given>,
    log: Option<LogGiven>,
    diameter: Option<Given>,
    fit_thrust: bool,
    log_time_unit: Option<String>,
    log_altitude_unit: Option<String>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyCalibration> {
    let Settings { site, config } = Settings::from_kwargs("calibrate", settings)?;
    let mass = mass.si("mass", rocketgram_io::units::mass_kg)?;
    let diameter = diameter
        .map(|d| d.si("diameter", rocketgram_io::units::diameter_m))
        .transpose()?;
    let core_motor = &motor.motor;
    let model = motor
        .prepared(&site, &config)
        .map_err(PyRocketgramError::from)?;
    let base = |method| PyCalibration {
        designation: core_motor.designation.clone(),
        model: config.model.name(),
        method,
        liftoff_mass_kg: mass,
        site_altitude_m: site.altitude_m,
        site_density_kg_m3: model.site_density_kg_m3(),
        k_site_kg_m: 0.0,
        k_sigma_kg_m: None,
        diameter_m: diameter,
        cd: None,
        cd_sigma: None,
        thrust_scale: None,
        thrust_scale_sigma: None,
        time_offset_s: None,
        time_offset_sigma_s: None,
        observed_apogee_m: 0.0,
        vacuum_apogee_m: None,
        apogee_m: 0.0,
        apex_time_s: 0.0,
        ideal_delay_s: 0.0,
        rms_m: None,
        iterations: None,
        window_s: None,
        fit_t_s: vector(py, &[]).unbind(),
        fit_observed_m: vector(py, &[]).unbind(),
        fit_model_m: vector(py, &[]).unbind(),
    };
    match (apogee, log) {
        (Some(a), None) => {
            if fit_thrust {
                return Err(invalid("fit_thrust", "fit_thrust needs a log, not an apogee").into());
            }
            let apogee = a.si("apogee", rocketgram_io::units::length_m)?;
            let c = py
                .detach(|| calibrate_apogee(&model, mass, apogee, diameter))
                .map_err(PyRocketgramError::from)?;
            Ok(PyCalibration {
                k_site_kg_m: c.k_site_kg_m,
                cd: c.cd,
                observed_apogee_m: c.observed_apogee_m,
                vacuum_apogee_m: Some(c.vacuum_apogee_m),
                apogee_m: c.flight.apex.h_s,
                apex_time_s: c.flight.apex.t_s,
                ideal_delay_s: c.flight.ideal_delay_s,
                ..base("apogee")
            })
        }
        (None, Some(given)) => {
            let time_unit = log_time_unit
                .as_deref()
                .map(TimeUnit::from_name)
                .transpose()
                .map_err(PyRocketgramError::from)?;
            let altitude_unit = log_altitude_unit
                .as_deref()
                .map(HeightUnit::from_name)
                .transpose()
                .map_err(PyRocketgramError::from)?;
            let options = LogFitOptions { fit_thrust };
            let fit = py
                .detach(|| -> rocketgram_io::Result<_> {
                    let (times, heights) = match given {
                        LogGiven::Arrays(t, h) => (t, h),
                        LogGiven::Path(path) => {
                            let format = LogFormat {
                                time_unit,
                                altitude_unit,
                                ..LogFormat::default()
                            };
                            let log = read_altimeter_log(&path, &format)?;
                            (log.times_s, log.heights_m)
                        }
                    };
                    Ok(calibrate_log(
                        core_motor,
                        &site,
                        &config,
                        mass,
                        (&times, &heights),
                        options,
                        diameter,
                    )?)
                })
                .map_err(PyRocketgramError::from)?;
            let a = fit.flight.apex;
            Ok(PyCalibration {
                k_site_kg_m: fit.k_site_kg_m.value,
                k_sigma_kg_m: Some(fit.k_site_kg_m.sigma),
                cd: fit.cd.map(|c| c.value),
                cd_sigma: fit.cd.map(|c| c.sigma),
                thrust_scale: fit.thrust_scale.map(|s| s.value),
                thrust_scale_sigma: fit.thrust_scale.map(|s| s.sigma),
                time_offset_s: Some(fit.time_offset_s.value),
                time_offset_sigma_s: Some(fit.time_offset_s.sigma),
                observed_apogee_m: fit.observed_apogee_m,
                apogee_m: a.h_s,
                apex_time_s: a.t_s,
                ideal_delay_s: fit.flight.ideal_delay_s,
                rms_m: Some(fit.rms_m),
                iterations: Some(fit.iterations),
                window_s: Some(fit.window_s),
                fit_t_s: column(py, &fit.residuals, |r| r.time_s),
                fit_observed_m: column(py, &fit.residuals, |r| r.observed_m),
                fit_model_m: column(py, &fit.residuals, |r| r.model_m),
                ..base("log")
            })
        }
        (Some(_), Some(_)) => Err(invalid("apogee", "give either apogee or log, not both").into()),
        (None, None) => Err(invalid(
            "apogee",
            "give the observed apogee (apogee=) or an altimeter log (log=)",
        )
        .into()),
    }
}
