//! `rocketgram catalog fetch`: downloads motor files from the ThrustCurve.org API.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Args;
use rocketgram_io::fetch::{DEFAULT_BASE_URL, FetchEvent, FetchOptions, fetch_catalog};

use crate::host::Exit;

/// Arguments of `rocketgram catalog fetch`.
#[derive(Debug, Args)]
pub struct FetchArgs {
    /// Manufacturer to download, by name or abbreviation (repeatable), e.g. AeroTech, Estes
    #[arg(long, short = 'm', value_name = "NAME", required = true)]
    pub manufacturer: Vec<String>,
    /// Catalogue folder to write (default: --catalog if given, else ./catalog)
    #[arg(long, value_name = "DIR")]
    pub dest: Option<PathBuf>,
    /// Further attempts after a transient network error
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub retries: u32,
    /// Time limit of one request, in seconds
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub timeout: f64,
    /// API root, for mirrors and tests
    #[arg(long, value_name = "URL", default_value = DEFAULT_BASE_URL, hide = true)]
    pub api_url: String,
}

/// Runs `rocketgram catalog fetch`; exit code 1 when any data file could not be downloaded.
///
/// # Errors
/// Invalid arguments, an unreachable API, an unknown manufacturer, an unwritable folder.
pub fn run(args: FetchArgs, catalog: Option<&Path>, out: &mut dyn Write) -> anyhow::Result<Exit> {
    if !(args.timeout.is_finite() && args.timeout > 0.0 && args.timeout <= 3600.0) {
        anyhow::bail!(
            "--timeout {}: must be a number of seconds in (0, 3600]",
            args.timeout
        );
    }
    let dest = args
        .dest
        .or_else(|| catalog.map(Path::to_owned))
        .unwrap_or_else(|| PathBuf::from("catalog"));
    let mut options = FetchOptions::new(args.manufacturer, &dest);
    options.base_url = args.api_url;
    options.retries = args.retries;
    options.timeout = Duration::from_secs_f64(args.timeout);

    let start = Instant::now();
    let mut write_error = None;
    let mut progress = |event: FetchEvent| {
        let line = match event {
            FetchEvent::Manufacturer {
                name,
                motors,
                files,
                present,
            } => format!("{name}: {motors} motors, {files} data files ({present} already present)"),
            FetchEvent::Progress {
                manufacturer,
                done,
                total,
            } => format!("{manufacturer}: {done}/{total} files"),
            FetchEvent::Retry {
                url,
                attempt,
                wait,
                reason,
            } => format!(
                "retrying {url} in {:.1} s (attempt {attempt}): {reason}",
                wait.as_secs_f64()
            ),
            FetchEvent::Warning(w) => format!("warning: {w}"),
        };
        if let Err(e) = writeln!(out, "{line}") {
            write_error.get_or_insert(e);
        }
    };
    let report = fetch_catalog(&options, &mut progress)?;
    if let Some(e) = write_error {
        return Err(e.into());
    }
    for failure in &report.failures {
        writeln!(out, "failed: {failure}")?;
    }
    writeln!(
        out,
        "{} motors, {} data files: {} downloaded, {} already present, {} failed \
         ({} requests, {:.1} s) into {}",
        report.motors,
        report.files,
        report.downloaded,
        report.skipped,
        report.failed,
        report.requests,
        start.elapsed().as_secs_f64(),
        dest.display()
    )?;
    Ok(if report.is_complete() {
        Exit::Success
    } else {
        Exit::Failure
    })
}
