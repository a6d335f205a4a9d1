//! The integrity of a results file, checked before anything in it is trusted.
//!
//! [`check`] walks the top-level records of the file (every length bounded by the bytes that
//! follow it), checks the data section CRC of the data end record and the summary CRC of the
//! footer (where they are not 0, "not available"), and returns the records of the data section.
//! [`MessageWalk`] then reads the messages record by record; each chunk is decompressed by the
//! `mcap` crate's streaming reader with its CRC checked before any record in it is yielded and
//! every size bounded by [`MAX_CHUNK_BYTES`], so a corrupt size cannot make the reader allocate
//! more than that (tests `every_bit_flip_of_a_results_file_is_refused_or_harmless` and
//! `a_chunk_claiming_more_than_the_limit_is_refused_before_allocating`).

use std::borrow::Cow;
use std::sync::Arc;

use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{Channel, McapError};

use super::MAX_CHUNK_BYTES;
use crate::error::Place;

/// The MCAP magic every file starts and ends with.
pub(crate) const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Opcode and record length before every record body.
const RECORD_HEADER: usize = 1 + 8;

/// A problem found, and where.
pub(crate) type Corrupt = (Place, String);

/// One top-level record of the data section.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TopRecord {
    /// Its opcode.
    opcode: u8,
    /// Byte offset of its opcode in the file.
    offset: usize,
    /// Byte offset just past its body.
    end: usize,
    /// 0-based index among the chunks, for a chunk.
    chunk: Option<usize>,
}

impl TopRecord {
    fn body<'a>(&self, bytes: &'a [u8]) -> &'a [u8] {
        &bytes[self.offset + RECORD_HEADER..self.end]
    }

    fn place(&self) -> Place {
        match self.chunk {
            Some(index) => Place::Chunk {
                index,
                offset: self.offset as u64,
            },
            None => Place::Record {
                offset: self.offset as u64,
                opcode: Some(self.opcode),
            },
        }
    }
}

/// The record starting at `pos`: its opcode and the offset past its body.
fn record_at(bytes: &[u8], pos: usize) -> Result<(u8, usize), Corrupt> {
    let rest = bytes.len().saturating_sub(pos);
    if rest < RECORD_HEADER {
        return Err((
            Place::Record {
                offset: pos as u64,
                opcode: bytes.get(pos).copied(),
            },
            "the file ends inside a record header (truncated?)".to_owned(),
        ));
    }
    let opcode = bytes[pos];
    let mut len = [0; 8];
    len.copy_from_slice(&bytes[pos + 1..pos + RECORD_HEADER]);
    let len = u64::from_le_bytes(len);
    let available = rest - RECORD_HEADER;
    match usize::try_from(len) {
        Ok(len) if len <= available => Ok((opcode, pos + RECORD_HEADER + len)),
        _ => Err((
            Place::Record {
                offset: pos as u64,
                opcode: Some(opcode),
            },
            format!(
                "the record claims {len} bytes, the file has {available} after its header (truncated?)"
            ),
        )),
    }
}

fn le_u32(b: &[u8]) -> u32 {
    let mut x = [0; 4];
    x.copy_from_slice(&b[..4]);
    u32::from_le_bytes(x)
}

fn le_u64(b: &[u8]) -> u64 {
    let mut x = [0; 8];
    x.copy_from_slice(&b[..8]);
    u64::from_le_bytes(x)
}

fn crc_mismatch(saved: u32, calculated: u32) -> String {
    format!("CRC mismatch: the file says {saved:#010x}, the bytes give {calculated:#010x}")
}

/// Checks the structure and the section CRCs of `bytes` (which start with the magic) and
/// returns the top-level records of the data section.
pub(crate) fn check(bytes: &[u8]) -> Result<Vec<TopRecord>, Corrupt> {
    let mut pos = MCAP_MAGIC.len();
    let mut data = Vec::new();
    let mut chunks = 0;
    let (data_end, summary_from) = loop {
        let (opcode, end) = record_at(bytes, pos)?;
        match opcode {
            op::DATA_END => break (pos, end),
            op::FOOTER => {
                return Err((
                    Place::Record {
                        offset: pos as u64,
                        opcode: Some(opcode),
                    },
                    "footer before the data end record".to_owned(),
                ));
            }
            _ => {}
        }
        let chunk = (opcode == op::CHUNK).then(|| {
            chunks += 1;
            chunks - 1
        });
        data.push(TopRecord {
            opcode,
            offset: pos,
            end,
            chunk,
        });
        pos = end;
    };
    let body = &bytes[data_end + RECORD_HEADER..summary_from];
    if body.len() < 4 {
        return Err((Place::DataSection, "data end record too short".to_owned()));
    }
    let saved = le_u32(body);
    if saved != 0 {
        let calculated = crc32fast::hash(&bytes[..data_end]);
        if saved != calculated {
            return Err((Place::DataSection, crc_mismatch(saved, calculated)));
        }
    }
    let mut pos = summary_from;
    let (footer, footer_end) = loop {
        let (opcode, end) = record_at(bytes, pos)?;
        if opcode == op::FOOTER {
            break (pos, end);
        }
        pos = end;
    };
    if bytes.get(footer_end..) != Some(MCAP_MAGIC) {
        return Err((
            Place::End,
            "the file does not end with the footer and the MCAP magic".to_owned(),
        ));
    }
    let body = &bytes[footer + RECORD_HEADER..footer_end];
    if body.len() != 20 {
        return Err((Place::Summary, "the footer is not 20 bytes".to_owned()));
    }
    let summary_start = le_u64(body);
    if summary_start != 0 && summary_start != summary_from as u64 {
        return Err((
            Place::Summary,
            format!(
                "the footer puts the summary at byte {summary_start}, the data section ends at \
                 byte {summary_from}"
            ),
        ));
    }
    let saved = le_u32(&body[16..]);
    if saved != 0 {
        // From the summary start through the footer's summary offset field.
        let calculated = crc32fast::hash(&bytes[summary_from..footer + RECORD_HEADER + 16]);
        if saved != calculated {
            return Err((Place::Summary, crc_mismatch(saved, calculated)));
        }
    }
    Ok(data)
}

/// A message of the data section, linked to its channel.
pub(crate) struct RawMessage {
    pub(crate) channel: Arc<Channel<'static>>,
    pub(crate) data: Vec<u8>,
}

/// The records inside one chunk, read by the `mcap` crate's streaming reader from the chunk's
/// bytes only.
struct ChunkStream<'a> {
    place: Place,
    input: &'a [u8],
    reader: LinearReader,
}

impl ChunkStream<'_> {
    fn next(&mut self) -> Option<Result<Record<'static>, McapError>> {
        loop {
            match self.reader.next_event()? {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(self.input.len());
                    self.reader.insert(n).copy_from_slice(&self.input[..n]);
                    self.reader.notify_read(n);
                    self.input = &self.input[n..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(mcap::parse_record(opcode, data).map(Record::into_owned));
                }
                Err(e) => return Some(Err(e)),
            }
        }
    }
}

/// The messages of a checked file ([`check`]), in file order.
pub(crate) struct MessageWalk<'a> {
    bytes: &'a [u8],
    records: std::slice::Iter<'a, TopRecord>,
    channels: mcap::read::ChannelAccumulator<'static>,
    chunk: Option<ChunkStream<'a>>,
    done: bool,
}

impl<'a> MessageWalk<'a> {
    pub(crate) fn new(bytes: &'a [u8], records: &'a [TopRecord]) -> Self {
        Self {
            bytes,
            records: records.iter(),
            channels: mcap::read::ChannelAccumulator::default(),
            chunk: None,
            done: false,
        }
    }

    /// Takes one record: schemas and channels are remembered, a message is returned.
    fn take(&mut self, record: Record<'static>) -> Result<Option<RawMessage>, McapError> {
        match record {
            Record::Schema { header, data } => {
                self.channels
                    .add_schema(header, Cow::Owned(data.into_owned()))?;
            }
            Record::Channel(channel) => self.channels.add_channel(channel)?,
            Record::Message { header, data } => {
                let channel =
                    self.channels
                        .get(header.channel_id)
                        .ok_or(McapError::UnknownChannel(
                            header.sequence,
                            header.channel_id,
                        ))?;
                return Ok(Some(RawMessage {
                    channel,
                    data: data.into_owned(),
                }));
            }
            _ => {}
        }
        Ok(None)
    }

    /// Starts reading the chunk `record`, after checking its claimed size against the limit.
    fn open_chunk(&self, record: &TopRecord) -> Result<ChunkStream<'a>, Corrupt> {
        let place = record.place();
        let header = match mcap::parse_record(op::CHUNK, record.body(self.bytes)) {
            Ok(Record::Chunk { header, .. }) => header,
            Ok(_) => unreachable!("parse_record(CHUNK) gives a chunk"),
            Err(e) => return Err((place, e.to_string())),
        };
        if header.uncompressed_size > MAX_CHUNK_BYTES as u64 {
            return Err((
                place,
                format!(
                    "the chunk claims {} uncompressed bytes, more than the {MAX_CHUNK_BYTES} a \
                     results file may hold in one chunk",
                    header.uncompressed_size
                ),
            ));
        }
        Ok(ChunkStream {
            place,
            input: &self.bytes[record.offset..record.end],
            reader: LinearReader::new_with_options(
                LinearReaderOptions::default()
                    .with_skip_start_magic(true)
                    .with_skip_end_magic(true)
                    .with_prevalidate_chunk_crcs(true)
                    .with_record_length_limit(MAX_CHUNK_BYTES),
            ),
        })
    }

    fn step(&mut self) -> Option<Result<RawMessage, Corrupt>> {
        loop {
            if let Some(chunk) = &mut self.chunk {
                let place = chunk.place.clone();
                match chunk.next() {
                    None => self.chunk = None,
                    Some(Err(e)) => return Some(Err((place, describe(&e)))),
                    Some(Ok(record)) => match self.take(record) {
                        Ok(None) => {}
                        Ok(Some(m)) => return Some(Ok(m)),
                        Err(e) => return Some(Err((place, describe(&e)))),
                    },
                }
                continue;
            }
            let record = *self.records.next()?;
            match record.opcode {
                op::CHUNK => {
                    match self.open_chunk(&record) {
                        Ok(c) => self.chunk = Some(c),
                        Err(e) => return Some(Err(e)),
                    }
                    continue;
                }
                op::SCHEMA | op::CHANNEL | op::MESSAGE => {}
                // Header, message indexes, attachments, metadata: nothing a reader needs.
                _ => continue,
            }
            let parsed = mcap::parse_record(record.opcode, record.body(self.bytes))
                .map(Record::into_owned)
                .and_then(|r| self.take(r));
            match parsed {
                Ok(None) => {}
                Ok(Some(m)) => return Some(Ok(m)),
                Err(e) => return Some(Err((record.place(), describe(&e)))),
            }
        }
    }
}

/// An MCAP error in words (a CRC mismatch as [`check`] words it).
fn describe(e: &McapError) -> String {
    match e {
        McapError::BadChunkCrc { saved, calculated } => crc_mismatch(*saved, *calculated),
        e => e.to_string(),
    }
}

impl Iterator for MessageWalk<'_> {
    type Item = Result<RawMessage, Corrupt>;

    /// The next message; after an error, `None`.
    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let item = self.step();
        if !matches!(item, Some(Ok(_))) {
            self.done = true;
        }
        item
    }
}
