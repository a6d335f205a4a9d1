//! The rocketgram command line, as a library so that tests can run it in-process.
//!
//! Each command parses its arguments, calls `rocketgram-io` / `rocketgram-core` and prints. Logic
//! found here belongs in those crates.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod commands;
pub use rocketgram_io::units;

/// Apogee and time-to-apogee nomograms for every motor of a catalogue.
#[derive(Debug, Parser)]
#[command(name = "rocketgram", version, about, propagate_version = true)]
pub struct Cli {
    /// Catalogue folder (default: $ROCKETGRAM_CATALOG, else ./catalog)
    #[arg(long, global = true, value_name = "DIR")]
    pub catalog: Option<PathBuf>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List, show and download motors
    Catalog(commands::catalog::CatalogArgs),
    /// Apogee and time to apogee of one rocket on one motor
    Flight(commands::flight::FlightArgs),
    /// Nomograms of many motors, in parallel, into one results file (MCAP)
    Nomograms(commands::nomograms::NomogramsArgs),
    /// One rocket on every catalogue motor that fits it: apogee, delays, status, uncertainty
    Guide(Box<commands::guide::GuideArgs>),
}

/// Runs a parsed command line, writing its output to `out`.
///
/// # Errors
/// Any error of the command, to be printed as one line.
pub fn run(cli: Cli, out: &mut dyn Write) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Catalog(args) => commands::catalog::run(args, cli.catalog.as_deref(), out),
        Command::Flight(args) => commands::flight::run(&args, cli.catalog.as_deref(), out),
        Command::Nomograms(args) => commands::nomograms::run(&args, cli.catalog.as_deref(), out),
        Command::Guide(args) => commands::guide::run(&args, cli.catalog.as_deref(), out),
    }
}
