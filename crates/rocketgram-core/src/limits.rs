//! Limits on sizes a user chooses that are not a property of one computation: the worker
//! threads of a parallel run. The other limits live with what they bound:
//! [`crate::nomogram::GRID_POINTS`], [`crate::nomogram::LINES`],
//! [`crate::nomogram::MAX_EXTRA_LINES`], [`crate::contour::MAX_SUPPORT_POINTS`],
//! [`crate::motor::MAX_CURVE_POINTS`], [`crate::guide::monte_carlo::MAX_SAMPLES`],
//! [`crate::gravity::G0_M_S2`] and the step counts of [`crate::flight::Steps::validate`]. The
//! README's table of limits lists them all.

use crate::error::{Error, Result};

/// Worker threads a parallel run may use. More threads than cores only cost memory and start-up
/// time (`--threads 8192` took a minute for one motor); 256 is more than the cores of any
/// machine the runs are meant for. Checked by `threads_are_bounded` below and
/// `tests/it/cli_limits.rs`.
pub const THREADS: std::ops::RangeInclusive<usize> = 1..=256;

/// `threads` if it is within [`THREADS`].
///
/// # Errors
/// [`Error::OutOfRange`] naming `threads` and the allowed range.
pub fn check_threads(threads: usize) -> Result<usize> {
    if THREADS.contains(&threads) {
        Ok(threads)
    } else {
        Err(Error::OutOfRange {
            name: "threads",
            value: threads as f64,
            allowed: "1 to 256",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_bounded() {
        assert_eq!(check_threads(1), Ok(1));
        assert_eq!(check_threads(256), Ok(256));
        for n in [0, 257, 8192, 65_535] {
            assert_eq!(
                check_threads(n).unwrap_err().to_string(),
                format!("threads = {n} is out of range: 1 to 256")
            );
        }
    }
}
