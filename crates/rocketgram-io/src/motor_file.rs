//! Reading a motor data file: the parser is chosen by the file's extension. The parsed types
//! live in [`crate::parsed`] (re-exported here), which the parsers import; the parsers do not
//! import this module.

use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Location, Result, SkipReason};
pub use crate::parsed::{FileFormat, MotorFile, Warning, WarningKind};

/// The largest motor file read, 4 MiB: the largest file of the ThrustCurve.org catalogue is
/// under 10 kB, and a link to `/dev/zero` or a huge file must not be read until memory runs out.
/// A larger file is refused with [`Error::TooLarge`] after reading one byte more than this
/// (test `catalog::non_regular_files_and_links_are_skipped_and_large_files_capped`).
pub const MAX_MOTOR_FILE_BYTES: u64 = 4 << 20;

/// Reads and parses a `.eng` or `.rse` file, choosing the parser by extension.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, [`Error::Skipped`] if it is not a regular file
/// (a FIFO, a device: reading one could block or never end), [`Error::TooLarge`] above
/// [`MAX_MOTOR_FILE_BYTES`], [`Error::Parse`] if it is not a valid motor file (including an
/// unknown extension and a text encoding other than UTF-8).
pub fn read_motor_file(path: &Path) -> Result<MotorFile> {
    let format = FileFormat::from_path(path).ok_or_else(|| {
        Error::parse(
            path,
            Location::File,
            "unknown motor file extension (expected .eng or .rse)",
        )
    })?;
    let bytes = read_capped(path, MAX_MOTOR_FILE_BYTES, || Error::TooLarge {
        path: path.into(),
        limit: MAX_MOTOR_FILE_BYTES,
    })?;
    parse_motor_bytes(&bytes, format, path)
}

/// Parses the bytes of a motor file of `format` ([`decode_text`], then the format's parser);
/// `path` names it in errors.
///
/// # Errors
/// [`Error::Parse`] if it is not a valid motor file.
pub fn parse_motor_bytes(bytes: &[u8], format: FileFormat, path: &Path) -> Result<MotorFile> {
    let text = decode_text(bytes, path)?;
    match format {
        FileFormat::Rasp => crate::eng::parse_eng(&text, path),
        FileFormat::RockSim => crate::rse::parse_rse(&text, path),
    }
}

/// The bytes of the regular file `path` (a link is followed), at most `limit`: one byte more
/// is read to tell, and then `too_large` is the error. A FIFO or device is
/// [`Error::Skipped`] before it is opened. Motor files and altimeter logs are read by it.
pub(crate) fn read_capped(
    path: &Path,
    limit: u64,
    too_large: impl FnOnce() -> Error,
) -> Result<Vec<u8>> {
    let io_err = |source| Error::Io {
        path: path.into(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io_err)?;
    // A folder gives the operating system's error on reading (an OSError in Python); what
    // could block or never end is refused before opening.
    if !meta.is_file() && !meta.is_dir() {
        return Err(Error::Skipped {
            path: path.into(),
            reason: SkipReason::not_regular(&meta.file_type()),
        });
    }
    let file = std::fs::File::open(path).map_err(io_err)?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// The text of a motor file: UTF-8 with or without a byte-order mark (Windows editors write
/// one), invalid sequences replaced (old files are Latin-1 in comments); a UTF-16 or UTF-32
/// file is refused naming its encoding (test `parsers::a_byte_order_mark_is_accepted_and_utf16_named`).
///
/// # Errors
/// [`Error::Parse`] for a UTF-16 or UTF-32 file.
pub fn decode_text<'a>(bytes: &'a [u8], path: &Path) -> Result<Cow<'a, str>> {
    let encoding = if bytes.starts_with(&[0xFF, 0xFE, 0, 0]) {
        Some("UTF-32 (little-endian)")
    } else if bytes.starts_with(&[0, 0, 0xFE, 0xFF]) {
        Some("UTF-32 (big-endian)")
    } else if bytes.starts_with(&[0xFF, 0xFE]) {
        Some("UTF-16 (little-endian)")
    } else if bytes.starts_with(&[0xFE, 0xFF]) {
        Some("UTF-16 (big-endian)")
    } else if bytes.len() >= 2 && bytes[1] == 0 && bytes[0] != 0 {
        Some("UTF-16 (little-endian, without byte-order mark)")
    } else if bytes.len() >= 2 && bytes[0] == 0 && bytes[1] != 0 {
        Some("UTF-16 (big-endian, without byte-order mark)")
    } else {
        None
    };
    if let Some(encoding) = encoding {
        return Err(Error::parse(
            path,
            Location::File,
            format!("the file is {encoding} text; save it as UTF-8 (or ASCII)"),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    Ok(String::from_utf8_lossy(bytes))
}
