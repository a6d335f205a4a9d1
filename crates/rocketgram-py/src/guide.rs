//! `Rocket`, `DragTable`, `read_drag_table`, `guide()` and its `GuideResult` / `GuideEntry`:
//! the motor guide as Python objects. Arguments are converted into the io crate's overrides and
//! the core's options; every rule lives there.

use std::path::{Path, PathBuf};

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rocketgram_core::guide::{
    Concern, GuideEntry, GuideOptions, GuideReport, GuideSort, Interval, Limits, MonteCarloOptions,
    Percentiles,
};
use rocketgram_core::{
    FlightStatus, ImpulseClass, MotorType, Named, RocketDescription, RocketDrag,
};
use rocketgram_io::drag_table::{DragTableFile, DragTableFormat, read_drag_table as read_table};
use rocketgram_io::guide::{GuideFilter, guide_motors};
use rocketgram_io::guide_report::{
    Cell, ReportSource, records, write_csv, write_json, write_table,
};
use rocketgram_io::lookup::Among;
use rocketgram_io::rocket_file::{
    LaunchFile, LaunchOverrides, RocketOverrides, launch_conditions, rocket_input,
};
use rocketgram_io::units::{self, Amount, UnitSystem};

use crate::arrays::matrix;
use crate::error::{PyRocketgramError, invalid};

/// A result of the bindings' own checks.
type Result<T> = std::result::Result<T, PyRocketgramError>;
use crate::motor::PyCatalog;

/// A value given as a number (SI) or as text with a unit.
#[derive(Debug, Clone, FromPyObject)]
pub enum Given {
    /// A number in SI units.
    Number(f64),
    /// Text with a unit, e.g. `"54mm"`.
    Text(String),
}

impl Given {
    /// The value in SI units: a number as it is, text parsed with `parse`.
    pub(crate) fn si(
        &self,
        parameter: &'static str,
        parse: fn(&str) -> std::result::Result<f64, String>,
    ) -> Result<f64> {
        match self {
            Self::Number(v) => Ok(*v),
            Self::Text(t) => parse(t).map_err(|e| invalid(parameter, format!("{parameter}: {e}"))),
        }
    }

    /// An amount: a number is absolute (SI), text may be `"10%"` or carry a unit.
    pub fn amount(
        &self,
        parameter: &'static str,
        parse: fn(&str) -> std::result::Result<f64, String>,
    ) -> Result<Amount> {
        match self {
            Self::Number(v) => Ok(Amount::Absolute(*v)),
            Self::Text(t) => {
                units::amount(t, parse).map_err(|e| invalid(parameter, format!("{parameter}: {e}")))
            }
        }
    }
}

pub(crate) fn opt_si(
    v: Option<&Given>,
    parameter: &'static str,
    parse: fn(&str) -> std::result::Result<f64, String>,
) -> Result<Option<f64>> {
    v.map(|g| g.si(parameter, parse)).transpose()
}

fn table_format(name: Option<&str>) -> Result<Option<DragTableFormat>> {
    name.map(|n| DragTableFormat::from_name(n).map_err(PyRocketgramError::from))
        .transpose()
}

fn points_array<'py>(
    py: Python<'py>,
    pts: impl Iterator<Item = (f64, f64)>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = pts.flat_map(|(m, c)| [m, c]).collect();
    let n = flat.len() / 2;
    matrix(py, flat, (n, 2))
}

/// A drag table from a path or a :class:`DragTable`.
pub fn table_of(py: Python<'_>, given: &Bound<'_, PyAny>) -> PyResult<DragTableFile> {
    if let Ok(t) = given.cast::<PyDragTable>() {
        return Ok(t.get().inner.clone());
    }
    let path: PathBuf = given.extract().map_err(|_| {
        invalid(
            "cd_table",
            "cd_table must be a path (str or os.PathLike) or a DragTable",
        )
    })?;
    py.detach(|| read_table(&path, None))
        .map_err(|e| PyRocketgramError::from(e).into())
}

/// A drag coefficient table ``Cd(Mach)`` read from a file (see :func:`read_drag_table`).
#[pyclass(module = "rocketgram._core", name = "DragTable", frozen)]
pub struct PyDragTable {
    inner: DragTableFile,
}

#[pymethods]
impl PyDragTable {
    /// The file.
    #[getter]
    fn path(&self) -> String {
        self.inner.path.display().to_string()
    }
    /// ``"two_column"``, ``"rasaero"`` or ``"openrocket"``.
    #[getter]
    fn format(&self) -> &'static str {
        self.inner.format.name()
    }
    /// The (power-off) table flown: shape ``(n, 2)`` of ``[Mach, Cd]``, sorted, one row per
    /// Mach number.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        points_array(py, self.inner.power_off.points())
    }
    /// The power-on table when the file has one (not flown: the engine flies one table).
    #[getter]
    fn power_on<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.inner
            .power_on
            .as_ref()
            .map(|t| points_array(py, t.points()))
            .transpose()
    }
    /// ``Cd`` at low Mach (the table's first value): ``K`` uses it.
    #[getter]
    fn cd_low_mach(&self) -> f64 {
        self.inner.power_off.cd_low_mach()
    }
    /// The last Mach number; beyond it the last ``Cd`` is held.
    #[getter]
    fn end_mach(&self) -> f64 {
        self.inner.power_off.end_mach()
    }
    /// What was read, and what sorting and merging did, as sentences.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.describe()
    }
    /// ``Cd`` at a Mach number (linear between points, held beyond the ends).
    fn cd_at(&self, mach: f64) -> f64 {
        self.inner.power_off.cd_at(mach)
    }
    fn __repr__(&self) -> String {
        format!(
            "DragTable({:?}, format={:?}, points={}, end_mach={})",
            self.inner.path.display().to_string(),
            self.inner.format.name(),
            self.inner.power_off.len(),
            self.inner.power_off.end_mach()
        )
    }
}

/// Reads a ``Cd(Mach)`` table: a two-column Mach/Cd CSV, RASAero II's aero data export or
/// OpenRocket's exported simulation data.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The CSV file.
/// format : {"two_column", "rasaero", "openrocket"}, optional
///     The layout; default: recognised from the file.
///
/// Returns
/// -------
/// DragTable
///     Sorted by Mach, repeated Mach numbers merged (``notes`` says what was done).
///
/// Raises
/// ------
/// InvalidValueError
///     A cell that is not a number, a bad value (``path``, ``line`` and ``parameter`` = the
///     column say where).
/// MissingFileError
///     The file does not exist.
#[pyfunction]
#[pyo3(signature = (path, *, format = None))]
pub fn read_drag_table(
    py: Python<'_>,
    path: PathBuf,
    format: Option<&str>,
) -> PyResult<PyDragTable> {
    let format = table_format(format)?;
    let inner = py
        .detach(|| read_table(&path, format))
        .map_err(PyRocketgramError::from)?;
    Ok(PyDragTable { inner })
}

/// A rocket without motor: dry mass, body, drag (``Cd`` or a ``Cd(Mach)`` table), motor mount,
/// rail and the stated uncertainties.
///
/// Values are numbers in SI units (kg, m) or text with units (``"1.2kg"``, ``"54mm"``,
/// ``"2.6in"``); uncertainties may be ``"10%"``. ``Rocket.from_toml(path, **kwargs)`` reads a
/// ``rocket.toml`` (the keyword arguments replace its values).
///
/// Parameters
/// ----------
/// dry_mass : float or str
///     Mass ready to fly without the motor.
/// diameter : float or str
///     Body (reference) diameter (a bare number in text is mm).
/// mount_diameter : float or str
///     Motor mount diameter.
/// cd : float, optional
///     A constant drag coefficient; or
/// cd_table : str or os.PathLike, optional
///     A drag table file (see :func:`read_drag_table`).
/// cd_table_format : str, optional
///     Its layout (default: recognised).
/// max_motor_length : float or str, optional
///     Longest motor the mount takes.
/// rail_length : float or str, optional
///     Launch rail or rod length (default 1 m).
/// cd_uncertainty : float or str, optional
///     ``Cd ±`` this (absolute), or ``"10%"``.
/// dry_mass_uncertainty : float or str, optional
///     Dry mass ``±`` this (kg, ``"50g"``), or ``"5%"``.
/// name : str, optional
///     A name for reports.
///
/// Raises
/// ------
/// InvalidValueError
///     A missing or bad value (``parameter`` names it).
#[pyclass(module = "rocketgram._core", name = "Rocket", frozen)]
pub struct PyRocket {
    pub(crate) rocket: RocketDescription,
    drag_table: Option<DragTableFile>,
    pub(crate) launch: LaunchFile,
    file: Option<PathBuf>,
}

/// The keyword arguments of a rocket.
#[derive(Debug, Default)]
struct RocketArgs {
    dry_mass: Option<Given>,
    diameter: Option<Given>,
    mount_diameter: Option<Given>,
    cd: Option<f64>,
    cd_table: Option<PathBuf>,
    cd_table_format: Option<String>,
    max_motor_length: Option<Given>,
    rail_length: Option<Given>,
    cd_uncertainty: Option<Given>,
    dry_mass_uncertainty: Option<Given>,
    name: Option<String>,
}

impl RocketArgs {
    fn overrides(&self) -> Result<RocketOverrides> {
        Ok(RocketOverrides {
            name: self.name.clone(),
            dry_mass_kg: opt_si(self.dry_mass.as_ref(), "dry_mass", units::mass_kg)?,
            diameter_m: opt_si(self.diameter.as_ref(), "diameter", units::diameter_m)?,
            cd: self.cd,
            cd_table: self.cd_table.clone(),
            cd_table_format: table_format(self.cd_table_format.as_deref())?,
            mount_diameter_m: opt_si(
                self.mount_diameter.as_ref(),
                "mount_diameter",
                units::diameter_m,
            )?,
            max_motor_length_m: opt_si(
                self.max_motor_length.as_ref(),
                "max_motor_length",
                units::diameter_m,
            )?,
            rail_length_m: opt_si(self.rail_length.as_ref(), "rail_length", units::length_m)?,
            cd_uncertainty: self
                .cd_uncertainty
                .as_ref()
                .map(|g| g.amount("cd_uncertainty", units::number))
                .transpose()?,
            dry_mass_uncertainty: self
                .dry_mass_uncertainty
                .as_ref()
                .map(|g| g.amount("dry_mass_uncertainty", units::mass_kg))
                .transpose()?,
        })
    }

    fn build(&self, py: Python<'_>, file: Option<PathBuf>) -> PyResult<PyRocket> {
        let over = self.overrides()?;
        let input = py
            .detach(|| rocket_input(file.as_deref(), &over))
            .map_err(PyRocketgramError::from)?;
        Ok(PyRocket {
            rocket: input.rocket,
            drag_table: input.drag_table,
            launch: input.launch,
            file,
        })
    }
}

#[pymethods]
impl PyRocket {
    #[new]
    #[pyo3(signature = (*, dry_mass, diameter, mount_diameter, cd = None, cd_table = None,
        cd_table_format = None, max_motor_length = None, rail_length = None,
        cd_uncertainty = None, dry_mass_uncertainty = None, name = None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python class
    fn new(
        py: Python<'_>,
        dry_mass: Given,
        diameter: Given,
        mount_diameter: Given,
        cd: Option<f64>,
        cd_table: Option<PathBuf>,
        cd_table_format: Option<String>,
        max_motor_length: Option<Given>,
        rail_length: Option<Given>,
        cd_uncertainty: Option<Given>,
        dry_mass_uncertainty: Option<Given>,
        name: Option<String>,
    ) -> PyResult<Self> {
        RocketArgs {
            dry_mass: Some(dry_mass),
            diameter: Some(diameter),
            mount_diameter: Some(mount_diameter),
            cd,
            cd_table,
            cd_table_format,
            max_motor_length,
            rail_length,
            cd_uncertainty,
            dry_mass_uncertainty,
            name,
        }
        .build(py, None)
    }

    /// Reads a ``rocket.toml``; keyword arguments (as for :class:`Rocket`) replace its values.
    ///
    /// Raises
    /// ------
    /// InvalidValueError
    ///     An unknown key, a bad or missing value: ``path``, ``line`` and ``parameter`` (the
    ///     key) say where.
    /// MissingFileError
    ///     The file does not exist.
    #[staticmethod]
    #[pyo3(signature = (path, *, dry_mass = None, diameter = None, mount_diameter = None,
        cd = None, cd_table = None, cd_table_format = None, max_motor_length = None,
        rail_length = None, cd_uncertainty = None, dry_mass_uncertainty = None, name = None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python method
    fn from_toml(
        py: Python<'_>,
        path: PathBuf,
        dry_mass: Option<Given>,
        diameter: Option<Given>,
        mount_diameter: Option<Given>,
        cd: Option<f64>,
        cd_table: Option<PathBuf>,
        cd_table_format: Option<String>,
        max_motor_length: Option<Given>,
        rail_length: Option<Given>,
        cd_uncertainty: Option<Given>,
        dry_mass_uncertainty: Option<Given>,
        name: Option<String>,
    ) -> PyResult<Self> {
        RocketArgs {
            dry_mass,
            diameter,
            mount_diameter,
            cd,
            cd_table,
            cd_table_format,
            max_motor_length,
            rail_length,
            cd_uncertainty,
            dry_mass_uncertainty,
            name,
        }
        .build(py, Some(path))
    }

    /// The name, if any.
    #[getter]
    fn name(&self) -> Option<String> {
        self.rocket.name.clone()
    }
    /// Dry mass, kg.
    #[getter]
    fn dry_mass_kg(&self) -> f64 {
        self.rocket.dry_mass_kg
    }
    /// Body diameter, m.
    #[getter]
    fn diameter_m(&self) -> f64 {
        self.rocket.diameter_m
    }
    /// ``Cd`` at low Mach (the constant, or the table's first value).
    #[getter]
    fn cd(&self) -> f64 {
        self.rocket.drag.cd_low_mach()
    }
    /// The drag table flown, or None for a constant ``Cd``.
    #[getter]
    fn drag_table(&self) -> Option<PyDragTable> {
        self.drag_table.clone().map(|inner| PyDragTable { inner })
    }
    /// The ``Cd(Mach)`` points flown, shape ``(n, 2)``, or None for a constant ``Cd``.
    #[getter]
    fn cd_points<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        match &self.rocket.drag {
            RocketDrag::Constant { .. } => Ok(None),
            RocketDrag::Table { power_off, .. } => points_array(py, power_off.points()).map(Some),
        }
    }
    /// Motor mount diameter, m.
    #[getter]
    fn mount_diameter_m(&self) -> f64 {
        self.rocket.mount_diameter_m
    }
    /// Longest motor, m (None: any).
    #[getter]
    fn max_motor_length_m(&self) -> Option<f64> {
        self.rocket.max_motor_length_m
    }
    /// Rail length, m.
    #[getter]
    fn rail_length_m(&self) -> f64 {
        self.rocket.rail_length_m
    }
    /// ``Cd`` uncertainty (absolute, on the low-Mach ``Cd``).
    #[getter]
    fn cd_uncertainty(&self) -> f64 {
        self.rocket.cd_uncertainty
    }
    /// Dry-mass uncertainty, kg.
    #[getter]
    fn dry_mass_uncertainty_kg(&self) -> f64 {
        self.rocket.dry_mass_uncertainty_kg
    }
    /// The file's ``[launch]`` values (keys ``site_altitude_m``, ``temperature_k``,
    /// ``temperature_offset_k``, ``ceiling_m``; absent ones are None).
    #[getter]
    fn launch<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("site_altitude_m", self.launch.site_altitude_m)?;
        d.set_item("temperature_k", self.launch.temperature_k)?;
        d.set_item("temperature_offset_k", self.launch.temperature_offset_k)?;
        d.set_item("ceiling_m", self.launch.ceiling_agl_m)?;
        Ok(d)
    }
    /// The ``rocket.toml`` it was read from, if any.
    #[getter]
    fn path(&self) -> Option<String> {
        self.file.as_ref().map(|p| p.display().to_string())
    }
    /// Liftoff mass with a motor of loaded mass ``motor_loaded_kg``, kg.
    fn liftoff_mass_kg(&self, motor_loaded_kg: f64) -> f64 {
        self.rocket.liftoff_mass_kg(motor_loaded_kg)
    }
    /// ``K = rho A Cd0`` at air density ``density_kg_m3``, kg/m.
    fn k_kg_m(&self, density_kg_m3: f64) -> f64 {
        self.rocket.k_kg_m(density_kg_m3)
    }
    /// The lowest and highest ``K`` the ``Cd`` uncertainty allows at ``density_kg_m3``.
    fn k_range_kg_m(&self, density_kg_m3: f64) -> (f64, f64) {
        self.rocket.k_range_kg_m(density_kg_m3)
    }
    fn __repr__(&self) -> String {
        format!(
            "Rocket({}dry_mass_kg={}, diameter_m={}, cd={}, mount_diameter_m={})",
            self.rocket
                .name
                .as_ref()
                .map_or_else(String::new, |n| format!("{n:?}, ")),
            self.rocket.dry_mass_kg,
            self.rocket.diameter_m,
            self.rocket.drag.cd_low_mach(),
            self.rocket.mount_diameter_m
        )
    }
}

impl Clone for PyRocket {
    fn clone(&self) -> Self {
        Self {
            rocket: self.rocket.clone(),
            drag_table: self.drag_table.clone(),
            launch: self.launch,
            file: self.file.clone(),
        }
    }
}

fn interval(iv: Interval) -> (f64, f64, &'static str) {
    (iv.low, iv.high, iv.method.name())
}

fn bands(p: Option<Percentiles>) -> Option<(f64, f64, f64)> {
    p.map(|p| (p.p5, p.p50, p.p95))
}

/// One motor of a :class:`GuideResult`: the rocket on it. SI units.
#[pyclass(module = "rocketgram._core", name = "GuideEntry", frozen)]
pub struct PyGuideEntry {
    e: GuideEntry,
}

#[pymethods]
impl PyGuideEntry {
    /// Designation, e.g. ``"J350W"``.
    #[getter]
    fn designation(&self) -> String {
        self.e.motor.designation.clone()
    }
    /// Manufacturer.
    #[getter]
    fn manufacturer(&self) -> String {
        self.e.motor.manufacturer.clone()
    }
    /// Manufacturer abbreviation.
    #[getter]
    fn manufacturer_abbrev(&self) -> String {
        self.e.motor.manufacturer_abbrev.clone()
    }
    /// Common name, e.g. ``"J350"``.
    #[getter]
    fn common_name(&self) -> String {
        self.e.motor.common_name.clone()
    }
    /// Impulse class, e.g. ``"J"``.
    #[getter]
    fn impulse_class(&self) -> String {
        self.e.motor.impulse_class.to_string()
    }
    /// ``"reload"``, ``"single_use"``, ``"hybrid"`` or None.
    #[getter]
    fn motor_type(&self) -> Option<&'static str> {
        self.e.motor.motor_type.map(Named::name)
    }
    /// Motor diameter, m.
    #[getter]
    fn diameter_m(&self) -> f64 {
        self.e.motor.diameter_m
    }
    /// Motor length, m.
    #[getter]
    fn length_m(&self) -> f64 {
        self.e.motor.length_m
    }
    /// Data files of the motor.
    #[getter]
    fn data_files(&self) -> usize {
        self.e.curves
    }
    /// The selected data file flown.
    #[getter]
    fn curve(&self) -> String {
        self.e.curve.clone()
    }
    /// Total impulse, N s.
    #[getter]
    fn total_impulse_ns(&self) -> f64 {
        self.e.total_impulse_ns
    }
    /// Burn time, s.
    #[getter]
    fn burn_time_s(&self) -> f64 {
        self.e.burn_time_s
    }
    /// Loaded motor mass, kg.
    #[getter]
    fn loaded_mass_kg(&self) -> f64 {
        self.e.loaded_mass_kg
    }
    /// Liftoff mass (dry + loaded motor), kg.
    #[getter]
    fn liftoff_mass_kg(&self) -> f64 {
        self.e.liftoff_mass_kg
    }
    /// ``K`` at the site, kg/m.
    #[getter]
    fn k_site_kg_m(&self) -> f64 {
        self.e.k_site_kg_m
    }
    /// Whether no concern applies.
    #[getter]
    fn ok(&self) -> bool {
        self.e.is_ok()
    }
    /// ``"ok"`` or the concerns' names joined by ``";"``.
    #[getter]
    fn status(&self) -> String {
        if self.e.is_ok() {
            "ok".to_owned()
        } else {
            self.e
                .concerns
                .iter()
                .map(Concern::name)
                .collect::<Vec<_>>()
                .join(";")
        }
    }
    /// ``(name, sentence)`` of every concern (``low_thrust_to_weight``, ``slow_off_rail``,
    /// ``over_ceiling``, ``may_exceed_ceiling``, ``high_mach_constant_cd``, ``no_delay_near``,
    /// ``plugged_only``, ``no_delays``, ``no_liftoff``, ``sinks_before_burnout``,
    /// ``never_leaves_rail``, ``failed``).
    #[getter]
    fn concerns(&self) -> Vec<(&'static str, String)> {
        self.e
            .concerns
            .iter()
            .map(|c| (c.name(), c.describe()))
            .collect()
    }
    /// Warnings that do not change the status (a drag table exceeded, no range stated).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.e.warnings.iter().map(|w| w.describe()).collect()
    }
    /// ``"apex"``, ``"no_liftoff"``, ``"sinks_before_burnout"``, or None if not computed.
    #[getter]
    fn flight_status(&self) -> Option<&'static str> {
        self.e.flight.map(|f| f.status.name())
    }
    /// Apogee, m (None without an apex).
    #[getter]
    fn apogee_m(&self) -> Option<f64> {
        self.e.apogee_m()
    }
    /// Time of the apex, s from ignition.
    #[getter]
    fn apex_time_s(&self) -> Option<f64> {
        self.flying().map(|f| f.apex_time_s)
    }
    /// Burnout time, s.
    #[getter]
    fn burnout_time_s(&self) -> Option<f64> {
        self.e.flight.map(|f| f.burnout_time_s)
    }
    /// Height at burnout, m.
    #[getter]
    fn burnout_height_m(&self) -> Option<f64> {
        self.flying().map(|f| f.burnout_height_m)
    }
    /// Largest velocity, m/s.
    #[getter]
    fn max_velocity_m_s(&self) -> Option<f64> {
        self.flying().map(|f| f.max_velocity_m_s)
    }
    /// Largest Mach number.
    #[getter]
    fn max_mach(&self) -> Option<f64> {
        self.flying().map(|f| f.max_mach)
    }
    /// Largest acceleration, m/s².
    #[getter]
    fn max_acceleration_m_s2(&self) -> Option<f64> {
        self.flying().map(|f| f.max_acceleration_m_s2)
    }
    /// Velocity at the end of the rail, m/s (None: never gets there).
    #[getter]
    fn rail_exit_velocity_m_s(&self) -> Option<f64> {
        self.e.flight.and_then(|f| f.rail_exit_velocity_m_s)
    }
    /// Liftoff thrust-to-weight ``F_avg / (m g)``.
    #[getter]
    fn thrust_to_weight(&self) -> Option<f64> {
        self.e.flight.map(|f| f.thrust_to_weight)
    }
    /// Ideal delay ``t_S - t_B``, s.
    #[getter]
    fn ideal_delay_s(&self) -> Option<f64> {
        self.e.flight.and_then(|f| f.ideal_delay_s)
    }
    /// Every usable delay, s (sold and drilled).
    #[getter]
    fn delays_s(&self) -> Vec<f64> {
        self.e.delays.delays_s.clone()
    }
    /// The sold delays, s, when known (else None: the list may include drilled ones).
    #[getter]
    fn sold_delays_s(&self) -> Option<Vec<f64>> {
        self.e.delays.sold_s.clone()
    }
    /// Whether the motor is (also) sold plugged.
    #[getter]
    fn plugged(&self) -> bool {
        self.e.delays.plugged
    }
    /// ``"listed"``, ``"listed_with_drilled"`` or ``"drilled_here"``.
    #[getter]
    fn delay_origin(&self) -> &'static str {
        self.e.delays.origin.name()
    }
    /// The usable delay nearest to the ideal one: ``(delay s, error s, kind)`` with kind
    /// ``"sold"``, ``"drilled"`` or ``"listed"``; error positive fires after the apex.
    #[getter]
    fn nearest_delay(&self) -> Option<(f64, f64, &'static str)> {
        self.e
            .nearest_delay
            .map(|p| (p.delay_s, p.error_s, p.kind.name()))
    }
    /// The sold delay nearest to the ideal one, when the sold delays are known.
    #[getter]
    fn nearest_sold_delay(&self) -> Option<(f64, f64, &'static str)> {
        self.e
            .nearest_sold_delay
            .map(|p| (p.delay_s, p.error_s, p.kind.name()))
    }
    /// Apogee range over the stated uncertainty: ``(low, high, method)`` with method
    /// ``"corners"``, ``"edge_search"`` or ``"sampled"``.
    #[getter]
    fn apogee_range_m(&self) -> Option<(f64, f64, &'static str)> {
        self.e.range.map(|r| interval(r.apogee_m))
    }
    /// Apex-time range, s, as ``apogee_range_m``.
    #[getter]
    fn apex_time_range_s(&self) -> Option<(f64, f64, &'static str)> {
        self.e.range.map(|r| interval(r.apex_time_s))
    }
    /// Ideal-delay range, s, as ``apogee_range_m``.
    #[getter]
    fn ideal_delay_range_s(&self) -> Option<(f64, f64, &'static str)> {
        self.e.range.map(|r| interval(r.coast_time_s))
    }
    /// Apogee over the motor's data files ``(low, high)``, m, when it has several.
    #[getter]
    fn files_apogee_m(&self) -> Option<(f64, f64)> {
        self.e.spread.as_ref().map(|s| s.apogee_m)
    }
    /// Apex time over the motor's data files ``(low, high)``, s.
    #[getter]
    fn files_apex_time_s(&self) -> Option<(f64, f64)> {
        self.e.spread.as_ref().map(|s| s.apex_time_s)
    }
    /// Every data file's flight: ``(file, source, total impulse N s, apogee m, apex time s)``.
    #[getter]
    fn files(&self) -> Vec<(String, String, f64, f64, f64)> {
        self.e.spread.as_ref().map_or_else(Vec::new, |s| {
            s.flights
                .iter()
                .map(|f| {
                    (
                        f.label.clone(),
                        f.source.clone(),
                        f.total_impulse_ns,
                        f.apogee_m,
                        f.apex_time_s,
                    )
                })
                .collect()
        })
    }
    /// Monte Carlo apogee ``(p5, p50, p95)``, m.
    #[getter]
    fn mc_apogee_m(&self) -> Option<(f64, f64, f64)> {
        bands(self.e.monte_carlo.as_ref().and_then(|m| m.apogee_m))
    }
    /// Monte Carlo apex time ``(p5, p50, p95)``, s.
    #[getter]
    fn mc_apex_time_s(&self) -> Option<(f64, f64, f64)> {
        bands(self.e.monte_carlo.as_ref().and_then(|m| m.apex_time_s))
    }
    /// Monte Carlo ejection minus apex time ``(p5, p50, p95)``, s (positive: after the apex).
    #[getter]
    fn mc_ejection_after_apex_s(&self) -> Option<(f64, f64, f64)> {
        bands(
            self.e
                .monte_carlo
                .as_ref()
                .and_then(|m| m.ejection_after_apex_s),
        )
    }
    /// Monte Carlo samples drawn and flown (reaching an apex), or None.
    #[getter]
    fn mc_samples(&self) -> Option<(usize, usize)> {
        self.e.monte_carlo.as_ref().map(|m| (m.samples, m.flown))
    }
    fn __repr__(&self) -> String {
        format!(
            "GuideEntry({} {}, apogee_m={}, status={:?})",
            self.e.motor.manufacturer_abbrev,
            self.e.motor.designation,
            self.e
                .apogee_m()
                .map_or_else(|| "None".to_owned(), |h| format!("{h:.1}")),
            self.status()
        )
    }
}

impl PyGuideEntry {
    fn flying(&self) -> Option<rocketgram_core::guide::GuideFlight> {
        self.e.flight.filter(|f| f.status == FlightStatus::Apex)
    }
}

/// The result of :func:`guide`: one :class:`GuideEntry` per motor that fits, sorted.
#[pyclass(module = "rocketgram._core", name = "GuideResult", frozen, sequence)]
pub struct PyGuideResult {
    report: GuideReport,
    rocket: PyRocket,
    catalogue_motors: usize,
}

fn units_of(name: &str) -> Result<UnitSystem> {
    UnitSystem::from_name(name).map_err(PyRocketgramError::from)
}

impl PyGuideResult {
    fn source(&self) -> ReportSource<'_> {
        ReportSource {
            rocket_file: self.rocket.file.as_deref(),
            drag_table: self.rocket.drag_table.as_ref(),
            catalogue_motors: Some(self.catalogue_motors),
        }
    }
}

fn cell(py: Python<'_>, c: &Cell) -> PyResult<Py<PyAny>> {
    Ok(match c {
        Cell::Number(v) => v.into_pyobject(py)?.into_any().unbind(),
        Cell::Text(t) => t.into_pyobject(py)?.into_any().unbind(),
        Cell::Flag(b) => pyo3::types::PyBool::new(py, *b)
            .to_owned()
            .into_any()
            .unbind(),
        Cell::Empty => py.None(),
    })
}

#[pymethods]
impl PyGuideResult {
    /// The entries, in the order of ``sort``.
    #[getter]
    fn entries(&self) -> Vec<PyGuideEntry> {
        self.report
            .entries
            .iter()
            .map(|e| PyGuideEntry { e: e.clone() })
            .collect()
    }
    /// The rocket.
    #[getter]
    fn rocket(&self) -> PyRocket {
        self.rocket.clone()
    }
    /// Site altitude, m.
    #[getter]
    fn site_altitude_m(&self) -> f64 {
        self.report.launch.site.altitude_m
    }
    /// Temperature offset of the day, K.
    #[getter]
    fn temperature_offset_k(&self) -> f64 {
        self.report.launch.site.temperature_offset_k
    }
    /// Ceiling above the site, m, or None.
    #[getter]
    fn ceiling_m(&self) -> Option<f64> {
        self.report.launch.ceiling_agl_m
    }
    /// Air density at the site, kg/m³.
    #[getter]
    fn site_density_kg_m3(&self) -> Option<f64> {
        self.report.site_density_kg_m3
    }
    /// The number of entries without a concern.
    #[getter]
    fn ok_count(&self) -> usize {
        self.report.ok_count()
    }
    fn __len__(&self) -> usize {
        self.report.entries.len()
    }
    fn __getitem__(&self, index: isize) -> PyResult<PyGuideEntry> {
        let n = self.report.entries.len();
        let i = if index < 0 {
            index + isize::try_from(n).unwrap_or(isize::MAX)
        } else {
            index
        };
        usize::try_from(i)
            .ok()
            .and_then(|i| self.report.entries.get(i))
            .map(|e| PyGuideEntry { e: e.clone() })
            .ok_or_else(|| {
                pyo3::exceptions::PyIndexError::new_err("guide entry index out of range")
            })
    }
    /// The entry of a motor, by the catalogue's rule (:meth:`Catalog.find`): exact designation,
    /// then common name, then designations starting with ``name`` (case, spaces and dashes
    /// ignored).
    ///
    /// Raises
    /// ------
    /// MotorLookupError
    ///     No entry, or several, match.
    fn find(&self, name: &str) -> PyResult<PyGuideEntry> {
        let among = Among::new(&self.report.entries, Path::new("the guide's result"));
        let i = among
            .find(name, None)
            .map_err(|e| PyRocketgramError::Io(e.into()))?;
        Ok(PyGuideEntry {
            e: self.report.entries[i].clone(),
        })
    }
    /// The readable table (as ``rocketgram guide`` prints it).
    ///
    /// Parameters
    /// ----------
    /// units : {"metric", "imperial"}, default "metric"
    #[pyo3(signature = (*, units = "metric"))]
    fn table(&self, units: &str) -> PyResult<String> {
        let u = units_of(units)?;
        let mut out = Vec::new();
        write_table(&self.report, u, &self.source(), &mut out)
            .map_err(|e| PyRocketgramError::Internal(e.to_string()))?;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }
    /// The CSV text (one row per motor; units in the column names).
    #[pyo3(signature = (*, units = "metric"))]
    fn to_csv(&self, units: &str) -> PyResult<String> {
        let u = units_of(units)?;
        let mut out = Vec::new();
        write_csv(&self.report, u, &mut out)
            .map_err(|e| PyRocketgramError::Internal(e.to_string()))?;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }
    /// The JSON document (SI units), as ``rocketgram guide --json`` prints it.
    fn to_json(&self) -> PyResult<String> {
        let mut out = Vec::new();
        write_json(&self.report, &self.source(), &mut out)
            .map_err(|e| PyRocketgramError::Internal(e.to_string()))?;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }
    /// The flat table as a list of dicts (the CSV's columns, numbers as floats, absent values
    /// None).
    #[pyo3(signature = (*, units = "metric"))]
    fn records<'py>(&self, py: Python<'py>, units: &str) -> PyResult<Bound<'py, PyList>> {
        let u = units_of(units)?;
        let (head, rows) = records(&self.report, u);
        let list = PyList::empty(py);
        for row in rows {
            let d = PyDict::new(py);
            for (k, c) in head.iter().zip(&row) {
                d.set_item(k, cell(py, c)?)?;
            }
            list.append(d)?;
        }
        Ok(list)
    }
    /// The flat table as a pandas ``DataFrame`` (needs pandas: ``pip install
    /// "rocketgram[pandas]"``).
    ///
    /// Raises
    /// ------
    /// ImportError
    ///     pandas is not installed.
    #[pyo3(signature = (*, units = "metric"))]
    fn to_dataframe<'py>(&self, py: Python<'py>, units: &str) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "GuideResult.to_dataframe needs pandas: pip install pandas (or the extra \
                 rocketgram[pandas]); records() gives the same table as a list of dicts",
            )
        })?;
        let u = units_of(units)?;
        let (head, rows) = records(&self.report, u);
        let columns = PyDict::new(py);
        for (i, k) in head.iter().enumerate() {
            let col = PyList::empty(py);
            for row in &rows {
                col.append(cell(py, &row[i])?)?;
            }
            columns.set_item(k, col)?;
        }
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", PyList::new(py, &head)?)?;
        pandas.call_method("DataFrame", (columns,), Some(&kwargs))
    }
    fn __repr__(&self) -> String {
        format!(
            "GuideResult(motors={}, ok={}, site_altitude_m={})",
            self.report.entries.len(),
            self.report.ok_count(),
            self.report.launch.site.altitude_m
        )
    }
    fn __str__(&self) -> PyResult<String> {
        self.table("metric")
    }
}

/// One rocket on every catalogue motor that fits its mount: apogee, times, delays, status,
/// the spread between data files, the range over the stated uncertainty and, with
/// ``monte_carlo``, percentile bands; the same computation as ``rocketgram guide``.
///
/// Parameters
/// ----------
/// catalog : Catalog
/// rocket : Rocket
/// site_altitude : float or str, optional
///     Launch-site altitude above sea level (default: the rocket file's, else 0).
/// temperature : float or str, optional
///     Temperature of the day at the site: kelvin, or ``"30C"``, ``"86F"``.
/// temperature_offset : float, optional
///     Offset from the standard day, K (instead of ``temperature``).
/// ceiling : float or str, optional
///     Ceiling (waiver) above ground level.
/// model : {"atmosphere", "curve", "fm"}, default "atmosphere"
/// manufacturer, impulse_class, motor_type : str, optional
///     Filters (``motor_type``: ``"reload"``, ``"single_use"``/``"SU"``, ``"hybrid"``).
/// motors : list of str, optional
///     Only these motors.
/// min_thrust_to_weight : float, default 5
/// min_rail_speed : float or str, default 15 (m/s)
/// delay_tolerance : float, default 1 (s)
/// monte_carlo : int, optional
///     Monte Carlo samples per motor (seeded by ``seed``).
/// seed : int, default 0
/// impulse_uncertainty : float, optional
///     Total-impulse half width as a fraction (default: the data files' spread, at least 5 %).
/// temperature_uncertainty : float, default 0 (K)
/// delay_time_uncertainty : float, default 1 (s)
/// sort : str, default "apogee"
///     ``apogee``, ``motor``, ``impulse``, ``thrust_to_weight``, ``rail_speed``,
///     ``delay_error``, ``mass``.
///
/// Returns
/// -------
/// GuideResult
///
/// Raises
/// ------
/// MotorLookupError
///     No motor fits the mount (the message names the mount sizes there are).
/// InvalidValueError
///     A bad value, naming it.
#[pyfunction]
#[pyo3(signature = (catalog, rocket, *, site_altitude = None, temperature = None,
    temperature_offset = None, ceiling = None, model = "atmosphere", manufacturer = None,
    impulse_class = None, motor_type = None, motors = None,
    min_thrust_to_weight = rocketgram_core::flight::MIN_THRUST_TO_WEIGHT,
    min_rail_speed = Given::Number(rocketgram_core::guide::MIN_RAIL_SPEED_M_S),
    delay_tolerance = rocketgram_core::guide::DELAY_TOLERANCE_S, monte_carlo = None, seed = 0,
    impulse_uncertainty = None, temperature_uncertainty = 0.0,
    delay_time_uncertainty = rocketgram_core::guide::monte_carlo::DEFAULT_DELAY_TIME_S,
    sort = "apogee"))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn guide(
    py: Python<'_>,
    catalog: &PyCatalog,
    rocket: &PyRocket,
    site_altitude: Option<Given>,
    temperature: Option<Given>,
    temperature_offset: Option<f64>,
    ceiling: Option<Given>,
    model: &str,
    manufacturer: Option<String>,
    impulse_class: Option<&str>,
    motor_type: Option<&str>,
    motors: Option<Vec<String>>,
    min_thrust_to_weight: f64,
    min_rail_speed: Given,
    delay_tolerance: f64,
    monte_carlo: Option<usize>,
    seed: u64,
    impulse_uncertainty: Option<f64>,
    temperature_uncertainty: f64,
    delay_time_uncertainty: f64,
    sort: &str,
) -> PyResult<PyGuideResult> {
    let launch = LaunchOverrides {
        site_altitude_m: opt_si(site_altitude.as_ref(), "site_altitude", units::length_m)?,
        temperature_k: opt_si(temperature.as_ref(), "temperature", units::temperature_k)?,
        temperature_offset_k: temperature_offset,
        ceiling_agl_m: opt_si(ceiling.as_ref(), "ceiling", units::length_m)?,
    };
    if launch.temperature_k.is_some() && launch.temperature_offset_k.is_some() {
        return Err(invalid(
            "temperature",
            "give either temperature or temperature_offset, not both",
        )
        .into());
    }
    let filter = GuideFilter {
        manufacturer,
        class: impulse_class
            .map(str::parse::<ImpulseClass>)
            .transpose()
            .map_err(PyRocketgramError::from)?,
        motor_type: motor_type
            .map(|t| {
                MotorType::from_metadata(t).ok_or_else(|| {
                    invalid(
                        "motor_type",
                        format!(
                            "motor_type = {t:?} is not a motor type; allowed: \"reload\", \
                             \"single_use\" (or \"SU\"), \"hybrid\""
                        ),
                    )
                })
            })
            .transpose()?,
        motors: motors.unwrap_or_default(),
    };
    let options = GuideOptions {
        limits: Limits {
            min_thrust_to_weight,
            min_rail_speed_m_s: min_rail_speed.si("min_rail_speed", units::speed_m_s)?,
            delay_tolerance_s: delay_tolerance,
        },
        sort: GuideSort::from_name(sort).map_err(PyRocketgramError::from)?,
        monte_carlo: monte_carlo.map(|samples| MonteCarloOptions {
            samples,
            seed,
            impulse_fraction: impulse_uncertainty,
            temperature_k: temperature_uncertainty,
            delay_time_s: delay_time_uncertainty,
        }),
    };
    let config = rocketgram_core::FlightConfig::new(
        rocketgram_core::Model::from_name(model).map_err(PyRocketgramError::from)?,
    );
    let cat = &catalog.inner;
    let r = &rocket.rocket;
    let report =
        crate::interrupt::detach_stoppable(py, |stop| -> rocketgram_io::Result<GuideReport> {
            let conditions = launch_conditions(&rocket.launch, &launch)?;
            let set = guide_motors(cat, r, &filter)?;
            Ok(rocketgram_core::guide::guide_until(
                &set,
                r,
                &conditions,
                &config,
                &options,
                stop,
            )?)
        })?
        .map_err(PyRocketgramError::from)?;
    Ok(PyGuideResult {
        report,
        rocket: rocket.clone(),
        catalogue_motors: cat.motors().len(),
    })
}
