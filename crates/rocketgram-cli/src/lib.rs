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
}

/// The error and its causes as one line, leaving out a cause whose text the message before it
/// already contains (our error types print their source inline), with the command line's hint
/// for errors that the command line's flags resolve ([`hint`]).
#[must_use]
pub fn error_line(err: &anyhow::Error) -> String {
    let mut line = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    if let Some(hint) = err.downcast_ref::<rocketgram_io::Error>().and_then(hint) {
        line.push_str(hint);
    }
    line
}

/// What the command line adds to an io error: the flags that resolve it. io's own messages
/// name no flags (a Python user gets them too); the bindings add Python's equivalents.
#[must_use]
pub fn hint(err: &rocketgram_io::Error) -> Option<&'static str> {
    use rocketgram_io::Error as E;
    use rocketgram_io::lookup::LookupError as L;
    match err {
        E::NoCatalog { .. } => Some(
            "; download a catalogue with `rocketgram catalog fetch --manufacturer AeroTech \
             --dest catalog/`, or point --catalog DIR or $ROCKETGRAM_CATALOG at a folder of \
             .eng/.rse files",
        ),
        E::MotorLookup(L::Ambiguous { hint, .. }) if hint.names_manufacturer() => {
            Some(" (--manufacturer NAME)")
        }
        _ => None,
    }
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
    }
}
