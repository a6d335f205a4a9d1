//! The three RK4 kernels of `h' = v`, `v' = F/m - g(h) - kd(h, v) v|v| / m`, one per
//! [`StageAir`](super::air::StageAir): exact air at every stage, constant air in a short
//! dependency chain, and linearised air for `N` lanes at once as structure of arrays.
//!
//! Each takes the stage masses `(F/m, 1/m)` at the start, middle and end of the step. All three
//! are classic RK4 (fourth order); they differ only in how the air is evaluated. A lane of the
//! `N`-lane kernel performs exactly the operations of the one-lane call, so lanes are
//! bit-identical to single flights (test `lockstep_lanes_are_bit_identical_to_single_apex_calls`).

use super::air::{Environment, LinearAir, StageMass, acceleration};

/// The start, middle and end stage masses of one step.
pub(super) type Stages = [StageMass; 3];

impl<const STANDARD_AIR: bool> Environment<'_, STANDARD_AIR> {
    /// Classic RK4 from `(h, v)` over `dt` with the air evaluated exactly at every stage: with
    /// a drag shape, and for the two parts of a coast step split at a layer boundary.
    #[inline(always)]
    pub(super) fn step_exact(
        &self,
        (h, v): (f64, f64),
        dt: f64,
        [start, mid, end]: Stages,
    ) -> (f64, f64) {
        let hd = 0.5 * dt;
        let k1 = self.accel(h, v, start);
        let v2 = v + hd * k1;
        let k2 = self.accel(h + hd * v, v2, mid);
        let v3 = v + hd * k2;
        let k3 = self.accel(h + hd * v2, v3, mid);
        let v4 = v + dt * k3;
        let k4 = self.accel(h + dt * v3, v4, end);
        (
            h + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
            v + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4),
        )
    }

    /// RK4 in constant air and gravity, where nothing depends on the height and the four
    /// stages form one chain of dependent operations through the velocity. Each stage's
    /// velocity is written as `(v + c a) - (c kd/m) v|v|` with `a = F/m - g`: the thrust,
    /// gravity and drag terms are ready before the velocity they multiply, so a stage adds four
    /// dependent operations (`|v|`, two multiplications, a subtraction) instead of seven.
    #[inline(always)]
    pub(super) fn step_constant_air(
        &self,
        (h, v): (f64, f64),
        dt: f64,
        [start, mid, end]: Stages,
    ) -> (f64, f64) {
        let (hd, sixth) = (0.5 * dt, dt / 6.0);
        // `(F/m - g, kd/m)` of a stage.
        let terms = |s: StageMass| (s.thrust_per_mass - self.g0, self.drag_factor * s.inv_mass);
        let sq = |v: f64| v * v.abs();
        let ((a1, c1), (a2, c2), (a4, c4)) = (terms(start), terms(mid), terms(end));
        let s1 = sq(v);
        let v2 = (v + hd * a1) - (hd * c1) * s1;
        let s2 = sq(v2);
        let v3 = (v + hd * a2) - (hd * c2) * s2;
        let s3 = sq(v3);
        let v4 = (v + dt * a2) - (dt * c2) * s3;
        let s4 = sq(v4);
        let (k1, k2, k3) = (a1 - c1 * s1, a2 - c2 * s2, a2 - c2 * s3);
        (
            h + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4),
            (v + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + a4)) - (sixth * c4) * s4,
        )
    }
}

/// [`LinearAir`] of `N` lanes as structure of arrays: `[h, g, dg, kd, dkd]`, each `[f64; N]`.
type LinearAirLanes<const N: usize> = [[f64; N]; 5];

/// The air of the current RK4 step of `N` lanes (see [`StepAir::step`]): `(g, kd)` at the
/// start, and the linearisations about the predicted heights of the middle and end stages.
#[derive(Clone, Copy)]
pub(super) struct StepAir<const N: usize> {
    start: [(f64, f64); N],
    mid: LinearAirLanes<N>,
    end: LinearAirLanes<N>,
}

impl<const N: usize> StepAir<N> {
    fn lanes(air: [LinearAir; N]) -> LinearAirLanes<N> {
        [
            air.map(|a| a.h),
            air.map(|a| a.g),
            air.map(|a| a.dg),
            air.map(|a| a.kd),
            air.map(|a| a.dkd),
        ]
    }

    /// The air of first steps from `(h, v)` over `dt`, exact at the stage heights.
    pub(super) fn new<const STANDARD_AIR: bool>(
        envs: &[Environment<'_, STANDARD_AIR>; N],
        h: &[f64; N],
        v: &[f64; N],
        dt: &[f64; N],
    ) -> Self {
        let start: [LinearAir; N] = std::array::from_fn(|l| envs[l].linear_air(h[l]));
        Self {
            start: start.map(|a| (a.g, a.kd)),
            mid: Self::lanes(std::array::from_fn(|l| {
                envs[l].linear_air(h[l] + 0.5 * dt[l] * v[l])
            })),
            end: Self::lanes(std::array::from_fn(|l| {
                envs[l].linear_air(h[l] + dt[l] * v[l])
            })),
        }
    }

    /// Lane `l` copied from lane `from` of `other`.
    pub(super) fn set_lane_from<const M: usize>(
        &mut self,
        l: usize,
        other: &StepAir<M>,
        from: usize,
    ) {
        self.start[l] = other.start[from];
        for q in 0..5 {
            self.mid[q][l] = other.mid[q][from];
            self.end[q][l] = other.end[q][from];
        }
    }

    /// One RK4 step of `N` lanes in linearised air: gravity and density linearised about the
    /// middle and the end of the step (`h + v dt/2`, `h + v dt`), the start taking the previous
    /// step's end linearisation at the new height. The lookups for the next step happen one
    /// step ahead, at heights predicted from this step's start and first stage
    /// (`h + dt v + dt^2 k1 / 2`), so a lookup overlaps the rest of the step instead of sitting
    /// on its chain of dependent stages. The linearisation's neglected second-order term is of
    /// the method's own order `O(dt^4)`, and the result stays a smooth function of the inputs;
    /// the error bound of the whole flight is that of [`super::Steps::default`]. The lanes'
    /// arithmetic runs in plain loops over arrays (partly vectorised), the table lookups lane
    /// by lane; `air` is updated for the next step, `dt_next` long. `stages(l)` are lane `l`'s
    /// stage masses.
    #[inline(always)]
    pub(super) fn step<const STANDARD_AIR: bool>(
        &mut self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        (h, v): (&mut [f64; N], &mut [f64; N]),
        (dt, dt_next): (&[f64; N], &[f64; N]),
        stages: impl Fn(usize) -> Stages,
    ) {
        let acc = acceleration;
        let at = |a: &LinearAirLanes<N>, l: usize, x: f64| {
            let d = x - a[0][l];
            (a[1][l] + a[2][l] * d, a[3][l] + a[4][l] * d)
        };
        let (mut z_mid, mut z_end) = ([0.0; N], [0.0; N]);
        for l in 0..N {
            let [start, mid, end] = stages(l);
            let (h0, v0, dt, hd) = (h[l], v[l], dt[l], 0.5 * dt[l]);
            let k1 = acc(self.start[l], start, v0);
            let h_pred = (dt * v0 + (hd * dt) * k1) + h0;
            let v_pred = v0 + dt * k1;
            z_mid[l] = h_pred + (0.5 * dt_next[l]) * v_pred;
            z_end[l] = h_pred + dt_next[l] * v_pred;
            let p2 = h0 + hd * v0;
            let p4 = h0 + dt * v0;
            let v2 = v0 + hd * k1;
            let k2 = acc(at(&self.mid, l, p2), mid, v2);
            let v3 = v0 + hd * k2;
            let k3 = acc(at(&self.mid, l, p2 + hd * hd * k1), mid, v3);
            let v4 = v0 + dt * k3;
            let k4 = acc(at(&self.end, l, p4 + dt * hd * k2), end, v4);
            h[l] = h0 + dt / 6.0 * (v0 + 2.0 * v2 + 2.0 * v3 + v4);
            v[l] = v0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            self.start[l] = at(&self.end, l, h[l]);
        }
        self.mid = Self::lanes(std::array::from_fn(|l| envs[l].linear_air(z_mid[l])));
        self.end = Self::lanes(std::array::from_fn(|l| envs[l].linear_air(z_end[l])));
    }
}
