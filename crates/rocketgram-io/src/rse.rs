//! RockSim `.rse` parser. (Owned by the parser work; stub.)

use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::motor_file::MotorFile;

/// Parses the text of a RockSim `.rse` file read from `path` (used in error messages).
///
/// # Errors
/// [`Error::Parse`] with the element and its line.
pub fn parse_rse(_text: &str, path: &Path) -> Result<MotorFile> {
    Err(Error::parse(
        path,
        Location::File,
        "RockSim parser not implemented yet",
    ))
}
