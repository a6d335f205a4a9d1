//! `rocketgram catalog fetch`. (Owned by the download work; stub.)

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use clap::Args;

/// Arguments of `rocketgram catalog fetch`.
#[derive(Debug, Args)]
pub struct FetchArgs {}

/// Runs `rocketgram catalog fetch`.
///
/// # Errors
/// Download failures.
pub fn run(
    _args: FetchArgs,
    _catalog: Option<&Path>,
    _out: &mut dyn Write,
) -> anyhow::Result<ExitCode> {
    anyhow::bail!("catalog fetch is not implemented yet")
}
