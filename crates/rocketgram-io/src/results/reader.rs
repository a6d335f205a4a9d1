//! Reading a results file: [`ResultsFile`] (the bytes, the summary) and [`Records`] (the
//! messages decoded one at a time, each checked for its channel, schema version and content).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::READS_VERSIONS;
use super::record::{FailureRecord, NomogramRecord};
use super::schema::{RecordKind, reads_version};
use crate::error::{Error, MessageAt, ReadStep, Result};

/// One channel of a results file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelSummary {
    /// Topic.
    pub topic: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Schema name (empty without schema).
    pub schema_name: String,
    /// Schema encoding (empty without schema).
    pub schema_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
    /// Messages on it.
    pub messages: u64,
}

/// The summary section of a results file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FileSummary {
    /// Channels, by topic.
    pub channels: Vec<ChannelSummary>,
    /// All messages.
    pub messages: u64,
    /// Chunks.
    pub chunks: usize,
    /// Compression of each chunk (`""` = none).
    pub chunk_compression: Vec<String>,
    /// Compressed bytes of all chunks.
    pub compressed_bytes: u64,
    /// Uncompressed bytes of all chunks.
    pub uncompressed_bytes: u64,
}

/// A results file read into memory; records are decoded one at a time.
#[derive(Debug)]
pub struct ResultsFile {
    path: PathBuf,
    bytes: Vec<u8>,
}

/// The MCAP magic every file starts with.
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

impl ResultsFile {
    /// Reads `path` and checks that it is an MCAP file.
    ///
    /// # Errors
    /// [`Error::Io`] if it cannot be read; [`Error::NotMcap`] if it is not an MCAP file.
    pub fn open(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        if !bytes.starts_with(MCAP_MAGIC) {
            return Err(Error::NotMcap {
                path: path.to_owned(),
            });
        }
        Ok(Self {
            path: path.to_owned(),
            bytes,
        })
    }

    /// The file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The summary section.
    ///
    /// # Errors
    /// [`Error::ResultsRead`] for an unreadable summary, [`Error::NoSummary`] without one.
    pub fn summary(&self) -> Result<FileSummary> {
        let summary = mcap::Summary::read(&self.bytes)
            .map_err(|source| Error::ResultsRead {
                path: self.path.clone(),
                step: ReadStep::Summary,
                source,
            })?
            .ok_or_else(|| Error::NoSummary {
                path: self.path.clone(),
            })?;
        let counts = summary
            .stats
            .as_ref()
            .map(|s| s.channel_message_counts.clone())
            .unwrap_or_default();
        let mut channels: Vec<ChannelSummary> = summary
            .channels
            .iter()
            .map(|(id, c)| ChannelSummary {
                topic: c.topic.clone(),
                message_encoding: c.message_encoding.clone(),
                schema_name: c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                schema_encoding: c
                    .schema
                    .as_ref()
                    .map(|s| s.encoding.clone())
                    .unwrap_or_default(),
                metadata: c.metadata.clone(),
                messages: counts.get(id).copied().unwrap_or(0),
            })
            .collect();
        channels.sort_by(|a, b| a.topic.cmp(&b.topic));
        let chunks = &summary.chunk_indexes;
        Ok(FileSummary {
            messages: summary.stats.as_ref().map_or(0, |s| s.message_count),
            chunks: chunks.len(),
            chunk_compression: chunks.iter().map(|c| c.compression.clone()).collect(),
            compressed_bytes: chunks.iter().map(|c| c.compressed_size).sum(),
            uncompressed_bytes: chunks.iter().map(|c| c.uncompressed_size).sum(),
            channels,
        })
    }

    /// The records of the nomogram topic, in file order; failure messages are collected on the
    /// way ([`Records::failures`]) and messages on other topics skipped.
    ///
    /// # Errors
    /// [`Error::ResultsRead`] if the file is not a readable MCAP file. Each item:
    /// [`Error::ResultsRead`] for corrupt data, [`Error::WrongChannel`],
    /// [`Error::SchemaVersion`], [`Error::MalformedRecord`] or [`Error::InvalidRecord`],
    /// naming the message index and motor (test `reader_errors_name_the_file_message_and_motor`).
    pub fn records(&self) -> Result<Records<'_>> {
        let stream =
            mcap::MessageStream::new(&self.bytes).map_err(|source| Error::ResultsRead {
                path: self.path.clone(),
                step: ReadStep::Open,
                source,
            })?;
        Ok(Records {
            path: &self.path,
            stream,
            index: 0,
            failed: false,
            failures: Vec::new(),
        })
    }

    /// Every record of the file: the nomograms and the failures, each in file order.
    ///
    /// # Errors
    /// As [`ResultsFile::records`], for failure messages too.
    pub fn contents(&self) -> Result<Contents> {
        let mut records = self.records()?;
        let nomograms = records.by_ref().collect::<Result<Vec<_>>>()?;
        Ok(Contents {
            nomograms,
            failures: records.failures,
        })
    }
}

/// What a results file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    /// The nomograms, in file order.
    pub nomograms: Vec<NomogramRecord>,
    /// The motors whose nomogram failed, in file order.
    pub failures: Vec<FailureRecord>,
}

/// Iterator over the records of a [`ResultsFile`].
pub struct Records<'a> {
    path: &'a Path,
    stream: mcap::MessageStream<'a>,
    index: usize,
    failed: bool,
    failures: Vec<FailureRecord>,
}

impl std::fmt::Debug for Records<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Records")
            .field("path", &self.path)
            .field("index", &self.index)
            .finish_non_exhaustive()
    }
}

/// A record type of a results file: versioned, named by its motor.
trait Versioned: DeserializeOwned {
    fn version(&self) -> u32;
    fn designation(&self) -> &str;
}

impl Versioned for NomogramRecord {
    fn version(&self) -> u32 {
        self.schema_version
    }
    fn designation(&self) -> &str {
        &self.motor.designation
    }
}

impl Versioned for FailureRecord {
    fn version(&self) -> u32 {
        self.schema_version
    }
    fn designation(&self) -> &str {
        &self.designation
    }
}

/// Just enough of a record of either kind to name it in an error.
#[derive(Deserialize)]
struct Probe {
    schema_version: Option<u32>,
    designation: Option<String>,
    motor: Option<ProbeMotor>,
}

#[derive(Deserialize)]
struct ProbeMotor {
    designation: Option<String>,
}

impl Records<'_> {
    /// The failures passed over so far (all of them once the iterator is exhausted).
    #[must_use]
    pub fn failures(&self) -> &[FailureRecord] {
        &self.failures
    }

    /// Decodes message `index` of `kind` on `channel`: the one channel, version and JSON check
    /// of both record kinds.
    fn decode<T: Versioned>(
        &self,
        kind: RecordKind,
        index: usize,
        channel: &mcap::Channel<'_>,
        data: &[u8],
    ) -> Result<T> {
        let at = |motor: Option<String>| MessageAt { kind, index, motor };
        if let Err((encoding, schema)) = kind.check(channel) {
            return Err(Error::WrongChannel {
                path: self.path.to_owned(),
                at: at(None),
                encoding,
                schema,
            });
        }
        let version_error = |found: u32, motor: Option<String>| Error::SchemaVersion {
            path: self.path.to_owned(),
            at: at(motor),
            found,
            readable: &READS_VERSIONS,
        };
        match serde_json::from_slice::<T>(data) {
            Ok(r) if reads_version(r.version()) => Ok(r),
            Ok(r) => Err(version_error(r.version(), Some(r.designation().to_owned()))),
            Err(source) => {
                let probe = serde_json::from_slice::<Probe>(data).ok();
                let motor = probe.as_ref().and_then(|p| {
                    p.designation
                        .clone()
                        .or_else(|| p.motor.as_ref().and_then(|m| m.designation.clone()))
                });
                match probe.and_then(|p| p.schema_version) {
                    Some(v) if !reads_version(v) => Err(version_error(v, motor)),
                    _ => Err(Error::MalformedRecord {
                        path: self.path.to_owned(),
                        at: at(motor),
                        source,
                    }),
                }
            }
        }
    }

    /// A nomogram record, whose motor must also be one the core accepts.
    fn decode_nomogram(
        &self,
        index: usize,
        channel: &mcap::Channel<'_>,
        data: &[u8],
    ) -> Result<NomogramRecord> {
        let record: NomogramRecord = self.decode(RecordKind::Nomogram, index, channel, data)?;
        record.motor.to_motor().map_err(|e| Error::InvalidRecord {
            path: self.path.to_owned(),
            at: MessageAt {
                kind: RecordKind::Nomogram,
                index,
                motor: Some(record.motor.designation.clone()),
            },
            source: Box::new(e),
        })?;
        Ok(record)
    }
}

impl Iterator for Records<'_> {
    type Item = Result<NomogramRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        loop {
            let message = match self.stream.next()? {
                Ok(m) => m,
                Err(source) => {
                    self.failed = true;
                    return Some(Err(Error::ResultsRead {
                        path: self.path.to_owned(),
                        step: ReadStep::After(self.index),
                        source,
                    }));
                }
            };
            match RecordKind::of_topic(&message.channel.topic) {
                Some(RecordKind::Failure) => {
                    let index = self.failures.len();
                    match self.decode(RecordKind::Failure, index, &message.channel, &message.data) {
                        Ok(f) => self.failures.push(f),
                        Err(e) => return Some(Err(e)),
                    }
                }
                Some(RecordKind::Nomogram) => {
                    let index = self.index;
                    self.index += 1;
                    return Some(self.decode_nomogram(index, &message.channel, &message.data));
                }
                None => {}
            }
        }
    }
}

/// Reads every nomogram record of a results file.
///
/// # Errors
/// See [`ResultsFile::open`] and [`ResultsFile::records`]; the first bad record stops the read.
pub fn read_results(path: &Path) -> Result<Vec<NomogramRecord>> {
    ResultsFile::open(path)?.records()?.collect()
}

/// Reads every record of a results file: nomograms and failures.
///
/// # Errors
/// See [`ResultsFile::open`] and [`ResultsFile::contents`].
pub fn read_contents(path: &Path) -> Result<Contents> {
    ResultsFile::open(path)?.contents()
}
