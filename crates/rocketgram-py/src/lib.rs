//! # rocketgram-py: the Python module `rocketgram._core`
//!
//! Thin adapters over `rocketgram-core` and `rocketgram-io`: each function extracts its
//! arguments, runs the Rust call with the GIL released (`py.detach`) and converts the result
//! into Python objects and numpy arrays. The Python package around it lives in
//! `python/rocketgram`; the exception hierarchy in [`error`].

mod arrays;
mod batch;
mod calibrate;
mod cli;
mod config;
mod error;
mod flight;
mod flights;
mod guide;
mod interrupt;
mod limits;
mod motor;
mod nomogram;
mod results;
mod units;

use pyo3::prelude::*;

/// The compiled part of rocketgram (use the `rocketgram` package, which re-exports it).
#[pymodule]
mod _core {
    #[pymodule_export]
    use super::batch::{PyBatchReport, write_nomograms};
    #[pymodule_export]
    use super::calibrate::{PyCalibration, calibrate};
    #[pymodule_export]
    use super::cli::cli_main;
    #[pymodule_export]
    use super::flight::{PyFlightResult, PyTrajectory, flight, standard_density};
    #[pymodule_export]
    use super::flights::flights;
    #[pymodule_export]
    use super::guide::{
        PyDragTable, PyGuideEntry, PyGuideResult, PyRocket, guide, read_drag_table,
    };
    #[pymodule_export]
    use super::limits::{PyCdMargin, PyCeilingLimits, PySafeMass, limits};
    #[pymodule_export]
    use super::motor::{PyCatalog, PyFetchReport, PyMotor, PyMotorCurve, read_motor_file};
    #[pymodule_export]
    use super::nomogram::{
        PyBestMass, PyDelayLine, PyLevelLine, PyLinePiece, PyNomogram, PySurfaces, nomogram,
        surface,
    };
    #[pymodule_export]
    use super::results::{PyFailure, PyNomogramRecord, PyResults, open_results};
    #[pymodule_export]
    use super::units::{parse_diameter, parse_length, parse_mass};

    use super::*;
    use rocketgram_core::nomogram::{
        DEFAULT_GRID_POINTS, FLAG_HIGH_MACH, FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF,
    };

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        // A system that cannot start threads: an OSError at import, not a panic later.
        rocketgram_io::batch::start_global_pool().map_err(super::error::PyRocketgramError::from)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("MAX_FLIGHTS", super::flights::MAX_FLIGHTS)?;
        m.add("FLAG_LOW_THRUST_TO_WEIGHT", FLAG_LOW_THRUST_TO_WEIGHT)?;
        m.add("FLAG_HIGH_MACH", FLAG_HIGH_MACH)?;
        m.add("FLAG_NO_LIFTOFF", FLAG_NO_LIFTOFF)?;
        m.add("DEFAULT_GRID_POINTS", DEFAULT_GRID_POINTS)?;
        error::register(m)
    }
}
