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
//! - [`names`]: the one spelling of every named option ([`Named`]);
//! - [`levels`]: round (1-2-5) target values for level lines;
//! - [`limits`]: the worker-thread limit, and where every other size limit lives;
//! - [`contour`]: level lines of a surface traced from a grid and refined on the surface;
//! - [`nomogram`]: surfaces, level lines, delay lines and best-mass curves of one motor;
//! - [`spline`]: parametric cubic splines through support points, as Bézier segments;
//! - [`atmosphere`]: the U.S. Standard Atmosphere 1976 ([`StandardAtmosphere`]);
//! - [`gravity`]: constant or inverse-square gravity ([`Gravity`]);
//! - [`closed_form`]: the Fehskens–Malewicki closed form (`fm` model);
//! - [`flight`]: one rocket on one motor — the prepared [`FlightModel`] with its hot
//!   [`FlightModel::apex`] and the full [`FlightModel::simulate`];
//! - [`rocket`]: the flyer's rocket ([`RocketDescription`]: dry mass, body, `Cd` or a `Cd(Mach)`
//!   table, mount, rail, stated uncertainties) and the launch conditions;
//! - [`delay_options`]: the delays a flyer can use: sold, and AeroTech's drilled ones;
//! - [`stop`]: stopping a long computation from outside (Ctrl-C);
//! - [`ceiling`]: the safety limits of one motor under a waiver ceiling (the ceiling's line,
//!   the lightest safe mass per `K`, a delay's band, a rocket's drag margin);
//! - [`guide`]: one rocket on every motor that fits it, with statuses, the spread between data
//!   files, exact uncertainty ranges and Monte Carlo bands;
//! - [`calibrate`]: the `K` (and `Cd`) that reproduces a flight that happened, from its apogee
//!   or by a least-squares fit to an altimeter log.
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod atmosphere;
pub mod axis;
pub mod calibrate;
pub mod ceiling;
pub mod closed_form;
pub mod contour;
pub mod delay_options;
pub mod error;
pub mod flight;
pub mod gravity;
pub mod guide;
pub mod levels;
pub mod limits;
pub mod motor;
pub mod names;
pub mod nomogram;
pub mod rocket;
pub mod spline;
pub mod stop;

pub use atmosphere::{AtmosphereState, StandardAtmosphere};
pub use delay_options::{DelayKind, DelayOptions, DelayOrigin, MotorType};
pub use error::{Error, Result};
pub use flight::{
    Apex, Drag, DragShape, Flight, FlightConfig, FlightModel, FlightStatus, FlightWarning,
    LaunchSite, Model, Rocket, Sample, Steps, drag_parameter_kg_m, simulate,
};
pub use gravity::{Gravity, GravityModel, STANDARD_GRAVITY};
pub use motor::{Delays, ImpulseClass, MassCurve, Motor, ThrustCurve};
pub use names::Named;
pub use rocket::{CdTable, LaunchConditions, RocketDescription, RocketDrag, TableCleanup};
