//! The one error type of the core: every variant carries the offending value in structured
//! fields so that callers (CLI, Python) can name the parameter, its value and what was allowed.
//!
//! Numbers in messages follow one rule, [`Num`]: at most 9 significant digits, plain between
//! 1e-4 and 1e9, else scientific (`1e300`, not 301 digits).

/// Errors of `rocketgram-core`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scalar parameter is outside its allowed range (or not finite).
    #[error("{name} = {} is out of range: {allowed}", Num(*value))]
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
        "liftoff mass = {} kg is out of range: must be at least the loaded motor mass {} kg",
        Num(*liftoff_mass_kg),
        Num(*motor_loaded_mass_kg)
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
        "apex search did not converge after {iterations} Newton iterations (last step {} s)",
        Num(*last_step_s)
    )]
    ApexNotConverged {
        /// Iterations done.
        iterations: u32,
        /// The last Newton correction of the apex time, s.
        last_step_s: f64,
    },
    /// The fixed-step integration produced a non-finite state (step too large for the drag).
    #[error(
        "integration diverged in the {phase} phase at t = {} s (increase the number of steps)",
        Num(*time_s)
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
        "the drag is too strong for the step count in the {phase} phase at t = {} s \
         (K|v|dt/m = {stiffness:.2} > {limit}): check K (model rockets have K below about \
         0.5 kg/m), or increase the number of steps",
        Num(*time_s)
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
    /// The motor cannot fly the rocket: its thrust never exceeds the weight
    /// ([`crate::FlightStatus::NoLiftoff`]), or the rocket stops climbing before burnout
    /// ([`crate::FlightStatus::SinksBeforeBurnout`]).
    #[error(
        "the motor cannot fly a liftoff mass of {} kg: {}",
        Num(*liftoff_mass_kg),
        cannot_fly_reason(*sinks, *heaviest_liftoff_mass_kg)
    )]
    CannotLift {
        /// The rocket's liftoff mass, kg.
        liftoff_mass_kg: f64,
        /// The heaviest liftoff mass the motor lifts off, kg.
        heaviest_liftoff_mass_kg: f64,
        /// Whether it lifts off but stops climbing before burnout (else it stays on the pad).
        sinks: bool,
    },
    /// A bracketing root search of the engine's results (e.g. the mass or the `K` at which
    /// the apogee equals a ceiling) did not converge in its bracket.
    #[error(
        "the search for the {parameter} where {target} did not converge between {} and {}",
        Num(*low),
        Num(*high)
    )]
    SearchFailed {
        /// What was searched, e.g. `liftoff mass`.
        parameter: &'static str,
        /// The condition, e.g. `apogee = ceiling`.
        target: &'static str,
        /// The bracket's ends, SI.
        low: f64,
        /// See `low`.
        high: f64,
    },
    /// A computation stopped on request (Ctrl-C): the caller set the stop flag it passed in
    /// ([`crate::stop`]).
    #[error("interrupted")]
    Cancelled,
    /// A calibration from a flight found no drag that reproduces it, or a log it cannot fit
    /// ([`crate::calibrate`]).
    #[error(transparent)]
    Calibration(#[from] crate::calibrate::CalibrationError),
}

/// A number as messages print it: `NaN`, `inf`, `-inf`; `0`; at most 9 significant digits,
/// written plainly when `1e-4 <= |x| < 1e9` and in scientific notation otherwise, trailing
/// zeros dropped (`1400`, `9.80665`, `0.3` for `0.1 + 0.2`, `1e300`, `2e-298`). The one rule
/// for numbers in the messages of the core, the command line and the bindings; tested by
/// `numbers_in_messages_are_short` below.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        /// Significant digits shown.
        const DIGITS: i32 = 9;
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return if x.is_nan() {
                f.write_str("NaN")
            } else {
                write!(f, "{x}")
            };
        }
        let sci = format!("{:.*e}", usize::try_from(DIGITS - 1).unwrap_or(8), x);
        let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
        let exponent: i32 = exponent.parse().unwrap_or(0);
        let trim = |s: &str| -> String {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_owned()
            } else {
                s.to_owned()
            }
        };
        if (-4..9).contains(&exponent) {
            // Plain, with the decimals that keep DIGITS significant digits.
            let decimals = usize::try_from(DIGITS - 1 - exponent).unwrap_or(0);
            f.write_str(&trim(&format!("{x:.decimals$}")))
        } else {
            write!(f, "{}e{exponent}", trim(mantissa))
        }
    }
}

/// Why [`Error::CannotLift`].
fn cannot_fly_reason(sinks: bool, heaviest_kg: f64) -> String {
    if sinks {
        "it lifts off but stops climbing before burnout (too heavy for its thrust)".to_owned()
    } else {
        format!(
            "its thrust exceeds the weight only below {} kg",
            Num(heaviest_kg)
        )
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule of [`Num`] against hand-written expectations, and the message of a huge value.
    #[test]
    fn numbers_in_messages_are_short() {
        let cases = [
            (1e300, "1e300"),
            (-1e300, "-1e300"),
            (2e-298, "2e-298"),
            (1400.0, "1400"),
            (9.80665, "9.80665"),
            (0.1 + 0.2, "0.3"),
            (0.0254, "0.0254"),
            (123_456_789.0, "123456789"),
            (1_234_567_891.0, "1.23456789e9"),
            (0.000_123_4, "0.0001234"),
            (0.000_012_34, "1.234e-5"),
            (-100.0, "-100"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, shown) in cases {
            assert_eq!(Num(x).to_string(), shown, "{x:e}");
        }
        let e = Error::OutOfRange {
            name: "mass",
            value: 1e300,
            allowed: "finite and > 0 kg",
        };
        assert_eq!(
            e.to_string(),
            "mass = 1e300 is out of range: finite and > 0 kg"
        );
    }
}
