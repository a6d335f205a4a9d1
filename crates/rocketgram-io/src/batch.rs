//! Nomograms of many catalogue motors, computed in parallel and streamed into one results file.
//! The CLI (`rocketgram nomograms`) and the Python package (`Catalog.write_nomograms`) both run
//! this, so a catalogue run behaves the same from either side.
//!
//! Motors are handed out in catalogue order to as many feeder threads as the pool has threads;
//! each feeder runs one nomogram at a time on the rayon pool (whose threads also share the work
//! inside each nomogram) and encodes its record there. The encoded records come back to the
//! calling thread, which compresses and writes them in the order given. A feeder does not start
//! a motor more than [`window`] places ahead of the last one written, so at most that many
//! finished nomograms wait in memory, whatever the catalogue size. A motor whose nomogram fails
//! (or cannot be encoded) gets a failure record in the file instead. The output does not depend
//! on the number of threads.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, mpsc};
use std::time::{Duration, Instant};

use rocketgram_core::nomogram::NomogramOptions;
use rocketgram_core::{FlightConfig, LaunchSite};

use crate::catalog::CatalogMotor;
use crate::compute::nomogram_record_until;
use crate::error::{Error, Result};
use crate::results::{EncodedRecord, FailureRecord, NomogramWriter, WrittenFile, WrittenMessage};

/// How every motor of a batch is computed.
#[derive(Debug, Clone)]
pub struct BatchSetup {
    /// The launch site.
    pub site: LaunchSite,
    /// The flight model.
    pub config: FlightConfig,
    /// Grid, lines, delay bands.
    pub options: NomogramOptions,
    /// Worker threads; `None`: every core.
    pub threads: Option<usize>,
}

/// A motor's nomogram, written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrittenNomogram {
    /// Where it went in the file.
    pub message: WrittenMessage,
    /// Level and delay lines drawn.
    pub drawn_lines: usize,
    /// The worst relative deviation of a drawn line from its level (the fidelity check).
    pub worst_rel_deviation: f64,
}

/// What became of one motor: written, or why not (the run goes on either way). The error's
/// message is what the results file records as the motor's failure.
pub type MotorResult = std::result::Result<WrittenNomogram, Error>;

/// A finished batch.
#[derive(Debug)]
pub struct BatchReport {
    /// One result per motor, in the order the motors were given.
    pub results: Vec<MotorResult>,
    /// The results file.
    pub file: WrittenFile,
    /// Worker threads used.
    pub threads: usize,
    /// Wall time of the whole run.
    pub elapsed: Duration,
}

impl BatchReport {
    /// Motors whose nomogram failed.
    #[must_use]
    pub fn failed(&self) -> usize {
        self.results.iter().filter(|r| r.is_err()).count()
    }
}

/// Computes the nomograms of `motors` and writes them, in the given order, to the results file
/// `out` (replaced atomically when the run finishes).
///
/// `on_motor(i, result)` is called on the calling thread as soon as motor `i` is written or has
/// failed, in order; returning [`ControlFlow::Break`] stops the run with [`Error::Cancelled`] and
/// leaves `out` untouched. So does setting `stop` (a signal handler's flag, e.g. Ctrl-C) at any
/// time: the motors under way stop between grid rows and level lines
/// ([`rocketgram_core::nomogram::nomogram_until`]), not at their end (test
/// `a_stop_flag_ends_the_motor_under_way`). The run sets `stop` itself when it ends early.
///
/// The site and the nomogram options are checked before anything is computed or written, and
/// a run in which every motor fails writes nothing: `out` is left as it was, so a good results
/// file is not replaced by one without nomograms (test
/// `a_run_that_cannot_write_a_nomogram_keeps_the_old_file`).
///
/// # Errors
/// Invalid options ([`Error::Core`]), worker threads that cannot start ([`Error::Threads`],
/// [`Error::ThreadSpawn`]), a results file that cannot be written, a cancelled run,
/// [`Error::AllFailed`] when no motor gave a nomogram.
/// A motor whose nomogram fails (or panics) is reported through its result and the run goes on.
pub fn write_nomograms(
    motors: &[&CatalogMotor],
    setup: &BatchSetup,
    out: &Path,
    stop: &AtomicBool,
    on_motor: &mut dyn FnMut(usize, &MotorResult) -> ControlFlow<()>,
) -> Result<BatchReport> {
    setup.site.validate()?;
    setup.options.validate()?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = setup.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(Error::Threads)?;
    let threads = pool.current_num_threads();
    let window = window(threads);
    let total = motors.len();

    let start = Instant::now();
    let mut writer = NomogramWriter::create(out)?;
    let dispatch = Dispatch {
        state: Mutex::new((0, 0)),
        written_cv: Condvar::new(),
        stop,
    };
    let mut results: Vec<MotorResult> = Vec::with_capacity(total);
    let mut cancelled = false;
    let (tx, rx) = mpsc::channel::<(usize, Result<EncodedRecord>)>();

    std::thread::scope(|scope| -> Result<()> {
        for n in 0..threads {
            let tx = tx.clone();
            let (dispatch, pool) = (&dispatch, &pool);
            let feeder = move || {
                while let Some(i) = dispatch.take(total, window) {
                    let result = pool.install(|| {
                        std::panic::catch_unwind(AssertUnwindSafe(|| {
                            let (site, config) = (&setup.site, &setup.config);
                            nomogram_record_until(motors[i], site, config, &setup.options, stop)
                                .and_then(|record| record.encode())
                        }))
                    });
                    let outcome = result.unwrap_or_else(|panic| {
                        Err(Error::Panicked {
                            message: panic_text(&*panic),
                        })
                    });
                    if tx.send((i, outcome)).is_err() {
                        return;
                    }
                }
            };
            let spawned = std::thread::Builder::new()
                .name(format!("rocketgram-feeder-{n}"))
                .spawn_scoped(scope, feeder);
            if let Err(source) = spawned {
                // The feeders already started see the stop and end; the scope waits for them.
                dispatch.stop();
                return Err(Error::ThreadSpawn(source));
            }
        }
        drop(tx);

        // Write in the given order; `pending` holds at most `window` finished motors.
        let mut pending = BTreeMap::new();
        for (i, outcome) in &rx {
            if dispatch.stopped() {
                // Stopped from outside: the motors under way end as cancelled, not as failures;
                // `stop()` wakes the feeders that wait for room in the window.
                cancelled = true;
                dispatch.stop();
                return Ok(());
            }
            pending.insert(i, outcome);
            while let Some(outcome) = pending.remove(&results.len()) {
                let result = match outcome {
                    Ok(record) => match writer.write_encoded(&record) {
                        Ok(message) => Ok(WrittenNomogram {
                            message,
                            drawn_lines: record.drawn_lines,
                            worst_rel_deviation: record.worst_rel_deviation,
                        }),
                        // The file itself is broken: nothing later could be written either.
                        Err(e) => {
                            dispatch.stop();
                            return Err(e);
                        }
                    },
                    // The results file says which motors are missing, and why.
                    Err(e) => {
                        let failure = FailureRecord::new(motors[results.len()], e.to_string());
                        if let Err(w) = writer.write_failure(&failure) {
                            dispatch.stop();
                            return Err(w);
                        }
                        Err(e)
                    }
                };
                let flow = on_motor(results.len(), &result);
                results.push(result);
                dispatch.wrote();
                if flow.is_break() {
                    cancelled = true;
                    dispatch.stop();
                    return Ok(());
                }
            }
        }
        cancelled = dispatch.stopped() && results.len() < total;
        dispatch.stop();
        Ok(())
    })?;
    if cancelled {
        return Err(Error::Cancelled {
            path: out.to_path_buf(),
            done: results.len(),
            total,
        });
    }
    if !results.is_empty() && results.iter().all(Result::is_err) {
        drop(writer);
        let mut results = results;
        let first = results.swap_remove(0).err().map(Box::new);
        return Err(Error::AllFailed {
            path: out.to_path_buf(),
            motors: total,
            first: first.unwrap_or_else(|| {
                Box::new(Error::Panicked {
                    message: "no failure recorded".to_owned(),
                })
            }),
            kept: out.exists(),
        });
    }
    let file = writer.finish()?;
    Ok(BatchReport {
        results,
        file,
        threads,
        elapsed: start.elapsed(),
    })
}

/// Starts rayon's global thread pool (one thread per core), which the catalogue load, the
/// surfaces and the vectorised flights use, unless it runs already. The CLI and the Python
/// module call it first, so a system that cannot start threads gets this error instead of
/// rayon's panic at the first parallel loop (test `thread_limit.rs` in the CLI crate, which
/// runs the binary under every small `RLIMIT_NPROC`).
///
/// # Errors
/// [`Error::Threads`] when the pool cannot start.
pub fn start_global_pool() -> Result<()> {
    match rayon::ThreadPoolBuilder::new().build_global() {
        // rayon says "already initialized" only by the kind in its Debug text.
        Err(e) if !format!("{e:?}").contains("GlobalPoolAlreadyInitialized") => {
            Err(Error::Threads(e))
        }
        _ => Ok(()),
    }
}

/// How many places ahead of the last written motor a feeder may start one.
fn window(threads: usize) -> usize {
    4 * threads + 4
}

/// Text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// Shared progress of the feeders: next motor to start, motors written; and the stop flag.
struct Dispatch<'a> {
    state: Mutex<(usize, usize)>,
    written_cv: Condvar,
    stop: &'a AtomicBool,
}

impl Dispatch<'_> {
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

    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}
