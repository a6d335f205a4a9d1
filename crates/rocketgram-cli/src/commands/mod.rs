//! One module per command.

pub mod calibrate;
pub mod catalog;
pub mod draw;
pub mod fetch;
pub mod flight;
pub mod guide;
pub mod limits;
pub mod nomograms;
pub mod setup;
