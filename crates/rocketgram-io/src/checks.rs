//! Plausibility checks shared by both parsers: things a file may say that are accepted but look
//! wrong, reported as [`Warning`]s.

use rocketgram_core::{ImpulseClass, ThrustCurve};

use crate::parsed::{Warning, WarningKind};

/// Standard gravity, m/s², for the specific impulse `I_tot / (m_p g0)`.
const G0: f64 = 9.80665;
/// Plausible specific impulse of a solid or hybrid model rocket motor, s.
const ISP_RANGE_S: std::ops::RangeInclusive<f64> = 40.0..=320.0;
/// Largest accepted relative difference between the curve's impulse and the header's.
const IMPULSE_MISMATCH: f64 = 0.10;

/// The impulse class a motor name starts with: `J350W` → J, `1/2A3` → 1/2A, `137-G58-WH-13A` and
/// `244H153` (Cesaroni's impulse prefix) → G and H; `None` when the name does not start with a
/// class letter followed by a digit (`MicroMaxxII`, `HSM`).
#[must_use]
pub fn name_impulse_class(name: &str) -> Option<ImpulseClass> {
    let name = name.trim();
    class_at(name).or_else(|| {
        let rest = name.trim_start_matches(|c: char| c.is_ascii_digit());
        if rest.len() == name.len() {
            return None;
        }
        let rest = rest.strip_prefix(['-', ' ']).unwrap_or(rest);
        class_at(rest)
    })
}

/// The class at the start of `s` when a digit (the average thrust) follows it.
fn class_at(s: &str) -> Option<ImpulseClass> {
    let class_len = if ["1/2A", "1/4A", "1/8A"].iter().any(|p| s.starts_with(p)) {
        4
    } else if s.starts_with(|c: char| c.is_ascii_uppercase()) {
        1
    } else {
        return None;
    };
    let (class, rest) = (s.get(..class_len)?, s.get(class_len..)?);
    if rest.starts_with(|c: char| c.is_ascii_digit()) {
        class.parse().ok()
    } else {
        None
    }
}

/// The warnings about a parsed curve: impulse outside the name's class, final thrust not zero,
/// implausible specific impulse, and (when the file states one) impulse differing from the header.
pub(crate) fn suspicions(
    name: &str,
    curve: &ThrustCurve,
    propellant_kg: f64,
    header_impulse_ns: Option<f64>,
) -> Vec<Warning> {
    let mut warnings = Vec::new();
    let mut warn = |kind, message| warnings.push(Warning { kind, message });
    let impulse = curve.total_impulse_ns();
    if let Some(class) = name_impulse_class(name).filter(|c| !c.contains(impulse)) {
        warn(
            WarningKind::ImpulseOutsideClass,
            format!(
                "the curve's impulse {impulse:.2} N s is outside class {class} of the name `{name}` \
                 ({:.2}..{:.2} N s, off by {:.1} %)",
                class.lower_ns(),
                class.upper_ns(),
                100.0 * class.excess_fraction(impulse)
            ),
        );
    }
    if let Some(&last) = curve.thrusts_n().last().filter(|&&f| f != 0.0) {
        warn(
            WarningKind::FinalThrustNotZero,
            format!(
                "the last point has thrust {last} N (at {} s); the curve is taken to drop to 0 there",
                curve.burn_time_s()
            ),
        );
    }
    if propellant_kg > 0.0 {
        let isp = impulse / (propellant_kg * G0);
        if !ISP_RANGE_S.contains(&isp) {
            warn(
                WarningKind::ImplausibleSpecificImpulse,
                format!(
                    "specific impulse {isp:.0} s ({impulse:.2} N s from {propellant_kg} kg of \
                     propellant) is outside {}..{} s",
                    ISP_RANGE_S.start(),
                    ISP_RANGE_S.end()
                ),
            );
        }
    } else {
        warn(
            WarningKind::ImplausibleSpecificImpulse,
            "the propellant mass is 0 kg, so the specific impulse is infinite".to_owned(),
        );
    }
    if let Some(header) = header_impulse_ns {
        // The impulse of a valid curve is > 0 and the header is finite: no NaN here.
        let difference = (impulse - header).abs() / impulse;
        if difference > IMPULSE_MISMATCH {
            warn(
                WarningKind::ImpulseMismatch,
                format!(
                    "the curve's impulse {impulse:.2} N s differs by {:.1} % from the file's own \
                     total impulse {header} N s",
                    100.0 * difference
                ),
            );
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::name_impulse_class;

    #[test]
    fn class_of_names() {
        let class = |n: &str| name_impulse_class(n).map(|c| c.to_string());
        assert_eq!(class("J350W").as_deref(), Some("J"));
        assert_eq!(class("1/2A3").as_deref(), Some("1/2A"));
        assert_eq!(class("1/8A0.2").as_deref(), Some("1/8A"));
        assert_eq!(class("137-G58-WH-13A").as_deref(), Some("G"));
        assert_eq!(class("244H153").as_deref(), Some("H"));
        assert_eq!(class("232 H123-14A").as_deref(), Some("H"));
        assert_eq!(class(" C6-0 ").as_deref(), Some("C"));
        assert_eq!(class("MicroMaxxII"), None);
        assert_eq!(class("HSM"), None);
        assert_eq!(class("k"), None);
        assert_eq!(class("12"), None);
        assert_eq!(class(""), None);
    }
}
