//! `open_results`: a results file of `rocketgram nomograms` (`rocketgram_io::results`) as
//! Python objects. Each record's nomogram is the same `Nomogram` class `nomogram()` returns,
//! so everything that draws one draws the other.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyIterator, PyList};
use rocketgram_core::Named;
use rocketgram_io::lookup::{Among, MotorName};
use rocketgram_io::results::{Contents, FailureRecord, NomogramRecord, read_contents};

use crate::error::PyRocketgramError;
use crate::motor::PyMotor;
use crate::nomogram::{PyNomogram, Site};

/// One motor of a results file: its identity, where its data come from, how it was computed
/// and its nomogram.
#[pyclass(module = "rocketgram._core", name = "NomogramRecord", frozen)]
pub struct PyNomogramRecord {
    /// 0-based position in the file (the MCAP message sequence).
    #[pyo3(get)]
    index: usize,
    /// Manufacturer name, e.g. ``"AeroTech"``.
    #[pyo3(get)]
    manufacturer: String,
    /// Manufacturer abbreviation, e.g. ``"AT"``.
    #[pyo3(get)]
    manufacturer_abbrev: String,
    /// Designation, e.g. ``"J350W"``.
    #[pyo3(get)]
    designation: String,
    /// Common name, e.g. ``"J350"``.
    #[pyo3(get)]
    common_name: String,
    /// Impulse class letter of the designation.
    #[pyo3(get)]
    impulse_class: String,
    /// ThrustCurve.org motor id, if known.
    #[pyo3(get)]
    motor_id: Option<String>,
    /// ThrustCurve.org id of the data file, if known.
    #[pyo3(get)]
    simfile_id: Option<String>,
    /// ``"cert"``, ``"mfr"``, ``"user"`` or ``"unknown"``.
    #[pyo3(get)]
    data_source: &'static str,
    /// ``"RASP"`` or ``"RockSim"``.
    #[pyo3(get)]
    format: &'static str,
    /// File name of the data file the run used.
    #[pyo3(get)]
    source_file: String,
    /// SHA-256 of that file, hex.
    #[pyo3(get)]
    source_sha256: String,
    /// The delay field as the file writes it.
    #[pyo3(get)]
    delays_raw: String,
    /// Site altitude, m.
    #[pyo3(get)]
    site_altitude_m: f64,
    /// Temperature offset of the day, K.
    #[pyo3(get)]
    temperature_offset_k: f64,
    /// Air density at the site, kg/m³.
    #[pyo3(get)]
    site_density_kg_m3: f64,
    /// Speed of sound at the site, m/s.
    #[pyo3(get)]
    speed_of_sound_m_s: f64,
    /// ``"fm"``, ``"curve"`` or ``"atmosphere"``.
    #[pyo3(get)]
    model: &'static str,
    /// ``"constant"`` or ``"inverse_square"``.
    #[pyo3(get)]
    gravity: &'static str,
    /// Standard gravity, m/s².
    #[pyo3(get)]
    g0_m_s2: f64,
    /// Density that turned a diameter and ``Cd`` into ``K``, kg/m³ (None: the site's).
    #[pyo3(get)]
    rho_kg_m3: Option<f64>,
    /// Whether a Mach-dependent drag shape was used (``nomogram()`` cannot reproduce it).
    #[pyo3(get)]
    drag_shape: bool,
    /// Worst relative deviation of the true surface from any line's target.
    #[pyo3(get)]
    worst_rel_deviation: f64,
    /// Grid points with each flag set: ``{"low_thrust_to_weight": n, "high_mach": n,
    /// "no_liftoff": n}``.
    #[pyo3(get)]
    flagged_points: Py<PyDict>,
    /// The motor as the record describes it.
    #[pyo3(get)]
    motor: Py<PyMotor>,
    /// The nomogram.
    #[pyo3(get)]
    nomogram: Py<PyNomogram>,
    /// The keyword arguments of :func:`rocketgram.nomogram` that computed it.
    kwargs: Py<PyDict>,
}

#[pymethods]
impl PyNomogramRecord {
    /// The keyword arguments that give the same nomogram with :func:`rocketgram.nomogram`.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``rocketgram.nomogram(record.motor, **record.nomogram_kwargs())`` recomputes it
    ///     (a fresh dict on every call).
    fn nomogram_kwargs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.kwargs.bind(py).copy()
    }

    fn __repr__(&self) -> String {
        format!(
            "NomogramRecord({} {}, index={}, site_altitude_m={}, model={:?})",
            self.manufacturer, self.designation, self.index, self.site_altitude_m, self.model
        )
    }
}

fn record(py: Python<'_>, index: usize, r: NomogramRecord) -> PyResult<PyNomogramRecord> {
    let m = &r.motor;
    // The reader has checked that the record's motor is one the core accepts.
    let motor = PyMotor::from_record(py, m)?;
    let motor = Py::new(py, motor)?;
    let o = &r.options;
    let c = &r.flight_config;
    let kwargs = PyDict::new(py);
    kwargs.set_item("grid", (o.mass_points, o.k_points))?;
    kwargs.set_item("mass_range", o.mass_range_kg)?;
    kwargs.set_item("k_range", o.k_range_kg_m)?;
    kwargs.set_item("k_scale", o.k_scale.name())?;
    kwargs.set_item("max_lines", o.max_lines)?;
    kwargs.set_item("extra_apogee", o.extra_apogee_m.clone())?;
    kwargs.set_item("extra_apex_time", o.extra_apex_time_s.clone())?;
    kwargs.set_item("delay_tolerance", o.delay_tolerance_s)?;
    kwargs.set_item("support_points", o.support_points)?;
    kwargs.set_item("site_altitude", r.site.altitude_m)?;
    kwargs.set_item("model", c.model.name())?;
    kwargs.set_item("temperature_offset", r.site.temperature_offset_k)?;
    kwargs.set_item("g0", c.gravity.g0_m_s2)?;
    kwargs.set_item("gravity", c.gravity.model.name())?;
    kwargs.set_item("rho", c.density_kg_m3)?;
    kwargs.set_item("steps", c.steps.coast)?;
    kwargs.set_item("segment_steps", c.steps.per_segment)?;
    let flagged = PyDict::new(py);
    flagged.set_item(
        "low_thrust_to_weight",
        r.flagged_points.low_thrust_to_weight,
    )?;
    flagged.set_item("high_mach", r.flagged_points.high_mach)?;
    flagged.set_item("no_liftoff", r.flagged_points.no_liftoff)?;
    let nomogram = PyNomogram::build(
        py,
        motor.clone_ref(py),
        Site {
            model: c.model.name(),
            altitude_m: r.site.altitude_m,
            temperature_offset_k: r.site.temperature_offset_k,
            density_kg_m3: r.site.density_kg_m3,
        },
        r.nomogram,
    )?;
    let m = r.motor;
    Ok(PyNomogramRecord {
        index,
        manufacturer: m.manufacturer,
        manufacturer_abbrev: m.manufacturer_abbrev,
        designation: m.designation,
        common_name: m.common_name,
        impulse_class: m.impulse_class,
        motor_id: m.motor_id,
        simfile_id: m.simfile_id,
        data_source: m.data_source.name(),
        format: m.format.name(),
        source_file: m.source_file,
        source_sha256: m.source_sha256,
        delays_raw: m.delays_raw,
        site_altitude_m: r.site.altitude_m,
        temperature_offset_k: r.site.temperature_offset_k,
        site_density_kg_m3: r.site.density_kg_m3,
        speed_of_sound_m_s: r.site.speed_of_sound_m_s,
        model: c.model.name(),
        gravity: c.gravity.model.name(),
        g0_m_s2: c.gravity.g0_m_s2,
        rho_kg_m3: c.density_kg_m3,
        drag_shape: c.drag_shape.is_some(),
        worst_rel_deviation: r.worst_rel_deviation,
        flagged_points: flagged.unbind(),
        motor,
        nomogram: Py::new(py, nomogram)?,
        kwargs: kwargs.unbind(),
    })
}

/// A motor of the run whose nomogram is missing from the file, and why.
#[pyclass(module = "rocketgram._core", name = "Failure", frozen, get_all)]
pub struct PyFailure {
    /// Manufacturer name.
    manufacturer: String,
    /// Designation.
    designation: String,
    /// ThrustCurve.org motor id, if known.
    motor_id: Option<String>,
    /// File name of the data file.
    source_file: String,
    /// The error the run reported.
    error: String,
}

#[pymethods]
impl PyFailure {
    fn __repr__(&self) -> String {
        format!(
            "Failure({} {}: {})",
            self.manufacturer, self.designation, self.error
        )
    }
}

impl From<FailureRecord> for PyFailure {
    fn from(f: FailureRecord) -> Self {
        Self {
            manufacturer: f.manufacturer,
            designation: f.designation,
            motor_id: f.motor_id,
            source_file: f.source_file,
            error: f.error,
        }
    }
}

/// The content of a results file: its nomogram records in file order and its failures.
#[pyclass(module = "rocketgram._core", name = "Results", frozen, sequence)]
pub struct PyResults {
    /// The file.
    #[pyo3(get)]
    path: String,
    file: PathBuf,
    records: Vec<Py<PyNomogramRecord>>,
    /// The names of the records' motors, for lookups ([`rocketgram_io::lookup`]).
    names: Vec<MotorName>,
    /// Motors whose nomogram failed in the run, in file order.
    #[pyo3(get)]
    failures: Vec<Py<PyFailure>>,
}

impl PyResults {
    fn among(&self) -> Among<'_, MotorName> {
        Among::new(&self.names, &self.file)
    }
}

#[pymethods]
impl PyResults {
    /// The records, in file order.
    #[getter]
    fn records(&self, py: Python<'_>) -> Vec<Py<PyNomogramRecord>> {
        self.records.iter().map(|r| r.clone_ref(py)).collect()
    }

    /// Designations of the records, in file order.
    #[getter]
    fn designations(&self) -> Vec<String> {
        self.names.iter().map(|n| n.designation.clone()).collect()
    }

    /// The record of one motor, by the catalogue's rule (:meth:`Catalog.find`): exact
    /// designation, then common name, then designations starting with ``name`` (case, spaces
    /// and dashes ignored).
    ///
    /// Parameters
    /// ----------
    /// name : str
    ///     E.g. ``"J350W"``.
    /// manufacturer : str, optional
    ///     Manufacturer name or abbreviation, when several manufacturers share the name.
    ///
    /// Returns
    /// -------
    /// NomogramRecord
    ///
    /// Raises
    /// ------
    /// MotorLookupError
    ///     No record, or several, match; the message lists the candidates or the closest names.
    #[pyo3(signature = (name, *, manufacturer = None))]
    fn find(
        &self,
        py: Python<'_>,
        name: &str,
        manufacturer: Option<&str>,
    ) -> PyResult<Py<PyNomogramRecord>> {
        let i = self
            .among()
            .find(name, manufacturer)
            .map_err(|e| PyRocketgramError::Io(e.into()))?;
        Ok(self.records[i].clone_ref(py))
    }

    /// The records of some motors, in file order without duplicates: each of ``motors`` as
    /// :meth:`find` gives it, or, without names, every record (of ``manufacturer`` if given).
    ///
    /// Parameters
    /// ----------
    /// motors : sequence of str, default ()
    ///     Designations or common names.
    /// manufacturer : str, optional
    ///     Only this manufacturer's records (with ``motors``: where to look them up).
    ///
    /// Returns
    /// -------
    /// list of NomogramRecord
    ///
    /// Raises
    /// ------
    /// MotorLookupError
    ///     A name matches no record, or several; no record of ``manufacturer``.
    #[pyo3(signature = (motors = Vec::new(), *, manufacturer = None))]
    fn select(
        &self,
        py: Python<'_>,
        motors: Vec<String>,
        manufacturer: Option<&str>,
    ) -> PyResult<Vec<Py<PyNomogramRecord>>> {
        let chosen = self
            .among()
            .select(&motors, manufacturer)
            .map_err(|e| PyRocketgramError::Io(e.into()))?;
        Ok(chosen
            .into_iter()
            .map(|i| self.records[i].clone_ref(py))
            .collect())
    }

    fn __len__(&self) -> usize {
        self.records.len()
    }

    fn __getitem__(&self, py: Python<'_>, index: isize) -> PyResult<Py<PyNomogramRecord>> {
        let n = self.records.len();
        let i = if index < 0 {
            index.checked_add_unsigned(n)
        } else {
            Some(index)
        };
        match i.and_then(|i| usize::try_from(i).ok()) {
            Some(i) if i < n => Ok(self.records[i].clone_ref(py)),
            _ => Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "record index {index} out of range: the file has {n} records"
            ))),
        }
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyList::new(py, self.records(py))?.try_iter()
    }

    /// Whether a name matches any record (as :meth:`find` would, ambiguous names included).
    fn __contains__(&self, name: &str) -> bool {
        self.among()
            .matching(name, None)
            .is_ok_and(|m| !m.hits.is_empty())
    }

    fn __repr__(&self) -> String {
        format!(
            "Results({:?}, records={}, failures={})",
            self.path,
            self.records.len(),
            self.failures.len()
        )
    }
}

/// Reads a results file written by ``rocketgram nomograms``.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The MCAP file.
///
/// Returns
/// -------
/// Results
///     Its records in file order (``len()``, iteration, ``results[i]``,
///     ``results.find("J350W")``) and the failures the run recorded.
///
/// Raises
/// ------
/// MissingFileError
///     The file does not exist (a ``FileNotFoundError``).
/// FileAccessError
///     It cannot be read.
/// ResultsFileError
///     It is not an MCAP file, a record has another schema or schema version, or the data
///     are corrupt; ``path`` names the file.
#[pyfunction]
pub fn open_results(py: Python<'_>, path: PathBuf) -> PyResult<PyResults> {
    let contents: Contents = py
        .detach(|| read_contents(&path))
        .map_err(PyRocketgramError::Io)?;
    let shown = path.display().to_string();
    let names = contents
        .nomograms
        .iter()
        .map(|r| MotorName::from(&r.motor))
        .collect();
    let records = contents
        .nomograms
        .into_iter()
        .enumerate()
        .map(|(i, r)| Py::new(py, record(py, i, r)?))
        .collect::<PyResult<Vec<_>>>()?;
    let failures = contents
        .failures
        .into_iter()
        .map(|f| Py::new(py, PyFailure::from(f)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(PyResults {
        path: shown,
        file: path,
        records,
        names,
        failures,
    })
}
