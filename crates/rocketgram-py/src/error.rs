//! The Python exception hierarchy of rocketgram and the ONE place where Rust errors become
//! Python exceptions.
//!
//! ```text
//! RocketgramError(Exception)                      base of everything rocketgram raises
//! ├── InvalidValueError(RocketgramError, ValueError)   a parameter out of range, a bad option
//! ├── FileAccessError(RocketgramError, OSError)        a file or folder cannot be read/written
//! │   └── MissingFileError(FileAccessError, FileNotFoundError)   it does not exist
//! ├── CatalogError(RocketgramError)                    a malformed motor/metadata file (.path, .line)
//! ├── ResultsFileError(RocketgramError)                not a results file, or a corrupt one (.path)
//! ├── MotorLookupError(RocketgramError, LookupError)   no motor, or several, match a name
//! ├── IntegrationError(RocketgramError)                numerical failure (divergence, no apex)
//! └── DownloadError(RocketgramError)                   the ThrustCurve.org download failed (.url)
//! ```
//!
//! The classes are made with Python's `type()` (PyO3's `create_exception!` takes one base only,
//! and the value and file errors must also be the matching built-in exceptions). The conversion
//! [`From<PyRocketgramError> for PyErr`] matches every variant of the core and io errors with no
//! catch-all arm, so a new Rust variant does not compile until someone chooses its Python class.

use pyo3::exceptions::{PyException, PyFileNotFoundError, PyLookupError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// `errno` of "no such file or directory", for a missing file without an OS error code.
const ENOENT: i32 = 2;
/// `errno` of "file exists", for an output path taken by something that is not a regular file.
const EEXIST: i32 = 17;
/// `errno` of "device or resource busy", for an output another run is writing.
const EBUSY: i32 = 16;

/// The rocketgram exception classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// `RocketgramError`.
    Base,
    /// `InvalidValueError`.
    InvalidValue,
    /// `FileAccessError`.
    FileAccess,
    /// `MissingFileError`.
    MissingFile,
    /// `CatalogError`.
    Catalog,
    /// `ResultsFileError`.
    ResultsFile,
    /// `MotorLookupError`.
    MotorLookup,
    /// `IntegrationError`.
    Integration,
    /// `DownloadError`.
    Download,
}

/// Every class, in the order they are added to the module.
pub const ALL_CLASSES: [Class; 9] = [
    Class::Base,
    Class::InvalidValue,
    Class::FileAccess,
    Class::MissingFile,
    Class::Catalog,
    Class::ResultsFile,
    Class::MotorLookup,
    Class::Integration,
    Class::Download,
];

static TYPES: [PyOnceLock<Py<PyType>>; 9] = [
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
    PyOnceLock::new(),
];

impl Class {
    /// The class name in `rocketgram.exceptions`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Base => "RocketgramError",
            Self::InvalidValue => "InvalidValueError",
            Self::FileAccess => "FileAccessError",
            Self::MissingFile => "MissingFileError",
            Self::Catalog => "CatalogError",
            Self::ResultsFile => "ResultsFileError",
            Self::MotorLookup => "MotorLookupError",
            Self::Integration => "IntegrationError",
            Self::Download => "DownloadError",
        }
    }

    fn index(self) -> usize {
        match self {
            Self::Base => 0,
            Self::InvalidValue => 1,
            Self::FileAccess => 2,
            Self::MissingFile => 3,
            Self::Catalog => 4,
            Self::MotorLookup => 5,
            Self::Integration => 6,
            Self::Download => 7,
            Self::ResultsFile => 8,
        }
    }

    fn doc(self) -> &'static str {
        match self {
            Self::Base => "Base class of every error rocketgram raises.",
            Self::InvalidValue => {
                "A parameter is out of its allowed range or an option is unknown; the message \
                 names the parameter, the value and what is allowed. `parameter` holds the name \
                 when known."
            }
            Self::FileAccess => "A file or folder cannot be read or written (an OSError).",
            Self::MissingFile => "A file or folder does not exist (a FileNotFoundError).",
            Self::Catalog => {
                "A motor data file or catalogue metadata file is malformed, or a folder holds no \
                 motor files. `path` is the file, `line` the 1-based line (None if unknown)."
            }
            Self::ResultsFile => {
                "A file given as a results file is not one: not MCAP, no nomogram channel of \
                 the expected schema, another schema version, or corrupt data. `path` is the \
                 file; the message says what is wrong (and which message, which motor)."
            }
            Self::MotorLookup => {
                "No motor of the catalogue, or more than one, matches the name given; the \
                 message lists the candidates."
            }
            Self::Integration => {
                "The numerical integration failed (diverged, or the apex search did not \
                 converge), or a level line could not be fitted."
            }
            Self::Download => {
                "A download from the ThrustCurve.org API failed; `url` is the request."
            }
        }
    }

    /// Attributes with a `None` default on the class.
    fn attributes(self) -> &'static [&'static str] {
        match self {
            Self::InvalidValue => &["parameter"],
            Self::Catalog => &["path", "line"],
            Self::ResultsFile => &["path"],
            Self::Download => &["url"],
            Self::Base
            | Self::FileAccess
            | Self::MissingFile
            | Self::MotorLookup
            | Self::Integration => &[],
        }
    }

    fn bases(self, py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
        let base = |c: Class| c.type_object(py);
        let bases: Vec<Bound<'_, PyType>> = match self {
            Self::Base => vec![py.get_type::<PyException>()],
            Self::InvalidValue => vec![base(Self::Base)?, py.get_type::<PyValueError>()],
            Self::FileAccess => vec![base(Self::Base)?, py.get_type::<PyOSError>()],
            Self::MissingFile => vec![
                base(Self::FileAccess)?,
                py.get_type::<PyFileNotFoundError>(),
            ],
            Self::MotorLookup => vec![base(Self::Base)?, py.get_type::<PyLookupError>()],
            Self::Catalog | Self::ResultsFile | Self::Integration | Self::Download => {
                vec![base(Self::Base)?]
            }
        };
        PyTuple::new(py, bases)
    }

    /// The Python class, created on first use.
    pub fn type_object(self, py: Python<'_>) -> PyResult<Bound<'_, PyType>> {
        let ty = TYPES[self.index()].get_or_try_init(py, || -> PyResult<Py<PyType>> {
            let namespace = PyDict::new(py);
            namespace.set_item("__module__", "rocketgram.exceptions")?;
            namespace.set_item("__doc__", self.doc())?;
            for attr in self.attributes() {
                namespace.set_item(*attr, py.None())?;
            }
            let made = py
                .get_type::<PyType>()
                .call1((self.name(), self.bases(py)?, namespace))?;
            Ok(made.cast_into::<PyType>()?.unbind())
        })?;
        Ok(ty.bind(py).clone())
    }
}

/// Everything the bindings can fail with.
#[derive(Debug)]
pub enum PyRocketgramError {
    /// From the numerical core.
    Core(rocketgram_core::Error),
    /// From the file formats, the catalogue or the download.
    Io(rocketgram_io::Error),
    /// An argument the bindings themselves check (e.g. an unknown model name).
    Value {
        /// The parameter as the Python caller named it.
        parameter: &'static str,
        /// The full message.
        message: String,
    },
    /// A broken invariant of the bindings (never expected).
    Internal(String),
}

impl From<rocketgram_core::Error> for PyRocketgramError {
    fn from(e: rocketgram_core::Error) -> Self {
        Self::Core(e)
    }
}

impl From<rocketgram_io::Error> for PyRocketgramError {
    fn from(e: rocketgram_io::Error) -> Self {
        Self::Io(e)
    }
}

/// How the exception is constructed.
enum Args {
    /// `Class(message)`.
    Message(String),
    /// `Class(errno, strerror, filename)`, the `OSError` convention.
    Os(i32, String, String),
}

/// Class, constructor arguments and attributes of a core error.
fn core_parts(e: &rocketgram_core::Error) -> (Class, Option<&'static str>) {
    use rocketgram_core::Error as E;
    match e {
        E::OutOfRange { name, .. } => (Class::InvalidValue, Some(*name)),
        E::UnknownName { parameter, .. } => (Class::InvalidValue, Some(*parameter)),
        E::LiftoffMassBelowMotor { .. } | E::CannotLift { .. } => {
            (Class::InvalidValue, Some("mass"))
        }
        E::InvalidConfig { parameter, .. } => (Class::InvalidValue, Some(*parameter)),
        E::InvalidDragTable { .. } => (Class::InvalidValue, Some("drag table")),
        E::InvalidCurve { .. } => (Class::InvalidValue, None),
        E::InvalidSpline { .. }
        | E::ApexNotConverged { .. }
        | E::Diverged { .. }
        | E::TooStiff { .. }
        | E::SearchFailed { .. } => (Class::Integration, None),
        // Turned back into the KeyboardInterrupt that caused it by the interruptible calls.
        E::Cancelled => (Class::Base, None),
        E::Calibration(c) => {
            use rocketgram_core::calibrate::CalibrationError as C;
            match c {
                C::AboveVacuumApogee { .. } | C::BelowLargestK { .. } => {
                    (Class::InvalidValue, Some("apogee"))
                }
                C::NoApex { .. } => (Class::InvalidValue, Some("mass")),
                C::LengthMismatch { .. }
                | C::InvalidSample { .. }
                | C::LogSize { .. }
                | C::NoClimb { .. }
                | C::NotFromThePad { .. }
                | C::TooFewCoastSamples { .. } => (Class::InvalidValue, Some("log")),
                C::FitFailed { .. } => (Class::Integration, None),
            }
        }
    }
}

/// The `path` and `line` attributes of a `CatalogError` (`line` is `None` where the file as a
/// whole is at fault).
fn catalog_attrs(
    py: Python<'_>,
    path: &std::path::Path,
    line: Option<usize>,
) -> PyResult<[(&'static str, Py<PyAny>); 2]> {
    Ok([
        (
            "path",
            path.display()
                .to_string()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        ),
        ("line", line.into_pyobject(py)?.into_any().unbind()),
    ])
}

/// What Python adds to an io error: the arguments that resolve it (the command line adds its
/// flags instead, `rocketgram_cli::hint`).
fn python_hint(e: &rocketgram_io::Error) -> &'static str {
    use rocketgram_io::Error as E;
    use rocketgram_io::lookup::LookupError as L;
    match e {
        E::NoCatalog { .. } => {
            "; download a catalogue with rocketgram.Catalog.fetch(\"AeroTech\", \"catalog/\"), \
             or pass the folder to Catalog.open(path) or set $ROCKETGRAM_CATALOG"
        }
        E::MotorLookup(L::Ambiguous { hint, .. }) if hint.names_manufacturer() => {
            " (manufacturer=...)"
        }
        E::LogUnitMissing { quantity, .. } => match quantity {
            rocketgram_io::altimeter_log::LogQuantity::Time => " (log_time_unit=\"s\" or \"ms\")",
            rocketgram_io::altimeter_log::LogQuantity::Altitude => {
                " (log_altitude_unit=\"ft\" or \"m\")"
            }
        },
        _ => "",
    }
}

/// A `path` attribute.
fn path_object(py: Python<'_>, path: &std::path::Path) -> PyResult<Py<PyAny>> {
    Ok(path
        .display()
        .to_string()
        .into_pyobject(py)?
        .into_any()
        .unbind())
}

/// `FileAccessError` (or `MissingFileError`) with `errno`, `strerror` and `filename`.
fn os_error(path: &std::path::Path, source: &std::io::Error) -> (Class, Args) {
    let class = if source.kind() == std::io::ErrorKind::NotFound {
        Class::MissingFile
    } else {
        Class::FileAccess
    };
    let errno = source.raw_os_error().unwrap_or(ENOENT);
    (
        class,
        Args::Os(errno, source.to_string(), path.display().to_string()),
    )
}

impl PyRocketgramError {
    fn to_pyerr(&self, py: Python<'_>) -> PyResult<PyErr> {
        use rocketgram_io::{Error as IoE, Location};
        let message = match self {
            Self::Value { message, .. } => message.clone(),
            Self::Core(e) => e.to_string(),
            Self::Io(e) => format!("{e}{}", python_hint(e)),
            Self::Internal(m) => format!("internal error of the bindings (please report): {m}"),
        };
        let mut attrs: Vec<(&'static str, Py<PyAny>)> = Vec::new();
        let (class, args) = match self {
            Self::Value { parameter, .. } => {
                attrs.push((
                    "parameter",
                    parameter.into_pyobject(py)?.into_any().unbind(),
                ));
                (Class::InvalidValue, Args::Message(message))
            }
            Self::Internal(_) => (Class::Base, Args::Message(message)),
            Self::Core(e) => {
                let (class, parameter) = core_parts(e);
                if let Some(p) = parameter {
                    attrs.push(("parameter", p.into_pyobject(py)?.into_any().unbind()));
                }
                (class, Args::Message(message))
            }
            Self::Io(e) => match e {
                IoE::Parse { path, location, .. } => {
                    let line = match location {
                        Location::File => None,
                        Location::Line(line) | Location::Element { line, .. } => Some(*line),
                    };
                    attrs.extend(catalog_attrs(py, path, line)?);
                    (Class::Catalog, Args::Message(message))
                }
                IoE::Json { path, source } => {
                    attrs.extend(catalog_attrs(py, path, Some(source.line()))?);
                    (Class::Catalog, Args::Message(message))
                }
                IoE::Io { path, source } => os_error(path, source),
                // Like the OSError of an output path that cannot be used: which one, and why.
                IoE::Locked { path, .. } => (
                    Class::FileAccess,
                    Args::Os(EBUSY, message, path.display().to_string()),
                ),
                IoE::NotRegularTarget { path, found } => (
                    Class::FileAccess,
                    Args::Os(EEXIST, found.to_string(), path.display().to_string()),
                ),
                IoE::NotMcap { path }
                | IoE::ResultsRead { path, .. }
                | IoE::ResultsCorrupt { path, .. }
                | IoE::RecordTooLarge { path, .. }
                | IoE::NoSummary { path }
                | IoE::WrongChannel { path, .. }
                | IoE::SchemaVersion { path, .. }
                | IoE::MalformedRecord { path, .. }
                | IoE::InvalidRecord { path, .. } => {
                    attrs.push(("path", path_object(py, path)?));
                    (Class::ResultsFile, Args::Message(message))
                }
                // A disk error while writing is an OSError like any other; the rest is the
                // MCAP layer refusing what it was given.
                IoE::ResultsWrite { path, .. } => match e.os_error() {
                    Some((path, source)) => os_error(path, source),
                    None => {
                        attrs.push(("path", path_object(py, path)?));
                        (Class::ResultsFile, Args::Message(message))
                    }
                },
                // The engine's numbers: a non-finite value is a numerical failure.
                IoE::NonFinite { .. } => (Class::Integration, Args::Message(message)),
                // A catalogue entry that is not a motor file one can read.
                IoE::Skipped { path, .. } | IoE::TooLarge { path, .. } => {
                    attrs.extend(catalog_attrs(py, path, None)?);
                    (Class::Catalog, Args::Message(message))
                }
                IoE::NoCatalog { dir, .. } => {
                    attrs.extend(catalog_attrs(py, dir, None)?);
                    (Class::Catalog, Args::Message(message))
                }
                IoE::MotorLookup(_) | IoE::MotorDoesNotFit { .. } | IoE::NoMotorFits { .. } => {
                    (Class::MotorLookup, Args::Message(message))
                }
                // Every motor failed: the class of the first failure (a numerical one, mostly).
                IoE::AllFailed { first, .. } => {
                    let class = match &**first {
                        IoE::Core(core) => core_parts(core).0,
                        IoE::NonFinite { .. } => Class::Integration,
                        _ => Class::Base,
                    };
                    (class, Args::Message(message))
                }
                // Not the caller's input: the machine (threads) or a stop the binding turns back
                // into the Python exception that caused it.
                IoE::Threads(_)
                | IoE::ThreadSpawn(_)
                | IoE::Cancelled { .. }
                | IoE::Panicked { .. }
                | IoE::Encode { .. } => (Class::Base, Args::Message(message)),
                IoE::Http { url, .. } => {
                    attrs.push(("url", url.into_pyobject(py)?.into_any().unbind()));
                    (Class::Download, Args::Message(message))
                }
                IoE::UnknownManufacturer { .. } => {
                    attrs.push((
                        "parameter",
                        "manufacturer".into_pyobject(py)?.into_any().unbind(),
                    ));
                    (Class::InvalidValue, Args::Message(message))
                }
                IoE::LogUnitMissing {
                    path,
                    line,
                    quantity,
                    ..
                } => {
                    let parameter = match quantity {
                        rocketgram_io::altimeter_log::LogQuantity::Time => "log_time_unit",
                        rocketgram_io::altimeter_log::LogQuantity::Altitude => "log_altitude_unit",
                    };
                    attrs.push((
                        "parameter",
                        parameter.into_pyobject(py)?.into_any().unbind(),
                    ));
                    attrs.extend(catalog_attrs(py, path, *line)?);
                    (Class::InvalidValue, Args::Message(message))
                }
                IoE::Input {
                    path, line, field, ..
                } => {
                    attrs.push(("parameter", field.into_pyobject(py)?.into_any().unbind()));
                    attrs.extend(catalog_attrs(py, path, *line)?);
                    (Class::InvalidValue, Args::Message(message))
                }
                IoE::Core(core) => {
                    let (class, parameter) = core_parts(core);
                    if let Some(p) = parameter {
                        attrs.push(("parameter", p.into_pyobject(py)?.into_any().unbind()));
                    }
                    (class, Args::Message(message))
                }
            },
        };
        let ty = class.type_object(py)?;
        let instance = match args {
            Args::Message(m) => ty.call1((m,))?,
            Args::Os(errno, strerror, filename) => ty.call1((errno, strerror, filename))?,
        };
        for (name, value) in attrs {
            instance.setattr(name, value)?;
        }
        Ok(PyErr::from_value(instance))
    }
}

impl From<PyRocketgramError> for PyErr {
    fn from(e: PyRocketgramError) -> Self {
        Python::attach(|py| match e.to_pyerr(py) {
            Ok(err) | Err(err) => err,
        })
    }
}

/// Adds every exception class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    for class in ALL_CLASSES {
        m.add(class.name(), class.type_object(m.py())?)?;
    }
    Ok(())
}

/// A binding-level invalid argument.
pub fn invalid(parameter: &'static str, message: impl Into<String>) -> PyRocketgramError {
    PyRocketgramError::Value {
        parameter,
        message: message.into(),
    }
}
