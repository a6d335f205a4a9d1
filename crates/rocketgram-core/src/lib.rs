//! # rocketgram-core: the pure numerics of rocketgram
//!
//! Everything here takes plain data and returns plain data: no files, no environment variables,
//! no printing, no global thread pool, no Python. File formats, the catalogue and the download
//! live in `rocketgram-io`; the command line in `rocketgram-cli`.
//!
//! Units are SI throughout (`_s`, `_m`, `_kg`, `_n` suffixes where a name does not make the unit
//! obvious). The physics is specified in `shared/docs/physics.md`.
//!
//! - [`motor`]: thrust curves ([`ThrustCurve`]), impulse classes ([`ImpulseClass`]), delays
//!   ([`Delays`]) and the motor itself ([`Motor`]);
//! - [`axis`]: chart axes (linear or logarithmic) and their grids;
//! - [`levels`]: round (1-2-5) target values for level lines;
//! - [`contour`]: level lines of a surface traced from a grid and refined on the surface;
//! - [`spline`]: parametric cubic splines through support points, as Bézier segments.
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod axis;
pub mod contour;
pub mod error;
pub mod levels;
pub mod motor;
pub mod spline;

pub use error::{Error, Result};
pub use motor::{Delays, ImpulseClass, MassCurve, Motor, ThrustCurve};
