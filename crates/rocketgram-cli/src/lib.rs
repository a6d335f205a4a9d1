//! The rocketgram command line, one definition for both installs: the `rocketgram` binary of
//! this crate, and the `rocketgram` command of the Python package, which runs [`main_with`]
//! through the bindings with a [`Host`] that draws the pages. Every subcommand and option is
//! declared here (clap), so help, defaults, units parsing, errors and exit codes are the same in
//! both; the drawing commands ([`commands::draw`]) are handed to the host, and the plain binary
//! ([`Binary`]) refuses them, saying how to install the package.
//!
//! Each command parses its arguments, calls `rocketgram-io` / `rocketgram-core` and prints.
//! Logic found here belongs in those crates. As a library, tests run it in-process.

use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod commands;
pub mod host;
pub mod interrupt;
pub use host::{Binary, Drawing, Exit, Host, HostError, NEEDS_PYTHON};
pub use rocketgram_io::units;

/// Apogee and time-to-apogee nomograms for every motor of a catalogue.
#[derive(Debug, Parser)]
#[command(
    name = "rocketgram",
    bin_name = "rocketgram",
    version,
    about,
    propagate_version = true
)]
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
    /// The K (and Cd) that reproduces a flight: from its apogee, or fitted to an altimeter log
    Calibrate(Box<commands::calibrate::CalibrateArgs>),
    /// One rocket on every catalogue motor that fits it: apogee, delays, status, uncertainty
    Guide(Box<commands::guide::GuideArgs>),
    /// Safety limits of one motor under a waiver ceiling: the lightest liftoff mass that stays
    /// under it per Cd or K, a rocket's Cd margin, a delay's band
    Limits(Box<commands::limits::LimitsArgs>),
    /// Nomograms of many motors, in parallel, into one results file (MCAP), or into a PDF
    Nomograms(commands::nomograms::NomogramsArgs),
    /// Draw the nomograms of a results file into a PDF and PNGs (in the Python package)
    Render(commands::draw::RenderArgs),
    /// Write the nomograms of a results file as a web site that works offline (in the Python
    /// package)
    Site(commands::draw::SiteArgs),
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
        E::LogUnitMissing { quantity, .. } => Some(match quantity {
            rocketgram_io::altimeter_log::LogQuantity::Time => " (--log-time-unit s or ms)",
            rocketgram_io::altimeter_log::LogQuantity::Altitude => " (--log-altitude-unit ft or m)",
        }),
        _ => None,
    }
}

/// Runs a parsed command line in the plain binary ([`Binary`]), writing its output to `out`.
///
/// # Errors
/// Any error of the command, to be printed as one line ([`error_line`]).
pub fn run(cli: Cli, out: &mut dyn Write) -> anyhow::Result<ExitCode> {
    run_with(cli, out, &mut Binary).map(ExitCode::from)
}

/// Runs a parsed command line in `host`, writing its output to `out`.
///
/// # Errors
/// Any error of the command, to be printed as one line ([`error_line`]).
pub fn run_with(cli: Cli, out: &mut dyn Write, host: &mut dyn Host) -> anyhow::Result<Exit> {
    let catalog = cli.catalog.as_deref();
    match cli.command {
        Command::Catalog(args) => commands::catalog::run(args, catalog, out),
        Command::Flight(args) => commands::flight::run(&args, catalog, out),
        Command::Calibrate(args) => commands::calibrate::run(&args, catalog, out),
        Command::Nomograms(args) => commands::nomograms::run(&args, catalog, out, host),
        Command::Guide(args) => commands::guide::run(&args, catalog, out, host),
        Command::Limits(args) => commands::limits::run(&args, catalog, out),
        Command::Render(args) => {
            out.flush()?;
            commands::draw::draw(host, "render", &args, catalog)
        }
        Command::Site(args) => {
            out.flush()?;
            commands::draw::draw(host, "site", &args, catalog)
        }
    }
}

/// The whole command line on `args` (the program name first) in `host`: parses (clap prints
/// help, version and usage errors itself), runs with stdout as the output, prints an error as
/// one line on stderr, and returns the exit status: 0 done, 1 failure, 2 bad usage, 130 or
/// 143 stopped by SIGINT or SIGTERM ([`interrupt`]). The
/// `rocketgram` binary and the Python package's `rocketgram` command are this function.
pub fn main_with<I, T>(args: I, host: &mut dyn Host) -> Exit
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Printing can fail only on a closed stdout or stderr; the status still says it.
            let _ = e.print();
            return Exit::from_code(i64::from(e.exit_code()));
        }
    };
    if let Err(e) = rocketgram_io::batch::start_global_pool() {
        eprintln!("error: {e}");
        return Exit::Failure;
    }
    let mut stdout = std::io::stdout().lock();
    let result = run_with(cli, &mut stdout, host);
    let flushed = stdout.flush();
    match result.and_then(|exit| flushed.map(|()| exit).map_err(Into::into)) {
        Ok(exit) => exit,
        // The reader went away (`rocketgram catalog list | head`): it has what it wanted.
        Err(e) if is_broken_pipe(&e) => Exit::Success,
        Err(e) if e.is::<HostError>() => Exit::Failure,
        Err(e) if e.is::<interrupt::Interrupted>() => {
            eprintln!("rocketgram: interrupted; nothing was written");
            e.downcast_ref::<interrupt::Interrupted>()
                .map_or(Exit::Interrupted, |i| i.0)
        }
        Err(e) => {
            eprintln!("error: {}", error_line(&e));
            Exit::Failure
        }
    }
}

/// Whether `error` is a write to a closed pipe: the command ends quietly and successfully, as
/// `cat` and `grep` do under `| head` (test `a_closed_pipe_ends_the_command_quietly`).
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
