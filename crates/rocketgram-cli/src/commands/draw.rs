//! The commands that draw pages (`render`, and `nomograms -o FILE.pdf` after its run): their
//! options, declared here like every other command's, and the hand-over to the host that
//! draws them ([`Host::draw`]: the Python package; the plain binary refuses with
//! [`NEEDS_PYTHON`](crate::host::NEEDS_PYTHON)).
//!
//! A drawing command's arguments reach Python as a JSON object of the clap argument ids
//! (`#[derive(Serialize)]`, flattened groups included) with the global `--catalog` as `catalog`
//! (`null` when not given), so a new one is its `Args` struct here,
//! a `Command` variant dispatched with [`draw`], and a function registered in `rocketgram.cli`.

use std::path::{Path, PathBuf};

use clap::Args;
use rocketgram_io::units::UnitSystem;
use serde::Serialize;

use super::setup::named;
use crate::host::{Drawing, Exit, Host};

/// How pages are drawn: the options of every command that draws them.
#[derive(Debug, Clone, Args, Serialize)]
pub struct PageArgs {
    /// Also write one PNG per motor page into DIR
    #[arg(long, value_name = "DIR")]
    pub png: Option<PathBuf>,
    /// PNG resolution, dots per inch
    #[arg(long, value_name = "N", default_value_t = 150,
          value_parser = clap::value_parser!(u32).range(10..=1200))]
    pub dpi: u32,
    /// Processes drawing pages (default: every core)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// No progress bars on stderr
    #[arg(long)]
    pub no_progress: bool,
    /// A rocket.toml: each motor page marks the rocket's point with its flight, and a guide
    /// page in front lists the motors of the file that fit it (the motors are looked up in
    /// the catalogue, --catalog)
    #[arg(long, value_name = "FILE")]
    pub rocket: Option<PathBuf>,
    /// Units of the chart labels, the readout and the tables
    #[arg(long, value_name = "SYSTEM", value_parser = named::<UnitSystem>(), default_value = "metric")]
    pub units: UnitSystem,
}

/// Arguments of `rocketgram render`.
#[derive(Debug, Clone, Args, Serialize)]
pub struct RenderArgs {
    /// Results file (MCAP) of `rocketgram nomograms`
    #[arg(value_name = "RESULTS")]
    pub results: PathBuf,
    /// The PDF to write (replaced atomically)
    #[arg(long, short = 'o', value_name = "PDF")]
    pub out: PathBuf,
    /// Only this motor (designation or common name; repeat for several)
    #[arg(long = "motor", value_name = "MOTOR")]
    pub motors: Vec<String>,
    /// Only this manufacturer's motors (with --motor: where to look them up)
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// Pages.
    #[command(flatten)]
    #[serde(flatten)]
    pub pages: PageArgs,
}

/// Arguments of `rocketgram site`.
#[derive(Debug, Clone, Args, Serialize)]
pub struct SiteArgs {
    /// Results file (MCAP) of `rocketgram nomograms`
    #[arg(value_name = "RESULTS")]
    pub results: PathBuf,
    /// The site folder to write (written beside it and renamed; an existing site there is
    /// replaced, any other non-empty folder is refused)
    #[arg(long, short = 'o', value_name = "DIR")]
    pub out: PathBuf,
    /// Only this motor (designation or common name; repeat for several)
    #[arg(long = "motor", value_name = "MOTOR")]
    pub motors: Vec<String>,
    /// Only this manufacturer's motors (with --motor: where to look them up)
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// Heading of the index page
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,
}

/// A drawing command's arguments with the global `--catalog` (`catalog`: `null` when not
/// given), for the pages that look motors up (`--rocket`).
#[derive(Debug, Serialize)]
struct WithCatalog<'a, T: Serialize> {
    #[serde(flatten)]
    args: &'a T,
    catalog: Option<&'a Path>,
}

/// Hands a drawing command to the host, with the global `--catalog` as `catalog`.
///
/// # Errors
/// The host cannot draw, or its drawing fails.
pub fn draw(
    host: &mut dyn Host,
    command: &'static str,
    args: &impl Serialize,
    catalog: Option<&Path>,
) -> anyhow::Result<Exit> {
    host.draw(&Drawing::new(command, &WithCatalog { args, catalog })?)
}
