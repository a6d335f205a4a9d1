//! The results file: every nomogram of a run in one MCAP file, one JSON message per motor.
//!
//! # Layout
//!
//! - MCAP with zstd-compressed chunks, a summary section (channels, schemas, statistics, chunk
//!   indexes), so [Foxglove](https://foxglove.dev) and the `mcap` CLI open it as it is.
//! - One channel, topic [`NOMOGRAM_TOPIC`], message encoding `json`, schema [`SCHEMA_NAME`] with
//!   encoding `jsonschema`: the JSON Schema of [`NomogramRecord`], derived from the Rust types
//!   with `schemars` ([`record_schema`]), so the schema cannot drift from what is written.
//! - Message `n` (0-based, catalogue order) has sequence `n` and log and publish time `n`
//!   seconds: a file replays one motor per second, and the same run gives the same bytes.
//! - Each message is a [`NomogramRecord`]: [`SCHEMA_VERSION`], the motor and where its data
//!   come from (down to the source file's SHA-256), the launch site, the flight model and the
//!   nomogram options, the chart and value ranges, the flag bits and their counts, the worst line
//!   fidelity and the [`Nomogram`](rocketgram_core::nomogram::Nomogram) itself (surfaces, level lines with support and Bézier control
//!   points, delay lines, best-mass curves).
//!
//! - Motors whose nomogram failed are recorded too, one JSON message each on topic
//!   [`FAILURE_TOPIC`] (schema [`FAILURE_SCHEMA_NAME`], a [`FailureRecord`]: the motor and the
//!   error). The channel exists only in files with failures; readers of the nomogram topic
//!   skip it.
//!
//! Readers must check `schema_version`; a change of meaning or a removed field bumps it, a new
//! optional field does not. [`NomogramWriter`] writes to a temporary file beside the target and
//! renames it on [`NomogramWriter::finish`]: an interrupted run leaves no file under the final
//! name; it holds the target's lock file meanwhile ([`OutputLock`](crate::atomic::OutputLock)).
//! [`ResultsFile::open`] checks every length and CRC of a file before anything in it is used
//! (module `integrity`); sizes are bounded by [`MAX_CHUNK_BYTES`].
//!
//! Modules: [`record`] (the record types and their encoding), [`schema`] (the two channels and
//! their JSON Schemas), [`writer`] and [`reader`]. Records are computed by
//! [`crate::compute::nomogram_record`].

mod integrity;
pub mod reader;
pub mod record;
pub mod schema;
pub mod writer;

pub use reader::{
    ChannelSummary, Contents, FileSummary, Records, ResultsFile, read_contents, read_results,
};
pub use record::{
    EncodedRecord, FailureRecord, FlagBits, FlagCounts, MotorRecord, NomogramRecord, Ranges,
    SiteRecord, ThrustPoints,
};
pub use schema::{RecordKind, failure_schema, reads_version, record_schema};
pub use writer::{NomogramWriter, WrittenFile, WrittenMessage};

/// Version of the record layout this rocketgram writes. Version 2 spells every enum by its
/// [`Named`](rocketgram_core::Named) snake_case name (version 1: `"Atmosphere"`,
/// `"InverseSquare"`); nothing else changed, so both are read ([`READS_VERSIONS`]).
pub const SCHEMA_VERSION: u32 = 2;
/// Versions of the record layout readers accept; others are refused with a message naming them.
pub const READS_VERSIONS: [u32; 2] = [1, 2];
/// Topic of the nomogram messages.
pub const NOMOGRAM_TOPIC: &str = "/nomogram";
/// Name of the schema record of the nomogram channel.
pub const SCHEMA_NAME: &str = "rocketgram.NomogramRecord";
/// Topic of the failure messages (motors whose nomogram could not be computed or written).
pub const FAILURE_TOPIC: &str = "/failure";
/// Name of the schema record of the failure channel.
pub const FAILURE_SCHEMA_NAME: &str = "rocketgram.FailureRecord";
/// Message encoding of the nomogram channel.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of the nomogram channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Chunk compression.
pub const COMPRESSION: &str = "zstd";
/// Uncompressed bytes at which the writer closes a chunk (after the record that crosses it).
pub const CHUNK_TARGET_BYTES: u64 = 1 << 20;
/// The largest encoded record the writer writes, 256 MiB; a larger one is refused with
/// [`Error::RecordTooLarge`](crate::Error::RecordTooLarge), so every file written is readable
/// within [`MAX_CHUNK_BYTES`].
pub const MAX_RECORD_BYTES: usize = 256 << 20;
/// The largest uncompressed chunk (and record) a reader accepts: [`MAX_RECORD_BYTES`] plus two
/// chunk targets (the records before the one that crosses the target, the schemas). A chunk
/// claiming more is refused before anything is allocated, and no size read from a file makes
/// the reader allocate more than this (test
/// `a_chunk_claiming_more_than_the_limit_is_refused_before_allocating`).
pub const MAX_CHUNK_BYTES: usize = MAX_RECORD_BYTES + 2 * (CHUNK_TARGET_BYTES as usize);
