//! Reading a motor data file: the parser is chosen by the file's extension. The parsed types
//! live in [`crate::parsed`] (re-exported here), which the parsers import; the parsers do not
//! import this module.

use std::path::Path;

use crate::error::{Error, Location, Result};
pub use crate::parsed::{FileFormat, MotorFile, Warning, WarningKind};

/// Reads and parses a `.eng` or `.rse` file, choosing the parser by extension.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, [`Error::Parse`] if it is not a valid motor file
/// (including an unknown extension).
pub fn read_motor_file(path: &Path) -> Result<MotorFile> {
    let format = FileFormat::from_path(path).ok_or_else(|| {
        Error::parse(
            path,
            Location::File,
            "unknown motor file extension (expected .eng or .rse)",
        )
    })?;
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    match format {
        FileFormat::Rasp => crate::eng::parse_eng(&text, path),
        FileFormat::RockSim => crate::rse::parse_rse(&text, path),
    }
}
