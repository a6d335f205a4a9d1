//! The one error type of `rocketgram-io`. Every variant names the file (or URL) it is about.

use std::path::PathBuf;

/// Where in a file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole.
    File,
    /// A 1-based line number.
    Line(usize),
    /// An XML element (by name) starting on a 1-based line.
    Element {
        /// Element name, e.g. `eng-data`.
        name: String,
        /// Line the element starts on.
        line: usize,
    },
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::File => Ok(()),
            Self::Line(line) => write!(f, ":{line}"),
            Self::Element { name, line } => write!(f, ":{line} <{name}>"),
        }
    }
}

/// Errors of `rocketgram-io`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A motor data file could not be parsed.
    #[error("{}{location}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line or element of the problem.
        location: Location,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A JSON metadata file is malformed.
    #[error("{}: invalid JSON: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// No catalogue with motor files was found.
    #[error(
        "no motor files found in {searched}. Download the catalogue with \
         `rocketgram catalog fetch --manufacturer AeroTech --dest catalog/`, or point \
         --catalog DIR or $ROCKETGRAM_CATALOG at a folder of .eng/.rse files"
    )]
    NoCatalog {
        /// Where we looked, in order.
        searched: String,
    },
    /// A motor name matched nothing, or several motors.
    #[error("{0}")]
    MotorLookup(String),
    /// A download from the ThrustCurve.org API failed.
    #[error("{url}: {reason}")]
    Http {
        /// The URL requested.
        url: String,
        /// What went wrong, with a hint when offline.
        reason: String,
    },
    /// A manufacturer asked for is not one the ThrustCurve.org API knows.
    #[error(
        "unknown manufacturer \"{given}\"; ThrustCurve.org knows (name or abbreviation): {}",
        known.join(", ")
    )]
    UnknownManufacturer {
        /// The name as given.
        given: String,
        /// Every known manufacturer, as `name (abbrev)`.
        known: Vec<String>,
    },
    /// A results file is not one this version of rocketgram can read, or a record in it is
    /// malformed; `reason` names the message index and motor where there is one.
    #[error("{}: {reason}", path.display())]
    Results {
        /// The results file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The worker threads of a batch run could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
    /// A batch run was stopped before the end; its results file was not written.
    #[error("{}: not written, the run was stopped after {done} of {total} motors", path.display())]
    Cancelled {
        /// The results file that was not written.
        path: PathBuf,
        /// Motors finished before the stop.
        done: usize,
        /// Motors in the run.
        total: usize,
    },
    /// A rocket description (`rocket.toml`) or a drag table (CSV) is malformed: names the
    /// file, the line (1-based, where there is one) and the key or column.
    #[error("{}{}: {reason}", path.display(), line.map_or_else(String::new, |l| format!(":{l}")))]
    Input {
        /// The file.
        path: PathBuf,
        /// The line, 1-based (`None` for the file as a whole, e.g. a missing key).
        line: Option<usize>,
        /// The key or column, as the file spells it.
        field: Option<String>,
        /// What is wrong, naming the key or column and what is allowed.
        reason: String,
    },
    /// The core rejected a value.
    #[error(transparent)]
    Core(#[from] rocketgram_core::Error),
}

/// `Result` with the io crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A parse error at `location` in `path`.
    pub fn parse(path: impl Into<PathBuf>, location: Location, reason: impl Into<String>) -> Self {
        Self::Parse {
            path: path.into(),
            location,
            reason: reason.into(),
        }
    }
}
