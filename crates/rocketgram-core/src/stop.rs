//! Stopping a long computation from outside (Ctrl-C, SIGTERM, a Python `KeyboardInterrupt`):
//! the caller owns an [`AtomicBool`], passes it to the `*_until` variants ([`crate::nomogram::
//! nomogram_until`], [`crate::nomogram::surfaces_until`], [`crate::guide::guide_until`]) and
//! sets it from its signal handler or watcher thread; the computation checks it between grid
//! rows, level lines, motors and Monte Carlo samples and returns [`Error::Cancelled`]. The
//! plain functions pass [`NEVER`]. Checked by `tests/it/cli_limits.rs` (signals to the CLI)
//! and `tests/python/test_interrupt.py` (Ctrl-C in Python).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};

/// A flag nobody sets: what the functions that cannot be stopped pass on.
pub static NEVER: AtomicBool = AtomicBool::new(false);

/// `Err(Cancelled)` once `stop` is set.
///
/// # Errors
/// [`Error::Cancelled`] when `stop` is set.
pub fn check(stop: &AtomicBool) -> Result<()> {
    if stop.load(Ordering::Relaxed) {
        Err(Error::Cancelled)
    } else {
        Ok(())
    }
}
