//! RASP `.eng` parser. (Owned by the parser work; stub.)

use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::motor_file::MotorFile;

/// Parses the text of a RASP `.eng` file read from `path` (used in error messages).
///
/// # Errors
/// [`Error::Parse`] with the line and the field.
pub fn parse_eng(_text: &str, path: &Path) -> Result<MotorFile> {
    Err(Error::parse(
        path,
        Location::File,
        "RASP parser not implemented yet",
    ))
}
