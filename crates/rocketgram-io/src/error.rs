//! The one error type of `rocketgram-io`. Every variant names the file (or URL) it is about.

use std::path::PathBuf;

pub use crate::catalog::CatalogChoice;
pub use crate::lookup::LookupError;
use crate::results::RecordKind;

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
    /// A catalogue folder holds no motor files.
    #[error(
        "no motor files (.eng, .rse) in {}{}",
        dir.display(),
        chosen_by.map_or_else(String::new, |c| format!(" ({c})"))
    )]
    NoCatalog {
        /// The folder.
        dir: PathBuf,
        /// How it was chosen, when [`locate_catalog`](crate::catalog::locate_catalog) chose it.
        chosen_by: Option<CatalogChoice>,
    },
    /// A motor name matched nothing, or several motors; or a manufacturer has no motors.
    #[error(transparent)]
    MotorLookup(#[from] LookupError),
    /// A motor named for the guide does not fit the rocket's motor mount.
    #[error(
        "{manufacturer} {designation} ({diameter_mm:.1} mm, {length_mm:.0} mm long) does not fit \
         the rocket's {mount_mm:.1} mm mount{}",
        max_length_mm.map_or_else(String::new, |l| format!(" (at most {l:.0} mm long)"))
    )]
    MotorDoesNotFit {
        /// The motor's manufacturer.
        manufacturer: String,
        /// The motor's designation.
        designation: String,
        /// Its diameter, mm.
        diameter_mm: f64,
        /// Its length, mm.
        length_mm: f64,
        /// The rocket's mount diameter, mm.
        mount_mm: f64,
        /// The rocket's longest motor, mm, if it has one.
        max_length_mm: Option<f64>,
    },
    /// No motor of the (filtered) catalogue fits the rocket's motor mount.
    #[error(
        "no motor of {scope}{}",
        if nearest.is_empty() {
            ": nothing to fly".to_owned()
        } else {
            format!(
                " fits a {mount_mm:.1} mm mount{} (diameters within {tolerance_mm} mm); nearest \
                 mount sizes: {}",
                max_length_mm.map_or_else(String::new, |l| format!(" at most {l:.0} mm long")),
                nearest
                    .iter()
                    .map(|(d, n)| format!("{d} mm ({n} motor{})", if *n == 1 { "" } else { "s" }))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    )]
    NoMotorFits {
        /// What was searched: `the catalogue`, with its filter.
        scope: String,
        /// The rocket's mount diameter, mm.
        mount_mm: f64,
        /// The rocket's longest motor, mm, if it has one.
        max_length_mm: Option<f64>,
        /// The matching tolerance of diameters, mm.
        tolerance_mm: f64,
        /// The catalogue's mount sizes nearest to the rocket's (mm, motor count), nearest first.
        nearest: Vec<(f64, usize)>,
    },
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
    /// A file given as a results file is not an MCAP file.
    #[error("{}: not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The MCAP layer could not read a results file.
    #[error("{}: {step}: {source}", path.display())]
    ResultsRead {
        /// The results file.
        path: PathBuf,
        /// What was being read.
        step: ReadStep,
        /// The MCAP error.
        source: mcap::McapError,
    },
    /// A results file has no summary section.
    #[error("{}: the MCAP file has no summary section", path.display())]
    NoSummary {
        /// The results file.
        path: PathBuf,
    },
    /// A channel of a results file has another message encoding or schema than its topic's.
    #[error(
        "{}: {at}: topic {} has encoding `{encoding}` and schema `{schema}`; expected `{}` and `{}`",
        path.display(), at.kind.topic(), crate::results::MESSAGE_ENCODING, at.kind.schema_name()
    )]
    WrongChannel {
        /// The results file.
        path: PathBuf,
        /// The message.
        at: MessageAt,
        /// The channel's message encoding.
        encoding: String,
        /// The channel's schema name (`""` without schema).
        schema: String,
    },
    /// A record of a schema version this rocketgram does not read.
    #[error(
        "{}: {at}: schema version {found}, this rocketgram reads versions {readable:?}",
        path.display()
    )]
    SchemaVersion {
        /// The results file.
        path: PathBuf,
        /// The message.
        at: MessageAt,
        /// The record's version.
        found: u32,
        /// The versions this rocketgram reads.
        readable: &'static [u32],
    },
    /// A message of a results file is not a valid record.
    #[error("{}: {at}: malformed record: {source}", path.display())]
    MalformedRecord {
        /// The results file.
        path: PathBuf,
        /// The message.
        at: MessageAt,
        /// What the JSON decoder says.
        source: serde_json::Error,
    },
    /// A record whose motor the core rejects (an edited file).
    #[error("{}: {at}: {source}", path.display())]
    InvalidRecord {
        /// The results file.
        path: PathBuf,
        /// The message.
        at: MessageAt,
        /// The core's objection.
        source: Box<rocketgram_core::Error>,
    },
    /// The MCAP layer could not write a results file.
    #[error("{}: {step}: {source}", path.display())]
    ResultsWrite {
        /// The results file.
        path: PathBuf,
        /// What was being written.
        step: WriteStep,
        /// The MCAP error.
        source: mcap::McapError,
    },
    /// A nomogram record holds a non-finite number (JSON has none), so it is not written.
    #[error(
        "motor {designation} ({manufacturer}): non-finite number at {field}; the results file \
         holds finite numbers only"
    )]
    NonFinite {
        /// The motor's designation.
        designation: String,
        /// Its manufacturer.
        manufacturer: String,
        /// Where in the record, e.g. `nomogram.surfaces.apogee_m`.
        field: String,
    },
    /// A value could not be encoded as JSON.
    #[error("cannot encode the {what} as JSON: {source}")]
    Encode {
        /// What: `nomogram record`, `failure record`, `JSON Schema`.
        what: &'static str,
        /// The encoder's error.
        source: serde_json::Error,
    },
    /// The worker threads of a batch run could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(#[source] rayon::ThreadPoolBuildError),
    /// The computation of one motor panicked (a bug); the batch records it and goes on.
    #[error("internal error: {message}")]
    Panicked {
        /// The panic's message.
        message: String,
    },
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

/// A message of a results file, for errors: its kind, index and motor where known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageAt {
    /// Nomogram or failure message.
    pub kind: RecordKind,
    /// 0-based index among the messages of its kind.
    pub index: usize,
    /// The motor's designation, when the record says it.
    pub motor: Option<String>,
}

impl std::fmt::Display for MessageAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.kind.message_label(), self.index)?;
        match &self.motor {
            Some(m) => write!(f, " (motor {m})"),
            None => Ok(()),
        }
    }
}

/// What the reader was doing when the MCAP layer failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadStep {
    /// Starting to read the messages.
    Open,
    /// Reading the summary section.
    Summary,
    /// Reading the message after this many nomogram messages.
    After(usize),
}

impl std::fmt::Display for ReadStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Open => f.write_str("not a readable MCAP file"),
            Self::Summary => f.write_str("unreadable MCAP summary"),
            Self::After(n) => write!(f, "corrupt MCAP data after message {n}"),
        }
    }
}

/// What the writer was doing when the MCAP layer failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WriteStep {
    /// Writing the header.
    Start,
    /// Writing the schema of a channel.
    Schema(RecordKind),
    /// Writing a channel.
    Channel(RecordKind),
    /// Writing a message.
    Message(MessageAt),
    /// Writing the summary.
    Finish,
}

impl std::fmt::Display for WriteStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Start => f.write_str("cannot start the MCAP file"),
            Self::Schema(k) => write!(f, "cannot write the schema {}", k.schema_name()),
            Self::Channel(k) => write!(f, "cannot write the channel {}", k.topic()),
            Self::Message(at) => write!(f, "cannot write {at}"),
            Self::Finish => f.write_str("cannot finish the MCAP file"),
        }
    }
}

/// `Result` with the io crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The operating-system error behind this one and the file it is about, if there is one:
    /// a file that cannot be read or written, a disk error while writing a results file.
    #[must_use]
    pub fn os_error(&self) -> Option<(&std::path::Path, &std::io::Error)> {
        match self {
            Self::Io { path, source }
            | Self::ResultsWrite {
                path,
                source: mcap::McapError::Io(source),
                ..
            } => Some((path, source)),
            _ => None,
        }
    }

    /// A parse error at `location` in `path`.
    pub fn parse(path: impl Into<PathBuf>, location: Location, reason: impl Into<String>) -> Self {
        Self::Parse {
            path: path.into(),
            location,
            reason: reason.into(),
        }
    }
}
