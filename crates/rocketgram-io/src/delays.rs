//! The delay field of RASP and RockSim files.
//!
//! The catalogue spells "plugged / no ejection delay" in several ways that its own `.eng`/`.rse`
//! twins of the same motor use interchangeably: `P`, `p`, `Plugged`, a single `0`, `100` or
//! `1000` (RockSim's sentinel), and a `0` appended to a RockSim list (`0,3,5,7,0` is the twin of
//! `0-3-5-7-P`, `6,10,14,0` of `6-10-14-P`). So:
//!
//! - the field is split at `-` and `,`; empty pieces from dangling or doubled separators
//!   (`3-`, `4-7-10,`, `1-3--4-6`) are ignored;
//! - `P`, `Plugged` (any case) and `NE` (no ejection) mean plugged;
//! - AeroTech's letter codes `S`, `M`, `L`, `X`, `XL` (any case) are 6, 10, 14 and 18 s
//!   ([`rocketgram_core::delay_options::AEROTECH_LETTER_CODES`]; the catalogue itself spells
//!   every delay in seconds, user files may not);
//! - a number `>= 100` means plugged;
//! - a single `0` means plugged, and so does a `0` after the first item of a list; a `0` first in
//!   a list of several (`0-2-4`) is a real delay of 0 s (ejection at burnout);
//! - any other number `>= 0` is a delay in seconds;
//! - a field made only of separators (`-`) lists no delay: plugged (the metadata says `P`);
//! - an empty field (RockSim `delays` absent) says nothing: no delays, not plugged;
//! - anything else is not understood: it is left out, with a warning, and the raw string stays in
//!   [`MotorFile::delays_raw`](crate::MotorFile::delays_raw).

use rocketgram_core::Delays;

use crate::number::parse_number;
use crate::parsed::{Warning, WarningKind};

/// Delays at or above this many seconds are RockSim's "plugged" sentinel, not a delay.
const PLUGGED_SENTINEL_S: f64 = 100.0;

/// Interprets a delay field (`6-10-14`, `P`, `4,7`, `1000`, ...); see the module docs.
///
/// Unrecognised pieces are dropped silently; use [`parse_delays_checked`] to hear about them.
#[must_use]
pub fn parse_delays(raw: &str) -> Delays {
    parse_delays_checked(raw).0
}

/// Like [`parse_delays`], with a [`WarningKind::Other`] warning naming each piece that is neither
/// a number of seconds nor a plugged marker.
#[must_use]
pub fn parse_delays_checked(raw: &str) -> (Delays, Vec<Warning>) {
    let mut delays = Delays::default();
    let mut warnings = Vec::new();
    let raw = raw.trim();
    if raw.is_empty() {
        return (delays, warnings);
    }
    let tokens: Vec<&str> = raw
        .split(['-', ','])
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .collect();
    if tokens.is_empty() {
        delays.plugged = true;
        return (delays, warnings);
    }
    let single = tokens.len() == 1;
    for (i, token) in tokens.iter().enumerate() {
        let upper = token.to_ascii_uppercase();
        if matches!(upper.as_str(), "P" | "PLUGGED" | "NE") {
            delays.plugged = true;
            continue;
        }
        if let Some(s) = rocketgram_core::delay_options::letter_code_delay_s(&upper) {
            delays.seconds.push(s);
            continue;
        }
        match parse_number(token) {
            Some(s) if s >= PLUGGED_SENTINEL_S => delays.plugged = true,
            Some(s) if s == 0.0 && (single || i > 0) => delays.plugged = true,
            Some(s) if s >= 0.0 => delays.seconds.push(s),
            _ => warnings.push(Warning {
                kind: WarningKind::Other,
                message: format!(
                    "delay field `{raw}`: `{token}` is neither a delay in seconds nor a plugged \
                     marker (P, Plugged, NE); ignored"
                ),
            }),
        }
    }
    delays.seconds.sort_by(f64::total_cmp);
    delays.seconds.dedup();
    (delays, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(raw: &str) -> (Vec<f64>, bool) {
        let (delays, warnings) = parse_delays_checked(raw);
        assert!(warnings.is_empty(), "{raw}: {warnings:?}");
        (delays.seconds, delays.plugged)
    }

    #[test]
    fn every_spelling_of_the_catalogue() {
        assert_eq!(d("6-10-14"), (vec![6.0, 10.0, 14.0], false));
        assert_eq!(d("14-10-6"), (vec![6.0, 10.0, 14.0], false));
        assert_eq!(d("0"), (vec![], true));
        assert_eq!(d("P"), (vec![], true));
        assert_eq!(d("p"), (vec![], true));
        assert_eq!(d("Plugged"), (vec![], true));
        assert_eq!(d("100"), (vec![], true));
        assert_eq!(d("1000"), (vec![], true));
        assert_eq!(d("6-10-14-P"), (vec![6.0, 10.0, 14.0], true));
        assert_eq!(d("0-P"), (vec![0.0], true));
        assert_eq!(d("0-2-4"), (vec![0.0, 2.0, 4.0], false));
        assert_eq!(d("4,7"), (vec![4.0, 7.0], false));
        assert_eq!(d("5,8,11"), (vec![5.0, 8.0, 11.0], false));
        assert_eq!(d("-"), (vec![], true));
        assert_eq!(d("P-"), (vec![], true));
        assert_eq!(d("3-"), (vec![3.0], false));
        assert_eq!(d("4-"), (vec![4.0], false));
        assert_eq!(d("4-7-10,"), (vec![4.0, 7.0, 10.0], false));
        assert_eq!(
            d("1-3--4-6-7-9-10"),
            (vec![1.0, 3.0, 4.0, 6.0, 7.0, 9.0, 10.0], false)
        );
        assert_eq!(d("NE-1"), (vec![1.0], true));
        assert_eq!(d("6,10,1000"), (vec![6.0, 10.0], true));
        assert_eq!(d("8-100"), (vec![8.0], true));
        assert_eq!(d("0,3,5,7,0"), (vec![0.0, 3.0, 5.0, 7.0], true));
        assert_eq!(d("6,10,14,0"), (vec![6.0, 10.0, 14.0], true));
        assert_eq!(d("0,0"), (vec![0.0], true));
        // AeroTech's letter codes (the catalogue does not use them; user files may).
        assert_eq!(d("S-M-L"), (vec![6.0, 10.0, 14.0], false));
        assert_eq!(d("m,xl,P"), (vec![10.0, 18.0], true));
        assert_eq!(d(""), (vec![], false));
    }

    #[test]
    fn unknown_pieces_warn() {
        let (delays, warnings) = parse_delays_checked("4-Q-8");
        assert_eq!(delays.seconds, vec![4.0, 8.0]);
        assert!(!delays.plugged);
        assert_eq!(warnings.len(), 1);
        assert!(
            warnings[0].message.contains("`Q`"),
            "{}",
            warnings[0].message
        );
        assert_eq!(parse_delays_checked("inf").1.len(), 1);
    }
}
