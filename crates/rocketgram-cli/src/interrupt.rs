//! Stopping long commands cleanly on SIGINT (Ctrl-C) and SIGTERM: `nomograms` and `guide` run
//! their work on a worker thread through [`run_stoppable`], which polls the host
//! ([`Host::interrupted`]) and, on a signal, sets the core's stop flag
//! ([`rocketgram_core::stop`]), waits for the work to wind down (temporary files removed by
//! their owners) and returns [`Interrupted`]; the command exits with 130 (SIGINT) or 143
//! (SIGTERM). A second signal ends the process at once. In the plain binary the signals are
//! caught with `signal-hook` ([`catch_process_signals`]); the Python package's host uses
//! Python's own signal handling. Tested with real signals by `tests/it/cli_limits.rs` and
//! `tests/python/test_interrupt.py`.

use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::time::Duration;

use crate::host::{Exit, Host};

/// How often the host is asked whether a signal came.
const POLL: Duration = Duration::from_millis(25);

/// A command stopped by a signal: its exit status (130 or 143). Printed by
/// [`crate::main_with`] as `rocketgram: interrupted`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted(pub Exit);

/// Runs `work(stop)` on a worker thread while polling `host` for a signal: on one, sets `stop`
/// (which `work` must pass to the core's `*_until` functions or check itself) and waits for
/// `work` to return.
///
/// # Errors
/// [`Interrupted`] after a signal (whatever `work` returned); the worker thread cannot start;
/// `work`'s own error.
pub fn run_stoppable<T: Send>(
    host: &mut dyn Host,
    work: impl FnOnce(&AtomicBool) -> anyhow::Result<T> + Send,
) -> anyhow::Result<T> {
    let stop = AtomicBool::new(false);
    host.catch_signals(true);
    let outcome = std::thread::scope(
        |scope| -> anyhow::Result<(Option<Exit>, anyhow::Result<T>)> {
            let (tx, rx) = mpsc::channel::<()>();
            let stop = &stop;
            let worker = std::thread::Builder::new()
                .name("rocketgram-work".to_owned())
                .spawn_scoped(scope, move || {
                    let result = work(stop);
                    // The receiver waits until the work is done; a send error cannot happen.
                    let _ = tx.send(());
                    result
                })
                .map_err(|e| anyhow::anyhow!("cannot start a worker thread: {e}"))?;
            let mut signal = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            signal = host.interrupted();
                            if signal.is_some() {
                                stop.store(true, std::sync::atomic::Ordering::Relaxed);
                            }
                        }
                    }
                }
            }
            let result = worker
                .join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("the worker thread panicked")));
            Ok((signal.or_else(|| host.interrupted()), result))
        },
    );
    host.catch_signals(false);
    match outcome? {
        (Some(exit), _) => Err(Interrupted(exit).into()),
        (None, result) => result,
    }
}

#[cfg(unix)]
mod process {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::{Arc, OnceLock};

    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;

    use crate::host::Exit;

    /// The flags the handlers set: the signal's exit status, and whether the next signal
    /// takes its default action (ends the process) — true outside the stoppable stretches
    /// and after the first signal.
    struct Flags {
        received: Arc<AtomicUsize>,
        pass_through: Arc<AtomicBool>,
    }

    fn flags() -> Option<&'static Flags> {
        static FLAGS: OnceLock<Option<Flags>> = OnceLock::new();
        FLAGS
            .get_or_init(|| {
                let f = Flags {
                    received: Arc::new(AtomicUsize::new(0)),
                    pass_through: Arc::new(AtomicBool::new(true)),
                };
                for (signal, status) in [(SIGINT, 130), (SIGTERM, 143)] {
                    // In order: the default action while passing through, else note the
                    // signal and pass the next one through.
                    flag::register_conditional_default(signal, Arc::clone(&f.pass_through)).ok()?;
                    flag::register_usize(signal, Arc::clone(&f.received), status).ok()?;
                    flag::register(signal, Arc::clone(&f.pass_through)).ok()?;
                }
                Some(f)
            })
            .as_ref()
    }

    pub(super) fn catch(on: bool) {
        if let Some(f) = flags() {
            if on {
                f.received.store(0, Ordering::SeqCst);
            }
            f.pass_through.store(!on, Ordering::SeqCst);
        }
    }

    pub(super) fn received() -> Option<Exit> {
        let status = flags()?.received.load(Ordering::SeqCst);
        (status != 0).then(|| Exit::from_code(i64::try_from(status).unwrap_or(1)))
    }
}

/// In the plain binary: while `on`, SIGINT and SIGTERM are noted for [`process_signal`]
/// (a second one ends the process); otherwise they end the process as usual.
#[cfg(unix)]
pub fn catch_process_signals(on: bool) {
    process::catch(on);
}

/// Without POSIX signals: nothing is caught.
#[cfg(not(unix))]
pub fn catch_process_signals(_on: bool) {}

/// The signal noted by [`catch_process_signals`], as its exit status.
#[cfg(unix)]
#[must_use]
pub fn process_signal() -> Option<Exit> {
    process::received()
}

/// Without POSIX signals: none.
#[cfg(not(unix))]
#[must_use]
pub fn process_signal() -> Option<Exit> {
    None
}
