//! The one error type of the core: every variant carries the offending value in structured
//! fields so that callers (CLI, Python) can name the parameter, its value and what was allowed.

/// Errors of `rocketgram-core`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scalar parameter is outside its allowed range (or not finite).
    #[error("{name} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Parameter name as the user knows it (e.g. `mass`, `K`, `diameter`).
        name: &'static str,
        /// The rejected value in SI units.
        value: f64,
        /// Human-readable allowed range, e.g. `finite and > 0 kg`.
        allowed: &'static str,
    },
    /// A spline cannot be fitted through the given support points.
    #[error("invalid spline: {reason}")]
    InvalidSpline {
        /// Why.
        reason: String,
    },
    /// A thrust curve cannot be used.
    #[error("invalid thrust curve: {reason}")]
    InvalidCurve {
        /// Why the curve was rejected.
        reason: String,
    },
}

/// `Result` with the core's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(
    name: &'static str,
    value: f64,
    allowed: &'static str,
) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::OutOfRange {
            name,
            value,
            allowed,
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(
    name: &'static str,
    value: f64,
    allowed: &'static str,
) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::OutOfRange {
            name,
            value,
            allowed,
        })
    }
}
