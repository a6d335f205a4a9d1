//! The adaptive high-accuracy reference for the flight engine, independent of its code:
//! Dormand–Prince 5(4) with relative tolerance 1e-12, stepping exactly onto every thrust-curve
//! breakpoint, liftoff by bisection on `F(t) - m(t) g`, the apex by bisection on the sub-step
//! that crosses `v = 0`, and its own U.S. Standard Atmosphere 1976 written from the standard's
//! formulas (`dissertation-digest.md` §1.3–1.6, signed lapse rates, `R* = 8.31432`).
//!
//! Checked itself in `tests/it/reference.rs`: the vacuum solution to 1e-11 and the published
//! US76 densities to 1e-4; and against the `fm` closed form with propellant to 1e-9
//! (`tests/it/flight.rs`, `fm_closed_form_matches_adaptive_integration_with_propellant`).

use rocketgram_core::{FlightConfig, GravityModel, Model, Motor};

/// Which physics the reference integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefAir {
    /// Constant density.
    Constant,
    /// The US76 density ratio above the site.
    Standard,
}

/// One reference problem.
#[derive(Debug, Clone)]
pub struct RefProblem {
    /// Thrust curve points `(t, F)`, first at 0.
    pub points: Vec<(f64, f64)>,
    /// Propellant mass, kg.
    pub propellant_kg: f64,
    /// Liftoff mass, kg.
    pub mass_kg: f64,
    /// Drag parameter at the site, kg/m.
    pub k: f64,
    /// Site altitude, m.
    pub site_m: f64,
    /// `g0`.
    pub g0: f64,
    /// Whether gravity falls as `g0 (r0/(r0+z))^2` (else it is `g0` everywhere).
    pub inverse_square: bool,
    /// Air model.
    pub air: RefAir,
    /// Optional drag shape `(Mach, factor)`.
    pub shape: Option<Vec<(f64, f64)>>,
    /// Mass during the coast instead of the burnt-out mass (the fm model's `m0` after a burn
    /// at constant `m*`), kg.
    pub coast_mass_kg: Option<f64>,
}

/// Reference result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefResult {
    /// Liftoff time, s.
    pub t_0: f64,
    /// Height at burnout, m.
    pub h_b: f64,
    /// Velocity at burnout, m/s.
    pub v_b: f64,
    /// Apex time from ignition, s.
    pub t_s: f64,
    /// Apex height above the site, m.
    pub h_s: f64,
}

/// Earth radius of the standard's geopotential height, m.
const R0: f64 = 6_356_766.0;
/// Gas constant of the 1976 standard, J/(mol K).
const R_STAR: f64 = 8.31432;
/// Molar mass of sea-level air, kg/mol.
const M0: f64 = 0.028_964_4;

/// US76 temperature (K) and density (kg/m^3) at geometric height `z` (the standard's layer
/// formulas).
#[must_use]
pub fn us76(z: f64) -> (f64, f64) {
    const BASE: [f64; 8] = [0.0, 11e3, 20e3, 32e3, 47e3, 51e3, 71e3, 84_852.0];
    const LAPSE: [f64; 7] = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002];
    let hs = 9.80665 * M0 / R_STAR;
    let h = R0 * z / (R0 + z);
    let (mut t, mut p) = (288.15, 101_325.0);
    for i in 0..8 {
        let top = if i < 7 { BASE[i + 1] } else { f64::INFINITY };
        let lapse = if i < 7 { LAPSE[i] } else { 0.0 };
        let dh = h.min(top) - BASE[i];
        let t_next = t + lapse * dh;
        p *= if lapse == 0.0 {
            (-hs * dh / t).exp()
        } else {
            (t / t_next).powf(hs / lapse)
        };
        t = t_next;
        if h <= top {
            break;
        }
    }
    (t, p * M0 / (R_STAR * t))
}

fn shape_factor(shape: &[(f64, f64)], mach: f64) -> f64 {
    if mach <= shape[0].0 {
        return shape[0].1;
    }
    for w in shape.windows(2) {
        if mach <= w[1].0 {
            return w[0].1 + (w[1].1 - w[0].1) * (mach - w[0].0) / (w[1].0 - w[0].0);
        }
    }
    shape[shape.len() - 1].1
}

/// Impulse of the segment from point `w[0]` to `w[1]` (trapezoid: the curve is linear).
fn segment_impulse(w: &[(f64, f64)]) -> f64 {
    0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0)
}

impl RefProblem {
    /// The reference problem of a motor flown as `config` says: its curve and propellant, the
    /// rocket `(mass_kg, k)` at a site `site_m` above sea level (standard day), `g0` and the drag
    /// shape of `config`, constant air for `fm`/`curve` and US76 for `atmosphere`, and the
    /// gravity model of `config`. For `fm` use [`RefProblem::fm`] instead.
    ///
    /// # Panics
    /// When `config` asks for what the reference does not model: the `fm` level or a set
    /// density.
    #[must_use]
    pub fn of(motor: &Motor, mass_kg: f64, k: f64, site_m: f64, config: &FlightConfig) -> Self {
        assert!(
            config.model != Model::Fm,
            "the fm reference problem is RefProblem::fm"
        );
        assert!(
            config.density_kg_m3.is_none(),
            "the reference uses the site's standard density"
        );
        let c = &motor.curve;
        Self {
            points: c
                .times_s()
                .iter()
                .copied()
                .zip(c.thrusts_n().iter().copied())
                .collect(),
            propellant_kg: motor.propellant_mass_kg,
            mass_kg,
            k,
            site_m,
            g0: config.gravity.g0_m_s2,
            inverse_square: config.gravity.model == GravityModel::InverseSquare,
            air: match config.model {
                Model::Atmosphere => RefAir::Standard,
                Model::Fm | Model::Curve => RefAir::Constant,
            },
            shape: config.drag_shape.as_ref().map(|s| s.points().collect()),
            coast_mass_kg: None,
        }
    }

    /// The `fm` (Fehskens–Malewicki) problem of a motor, integrated instead of solved in closed
    /// form: constant thrust `F_avg = I_tot / t_B` for the curve's burn time `t_B` at the
    /// constant mass `m* = m - m_p/2`, then the coast at `m0 = m - m_p`, constant air and `g0`.
    #[must_use]
    pub fn fm(motor: &Motor, mass_kg: f64, k: f64, g0: f64) -> Self {
        let t_b = motor.curve.burn_time_s();
        let f = motor.curve.total_impulse_ns() / t_b;
        let m_p = motor.propellant_mass_kg;
        Self {
            points: vec![(0.0, f), (t_b, f)],
            propellant_kg: 0.0,
            mass_kg: mass_kg - 0.5 * m_p,
            k,
            site_m: 0.0,
            g0,
            inverse_square: false,
            air: RefAir::Constant,
            shape: None,
            coast_mass_kg: Some(mass_kg - m_p),
        }
    }

    fn accel(&self, thrust: f64, mass: f64, h: f64, v: f64) -> f64 {
        let z = self.site_m + h;
        let g = self.gravity(z);
        let (ratio, sound) = match self.air {
            RefAir::Constant => (1.0, (1.4 * R_STAR / M0 * us76(self.site_m).0).sqrt()),
            RefAir::Standard => {
                let (t, rho) = us76(z);
                (rho / us76(self.site_m).1, (1.4 * R_STAR / M0 * t).sqrt())
            }
        };
        let f = self
            .shape
            .as_ref()
            .map_or(1.0, |s| shape_factor(s, v.abs() / sound));
        (thrust - 0.5 * self.k * ratio * f * v * v.abs()) / mass - g
    }

    /// Gravity at altitude `z` above sea level.
    fn gravity(&self, z: f64) -> f64 {
        if self.inverse_square {
            let q = R0 / (R0 + z);
            self.g0 * q * q
        } else {
            self.g0
        }
    }

    fn g_pad(&self) -> f64 {
        self.gravity(self.site_m)
    }
}

/// The curve of a problem with the impulse delivered before each point (summed in order, so
/// it is the same sum as adding the segments up at every evaluation).
struct Curve<'a> {
    points: &'a [(f64, f64)],
    before: Vec<f64>,
}

impl<'a> Curve<'a> {
    fn new(points: &'a [(f64, f64)]) -> Self {
        let mut before = Vec::with_capacity(points.len());
        let mut sum = 0.0;
        before.push(sum);
        for w in points.windows(2) {
            sum += segment_impulse(w);
            before.push(sum);
        }
        Self { points, before }
    }

    fn total(&self) -> f64 {
        self.before[self.before.len() - 1]
    }

    /// Thrust and delivered impulse at `t` inside segment `i`.
    fn thrust_impulse(&self, i: usize, t: f64) -> (f64, f64) {
        let (t0, f0) = self.points[i];
        let (t1, f1) = self.points[i + 1];
        let f = f0 + (f1 - f0) * (t - t0) / (t1 - t0);
        (f, self.before[i] + 0.5 * (f0 + f) * (t - t0))
    }
}

/// Dormand–Prince 5(4) tableau.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Relative tolerance of every step.
pub const TOLERANCE: f64 = 1e-12;

/// One DP5 step of the system `h' = v`, `v' = acc(t, h, v)`: new state and error estimate.
fn dp_step(acc: &dyn Fn(f64, f64, f64) -> f64, t: f64, y: [f64; 2], dt: f64) -> ([f64; 2], f64) {
    let mut k = [[0.0; 2]; 7];
    for s in 0..7 {
        let mut yy = y;
        for (j, a) in A[s].iter().enumerate().take(s) {
            yy[0] += dt * a * k[j][0];
            yy[1] += dt * a * k[j][1];
        }
        k[s] = [yy[1], acc(t + C[s] * dt, yy[0], yy[1])];
    }
    let mut y5 = y;
    let mut e = [0.0; 2];
    for s in 0..7 {
        for c in 0..2 {
            y5[c] += dt * B5[s] * k[s][c];
            e[c] += dt * (B5[s] - B4[s]) * k[s][c];
        }
    }
    let err = (0..2)
        .map(|c| e[c].abs() / (TOLERANCE * (y[c].abs().max(y5[c].abs()) + 1.0)))
        .fold(0.0, f64::max);
    (y5, err)
}

/// Adaptive integration from `t0` to `t1` (exactly), or until `stop(y)` after a step; returns
/// the final time and state, and the state before the last step.
fn integrate(
    acc: &dyn Fn(f64, f64, f64) -> f64,
    t0: f64,
    t1: f64,
    mut y: [f64; 2],
    stop: &dyn Fn([f64; 2]) -> bool,
) -> (f64, [f64; 2], f64, [f64; 2]) {
    let mut t = t0;
    let mut dt = ((t1 - t0) / 100.0).max(1e-9);
    loop {
        let last = t + dt >= t1;
        let step = if last { t1 - t } else { dt };
        let (y_new, err) = dp_step(acc, t, y, step);
        if err <= 1.0 {
            let (t_prev, y_prev) = (t, y);
            t = if last { t1 } else { t + step };
            y = y_new;
            if last || stop(y) {
                return (t, y, t_prev, y_prev);
            }
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        dt = step * factor;
    }
}

/// The burning segments of a problem's curve and its liftoff `(segment, time)`: the first
/// segment whose end has thrust above weight, bisection inside it.
fn liftoff(p: &RefProblem, curve: &Curve<'_>) -> (Vec<usize>, Option<(usize, f64)>) {
    let per_impulse = p.propellant_kg / curve.total();
    let m = |imp: f64| p.mass_kg - per_impulse * imp;
    let g = p.g_pad();
    let excess = |i: usize, t: f64| {
        let (f, imp) = curve.thrust_impulse(i, t);
        f - m(imp) * g
    };
    let n = p.points.len();
    let segments: Vec<usize> = (0..n - 1)
        .filter(|&i| p.points[i + 1].0 > p.points[i].0)
        .collect();
    // Liftoff: the first segment whose end has thrust above weight; bisection inside it.
    let mut liftoff = None;
    for &i in &segments {
        let (a, b) = (p.points[i].0, p.points[i + 1].0);
        if excess(i, a) > 0.0 {
            liftoff = Some((i, a));
            break;
        }
        if excess(i, b) > 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if excess(i, mid) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            liftoff = Some((i, lo));
            break;
        }
    }
    (segments, liftoff)
}

/// Solves a problem; `None` when the rocket does not lift off or stalls before burnout.
#[must_use]
pub fn solve(p: &RefProblem) -> Option<RefResult> {
    let curve = Curve::new(&p.points);
    let i_tot = curve.total();
    let per_impulse = p.propellant_kg / i_tot;
    let m = |imp: f64| p.mass_kg - per_impulse * imp;
    let n = p.points.len();
    let (segments, liftoff) = liftoff(p, &curve);
    let (i0, t_0) = liftoff?;
    let mut y = [0.0, 0.0];
    for &i in segments.iter().filter(|&&i| i >= i0) {
        let start = if i == i0 { t_0 } else { p.points[i].0 };
        let end = p.points[i + 1].0;
        let acc = |t: f64, h: f64, v: f64| {
            let (f, imp) = curve.thrust_impulse(i, t);
            p.accel(f, m(imp), h, v)
        };
        let (_, y_end, _, _) = integrate(&acc, start, end, y, &|y| y[0] < 0.0);
        y = y_end;
        if y[0] < 0.0 {
            return None;
        }
    }
    let t_b = p.points[n - 1].0;
    let (h_b, v_b) = (y[0], y[1]);
    if v_b <= 0.0 {
        return None;
    }
    let m0 = p.coast_mass_kg.unwrap_or_else(|| m(i_tot));
    let acc = |_t: f64, h: f64, v: f64| p.accel(0.0, m0, h, v);
    let (t_end, _, t_prev, y_prev) = integrate(&acc, t_b, t_b + 1e4, y, &|y| y[1] <= 0.0);
    // Bisection on the sub-step from the last accepted state before the crossing.
    let (mut lo, mut hi) = (0.0, t_end - t_prev);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if dp_step(&acc, t_prev, y_prev, mid).0[1] > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let h_s = dp_step(&acc, t_prev, y_prev, lo).0[0];
    Some(RefResult {
        t_0,
        h_b,
        v_b,
        t_s: t_prev + lo,
        h_s,
    })
}

/// Height and velocity of the reference flight at `times` (s from ignition, ascending): 0 on
/// the pad before liftoff, then the burn and the ballistic flight after burnout, up through the
/// apex and down again (the drag `v|v|` opposes the motion both ways), each time reached
/// exactly by the adaptive integration. The altimeter logs of the calibration tests are
/// written from it. `None` when the rocket does not lift off or falls below the pad in the
/// burn.
#[must_use]
pub fn states_at(p: &RefProblem, times: &[f64]) -> Option<Vec<(f64, f64)>> {
    let curve = Curve::new(&p.points);
    let per_impulse = p.propellant_kg / curve.total();
    let m = |imp: f64| p.mass_kg - per_impulse * imp;
    let (segments, liftoff) = liftoff(p, &curve);
    let (i0, t_0) = liftoff?;
    let mut out = Vec::with_capacity(times.len());
    let mut next = times.partition_point(|&t| t <= t_0);
    out.resize(next, (0.0, 0.0));
    let (mut t, mut y) = (t_0, [0.0, 0.0]);
    let never = |_: [f64; 2]| false;
    // Integrates from `t` to each requested time up to `end`, then to `end`.
    let advance = |acc: &dyn Fn(f64, f64, f64) -> f64,
                   end: f64,
                   t: &mut f64,
                   y: &mut [f64; 2],
                   out: &mut Vec<(f64, f64)>,
                   next: &mut usize| {
        while *next < times.len() && times[*next] <= end {
            if times[*next] > *t {
                *y = integrate(acc, *t, times[*next], *y, &never).1;
                *t = times[*next];
            }
            out.push((y[0], y[1]));
            *next += 1;
        }
        if end.is_finite() && end > *t {
            *y = integrate(acc, *t, end, *y, &never).1;
            *t = end;
        }
    };
    for &i in segments.iter().filter(|&&i| i >= i0) {
        let end = p.points[i + 1].0;
        let acc = |t: f64, h: f64, v: f64| {
            let (f, imp) = curve.thrust_impulse(i, t);
            p.accel(f, m(imp), h, v)
        };
        advance(&acc, end, &mut t, &mut y, &mut out, &mut next);
        if y[0] < 0.0 {
            return None;
        }
    }
    let m0 = p.coast_mass_kg.unwrap_or_else(|| m(curve.total()));
    let acc = |_t: f64, h: f64, v: f64| p.accel(0.0, m0, h, v);
    advance(&acc, f64::INFINITY, &mut t, &mut y, &mut out, &mut next);
    Some(out)
}
