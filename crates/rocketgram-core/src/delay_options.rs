//! The ejection delays a flyer can use with a motor: the delays it is sold with, and the shorter
//! ones AeroTech's delay drilling tool makes from them.
//!
//! **The rule** (ThrustCurve.org, `database/util/atdelays.js` of the site's repository
//! `JohnCoker/thrustcurve3`, commit `5719efe`, 2021-08-09, "AT delays canonicalized"): AeroTech's
//! letter codes S, M, L, X (or XL) are 6, 10, 14 and 18 s ([`AEROTECH_LETTER_CODES`]); for a
//! reload motor of at most 55 mm every sold delay `d` above 4 s adds `d - 2, d - 4, d - 6, d - 8`
//! where not below 4 s, for a single-use motor of at most 55 mm the same with 6 s
//! ([`aerotech_drill_rule`], [`DrillRule::drill`]). ThrustCurve ran it once over every AeroTech
//! motor, so the catalogue's delay lists **already contain** the drilled values (J350W, sold
//! 6/10/14, is listed `4,6,8,10,12,14`); they are never expanded again here
//! ([`delay_options`]).
//!
//! **Checked against the catalogue** (test `delay_rule_against_the_catalogue` in
//! `tests/it/guide.rs`): of the AeroTech lists that a data file's own delay list shows to be
//! expanded, 51 are their sold list drilled by this rule, 10 (last updated 2019, before the
//! rule) the same drilling down to 6 s, and one (F115SN-12A, single-use, entered 2025) is
//! drilled down to 4 s. Lists entered after 2021 without expansion (F24W `4,7`) stay as
//! listed: the guide uses the catalogue's list, it does not second-guess it.
//!
//! **Sold versus drilled.** The metadata does not say which delays are sold: the base list can
//! be recovered only from another source. A data file's delay list `F` is taken as the sold
//! list of a listed `L` when `F` has at least two delays (or is all of `L`), lies in `L`, and
//! every other delay of `L` is `f - 2, f - 4, f - 6` or `f - 8` of some `f` in `F`; otherwise
//! the list is reported as "may include drilled delays" ([`DelayOrigin::ListedWithDrilled`]
//! with `sold_s = None`).

use serde::{Deserialize, Serialize};

use crate::motor::Delays;

/// Propellant hardware kind, as ThrustCurve.org's metadata gives it (`reload`, `SU`, `hybrid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorType {
    /// A reload for a reusable case.
    Reload,
    /// A single-use motor.
    SingleUse,
    /// A hybrid motor.
    Hybrid,
}

crate::named_enum!(MotorType, "motor type", [
    Reload => "reload": "a reload for a reusable case",
    SingleUse => "single_use": "a single-use motor",
    Hybrid => "hybrid": "a hybrid motor",
]);

impl MotorType {
    /// The type from ThrustCurve.org's metadata spelling (`reload`, `SU`, `hybrid`; also this
    /// crate's names), case-insensitive.
    #[must_use]
    pub fn from_metadata(text: &str) -> Option<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "reload" | "reloadable" => Some(Self::Reload),
            "su" | "single_use" | "single-use" => Some(Self::SingleUse),
            "hybrid" => Some(Self::Hybrid),
            _ => None,
        }
    }
}

/// AeroTech's delay letter codes and their delays, s.
pub const AEROTECH_LETTER_CODES: [(&str, f64); 5] = [
    ("S", 6.0),
    ("M", 10.0),
    ("L", 14.0),
    ("X", 18.0),
    ("XL", 18.0),
];

/// The delay of an AeroTech letter code (`S`, `M`, `L`, `X`, `XL`; any case).
#[must_use]
pub fn letter_code_delay_s(code: &str) -> Option<f64> {
    let code = code.trim().to_ascii_uppercase();
    AEROTECH_LETTER_CODES
        .iter()
        .find(|(c, _)| *c == code)
        .map(|&(_, d)| d)
}

/// How much shorter the drilling tool makes a delay, s.
pub const DRILL_STEPS_S: [f64; 4] = [2.0, 4.0, 6.0, 8.0];

/// Largest motor diameter the drilling rule applies to, m.
pub const DRILL_MAX_DIAMETER_M: f64 = 0.055;

/// The drilling rule of one motor: the shortest delay drilling may reach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrillRule {
    /// Shortest drilled delay, s.
    pub minimum_s: f64,
}

/// AeroTech's rule for a motor (see the module docs): 4 s for reloads and 6 s for single-use
/// motors of at most 55 mm (within 0.5 mm), none otherwise.
#[must_use]
pub fn aerotech_drill_rule(motor_type: Option<MotorType>, diameter_m: f64) -> Option<DrillRule> {
    if diameter_m > DRILL_MAX_DIAMETER_M + 0.5e-3 {
        return None;
    }
    match motor_type? {
        MotorType::Reload => Some(DrillRule { minimum_s: 4.0 }),
        MotorType::SingleUse => Some(DrillRule { minimum_s: 6.0 }),
        MotorType::Hybrid => None,
    }
}

/// Whether the drilling tool makes `to` from `from` (`from - to` is one of [`DRILL_STEPS_S`]).
#[must_use]
pub fn drills_to(from: f64, to: f64) -> bool {
    DRILL_STEPS_S.iter().any(|s| ((from - to) - s).abs() < 1e-9)
}

impl DrillRule {
    /// The sold delays and every delay drilled from them, ascending, without duplicates: each
    /// sold `d` above the minimum adds `d - s` for every step `s` where not below the minimum.
    #[must_use]
    pub fn drill(&self, sold_s: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = sold_s.to_vec();
        for &d in sold_s {
            if d > self.minimum_s {
                out.extend(
                    DRILL_STEPS_S
                        .iter()
                        .map(|s| d - s)
                        .filter(|&x| x >= self.minimum_s - 1e-9),
                );
            }
        }
        sorted_unique(out)
    }
}

fn sorted_unique(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    v
}

/// Where a motor's usable delays come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayOrigin {
    /// The list as given; no drilling rule applies to the motor (other manufacturers, AeroTech
    /// above 55 mm, hybrids): every delay is sold.
    Listed,
    /// An AeroTech list that ThrustCurve.org already expanded by the drilling rule: it holds
    /// the sold delays and the drilled ones, told apart when a data file's list shows the sold
    /// ones (`sold_s`).
    ListedWithDrilled,
    /// The sold list of a data file (no metadata), expanded here by the drilling rule.
    DrilledHere,
}

crate::named_enum!(DelayOrigin, "delay origin", [
    Listed => "listed": "the delays as listed, all sold",
    ListedWithDrilled => "listed_with_drilled": "ThrustCurve.org's list, drilled delays included",
    DrilledHere => "drilled_here": "a data file's sold delays, drilled by AeroTech's rule",
]);

/// What a delay of a motor is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayKind {
    /// Sold as it is.
    Sold,
    /// Made by drilling a longer sold delay.
    Drilled,
    /// In a list that may include drilled delays (the sold ones are not known).
    Listed,
}

crate::named_enum!(DelayKind, "delay kind", [
    Sold => "sold": "sold as it is",
    Drilled => "drilled": "made by drilling a longer sold delay",
    Listed => "listed": "listed; the list may include drilled delays",
]);

/// Every delay a flyer can use with one motor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DelayOptions {
    /// Every usable delay, s, ascending.
    pub delays_s: Vec<f64>,
    /// The sold ones, when known, s, ascending.
    pub sold_s: Option<Vec<f64>>,
    /// Whether the motor is (also) sold plugged (no ejection charge).
    pub plugged: bool,
    /// Where the list comes from.
    pub origin: DelayOrigin,
}

impl DelayOptions {
    /// What `delay_s` is for this motor.
    #[must_use]
    pub fn kind(&self, delay_s: f64) -> DelayKind {
        match &self.sold_s {
            Some(sold) if sold.iter().any(|&s| (s - delay_s).abs() < 1e-9) => DelayKind::Sold,
            Some(_) => DelayKind::Drilled,
            None => DelayKind::Listed,
        }
    }

    /// The usable delay nearest to `ideal_s` (ties to the shorter), if any.
    #[must_use]
    pub fn nearest(&self, ideal_s: f64) -> Option<f64> {
        nearest_in(&self.delays_s, ideal_s)
    }

    /// The sold delay nearest to `ideal_s`, when the sold ones are known.
    #[must_use]
    pub fn nearest_sold(&self, ideal_s: f64) -> Option<f64> {
        self.sold_s.as_deref().and_then(|s| nearest_in(s, ideal_s))
    }
}

fn nearest_in(list: &[f64], ideal_s: f64) -> Option<f64> {
    Delays {
        seconds: list.to_vec(),
        plugged: false,
    }
    .nearest(ideal_s)
}

/// A data file's delay list `file` is the sold list of `listed` (see the module docs).
fn is_sold_list(file: &[f64], listed: &[f64]) -> bool {
    let contains = |list: &[f64], d: f64| list.iter().any(|&x| (x - d).abs() < 1e-9);
    if file.is_empty() || !file.iter().all(|&f| contains(listed, f)) {
        return false;
    }
    let all = listed.iter().all(|&l| contains(file, l));
    if file.len() < 2 && !all {
        return false;
    }
    listed
        .iter()
        .filter(|&&l| !contains(file, l))
        .all(|&l| file.iter().any(|&f| drills_to(f, l)))
}

/// The usable delays of a motor.
///
/// - `listed`: the catalogue's delays (ThrustCurve.org's metadata, else the selected data
///   file's);
/// - `from_expanded_list`: whether `listed` is a list ThrustCurve.org already expanded by the
///   drilling rule (an AeroTech motor's metadata list);
/// - `file_lists`: the delay lists of the motor's data files (to tell sold from drilled);
/// - `rule`: the motor's drilling rule ([`aerotech_drill_rule`] for AeroTech, `None` else).
///
/// A list that is not already expanded is the sold list; with a rule it is drilled here. An
/// expanded list is kept as it is; its sold delays are those of the largest data-file list that
/// passes the test of the module docs, if any.
#[must_use]
pub fn delay_options(
    listed: &Delays,
    from_expanded_list: bool,
    file_lists: &[Delays],
    rule: Option<DrillRule>,
) -> DelayOptions {
    let base = sorted_unique(listed.seconds.clone());
    match rule {
        None => DelayOptions {
            delays_s: base.clone(),
            sold_s: Some(base),
            plugged: listed.plugged,
            origin: DelayOrigin::Listed,
        },
        Some(rule) if !from_expanded_list => DelayOptions {
            delays_s: rule.drill(&base),
            sold_s: Some(base),
            plugged: listed.plugged,
            origin: DelayOrigin::DrilledHere,
        },
        Some(_) => {
            let sold = file_lists
                .iter()
                .map(|f| sorted_unique(f.seconds.clone()))
                .filter(|f| is_sold_list(f, &base))
                .max_by_key(Vec::len);
            DelayOptions {
                delays_s: base,
                sold_s: sold,
                plugged: listed.plugged,
                origin: DelayOrigin::ListedWithDrilled,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(s: &[f64]) -> Delays {
        Delays {
            seconds: s.to_vec(),
            plugged: false,
        }
    }

    #[test]
    fn the_rule_on_the_examples_of_its_documentation() {
        // J350W: a 38 mm reload sold S/M/L = 6/10/14 s is listed 4,6,8,10,12,14.
        let rule = aerotech_drill_rule(Some(MotorType::Reload), 0.038).unwrap();
        let sold: Vec<f64> = ["S", "M", "L"]
            .iter()
            .map(|c| letter_code_delay_s(c).unwrap())
            .collect();
        assert_eq!(rule.drill(&sold), vec![4.0, 6.0, 8.0, 10.0, 12.0, 14.0]);
        // A single-use motor stops at 6 s: 10 -> 8, 6; 14 -> 12, 10, 8, 6.
        let su = aerotech_drill_rule(Some(MotorType::SingleUse), 0.029).unwrap();
        assert_eq!(su.drill(&[10.0, 14.0]), vec![6.0, 8.0, 10.0, 12.0, 14.0]);
        // Above 55 mm and hybrids: no rule.
        assert!(aerotech_drill_rule(Some(MotorType::Reload), 0.075).is_none());
        assert!(aerotech_drill_rule(Some(MotorType::Hybrid), 0.038).is_none());
        assert!(aerotech_drill_rule(None, 0.038).is_none());
        assert_eq!(letter_code_delay_s("xl"), Some(18.0));
        assert_eq!(letter_code_delay_s("Q"), None);
    }

    #[test]
    fn expanded_lists_are_not_expanded_again_and_sold_delays_recovered() {
        let rule = aerotech_drill_rule(Some(MotorType::Reload), 0.038);
        let listed = d(&[4.0, 6.0, 8.0, 10.0, 12.0, 14.0]);
        // J350W-OLD: its RockSim file says 6,10,14, its RASP file 0 (plugged).
        let o = delay_options(&listed, true, &[d(&[]), d(&[6.0, 10.0, 14.0])], rule);
        assert_eq!(o.delays_s, listed.seconds);
        assert_eq!(o.sold_s.as_deref(), Some(&[6.0, 10.0, 14.0][..]));
        assert_eq!(o.kind(8.0), DelayKind::Drilled);
        assert_eq!(o.kind(10.0), DelayKind::Sold);
        assert_eq!(o.nearest(7.2), Some(8.0));
        assert_eq!(o.nearest_sold(7.2), Some(6.0));
        // J350W: its files say P and 14 (the delay of that test): 4 is no drilling of 14, so
        // the sold list stays unknown.
        let o = delay_options(&listed, true, &[d(&[14.0])], rule);
        assert_eq!(o.sold_s, None);
        assert_eq!(o.kind(8.0), DelayKind::Listed);
        // A file's own list with no metadata is sold, drilled here.
        let o = delay_options(&d(&[6.0, 10.0, 14.0]), false, &[], rule);
        assert_eq!(o.origin, DelayOrigin::DrilledHere);
        assert_eq!(o.delays_s, vec![4.0, 6.0, 8.0, 10.0, 12.0, 14.0]);
        // No rule: listed delays are sold.
        let o = delay_options(&d(&[5.0, 8.0]), true, &[], None);
        assert_eq!(
            (o.origin, o.kind(5.0)),
            (DelayOrigin::Listed, DelayKind::Sold)
        );
    }
}
