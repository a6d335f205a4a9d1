//! `surface()` and `nomogram()`: the apogee and apex-time surfaces of one motor over liftoff
//! mass and `K`, their level lines (Bézier control points), delay lines and best-mass curves.

use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::nomogram::{
    self as core_nomogram, BestMass, DEFAULT_GRID_POINTS, DelayLine, FLAG_HIGH_MACH,
    FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF, LevelLine, LinePiece, NomogramOptions, Quantity,
    Surfaces,
};
use rocketgram_core::{FlightModel, Named};

use crate::arrays::{matrix, shaped, vector};
use crate::config::Settings;
use crate::error::{PyRocketgramError, invalid};
use crate::interrupt::detach_stoppable;
use crate::motor::PyMotor;

/// `(mass points, K points)` from an int or a pair.
fn grid_of(grid: &Bound<'_, PyAny>) -> PyResult<(usize, usize)> {
    if let Ok(n) = grid.extract::<usize>() {
        return Ok((n, n));
    }
    grid.extract::<(usize, usize)>().map_err(|_| {
        invalid(
            "grid",
            "grid must be an int (points on both axes) or a pair (mass points, K points)",
        )
        .into()
    })
}

/// The apogee, apex-time and coast-time surfaces on a grid of liftoff mass by ``K``.
///
/// Grids have shape ``(n_k, n_mass)``: row ``j`` is ``K = k_kg_m[j]``, column ``i`` is
/// ``mass = mass_kg[i]``. Where the rocket does not fly (``no_liftoff``) the values are 0.
#[pyclass(module = "rocketgram._core", name = "Surfaces", frozen)]
pub struct PySurfaces {
    inner: Surfaces,
}

impl PySurfaces {
    fn grid<'py>(&self, py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(
            py,
            values.to_vec(),
            (self.inner.k.points, self.inner.mass.points),
        )
    }

    fn mask<'py>(&self, py: Python<'py>, bit: u8) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let v: Vec<bool> = self.inner.flags.iter().map(|f| f & bit != 0).collect();
        shaped(py, v, [self.inner.k.points, self.inner.mass.points])
    }
}

#[pymethods]
impl PySurfaces {
    /// Liftoff-mass axis, kg, shape ``(n_mass,)`` (linear).
    #[getter]
    fn mass_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.mass.values())
    }
    /// ``K`` axis at the site, kg/m, shape ``(n_k,)``.
    #[getter]
    fn k_kg_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.k.values())
    }
    /// Scale of the ``K`` axis: ``"log"`` or ``"linear"``.
    #[getter]
    fn k_scale(&self) -> &'static str {
        self.inner.k.scale.name()
    }
    /// Apogee ``h_S`` above the site, m, shape ``(n_k, n_mass)``.
    #[getter]
    fn apogee_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.grid(py, &self.inner.apogee_m)
    }
    /// Time to apogee ``t_S`` from ignition, s, shape ``(n_k, n_mass)``.
    #[getter]
    fn apex_time_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.grid(py, &self.inner.apex_time_s)
    }
    /// Coast time ``t_S - t_B`` (the ideal ejection delay), s, shape ``(n_k, n_mass)``.
    #[getter]
    fn coast_time_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.grid(py, &self.inner.coast_time_s)
    }
    /// ``FLAG_*`` bits per grid point (uint8), shape ``(n_k, n_mass)``.
    #[getter]
    fn flags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        shaped(
            py,
            self.inner.flags.clone(),
            [self.inner.k.points, self.inner.mass.points],
        )
    }
    /// Liftoff thrust-to-weight below 5 (bool mask, shape ``(n_k, n_mass)``).
    #[getter]
    fn low_thrust_to_weight<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        self.mask(py, FLAG_LOW_THRUST_TO_WEIGHT)
    }
    /// Maximum Mach above 0.8, where a constant ``Cd`` is not credible (bool mask).
    #[getter]
    fn high_mach<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        self.mask(py, FLAG_HIGH_MACH)
    }
    /// The rocket does not lift off or sinks back before burnout (bool mask).
    #[getter]
    fn no_liftoff<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        self.mask(py, FLAG_NO_LIFTOFF)
    }
    /// Largest Mach number of each flight (0 where the rocket does not fly), shape
    /// ``(n_k, n_mass)``; ``None`` in results files of schema version 1.
    #[getter]
    fn max_mach<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        if self.inner.max_mach.is_empty() {
            return Ok(None);
        }
        self.grid(py, &self.inner.max_mach).map(Some)
    }
    fn __repr__(&self) -> String {
        format!(
            "Surfaces(n_mass={}, n_k={}, mass {:.3}..{:.3} kg, K {:.5}..{:.5} kg/m, {})",
            self.inner.mass.points,
            self.inner.k.points,
            self.inner.mass.min,
            self.inner.mass.max,
            self.inner.k.min,
            self.inner.k.max,
            self.inner.k.scale
        )
    }
}

/// One connected piece of a level line in data coordinates ``(mass kg, K kg/m)``.
///
/// ``control`` holds, per segment, the four cubic Bézier control points; the curve is exact in
/// chart coordinates (linear mass, the ``K`` axis scale of the surfaces), so draw it on such an
/// axis with ``matplotlib.path.Path`` and ``Path.CURVE4``.
#[pyclass(module = "rocketgram._core", name = "LinePiece", frozen)]
pub struct PyLinePiece {
    inner: LinePiece,
}

#[pymethods]
impl PyLinePiece {
    /// Support points on the surface, ``[mass, K]``, shape ``(n, 2)``.
    #[getter]
    fn support<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.support.iter().flatten().copied().collect();
        matrix(py, flat, (self.inner.support.len(), 2))
    }
    /// Bézier control points ``[B0, B1, B2, B3]`` per segment, shape ``(n_seg, 4, 2)``.
    #[getter]
    fn control<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let flat: Vec<f64> = self
            .inner
            .control
            .iter()
            .flat_map(|seg| seg.iter().flatten().copied())
            .collect();
        shaped(py, flat, [self.inner.control.len(), 4, 2])
    }
    /// Worst relative deviation of the true surface from the target at segment midpoints.
    #[getter]
    fn max_rel_deviation(&self) -> f64 {
        self.inner.max_rel_deviation
    }
    /// Whether the piece closes on itself.
    #[getter]
    fn closed(&self) -> bool {
        self.inner.closed
    }
    fn __len__(&self) -> usize {
        self.inner.control.len()
    }
}

fn quantity_unit(q: Quantity) -> &'static str {
    q.unit()
}

/// A level line ``quantity = target`` (no pieces when the target is out of reach).
#[pyclass(module = "rocketgram._core", name = "LevelLine", frozen, get_all)]
pub struct PyLevelLine {
    /// ``"apogee"`` (h_S, m), ``"apex_time"`` (t_S, s), ``"coast_time"`` (t_S - t_B, s),
    /// ``"max_mach"`` or ``"thrust_to_weight"`` (the limit lines, dimensionless).
    quantity: &'static str,
    /// The level, in ``unit``.
    target: f64,
    /// ``"m"`` or ``"s"``.
    unit: &'static str,
    /// Its connected pieces.
    pieces: Vec<Py<PyLinePiece>>,
    /// Fidelity: the worst relative deviation over the pieces (0 without pieces).
    max_rel_deviation: f64,
}

#[pymethods]
impl PyLevelLine {
    fn __repr__(&self) -> String {
        format!(
            "LevelLine({}={} {}, pieces={}, max_rel_deviation={:.1e})",
            self.quantity,
            self.target,
            self.unit,
            self.pieces.len(),
            self.max_rel_deviation
        )
    }
}

pub(crate) fn level_line(py: Python<'_>, line: LevelLine) -> PyResult<Py<PyLevelLine>> {
    let max_rel_deviation = line.max_rel_deviation();
    let pieces = line
        .pieces
        .into_iter()
        .map(|inner| Py::new(py, PyLinePiece { inner }))
        .collect::<PyResult<_>>()?;
    Py::new(
        py,
        PyLevelLine {
            quantity: line.quantity.name(),
            target: line.target,
            unit: quantity_unit(line.quantity),
            pieces,
            max_rel_deviation,
        },
    )
}

fn level_lines(py: Python<'_>, lines: Vec<LevelLine>) -> PyResult<Vec<Py<PyLevelLine>>> {
    lines.into_iter().map(|l| level_line(py, l)).collect()
}

/// A delay the motor is sold with, as a line with its tolerance band.
#[pyclass(module = "rocketgram._core", name = "DelayLine", frozen, get_all)]
pub struct PyDelayLine {
    /// The delay, s after burnout.
    delay_s: f64,
    /// Half width of the band, s.
    tolerance_s: f64,
    /// ``t_S - t_B = delay``: rockets on it eject exactly at the apex.
    center: Py<PyLevelLine>,
    /// ``t_S - t_B = delay - tolerance``: the charge fires ``tolerance`` after the apex.
    early_edge: Py<PyLevelLine>,
    /// ``t_S - t_B = delay + tolerance``: the charge fires ``tolerance`` before the apex.
    late_edge: Py<PyLevelLine>,
}

#[pymethods]
impl PyDelayLine {
    fn __repr__(&self) -> String {
        format!(
            "DelayLine(delay_s={}, tolerance_s={})",
            self.delay_s, self.tolerance_s
        )
    }
}

pub(crate) fn delay_line(py: Python<'_>, d: DelayLine) -> PyResult<Py<PyDelayLine>> {
    Py::new(
        py,
        PyDelayLine {
            delay_s: d.delay_s,
            tolerance_s: d.tolerance_s,
            center: level_line(py, d.center)?,
            early_edge: level_line(py, d.early_edge)?,
            late_edge: level_line(py, d.late_edge)?,
        },
    )
}

/// For each ``K`` of the grid with an optimum inside the chart, the liftoff mass that
/// maximises the quantity; arrays of shape ``(n,)``.
#[pyclass(module = "rocketgram._core", name = "BestMass", frozen)]
pub struct PyBestMass {
    inner: BestMass,
}

#[pymethods]
impl PyBestMass {
    /// ``K``, kg/m.
    #[getter]
    fn k_kg_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.k_kg_m)
    }
    /// The best liftoff mass, kg.
    #[getter]
    fn mass_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.mass_kg)
    }
    /// The quantity there (m or s).
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.value)
    }
    fn __len__(&self) -> usize {
        self.inner.k_kg_m.len()
    }
}

/// A nomogram of one motor: surfaces, green apogee lines, red apex-time lines, delay lines
/// and best-mass curves.
#[pyclass(module = "rocketgram._core", name = "Nomogram", frozen, get_all)]
pub struct PyNomogram {
    /// The motor.
    motor: Py<PyMotor>,
    /// ``"fm"``, ``"curve"`` or ``"atmosphere"``.
    model: &'static str,
    /// Site altitude, m.
    site_altitude_m: f64,
    /// Temperature offset of the day, K.
    temperature_offset_k: f64,
    /// Air density at the site, kg/m³ (``K = rho A Cd`` uses it).
    site_density_kg_m3: f64,
    /// The surfaces on the grid.
    surfaces: Py<PySurfaces>,
    /// Level lines of ``h_S`` (m).
    apogee_lines: Vec<Py<PyLevelLine>>,
    /// Level lines of ``t_S`` (s).
    apex_time_lines: Vec<Py<PyLevelLine>>,
    /// One per delay the motor is sold with.
    delay_lines: Vec<Py<PyDelayLine>>,
    /// Best mass for apogee.
    best_mass_apogee: Py<PyBestMass>,
    /// Best mass for time to apogee.
    best_mass_apex_time: Py<PyBestMass>,
    /// The boundaries of the flagged regions: the ``"thrust_to_weight"`` line at the minimum
    /// liftoff thrust-to-weight (heavier rockets are below it) and the ``"max_mach"`` line at the
    /// largest credible Mach number (lighter, less draggy rockets are above it), traced on the
    /// true surfaces; empty in results files of schema version 1.
    limit_lines: Vec<Py<PyLevelLine>>,
    /// The heaviest liftoff mass that lifts off, kg (``None`` in results files of schema version 1).
    heaviest_liftoff_mass_kg: Option<f64>,
}

#[pymethods]
impl PyNomogram {
    fn __repr__(&self) -> String {
        format!(
            "Nomogram({:?}, apogee_lines={}, apex_time_lines={}, delay_lines={})",
            self.motor.get().motor.designation,
            self.apogee_lines.len(),
            self.apex_time_lines.len(),
            self.delay_lines.len()
        )
    }
}

/// The chart keyword arguments of `surface()` and `nomogram()` as the core's options (the
/// other options at their defaults); checked by [`NomogramOptions::validate`].
pub(crate) fn chart_options(
    grid: Option<&Bound<'_, PyAny>>,
    mass_range: Option<(f64, f64)>,
    k_range: Option<(f64, f64)>,
    k_scale: &str,
) -> PyResult<NomogramOptions> {
    let (mass_points, k_points) =
        grid.map_or(Ok((DEFAULT_GRID_POINTS, DEFAULT_GRID_POINTS)), grid_of)?;
    Ok(NomogramOptions {
        mass_points,
        k_points,
        mass_range_kg: mass_range,
        k_range_kg_m: k_range,
        k_scale: k_scale.parse().map_err(PyRocketgramError::Core)?,
        ..NomogramOptions::default()
    })
}

/// The apogee, apex-time and coast-time surfaces of a motor over liftoff mass and ``K``.
///
/// Parameters
/// ----------
/// motor : Motor
/// grid : int or (int, int), default 64
///     Grid points on both axes, or ``(mass points, K points)``; 2 to 1024 each.
/// mass_range : (float, float), optional
///     Liftoff mass range, kg; default from 1.2 times the loaded motor to liftoff
///     thrust-to-weight 3.
/// k_range : (float, float), optional
///     ``K`` range at the site, kg/m; default a body of the motor's diameter with
///     ``Cd = 0.3`` up to four times that diameter with ``Cd = 1``.
/// k_scale : {"log", "linear"}, default "log"
///     Spacing of the ``K`` grid.
/// site_altitude, model, temperature_offset, g0, gravity, rho, steps, segment_steps
///     As for :func:`flight`.
///
/// Returns
/// -------
/// Surfaces
///     Grids of shape ``(n_k, n_mass)``.
///
/// Raises
/// ------
/// InvalidValueError
///     A grid outside 2 to 1024 points, an empty or non-positive range, a mass below the
///     loaded motor.
#[pyfunction]
#[pyo3(signature = (motor, *, grid = None, mass_range = None, k_range = None,
    k_scale = "log", **settings))]
pub fn surface(
    py: Python<'_>,
    motor: &PyMotor,
    grid: Option<&Bound<'_, PyAny>>,
    mass_range: Option<(f64, f64)>,
    k_range: Option<(f64, f64)>,
    k_scale: &str,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PySurfaces> {
    let Settings { site, config } = Settings::from_kwargs("surface", settings)?;
    let options = chart_options(grid, mass_range, k_range, k_scale)?;
    let core_motor = &motor.motor;
    let inner = detach_stoppable(py, |stop| -> rocketgram_core::Result<Surfaces> {
        let model = FlightModel::new(core_motor, &site, &config)?;
        let (mass, k) = core_nomogram::axes(core_motor, &model, &options)?;
        core_nomogram::surfaces_until(&model, mass, k, stop)
    })?;
    Ok(PySurfaces {
        inner: inner.map_err(PyRocketgramError::Core)?,
    })
}

/// The nomogram of a motor: surfaces, level lines, delay lines and best-mass curves.
///
/// Parameters
/// ----------
/// motor : Motor
/// grid, mass_range, k_range, k_scale
///     As for :func:`surface`.
/// max_lines : int, default 15
///     At most this many round-valued lines per quantity.
/// extra_apogee : sequence of float, default ()
///     Apogee lines wanted on top of the round ones (e.g. a waiver ceiling), m; each > 0.
/// extra_apex_time : sequence of float, default ()
///     Apex-time lines wanted on top of the round ones, s; each > 0.
/// delay_tolerance : float, default 1.0
///     Half width of the delay bands, s; > 0.
/// support_points : int, default 20
///     Support points per line piece, 2 to 640.
/// site_altitude, model, temperature_offset, g0, gravity, rho, steps, segment_steps
///     As for :func:`flight`.
///
/// Returns
/// -------
/// Nomogram
///
/// Raises
/// ------
/// InvalidValueError
///     A bad grid, range, tolerance, extra line or support-point count.
/// IntegrationError
///     A level line could not be fitted.
#[pyfunction]
#[pyo3(signature = (motor, *, grid = None, mass_range = None, k_range = None,
    k_scale = "log", max_lines = 15, extra_apogee = Vec::new(),
    extra_apex_time = Vec::new(), delay_tolerance = 1.0, support_points = 20, **settings))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn nomogram(
    py: Python<'_>,
    motor: Bound<'_, PyMotor>,
    grid: Option<&Bound<'_, PyAny>>,
    mass_range: Option<(f64, f64)>,
    k_range: Option<(f64, f64)>,
    k_scale: &str,
    max_lines: usize,
    extra_apogee: Vec<f64>,
    extra_apex_time: Vec<f64>,
    delay_tolerance: f64,
    support_points: usize,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyNomogram> {
    let Settings { site, config } = Settings::from_kwargs("nomogram", settings)?;
    let options = NomogramOptions {
        max_lines,
        extra_apogee_m: extra_apogee,
        extra_apex_time_s: extra_apex_time,
        delay_tolerance_s: delay_tolerance,
        support_points,
        ..chart_options(grid, mass_range, k_range, k_scale)?
    };
    let core_motor = &motor.get().motor;
    let (model, nomo) = detach_stoppable(py, |stop| -> rocketgram_core::Result<_> {
        let model = FlightModel::new(core_motor, &site, &config)?;
        let nomo = core_nomogram::nomogram_until(core_motor, &model, &options, stop)?;
        Ok((model, nomo))
    })?
    .map_err(PyRocketgramError::Core)?;
    PyNomogram::build(
        py,
        motor.unbind(),
        Site {
            model: model.model().name(),
            altitude_m: site.altitude_m,
            temperature_offset_k: site.temperature_offset_k,
            density_kg_m3: model.site_density_kg_m3(),
        },
        nomo,
    )
}

/// How a nomogram was computed, as `Nomogram` reports it.
pub(crate) struct Site {
    /// Model level name.
    pub model: &'static str,
    /// Site altitude, m.
    pub altitude_m: f64,
    /// Temperature offset of the day, K.
    pub temperature_offset_k: f64,
    /// Air density at the site, kg/m³.
    pub density_kg_m3: f64,
}

impl PyNomogram {
    /// The Python object of a computed nomogram (from `nomogram()` or a results file).
    pub(crate) fn build(
        py: Python<'_>,
        motor: Py<PyMotor>,
        site: Site,
        nomo: core_nomogram::Nomogram,
    ) -> PyResult<Self> {
        Ok(Self {
            model: site.model,
            site_altitude_m: site.altitude_m,
            temperature_offset_k: site.temperature_offset_k,
            site_density_kg_m3: site.density_kg_m3,
            surfaces: Py::new(
                py,
                PySurfaces {
                    inner: nomo.surfaces,
                },
            )?,
            apogee_lines: level_lines(py, nomo.apogee_lines)?,
            limit_lines: level_lines(py, nomo.limit_lines)?,
            heaviest_liftoff_mass_kg: nomo.heaviest_liftoff_mass_kg,
            apex_time_lines: level_lines(py, nomo.apex_time_lines)?,
            delay_lines: nomo
                .delay_lines
                .into_iter()
                .map(|d| delay_line(py, d))
                .collect::<PyResult<_>>()?,
            best_mass_apogee: Py::new(
                py,
                PyBestMass {
                    inner: nomo.best_mass_apogee,
                },
            )?,
            best_mass_apex_time: Py::new(
                py,
                PyBestMass {
                    inner: nomo.best_mass_apex_time,
                },
            )?,
            motor,
        })
    }
}
