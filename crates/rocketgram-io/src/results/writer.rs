//! Writing a results file: [`NomogramWriter`], atomic (a temporary file beside the target,
//! renamed on [`NomogramWriter::finish`]).

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::record::{EncodedRecord, FailureRecord, NomogramRecord};
use super::schema::RecordKind;
use super::{CHUNK_TARGET_BYTES, MAX_RECORD_BYTES, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::error::{Error, MessageAt, Result, WriteStep};

/// Where a record went in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct WrittenMessage {
    /// 0-based message index (= MCAP sequence).
    pub index: u32,
    /// MCAP log time, ns (`index` seconds).
    pub log_time_ns: u64,
}

/// A finished results file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WrittenFile {
    /// The file.
    pub path: PathBuf,
    /// Messages written.
    pub messages: u32,
    /// File size, bytes.
    pub bytes: u64,
}

/// Streaming writer of a results file: [`NomogramWriter::create`], [`NomogramWriter::write`]
/// per motor, [`NomogramWriter::finish`]. Dropped without `finish`, it removes its temporary
/// file and the target path is untouched (test `a_writer_dropped_without_finish_leaves_no_file`).
pub struct NomogramWriter {
    // Field order matters: the MCAP writer (which finishes itself on drop) goes before the
    // temporary path deletes the file.
    writer: mcap::Writer<BufWriter<File>>,
    temp: tempfile::TempPath,
    path: PathBuf,
    channel_id: u16,
    messages: u32,
    /// The failure channel, added with the first failure.
    failure_channel: Option<u16>,
    failures: u32,
    /// The claim on `path`, released after the rename (or when dropped).
    _lock: crate::atomic::OutputLock,
}

impl std::fmt::Debug for NomogramWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NomogramWriter")
            .field("path", &self.path)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

/// The log time of the `index`-th nomogram message: `index` seconds, so a file replays one
/// motor per second and the same run gives the same bytes.
fn log_time_ns(index: u32) -> u64 {
    u64::from(index) * 1_000_000_000
}

/// Adds the schema and the channel of `kind` to `writer`.
fn add_channel(
    writer: &mut mcap::Writer<BufWriter<File>>,
    path: &Path,
    kind: RecordKind,
) -> Result<u16> {
    let failed = |step| {
        let path = path.to_owned();
        move |source| Error::ResultsWrite { path, step, source }
    };
    let schema = serde_json::to_vec(&kind.schema()).map_err(|source| Error::Encode {
        what: "JSON Schema",
        source,
    })?;
    let schema_id = writer
        .add_schema(kind.schema_name(), SCHEMA_ENCODING, &schema)
        .map_err(failed(WriteStep::Schema(kind)))?;
    writer
        .add_channel(
            schema_id,
            kind.topic(),
            MESSAGE_ENCODING,
            &RecordKind::metadata(),
        )
        .map_err(failed(WriteStep::Channel(kind)))
}

impl NomogramWriter {
    /// Starts a results file that will appear at `path` on [`NomogramWriter::finish`].
    ///
    /// # Errors
    /// [`Error::NotRegularTarget`] if something other than a regular file is at `path`;
    /// [`Error::Locked`] while another run writes `path` ([`OutputLock`](crate::atomic::OutputLock));
    /// [`Error::Io`] if the temporary file beside `path` cannot be created;
    /// [`Error::ResultsWrite`] if the MCAP header, schema or channel cannot be written.
    pub fn create(path: &Path) -> Result<Self> {
        crate::atomic::check_target(path)?;
        let lock = crate::atomic::OutputLock::acquire(path)?;
        let (file, temp) = crate::atomic::temp_file_beside(path)?.into_parts();
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("rocketgram ", env!("CARGO_PKG_VERSION")))
            // Single-threaded zstd: the rayon pool already uses every core, and the output
            // does not depend on the machine.
            .compression_threads(0)
            .chunk_size(Some(CHUNK_TARGET_BYTES))
            // Level 1: the one writing thread compresses while the workers compute, and level 1
            // gives the size of the default level 3 in half the time (benches/README.md).
            .compression_level(1);
        let mut writer =
            options
                .create(BufWriter::new(file))
                .map_err(|source| Error::ResultsWrite {
                    path: path.to_owned(),
                    step: WriteStep::Start,
                    source,
                })?;
        let channel_id = add_channel(&mut writer, path, RecordKind::Nomogram)?;
        Ok(Self {
            writer,
            temp,
            path: path.to_owned(),
            channel_id,
            messages: 0,
            failure_channel: None,
            failures: 0,
            _lock: lock,
        })
    }

    /// Appends one record.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a record with a non-finite number (naming the field);
    /// [`Error::ResultsWrite`] for a failed write.
    pub fn write(&mut self, record: &NomogramRecord) -> Result<WrittenMessage> {
        let encoded = record.encode()?;
        self.write_encoded(&encoded)
    }

    /// Writes one message on `channel_id`, logged at the time of the next nomogram message.
    fn write_message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        data: &[u8],
        at: MessageAt,
    ) -> Result<u64> {
        let log_time = log_time_ns(self.messages);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|source| Error::ResultsWrite {
                path: self.path.clone(),
                step: WriteStep::Message(at),
                source,
            })?;
        Ok(log_time)
    }

    /// Appends one record encoded beforehand ([`NomogramRecord::encode`]).
    ///
    /// # Errors
    /// [`Error::RecordTooLarge`] for a record of more than [`MAX_RECORD_BYTES`];
    /// [`Error::ResultsWrite`] for a failed write.
    pub fn write_encoded(&mut self, record: &EncodedRecord) -> Result<WrittenMessage> {
        if record.data.len() > MAX_RECORD_BYTES {
            return Err(Error::RecordTooLarge {
                path: self.path.clone(),
                bytes: record.data.len(),
                limit: MAX_RECORD_BYTES,
            });
        }
        let index = self.messages;
        let at = MessageAt {
            kind: RecordKind::Nomogram,
            index: index as usize,
            motor: None,
        };
        let log_time_ns = self.write_message(self.channel_id, index, &record.data, at)?;
        self.messages += 1;
        Ok(WrittenMessage { index, log_time_ns })
    }

    /// Records a motor whose nomogram is not in the file (topic
    /// [`FAILURE_TOPIC`](super::FAILURE_TOPIC)). Its log time is that of the next nomogram
    /// message, so replay order is catalogue order.
    ///
    /// # Errors
    /// [`Error::ResultsWrite`] if the failure cannot be written.
    pub fn write_failure(&mut self, failure: &FailureRecord) -> Result<()> {
        let channel_id = if let Some(id) = self.failure_channel {
            id
        } else {
            let id = add_channel(&mut self.writer, &self.path, RecordKind::Failure)?;
            self.failure_channel = Some(id);
            id
        };
        let data = serde_json::to_vec(failure).map_err(|source| Error::Encode {
            what: "failure record",
            source,
        })?;
        let at = MessageAt {
            kind: RecordKind::Failure,
            index: self.failures as usize,
            motor: Some(failure.designation.clone()),
        };
        self.write_message(channel_id, self.failures, &data, at)?;
        self.failures += 1;
        Ok(())
    }

    /// Messages written so far.
    #[must_use]
    pub fn messages(&self) -> u32 {
        self.messages
    }

    /// Writes the summary, syncs and renames the file onto the target path.
    ///
    /// # Errors
    /// [`Error::ResultsWrite`] or [`Error::Io`] naming the target; it is then unchanged.
    pub fn finish(mut self) -> Result<WrittenFile> {
        let path = self.path.clone();
        let io_err = |source| Error::Io {
            path: path.clone(),
            source,
        };
        self.writer.finish().map_err(|source| Error::ResultsWrite {
            path: path.clone(),
            step: WriteStep::Finish,
            source,
        })?;
        let Self {
            writer,
            temp,
            messages,
            ..
        } = self;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| io_err(e.into_error()))?;
        file.sync_all().map_err(io_err)?;
        let bytes = file.metadata().map_err(io_err)?.len();
        drop(file);
        crate::atomic::persist(temp, &path)?;
        Ok(WrittenFile {
            path,
            messages,
            bytes,
        })
    }
}
