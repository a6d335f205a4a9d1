//! `_core.flights`: the apexes of many rockets on one motor, flat arrays in and out; the
//! Python function `rocketgram.flights` broadcasts its arguments and reshapes the result.

use numpy::{PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rocketgram_core::{Apex, Drag, FlightModel, FlightStatus, Named};

use crate::arrays::vector;
use crate::config::Settings;
use crate::error::{PyRocketgramError, invalid};
use crate::flight::{DragGiven, drag_given};
use crate::motor::PyMotor;

/// The most rockets one call flies (a limit on what a caller can make huge: at a few µs per
/// rocket this is minutes of work on two cores, and nine float arrays of 800 MB).
pub const MAX_FLIGHTS: usize = 100_000_000;

/// Rockets flown between two checks for Ctrl-C (a few ms of work on two cores).
const CHUNK: usize = 16_384;

/// The values of one argument, one per rocket: an array of `n`, or one value for all.
fn per_rocket(
    name: &'static str,
    values: &PyReadonlyArray1<'_, f64>,
    n: usize,
) -> PyResult<Vec<f64>> {
    let v = values.as_array();
    match v.len() {
        len if len == n => Ok(v.to_vec()),
        _ => Err(invalid(
            name,
            format!(
                "{name} has {} values for {n} masses: give one per mass",
                values.len()
            ),
        )
        .into()),
    }
}

/// One float field of an apex.
type ApexField = fn(&Apex) -> f64;

/// The drag parameter `K` at the site of every rocket, from `k` or from `diameter` with `cd`.
fn ks_of(
    model: &FlightModel,
    n: usize,
    k: Option<&PyReadonlyArray1<'_, f64>>,
    diameter: Option<&PyReadonlyArray1<'_, f64>>,
    cd: Option<&PyReadonlyArray1<'_, f64>>,
) -> PyResult<Vec<f64>> {
    match drag_given(diameter, cd, k)? {
        DragGiven::K(k) => per_rocket("k", k, n),
        DragGiven::Body(d, c) => {
            let (d, c) = (per_rocket("diameter", d, n)?, per_rocket("cd", c, n)?);
            d.iter()
                .zip(&c)
                .map(|(&diameter_m, &cd)| {
                    model
                        .k_site(&Drag::Body { diameter_m, cd })
                        .map_err(|e| PyRocketgramError::from(e).into())
                })
                .collect()
        }
    }
}

/// Apexes of many rockets on one motor (see `rocketgram.flights`, which broadcasts): `mass`
/// and `k` (or `diameter` and `cd`) are 1-D float64 arrays of one length. Returns a dict of
/// 1-D arrays: the fields of the apex and ``status`` as indices into ``status_names``.
///
/// Computed by [`FlightModel::apexes`] (lanes of four neighbouring masses, all cores),
/// with the GIL released, [`CHUNK`] rockets at a time with a check for Ctrl-C between
/// (`KeyboardInterrupt`). Each value is bit-identical to `flight()` for the same rocket (test
/// `tests/python/test_api.py::test_flights_equal_single_flights`).
#[pyfunction]
#[pyo3(signature = (motor, mass, k = None, diameter = None, cd = None, **settings))]
pub fn flights<'py>(
    py: Python<'py>,
    motor: &PyMotor,
    mass: PyReadonlyArray1<'py, f64>,
    k: Option<PyReadonlyArray1<'py, f64>>,
    diameter: Option<PyReadonlyArray1<'py, f64>>,
    cd: Option<PyReadonlyArray1<'py, f64>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let Settings { site, config } = Settings::from_kwargs("flights", settings)?;
    let masses = mass.as_array().to_vec();
    let n = masses.len();
    if n > MAX_FLIGHTS {
        return Err(invalid(
            "mass",
            format!("{n} rockets in one call; at most {MAX_FLIGHTS}: split the arrays"),
        )
        .into());
    }
    let model = py
        .detach(|| motor.prepared(&site, &config))
        .map_err(PyRocketgramError::from)?;
    let ks = ks_of(&model, n, k.as_ref(), diameter.as_ref(), cd.as_ref())?;
    let mut apexes: Vec<Apex> = Vec::with_capacity(n);
    for start in (0..n).step_by(CHUNK) {
        let end = (start + CHUNK).min(n);
        let chunk = py
            .detach(|| model.apexes(&masses[start..end], &ks[start..end]))
            .map_err(PyRocketgramError::from)?;
        for (i, r) in (start..).zip(chunk) {
            match r {
                Ok(a) => apexes.push(a),
                Err(e) => {
                    let err = PyErr::from(PyRocketgramError::from(e));
                    let note = format!(
                        "at index {i} of the broadcast arrays: mass {} kg, K {} kg/m",
                        masses[i], ks[i]
                    );
                    // Exception notes are Python 3.11+; on 3.10 the message alone.
                    let value = err.value(py);
                    if value.hasattr("add_note")? {
                        value.call_method1("add_note", (note,))?;
                    }
                    return Err(err);
                }
            }
        }
        py.check_signals()?;
    }
    let out = PyDict::new(py);
    let column = |f: ApexField| -> Vec<f64> { apexes.iter().map(f).collect() };
    let fields: [(&str, ApexField); 10] = [
        ("t_0", |a| a.t_0),
        ("t_b", |a| a.t_b),
        ("h_b", |a| a.h_b),
        ("v_b", |a| a.v_b),
        ("t_s", |a| a.t_s),
        ("h_s", |a| a.h_s),
        ("ideal_delay_s", |a| {
            if a.status == FlightStatus::Apex {
                a.coast_time_s()
            } else {
                0.0
            }
        }),
        ("max_velocity_m_s", |a| a.max_velocity_m_s),
        ("max_mach", |a| a.max_mach),
        ("thrust_to_weight", |a| a.thrust_to_weight),
    ];
    for (name, f) in fields {
        out.set_item(name, vector(py, &column(f)))?;
    }
    out.set_item("k", vector(py, &ks))?;
    let statuses: Vec<u8> = apexes
        .iter()
        .map(|a| {
            let i = FlightStatus::ALL
                .iter()
                .position(|(s, _, _)| *s == a.status)
                .unwrap_or(0);
            u8::try_from(i).unwrap_or(u8::MAX)
        })
        .collect();
    out.set_item("status", vector(py, &statuses))?;
    out.set_item("status_names", FlightStatus::names())?;
    Ok(out)
}
