//! Quantities of one flight that the engine's apex record does not carry, read from its sampled
//! trajectory ([`crate::FlightModel::simulate`] with `trajectory = true`): the velocity at the
//! end of the launch rail and the largest acceleration.
//!
//! The trajectory holds every integration node with its height, velocity and acceleration, so
//! between two nodes the height is the cubic Hermite interpolant of `(h, v)` and the velocity
//! that of `(v, a)`: the rail exit is found on the height cubic (bisection, monotone in the
//! climb) and its velocity read from the velocity cubic, an `O(dt^4)` interpolation (test
//! `rail_exit_matches_the_closed_form` in `tests/it/guide.rs`: constant thrust and mass with
//! drag, against `v = (b/a) tanh(acosh(exp(a^2 L)))`, within 1e-6 relative).

use crate::flight::Sample;

/// Cubic Hermite interpolant on `[0, dt]` of a value `y` with slope `dy` at both ends, at `tau`.
pub(crate) fn hermite(y0: f64, dy0: f64, y1: f64, dy1: f64, dt: f64, tau: f64) -> f64 {
    let s = tau / dt;
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * dt * dy0
        + (-2.0 * s3 + 3.0 * s2) * y1
        + (s3 - s2) * dt * dy1
}

/// Height and velocity between the nodes `a` and `b`, `tau` after `a`: the cubic Hermite
/// interpolants of `(h, v)` and `(v, a)` (module docs).
pub(crate) fn state_between(a: &Sample, b: &Sample, tau: f64) -> (f64, f64) {
    let dt = b.time_s - a.time_s;
    (
        hermite(a.h_m, a.v_m_s, b.h_m, b.v_m_s, dt, tau),
        hermite(a.v_m_s, a.a_m_s2, b.v_m_s, b.a_m_s2, dt, tau),
    )
}

/// Where the trajectory first climbs through `height`: `(i, tau)` with the crossing `tau`
/// after node `i - 1`, before node `i`, by bisection on the height cubic (monotone in the
/// climb), or `(0, 0)` if the first node is already that high; `None` if the flight never
/// climbs that high.
pub(crate) fn climb_through(trajectory: &[Sample], height: f64) -> Option<(usize, f64)> {
    let i = trajectory.iter().position(|s| s.h_m >= height)?;
    if i == 0 {
        return Some((0, 0.0));
    }
    let (a, b) = (&trajectory[i - 1], &trajectory[i]);
    let dt = b.time_s - a.time_s;
    let h = |tau: f64| hermite(a.h_m, a.v_m_s, b.h_m, b.v_m_s, dt, tau);
    let (mut lo, mut hi) = (0.0, dt);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if h(mid) < height {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((i, 0.5 * (lo + hi)))
}

/// The velocity at which the rocket has climbed `rail_m` above the pad, m/s: the first node
/// pair that brackets the height, interpolated as in the module docs ([`climb_through`]).
/// `None` if the flight never climbs that high (or `rail_m` is not above 0).
#[must_use]
pub fn rail_exit_velocity_m_s(trajectory: &[Sample], rail_m: f64) -> Option<f64> {
    if rail_m <= 0.0 {
        return None;
    }
    let (i, tau) = climb_through(trajectory, rail_m)?;
    if i == 0 {
        return Some(trajectory[0].v_m_s);
    }
    let (a, b) = (&trajectory[i - 1], &trajectory[i]);
    if b.time_s - a.time_s <= 0.0 {
        return Some(b.v_m_s);
    }
    Some(state_between(a, b, tau).1)
}

/// The largest acceleration at a node of the trajectory, m/s^2 (0 for an empty one). Every
/// thrust-curve breakpoint is a node, so the peak of a piecewise-linear thrust is one.
#[must_use]
pub fn max_acceleration_m_s2(trajectory: &[Sample]) -> f64 {
    trajectory.iter().map(|s| s.a_m_s2).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, h: f64, v: f64, a: f64) -> Sample {
        Sample {
            time_s: t,
            h_m: h,
            v_m_s: v,
            a_m_s2: a,
            mass_kg: 1.0,
            mach: 0.0,
        }
    }

    #[test]
    fn hermite_is_exact_for_cubics() {
        // h = t^3: slope 3 t^2; on [1, 2]: h(1.5) = 3.375.
        let y = hermite(1.0, 3.0, 8.0, 12.0, 1.0, 0.5);
        assert!((y - 3.375).abs() < 1e-14);
    }

    #[test]
    fn rail_exit_on_uniform_acceleration_is_exact() {
        // a = 20 m/s^2 from rest: h = 10 t^2, v = 20 t; nodes every 0.1 s. At h = 1.5 m:
        // t = sqrt(0.15), v = 20 sqrt(0.15).
        let traj: Vec<Sample> = (0..10)
            .map(|i| {
                let t = f64::from(i) * 0.1;
                sample(t, 10.0 * t * t, 20.0 * t, 20.0)
            })
            .collect();
        let v = rail_exit_velocity_m_s(&traj, 1.5).unwrap();
        assert!((v - 20.0 * 0.15f64.sqrt()).abs() < 1e-12, "{v}");
        assert_eq!(rail_exit_velocity_m_s(&traj, 100.0), None);
        assert_eq!(rail_exit_velocity_m_s(&traj, 0.0), None);
        assert_eq!(max_acceleration_m_s2(&traj), 20.0);
    }
}
