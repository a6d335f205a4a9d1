//! `rocketgram catalog list|show|fetch`. (list/show owned by the catalogue work; stub.)

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::fetch;

/// Arguments of `rocketgram catalog`.
#[derive(Debug, Args)]
pub struct CatalogArgs {
    /// What to do with the catalogue.
    #[command(subcommand)]
    pub command: CatalogCommand,
}

/// `rocketgram catalog` subcommands.
#[derive(Debug, Subcommand)]
pub enum CatalogCommand {
    /// Download motor files from ThrustCurve.org
    Fetch(fetch::FetchArgs),
}

/// Runs `rocketgram catalog ...`.
///
/// # Errors
/// Whatever the subcommand fails with.
pub fn run(
    args: CatalogArgs,
    catalog: Option<&Path>,
    out: &mut dyn Write,
) -> anyhow::Result<ExitCode> {
    match args.command {
        CatalogCommand::Fetch(f) => fetch::run(f, catalog, out),
    }
}
