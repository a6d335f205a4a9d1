//! Safety limits under a ceiling (issue 17): which rockets on one motor stay below a waiver
//! ceiling, how far a rocket's drag may be off before it does not, and where a delay fires
//! near the apex.
//!
//! For a motor prepared as a [`FlightModel`], on the nomogram's chart ([`nomogram::axes`]:
//! liftoff mass by `K`, the default ranges of [`nomogram::default_ranges`]):
//!
//! - **the ceiling's line** `h_S = ceiling` over the chart, traced and refined on the true
//!   surface by the nomogram's tracer with its Bézier output ([`nomogram::level_line`]);
//! - **the same line as a table** at given `K` values ([`SafeMass`]). At a fixed `K` the apogee
//!   rises with the mass up to the best mass (below it drag holds a light rocket down) and
//!   falls above it. The table reports the heavy branch, the one a flyer can rely on:
//!   [`SafeMass::lightest_kg`] is the heaviest crossing of the ceiling in the chart's mass
//!   range, and every chart mass from it to the chart's heaviest stays under. Where no chart
//!   mass reaches the ceiling it is the chart's lightest mass ([`SafeMass::every_mass_under`]);
//!   where the chart's heaviest rocket still goes over it is `None`. [`SafeMass::under_kg`]
//!   lists every window of the chart's masses under the ceiling, those of the light branch
//!   too (a rocket there stays under only as long as it is not made heavier). Edges are
//!   refined by a root search on the engine to `|h_S - ceiling| <= 1e-9 ceiling`
//!   ([`REL_TOL`]);
//! - **a delay's band**: the nomogram's [`DelayLine`] of that delay (`t_S - t_B = delay ∓
//!   tolerance`, [`nomogram::delay_line`]) and per table `K` the mass windows where
//!   `|t_S - t_B - delay| <= tolerance` ([`SafeMass::delay_window_kg`]), the tolerance being
//!   the chart's ([`NomogramOptions::delay_tolerance_s`], default the guide's
//!   [`crate::guide::DELAY_TOLERANCE_S`]);
//! - **a rocket's drag margin** ([`CdMargin`]): the apogee falls as `K` grows, so there is one
//!   `K` (and, for a body, one `Cd = Cd0 K/K0`) where it equals the ceiling. Below the ceiling
//!   it says how much lower the drag may be before the rocket goes over; above it, how much
//!   higher it would have to be; `None` when even no drag at all (`K = 0`) stays under.
//!
//! Checked against single engine flights on both sides of every edge (`tests/it/ceiling.rs`).

use serde::{Deserialize, Serialize};

use crate::axis::Axis;
use crate::contour::{TraceOptions, bracketed_root};
use crate::error::{Error, Result};
use crate::flight::{Drag, FlightModel, FlightStatus, Rocket};
use crate::motor::Motor;
use crate::nomogram::{self, DelayLine, LevelLine, NomogramOptions, Quantity};

/// Relative tolerance of the refined edges: `|h_S - ceiling| <= REL_TOL ceiling`, and the same
/// for the delay edges (relative to the delay): the tracer's default
/// ([`TraceOptions::rel_tol`]).
pub const REL_TOL: f64 = 1e-9;

/// Most rows of the table ([`CeilingOptions::k_values_kg_m`]): each row is a row of flights
/// across the chart's masses, and a table longer than this is no longer read. Checked by
/// `options_are_validated` below and `tests/python/test_ceiling.py`.
pub const MAX_TABLE_ROWS: usize = 100;

/// Rows of the table by `K` when none are given: equally spaced on the chart's `K` axis.
pub const DEFAULT_TABLE_ROWS: usize = 8;

/// The drag coefficients of a table by `Cd` at a body diameter: the chart's default `Cd` span
/// ([`nomogram::DEFAULT_CD_RANGE`]) in steps of 0.1 (test `table_cds_span_the_default_range`).
pub const TABLE_CDS: [f64; 8] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// What to compute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CeilingOptions {
    /// The ceiling above the site (ground level), m.
    pub ceiling_m: f64,
    /// The `K` values of the table, kg/m. `None`: by `Cd` at a body diameter when one is
    /// known ([`Self::diameter_m`], else the rocket's), the [`TABLE_CDS`] and the rocket's
    /// own `Cd`; else [`DEFAULT_TABLE_ROWS`] values equally spaced on the chart's `K` axis and
    /// the rocket's own `K`.
    pub k_values_kg_m: Option<Vec<f64>>,
    /// The body diameter of a table by `Cd`, m (`None`: the rocket's, if its drag is a body).
    pub diameter_m: Option<f64>,
    /// A delay whose band is wanted, s after burnout.
    pub delay_s: Option<f64>,
    /// The chart: ranges, grid, delay tolerance and support points (the nomogram's options;
    /// its lines options are not used).
    pub chart: NomogramOptions,
}

impl CeilingOptions {
    /// The options for `ceiling_m` with the default chart and table and no delay.
    #[must_use]
    pub fn new(ceiling_m: f64) -> Self {
        Self {
            ceiling_m,
            k_values_kg_m: None,
            diameter_m: None,
            delay_s: None,
            chart: NomogramOptions::default(),
        }
    }

    /// Checks the options: the ceiling finite and above 0 m (above the pad); at most
    /// [`MAX_TABLE_ROWS`] `K` values, each finite and `>= 0`; a diameter finite, above 0 and
    /// at most 10 m (a rocket's, [`crate::RocketDescription::validate`]); a delay finite and
    /// above 0 s;
    /// the chart's options ([`NomogramOptions::validate`]). Tested by
    /// `options_are_validated` below.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the option, its value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let c = self.ceiling_m;
        if !(c.is_finite() && c > 0.0) {
            return Err(Error::OutOfRange {
                name: "ceiling",
                value: c,
                allowed: "finite and above 0 m above the pad (ground level)",
            });
        }
        if let Some(ks) = &self.k_values_kg_m {
            if ks.len() > MAX_TABLE_ROWS {
                return Err(Error::OutOfRange {
                    name: "table K values",
                    value: ks.len() as f64,
                    allowed: "at most 100 values",
                });
            }
            if let Some(&k) = ks.iter().find(|k| !(k.is_finite() && **k >= 0.0)) {
                return Err(Error::OutOfRange {
                    name: "K",
                    value: k,
                    allowed: "finite and >= 0 kg/m",
                });
            }
        }
        if let Some(d) = self.diameter_m
            && !(d.is_finite() && d > 0.0 && d <= 10.0)
        {
            return Err(Error::OutOfRange {
                name: "diameter",
                value: d,
                allowed: "finite, above 0 and at most 10 m",
            });
        }
        if let Some(d) = self.delay_s
            && !(d.is_finite() && d > 0.0)
        {
            return Err(Error::OutOfRange {
                name: "delay",
                value: d,
                allowed: "finite and above 0 s",
            });
        }
        self.chart.validate()
    }
}

/// A window of liftoff masses, kg: `from_kg <= m <= to_kg`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MassWindow {
    /// Lightest mass of the window, kg.
    pub from_kg: f64,
    /// Heaviest mass of the window, kg.
    pub to_kg: f64,
}

/// One row of the table: the rockets of one `K` that stay under the ceiling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SafeMass {
    /// `K` at the site, kg/m.
    pub k_kg_m: f64,
    /// The `Cd` this `K` is at the body diameter, in a table by `Cd`.
    pub cd: Option<f64>,
    /// The lightest liftoff mass of the heavy branch that stays under: every chart mass from
    /// it to the chart's heaviest does. The chart's lightest mass when every chart mass stays
    /// under; `None` when the chart's heaviest rocket goes over.
    pub lightest_kg: Option<f64>,
    /// Whether no mass of the chart reaches the ceiling.
    pub every_mass_under: bool,
    /// The windows of the chart's masses under the ceiling, lightest first (the light
    /// branch's window, if any, first).
    pub under_kg: Vec<MassWindow>,
    /// With a delay: the windows of masses whose coast time `t_S - t_B` is within the
    /// tolerance of it (empty without a delay, or where none is).
    pub delay_window_kg: Vec<MassWindow>,
}

/// How far a rocket's drag may be off before its apogee reaches the ceiling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CdMargin {
    /// Liftoff mass, kg.
    pub liftoff_mass_kg: f64,
    /// The rocket's `K` at the site, kg/m.
    pub k_kg_m: f64,
    /// Its `Cd` (low-Mach), when the drag is given as a body.
    pub cd: Option<f64>,
    /// Its apogee, m.
    pub apogee_m: f64,
    /// Whether the apogee is above the ceiling.
    pub over: bool,
    /// The apogee without drag (`K = 0`), m: the most any `Cd` can give.
    pub vacuum_apogee_m: f64,
    /// The `K` at which the apogee equals the ceiling, kg/m: a lower `K` goes over, a higher
    /// one stays under. `None` when even `K = 0` stays under.
    pub k_at_ceiling_kg_m: Option<f64>,
    /// The same as a `Cd` of the rocket's body (`Cd K_ceiling / K`).
    pub cd_at_ceiling: Option<f64>,
    /// `K_ceiling / K - 1`, the relative drag error at which the rocket reaches the ceiling:
    /// negative below the ceiling (the drag may be this much lower), positive above it (it
    /// would have to be this much higher). `None` without a `K_ceiling` or for `K = 0`.
    pub relative_error: Option<f64>,
}

/// The safety limits of one motor under a ceiling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CeilingLimits {
    /// The ceiling above the site, m.
    pub ceiling_m: f64,
    /// The chart's liftoff-mass axis, kg.
    pub mass: Axis,
    /// The chart's `K` axis, kg/m.
    pub k: Axis,
    /// The level line `h_S = ceiling` (no pieces when no rocket of the chart reaches it, or
    /// every one does).
    pub line: LevelLine,
    /// The body diameter of a table by `Cd`, m.
    pub diameter_m: Option<f64>,
    /// The table, one row per `K` value (in the order given, else by increasing drag).
    pub table: Vec<SafeMass>,
    /// With a delay: its line and band over the chart.
    pub delay: Option<DelayLine>,
    /// With a rocket: its drag margin.
    pub rocket: Option<CdMargin>,
    /// The heaviest liftoff mass the motor lifts, kg.
    pub heaviest_liftoff_mass_kg: f64,
}

/// The windows of `masses` where `g <= 0` (`None`: outside), each edge between two defined
/// values refined by `edge(a, b, g(a), g(b))`; an edge next to an undefined value stays at the
/// defined grid point.
fn windows(
    masses: &[f64],
    g: &[Option<f64>],
    edge: &dyn Fn(f64, f64, f64, f64) -> Result<f64>,
) -> Result<Vec<MassWindow>> {
    let inside = |i: usize| g[i].is_some_and(|v| v <= 0.0);
    let mut out = Vec::new();
    let mut start = inside(0).then_some(masses[0]);
    for i in 0..masses.len() - 1 {
        let (a, b) = (inside(i), inside(i + 1));
        if a == b {
            continue;
        }
        let at = match (g[i], g[i + 1]) {
            (Some(ga), Some(gb)) => edge(masses[i], masses[i + 1], ga, gb)?,
            _ if a => masses[i],
            _ => masses[i + 1],
        };
        if b {
            start = Some(at);
        } else if let Some(from_kg) = start.take() {
            out.push(MassWindow { from_kg, to_kg: at });
        }
    }
    if let Some(from_kg) = start {
        out.push(MassWindow {
            from_kg,
            to_kg: masses[masses.len() - 1],
        });
    }
    Ok(out)
}

/// The table's rows: the chart's masses flown at every `K` (in lockstep lanes,
/// [`FlightModel::apexes`]), then the windows refined on the engine.
fn table(
    model: &FlightModel,
    mass: &Axis,
    ks: &[RowDrag],
    ceiling_m: f64,
    delay: Option<(f64, f64)>,
) -> Result<Vec<SafeMass>> {
    let masses = mass.values();
    let n = masses.len();
    let all_m: Vec<f64> = ks.iter().flat_map(|_| masses.iter().copied()).collect();
    let all_k: Vec<f64> = ks
        .iter()
        .flat_map(|&(_, k)| std::iter::repeat_n(k, n))
        .collect();
    let apexes = model.apexes(&all_m, &all_k)?;
    let mut rows = Vec::with_capacity(ks.len());
    for (j, &(cd, k)) in ks.iter().enumerate() {
        let row = &apexes[j * n..(j + 1) * n];
        let mut over = Vec::with_capacity(n);
        let mut coast = Vec::with_capacity(n);
        for a in row {
            let a = a.clone()?;
            over.push(Some(a.apogee_or_zero() - ceiling_m));
            coast.push((a.status == FlightStatus::Apex).then(|| a.coast_time_s()));
        }
        let apogee_edge = |a: f64, b: f64, ga: f64, gb: f64| {
            let f = |m: f64| Ok(model.apex(m, k)?.apogee_or_zero() - ceiling_m);
            bracketed_root(
                "liftoff mass",
                "apogee = ceiling",
                &f,
                (a, ga),
                (b, gb),
                REL_TOL * ceiling_m,
            )
        };
        let under_kg = windows(&masses, &over, &apogee_edge)?;
        let top = masses[n - 1];
        let lightest_kg = under_kg
            .last()
            .filter(|w| w.to_kg == top)
            .map(|w| w.from_kg);
        let every_mass_under =
            under_kg.len() == 1 && under_kg[0].from_kg == masses[0] && under_kg[0].to_kg == top;
        let delay_window_kg = match delay {
            None => Vec::new(),
            Some((d, tol)) => {
                let off: Vec<Option<f64>> = coast
                    .iter()
                    .map(|c| c.map(|c| (c - d).abs() - tol))
                    .collect();
                let edge = |a: f64, b: f64, ga: f64, gb: f64| {
                    // A trial point that reaches no apex counts as coasting 0 s (the surfaces'
                    // convention); the chart's masses all lift off.
                    let f = |m: f64| Ok((model.apex(m, k)?.coast_time_or_zero() - d).abs() - tol);
                    bracketed_root(
                        "liftoff mass",
                        "coast time = delay -/+ tolerance",
                        &f,
                        (a, ga),
                        (b, gb),
                        REL_TOL * d,
                    )
                };
                windows(&masses, &off, &edge)?
            }
        };
        rows.push(SafeMass {
            k_kg_m: k,
            cd,
            lightest_kg,
            every_mass_under,
            under_kg,
            delay_window_kg,
        });
    }
    Ok(rows)
}

/// `values` with `extra`, sorted, without repeats.
fn with(mut values: Vec<f64>, extra: Option<f64>) -> Vec<f64> {
    values.extend(extra);
    values.sort_by(f64::total_cmp);
    values.dedup();
    values
}

/// One row of the table to compute: the `Cd` it is at the table's diameter (a table by `Cd`),
/// and its `K`, kg/m.
type RowDrag = (Option<f64>, f64);

/// The rows of the table and the diameter of a table by `Cd` (see
/// [`CeilingOptions::k_values_kg_m`]).
fn table_rows(
    model: &FlightModel,
    k_axis: &Axis,
    options: &CeilingOptions,
    rocket: Option<&Rocket>,
) -> Result<(Option<f64>, Vec<RowDrag>)> {
    if let Some(ks) = &options.k_values_kg_m {
        return Ok((None, ks.iter().map(|&k| (None, k)).collect()));
    }
    let body = match rocket.map(|r| r.drag) {
        Some(Drag::Body { diameter_m, cd }) => Some((diameter_m, cd)),
        _ => None,
    };
    if let Some(d) = options.diameter_m.or(body.map(|b| b.0)) {
        let rows = with(TABLE_CDS.to_vec(), body.map(|b| b.1))
            .into_iter()
            .map(|cd| {
                let k = model.k_site(&Drag::Body { diameter_m: d, cd })?;
                Ok((Some(cd), k))
            })
            .collect::<Result<_>>()?;
        return Ok((Some(d), rows));
    }
    let own_k = match rocket.map(|r| r.drag) {
        Some(Drag::K(k)) => Some(k),
        _ => None,
    };
    let axis = Axis::new(
        "K",
        k_axis.min,
        k_axis.max,
        DEFAULT_TABLE_ROWS,
        k_axis.scale,
    )?;
    let rows = with(axis.values(), own_k)
        .into_iter()
        .map(|k| (None, k))
        .collect();
    Ok((None, rows))
}

/// Most doublings of `K` searched above a rocket that goes over (a factor of 2^60).
const MAX_DOUBLINGS: usize = 60;

/// The drag margin of `rocket` under `ceiling_m` (see [`CdMargin`]); `k_start` is where the
/// search for a `K` above the rocket's starts when the rocket has none (`K = 0`).
///
/// # Errors
/// [`Error::CannotLift`] when the rocket reaches no apex on the motor; the engine's errors for an
/// invalid rocket; [`Error::SearchFailed`] if no `K` up to 2^60 times the start brings it
/// under.
pub fn cd_margin(
    model: &FlightModel,
    rocket: &Rocket,
    ceiling_m: f64,
    k_start: f64,
) -> Result<CdMargin> {
    let m = rocket.liftoff_mass_kg;
    let k0 = model.k_site(&rocket.drag)?;
    let a0 = model.apex(m, k0)?;
    if a0.status != FlightStatus::Apex {
        return Err(Error::CannotLift {
            liftoff_mass_kg: m,
            heaviest_liftoff_mass_kg: model.heaviest_liftoff_mass_kg(),
            sinks: a0.status == FlightStatus::SinksBeforeBurnout,
        });
    }
    let h0 = a0.h_s;
    let vacuum = model.apex(m, 0.0)?.apogee_or_zero();
    let f = |k: f64| Ok(model.apex(m, k)?.apogee_or_zero() - ceiling_m);
    let tol = REL_TOL * ceiling_m;
    let search =
        |lo: (f64, f64), hi: (f64, f64)| bracketed_root("K", "apogee = ceiling", &f, lo, hi, tol);
    let k_at_ceiling = if h0 > ceiling_m {
        // Over: grow K until the rocket is under, then search the last doubling.
        let mut lo = (k0, h0 - ceiling_m);
        let mut hi_k = if k0 > 0.0 { 2.0 * k0 } else { k_start };
        let mut found = None;
        for _ in 0..MAX_DOUBLINGS {
            let g = f(hi_k)?;
            if g <= 0.0 {
                found = Some((hi_k, g));
                break;
            }
            lo = (hi_k, g);
            hi_k *= 2.0;
        }
        let hi = found.ok_or(Error::SearchFailed {
            parameter: "K",
            target: "apogee = ceiling",
            low: k0,
            high: hi_k,
        })?;
        Some(search(lo, hi)?)
    } else if vacuum > ceiling_m {
        Some(search((0.0, vacuum - ceiling_m), (k0, h0 - ceiling_m))?)
    } else {
        None
    };
    let cd = match rocket.drag {
        Drag::Body { cd, .. } => Some(cd),
        Drag::K(_) => None,
    };
    let ratio = k_at_ceiling.filter(|_| k0 > 0.0).map(|k| k / k0);
    Ok(CdMargin {
        liftoff_mass_kg: m,
        k_kg_m: k0,
        cd,
        apogee_m: h0,
        over: h0 > ceiling_m,
        vacuum_apogee_m: vacuum,
        k_at_ceiling_kg_m: k_at_ceiling,
        cd_at_ceiling: cd.zip(ratio).map(|(cd, r)| cd * r),
        relative_error: ratio.map(|r| r - 1.0),
    })
}

/// The safety limits of `motor` (prepared as `model`) under `options.ceiling_m`, and, with a
/// `rocket`, its drag margin. See the module documentation for the rules.
///
/// # Errors
/// [`CeilingOptions::validate`]'s errors; [`cd_margin`]'s; the engine's errors on the chart.
pub fn ceiling_limits(
    motor: &Motor,
    model: &FlightModel,
    options: &CeilingOptions,
    rocket: Option<&Rocket>,
) -> Result<CeilingLimits> {
    options.validate()?;
    let (mass, k) = nomogram::axes(motor, model, &options.chart)?;
    let ceiling_m = options.ceiling_m;
    // The rocket first: a motor that cannot lift it is the error a user needs, not a chart.
    let margin = rocket
        .map(|r| cd_margin(model, r, ceiling_m, k.min))
        .transpose()?;
    let surfaces = nomogram::surfaces(model, mass, k)?;
    let trace = TraceOptions {
        support_points: options.chart.support_points,
        ..TraceOptions::default()
    };
    let line = nomogram::level_line(model, &surfaces, Quantity::Apogee, ceiling_m, &trace)?;
    let tol = options.chart.delay_tolerance_s;
    let delay = options
        .delay_s
        .map(|d| nomogram::delay_line(model, &surfaces, d, tol, &trace))
        .transpose()?;
    let (diameter_m, rows) = table_rows(model, &k, options, rocket)?;
    let table = table(
        model,
        &mass,
        &rows,
        ceiling_m,
        options.delay_s.map(|d| (d, tol)),
    )?;
    Ok(CeilingLimits {
        ceiling_m,
        mass,
        k,
        line,
        table,
        diameter_m,
        delay,
        rocket: margin,
        heaviest_liftoff_mass_kg: model.heaviest_liftoff_mass_kg(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_cds_span_the_default_range() {
        let (low, high) = nomogram::DEFAULT_CD_RANGE;
        assert_eq!((TABLE_CDS[0], TABLE_CDS[TABLE_CDS.len() - 1]), (low, high));
        for pair in TABLE_CDS.windows(2) {
            assert!((pair[1] - pair[0] - 0.1).abs() < 1e-12, "{pair:?}");
        }
    }

    #[test]
    fn options_are_validated() {
        assert_eq!(CeilingOptions::new(1500.0).validate(), Ok(()));
        let refused = |o: CeilingOptions| match o.validate() {
            Err(Error::OutOfRange { name, value, .. }) => (name, value),
            other => panic!("{other:?}"),
        };
        for bad in [0.0, -10.0, f64::INFINITY] {
            assert_eq!(refused(CeilingOptions::new(bad)), ("ceiling", bad));
        }
        assert_eq!(refused(CeilingOptions::new(f64::NAN)).0, "ceiling");
        let with_ks = |ks: Vec<f64>| CeilingOptions {
            k_values_kg_m: Some(ks),
            ..CeilingOptions::new(1500.0)
        };
        assert_eq!(with_ks(vec![0.0; 100]).validate(), Ok(()));
        assert_eq!(
            refused(with_ks(vec![0.001; 101])),
            ("table K values", 101.0)
        );
        assert_eq!(refused(with_ks(vec![0.001, -1.0])), ("K", -1.0));
        let with_delay = |d: f64| CeilingOptions {
            delay_s: Some(d),
            ..CeilingOptions::new(1500.0)
        };
        assert_eq!(with_delay(10.0).validate(), Ok(()));
        assert_eq!(refused(with_delay(0.0)), ("delay", 0.0));
        assert_eq!(refused(with_delay(f64::NAN)).0, "delay");
    }

    #[test]
    fn windows_follow_the_sign_changes() {
        // g = (m - 2.2)(m - 4.3): under between 2.2 and 4.3, the edges refined on the closed form.
        let masses: Vec<f64> = (0..=10).map(|i| 0.5 * f64::from(i)).collect();
        let f = |m: f64| (m - 2.2) * (m - 4.3);
        let g: Vec<Option<f64>> = masses.iter().map(|&m| Some(f(m))).collect();
        let edge =
            |a, b, ga, gb| bracketed_root("m", "g = 0", &|m| Ok(f(m)), (a, ga), (b, gb), 1e-12);
        let w = windows(&masses, &g, &edge).unwrap();
        assert_eq!(w.len(), 1);
        assert!((w[0].from_kg - 2.2).abs() < 1e-10, "{w:?}");
        assert!((w[0].to_kg - 4.3).abs() < 1e-10, "{w:?}");
        // Over in the middle: two windows reaching the ends; undefined points are outside.
        let g: Vec<Option<f64>> = masses.iter().map(|&m| Some(-f(m))).collect();
        let edge =
            |a, b, ga, gb| bracketed_root("m", "g = 0", &|m| Ok(-f(m)), (a, ga), (b, gb), 1e-12);
        let w = windows(&masses, &g, &edge).unwrap();
        assert_eq!(w.len(), 2);
        assert_eq!((w[0].from_kg, w[1].to_kg), (0.0, 5.0));
        let mut g = g;
        g[10] = None;
        let w = windows(&masses, &g, &edge).unwrap();
        assert_eq!(w[1].to_kg, 4.5);
    }
}
