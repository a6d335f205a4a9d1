//! `write_nomograms()`: a whole catalogue run into a results file, the same run as
//! `rocketgram nomograms` (`rocketgram_io::batch`).

use std::ops::ControlFlow;
use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::ImpulseClass;
use rocketgram_core::nomogram::{DEFAULT_GRID_POINTS, NomogramOptions};
use rocketgram_io::batch::{BatchReport, BatchSetup, write_nomograms as run_batch};
use rocketgram_io::catalog::Filter;

use crate::config::Settings;
use crate::error::PyRocketgramError;
use crate::motor::PyCatalog;

/// What a catalogue run did.
#[pyclass(module = "rocketgram._core", name = "BatchReport", frozen)]
pub struct PyBatchReport {
    /// The results file written.
    #[pyo3(get)]
    path: String,
    /// Motors in the run.
    #[pyo3(get)]
    total: usize,
    /// Motors whose nomogram is in the file.
    #[pyo3(get)]
    done: usize,
    /// ``(manufacturer, designation, reason)`` of every motor that failed.
    #[pyo3(get)]
    failed: Vec<(String, String, String)>,
    /// Worker threads used.
    #[pyo3(get)]
    threads: usize,
    /// Wall time of the run, s.
    #[pyo3(get)]
    elapsed_s: f64,
    /// Size of the results file, bytes.
    #[pyo3(get)]
    bytes: u64,
}

#[pymethods]
impl PyBatchReport {
    fn __repr__(&self) -> String {
        format!(
            "BatchReport({:?}, done={}, failed={}, elapsed_s={:.1})",
            self.path,
            self.done,
            self.failed.len(),
            self.elapsed_s
        )
    }
}

/// Computes the nomograms of a selection of catalogue motors in parallel and writes them to a
/// results file (MCAP), exactly as ``rocketgram nomograms`` does. Read it back with
/// :func:`open_results`.
///
/// Parameters
/// ----------
/// catalog : Catalog
/// path : str or os.PathLike
///     The results file; replaced only when the run finishes.
/// motors : sequence of str, default ()
///     Designations or common names; default every motor passing ``manufacturer`` and
///     ``impulse_class``.
/// manufacturer : str, optional
///     Only this manufacturer's motors (with ``motors``: where to look them up).
/// impulse_class : str, optional
///     Only this class, ``"A"`` to ``"O"``, ``"1/2A"``, ...
/// grid : int, default 64
///     Grid points on both axes, 2 to 1024.
/// threads : int, optional
///     Worker threads, 1 to 256; default every core.
/// extra_apogee : sequence of float, default ()
///     Apogee lines on top of the round ones (a waiver ceiling), m.
/// delay_tolerance : float, default 1.0
///     Half width of the delay bands, s.
/// site_altitude, model, temperature_offset, g0, gravity, rho, steps, segment_steps
///     As for :func:`flight`.
/// progress : callable, optional
///     Called as ``progress(done, total, motor_designation, error_or_None)`` after each motor,
///     in order. An exception it raises stops the run (the file is not written) and is raised.
///
/// Returns
/// -------
/// BatchReport
///     A motor whose nomogram fails is listed in ``failed``; the others are written.
///
/// Raises
/// ------
/// MotorLookupError
///     A motor name or manufacturer the catalogue does not have, or an empty selection.
/// InvalidValueError
///     A bad grid, tolerance, class or site.
/// FileAccessError
///     The results file cannot be written.
#[pyfunction]
#[pyo3(signature = (catalog, path, *, motors = Vec::new(), manufacturer = None,
    impulse_class = None, grid = DEFAULT_GRID_POINTS, threads = None, extra_apogee = Vec::new(),
    delay_tolerance = 1.0, progress = None, **settings))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
pub fn write_nomograms(
    py: Python<'_>,
    catalog: &PyCatalog,
    path: PathBuf,
    motors: Vec<String>,
    manufacturer: Option<String>,
    impulse_class: Option<&str>,
    grid: usize,
    threads: Option<usize>,
    extra_apogee: Vec<f64>,
    delay_tolerance: f64,
    progress: Option<Py<PyAny>>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyBatchReport> {
    let threads = threads
        .map(rocketgram_core::limits::check_threads)
        .transpose()
        .map_err(PyRocketgramError::Core)?;
    let Settings { site, config } = Settings::from_kwargs("write_nomograms", settings)?;
    let class = impulse_class
        .map(str::parse::<ImpulseClass>)
        .transpose()
        .map_err(PyRocketgramError::from)?;
    let filter = Filter {
        manufacturer,
        class,
        diameter_mm: None,
    };
    let chosen = catalog
        .inner
        .selection(&motors, &filter)
        .map_err(PyRocketgramError::from)?;
    let options = NomogramOptions {
        mass_points: grid,
        k_points: grid,
        extra_apogee_m: extra_apogee,
        delay_tolerance_s: delay_tolerance,
        ..NomogramOptions::default()
    };
    // Bad options are the caller's error before any work, not a failure of every motor.
    options.validate().map_err(PyRocketgramError::Core)?;
    let setup = BatchSetup {
        site,
        config,
        options,
        threads,
    };
    let total = chosen.len();
    // The first Python exception from the callback (or Ctrl-C), raised once the run has stopped.
    let mut raised: Option<PyErr> = None;
    let result = crate::interrupt::detach_stoppable(py, |stop| {
        run_batch(&chosen, &setup, &path, stop, &mut |i, result| {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return ControlFlow::Break(());
            }
            let called = Python::attach(|py| -> PyResult<()> {
                if let Some(callback) = &progress {
                    let error = result.as_ref().err().map(ToString::to_string);
                    callback.call1(py, (i + 1, total, chosen[i].designation.clone(), error))?;
                }
                Ok(())
            });
            match called {
                Ok(()) => ControlFlow::Continue(()),
                Err(e) => {
                    raised = Some(e);
                    ControlFlow::Break(())
                }
            }
        })
    })?;
    if let Some(e) = raised {
        return Err(e);
    }
    let report: BatchReport = result.map_err(PyRocketgramError::from)?;
    let failed = chosen
        .iter()
        .zip(&report.results)
        .filter_map(|(m, r)| {
            r.as_ref()
                .err()
                .map(|e| (m.manufacturer.clone(), m.designation.clone(), e.to_string()))
        })
        .collect::<Vec<_>>();
    Ok(PyBatchReport {
        path: report.file.path.display().to_string(),
        total,
        done: total - failed.len(),
        failed,
        threads: report.threads,
        elapsed_s: report.elapsed.as_secs_f64(),
        bytes: report.file.bytes,
    })
}
