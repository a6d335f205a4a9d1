//! Nomograms: the apogee and apex-time surfaces of one motor over liftoff mass and `K`, their
//! level lines as Bézier splines, the delay lines and the best-mass curves (`physics.md` §5–6).
//!
//! The chart plane is liftoff mass `m` (linear axis) by the site drag parameter
//! `K = rho(site) A c_w` (logarithmic axis by default: the default range spans a factor of about
//! 50). Everything is computed on the current rayon thread pool; every value depends only on
//! its own inputs, so results are bit-identical with any number of threads.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::axis::{Axis, Scale};
use crate::contour::{GridValues, MAX_SUPPORT_POINTS, TraceOptions, trace_level_batched};
use crate::error::{Error, Result};
use crate::flight::{Apex, FlightModel, FlightStatus, LIGHTEST_CHART_ROCKET, drag_parameter_kg_m};
use crate::levels::round_levels;
use crate::motor::Motor;
use crate::stop;

/// Grid rows (`K` values) integrated in lockstep by [`surfaces`].
const LANES: usize = crate::flight::BATCH_LANES;

/// Flag bit: liftoff thrust-to-weight below 5 (the usual safety minimum).
pub const FLAG_LOW_THRUST_TO_WEIGHT: u8 = 1;
/// Flag bit: maximum Mach number above 0.8 (constant `c_w` stops being credible).
pub const FLAG_HIGH_MACH: u8 = 2;
/// Flag bit: the rocket does not lift off (or sinks back before burnout); values are 0.
pub const FLAG_NO_LIFTOFF: u8 = 4;

pub use crate::flight::{MAX_CREDIBLE_MACH, MIN_THRUST_TO_WEIGHT};

/// What to compute for a nomogram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct NomogramOptions {
    /// Grid points along the mass axis.
    pub mass_points: usize,
    /// Grid points along the `K` axis.
    pub k_points: usize,
    /// Liftoff-mass range, kg; `None`: [`default_ranges`].
    pub mass_range_kg: Option<(f64, f64)>,
    /// `K` range, kg/m; `None`: [`default_ranges`].
    pub k_range_kg_m: Option<(f64, f64)>,
    /// Scale of the `K` axis.
    pub k_scale: Scale,
    /// At most this many round-valued lines per quantity.
    pub max_lines: usize,
    /// Apogee lines the caller asks for on top of the round ones (e.g. a waiver ceiling), m.
    pub extra_apogee_m: Vec<f64>,
    /// Apex-time lines the caller asks for, s.
    pub extra_apex_time_s: Vec<f64>,
    /// Half width of the delay bands, s.
    pub delay_tolerance_s: f64,
    /// Equally spaced support points per line piece to start from; the fit inserts more where
    /// a segment's midpoint misses the level by more than 1e-4.
    pub support_points: usize,
}

impl Default for NomogramOptions {
    fn default() -> Self {
        Self {
            mass_points: DEFAULT_GRID_POINTS,
            k_points: DEFAULT_GRID_POINTS,
            mass_range_kg: None,
            k_range_kg_m: None,
            k_scale: Scale::Log,
            max_lines: 15,
            extra_apogee_m: Vec::new(),
            extra_apex_time_s: Vec::new(),
            delay_tolerance_s: crate::guide::DELAY_TOLERANCE_S,
            // Every line of the real catalogue passes its 1e-4 midpoint check from 20 (points
            // inserted where it misses take care of sharp bends): tests/it/nomogram.rs.
            support_points: 20,
        }
    }
}

/// Grid points per axis of a nomogram by default. The grid seeds the tracer, whose lines are
/// refined on the true surface, and carries the web page's readout, interpolated between its
/// nodes within `rocketgram.site.INTERPOLATION_BOUND` (0.5 % apogee, 0.05 s apex time) over
/// every AeroTech motor (`benches/site_interpolation.py`; asserted by
/// `test_site_browser.py::test_readout_within_stated_error`). Coarser grids meet that bound
/// too (48: 0.20 %, 0.024 s) but seed the flat arches of levels near a chart's highest value
/// less well (`benches/README.md`).
pub const DEFAULT_GRID_POINTS: usize = 64;

/// Grid points per axis a nomogram may have.
pub const GRID_POINTS: std::ops::RangeInclusive<usize> = 2..=1024;

/// Round-valued lines per quantity a nomogram may ask for (`max_lines`): more than 100 lines
/// cannot be told apart on a chart (0: only the extra lines).
pub const LINES: std::ops::RangeInclusive<usize> = 0..=100;

/// Most extra lines per quantity (`extra_apogee_m`, `extra_apex_time_s`).
pub const MAX_EXTRA_LINES: usize = 100;

/// `Err(OutOfRange)` unless `value` is finite and `> 0`.
fn positive(name: &'static str, value: f64, allowed: &'static str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            value,
            allowed,
        })
    }
}

/// `Err(OutOfRange)` unless `range` is finite with `lowest <= min < max` (`lowest` excluded
/// when `strict`).
fn check_range(
    name: &'static str,
    (min, max): (f64, f64),
    strict: bool,
    allowed: &'static str,
) -> Result<()> {
    let low_ok = if strict { min > 0.0 } else { min >= 0.0 };
    let bad = if !(min.is_finite() && low_ok) {
        Some(min)
    } else if !(max.is_finite() && max > min) {
        Some(max)
    } else {
        None
    };
    bad.map_or(Ok(()), |value| {
        Err(Error::OutOfRange {
            name,
            value,
            allowed,
        })
    })
}

impl NomogramOptions {
    /// Checks every option against its allowed range: grid points in [`GRID_POINTS`] on both
    /// axes; a mass range finite with `0 < min < max`; a `K` range finite with
    /// `0 <= min < max` (`0 < min` on a log scale); a delay tolerance finite and `> 0`;
    /// `max_lines` in [`LINES`]; at most [`MAX_EXTRA_LINES`] extra lines per quantity, each
    /// finite and `> 0`; 2 to [`MAX_SUPPORT_POINTS`] support points. [`nomogram`] and [`axes`] call it;
    /// tested by `options_are_validated` below.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the option, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        for (name, points) in [
            ("mass grid points", self.mass_points),
            ("K grid points", self.k_points),
        ] {
            if !GRID_POINTS.contains(&points) {
                return Err(Error::OutOfRange {
                    name,
                    value: points as f64,
                    allowed: "2 to 1024 points",
                });
            }
        }
        if let Some(range) = self.mass_range_kg {
            check_range("mass range", range, true, "finite, 0 < min < max kg")?;
        }
        if let Some(range) = self.k_range_kg_m {
            let (strict, allowed) = match self.k_scale {
                Scale::Log => (true, "finite, 0 < min < max kg/m on a log scale"),
                Scale::Linear => (false, "finite, 0 <= min < max kg/m"),
            };
            check_range("K range", range, strict, allowed)?;
        }
        positive(
            "delay tolerance",
            self.delay_tolerance_s,
            "finite and > 0 s",
        )?;
        if !LINES.contains(&self.max_lines) {
            return Err(Error::OutOfRange {
                name: "max lines",
                value: self.max_lines as f64,
                allowed: "0 to 100 lines per quantity",
            });
        }
        for (name, count) in [
            ("extra apogee lines", self.extra_apogee_m.len()),
            ("extra apex-time lines", self.extra_apex_time_s.len()),
        ] {
            if count > MAX_EXTRA_LINES {
                return Err(Error::OutOfRange {
                    name,
                    value: count as f64,
                    allowed: "at most 100 lines",
                });
            }
        }
        for &m in &self.extra_apogee_m {
            positive("extra apogee line", m, "finite and > 0 m")?;
        }
        for &t in &self.extra_apex_time_s {
            positive("extra apex-time line", t, "finite and > 0 s")?;
        }
        if !(2..=MAX_SUPPORT_POINTS).contains(&self.support_points) {
            return Err(Error::OutOfRange {
                name: "support points",
                value: self.support_points as f64,
                allowed: "2 to 640 per line piece",
            });
        }
        Ok(())
    }
}

/// The chart axes of a motor's nomogram: liftoff mass (linear) and `K` (on
/// `options.k_scale`), over the options' ranges or else [`default_ranges`], with the options'
/// grid points. The one construction of the axes, used by [`nomogram`] and by callers that
/// want the surfaces alone ([`surfaces`]).
///
/// # Errors
/// [`NomogramOptions::validate`]'s errors.
pub fn axes(motor: &Motor, model: &FlightModel, options: &NomogramOptions) -> Result<(Axis, Axis)> {
    options.validate()?;
    let (default_mass, default_k) = default_ranges(motor, model);
    let (m_lo, m_hi) = options.mass_range_kg.unwrap_or(default_mass);
    let (k_lo, k_hi) = options.k_range_kg_m.unwrap_or(default_k);
    let mass = Axis::new(
        "liftoff mass",
        m_lo,
        m_hi,
        options.mass_points,
        Scale::Linear,
    )?;
    let k = Axis::new("K", k_lo, k_hi, options.k_points, options.k_scale)?;
    Ok((mass, k))
}

/// The default chart ranges for a motor (`physics.md` §5, with a cap on the mass).
///
/// Mass: from 1.2 times the loaded motor mass (a rocket is a little more than its motor) to the
/// mass at liftoff thrust-to-weight `F_avg / (m g0) = 3` — but no heavier than the mass the
/// motor's impulse gives 30 m/s (`I_tot / m`, about 45 m of vacuum apogee): beyond that
/// nothing flies. The cap matters for short, hard-hitting motors (an H999N would otherwise get
/// 0.4 to 34 kg with every line squeezed into the first few grid columns); for long burners
/// like the J350W it changes nothing. At least a factor of 2 in mass is kept.
/// `K`: a body of the motor's diameter with `c_w` the low end of [`DEFAULT_CD_RANGE`], up to
/// four times that diameter with its high end, at the site density.
#[must_use]
pub fn default_ranges(motor: &Motor, model: &FlightModel) -> ((f64, f64), (f64, f64)) {
    const MIN_USEFUL_DELTA_V_M_S: f64 = 30.0;
    let m_min = LIGHTEST_CHART_ROCKET * motor.loaded_mass_kg;
    let by_thrust = motor.curve.average_thrust_n() / (3.0 * model.g0_m_s2());
    let by_impulse = motor.curve.total_impulse_ns() / MIN_USEFUL_DELTA_V_M_S;
    let m_max = by_thrust.min(by_impulse).max(2.0 * m_min);
    let rho = model.site_density_kg_m3();
    let k = |diameter_m: f64, cd: f64| drag_parameter_kg_m(rho, diameter_m, cd);
    let d = motor.diameter_m;
    let (cd_low, cd_high) = DEFAULT_CD_RANGE;
    ((m_min, m_max), (k(d, cd_low), k(4.0 * d, cd_high)))
}

/// The drag coefficients the default `K` range spans ([`default_ranges`]): a clean body to a
/// draggy one.
pub const DEFAULT_CD_RANGE: (f64, f64) = (0.3, 1.0);

/// The apogee and apex-time surfaces on a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Surfaces {
    /// Liftoff mass axis, kg.
    pub mass: Axis,
    /// Site drag parameter axis, kg/m.
    pub k: Axis,
    /// `h_S`, m, row-major: `apogee_m[j * mass.points + i]` at mass `i`, `K` `j`.
    pub apogee_m: Vec<f64>,
    /// `t_S`, s (from ignition), same layout.
    pub apex_time_s: Vec<f64>,
    /// `t_S - t_B`, the ideal ejection delay, s, same layout.
    pub coast_time_s: Vec<f64>,
    /// `FLAG_*` bits per grid point, same layout.
    pub flags: Vec<u8>,
    /// Largest Mach number of the flight, same layout (0 where the rocket does not fly).
    /// Files of schema version 1 lack it: empty then.
    #[serde(default)]
    pub max_mach: Vec<f64>,
}

fn flags_of(apex: &Apex) -> u8 {
    let mut flags = 0;
    if apex.status != FlightStatus::Apex {
        flags |= FLAG_NO_LIFTOFF;
    }
    if apex.thrust_to_weight < MIN_THRUST_TO_WEIGHT {
        flags |= FLAG_LOW_THRUST_TO_WEIGHT;
    }
    if apex.max_mach > MAX_CREDIBLE_MACH {
        flags |= FLAG_HIGH_MACH;
    }
    flags
}

/// Evaluates `h_S`, `t_S` and `t_S - t_B` over the grid of `mass` by `k`, in parallel.
///
/// # Errors
/// The first (in grid order) error of [`FlightModel::apex`], e.g. a mass below the motor's.
pub fn surfaces(model: &FlightModel, mass: Axis, k: Axis) -> Result<Surfaces> {
    surfaces_until(model, mass, k, &stop::NEVER)
}

/// [`surfaces`], stopping with [`Error::Cancelled`] once `stop` is set: it is checked before
/// each block of [`LANES`] grid rows (a 1024-point row takes well under a second).
///
/// # Errors
/// [`surfaces`]' errors; [`Error::Cancelled`].
pub fn surfaces_until(
    model: &FlightModel,
    mass: Axis,
    k: Axis,
    stop: &AtomicBool,
) -> Result<Surfaces> {
    let masses = mass.values();
    // Blocks of LANES rows (K values) integrated in lockstep, one mass at a time; a last,
    // partial block repeats its last K and drops the copies.
    let rows: Vec<Result<Vec<Apex>>> = (0..k.points.div_ceil(LANES))
        .into_par_iter()
        .flat_map_iter(|b| {
            let j0 = b * LANES;
            let take = LANES.min(k.points - j0);
            if stop::check(stop).is_err() {
                return vec![Err(Error::Cancelled); take].into_iter();
            }
            let ks: [f64; LANES] = std::array::from_fn(|l| k.value((j0 + l).min(k.points - 1)));
            let mut rows: [Vec<Result<Apex>>; LANES] = std::array::from_fn(|_| Vec::new());
            for &m in &masses {
                for (row, apex) in rows.iter_mut().zip(model.apex_lanes(m, ks)) {
                    row.push(apex);
                }
            }
            rows.into_iter()
                .take(take)
                .map(|row| row.into_iter().collect::<Result<Vec<Apex>>>())
                .collect::<Vec<_>>()
                .into_iter()
        })
        .collect();
    let n = mass.points * k.points;
    let mut out = Surfaces {
        mass,
        k,
        apogee_m: Vec::with_capacity(n),
        apex_time_s: Vec::with_capacity(n),
        coast_time_s: Vec::with_capacity(n),
        flags: Vec::with_capacity(n),
        max_mach: Vec::with_capacity(n),
    };
    for row in rows {
        for apex in row? {
            let flies = apex.status == FlightStatus::Apex;
            out.apogee_m.push(if flies { apex.h_s } else { 0.0 });
            out.apex_time_s.push(if flies { apex.t_s } else { 0.0 });
            out.coast_time_s
                .push(if flies { apex.coast_time_s() } else { 0.0 });
            out.flags.push(flags_of(&apex));
            out.max_mach.push(if flies { apex.max_mach } else { 0.0 });
        }
    }
    Ok(out)
}

/// Which surface a level line belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// `h_S`, m.
    Apogee,
    /// `t_S`, s from ignition.
    ApexTime,
    /// `t_S - t_B`, s: the ideal ejection delay.
    CoastTime,
    /// The largest Mach number of the flight.
    MaxMach,
    /// Liftoff thrust-to-weight `F_avg / (m g)`.
    ThrustToWeight,
}

crate::named_enum!(Quantity, "quantity", [
    Apogee => "apogee": "apogee height h_S, m",
    ApexTime => "apex_time": "time to apogee t_S from ignition, s",
    CoastTime => "coast_time": "coast time t_S - t_B (the ideal ejection delay), s",
    MaxMach => "max_mach": "largest Mach number of the flight",
    ThrustToWeight => "thrust_to_weight": "liftoff thrust-to-weight F_avg / (m g)",
]);

impl Quantity {
    /// The SI unit of the quantity's values (`""` for the dimensionless ones).
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Apogee => "m",
            Self::ApexTime | Self::CoastTime => "s",
            Self::MaxMach | Self::ThrustToWeight => "",
        }
    }

    fn of(self, apex: &Apex) -> f64 {
        match self {
            Self::Apogee => apex.h_s,
            Self::ApexTime => apex.t_s,
            Self::CoastTime => apex.coast_time_s(),
            Self::MaxMach => apex.max_mach,
            Self::ThrustToWeight => apex.thrust_to_weight,
        }
    }

    /// The grid of a quantity the surfaces store (thrust-to-weight is not stored: it follows
    /// from the mass alone).
    fn grid(self, s: &Surfaces) -> Option<&[f64]> {
        match self {
            Self::Apogee => Some(&s.apogee_m),
            Self::ApexTime => Some(&s.apex_time_s),
            Self::CoastTime => Some(&s.coast_time_s),
            Self::MaxMach => Some(&s.max_mach),
            Self::ThrustToWeight => None,
        }
    }
}

/// One connected piece of a level line in data coordinates `(m kg, K kg/m)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct LinePiece {
    /// Support points on the surface, `[m, K]`.
    pub support: Vec<[f64; 2]>,
    /// Per segment, the cubic Bézier control points `[B0, B1, B2, B3]`, each `[m, K]`. The
    /// curve is exact in chart coordinates (linear mass axis, `K` axis of [`Surfaces::k`]).
    pub control: Vec<[[f64; 2]; 4]>,
    /// Worst relative deviation of the true surface from the target at segment midpoints.
    pub max_rel_deviation: f64,
    /// Whether the piece closes on itself.
    pub closed: bool,
}

/// A level line `quantity = target`: zero pieces when the target is out of reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct LevelLine {
    /// The surface.
    pub quantity: Quantity,
    /// The level, m or s.
    pub target: f64,
    /// Its pieces.
    pub pieces: Vec<LinePiece>,
}

impl LevelLine {
    /// Worst fidelity over the pieces (0 for a line without pieces).
    #[must_use]
    pub fn max_rel_deviation(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| p.max_rel_deviation)
            .fold(0.0, f64::max)
    }
}

/// A delay the motor is sold with, as a line on the chart with its tolerance band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct DelayLine {
    /// The delay, s after burnout.
    pub delay_s: f64,
    /// Half width of the band, s.
    pub tolerance_s: f64,
    /// `t_S - t_B = delay`: rockets on it eject exactly at the apex.
    pub center: LevelLine,
    /// `t_S - t_B = delay - tolerance`: the charge fires `tolerance` after the apex.
    pub early_edge: LevelLine,
    /// `t_S - t_B = delay + tolerance`: the charge fires `tolerance` before the apex.
    pub late_edge: LevelLine,
}

/// For each `K` of the grid, the liftoff mass that maximises `h_S` (and `t_S`) in the chart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct BestMass {
    /// `K`, kg/m (the grid values where an interior optimum exists).
    pub k_kg_m: Vec<f64>,
    /// The best mass, kg.
    pub mass_kg: Vec<f64>,
    /// The surface value there.
    pub value: Vec<f64>,
}

/// A full nomogram of one motor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Nomogram {
    /// The surfaces on the grid.
    pub surfaces: Surfaces,
    /// Green lines: apogee.
    pub apogee_lines: Vec<LevelLine>,
    /// Red lines: time to apogee.
    pub apex_time_lines: Vec<LevelLine>,
    /// One per delay the motor is sold with.
    pub delay_lines: Vec<DelayLine>,
    /// Best mass for apogee.
    pub best_mass_apogee: BestMass,
    /// Best mass for time to apogee.
    pub best_mass_apex_time: BestMass,
    /// The boundaries of the flagged regions, where they cross the chart: liftoff
    /// thrust-to-weight = [`MIN_THRUST_TO_WEIGHT`] (heavier rockets are below it) and maximum
    /// Mach number = [`MAX_CREDIBLE_MACH`] (lighter, less draggy rockets are above it).
    /// Empty in files of schema version 1.
    #[serde(default)]
    pub limit_lines: Vec<LevelLine>,
    /// The heaviest liftoff mass that lifts off ([`FlightModel::heaviest_liftoff_mass_kg`]),
    /// kg: heavier rockets stay on the pad. `None` in files of schema version 1.
    #[serde(default)]
    pub heaviest_liftoff_mass_kg: Option<f64>,
}

/// Where a best-mass search starts: its plot row `v` and the grid triple `(u, f)` around the
/// row's largest value ([`Chart::best_masses_from`]).
type BestMassStart = (f64, [(f64, f64); 3]);

/// Chart-coordinate evaluation of one quantity.
struct Chart<'a> {
    model: &'a FlightModel,
    mass: Axis,
    k: Axis,
}

impl Chart<'_> {
    /// The rocket `(m, K)` at plot point `(u, v)`, clamped to the chart.
    fn rocket_at(&self, u: f64, v: f64) -> (f64, f64) {
        (
            self.mass.from_plot(u.clamp(0.0, 1.0)),
            self.k.from_plot(v.clamp(0.0, 1.0)),
        )
    }

    /// The apex of a flight that reaches one (`None` for an error or a rocket that does not
    /// fly).
    fn flying(apex: Result<Apex>) -> Option<Apex> {
        apex.ok().filter(|a| a.status == FlightStatus::Apex)
    }

    fn apex_at(&self, u: f64, v: f64) -> Option<Apex> {
        let (m, k) = self.rocket_at(u, v);
        Self::flying(self.model.apex(m, k))
    }

    /// `quantity` at plot point `(u, v)` on the true surface (`None` where the rocket does not
    /// fly; thrust-to-weight is defined everywhere and needs no flight).
    fn value_at(&self, quantity: Quantity, u: f64, v: f64) -> Option<f64> {
        match quantity {
            Quantity::ThrustToWeight => {
                let m = self.mass.from_plot(u.clamp(0.0, 1.0));
                Some(self.model.thrust_to_weight(m))
            }
            _ => self.apex_at(u, v).map(|a| quantity.of(&a)),
        }
    }

    /// [`Self::value_at`] at each of `points`, flown in lockstep lanes
    /// ([`FlightModel::apexes_in_lanes`], bit-identical to single flights).
    fn values_at(&self, quantity: Quantity, points: &[[f64; 2]]) -> Vec<Option<f64>> {
        if quantity == Quantity::ThrustToWeight {
            return points
                .iter()
                .map(|p| self.value_at(quantity, p[0], p[1]))
                .collect();
        }
        let (masses, ks): (Vec<f64>, Vec<f64>) =
            points.iter().map(|p| self.rocket_at(p[0], p[1])).unzip();
        self.model
            .apexes_in_lanes(&masses, &ks)
            .into_iter()
            .map(|r| Self::flying(r).map(|a| quantity.of(&a)))
            .collect()
    }

    /// The grid values of `quantity` for the tracer: NaN where the rocket does not fly (those
    /// points are not part of any level line of a flight quantity).
    fn grid_values(&self, surfaces: &Surfaces, quantity: Quantity) -> Vec<f64> {
        let Some(stored) = quantity.grid(surfaces) else {
            let nx = self.mass.points;
            return (0..nx * self.k.points)
                .map(|n| self.model.thrust_to_weight(self.mass.value(n % nx)))
                .collect();
        };
        stored
            .iter()
            .zip(&surfaces.flags)
            .map(|(&v, &f)| {
                if f & FLAG_NO_LIFTOFF == 0 {
                    v
                } else {
                    f64::NAN
                }
            })
            .collect()
    }

    /// The level line `quantity = target` on the true surface, traced from the grid of
    /// `surfaces`. A target `<= 0` (a coast time before burnout) is never reached: no pieces,
    /// not a wrong line.
    fn line(
        &self,
        surfaces: &Surfaces,
        quantity: Quantity,
        target: f64,
        trace: &TraceOptions,
    ) -> Result<LevelLine> {
        if target <= 0.0 {
            return Ok(LevelLine {
                quantity,
                target,
                pieces: Vec::new(),
            });
        }
        let values = self.grid_values(surfaces, quantity);
        let grid = GridValues {
            nx: self.mass.points,
            ny: self.k.points,
            values: &values,
        };
        let f = |u: f64, v: f64| self.value_at(quantity, u, v);
        let many = |points: &[[f64; 2]]| self.values_at(quantity, points);
        let pieces = trace_level_batched(&f, &many, &grid, target, trace)?
            .into_iter()
            .map(|p| {
                let to_data = |q: [f64; 2]| [self.mass.from_plot(q[0]), self.k.from_plot(q[1])];
                LinePiece {
                    support: p.support.iter().map(|&q| to_data(q)).collect(),
                    control: p.segments.iter().map(|s| s.points.map(to_data)).collect(),
                    max_rel_deviation: p.max_rel_deviation,
                    closed: p.closed,
                }
            })
            .collect();
        Ok(LevelLine {
            quantity,
            target,
            pieces,
        })
    }

    /// The mass maximising `quantity` at plot row `v`, for each of `rows` `(v, triple)`, by
    /// successive parabolic interpolation from a grid triple `(u, f)` with the largest value in
    /// the middle (the grid values are the true surface, so the first parabola costs nothing);
    /// a golden-section step replaces a vertex that falls outside the bracket. The rows iterate
    /// in lockstep, each iteration's new points flown together ([`Self::values_at`]); each
    /// row's search is the one it would be alone. Returns `(mass, value)` per row, `None` where
    /// a trial point does not fly.
    fn best_masses_from(
        &self,
        quantity: Quantity,
        rows: &[BestMassStart],
    ) -> Vec<Option<(f64, f64)>> {
        // The maximum is flat: 1e-7 of the mass axis is far below what a chart can show.
        const TOL: f64 = 1e-7;
        let mut brackets: Vec<[(f64, f64); 3]> = rows.iter().map(|r| r.1).collect();
        // `None` while a row's search runs.
        let mut found: Vec<Option<Option<(f64, f64)>>> = vec![None; rows.len()];
        for _ in 0..60 {
            let mut trials: Vec<(usize, f64)> = Vec::with_capacity(rows.len());
            for (r, bracket) in brackets.iter().enumerate() {
                if found[r].is_some() {
                    continue;
                }
                let [(a, fa), (b, fb), (c, fc)] = *bracket;
                let (p, q) = ((b - a) * (fb - fc), (b - c) * (fb - fa));
                let vertex = b - 0.5 * ((b - a) * p - (b - c) * q) / (p - q);
                if (vertex - b).abs() <= TOL || c - a <= TOL {
                    found[r] = Some(Some((self.mass.from_plot(b), fb)));
                    continue;
                }
                let x = if vertex.is_finite()
                    && vertex > a
                    && vertex < c
                    && (vertex - b).abs() > 0.5 * TOL
                {
                    vertex
                } else if b - a > c - b {
                    b - 0.381_966 * (b - a)
                } else {
                    b + 0.381_966 * (c - b)
                };
                trials.push((r, x));
            }
            if trials.is_empty() {
                break;
            }
            let points: Vec<[f64; 2]> = trials.iter().map(|&(r, x)| [x, rows[r].0]).collect();
            for ((r, x), fx) in trials.into_iter().zip(self.values_at(quantity, &points)) {
                let Some(fx) = fx else {
                    found[r] = Some(None);
                    continue;
                };
                let [(mut a, mut fa), (mut b, mut fb), (mut c, mut fc)] = brackets[r];
                if fx > fb {
                    if x < b {
                        (c, fc) = (b, fb);
                    } else {
                        (a, fa) = (b, fb);
                    }
                    (b, fb) = (x, fx);
                } else if x < b {
                    (a, fa) = (x, fx);
                } else {
                    (c, fc) = (x, fx);
                }
                brackets[r] = [(a, fa), (b, fb), (c, fc)];
            }
        }
        found
            .into_iter()
            .zip(&brackets)
            .map(|(f, &[_, (b, fb), _])| f.unwrap_or(Some((self.mass.from_plot(b), fb))))
            .collect()
    }

    fn best_mass(&self, surfaces: &Surfaces, quantity: Quantity) -> BestMass {
        let nx = self.mass.points;
        let mut out = BestMass {
            k_kg_m: Vec::new(),
            mass_kg: Vec::new(),
            value: Vec::new(),
        };
        let Some(grid) = quantity.grid(surfaces) else {
            return out;
        };
        // The rows with an interior maximum (only that is an optimum inside the chart): `K`
        // and the search's start.
        let starts: Vec<(f64, BestMassStart)> = (0..self.k.points)
            .filter_map(|j| {
                let row = &grid[j * nx..(j + 1) * nx];
                let flags = &surfaces.flags[j * nx..(j + 1) * nx];
                let best = (0..nx)
                    .filter(|&i| flags[i] & FLAG_NO_LIFTOFF == 0)
                    .max_by(|&a, &b| row[a].total_cmp(&row[b]))?;
                if best == 0 || best + 1 == nx {
                    return None;
                }
                let step = 1.0 / (nx - 1) as f64;
                let u = best as f64 * step;
                let v = j as f64 / (self.k.points - 1) as f64;
                let triple = [
                    (u - step, row[best - 1]),
                    (u, row[best]),
                    (u + step, row[best + 1]),
                ];
                Some((self.k.value(j), (v, triple)))
            })
            .collect();
        let searches: Vec<BestMassStart> = starts.iter().map(|s| s.1).collect();
        let found: Vec<Option<(f64, f64)>> = searches
            .par_chunks(LANES)
            .flat_map_iter(|rows| self.best_masses_from(quantity, rows))
            .collect();
        for ((k, _), best) in starts.iter().zip(found) {
            if let Some((m, v)) = best {
                out.k_kg_m.push(*k);
                out.mass_kg.push(m);
                out.value.push(v);
            }
        }
        out
    }
}

/// One level line `quantity = target` of `model` over the chart of `surfaces` (its axes and
/// grid), traced and refined on the true surface as the nomogram's lines are: the same
/// tracer and Bézier output ([`LevelLine`]) for a caller that wants one line, e.g. a waiver
/// ceiling ([`crate::ceiling`]). No pieces when the target is out of the chart's reach or
/// `<= 0`.
///
/// # Errors
/// [`Error::InvalidSpline`] if a spline cannot be fitted (the tracer's only error).
pub fn level_line(
    model: &FlightModel,
    surfaces: &Surfaces,
    quantity: Quantity,
    target: f64,
    trace: &TraceOptions,
) -> Result<LevelLine> {
    let chart = Chart {
        model,
        mass: surfaces.mass,
        k: surfaces.k,
    };
    chart.line(surfaces, quantity, target, trace)
}

/// The delay line of `delay_s` with its band `± tolerance_s` over the chart of `surfaces`: the
/// coast-time lines `t_S - t_B = delay`, `delay - tolerance` and `delay + tolerance`, as the
/// nomogram draws every sold delay. Rockets between the two edges eject within the tolerance
/// of the apex.
///
/// # Errors
/// As [`level_line`].
pub fn delay_line(
    model: &FlightModel,
    surfaces: &Surfaces,
    delay_s: f64,
    tolerance_s: f64,
    trace: &TraceOptions,
) -> Result<DelayLine> {
    let line = |t: f64| level_line(model, surfaces, Quantity::CoastTime, t, trace);
    Ok(DelayLine {
        delay_s,
        tolerance_s,
        center: line(delay_s)?,
        early_edge: line(delay_s - tolerance_s)?,
        late_edge: line(delay_s + tolerance_s)?,
    })
}

/// `(min, max)` of a surface over the grid points where the rocket flies: points flagged
/// [`FLAG_NO_LIFTOFF`] and non-finite values are left out; the other flags do not matter.
///
/// `None` when no point flies; a single flying value (or a flat surface) gives `min == max`,
/// for which [`round_levels`] yields no line. Checked by `flying_range_edge_cases` below.
#[must_use]
pub fn flying_range(values: &[f64], flags: &[u8]) -> Option<(f64, f64)> {
    let flying = values
        .iter()
        .zip(flags)
        .filter(|(v, f)| *f & FLAG_NO_LIFTOFF == 0 && v.is_finite());
    let (lo, hi) = flying.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&v, _)| {
        (lo.min(v), hi.max(v))
    });
    (lo <= hi).then_some((lo, hi))
}

/// Sorted, de-duplicated targets: the round ones plus the caller's extra ones (validated
/// finite and > 0 by [`NomogramOptions::validate`]).
fn targets(range: Option<(f64, f64)>, max_lines: usize, extra: &[f64]) -> Vec<f64> {
    let mut t = range.map_or_else(Vec::new, |(lo, hi)| round_levels(lo, hi, max_lines));
    t.extend(extra.iter().copied());
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

/// Computes the whole nomogram of `motor` (prepared as `model`).
///
/// # Errors
/// [`Error::OutOfRange`] for invalid options ([`NomogramOptions::validate`]), and errors of
/// [`FlightModel::apex`] on the grid.
pub fn nomogram(motor: &Motor, model: &FlightModel, options: &NomogramOptions) -> Result<Nomogram> {
    nomogram_until(motor, model, options, &stop::NEVER)
}

/// [`nomogram`], stopping with [`Error::Cancelled`] once `stop` is set: checked between grid
/// rows ([`surfaces_until`]) and before each level line.
///
/// # Errors
/// [`nomogram`]'s errors; [`Error::Cancelled`].
pub fn nomogram_until(
    motor: &Motor,
    model: &FlightModel,
    options: &NomogramOptions,
    stop: &AtomicBool,
) -> Result<Nomogram> {
    let (mass, k) = axes(motor, model, options)?;
    let surfaces = surfaces_until(model, mass, k, stop)?;
    let chart = Chart { model, mass, k };
    let trace = TraceOptions {
        support_points: options.support_points,
        ..TraceOptions::default()
    };

    let apogee_targets = targets(
        flying_range(&surfaces.apogee_m, &surfaces.flags),
        options.max_lines,
        &options.extra_apogee_m,
    );
    let time_targets = targets(
        flying_range(&surfaces.apex_time_s, &surfaces.flags),
        options.max_lines,
        &options.extra_apex_time_s,
    );
    let tol = options.delay_tolerance_s;
    let delays = &motor.delays.seconds;
    let limits = [
        (Quantity::ThrustToWeight, MIN_THRUST_TO_WEIGHT),
        (Quantity::MaxMach, MAX_CREDIBLE_MACH),
    ];
    // All lines in one parallel pass: the limits, apogee, apex time, then (centre, early, late)
    // per delay.
    let requests: Vec<(Quantity, f64)> = limits
        .into_iter()
        .chain(apogee_targets.iter().map(|&t| (Quantity::Apogee, t)))
        .chain(time_targets.iter().map(|&t| (Quantity::ApexTime, t)))
        .chain(
            delays
                .iter()
                .flat_map(|&d| [d, d - tol, d + tol].map(|t| (Quantity::CoastTime, t))),
        )
        .collect();
    let mut lines: Vec<LevelLine> = requests
        .par_iter()
        .map(|&(q, t)| {
            stop::check(stop)?;
            chart.line(&surfaces, q, t, &trace)
        })
        .collect::<Result<_>>()?;
    let delay_part = lines.split_off(limits.len() + apogee_targets.len() + time_targets.len());
    let apex_time_lines = lines.split_off(limits.len() + apogee_targets.len());
    let apogee_lines = lines.split_off(limits.len());
    let limit_lines = lines;
    let delay_lines = delays
        .iter()
        .zip(delay_part.chunks_exact(3))
        .map(|(&delay_s, three)| DelayLine {
            delay_s,
            tolerance_s: tol,
            center: three[0].clone(),
            early_edge: three[1].clone(),
            late_edge: three[2].clone(),
        })
        .collect();
    Ok(Nomogram {
        best_mass_apogee: chart.best_mass(&surfaces, Quantity::Apogee),
        best_mass_apex_time: chart.best_mass(&surfaces, Quantity::ApexTime),
        apogee_lines,
        apex_time_lines,
        delay_lines,
        limit_lines,
        heaviest_liftoff_mass_kg: Some(model.heaviest_liftoff_mass_kg()),
        surfaces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each option's bound, on both sides: the defaults pass; each bad value is refused naming
    /// the option and the value.
    #[test]
    fn options_are_validated() {
        let ok = NomogramOptions::default();
        assert_eq!(ok.validate(), Ok(()));
        let refused = |o: NomogramOptions| match o.validate() {
            Err(Error::OutOfRange { name, value, .. }) => (name, value),
            other => panic!("{other:?}"),
        };
        let with = |f: &dyn Fn(&mut NomogramOptions)| {
            let mut o = NomogramOptions::default();
            f(&mut o);
            o
        };
        assert_eq!(
            refused(with(&|o| o.mass_points = 1)),
            ("mass grid points", 1.0)
        );
        assert_eq!(
            refused(with(&|o| o.k_points = 1025)),
            ("K grid points", 1025.0)
        );
        assert_eq!(with(&|o| o.k_points = 1024).validate(), Ok(()));
        assert_eq!(with(&|o| o.mass_points = 2).validate(), Ok(()));
        assert_eq!(
            refused(with(&|o| o.mass_range_kg = Some((0.0, 2.0)))),
            ("mass range", 0.0)
        );
        assert_eq!(
            refused(with(&|o| o.mass_range_kg = Some((2.0, 2.0)))),
            ("mass range", 2.0)
        );
        // K may start at 0 (no drag) on a linear axis only.
        let k0 = |scale| {
            with(&move |o: &mut NomogramOptions| {
                o.k_range_kg_m = Some((0.0, 0.1));
                o.k_scale = scale;
            })
        };
        assert_eq!(k0(Scale::Linear).validate(), Ok(()));
        assert_eq!(refused(k0(Scale::Log)), ("K range", 0.0));
        assert_eq!(
            refused(with(&|o| o.k_range_kg_m = Some((0.01, f64::NAN)))).0,
            "K range"
        );
        assert_eq!(
            refused(with(&|o| o.delay_tolerance_s = 0.0)),
            ("delay tolerance", 0.0)
        );
        assert_eq!(
            refused(with(&|o| o.delay_tolerance_s = f64::INFINITY)).0,
            "delay tolerance"
        );
        assert_eq!(
            refused(with(&|o| o.extra_apogee_m = vec![3000.0, -1.0])),
            ("extra apogee line", -1.0)
        );
        assert_eq!(
            refused(with(&|o| o.extra_apex_time_s = vec![0.0])),
            ("extra apex-time line", 0.0)
        );
        assert_eq!(
            refused(with(&|o| o.support_points = 1)),
            ("support points", 1.0)
        );
        // The size limits: support points, round lines and extra lines.
        assert_eq!(with(&|o| o.support_points = 640).validate(), Ok(()));
        assert_eq!(
            refused(with(&|o| o.support_points = 641)),
            ("support points", 641.0)
        );
        assert_eq!(
            refused(with(&|o| o.support_points = 1_000_000)),
            ("support points", 1e6)
        );
        assert_eq!(with(&|o| o.max_lines = 100).validate(), Ok(()));
        assert_eq!(refused(with(&|o| o.max_lines = 101)), ("max lines", 101.0));
        assert_eq!(
            with(&|o| o.extra_apogee_m = vec![1.0; 100]).validate(),
            Ok(())
        );
        assert_eq!(
            refused(with(&|o| o.extra_apogee_m = vec![1.0; 101])),
            ("extra apogee lines", 101.0)
        );
        assert_eq!(
            refused(with(&|o| o.extra_apex_time_s = vec![f64::NAN])).0,
            "extra apex-time line"
        );
    }

    #[test]
    fn flying_range_edge_cases() {
        const NO: u8 = FLAG_NO_LIFTOFF;
        // Nothing flies: no range.
        assert_eq!(flying_range(&[0.0, 0.0], &[NO, NO]), None);
        assert_eq!(flying_range(&[], &[]), None);
        // One flying point: a range of one value, and no round line from it.
        assert_eq!(flying_range(&[0.0, 7.5], &[NO, 0]), Some((7.5, 7.5)));
        assert!(targets(Some((7.5, 7.5)), 15, &[]).is_empty());
        // Other flags count as flying; non-finite values and no-liftoff points do not.
        let flags = [FLAG_LOW_THRUST_TO_WEIGHT, FLAG_HIGH_MACH, NO, 0];
        assert_eq!(
            flying_range(&[3.0, f64::NAN, -100.0, 9.0], &flags),
            Some((3.0, 9.0))
        );
    }
}
