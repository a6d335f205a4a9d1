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
    /// A name that is not one of the allowed values of an option (see [`crate::names`]).
    #[error("{parameter} = \"{}\" is not one of: {}", shorten(given), allowed.join(", "))]
    UnknownName {
        /// The option, e.g. `model`.
        parameter: &'static str,
        /// The name as given.
        given: String,
        /// Every allowed name.
        allowed: Vec<&'static str>,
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
    /// The rocket's liftoff mass is below the loaded motor's own mass.
    #[error(
        "liftoff mass = {liftoff_mass_kg} kg is out of range: must be at least the loaded motor mass {motor_loaded_mass_kg} kg"
    )]
    LiftoffMassBelowMotor {
        /// The rejected liftoff mass, kg.
        liftoff_mass_kg: f64,
        /// The motor's loaded mass, kg.
        motor_loaded_mass_kg: f64,
    },
    /// A drag-shape table `Cd(M)/c_w` over Mach number cannot be used.
    #[error("invalid drag table at point {index}: {reason}")]
    InvalidDragTable {
        /// Index of the offending point (0-based).
        index: usize,
        /// Why it was rejected.
        reason: String,
    },
    /// A combination of settings that the chosen model does not support.
    #[error("invalid flight configuration: {parameter}: {reason}")]
    InvalidConfig {
        /// The setting, e.g. `gravity`.
        parameter: &'static str,
        /// Why it cannot be used.
        reason: String,
    },
    /// The Newton search for the apex time did not converge to |dT| < 1e-10 s.
    #[error(
        "apex search did not converge after {iterations} Newton iterations (last step {last_step_s} s)"
    )]
    ApexNotConverged {
        /// Iterations done.
        iterations: u32,
        /// The last Newton correction of the apex time, s.
        last_step_s: f64,
    },
    /// The fixed-step integration produced a non-finite state (step too large for the drag).
    #[error(
        "integration diverged in the {phase} phase at t = {time_s} s (increase the number of steps)"
    )]
    Diverged {
        /// `burn` or `coast`.
        phase: &'static str,
        /// Time of the last finite state, s.
        time_s: f64,
    },
    /// The drag is too strong for the fixed step: explicit RK4 is only stable while the drag
    /// rate `K |v| dt / m` stays below about 2.8, and only accurate well below that.
    #[error(
        "the drag is too strong for the step count in the {phase} phase at t = {time_s} s \
         (K|v|dt/m = {stiffness:.2} > {limit}): check K (model rockets have K below about \
         0.5 kg/m), or increase the number of steps"
    )]
    TooStiff {
        /// `burn` or `coast`.
        phase: &'static str,
        /// Time of the step, s.
        time_s: f64,
        /// `K |v| dt / m` of that step.
        stiffness: f64,
        /// The largest accepted value.
        limit: f64,
    },
}

/// At most [`SHOWN_CHARS`] characters of a user's text, for messages (a pasted file must not
/// become the message).
fn shorten(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(SHOWN_CHARS) {
        None => text.into(),
        Some((cut, _)) => format!("{}...", &text[..cut]).into(),
    }
}

/// Characters of a user's text that a message repeats.
const SHOWN_CHARS: usize = 60;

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
