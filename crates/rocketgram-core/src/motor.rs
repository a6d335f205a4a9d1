//! Rocket motors: the thrust curve, its derived values, the impulse class and the delays.
//!
//! A thrust curve is piecewise linear between measured points, starting at `t = 0` (parsers add the
//! implicit `(0, 0)` start of RASP files). Two points may share a time: that is a vertical step,
//! e.g. the ignition spike of many RockSim files. The burn ends at the last point (`t_B`); a curve
//! whose last thrust is not zero drops to zero there.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Num, Result, require_non_negative, require_positive};

/// A piecewise-linear thrust curve `F(t)` with its cumulative impulse at every point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrustCurve {
    time_s: Vec<f64>,
    thrust_n: Vec<f64>,
    /// `I(t_i)`, the integral of the curve from 0 to `t_i` (exact: trapezoids of a linear curve).
    impulse_ns: Vec<f64>,
}

/// Most points a thrust curve may have. The engine integrates every segment with at least
/// `Steps::per_segment` RK4 steps, so a flight's cost grows with the points: the largest curve
/// of the real catalogue has under 300, and at 10,000 one nomogram takes seconds, not hours.
/// Checked by `huge_curves_are_refused` below and `tests/it/cli_limits.rs`.
pub const MAX_CURVE_POINTS: usize = 10_000;

impl ThrustCurve {
    /// Builds a curve from `(time s, thrust N)` points.
    ///
    /// # Errors
    /// [`Error::InvalidCurve`] unless there are 2 to [`MAX_CURVE_POINTS`] points, the first at `t = 0`, times
    /// finite and non-decreasing, thrusts finite and `>= 0`, a burn time `> 0` and a total impulse
    /// `> 0`.
    pub fn new(points: &[(f64, f64)]) -> Result<Self> {
        let invalid = |reason: String| Err(Error::InvalidCurve { reason });
        if points.len() < 2 {
            return invalid(format!("needs at least 2 points, has {}", points.len()));
        }
        if points.len() > MAX_CURVE_POINTS {
            return invalid(format!(
                "has {} points, at most {MAX_CURVE_POINTS} are allowed",
                points.len()
            ));
        }
        if points[0].0 != 0.0 {
            return invalid(format!(
                "first point must be at t = 0 s, is at {} s",
                Num(points[0].0)
            ));
        }
        for (i, &(t, f)) in points.iter().enumerate() {
            if !t.is_finite() || !f.is_finite() {
                return invalid(format!("point {i} is not finite: ({}, {})", Num(t), Num(f)));
            }
            if f < 0.0 {
                return invalid(format!("point {i} has negative thrust {} N", Num(f)));
            }
            if i > 0 && t < points[i - 1].0 {
                return invalid(format!(
                    "time decreases at point {i}: {} s after {} s",
                    Num(t),
                    Num(points[i - 1].0)
                ));
            }
        }
        let time_s: Vec<f64> = points.iter().map(|p| p.0).collect();
        let thrust_n: Vec<f64> = points.iter().map(|p| p.1).collect();
        let mut impulse_ns = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        impulse_ns.push(0.0);
        for w in points.windows(2) {
            acc += 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0);
            impulse_ns.push(acc);
        }
        let burn = time_s[time_s.len() - 1];
        if burn <= 0.0 {
            return invalid("burn time (last point) must be > 0 s".to_owned());
        }
        if acc <= 0.0 {
            return invalid("total impulse must be > 0 N s".to_owned());
        }
        Ok(Self {
            time_s,
            thrust_n,
            impulse_ns,
        })
    }

    /// Times of the points, s (non-decreasing, first 0).
    #[must_use]
    pub fn times_s(&self) -> &[f64] {
        &self.time_s
    }

    /// Thrust at the points, N.
    #[must_use]
    pub fn thrusts_n(&self) -> &[f64] {
        &self.thrust_n
    }

    /// Cumulative impulse at the points, N s.
    #[must_use]
    pub fn cumulative_impulse_ns(&self) -> &[f64] {
        &self.impulse_ns
    }

    /// Total impulse `I_tot`, N s.
    #[must_use]
    pub fn total_impulse_ns(&self) -> f64 {
        self.impulse_ns[self.impulse_ns.len() - 1]
    }

    /// Burn time `t_B` (the last point), s.
    #[must_use]
    pub fn burn_time_s(&self) -> f64 {
        self.time_s[self.time_s.len() - 1]
    }

    /// Average thrust `F_avg = I_tot / t_B`, N.
    #[must_use]
    pub fn average_thrust_n(&self) -> f64 {
        self.total_impulse_ns() / self.burn_time_s()
    }

    /// Peak thrust, N.
    #[must_use]
    pub fn peak_thrust_n(&self) -> f64 {
        self.thrust_n.iter().copied().fold(0.0, f64::max)
    }

    /// Impulse class from the total impulse (A = 1.25..2.5 N s, doubling per letter).
    #[must_use]
    pub fn impulse_class(&self) -> ImpulseClass {
        ImpulseClass::from_impulse_ns(self.total_impulse_ns())
    }

    /// Index `i` of the segment `[t_i, t_{i+1}]` holding `t` (the last one of equal times, so the
    /// curve is right-continuous at vertical steps).
    fn segment(&self, t: f64) -> usize {
        let n = self.time_s.len();
        let after = self.time_s.partition_point(|&ti| ti <= t);
        after.clamp(1, n - 1) - 1
    }

    /// Thrust `F(t)`, N; zero before 0 and after `t_B`.
    #[must_use]
    pub fn thrust_at(&self, t: f64) -> f64 {
        if !(0.0..=self.burn_time_s()).contains(&t) {
            return 0.0;
        }
        let i = self.segment(t);
        let (t0, t1) = (self.time_s[i], self.time_s[i + 1]);
        let (f0, f1) = (self.thrust_n[i], self.thrust_n[i + 1]);
        if t1 > t0 {
            f0 + (f1 - f0) * (t - t0) / (t1 - t0)
        } else {
            f1
        }
    }

    /// Delivered impulse `I(t)`, the integral of the curve from 0 to `t`, N s.
    #[must_use]
    pub fn impulse_at(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        if t >= self.burn_time_s() {
            return self.total_impulse_ns();
        }
        let i = self.segment(t);
        let (t0, t1) = (self.time_s[i], self.time_s[i + 1]);
        let (f0, f1) = (self.thrust_n[i], self.thrust_n[i + 1]);
        let dt = t - t0;
        let slope = if t1 > t0 { (f1 - f0) / (t1 - t0) } else { 0.0 };
        self.impulse_ns[i] + f0 * dt + 0.5 * slope * dt * dt
    }
}

/// Motor impulse class: `1/8A`, `1/4A`, `1/2A`, `A`, `B`, ... `Z`.
///
/// Stored as the exponent `k` of the upper bound `2.5 * 2^k` N s: `A` is 0, `B` 1, `1/2A` -1.
/// Class `A` covers (1.25, 2.5] N s; `1/8A` covers everything up to 0.3125 N s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct ImpulseClass(i8);

impl ImpulseClass {
    const MIN: i8 = -3;
    const MAX: i8 = 25;

    /// The class of a total impulse in N s (impulses above `Z` are clamped to `Z`).
    #[must_use]
    pub fn from_impulse_ns(impulse_ns: f64) -> Self {
        let mut k = Self::MIN;
        while k < Self::MAX && impulse_ns > Self(k).upper_ns() {
            k += 1;
        }
        Self(k)
    }

    /// Upper bound of the class (inclusive), N s.
    #[must_use]
    pub fn upper_ns(self) -> f64 {
        2.5 * 2f64.powi(i32::from(self.0))
    }

    /// Lower bound of the class (exclusive), N s; 0 for `1/8A`.
    #[must_use]
    pub fn lower_ns(self) -> f64 {
        if self.0 == Self::MIN {
            0.0
        } else {
            0.5 * self.upper_ns()
        }
    }

    /// Whether `impulse_ns` lies in this class.
    #[must_use]
    pub fn contains(self, impulse_ns: f64) -> bool {
        impulse_ns > self.lower_ns() && impulse_ns <= self.upper_ns()
    }

    /// How far `impulse_ns` lies outside the class, as a fraction of the nearest bound
    /// (0 inside).
    #[must_use]
    pub fn excess_fraction(self, impulse_ns: f64) -> f64 {
        if impulse_ns > self.upper_ns() {
            impulse_ns / self.upper_ns() - 1.0
        } else if impulse_ns <= self.lower_ns() {
            1.0 - impulse_ns / self.lower_ns()
        } else {
            0.0
        }
    }
}

impl std::fmt::Display for ImpulseClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            -3 => f.write_str("1/8A"),
            -2 => f.write_str("1/4A"),
            -1 => f.write_str("1/2A"),
            k => {
                let letter = char::from(b'A' + u8::try_from(k).unwrap_or(0));
                write!(f, "{letter}")
            }
        }
    }
}

impl std::str::FromStr for ImpulseClass {
    type Err = Error;

    /// Parses `A`..`Z` (either case) and `1/2A`, `1/4A`, `1/8A`.
    fn from_str(s: &str) -> Result<Self> {
        let s = s.trim();
        let k = match s.to_ascii_uppercase().as_str() {
            "1/8A" => -3,
            "1/4A" => -2,
            "1/2A" => -1,
            one if one.len() == 1 && one.as_bytes()[0].is_ascii_uppercase() => {
                i8::try_from(one.as_bytes()[0] - b'A').unwrap_or(0)
            }
            _ => {
                return Err(Error::InvalidCurve {
                    reason: format!("`{s}` is not an impulse class (A..Z, 1/2A, 1/4A, 1/8A)"),
                });
            }
        };
        Ok(Self(k))
    }
}

impl From<ImpulseClass> for String {
    fn from(c: ImpulseClass) -> Self {
        c.to_string()
    }
}

impl TryFrom<String> for ImpulseClass {
    type Error = Error;
    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

/// The ejection delays a motor is sold with, counted from burnout.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Delays {
    /// Available delays, s, ascending, without duplicates. A `0` delay (ejection at burnout, as
    /// on booster motors) is kept when it was listed as part of a list of delays.
    pub seconds: Vec<f64>,
    /// Whether the motor is (also) available plugged, i.e. without ejection charge.
    pub plugged: bool,
}

impl Delays {
    /// The delays as a short list, for tables: `4,6,8,P` (`P`: also sold plugged), `P` for
    /// plugged only, `-` when none is known. Seconds are printed shortest (`4`, `6.5`). The one
    /// list formatter of the command line, the bindings and the PDF (test `delay_texts`).
    #[must_use]
    pub fn list(&self) -> String {
        let mut parts: Vec<String> = self.seconds.iter().map(|s| format!("{s}")).collect();
        if self.plugged {
            parts.push("P".to_owned());
        }
        if parts.is_empty() {
            "-".to_owned()
        } else {
            parts.join(",")
        }
    }

    /// The delays in words: `4, 6, 8 s`, `4, 6, 8 s, or plugged`, `plugged` (no ejection
    /// charge) or `none listed` (test `delay_texts`).
    #[must_use]
    pub fn text(&self) -> String {
        let seconds: Vec<String> = self.seconds.iter().map(|s| format!("{s}")).collect();
        match (seconds.is_empty(), self.plugged) {
            (true, true) => "plugged".to_owned(),
            (true, false) => "none listed".to_owned(),
            (false, plugged) => format!(
                "{} s{}",
                seconds.join(", "),
                if plugged { ", or plugged" } else { "" }
            ),
        }
    }

    /// The sold delay nearest to `ideal_s` (ties go to the shorter delay), if any is sold.
    #[must_use]
    pub fn nearest(&self, ideal_s: f64) -> Option<f64> {
        self.seconds
            .iter()
            .copied()
            .fold(None, |best: Option<f64>, d| match best {
                Some(b) if (b - ideal_s).abs() <= (d - ideal_s).abs() => Some(b),
                _ => Some(d),
            })
    }
}

/// Propellant mass remaining over time, kg (RockSim files carry it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassCurve {
    /// Times, s, non-decreasing.
    pub time_s: Vec<f64>,
    /// Propellant remaining at those times, kg.
    pub propellant_kg: Vec<f64>,
}

/// A rocket motor: what the flight engine needs to know about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motor {
    /// Designation, e.g. `J350W`.
    pub designation: String,
    /// Manufacturer name, e.g. `AeroTech`.
    pub manufacturer: String,
    /// Motor diameter, m.
    pub diameter_m: f64,
    /// Motor length, m.
    pub length_m: f64,
    /// Propellant mass `m_p`, kg.
    pub propellant_mass_kg: f64,
    /// Loaded motor mass (case plus propellant), kg.
    pub loaded_mass_kg: f64,
    /// Delays the motor is sold with.
    pub delays: Delays,
    /// The thrust curve.
    pub curve: ThrustCurve,
    /// Propellant mass over time, when the data file has one.
    pub mass_curve: Option<MassCurve>,
}

impl Motor {
    /// The same motor with every thrust of its curve multiplied by `factor` (total impulse and
    /// average thrust scale with it; burn time, masses and delays are kept): the impulse
    /// variation of the guide's Monte Carlo and the thrust scale of a calibration fit.
    ///
    /// # Errors
    /// [`Error::InvalidCurve`] when the scaled curve is not a valid curve (a `factor` that is
    /// not finite and `> 0`).
    pub fn with_thrust_scaled(&self, factor: f64) -> Result<Self> {
        let points: Vec<(f64, f64)> = self
            .curve
            .times_s()
            .iter()
            .zip(self.curve.thrusts_n())
            .map(|(&t, &f)| (t, f * factor))
            .collect();
        Ok(Self {
            curve: ThrustCurve::new(&points)?,
            ..self.clone()
        })
    }

    /// Checks the scalar fields (the curve is valid by construction).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the field: diameter and loaded mass must be finite and
    /// `> 0`, propellant mass finite, `>= 0` and not above the loaded mass.
    pub fn validate(&self) -> Result<()> {
        require_positive("motor diameter", self.diameter_m, "finite and > 0 m")?;
        require_non_negative("motor length", self.length_m, "finite and >= 0 m")?;
        require_positive(
            "motor loaded mass",
            self.loaded_mass_kg,
            "finite and > 0 kg",
        )?;
        require_non_negative(
            "propellant mass",
            self.propellant_mass_kg,
            "finite and >= 0 kg",
        )?;
        if self.propellant_mass_kg > self.loaded_mass_kg {
            return Err(Error::OutOfRange {
                name: "propellant mass",
                value: self.propellant_mass_kg,
                allowed: "not above the loaded motor mass",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_curves_are_refused() {
        // A valid curve (a flat 10 N burn) of MAX_CURVE_POINTS points is accepted; one more
        // point is refused by count.
        let curve =
            |n: usize| -> Vec<(f64, f64)> { (0..n).map(|i| (i as f64 * 1e-3, 10.0)).collect() };
        assert!(ThrustCurve::new(&curve(MAX_CURVE_POINTS)).is_ok());
        let e = ThrustCurve::new(&curve(MAX_CURVE_POINTS + 1)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid thrust curve: has 10001 points, at most 10000 are allowed"
        );
    }

    fn triangle() -> ThrustCurve {
        // 0 -> 10 N at 1 s -> 0 at 3 s: impulse 5 + 10 = 15 N s.
        ThrustCurve::new(&[(0.0, 0.0), (1.0, 10.0), (3.0, 0.0)]).unwrap()
    }

    #[test]
    fn derived_values_of_a_triangle() {
        let c = triangle();
        assert_eq!(c.total_impulse_ns(), 15.0);
        assert_eq!(c.burn_time_s(), 3.0);
        assert_eq!(c.average_thrust_n(), 5.0);
        assert_eq!(c.peak_thrust_n(), 10.0);
        assert_eq!(c.impulse_class().to_string(), "D"); // (10, 20]
    }

    #[test]
    fn thrust_and_impulse_between_points() {
        let c = triangle();
        assert_eq!(c.thrust_at(0.5), 5.0);
        assert_eq!(c.thrust_at(2.0), 5.0);
        assert_eq!(c.thrust_at(3.5), 0.0);
        // Closed form: I(t) = 5 t^2 on the first segment; I(2) = 5 + (10 + 5)/2.
        assert!((c.impulse_at(0.5) - 1.25).abs() < 1e-15);
        assert!((c.impulse_at(2.0) - 12.5).abs() < 1e-15);
        assert_eq!(c.impulse_at(10.0), 15.0);
    }

    #[test]
    fn vertical_step_is_right_continuous() {
        let c = ThrustCurve::new(&[(0.0, 0.0), (0.0, 20.0), (1.0, 20.0), (1.0, 0.0)]).unwrap();
        assert_eq!(c.thrust_at(0.0), 20.0);
        assert_eq!(c.total_impulse_ns(), 20.0);
    }

    #[test]
    fn rejects_bad_curves() {
        assert!(ThrustCurve::new(&[(0.0, 1.0)]).is_err());
        assert!(ThrustCurve::new(&[(0.1, 1.0), (1.0, 0.0)]).is_err());
        assert!(ThrustCurve::new(&[(0.0, 1.0), (1.0, -1.0)]).is_err());
        assert!(ThrustCurve::new(&[(0.0, 1.0), (2.0, 1.0), (1.0, 0.0)]).is_err());
        assert!(ThrustCurve::new(&[(0.0, 0.0), (1.0, 0.0)]).is_err());
        assert!(ThrustCurve::new(&[(0.0, f64::NAN), (1.0, 0.0)]).is_err());
    }

    #[test]
    fn impulse_class_bounds() {
        let class = |i: f64| ImpulseClass::from_impulse_ns(i).to_string();
        assert_eq!(class(0.3), "1/8A");
        assert_eq!(class(0.3125), "1/8A");
        assert_eq!(class(0.4), "1/4A");
        assert_eq!(class(1.0), "1/2A");
        assert_eq!(class(2.5), "A");
        assert_eq!(class(2.51), "B");
        assert_eq!(class(640.0), "I");
        assert_eq!(class(640.1), "J");
        assert_eq!(class(40_960.0), "O");
        assert_eq!(class(41_125.0), "P");
        for s in ["1/8A", "1/4A", "1/2A", "A", "J", "O", "Z"] {
            assert_eq!(s.parse::<ImpulseClass>().unwrap().to_string(), s);
        }
        assert!("AA".parse::<ImpulseClass>().is_err());
        let j: ImpulseClass = "j".parse().unwrap();
        assert!(j.contains(700.0) && !j.contains(640.0));
        assert!((j.excess_fraction(1408.0) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn nearest_delay() {
        let d = Delays {
            seconds: vec![6.0, 10.0, 14.0],
            plugged: false,
        };
        assert_eq!(d.nearest(7.9), Some(6.0));
        assert_eq!(d.nearest(8.0), Some(6.0));
        assert_eq!(d.nearest(8.1), Some(10.0));
        assert_eq!(d.nearest(30.0), Some(14.0));
        assert_eq!(Delays::default().nearest(3.0), None);
    }

    #[test]
    fn delay_texts() {
        let d = |seconds: &[f64], plugged| Delays {
            seconds: seconds.to_vec(),
            plugged,
        };
        assert_eq!(d(&[4.0, 6.5, 8.0], true).list(), "4,6.5,8,P");
        assert_eq!(d(&[4.0, 6.5, 8.0], true).text(), "4, 6.5, 8 s, or plugged");
        assert_eq!(d(&[0.0, 10.0], false).list(), "0,10");
        assert_eq!(d(&[0.0, 10.0], false).text(), "0, 10 s");
        assert_eq!(d(&[], true).list(), "P");
        assert_eq!(d(&[], true).text(), "plugged");
        assert_eq!(d(&[], false).list(), "-");
        assert_eq!(d(&[], false).text(), "none listed");
    }
}
