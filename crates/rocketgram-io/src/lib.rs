//! # rocketgram-io: every file format and the download
//!
//! The only crate of rocketgram that touches the file system or the network.
//!
//! - [`parsed`]: the parsed content of one motor data file ([`MotorFile`]), built by
//!   - [`eng`]: the RASP `.eng` parser, and
//!   - [`rse`]: the RockSim `.rse` (XML) parser;
//! - [`motor_file`]: [`read_motor_file`], which chooses the parser by extension;
//! - [`delays`]: the delay field of both formats;
//! - [`checks`]: plausibility warnings shared by both parsers;
//! - [`metadata`]: ThrustCurve.org's `motors_metadata.json`, `simfile_to_motor.json`,
//!   `manufacturers.json`;
//! - [`catalog`]: a catalogue directory tree loaded and indexed, and where it is;
//! - [`lookup`]: finding motors by the names people type (catalogue and results file);
//! - [`fetch`]: the download from the ThrustCurve.org API;
//! - [`atomic`]: writing files atomically (temporary file, then rename);
//! - [`results`]: the nomogram results file (MCAP, JSON messages with a JSON Schema);
//! - [`compute`]: a catalogue motor's nomogram as a results-file record;
//! - [`batch`]: the nomograms of many motors, computed in parallel into one results file;
//! - [`rocket_file`]: `rocket.toml`, a rocket description for the motor guide;
//! - [`drag_table`]: `Cd(Mach)` tables from CSV (two columns, RASAero II, OpenRocket);
//! - [`altimeter_log`]: altimeter logs (time and altitude) for the calibration fit;
//! - [`guide`]: the catalogue motors that fit a rocket, as the core's guide motors;
//! - [`guide_report`]: the guide's table, CSV and JSON;
//! - [`units`]: unit-aware parsing of typed values, and the units of shown values.
#![warn(missing_docs)]

pub mod altimeter_log;
pub mod atomic;
pub mod batch;
pub mod catalog;
pub mod checks;
pub mod compute;
mod curve;
pub mod delays;
pub mod drag_table;
pub mod eng;
pub mod error;
pub mod fetch;
pub mod guide;
pub mod guide_report;
pub mod lookup;
pub mod metadata;
pub mod motor_file;
mod number;
pub mod parsed;
pub mod results;
pub mod rocket_file;
pub mod rse;
pub mod units;

pub use error::{Error, Location, MessageAt, Place, ReadStep, Result, SkipReason, WriteStep};
pub use motor_file::read_motor_file;
pub use parsed::{FileFormat, MotorFile, Warning, WarningKind};
