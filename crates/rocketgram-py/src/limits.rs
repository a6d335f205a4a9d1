//! `limits()`: the safety limits of one motor under a waiver ceiling, as `CeilingLimits`
//! ([`rocketgram_core::ceiling`]); the same computation as `rocketgram limits`.

use pyo3::prelude::*;
use rocketgram_core::ceiling::{CdMargin, CeilingOptions, MassWindow, SafeMass, ceiling_limits};
use rocketgram_core::{FlightConfig, FlightModel, Model, Named};
use rocketgram_io::rocket_file::{
    LaunchOverrides, RocketValues, launch_conditions, rocket_on_motor,
};
use rocketgram_io::units;

use crate::error::{PyRocketgramError, invalid};
use crate::guide::{Given, PyRocket, opt_si};
use crate::motor::PyMotor;
use crate::nomogram::{PyDelayLine, PyLevelLine, chart_options, delay_line, level_line};

/// An optional number as Python shows it.
fn py_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "None".to_owned(), |x| format!("{x}"))
}

fn pairs(w: &[MassWindow]) -> Vec<(f64, f64)> {
    w.iter().map(|w| (w.from_kg, w.to_kg)).collect()
}

/// One row of :class:`CeilingLimits`' table: the rockets of one ``K`` that stay under the
/// ceiling.
#[pyclass(module = "rocketgram._core", name = "SafeMass", frozen, get_all)]
pub struct PySafeMass {
    /// ``K`` at the site, kg/m.
    k_kg_m: f64,
    /// The ``Cd`` this ``K`` is at the body diameter (a table by ``Cd``), else None.
    cd: Option<f64>,
    /// The lightest liftoff mass of the heavy branch that stays under, kg: every chart mass
    /// from it to the chart's heaviest does (the chart's lightest when all do); None when the
    /// chart's heaviest rocket goes over.
    lightest_kg: Option<f64>,
    /// Whether no mass of the chart reaches the ceiling.
    every_mass_under: bool,
    /// The windows ``(from, to)`` of chart masses under the ceiling, kg, lightest first.
    under_kg: Vec<(f64, f64)>,
    /// With a delay: the windows ``(from, to)`` of masses whose coast time is within the
    /// tolerance of it, kg.
    delay_window_kg: Vec<(f64, f64)>,
}

#[pymethods]
impl PySafeMass {
    fn __repr__(&self) -> String {
        format!(
            "SafeMass(k_kg_m={:.5}, cd={}, lightest_kg={}, every_mass_under={})",
            self.k_kg_m,
            py_opt(self.cd),
            py_opt(self.lightest_kg),
            if self.every_mass_under {
                "True"
            } else {
                "False"
            }
        )
    }
}

impl From<&SafeMass> for PySafeMass {
    fn from(r: &SafeMass) -> Self {
        Self {
            k_kg_m: r.k_kg_m,
            cd: r.cd,
            lightest_kg: r.lightest_kg,
            every_mass_under: r.every_mass_under,
            under_kg: pairs(&r.under_kg),
            delay_window_kg: pairs(&r.delay_window_kg),
        }
    }
}

/// How far a rocket's drag may be off before its apogee reaches the ceiling.
#[pyclass(module = "rocketgram._core", name = "CdMargin", frozen, get_all)]
pub struct PyCdMargin {
    /// Liftoff mass, kg.
    liftoff_mass_kg: f64,
    /// The rocket's ``K`` at the site, kg/m.
    k_kg_m: f64,
    /// Its ``Cd`` when the drag is a body, else None.
    cd: Option<f64>,
    /// Its apogee, m.
    apogee_m: f64,
    /// Whether the apogee is above the ceiling.
    over: bool,
    /// The apogee without drag (``K = 0``), m.
    vacuum_apogee_m: f64,
    /// The ``K`` at which the apogee equals the ceiling, kg/m (lower goes over); None when
    /// even ``K = 0`` stays under.
    k_at_ceiling_kg_m: Option<f64>,
    /// The same as a ``Cd`` of the body.
    cd_at_ceiling: Option<f64>,
    /// ``K_ceiling / K - 1``: negative below the ceiling (the drag may be this much lower),
    /// positive above it (it would have to be this much higher).
    relative_error: Option<f64>,
}

#[pymethods]
impl PyCdMargin {
    fn __repr__(&self) -> String {
        format!(
            "CdMargin(apogee_m={:.1}, over={}, cd_at_ceiling={}, relative_error={})",
            self.apogee_m,
            if self.over { "True" } else { "False" },
            py_opt(self.cd_at_ceiling),
            py_opt(self.relative_error)
        )
    }
}

impl From<CdMargin> for PyCdMargin {
    fn from(m: CdMargin) -> Self {
        Self {
            liftoff_mass_kg: m.liftoff_mass_kg,
            k_kg_m: m.k_kg_m,
            cd: m.cd,
            apogee_m: m.apogee_m,
            over: m.over,
            vacuum_apogee_m: m.vacuum_apogee_m,
            k_at_ceiling_kg_m: m.k_at_ceiling_kg_m,
            cd_at_ceiling: m.cd_at_ceiling,
            relative_error: m.relative_error,
        }
    }
}

/// The result of :func:`rocketgram.limits`: the same numbers as ``rocketgram limits --json``.
#[pyclass(module = "rocketgram._core", name = "CeilingLimits", frozen, get_all)]
pub struct PyCeilingLimits {
    /// The motor's designation.
    designation: String,
    /// ``"fm"``, ``"curve"`` or ``"atmosphere"``.
    model: &'static str,
    /// The ceiling above the site, m.
    ceiling_m: f64,
    /// Site altitude, m.
    site_altitude_m: f64,
    /// Temperature offset of the day, K.
    temperature_offset_k: f64,
    /// Air density at the site, kg/m³.
    site_density_kg_m3: f64,
    /// The chart's liftoff-mass range, kg.
    mass_range_kg: (f64, f64),
    /// The chart's ``K`` range, kg/m.
    k_range_kg_m: (f64, f64),
    /// Scale of the ``K`` axis (``"log"`` or ``"linear"``): the Bézier points are exact on it.
    k_scale: &'static str,
    /// The heaviest liftoff mass the motor lifts, kg.
    heaviest_liftoff_mass_kg: f64,
    /// The ceiling's level line ``apogee = ceiling`` over the chart.
    line: Py<PyLevelLine>,
    /// The body diameter of a table by ``Cd``, m, else None.
    diameter_m: Option<f64>,
    /// One row per ``K`` (or ``Cd``), by increasing drag.
    table: Vec<Py<PySafeMass>>,
    /// With ``delay``: its line and band over the chart, else None.
    delay: Option<Py<PyDelayLine>>,
    /// With a rocket: its drag margin, else None.
    rocket: Option<Py<PyCdMargin>>,
}

#[pymethods]
impl PyCeilingLimits {
    fn __repr__(&self) -> String {
        format!(
            "CeilingLimits({:?}, ceiling_m={}, rows={}, rocket={})",
            self.designation,
            self.ceiling_m,
            self.table.len(),
            if self.rocket.is_some() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// The safety limits of one motor under a waiver ceiling.
///
/// Over the nomogram's chart (liftoff mass by ``K``): the ceiling's level line
/// ``apogee = ceiling`` as Bézier pieces; a table of the lightest liftoff mass that stays under
/// it per ``Cd`` at a body diameter (or per ``K``), on the heavy branch (every heavier rocket
/// of the chart stays under); with a rocket, the ``Cd`` at which it reaches the ceiling; with
/// a delay, where it fires within ``delay_tolerance`` of the apex. The same computation as
/// ``rocketgram limits``.
///
/// Parameters
/// ----------
/// motor : Motor
/// ceiling : float or str, optional
///     Ceiling above the pad (``"1500m"``, ``"5000ft"``; a number is m); default the rocket
///     file's ``[launch] ceiling``.
/// rocket : Rocket, optional
///     Its dry mass, body, ``Cd`` or table, and its launch conditions.
/// mass : float or str, optional
///     Liftoff mass, motor loaded.
/// dry_mass : float or str, optional
///     Dry mass (the motor's loaded mass is added).
/// diameter : float or str, optional
///     Body diameter (a number is m); the table is then by ``Cd``.
/// cd : float, optional
///     The rocket's drag coefficient (with ``diameter`` or ``rocket``).
/// k : float, optional
///     The rocket's ``K`` at the site, kg/m (instead of a body).
/// k_values : sequence of float, optional
///     The table's ``K`` values, kg/m (at most 100).
/// delay : float or str, optional
///     A delay whose band is wanted, s.
/// delay_tolerance : float, default 1
///     Half width of the band, s.
/// site_altitude, temperature, temperature_offset, model
///     As for :func:`guide`.
/// grid, mass_range, k_range, k_scale
///     The chart, as for :func:`surface`.
///
/// Returns
/// -------
/// CeilingLimits
///
/// Raises
/// ------
/// InvalidValueError
///     No ceiling, a ceiling at or below the pad or not finite, a motor that cannot lift the
///     rocket, or another bad value (``parameter`` names it).
/// MotorLookupError
///     (From :meth:`Catalog.find`.)
#[pyfunction]
#[pyo3(signature = (motor, *, ceiling = None, rocket = None, mass = None, dry_mass = None,
    diameter = None, cd = None, k = None, k_values = None, delay = None,
    delay_tolerance = rocketgram_core::guide::DELAY_TOLERANCE_S, site_altitude = None,
    temperature = None, temperature_offset = None, model = "atmosphere", grid = None,
    mass_range = None, k_range = None, k_scale = "log"))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn limits(
    py: Python<'_>,
    motor: &PyMotor,
    ceiling: Option<Given>,
    rocket: Option<&PyRocket>,
    mass: Option<Given>,
    dry_mass: Option<Given>,
    diameter: Option<Given>,
    cd: Option<f64>,
    k: Option<f64>,
    k_values: Option<Vec<f64>>,
    delay: Option<Given>,
    delay_tolerance: f64,
    site_altitude: Option<Given>,
    temperature: Option<Given>,
    temperature_offset: Option<f64>,
    model: &str,
    grid: Option<&Bound<'_, PyAny>>,
    mass_range: Option<(f64, f64)>,
    k_range: Option<(f64, f64)>,
    k_scale: &str,
) -> PyResult<PyCeilingLimits> {
    let over = LaunchOverrides {
        site_altitude_m: opt_si(site_altitude.as_ref(), "site_altitude", units::length_m)?,
        temperature_k: opt_si(temperature.as_ref(), "temperature", units::temperature_k)?,
        temperature_offset_k: temperature_offset,
        ceiling_agl_m: opt_si(ceiling.as_ref(), "ceiling", units::length_m)?,
    };
    if over.temperature_k.is_some() && over.temperature_offset_k.is_some() {
        return Err(invalid(
            "temperature",
            "give either temperature or temperature_offset, not both",
        )
        .into());
    }
    let values = RocketValues {
        liftoff_mass_kg: opt_si(mass.as_ref(), "mass", units::mass_kg)?,
        dry_mass_kg: opt_si(dry_mass.as_ref(), "dry_mass", units::mass_kg)?,
        diameter_m: opt_si(diameter.as_ref(), "diameter", units::diameter_m)?,
        cd,
        k_kg_m: k,
    };
    let delay_s = opt_si(delay.as_ref(), "delay", units::duration_s)?;
    let chart = rocketgram_core::nomogram::NomogramOptions {
        delay_tolerance_s: delay_tolerance,
        ..chart_options(grid, mass_range, k_range, k_scale)?
    };
    let base = FlightConfig::new(Model::from_name(model).map_err(PyRocketgramError::from)?);
    let core_motor = &motor.motor;
    let description = rocket.map(|r| &r.rocket);
    let file_launch = rocket.map(|r| r.launch).unwrap_or_default();
    let (launch, prepared, found) = py
        .detach(|| -> rocketgram_io::Result<_> {
            let given = rocket_on_motor(description, &values, core_motor.loaded_mass_kg, &base)?;
            let launch = launch_conditions(&file_launch, &over)?;
            let Some(ceiling_m) = launch.ceiling_agl_m else {
                return Err(rocketgram_io::Error::Input {
                    path: "<arguments>".into(),
                    line: None,
                    field: Some("ceiling".to_owned()),
                    reason: "no ceiling: give ceiling= (above the pad, m or \"5000ft\"), or a \
                             rocket whose file has a [launch] ceiling"
                        .to_owned(),
                });
            };
            let prepared = FlightModel::new(core_motor, &launch.site, &given.config)?;
            let options = CeilingOptions {
                ceiling_m,
                k_values_kg_m: k_values,
                diameter_m: given.diameter_m,
                delay_s,
                chart,
            };
            let found = ceiling_limits(core_motor, &prepared, &options, given.rocket.as_ref())?;
            Ok((launch, prepared, found))
        })
        .map_err(PyRocketgramError::from)?;
    Ok(PyCeilingLimits {
        designation: core_motor.designation.clone(),
        model: prepared.model().name(),
        ceiling_m: found.ceiling_m,
        site_altitude_m: launch.site.altitude_m,
        temperature_offset_k: launch.site.temperature_offset_k,
        site_density_kg_m3: prepared.site_density_kg_m3(),
        mass_range_kg: (found.mass.min, found.mass.max),
        k_range_kg_m: (found.k.min, found.k.max),
        k_scale: found.k.scale.name(),
        heaviest_liftoff_mass_kg: found.heaviest_liftoff_mass_kg,
        line: level_line(py, found.line)?,
        diameter_m: found.diameter_m,
        table: found
            .table
            .iter()
            .map(|r| Py::new(py, PySafeMass::from(r)))
            .collect::<PyResult<_>>()?,
        delay: found.delay.map(|d| delay_line(py, d)).transpose()?,
        rocket: found
            .rocket
            .map(|m| Py::new(py, PyCdMargin::from(m)))
            .transpose()?,
    })
}
