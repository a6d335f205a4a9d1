//! Steps split where the right-hand side has a kink: at the layer boundaries of the standard
//! atmosphere (the density's slope jumps with the lapse rate), at the Mach numbers of a drag
//! table (`Cd(M)` is piecewise linear), and at the apex, where the velocity changes sign (the
//! drag `v|v|` is not twice differentiable at `v = 0`; an apex search whose coast ends past
//! the apex crosses it). An RK4 step across a kink loses its order by an
//! amount that depends on where in the step the kink falls; split there, the flight converges
//! at fourth order again (tests `readme_accuracy_table_is_measured` for the layers and
//! `drag_table_flights_match_the_reference` for drag tables).
//!
//! A step that ended across a kink of its start's bracket is taken again as exact-air RK4
//! sub-steps, split at every kink on the way: the crossing time of the next kink comes from the
//! local motion (the quadratic `h + v t + a t^2 / 2` for a height, the line `v + a t` for a
//! Mach number at the start's speed of sound), so the kink falls within that prediction's miss
//! of a node, where its effect is third order in the miss. The split times move continuously
//! with `(m, K)`, so `h_S` and `t_S` stay continuous. The lanes of a lockstep flight split
//! independently; a one-lane flight does exactly what each lane does.

use super::air::{Environment, StageMass, acceleration};
use super::rk4::Stages;

/// Most kinks one step is split at (a dense drag table crossed in one step); past that the
/// rest of the step is taken whole.
const MAX_SPLITS: usize = 16;

/// Regula falsi refinements of a kink's predicted time ([`Kinks::refine`]).
const REFINEMENTS: usize = 2;

/// Shortest sub-step, as a share of the step: a kink closer to a node than this is left alone
/// (its effect is then below the rounding of the step).
const MIN_SPLIT_SHARE: f64 = 1e-9;

/// One kink: a height above the site, a Mach number, or `v = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kink {
    Height(f64),
    Mach(f64),
    Stop,
}

/// The kinks of a flight's right-hand side, each list ascending.
#[derive(Debug, Clone, Copy)]
pub(super) struct Kinks<'a> {
    /// Heights above the site of the atmosphere's layer boundaries (empty in constant air).
    pub(super) heights_m: &'a [f64],
    /// Mach numbers of the drag table's points (empty without a drag shape).
    pub(super) machs: &'a [f64],
}

/// The bracket `(below, above)` of `x` among the ascending `points`: the nearest points below
/// (or at) and above it, infinite past the ends.
#[inline(always)]
pub(super) fn bracket(points: &[f64], x: f64) -> (f64, f64) {
    let i = points.partition_point(|&p| p <= x);
    (
        i.checked_sub(1).map_or(f64::NEG_INFINITY, |j| points[j]),
        points.get(i).copied().unwrap_or(f64::INFINITY),
    )
}

/// The first `tau` in `[0, len]` where `a tau^2 + b tau + c` crosses zero upwards (`c <= 0`).
pub(super) fn first_upward_root(a: f64, b: f64, c: f64, len: f64) -> Option<f64> {
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let (r1, r2) = (q / a, c / q);
    let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
    let upward = |r: f64| 2.0 * a * r + b > 0.0;
    let slack = 1e-12 * len;
    [lo, hi]
        .into_iter()
        .find(|&r| r >= -slack && r <= len + slack && upward(r))
        .map(|r| r.clamp(0.0, len))
}

impl Kinks<'_> {
    /// Whether a step from `start` to `end` (each `(h, v)`) left the kink brackets of its start.
    #[inline(always)]
    pub(super) fn crossed<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        start: (f64, f64),
        end: (f64, f64),
    ) -> bool {
        let outside = |(lo, hi): (f64, f64), x: f64| x < lo || x >= hi;
        (start.1 > 0.0) != (end.1 > 0.0)
            || (!self.heights_m.is_empty() && outside(bracket(self.heights_m, start.0), end.0))
            || (!self.machs.is_empty()
                && outside(
                    bracket(self.machs, env.mach(start.0, start.1)),
                    env.mach(end.0, end.1),
                ))
    }

    /// The time from `start` to the first kink crossed on the way to `end` (the end of the
    /// step of `len` from `start`), other than `done` (the one just split at), if it falls
    /// inside `(0, len)` by more than [`MIN_SPLIT_SHARE`] of `step`; with the kink. A height is
    /// reached where the quadratic `h + v t + a t^2 / 2` (stage mass `mass`) reaches it, a Mach
    /// number or `v = 0` where the Mach number or the velocity, linear between `start` and
    /// `end`, does.
    fn next<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        (start, end): ((f64, f64), (f64, f64)),
        mass: StageMass,
        (len, step): (f64, f64),
        done: Option<Kink>,
    ) -> Option<(f64, Kink)> {
        let (h, v) = start;
        let mut first: Option<(f64, Kink)> = None;
        let slack = MIN_SPLIT_SHARE * step;
        let mut consider = |t: Option<f64>, kink: Kink| {
            if let Some(t) = t.filter(|&t| t > slack && t < len - slack)
                && Some(kink) != done
                && first.is_none_or(|(f, _)| t < f)
            {
                first = Some((t, kink));
            }
        };
        if !self.heights_m.is_empty() {
            let (below, above) = bracket(self.heights_m, h);
            let a = acceleration(env.air(h, v), mass, v);
            if end.0 >= above {
                consider(
                    first_upward_root(0.5 * a, v, h - above, len),
                    Kink::Height(above),
                );
            } else if end.0 < below {
                consider(
                    first_upward_root(-0.5 * a, -v, below - h, len),
                    Kink::Height(below),
                );
            }
        }
        if (v > 0.0) != (end.1 > 0.0) {
            consider(Some(len * v / (v - end.1)), Kink::Stop);
        }
        if !self.machs.is_empty() {
            let (m0, m1) = (env.mach(h, v), env.mach(end.0, end.1));
            let (lo, hi) = bracket(self.machs, m0);
            let crossed = if m1 >= hi {
                Some(hi)
            } else if m1 < lo {
                Some(lo)
            } else {
                None
            };
            if let Some(m) = crossed {
                consider(Some(len * (m - m0) / (m1 - m0)), Kink::Mach(m));
            }
        }
        first
    }

    /// The time of `kink` from `start`, refined from the prediction `t` by regula falsi on
    /// the kink's quantity (height, Mach number or velocity) along exact sub-steps from
    /// `start`, bracketed by `start` and `end` (the step of `len`); `stages(x)` gives the stage
    /// masses of the sub-step of `x`. The prediction misses by `O(len^2)` and a kink's effect
    /// falls with a power of the miss, so a few refinements matter (tests
    /// `drag_table_flights_match_the_reference`).
    fn refine<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        kink: Kink,
        (start, end): ((f64, f64), (f64, f64)),
        t: f64,
        (len, stages): (f64, impl Fn(f64) -> Stages),
    ) -> f64 {
        let (quantity, target): (&dyn Fn((f64, f64)) -> f64, f64) = match kink {
            Kink::Height(b) => (&|hv: (f64, f64)| hv.0, b),
            Kink::Mach(m) => (&|hv: (f64, f64)| env.mach(hv.0, hv.1), m),
            Kink::Stop => (&|hv: (f64, f64)| hv.1, 0.0),
        };
        let (mut a, mut b) = (
            (0.0, quantity(start) - target),
            (len, quantity(end) - target),
        );
        if (a.1 > 0.0) == (b.1 > 0.0) {
            return t;
        }
        let mut t = t;
        for _ in 0..REFINEMENTS {
            let g = quantity(env.step_exact(start, t, stages(t))) - target;
            if (g > 0.0) == (a.1 > 0.0) {
                a = (t, g);
            } else {
                b = (t, g);
            }
            let next = a.0 - a.1 * (b.0 - a.0) / (b.1 - a.1);
            if !(next > a.0.min(b.0) && next < a.0.max(b.0)) {
                break;
            }
            t = next;
        }
        t
    }

    /// The step of `dt` from `start` that ended at `end`, taken again as exact-air sub-steps
    /// split at every kink on the way; `stages(a, b)` gives the stage masses of the sub-step from
    /// `a` to `b` (times into the step). `None` if no kink is crossed inside the step (the step
    /// stays as it was: a kink within rounding of a node).
    pub(super) fn split<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        (start, end): ((f64, f64), (f64, f64)),
        dt: f64,
        stages: &dyn Fn(f64, f64) -> Stages,
    ) -> Option<(f64, f64)> {
        let (mut hv, mut end, mut done, mut last) = (start, end, 0.0, None);
        for split in 0..MAX_SPLITS {
            let Some((t, kink)) =
                self.next(env, (hv, end), stages(done, dt)[0], (dt - done, dt), last)
            else {
                if split == 0 {
                    return None;
                }
                return Some(end);
            };
            let t = self.refine(
                env,
                kink,
                (hv, end),
                t,
                (dt - done, |x: f64| stages(done, done + x)),
            );
            hv = env.step_exact(hv, t, stages(done, done + t));
            done += t;
            last = Some(kink);
            end = env.step_exact(hv, dt - done, stages(done, dt));
        }
        Some(end)
    }
}
