//! Integration tests of rocketgram, one binary (`cargo test -p rocketgram-tests`).
//!
//! Tests that need the real ThrustCurve.org catalogue read it from `$ROCKETGRAM_CATALOG`, else
//! from `../shared/catalog/thrustcurve.org` beside the repository. It is never copied into the
//! repository. The reference problems (the adaptive reference integrator, synthetic motors,
//! rocket sets, the error measure) are the library of this package, `rocketgram_tests`, which
//! the benches share.

mod calibrate;
mod catalog;
mod ceiling;
mod cli_calibrate;
mod cli_flight;
mod cli_limits;
mod fetch;
mod flight;
mod fuzz;
mod guide;
mod nomogram;
mod parsers;
mod reference;
mod results;

use std::path::PathBuf;

/// The repository root.
#[must_use]
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_owned()
}

/// Hand-written fixture files of this repository (`tests/it/fixtures/handmade`).
#[must_use]
pub fn fixture(name: &str) -> PathBuf {
    repo_root().join("tests/it/fixtures/handmade").join(name)
}

/// The shared real catalogue (`rocketgram_tests::catalog::dir`); panics with instructions when
/// it is missing.
#[must_use]
pub fn shared_catalog() -> PathBuf {
    rocketgram_tests::catalog::shared_dir()
}
