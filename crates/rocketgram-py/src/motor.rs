//! `Motor`, `MotorCurve`, `Catalog`, `FetchReport` and `read_motor_file`: the motors and their
//! data files, as Python objects.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use rocketgram_core::{
    FlightConfig, FlightModel, ImpulseClass, LaunchSite, MassCurve, ThrustCurve,
};
use rocketgram_io::MotorFile;
use rocketgram_io::catalog::{Catalog, CatalogCurve, CatalogMotor, Filter, locate};
use rocketgram_io::fetch::{FetchOptions, FetchReport, fetch_catalog};
use rocketgram_io::metadata::DataSource;
use rocketgram_io::results::MotorRecord;

use crate::arrays::{matrix, vector};
use crate::error::{PyRocketgramError, invalid};

/// One data file of a motor: its thrust curve and where it comes from.
#[pyclass(module = "rocketgram._core", name = "MotorCurve", frozen)]
pub struct PyMotorCurve {
    /// The data file.
    #[pyo3(get)]
    path: String,
    /// `"RASP"` (`.eng`) or `"RockSim"` (`.rse`).
    #[pyo3(get)]
    format: &'static str,
    /// `"cert"`, `"mfr"`, `"user"` or `"unknown"` (ThrustCurve.org's data source).
    #[pyo3(get)]
    source: &'static str,
    /// Whether this is the curve flights use.
    #[pyo3(get)]
    selected: bool,
    /// Impulse class of the curve's own total impulse.
    #[pyo3(get)]
    impulse_class: String,
    /// The parser's and the catalogue's warnings about the file.
    #[pyo3(get)]
    warnings: Vec<String>,
    /// Propellant mass in the file header, kg.
    #[pyo3(get)]
    propellant_mass_kg: f64,
    /// Loaded motor mass in the file header, kg.
    #[pyo3(get)]
    loaded_mass_kg: f64,
    curve: ThrustCurve,
    mass_curve: Option<MassCurve>,
}

fn curve_of(
    file: &MotorFile,
    selected: bool,
    source: DataSource,
    warnings: Vec<String>,
) -> PyMotorCurve {
    PyMotorCurve {
        path: file.path.display().to_string(),
        format: file.format.name(),
        source: source.name(),
        selected,
        impulse_class: file.curve.impulse_class().to_string(),
        warnings,
        propellant_mass_kg: file.propellant_mass_kg,
        loaded_mass_kg: file.total_mass_kg,
        curve: file.curve.clone(),
        mass_curve: file.mass_curve.clone(),
    }
}

fn catalog_curve(c: &CatalogCurve) -> PyMotorCurve {
    let warnings = c.warnings().map(|w| w.message.clone()).collect();
    curve_of(&c.file, c.selected, c.source, warnings)
}

#[pymethods]
impl PyMotorCurve {
    /// Times of the curve's points, s (shape ``(n,)``; the first is 0, the last the burnout).
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.curve.times_s())
    }

    /// Thrust at those times, N (shape ``(n,)``; linear in between).
    #[getter]
    fn thrust_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.curve.thrusts_n())
    }

    /// Propellant mass over time from a RockSim file: shape ``(n, 2)`` of ``[t s, kg]``, or None.
    #[getter]
    fn propellant_mass_curve<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.mass_curve
            .as_ref()
            .map(|m| mass_curve_array(py, m))
            .transpose()
    }

    /// Total impulse of the curve, N s.
    #[getter]
    fn total_impulse_ns(&self) -> f64 {
        self.curve.total_impulse_ns()
    }

    /// Burn time (last point), s.
    #[getter]
    fn burn_time_s(&self) -> f64 {
        self.curve.burn_time_s()
    }

    /// Average thrust ``I_tot / t_B``, N.
    #[getter]
    fn average_thrust_n(&self) -> f64 {
        self.curve.average_thrust_n()
    }

    /// Peak thrust, N.
    #[getter]
    fn peak_thrust_n(&self) -> f64 {
        self.curve.peak_thrust_n()
    }

    fn __repr__(&self) -> String {
        format!(
            "MotorCurve(path={:?}, format={:?}, source={:?}, selected={})",
            self.path,
            self.format,
            self.source,
            if self.selected { "True" } else { "False" }
        )
    }
}

fn mass_curve_array<'py>(py: Python<'py>, m: &MassCurve) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = m
        .time_s
        .iter()
        .zip(&m.propellant_kg)
        .flat_map(|(&t, &kg)| [t, kg])
        .collect();
    matrix(py, flat, (m.time_s.len(), 2))
}

/// A rocket motor: its data and the thrust curve flights use.
#[pyclass(module = "rocketgram._core", name = "Motor", frozen)]
pub struct PyMotor {
    pub(crate) motor: rocketgram_core::Motor,
    /// Common name, e.g. ``"J350"``.
    #[pyo3(get)]
    common_name: String,
    /// Manufacturer abbreviation, e.g. ``"AeroTech"`` → ``"AT"``.
    #[pyo3(get)]
    manufacturer_abbrev: String,
    /// Impulse class letter of the designation, e.g. ``"J"`` (``"1/2A"`` for the smallest).
    #[pyo3(get)]
    impulse_class: String,
    /// ``"reload"``, ``"SU"``, ``"hybrid"`` (catalogue metadata only), else None.
    #[pyo3(get)]
    motor_type: Option<String>,
    /// ThrustCurve.org motor id, when the catalogue metadata has one.
    #[pyo3(get)]
    motor_id: Option<String>,
    /// Every data file of the motor, the selected one first.
    #[pyo3(get)]
    curves: Vec<Py<PyMotorCurve>>,
    /// The flight model last prepared for this motor, with the site and configuration it was
    /// prepared for ([`PyMotor::prepared`]).
    prepared: PreparedCache,
}

/// One prepared flight model per motor object: a loop of `flight()` calls with the same
/// settings prepares the motor once (a different site or configuration replaces it).
type PreparedCache = Mutex<Option<(LaunchSite, FlightConfig, Arc<FlightModel>)>>;

impl PyMotor {
    /// The flight model of this motor at `site` with `config`: the cached one when both are
    /// the last call's, else prepared and cached. Bit-identical to `FlightModel::new` (it is
    /// that model); a model that fails to prepare is not cached.
    ///
    /// # Errors
    /// As [`FlightModel::new`].
    pub(crate) fn prepared(
        &self,
        site: &LaunchSite,
        config: &FlightConfig,
    ) -> rocketgram_core::Result<Arc<FlightModel>> {
        // A poisoned lock only means a panic elsewhere while it was held: the cache is a
        // plain value either way, so take it.
        let mut cache = self
            .prepared
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((s, c, model)) = cache.as_ref()
            && s == site
            && c == config
        {
            return Ok(Arc::clone(model));
        }
        let model = Arc::new(FlightModel::new(&self.motor, site, config)?);
        *cache = Some((*site, config.clone(), Arc::clone(&model)));
        Ok(model)
    }

    pub(crate) fn from_catalog(py: Python<'_>, m: &CatalogMotor) -> PyResult<Self> {
        let curves = m
            .curves()
            .iter()
            .map(|c| Py::new(py, catalog_curve(c)))
            .collect::<PyResult<_>>()?;
        Ok(Self {
            motor: m.to_motor(),
            common_name: m.common_name.clone(),
            manufacturer_abbrev: m.manufacturer_abbrev.clone(),
            impulse_class: m.impulse_class.to_string(),
            motor_type: m.motor_type.clone(),
            motor_id: m.motor_id.clone(),
            curves,
            prepared: Mutex::new(None),
        })
    }

    /// The motor of a results-file record; its one curve is the data file the run used
    /// (`path` is the file name the record gives, without its folder).
    pub(crate) fn from_record(
        py: Python<'_>,
        r: &MotorRecord,
    ) -> std::result::Result<Self, PyRocketgramError> {
        let motor = r.to_motor()?;
        let curve = motor.curve.clone();
        let file = PyMotorCurve {
            path: r.source_file.clone(),
            format: r.format.name(),
            source: r.data_source.name(),
            selected: true,
            impulse_class: curve.impulse_class().to_string(),
            warnings: Vec::new(),
            propellant_mass_kg: r.propellant_mass_kg,
            loaded_mass_kg: r.loaded_mass_kg,
            curve,
            mass_curve: None,
        };
        Ok(Self {
            motor,
            common_name: r.common_name.clone(),
            manufacturer_abbrev: r.manufacturer_abbrev.clone(),
            impulse_class: r.impulse_class.clone(),
            motor_type: None,
            motor_id: r.motor_id.clone(),
            curves: vec![
                Py::new(py, file).map_err(|e| PyRocketgramError::Internal(e.to_string()))?,
            ],
            prepared: Mutex::new(None),
        })
    }

    fn from_file(py: Python<'_>, file: &MotorFile) -> PyResult<Self> {
        let motor = file.to_motor(&file.name, &file.manufacturer);
        let warnings = file.warnings.iter().map(|w| w.message.clone()).collect();
        let curve = Py::new(py, curve_of(file, true, DataSource::Unknown, warnings))?;
        Ok(Self {
            common_name: file.name.clone(),
            manufacturer_abbrev: file.manufacturer.clone(),
            impulse_class: motor.curve.impulse_class().to_string(),
            motor_type: None,
            motor_id: None,
            curves: vec![curve],
            motor,
            prepared: Mutex::new(None),
        })
    }
}

#[pymethods]
impl PyMotor {
    /// Designation, e.g. ``"J350W"``.
    #[getter]
    fn designation(&self) -> &str {
        &self.motor.designation
    }

    /// Manufacturer name.
    #[getter]
    fn manufacturer(&self) -> &str {
        &self.motor.manufacturer
    }

    /// Motor diameter, m.
    #[getter]
    fn diameter_m(&self) -> f64 {
        self.motor.diameter_m
    }

    /// Motor length, m.
    #[getter]
    fn length_m(&self) -> f64 {
        self.motor.length_m
    }

    /// Propellant mass ``m_p``, kg.
    #[getter]
    fn propellant_mass_kg(&self) -> f64 {
        self.motor.propellant_mass_kg
    }

    /// Loaded motor mass (before burn), kg.
    #[getter]
    fn loaded_mass_kg(&self) -> f64 {
        self.motor.loaded_mass_kg
    }

    /// Ejection delays the motor is sold with, s (empty if plugged only or unknown).
    #[getter]
    fn delays_s(&self) -> Vec<f64> {
        self.motor.delays.seconds.clone()
    }

    /// Whether the motor is also (or only) sold plugged, without a delay charge.
    #[getter]
    fn plugged(&self) -> bool {
        self.motor.delays.plugged
    }

    /// The delays as a short list for tables, as ``rocketgram catalog list`` prints them:
    /// ``"4,6,8,P"`` (``P``: also sold plugged), ``"P"``, ``"-"`` when none is known.
    #[getter]
    fn delays_list(&self) -> String {
        self.motor.delays.list()
    }

    /// The delays in words, as ``rocketgram catalog show`` prints them: ``"4, 6, 8 s, or
    /// plugged"``, ``"plugged"`` or ``"none listed"``.
    #[getter]
    fn delays_text(&self) -> String {
        self.motor.delays.text()
    }

    /// Total impulse of the selected curve, N s.
    #[getter]
    fn total_impulse_ns(&self) -> f64 {
        self.motor.curve.total_impulse_ns()
    }

    /// Burn time of the selected curve, s.
    #[getter]
    fn burn_time_s(&self) -> f64 {
        self.motor.curve.burn_time_s()
    }

    /// Average thrust ``I_tot / t_B``, N.
    #[getter]
    fn average_thrust_n(&self) -> f64 {
        self.motor.curve.average_thrust_n()
    }

    /// Peak thrust, N.
    #[getter]
    fn peak_thrust_n(&self) -> f64 {
        self.motor.curve.peak_thrust_n()
    }

    /// Times of the selected curve's points, s (shape ``(n,)``).
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.motor.curve.times_s())
    }

    /// Thrust of the selected curve at those times, N (shape ``(n,)``).
    #[getter]
    fn thrust_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.motor.curve.thrusts_n())
    }

    /// Propellant mass over time of the selected curve: ``(n, 2)`` of ``[t s, kg]``, or None.
    #[getter]
    fn propellant_mass_curve<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.motor
            .mass_curve
            .as_ref()
            .map(|m| mass_curve_array(py, m))
            .transpose()
    }

    fn __repr__(&self) -> String {
        format!(
            "Motor({:?}, manufacturer={:?}, total_impulse_ns={:.1}, burn_time_s={:.2})",
            self.motor.designation,
            self.motor.manufacturer,
            self.motor.curve.total_impulse_ns(),
            self.motor.curve.burn_time_s()
        )
    }
}

/// Reads one motor data file (``.eng`` RASP or ``.rse`` RockSim).
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The file; the extension chooses the parser.
///
/// Returns
/// -------
/// Motor
///     Designation and manufacturer as the file names them.
///
/// Raises
/// ------
/// MissingFileError
///     The file does not exist (a ``FileNotFoundError``).
/// CatalogError
///     The file is malformed; ``path`` and ``line`` say where.
#[pyfunction]
pub fn read_motor_file(py: Python<'_>, path: PathBuf) -> PyResult<PyMotor> {
    let file = py
        .detach(|| rocketgram_io::read_motor_file(&path))
        .map_err(PyRocketgramError::from)?;
    PyMotor::from_file(py, &file)
}

/// A ThrustCurve.org catalogue folder, loaded and indexed.
///
/// Open one with :meth:`Catalog.open`; download one with :meth:`Catalog.fetch`.
#[pyclass(module = "rocketgram._core", name = "Catalog", frozen)]
pub struct PyCatalog {
    pub(crate) inner: Catalog,
}

/// What a download did.
#[pyclass(module = "rocketgram._core", name = "FetchReport", frozen, get_all)]
pub struct PyFetchReport {
    /// Manufacturers fetched (full names).
    manufacturers: Vec<String>,
    /// Motors found.
    motors: usize,
    /// Data files of those motors.
    files: usize,
    /// Data files written.
    downloaded: usize,
    /// Data files already present, not downloaded again.
    skipped: usize,
    /// Data files not obtained.
    failed: usize,
    /// Why, one line per failure.
    failures: Vec<String>,
    /// HTTP requests sent, retries included.
    requests: usize,
    /// Whether every data file was obtained.
    complete: bool,
}

impl From<FetchReport> for PyFetchReport {
    fn from(r: FetchReport) -> Self {
        Self {
            complete: r.is_complete(),
            manufacturers: r.manufacturers,
            motors: r.motors,
            files: r.files,
            downloaded: r.downloaded,
            skipped: r.skipped,
            failed: r.failed,
            failures: r.failures.iter().map(ToString::to_string).collect(),
            requests: r.requests,
        }
    }
}

#[pymethods]
impl PyFetchReport {
    fn __repr__(&self) -> String {
        format!(
            "FetchReport(motors={}, files={}, downloaded={}, skipped={}, failed={})",
            self.motors, self.files, self.downloaded, self.skipped, self.failed
        )
    }
}

/// Names of one or several manufacturers.
fn manufacturer_list(arg: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(one) = arg.extract::<String>() {
        return Ok(vec![one]);
    }
    arg.extract::<Vec<String>>().map_err(|_| {
        invalid(
            "manufacturer",
            "manufacturer must be a str or a list of str",
        )
        .into()
    })
}

#[pymethods]
impl PyCatalog {
    /// Loads the catalogue below a folder.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike, optional
    ///     A folder of ``.eng``/``.rse`` files (one subfolder per manufacturer), optionally with
    ///     ThrustCurve.org's ``motors_metadata.json``, ``simfile_to_motor.json`` and
    ///     ``manufacturers.json``. Default: ``$ROCKETGRAM_CATALOG``, else ``catalog/`` in the
    ///     working directory (the command line's ``--catalog`` rule).
    ///
    /// Returns
    /// -------
    /// Catalog
    ///
    /// Raises
    /// ------
    /// MissingFileError
    ///     The folder does not exist.
    /// CatalogError
    ///     The folder holds no motor files. (Single bad files do not raise: they are listed in
    ///     :attr:`Catalog.rejected`.)
    #[staticmethod]
    #[pyo3(signature = (path = None))]
    fn open(py: Python<'_>, path: Option<PathBuf>) -> PyResult<Self> {
        let inner = py
            .detach(|| Catalog::open(&locate(path.as_deref())?))
            .map_err(PyRocketgramError::from)?;
        Ok(Self { inner })
    }

    /// Downloads the motor files of manufacturers from the ThrustCurve.org API into ``dest``.
    ///
    /// Files already present are not downloaded again; the metadata files are rewritten.
    ///
    /// Parameters
    /// ----------
    /// manufacturer : str or list of str
    ///     Manufacturer names or abbreviations, e.g. ``"AeroTech"`` or ``["AT", "CTI"]``.
    /// dest : str or os.PathLike
    ///     The catalogue folder written to (created if missing).
    /// api_url : str, optional
    ///     API root instead of the public one (a mirror, a test server).
    ///
    /// Returns
    /// -------
    /// FetchReport
    ///     Counts; ``complete`` is False if some files could not be obtained (``failures``
    ///     says why). Open the result with :meth:`Catalog.open`.
    ///
    /// Raises
    /// ------
    /// DownloadError
    ///     The API cannot be reached or answers with an error.
    /// InvalidValueError
    ///     The API does not know a manufacturer.
    #[staticmethod]
    #[pyo3(signature = (manufacturer, dest, *, api_url = None))]
    fn fetch(
        py: Python<'_>,
        manufacturer: &Bound<'_, PyAny>,
        dest: PathBuf,
        api_url: Option<String>,
    ) -> PyResult<PyFetchReport> {
        let mut options = FetchOptions::new(manufacturer_list(manufacturer)?, dest);
        if let Some(url) = api_url {
            options.base_url = url;
        }
        let report = py
            .detach(|| fetch_catalog(&options, &mut |_| {}))
            .map_err(PyRocketgramError::from)?;
        Ok(report.into())
    }

    /// The one motor a name means.
    ///
    /// Tried in order: exact designation (case-insensitive, ``-`` ignored), common name, then
    /// designations starting with ``name``.
    ///
    /// Parameters
    /// ----------
    /// name : str
    ///     E.g. ``"J350W"``, ``"J350"``.
    /// manufacturer : str, optional
    ///     Look only among this manufacturer's motors (name, abbreviation or folder).
    ///
    /// Returns
    /// -------
    /// Motor
    ///
    /// Raises
    /// ------
    /// MotorLookupError
    ///     Nothing, or more than one motor, matches (the message lists candidates).
    #[pyo3(signature = (name, *, manufacturer = None))]
    fn find(&self, py: Python<'_>, name: &str, manufacturer: Option<&str>) -> PyResult<PyMotor> {
        let m = self
            .inner
            .find_in(name, manufacturer)
            .map_err(PyRocketgramError::from)?;
        PyMotor::from_catalog(py, m)
    }

    /// Motors passing every filter given, in catalogue order (manufacturer, class, impulse).
    ///
    /// Parameters
    /// ----------
    /// manufacturer : str, optional
    ///     Name, abbreviation or folder (case-insensitive).
    /// impulse_class : str, optional
    ///     ``"A"`` to ``"O"``, ``"1/2A"``, ...
    /// diameter_mm : float, optional
    ///     Motor diameter, mm (within 0.6 mm).
    ///
    /// Returns
    /// -------
    /// list of Motor
    ///
    /// Raises
    /// ------
    /// InvalidValueError
    ///     ``impulse_class`` is not a class letter.
    /// MotorLookupError
    ///     No manufacturer of that name is in the catalogue.
    #[pyo3(signature = (*, manufacturer = None, impulse_class = None, diameter_mm = None))]
    fn motors(
        &self,
        py: Python<'_>,
        manufacturer: Option<String>,
        impulse_class: Option<&str>,
        diameter_mm: Option<f64>,
    ) -> PyResult<Vec<PyMotor>> {
        let class = impulse_class
            .map(str::parse::<ImpulseClass>)
            .transpose()
            .map_err(PyRocketgramError::from)?;
        if let Some(m) = &manufacturer {
            self.inner
                .check_manufacturer(m)
                .map_err(PyRocketgramError::from)?;
        }
        let filter = Filter {
            manufacturer,
            class,
            diameter_mm,
        };
        self.inner
            .select(&filter)
            .into_iter()
            .map(|m| PyMotor::from_catalog(py, m))
            .collect()
    }

    /// Display names of all manufacturers, sorted.
    #[getter]
    fn manufacturers(&self) -> Vec<String> {
        self.inner.manufacturer_names()
    }

    /// The folder the catalogue was loaded from.
    #[getter]
    fn root(&self) -> String {
        self.inner.root().display().to_string()
    }

    /// Files that could not be used: ``(path, reason)`` pairs.
    #[getter]
    fn rejected(&self) -> Vec<(String, String)> {
        self.inner
            .rejected()
            .iter()
            .map(|r| (r.path.display().to_string(), r.error.to_string()))
            .collect()
    }

    fn __len__(&self) -> usize {
        self.inner.motors().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Catalog({:?}, motors={})",
            self.inner.root().display().to_string(),
            self.inner.motors().len()
        )
    }
}
