//! Ctrl-C in long calls (`nomogram`, `surface`, `write_nomograms`, `guide`): the work runs
//! without the GIL on a worker thread while the calling thread polls Python's signal handlers
//! (`Python::check_signals`) every few tens of milliseconds; a `KeyboardInterrupt` (or whatever
//! a handler raises) sets the core's stop flag ([`rocketgram_core::stop`]), waits for the work
//! to wind down (temporary files removed) and is raised. Tested by
//! `tests/python/test_interrupt.py` with a real SIGINT.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

/// How often the signal handlers are run while the work goes on.
const POLL: Duration = Duration::from_millis(25);

/// Runs `work(stop)` without the GIL on a worker thread, running Python's signal handlers
/// meanwhile; `work` must pass `stop` to the core's `*_until` functions (or check it).
///
/// # Errors
/// The exception a signal handler raised (`KeyboardInterrupt`), after the work has stopped;
/// an `OSError` if the worker thread cannot start. `work`'s own result is returned as it is.
pub fn detach_stoppable<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    // Set by the worker when it is done; the calling thread waits on it without the GIL.
    let done = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let (stop, done) = (&stop, &done);
        let worker = std::thread::Builder::new()
            .name("rocketgram-work".to_owned())
            .spawn_scoped(scope, move || {
                let result = work(stop);
                if let Ok(mut finished) = done.0.lock() {
                    *finished = true;
                }
                done.1.notify_all();
                result
            })
            .map_err(|e| PyOSError::new_err(format!("cannot start a worker thread: {e}")))?;
        let mut raised = None;
        loop {
            let finished = py.detach(|| {
                done.0.lock().map_or(true, |guard| {
                    done.1
                        .wait_timeout_while(guard, POLL, |finished| !*finished)
                        .map_or(true, |(guard, _)| *guard)
                })
            });
            if finished {
                break;
            }
            if raised.is_none()
                && let Err(e) = py.check_signals()
            {
                stop.store(true, Ordering::Relaxed);
                raised = Some(e);
            }
        }
        let result = py.detach(|| worker.join());
        match (raised, result) {
            (Some(e), _) => Err(e),
            (None, Ok(value)) => Ok(value),
            (None, Err(panic)) => std::panic::resume_unwind(panic),
        }
    })
}
