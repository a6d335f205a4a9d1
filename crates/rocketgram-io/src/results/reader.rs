//! Reading a results file: [`ResultsFile`] (the bytes, the summary) and [`Records`] (the
//! messages decoded one at a time, each checked for its channel, schema version and content).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::READS_VERSIONS;
use super::integrity::{self, MCAP_MAGIC, MessageWalk, TopRecord};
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

/// A results file read into memory and checked ([`ResultsFile::open`]); records are decoded
/// one at a time.
#[derive(Debug)]
pub struct ResultsFile {
    path: PathBuf,
    bytes: Vec<u8>,
    /// The top-level records of the data section.
    data: Vec<TopRecord>,
}

impl ResultsFile {
    /// Reads `path`, checks that it starts with the MCAP magic before reading the rest, then
    /// checks its structure and its data section and summary CRCs (chunk CRCs are checked as
    /// [`ResultsFile::records`] reads each chunk).
    ///
    /// # Errors
    /// [`Error::Io`] if it cannot be read; [`Error::NotMcap`] if it is not an MCAP file;
    /// [`Error::ResultsCorrupt`] if a length runs past the end of the file or a CRC does not
    /// match (test `every_bit_flip_of_a_results_file_is_refused_or_harmless`).
    pub fn open(path: &Path) -> Result<Self> {
        let io_err = |source| Error::Io {
            path: path.to_owned(),
            source,
        };
        let mut file = std::fs::File::open(path).map_err(io_err)?;
        let mut magic = [0; MCAP_MAGIC.len()];
        let starts_mcap = match file.read_exact(&mut magic) {
            Ok(()) => magic == MCAP_MAGIC,
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => false,
            Err(e) => return Err(io_err(e)),
        };
        if !starts_mcap {
            return Err(Error::NotMcap {
                path: path.to_owned(),
            });
        }
        let mut bytes = magic.to_vec();
        file.read_to_end(&mut bytes).map_err(io_err)?;
        let data = integrity::check(&bytes).map_err(|(place, problem)| Error::ResultsCorrupt {
            path: path.to_owned(),
            place,
            problem,
        })?;
        Ok(Self {
            path: path.to_owned(),
            bytes,
            data,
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
    /// None today (the file was checked by [`ResultsFile::open`]). Each item:
    /// [`Error::ResultsCorrupt`] for a chunk whose CRC does not match or a record that does
    /// not parse, naming the chunk, [`Error::WrongChannel`],
    /// [`Error::SchemaVersion`], [`Error::MalformedRecord`] or [`Error::InvalidRecord`],
    /// naming the message index and motor (test `reader_errors_name_the_file_message_and_motor`).
    pub fn records(&self) -> Result<Records<'_>> {
        Ok(Records {
            path: &self.path,
            stream: MessageWalk::new(&self.bytes, &self.data),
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
    stream: MessageWalk<'a>,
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
                Err((place, problem)) => {
                    self.failed = true;
                    return Some(Err(Error::ResultsCorrupt {
                        path: self.path.to_owned(),
                        place,
                        problem,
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
