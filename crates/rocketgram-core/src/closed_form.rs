//! The Fehskens–Malewicki closed form (`fm` model, `physics.md` §3): constant thrust `F_avg`
//! for `t_B`, constant mass `m* = m0 + m_p/2` during the burn, `m0` after, constant `rho`, `g`.
//!
//! Every formula is written as its vacuum value times a factor that tends to 1 as `K -> 0`
//! (`tanh x / x`, `ln cosh x / x^2`, `atan y / y`, `ln(1 + y^2) / y^2`), each evaluated without
//! cancellation for small arguments and without overflow for huge ones, so `K = 0`, tiny and huge
//! `K` all give finite, accurate results.

use std::f64::consts::LN_2;

/// `ln cosh x` without overflow or cancellation.
#[must_use]
pub fn ln_cosh(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 {
        // cosh x - 1 = 2 sinh^2(x/2), exact in floating point for small x.
        let s = (0.5 * x).sinh();
        (2.0 * s * s).ln_1p()
    } else {
        x - LN_2 + (-2.0 * x).exp().ln_1p()
    }
}

/// `tanh x / x` (1 at 0).
fn tanh_over_x(x: f64) -> f64 {
    if x < 1e-5 {
        1.0 - x * x / 3.0
    } else {
        x.tanh() / x
    }
}

/// `ln cosh x / x^2` (1/2 at 0).
fn ln_cosh_over_x2(x: f64) -> f64 {
    if x < 1e-4 {
        let x2 = x * x;
        0.5 - x2 / 12.0 + x2 * x2 / 45.0
    } else {
        ln_cosh(x) / x / x
    }
}

/// `atan y / y` (1 at 0).
fn atan_over_y(y: f64) -> f64 {
    if y < 1e-5 {
        1.0 - y * y / 3.0
    } else {
        y.atan() / y
    }
}

/// `ln(1 + y^2) / y^2` (1 at 0), also for `y^2` beyond the range of `f64`.
fn ln1p_sq_over_sq(y: f64) -> f64 {
    if y < 1e-5 {
        1.0 - 0.5 * y * y
    } else if y > 1e100 {
        2.0 * y.ln() / y / y
    } else {
        (y * y).ln_1p() / (y * y)
    }
}

/// Burn phase at constant thrust and mass from rest: `(v_B, h_B)`, or `None` when
/// `thrust/mass <= g` (no liftoff).
///
/// `v_B = (b/a) tanh(a b t_B)`, `h_B = ln cosh(a b t_B) / a^2` with `a = sqrt(K/(2m))`,
/// `b = sqrt(F/m - g)`.
#[must_use]
pub fn burn(
    thrust_n: f64,
    mass_kg: f64,
    k_kg_m: f64,
    g_m_s2: f64,
    burn_time_s: f64,
) -> Option<(f64, f64)> {
    let b2 = thrust_n / mass_kg - g_m_s2;
    if b2.is_nan() || b2 <= 0.0 {
        return None;
    }
    let x = (k_kg_m / (2.0 * mass_kg)).sqrt() * b2.sqrt() * burn_time_s;
    let v_b = b2 * burn_time_s * tanh_over_x(x);
    let h_b = b2 * burn_time_s * burn_time_s * ln_cosh_over_x2(x);
    Some((v_b, h_b))
}

/// Coast from upward velocity `v_b >= 0` to the apex at constant mass: `(t_S - t_B, h_S - h_B)`.
///
/// `t_S - t_B = atan(a v_B / b) / (a b)`, `h_S - h_B = (m/K) ln(1 + K v_B^2 / (2 m g))` with
/// `a = sqrt(K/(2m))`, `b = sqrt(g)`.
#[must_use]
pub fn coast(v_b: f64, mass_kg: f64, k_kg_m: f64, g_m_s2: f64) -> (f64, f64) {
    let v_b = v_b.max(0.0);
    let y = (k_kg_m / (2.0 * mass_kg * g_m_s2)).sqrt() * v_b;
    let dt = v_b / g_m_s2 * atan_over_y(y);
    let dh = v_b * v_b / (2.0 * g_m_s2) * ln1p_sq_over_sq(y);
    (dt, dh)
}

/// `atanh y / y` (1 at 0), for `0 <= y < 1`.
fn atanh_over_y(y: f64) -> f64 {
    if y < 1e-5 {
        1.0 + y * y / 3.0
    } else {
        y.atanh() / y
    }
}

/// `-ln(1 - y^2) / y^2` (1 at 0), for `0 <= y < 1`.
fn neg_ln1m_sq_over_sq(y: f64) -> f64 {
    if y < 1e-5 {
        1.0 + 0.5 * y * y
    } else {
        -(-y * y).ln_1p() / (y * y)
    }
}

/// Back from a falling state at speed `u >= 0` to the apex it passed, at constant mass, `g`
/// and drag: `(t - t_S, h_S - h)`, or `None` at or above the terminal speed.
///
/// Backwards in time `du/ds = -(g - a^2 u^2)` with `a = sqrt(K/(2m))`, so
/// `t - t_S = atanh(a u / b) / (a b)` and `h_S - h = -(m/K) ln(1 - K u^2 / (2 m g))`, `b = sqrt(g)`.
#[must_use]
pub fn fall_since_apex(u: f64, mass_kg: f64, k_kg_m: f64, g_m_s2: f64) -> Option<(f64, f64)> {
    // Not `max`: a NaN speed must stay NaN and give `None`.
    let u = if u < 0.0 { 0.0 } else { u };
    let y = (k_kg_m / (2.0 * mass_kg * g_m_s2)).sqrt() * u;
    if y.is_nan() || y >= 1.0 {
        return None;
    }
    let dt = u / g_m_s2 * atanh_over_y(y);
    let dh = u * u / (2.0 * g_m_s2) * neg_ln1m_sq_over_sq(y);
    Some((dt, dh))
}

/// State `tau` seconds into a coast from upward velocity `v_b` at constant mass:
/// `(v, h - h_B)`, with `v = (b/a) tan(phi - a b tau)`, `phi = atan(a v_B / b)`, and
/// `h - h_B = ln(cos x + (a v_B/b) sin x) / a^2`, `x = a b tau` (vacuum formulas at `K = 0`).
#[must_use]
pub fn coast_state(v_b: f64, mass_kg: f64, k_kg_m: f64, g_m_s2: f64, tau: f64) -> (f64, f64) {
    let a = (k_kg_m / (2.0 * mass_kg)).sqrt();
    if a.is_nan() || a <= 0.0 {
        return (v_b - g_m_s2 * tau, tau * (v_b - 0.5 * g_m_s2 * tau));
    }
    let b = g_m_s2.sqrt();
    let y = a * v_b / b;
    let x = a * b * tau;
    let v = b / a * (y.atan() - x).tan();
    let s = (0.5 * x).sin();
    let dh = (y * x.sin() - 2.0 * s * s).ln_1p() / (a * a);
    (v, dh)
}

/// The whole `fm` flight: `(v_B, h_B, t_S, h_S)` for a liftoff mass `m`, propellant `m_p`,
/// total impulse and burn time; `None` when `F_avg/m* <= g`.
#[must_use]
pub fn fm_flight(
    liftoff_mass_kg: f64,
    propellant_mass_kg: f64,
    total_impulse_ns: f64,
    burn_time_s: f64,
    k_kg_m: f64,
    g_m_s2: f64,
) -> Option<(f64, f64, f64, f64)> {
    let m0 = liftoff_mass_kg - propellant_mass_kg;
    let m_star = liftoff_mass_kg - 0.5 * propellant_mass_kg;
    let (v_b, h_b) = burn(
        total_impulse_ns / burn_time_s,
        m_star,
        k_kg_m,
        g_m_s2,
        burn_time_s,
    )?;
    let (dt, dh) = coast(v_b, m0, k_kg_m, g_m_s2);
    Some((v_b, h_b, burn_time_s + dt, h_b + dh))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_cosh_matches_direct_formula_where_that_is_safe() {
        for x in [0.1, 0.5, 0.999, 1.0, 2.0, 10.0, 300.0] {
            let direct = f64::cosh(x).ln();
            assert!((ln_cosh(x) / direct - 1.0).abs() < 1e-13, "{x}");
        }
        // Large x: cosh overflows, ln cosh x = x - ln 2.
        assert_eq!(ln_cosh(1e6), 1e6 - LN_2);
        // Small x: ln cosh x = x^2/2 - x^4/12.
        let x: f64 = 1e-6;
        assert!((ln_cosh(x) / (x * x / 2.0 - x.powi(4) / 12.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn vacuum_limit_is_exact_at_k_zero() {
        // F/m - g = 90.19335, t_B = 2: v_B = b^2 t_B, h_B = b^2 t_B^2/2.
        let (v, h) = burn(100.0, 1.0, 0.0, 9.80665, 2.0).unwrap();
        let b2 = 100.0 - 9.80665;
        assert_eq!(v, b2 * 2.0);
        assert_eq!(h, b2 * 4.0 / 2.0);
        let (dt, dh) = coast(v, 0.8, 0.0, 9.80665);
        assert_eq!(dt, v / 9.80665);
        assert_eq!(dh, v * v / (2.0 * 9.80665));
    }

    #[test]
    fn tiny_k_approaches_vacuum_smoothly() {
        let (v0, h0) = burn(100.0, 1.0, 0.0, 9.81, 2.0).unwrap();
        let (v, h) = burn(100.0, 1.0, 1e-14, 9.81, 2.0).unwrap();
        assert!(v < v0 && (v / v0 - 1.0).abs() < 1e-9);
        assert!(h < h0 && (h / h0 - 1.0).abs() < 1e-9);
        // Series of the coast: dh = v^2/(2g) (1 - y^2/2 + y^4/3), y^2 = K v^2/(2 m g).
        let k = 1e-9;
        let (_, dh) = coast(100.0, 1.0, k, 9.81);
        let y2 = k * 1e4 / (2.0 * 9.81);
        assert!((dh / (1e4 / (2.0 * 9.81) * (1.0 - 0.5 * y2 + y2 * y2 / 3.0)) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn huge_k_gives_terminal_velocity() {
        // Drag-dominated: v_B -> b/a = sqrt(2 (F - m g)/K).
        let k = 1e12;
        let (v, h) = burn(100.0, 1.0, k, 9.81, 2.0).unwrap();
        let terminal = (2.0 * (100.0 - 9.81) / k).sqrt();
        assert!((v / terminal - 1.0).abs() < 1e-12);
        assert!((h / (terminal * 2.0) - 1.0).abs() < 1e-6);
        let (dt, dh) = coast(v, 1.0, k, 9.81);
        assert!(dt.is_finite() && dh.is_finite() && dt > 0.0 && dh > 0.0);
        let (dt, dh) = coast(1e3, 1e-3, 1e300, 9.81);
        assert!(dt.is_finite() && dh.is_finite() && dh > 0.0);
    }

    #[test]
    fn fall_since_apex_retraces_the_coast_state() {
        // From the apex of a coast, fall for tau: coast_state gives the falling state only on
        // the way up, so integrate the fall by the closed form of the descent instead:
        // v = -(b/a) tanh(a b tau), h_S - h = ln cosh(a b tau) / a^2.
        let (m, k, g): (f64, f64, f64) = (1.5, 0.02, 9.80665);
        let (a, b) = ((k / (2.0 * m)).sqrt(), g.sqrt());
        for tau in [1e-7, 0.01, 0.5, 3.0] {
            let x = a * b * tau;
            let u = b / a * x.tanh();
            let drop = ln_cosh(x) / (a * a);
            let (dt, dh) = fall_since_apex(u, m, k, g).unwrap();
            assert!((dt / tau - 1.0).abs() < 1e-12, "{tau}: {dt}");
            assert!((dh / drop - 1.0).abs() < 1e-9, "{tau}: {dh} vs {drop}");
        }
        // Vacuum: t = u/g, h = u^2/(2g); at or beyond the terminal speed there is no apex.
        let (dt, dh) = fall_since_apex(9.80665, 1.0, 0.0, 9.80665).unwrap();
        assert!(dt == 1.0 && (dh / (0.5 * 9.80665) - 1.0).abs() < 1e-15);
        assert!(fall_since_apex(1.000_001 * b / a, m, k, g).is_none());
        assert!(fall_since_apex(f64::NAN, m, k, g).is_none());
    }

    #[test]
    fn no_liftoff_when_thrust_does_not_exceed_weight() {
        assert!(burn(9.81, 1.0, 0.1, 9.81, 1.0).is_none());
        assert!(burn(5.0, 1.0, 0.0, 9.81, 1.0).is_none());
        assert!(fm_flight(2.0, 0.5, 10.0, 1.0, 0.01, 9.81).is_none());
    }
}
