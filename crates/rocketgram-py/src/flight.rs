//! `flight()`: apogee and time to apogee of one rocket, as `FlightResult`.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::{Drag, FlightStatus, FlightWarning, Named, Rocket, Sample};

use crate::arrays::vector;
use crate::config::Settings;
use crate::error::{PyRocketgramError, invalid};
use crate::motor::PyMotor;

/// The sampled trajectory of a flight: one value per integration node, shape ``(n,)`` each.
#[pyclass(module = "rocketgram._core", name = "Trajectory", frozen)]
pub struct PyTrajectory {
    samples: Vec<Sample>,
}

impl PyTrajectory {
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&Sample) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.samples.iter().map(f).collect();
        vector(py, &v)
    }
}

#[pymethods]
impl PyTrajectory {
    /// Time from ignition, s.
    #[getter]
    fn t_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.time_s)
    }
    /// Height above the site, m.
    #[getter]
    fn h_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.h_m)
    }
    /// Velocity, m/s.
    #[getter]
    fn v_m_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.v_m_s)
    }
    /// Acceleration, m/s².
    #[getter]
    fn a_m_s2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.a_m_s2)
    }
    /// Mass, kg.
    #[getter]
    fn mass_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.mass_kg)
    }
    /// Mach number.
    #[getter]
    fn mach<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.mach)
    }
    fn __len__(&self) -> usize {
        self.samples.len()
    }
}

/// The result of :func:`rocketgram.flight`: the same numbers as ``rocketgram flight --json``.
#[pyclass(module = "rocketgram._core", name = "FlightResult", frozen, get_all)]
pub struct PyFlightResult {
    /// The motor's designation.
    designation: String,
    /// ``"fm"``, ``"curve"`` or ``"atmosphere"``.
    model: &'static str,
    /// ``"apex"``, ``"no_liftoff"`` (thrust never exceeds the weight) or
    /// ``"sinks_before_burnout"``.
    status: &'static str,
    /// Liftoff mass, kg.
    liftoff_mass_kg: f64,
    /// ``K = rho(site) A Cd`` at the site, kg/m.
    k_site_kg_m: f64,
    /// Site altitude, m.
    site_altitude_m: f64,
    /// Air density at the site, kg/m³.
    site_density_kg_m3: f64,
    /// Liftoff time ``t_0`` (thrust first exceeds weight), s.
    t_0: f64,
    /// Burnout time ``t_B``, s.
    t_b: f64,
    /// Height at burnout ``h_B``, m.
    h_b: f64,
    /// Velocity at burnout ``v_B``, m/s.
    v_b: f64,
    /// Time of the apex ``t_S``, s from ignition.
    t_s: f64,
    /// Apex height above the site ``h_S``, m.
    h_s: f64,
    /// Largest velocity, m/s.
    max_velocity_m_s: f64,
    /// Largest Mach number.
    max_mach: f64,
    /// Liftoff thrust-to-weight ``F_avg / (m g)``.
    thrust_to_weight: f64,
    /// Ideal ejection delay ``t_S - t_B``, s.
    ideal_delay_s: f64,
    /// The nearest delay the motor is sold with, s (None if none known).
    nearest_delay_s: Option<f64>,
    /// ``nearest - ideal``, s: positive means the charge fires after the apex.
    delay_error_s: Option<f64>,
    /// ``(kind, value)`` pairs: ``("low_thrust_to_weight", ratio)`` below 5,
    /// ``("high_mach_constant_drag", mach)`` above Mach 0.8.
    warnings: Vec<(&'static str, f64)>,
    /// The sampled trajectory if asked for (``trajectory=True``), else None.
    trajectory: Option<Py<PyTrajectory>>,
    /// With ``cd_uncertainty`` or ``mass_uncertainty``: the apogee range ``(low, high,
    /// method)``, m; method ``"corners"``, ``"edge_search"`` or ``"sampled"``. Else None.
    apogee_range_m: Option<(f64, f64, &'static str)>,
    /// The apex-time range, s, as ``apogee_range_m``.
    apex_time_range_s: Option<(f64, f64, &'static str)>,
    /// The ideal-delay range, s, as ``apogee_range_m``.
    ideal_delay_range_s: Option<(f64, f64, &'static str)>,
}

fn warning_pair(w: &FlightWarning) -> (&'static str, f64) {
    match *w {
        FlightWarning::LowThrustToWeight { ratio } => ("low_thrust_to_weight", ratio),
        FlightWarning::HighMachConstantDrag { mach } => ("high_mach_constant_drag", mach),
    }
}

#[pymethods]
impl PyFlightResult {
    fn __repr__(&self) -> String {
        format!(
            "FlightResult({:?}, status={:?}, h_s={:.2} m, t_s={:.3} s, ideal_delay_s={:.2})",
            self.designation, self.status, self.h_s, self.t_s, self.ideal_delay_s
        )
    }
}

/// How the drag was given: `k`, or `diameter` with `cd` (of one rocket, or arrays of many).
pub(crate) enum DragGiven<T> {
    /// The drag parameter `K`.
    K(T),
    /// Body diameter and drag coefficient.
    Body(T, T),
}

/// Which of the keyword arguments give the drag: `k` alone, or `diameter` with `cd`; any other
/// combination is an error naming the argument to fix (for `flight` and `flights`).
pub(crate) fn drag_given<T>(
    diameter: Option<T>,
    cd: Option<T>,
    k: Option<T>,
) -> Result<DragGiven<T>, PyRocketgramError> {
    match (k, diameter, cd) {
        (Some(k), None, None) => Ok(DragGiven::K(k)),
        (None, Some(diameter), Some(cd)) => Ok(DragGiven::Body(diameter, cd)),
        (Some(_), _, _) => Err(invalid(
            "k",
            "give the drag either as k, or as diameter with cd, not both",
        )),
        (None, Some(_), None) => Err(invalid("cd", "diameter needs cd (the drag coefficient)")),
        (None, None, Some(_)) => Err(invalid(
            "diameter",
            "cd needs diameter (the body diameter, m)",
        )),
        (None, None, None) => Err(invalid(
            "k",
            "give the drag as k (kg/m), or as diameter (m) with cd",
        )),
    }
}

/// The drag from the keyword arguments.
fn drag_of(
    diameter: Option<f64>,
    cd: Option<f64>,
    k: Option<f64>,
) -> Result<Drag, PyRocketgramError> {
    Ok(match drag_given(diameter, cd, k)? {
        DragGiven::K(k) => Drag::K(k),
        DragGiven::Body(diameter_m, cd) => Drag::Body { diameter_m, cd },
    })
}

/// Apogee and time to apogee of one rocket on one motor.
///
/// Integrates the vertical flight (``physics.md`` §2–4) with the engine's default steps and
/// finds the apex by Newton's method; the same computation as ``rocketgram flight``.
///
/// Parameters
/// ----------
/// motor : Motor
///     From :meth:`Catalog.find` or :func:`read_motor_file`.
/// mass : float
///     Liftoff mass with the motor loaded, kg.
/// diameter : float, optional
///     Body (reference) diameter, m; needs ``cd``.
/// cd : float, optional
///     Drag coefficient ``Cd`` of the body.
/// k : float, optional
///     Drag parameter ``K = rho A Cd`` at the site, kg/m (instead of ``diameter`` and ``cd``).
/// site_altitude : float, default 0.0
///     Launch-site altitude above sea level, m.
/// model : {"atmosphere", "curve", "fm"}, default "atmosphere"
///     ``fm``: Fehskens–Malewicki closed form; ``curve``: real thrust curve, constant density
///     and gravity; ``atmosphere``: plus the standard atmosphere and inverse-square gravity.
/// temperature_offset : float, default 0.0
///     Temperature offset of the day from the standard atmosphere, K.
/// g0 : float, default 9.80665
///     Standard gravity, m/s².
/// gravity : {"constant", "inverse_square"}, optional
///     Gravity model; default inverse-square for ``atmosphere``, constant otherwise.
/// rho : float, optional
///     Air density for ``K`` from ``diameter``/``cd`` and for the constant-density models,
///     kg/m³; default the standard atmosphere at the site.
/// steps : int, optional
///     RK4 steps of the coast phase; default the engine's (chosen for 1e-7 accuracy).
/// segment_steps : int, optional
///     RK4 steps on every thrust-curve segment; default the engine's.
/// trajectory : bool, default False
///     Also return the sampled trajectory (:class:`Trajectory`).
/// cd_table : str, os.PathLike or DragTable, optional
///     A ``Cd(Mach)`` table instead of ``cd`` (needs ``diameter``; ``K`` uses its low-Mach
///     ``Cd``), see :func:`read_drag_table`.
/// cd_uncertainty : float or str, optional
///     ``Cd ±`` this (absolute; with ``k``: ``K ±``), or ``"10%"``: adds the ranges.
/// mass_uncertainty : float or str, optional
///     Mass ``±`` this (kg, ``"50g"``), or ``"2%"``: adds the ranges.
///
/// Returns
/// -------
/// FlightResult
///
/// Raises
/// ------
/// InvalidValueError
///     A value out of range (the message names it and the allowed range), or a bad option.
/// IntegrationError
///     The integration diverged or the apex search did not converge.
///
/// Examples
/// --------
/// >>> r = rocketgram.flight(motor, mass=4.5, diameter=0.12, cd=0.75)  # doctest: +SKIP
/// >>> round(r.h_s)  # doctest: +SKIP
#[pyfunction]
#[pyo3(signature = (motor, *, mass, diameter = None, cd = None, k = None, trajectory = false,
    cd_table = None, cd_uncertainty = None, mass_uncertainty = None, **settings))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn flight(
    py: Python<'_>,
    motor: &PyMotor,
    mass: f64,
    diameter: Option<f64>,
    cd: Option<f64>,
    k: Option<f64>,
    trajectory: bool,
    cd_table: Option<Bound<'_, PyAny>>,
    cd_uncertainty: Option<crate::guide::Given>,
    mass_uncertainty: Option<crate::guide::Given>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFlightResult> {
    let Settings { site, mut config } = Settings::from_kwargs("flight", settings)?;
    let table = cd_table
        .map(|t| crate::guide::table_of(py, &t))
        .transpose()?;
    let cd = match (&table, cd) {
        (Some(_), Some(_)) => {
            return Err(invalid("cd_table", "give either cd or cd_table, not both").into());
        }
        (Some(t), None) => {
            config.drag_shape = Some(t.power_off.shape());
            Some(t.power_off.cd_low_mach())
        }
        (None, cd) => cd,
    };
    let rocket = Rocket {
        liftoff_mass_kg: mass,
        drag: drag_of(diameter, cd, k)?,
    };
    let cd_amount = cd_uncertainty
        .map(|g| g.amount("cd_uncertainty", rocketgram_io::units::number))
        .transpose()?;
    let mass_amount = mass_uncertainty
        .map(|g| g.amount("mass_uncertainty", rocketgram_io::units::mass_kg))
        .transpose()?;
    let core_motor = &motor.motor;
    let (prepared, flight, range) = py
        .detach(|| -> rocketgram_io::Result<_> {
            let prepared = motor.prepared(&site, &config)?;
            let flight = prepared.simulate(&rocket, trajectory)?;
            let range = match rocketgram_io::rocket_file::uncertainty_box(
                &rocket,
                flight.k_site_kg_m,
                cd_amount,
                mass_amount,
            )? {
                Some((m, k)) if flight.apex.status == FlightStatus::Apex => {
                    rocketgram_core::guide::apex_range(&prepared, m, k)?
                }
                _ => None,
            };
            Ok((prepared, flight, range))
        })
        .map_err(PyRocketgramError::from)?;
    let iv = |i: rocketgram_core::guide::Interval| {
        (i.low, i.high, rocketgram_core::Named::name(i.method))
    };
    let a = flight.apex;
    let trajectory = if trajectory {
        Some(Py::new(
            py,
            PyTrajectory {
                samples: flight.trajectory,
            },
        )?)
    } else {
        None
    };
    Ok(PyFlightResult {
        designation: core_motor.designation.clone(),
        model: prepared.model().name(),
        status: a.status.name(),
        liftoff_mass_kg: flight.liftoff_mass_kg,
        k_site_kg_m: flight.k_site_kg_m,
        site_altitude_m: site.altitude_m,
        site_density_kg_m3: prepared.site_density_kg_m3(),
        t_0: a.t_0,
        t_b: a.t_b,
        h_b: a.h_b,
        v_b: a.v_b,
        t_s: a.t_s,
        h_s: a.h_s,
        max_velocity_m_s: a.max_velocity_m_s,
        max_mach: a.max_mach,
        thrust_to_weight: a.thrust_to_weight,
        ideal_delay_s: flight.ideal_delay_s,
        nearest_delay_s: flight.nearest_delay_s,
        delay_error_s: flight.delay_error_s,
        warnings: flight.warnings.iter().map(warning_pair).collect(),
        trajectory,
        apogee_range_m: range.map(|r| iv(r.apogee_m)),
        apex_time_range_s: range.map(|r| iv(r.apex_time_s)),
        ideal_delay_range_s: range.map(|r| iv(r.coast_time_s)),
    })
}

/// Air density of the U.S. Standard Atmosphere 1976 at geometric altitudes.
///
/// Parameters
/// ----------
/// altitude_m : sequence of float
///     Geometric altitudes above sea level, m.
/// temperature_offset : float, default 0.0
///     Temperature offset of the day from the standard atmosphere, K (-100 to 100).
///
/// Returns
/// -------
/// numpy.ndarray
///     Density, kg/m³, shape ``(n,)`` (1.225 at sea level on a standard day).
///
/// Raises
/// ------
/// InvalidValueError
///     The temperature offset is out of range, or an altitude is not finite.
#[pyfunction]
#[pyo3(signature = (altitude_m, *, temperature_offset = 0.0))]
pub fn standard_density(
    py: Python<'_>,
    altitude_m: Vec<f64>,
    temperature_offset: f64,
) -> PyResult<Bound<'_, PyArray1<f64>>> {
    let atmosphere = rocketgram_core::StandardAtmosphere::new(temperature_offset)
        .map_err(PyRocketgramError::from)?;
    if let Some(bad) = altitude_m.iter().find(|h| !h.is_finite()) {
        return Err(invalid("altitude_m", format!("altitude_m = {bad} must be finite")).into());
    }
    let rho: Vec<f64> = altitude_m.iter().map(|&h| atmosphere.density(h)).collect();
    Ok(vector(py, &rho))
}
