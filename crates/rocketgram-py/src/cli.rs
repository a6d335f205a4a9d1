//! `cli_main`: the `rocketgram` command line (`rocketgram-cli`) for the Python package's
//! `rocketgram` command and `python -m rocketgram`. The command line runs in Rust with the GIL
//! released; its drawing commands come back to Python through the `draw` callback
//! (`rocketgram.cli`'s registry) with their parsed arguments.

use std::ffi::OsString;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rocketgram_cli::{Drawing, Exit, Host, HostError};
use serde_json::Value;

/// The host of the Python package: it draws by calling `draw(name, args)`, and catches SIGINT
/// and SIGTERM during the stoppable work by calling `catch(on)` (which installs Python handlers
/// raising `KeyboardInterrupt` and `rocketgram.cli.Terminated`, and restores the previous ones)
/// and polling them with `check_signals`.
struct PyHost {
    draw: Py<PyAny>,
    catch: Option<Py<PyAny>>,
    /// An exception of `draw` that `rocketgram.cli` did not handle itself (Ctrl-C, a bug):
    /// raised once the command line returns.
    raised: Option<PyErr>,
}

/// A JSON value as the Python value `json.loads` would give.
fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, None, f) => f.unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let items = items
                .iter()
                .map(|v| to_python(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(fields) => {
            let dict = PyDict::new(py);
            for (k, v) in fields {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

impl Host for PyHost {
    fn can_draw(&self) -> bool {
        true
    }

    fn draw(&mut self, drawing: &Drawing) -> anyhow::Result<Exit> {
        let called = Python::attach(|py| -> PyResult<i64> {
            let args = to_python(py, &drawing.args)?;
            self.draw.call1(py, (drawing.command, args))?.extract(py)
        });
        match called {
            Ok(code) => Ok(Exit::from_code(code)),
            Err(e) => {
                self.raised = Some(e);
                Err(HostError.into())
            }
        }
    }

    fn catch_signals(&mut self, on: bool) {
        if let Some(catch) = &self.catch
            && let Err(e) = Python::attach(|py| catch.call1(py, (on,)).map(drop))
        {
            self.raised.get_or_insert(e);
        }
    }

    fn interrupted(&mut self) -> Option<Exit> {
        self.catch.as_ref()?;
        let e = Python::attach(|py| py.check_signals()).err()?;
        // KeyboardInterrupt is SIGINT; the SIGTERM handler raises rocketgram.cli.Terminated.
        let sigint =
            Python::attach(|py| e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py));
        Some(if sigint {
            Exit::Interrupted
        } else {
            Exit::Terminated
        })
    }
}

/// Runs the ``rocketgram`` command line on ``argv`` (the program name first) and returns its
/// exit status: 0 done, 1 failure (one line on stderr), 2 bad usage, 130/143 stopped by
/// SIGINT/SIGTERM. The Rust commands run with the GIL released and print to the process's
/// stdout and stderr; a drawing command calls ``draw(name, args)`` with the parsed arguments
/// as a dict, which returns its exit status. Around the work that stops cleanly (computing
/// nomograms, the guide) ``catch(True)`` and ``catch(False)`` are called: ``catch`` installs
/// and removes the signal handlers that are then polled.
///
/// Use :func:`rocketgram.cli.main`, which passes its registry of drawing commands.
///
/// Raises
/// ------
/// Exception
///     Whatever ``draw`` raised and did not turn into an exit status (``KeyboardInterrupt``).
#[pyfunction]
#[pyo3(signature = (argv, draw, catch = None))]
pub fn cli_main(
    py: Python<'_>,
    argv: Vec<OsString>,
    draw: Py<PyAny>,
    catch: Option<Py<PyAny>>,
) -> PyResult<u8> {
    let mut host = PyHost {
        draw,
        catch,
        raised: None,
    };
    let exit = py.detach(|| rocketgram_cli::main_with(argv, &mut host));
    match host.raised.take() {
        Some(e) => Err(e),
        None => Ok(exit.code()),
    }
}
