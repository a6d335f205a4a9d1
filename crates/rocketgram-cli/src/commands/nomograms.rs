//! `rocketgram nomograms`: the nomograms of a selection of catalogue motors, computed in
//! parallel and streamed into one results file (`rocketgram_io::results`).
//!
//! Motors are handed out in catalogue order to as many feeder threads as the pool has threads;
//! each feeder runs one nomogram at a time on the rayon pool (whose threads also share the work
//! inside each nomogram). Results go to this thread, which writes them in catalogue order
//! (a failed motor as a failure record). A
//! feeder does not start a motor more than [`window`] places ahead of the last one written, so
//! at most that many finished nomograms wait in memory, whatever the catalogue size.

use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, mpsc};
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rocketgram_core::ImpulseClass;
use rocketgram_core::nomogram::NomogramOptions;
use rocketgram_io::catalog::{Catalog, CatalogMotor, Filter};
use rocketgram_io::results::{FailureRecord, NomogramRecord, NomogramWriter, nomogram_record};
use serde::Serialize;

use super::catalog::{self, parse_class};
use super::setup::SetupArgs;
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
    #[arg(long, value_name = "N", default_value = "64",
          value_parser = clap::value_parser!(u16).range(2..=1024))]
    pub grid: u16,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Results file (MCAP)
    #[arg(long, value_name = "FILE", default_value = "nomograms.mcap")]
    pub out: PathBuf,
    /// Also write `<out>.json`: one entry per motor with its status
    #[arg(long)]
    pub json_index: bool,
    /// An apogee line on top of the round ones, e.g. a waiver ceiling: `3000m`, `10000ft`
    /// (repeatable)
    #[arg(long = "apogee-line", value_name = "LENGTH", value_parser = units::length_m)]
    pub apogee_lines: Vec<f64>,
    /// Half width of the delay bands, s
    #[arg(long, value_name = "S", value_parser = units::number, default_value = "1")]
    pub delay_tolerance: f64,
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

/// How many places ahead of the last written motor a feeder may start one.
fn window(threads: usize) -> usize {
    4 * threads + 4
}

/// The motors to compute, in catalogue order, without duplicates.
fn selection<'a>(cat: &'a Catalog, args: &NomogramsArgs) -> anyhow::Result<Vec<&'a CatalogMotor>> {
    let all = cat.motors();
    if args.motors.is_empty() {
        if let Some(m) = &args.manufacturer {
            if cat.by_manufacturer(m).is_empty() {
                anyhow::bail!(
                    "no manufacturer `{m}` in the catalogue; known: {}",
                    cat.manufacturer_names().join(", ")
                );
            }
        }
        let filter = Filter {
            manufacturer: args.manufacturer.clone(),
            class: args.class,
            diameter_mm: None,
        };
        let chosen = cat.select(&filter);
        if chosen.is_empty() {
            anyhow::bail!("no motor in the catalogue matches the selection");
        }
        return Ok(chosen);
    }
    let mut positions = Vec::new();
    for name in &args.motors {
        let m = cat.find_in(name, args.manufacturer.as_deref())?;
        positions.extend(all.iter().position(|x| std::ptr::eq(x, m)));
    }
    positions.sort_unstable();
    positions.dedup();
    Ok(positions.iter().map(|&i| &all[i]).collect())
}

/// The progress bar on stderr, hidden when stderr is not a terminal.
fn progress(total: usize) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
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
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// Text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// What a feeder hands back for motor `i`.
type Outcome = (usize, Result<NomogramRecord, String>);

/// Shared progress of the feeders: next motor to start, motors written.
struct Dispatch {
    state: Mutex<(usize, usize)>,
    written_cv: Condvar,
    stop: AtomicBool,
}

impl Dispatch {
    /// The next motor to start, waiting while it would be too far ahead; `None` when done.
    fn take(&self, total: usize, window: usize) -> Option<usize> {
        let mut s = self.state.lock().ok()?;
        loop {
            if self.stop.load(Ordering::Relaxed) || s.0 >= total {
                return None;
            }
            if s.0 < s.1 + window {
                s.0 += 1;
                return Some(s.0 - 1);
            }
            s = self.written_cv.wait(s).ok()?;
        }
    }

    fn wrote(&self) {
        if let Ok(mut s) = self.state.lock() {
            s.1 += 1;
        }
        self.written_cv.notify_all();
    }

    fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
        self.written_cv.notify_all();
    }
}

/// Runs `rocketgram nomograms`.
///
/// # Errors
/// An unknown motor or manufacturer, invalid options, a results file that cannot be written.
/// A motor whose nomogram fails is reported and the run goes on; the exit status is then
/// non-zero.
#[allow(clippy::too_many_lines)]
pub fn run(
    args: &NomogramsArgs,
    catalog_dir: Option<&Path>,
    out: &mut dyn Write,
) -> anyhow::Result<ExitCode> {
    if !(args.delay_tolerance.is_finite() && args.delay_tolerance > 0.0) {
        anyhow::bail!(
            "--delay-tolerance {} s: must be finite and > 0",
            args.delay_tolerance
        );
    }
    let (site, config) = args.setup.site_and_config();
    site.validate()?;
    let options = NomogramOptions {
        mass_points: usize::from(args.grid),
        k_points: usize::from(args.grid),
        extra_apogee_m: args.apogee_lines.clone(),
        delay_tolerance_s: args.delay_tolerance,
        ..NomogramOptions::default()
    };
    let cat = catalog::open(catalog_dir)?;
    let motors = selection(&cat, args)?;
    let total = motors.len();
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        builder = builder.num_threads(usize::from(n));
    }
    let pool = builder.build().context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();
    let window = window(threads);

    let start = Instant::now();
    let mut writer = NomogramWriter::create(&args.out)?;
    let bar = progress(total);
    let dispatch = Dispatch {
        state: Mutex::new((0, 0)),
        written_cv: Condvar::new(),
        stop: AtomicBool::new(false),
    };
    let mut entries: Vec<Option<IndexEntry>> = vec![None; total];
    let (tx, rx) = mpsc::channel::<Outcome>();

    std::thread::scope(|scope| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (dispatch, pool, motors) = (&dispatch, &pool, &motors);
            let (site, config, options) = (&site, &config, &options);
            scope.spawn(move || {
                while let Some(i) = dispatch.take(total, window) {
                    let motor = motors[i];
                    let result = pool.install(|| {
                        std::panic::catch_unwind(AssertUnwindSafe(|| {
                            nomogram_record(motor, site, config, options)
                        }))
                    });
                    let outcome = match result {
                        Ok(Ok(record)) => Ok(record),
                        Ok(Err(e)) => Err(e.to_string()),
                        Err(panic) => Err(format!("internal error: {}", panic_text(&*panic))),
                    };
                    if tx.send((i, outcome)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);

        // Write in catalogue order; `pending` holds at most `window` finished motors.
        let mut pending: BTreeMap<usize, Result<NomogramRecord, String>> = BTreeMap::new();
        let mut next = 0;
        for (i, outcome) in &rx {
            pending.insert(i, outcome);
            while let Some(outcome) = pending.remove(&next) {
                let motor = motors[next];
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
                match outcome.and_then(|r| {
                    let at = writer.write(&r).map_err(|e| e.to_string())?;
                    Ok((r, at))
                }) {
                    Ok((record, at)) => {
                        entry.status = "ok";
                        entry.message_index = Some(at.index);
                        entry.log_time_ns = Some(at.log_time_ns);
                        entry.lines = record.drawn_lines();
                        entry.worst_rel_deviation = Some(record.worst_rel_deviation);
                    }
                    Err(e) => {
                        bar.println(format!(
                            "failed: {} ({}): {e}",
                            motor.designation, motor.manufacturer
                        ));
                        // The results file says which motors are missing, and why.
                        if let Err(w) = writer.write_failure(&FailureRecord::new(motor, e.clone()))
                        {
                            bar.println(format!("{w}"));
                        }
                        entry.error = Some(e);
                    }
                }
                entries[next] = Some(entry);
                next += 1;
                dispatch.wrote();
                bar.inc(1);
            }
        }
        dispatch.stop();
    });
    bar.finish_and_clear();

    let entries: Vec<IndexEntry> = entries.into_iter().flatten().collect();
    let failed: Vec<&IndexEntry> = entries.iter().filter(|e| e.status != "ok").collect();
    let done = entries.len() - failed.len();
    let written = writer.finish()?;
    let elapsed = start.elapsed();
    if args.json_index {
        let index_path = PathBuf::from(format!("{}.json", args.out.display()));
        let index = Index {
            results_file: &args.out,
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
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
