//! `rocketgram nomograms`: the nomograms of a selection of catalogue motors, computed in
//! parallel and streamed into one results file (`rocketgram_io::batch`), with a progress bar and
//! an optional JSON index of what became of each motor. With `--out FILE.pdf` the results file
//! is kept beside it (`--results`) and then drawn into the PDF by the host
//! ([`render`](super::draw::RenderArgs) in the Python package; the plain binary refuses before
//! any work).

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rocketgram_core::ImpulseClass;
use rocketgram_core::nomogram::{DEFAULT_GRID_POINTS, NomogramOptions};
use rocketgram_io::batch::{BatchSetup, MotorResult, write_nomograms};
use rocketgram_io::catalog::{CatalogMotor, Filter};
use serde::Serialize;

use super::catalog::{self, parse_class};
use super::draw::{PageArgs, RenderArgs, draw};
use super::setup::{SetupArgs, grid_points, threads, threads_help};
use crate::host::{Exit, Host, NEEDS_PYTHON};
use crate::interrupt::run_stoppable;
use crate::units;

/// Arguments of `rocketgram nomograms`.
#[derive(Debug, Args)]
pub struct NomogramsArgs {
    /// Only motors of this manufacturer (name or abbreviation); with --motor, where to look
    #[arg(long, value_name = "NAME")]
    pub manufacturer: Option<String>,
    /// A motor by designation or common name (repeat for several); default: every motor
    /// passing --manufacturer and --class
    #[arg(long = "motor", value_name = "MOTOR")]
    pub motors: Vec<String>,
    /// Only this impulse class (`A`..`O`, `1/2A`, ...)
    #[arg(long, value_name = "CLASS", value_parser = parse_class, conflicts_with = "motors")]
    pub class: Option<ImpulseClass>,
    /// Site and model.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Grid points along each axis (mass and K)
    #[arg(long, value_name = "N", default_value_t = DEFAULT_GRID_POINTS, value_parser = grid_points)]
    pub grid: usize,
    #[arg(long, value_name = "N", value_parser = threads, help = threads_help())]
    pub threads: Option<usize>,
    /// Results file (MCAP); or a PDF, drawn from the results file (kept as --results) by the
    /// Python package
    #[arg(
        long,
        short = 'o',
        value_name = "FILE",
        default_value = "nomograms.mcap"
    )]
    pub out: PathBuf,
    /// With --out FILE.pdf: the results file to keep (default: the PDF's name with .mcap)
    #[arg(long, value_name = "MCAP")]
    pub results: Option<PathBuf>,
    /// Also write `<results file>.json`: one entry per motor with its status
    #[arg(long)]
    pub json_index: bool,
    /// An apogee line on top of the round ones, e.g. a waiver ceiling: `3000m`, `10000ft`
    /// (repeatable)
    #[arg(long = "apogee-line", value_name = "LENGTH", value_parser = units::length_m)]
    pub apogee_lines: Vec<f64>,
    /// Half width of the delay bands, s
    #[arg(long, value_name = "S", value_parser = units::number, default_value = "1")]
    pub delay_tolerance: f64,
    /// How pages are drawn.
    #[command(flatten, next_help_heading = "Pages (with --out FILE.pdf)")]
    pub pages: PageArgs,
}

impl NomogramsArgs {
    /// Whether `--out` is a PDF.
    fn pdf(&self) -> bool {
        self.out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("pdf"))
    }

    /// The results file: `--out`, or with a PDF `--results` (default `<pdf>.mcap`).
    ///
    /// # Errors
    /// `--results` equal to the PDF, or page options without a PDF.
    fn results_file(&self) -> anyhow::Result<PathBuf> {
        if !self.pdf() {
            if self.results.is_some()
                || self.pages.png.is_some()
                || self.pages.jobs.is_some()
                || self.pages.rocket.is_some()
            {
                anyhow::bail!(
                    "--results, --png, --jobs and --rocket go with --out FILE.pdf; --out {} is the \
                     results file itself",
                    self.out.display()
                );
            }
            return Ok(self.out.clone());
        }
        let results = self
            .results
            .clone()
            .unwrap_or_else(|| self.out.with_extension("mcap"));
        if results == self.out {
            anyhow::bail!("--results must differ from --out");
        }
        Ok(results)
    }
}

/// One motor in `<out>.json`.
#[derive(Debug, Clone, Serialize)]
struct IndexEntry {
    designation: String,
    manufacturer: String,
    motor_id: Option<String>,
    status: &'static str,
    message_index: Option<u32>,
    log_time_ns: Option<u64>,
    error: Option<String>,
    lines: usize,
    worst_rel_deviation: Option<f64>,
}

/// `<out>.json`.
#[derive(Debug, Serialize)]
struct Index<'a> {
    results_file: &'a Path,
    schema_version: u32,
    motors_total: usize,
    motors_done: usize,
    motors_failed: usize,
    motors: &'a [IndexEntry],
}

/// The progress bar on stderr, hidden when stderr is not a terminal or with `--no-progress`.
fn progress(total: usize, enabled: bool) -> ProgressBar {
    let target = if enabled && std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(total as u64), target);
    let style = ProgressStyle::with_template(
        "{bar:40} {pos}/{len} motors  {per_sec}  {elapsed} elapsed, {eta} left  {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    // No steady tick: it would start a thread (one that panics where no thread can start);
    // the bar redraws as each motor is written.
    bar
}

/// The `<out>.json` entry of a motor.
fn index_entry(motor: &CatalogMotor, result: &MotorResult) -> IndexEntry {
    let mut entry = IndexEntry {
        designation: motor.designation.clone(),
        manufacturer: motor.manufacturer.clone(),
        motor_id: motor.motor_id.clone(),
        status: "failed",
        message_index: None,
        log_time_ns: None,
        error: None,
        lines: 0,
        worst_rel_deviation: None,
    };
    match result {
        Ok(w) => {
            entry.status = "ok";
            entry.message_index = Some(w.message.index);
            entry.log_time_ns = Some(w.message.log_time_ns);
            entry.lines = w.drawn_lines;
            entry.worst_rel_deviation = Some(w.worst_rel_deviation);
        }
        Err(e) => entry.error = Some(e.to_string()),
    }
    entry
}

/// Runs `rocketgram nomograms`: computes the results file, and with `--out FILE.pdf` has the
/// host draw it (the same `render` as `rocketgram render FILE.mcap -o FILE.pdf`).
///
/// # Errors
/// An unknown motor or manufacturer, invalid options, a results file that cannot be written, a
/// PDF in a host that does not draw (before any work). A motor whose nomogram fails is
/// reported, left out of the PDF, and the run goes on; the exit status is then 1.
pub fn run(
    args: &NomogramsArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
    host: &mut dyn Host,
) -> anyhow::Result<Exit> {
    let results = args.results_file()?;
    if args.pdf() && !host.can_draw() {
        anyhow::bail!(
            "--out {}: {NEEDS_PYTHON}; --out FILE.mcap writes the results file alone",
            args.out.display()
        );
    }
    let (exit, messages) = compute(args, catalog_dir, &results, out, host)?;
    if !args.pdf() {
        return Ok(exit);
    }
    if messages == 0 {
        anyhow::bail!(
            "{}: no nomogram to draw into {}: every motor failed",
            results.display(),
            args.out.display()
        );
    }
    out.flush()?;
    let render = RenderArgs {
        results,
        out: args.out.clone(),
        motors: Vec::new(),
        manufacturer: None,
        pages: args.pages.clone(),
    };
    Ok(exit.and(draw(host, "render", &render, catalog_dir)?))
}

/// Computes the nomograms into `results` and prints the summary: the exit status (1 when a
/// motor failed) and the nomograms written. On SIGINT/SIGTERM the run stops after the motors
/// under way ([`run_stoppable`]): `results` stays as it was and no temporary file remains.
#[allow(clippy::too_many_lines)]
fn compute(
    args: &NomogramsArgs,
    catalog_dir: Option<&Path>,
    results: &Path,
    out: &mut dyn Write,
    host: &mut dyn Host,
) -> anyhow::Result<(Exit, u32)> {
    let (site, config) = args.setup.site_and_config();
    site.validate()?;
    let options = NomogramOptions {
        mass_points: args.grid,
        k_points: args.grid,
        extra_apogee_m: args.apogee_lines.clone(),
        delay_tolerance_s: args.delay_tolerance,
        ..NomogramOptions::default()
    };
    options.validate()?;
    let cat = catalog::open(catalog_dir)?;
    let filter = Filter {
        manufacturer: args.manufacturer.clone(),
        class: args.class,
        diameter_mm: None,
    };
    let motors = cat.selection(&args.motors, &filter)?;
    let total = motors.len();
    let setup = BatchSetup {
        site,
        config,
        options,
        threads: args.threads,
    };

    let bar = progress(total, !args.pages.no_progress);
    let report = run_stoppable(host, |stop| {
        Ok(write_nomograms(
            &motors,
            &setup,
            results,
            stop,
            &mut |i, result| {
                if let Err(e) = result {
                    let m = motors[i];
                    bar.println(format!(
                        "failed: {} ({}): {e}",
                        m.designation, m.manufacturer
                    ));
                }
                bar.inc(1);
                if stop.load(Ordering::Relaxed) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )?)
    });
    bar.finish_and_clear();
    let report = report?;
    let entries: Vec<IndexEntry> = motors
        .iter()
        .zip(&report.results)
        .map(|(motor, result)| index_entry(motor, result))
        .collect();

    let failed: Vec<&IndexEntry> = entries.iter().filter(|e| e.status != "ok").collect();
    let done = entries.len() - failed.len();
    let (written, elapsed, threads) = (&report.file, report.elapsed, report.threads);
    if args.json_index {
        let index_path = PathBuf::from(format!("{}.json", results.display()));
        let index = Index {
            results_file: results,
            schema_version: rocketgram_io::results::SCHEMA_VERSION,
            motors_total: total,
            motors_done: done,
            motors_failed: failed.len(),
            motors: &entries,
        };
        let mut json = serde_json::to_vec_pretty(&index)?;
        json.push(b'\n');
        rocketgram_io::atomic::write_atomic(&index_path, &json)?;
    }

    for e in &failed {
        writeln!(
            out,
            "failed: {} ({}): {}",
            e.designation,
            e.manufacturer,
            e.error.as_deref().unwrap_or("")
        )?;
    }
    let worst = entries
        .iter()
        .filter_map(|e| e.worst_rel_deviation.map(|w| (w, e)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    writeln!(
        out,
        "{done} of {total} motors done, {} failed, in {:.1} s on {threads} threads; wrote {} \
         ({:.1} MB, {} messages)",
        failed.len(),
        elapsed.as_secs_f64(),
        written.path.display(),
        written.bytes as f64 / 1e6,
        written.messages
    )?;
    if let Some((w, e)) = worst {
        writeln!(
            out,
            "worst line fidelity: {w:.2e} relative ({} {})",
            e.manufacturer, e.designation
        )?;
    }
    let exit = if failed.is_empty() {
        Exit::Success
    } else {
        Exit::Failure
    };
    Ok((exit, written.messages))
}
