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
    /// A catalogue entry or motor file that is not read: a link below the catalogue folder, or
    /// not a regular file.
    #[error("{}: skipped: {reason}", path.display())]
    Skipped {
        /// The entry.
        path: PathBuf,
        /// Why.
        reason: SkipReason,
    },
    /// A motor file larger than [`MAX_MOTOR_FILE_BYTES`](crate::motor_file::MAX_MOTOR_FILE_BYTES).
    #[error("{}: more than {limit} bytes, too large for a motor file; not read", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit, bytes.
        limit: u64,
    },
    /// An output path where something other than a regular file is (a link, a FIFO, a device,
    /// a folder): it is not replaced.
    #[error(
        "{}: {found}; an output is written only to a new name or over a regular file",
        path.display()
    )]
    NotRegularTarget {
        /// The output path.
        path: PathBuf,
        /// What is there.
        found: SkipReason,
    },
    /// Another run is writing the same output (its lock file is there).
    #[error(
        "{}: another rocketgram run{} is writing this file (lock file {}); wait for it to end, \
         or remove the lock file if no run is going on",
        path.display(),
        pid.map_or_else(String::new, |p| format!(" (process {p})")),
        lock.display()
    )]
    Locked {
        /// The output.
        path: PathBuf,
        /// Its lock file.
        lock: PathBuf,
        /// The process holding it, if the lock file says.
        pid: Option<u32>,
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
    /// A results file fails an integrity check: a CRC that does not match, a size beyond the
    /// file or beyond [`MAX_CHUNK_BYTES`](crate::results::MAX_CHUNK_BYTES), a record that does
    /// not parse (test `every_bit_flip_of_a_results_file_is_refused_or_harmless`).
    #[error("{}: corrupt results file: {place}: {problem}", path.display())]
    ResultsCorrupt {
        /// The results file.
        path: PathBuf,
        /// Where in the file.
        place: Place,
        /// What is wrong.
        problem: String,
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
    /// A record too large for a results file (more than
    /// [`MAX_RECORD_BYTES`](crate::results::MAX_RECORD_BYTES) once encoded).
    #[error(
        "{}: a record of {bytes} bytes is more than the {limit} a results file holds; use a \
         coarser grid",
        path.display()
    )]
    RecordTooLarge {
        /// The results file.
        path: PathBuf,
        /// The encoded record's size.
        bytes: usize,
        /// [`MAX_RECORD_BYTES`](crate::results::MAX_RECORD_BYTES).
        limit: usize,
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
    /// A feeder thread of a batch run could not be started (the system's thread limit).
    #[error("cannot start a worker thread of the batch: {0}")]
    ThreadSpawn(#[source] std::io::Error),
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
    /// A column of an altimeter log whose unit is not known: not in its header and not given,
    /// or a word there that is not a unit of its quantity.
    #[error(
        "{}{}: the {quantity} column `{column}` {why}",
        path.display(),
        line.map_or_else(String::new, |l| format!(":{l}"))
    )]
    LogUnitMissing {
        /// The log.
        path: PathBuf,
        /// The header's line, 1-based (`None` without a header).
        line: Option<usize>,
        /// The column, as the header names it.
        column: String,
        /// Time or altitude.
        quantity: crate::altimeter_log::LogQuantity,
        /// What is missing or wrong, and what is allowed.
        why: String,
    },
    /// A batch run in which every motor failed: no results file is written, an existing one is
    /// kept.
    #[error(
        "{}: not written, {}: all {motors} motors failed, the first with: {first}",
        path.display(),
        if *kept { "the existing file is unchanged" } else { "no file was written" }
    )]
    AllFailed {
        /// The results file not written.
        path: PathBuf,
        /// Motors in the run.
        motors: usize,
        /// The first motor's error.
        first: Box<Error>,
        /// Whether a file is at `path` (the one from before the run).
        kept: bool,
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

/// Why a catalogue entry is not read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// A symbolic link below the catalogue folder: links are not followed, so a catalogue walk
    /// never loops, never counts a file twice and never reads outside the folder.
    Link,
    /// Not a regular file: reading a FIFO blocks, reading a device may never end.
    NotRegular(&'static str),
}

impl SkipReason {
    /// The reason for an entry of type `t`, which is not a regular file.
    #[must_use]
    pub fn not_regular(t: &std::fs::FileType) -> Self {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if t.is_fifo() {
                return Self::NotRegular("a FIFO");
            }
            if t.is_socket() {
                return Self::NotRegular("a socket");
            }
            if t.is_block_device() || t.is_char_device() {
                return Self::NotRegular("a device");
            }
        }
        if t.is_dir() {
            Self::NotRegular("a folder")
        } else if t.is_symlink() {
            Self::Link
        } else {
            Self::NotRegular("not a regular file")
        }
    }
}

impl std::fmt::Display for SkipReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Link => f.write_str(
                "a symbolic link (links inside a catalogue are not followed, so the walk cannot \
                 loop or leave the folder)",
            ),
            Self::NotRegular(what) => write!(f, "{what}, not a regular file"),
        }
    }
}

/// What the reader was doing when the MCAP layer failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadStep {
    /// Reading the summary section.
    Summary,
}

impl std::fmt::Display for ReadStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Summary => f.write_str("unreadable MCAP summary"),
        }
    }
}

/// Where in a results file an integrity check failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Place {
    /// A top-level record, by the byte offset of its opcode (the opcode if the file has it).
    Record {
        /// Byte offset in the file.
        offset: u64,
        /// The record's opcode.
        opcode: Option<u8>,
    },
    /// A chunk, by its 0-based index and the byte offset of its record.
    Chunk {
        /// 0-based index among the file's chunks.
        index: usize,
        /// Byte offset in the file.
        offset: u64,
    },
    /// The data section as a whole (its CRC).
    DataSection,
    /// The summary section and the footer.
    Summary,
    /// The end of the file.
    End,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Record {
                offset,
                opcode: Some(op),
            } => write!(f, "record (opcode {op:#04x}) at byte {offset}"),
            Self::Record {
                offset,
                opcode: None,
            } => write!(f, "record at byte {offset}"),
            Self::Chunk { index, offset } => write!(f, "chunk {index} (at byte {offset})"),
            Self::DataSection => f.write_str("data section"),
            Self::Summary => f.write_str("summary section"),
            Self::End => f.write_str("end of the file"),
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
