//! Where the RK4 steps fall: the thrust curve's segments with their burn steps, and the graded
//! coast mesh. The step counts are fixed per phase ([`super::Steps`]), so `h_S` and `t_S` are
//! smooth functions of `(m, K)` (`physics.md` §4).

use super::air::StageMass;
use super::rk4::Stages;

/// One linear segment of the thrust curve, with its hoisted constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Segment {
    /// Start time, s.
    pub(super) t0: f64,
    /// Duration, s (> 0; vertical steps are dropped).
    pub(super) dt: f64,
    /// Thrust at the start, N.
    pub(super) f0: f64,
    /// `dF/dt`, N/s.
    pub(super) slope: f64,
    /// Impulse delivered before the segment, N s.
    pub(super) i0: f64,
    /// RK4 steps on the segment.
    pub(super) steps: u32,
}

impl Segment {
    /// The length of the segment's steps over the part after `start` (s into it), or `None`
    /// if no length is left: a burn from liftoff at `start` takes no steps on this segment.
    #[inline(always)]
    pub(super) fn step_after(&self, start: f64) -> Option<f64> {
        let dt = (self.dt - start) / f64::from(self.steps);
        (dt > 0.0).then_some(dt)
    }

    /// Thrust and delivered impulse at `tau` into the segment.
    #[inline(always)]
    pub(super) fn thrust_impulse(&self, tau: f64) -> (f64, f64) {
        (
            self.f0 + self.slope * tau,
            self.i0 + tau * (self.f0 + 0.5 * self.slope * tau),
        )
    }

    /// The stage mass at `tau` into the segment of a rocket of liftoff mass `m` whose motor
    /// burns `mass_per_impulse` kg of propellant per N s (`m(t) = m - m_p I(t) / I_tot`).
    #[inline(always)]
    pub(super) fn stage_mass(&self, m: f64, mass_per_impulse: f64, tau: f64) -> StageMass {
        let (f, i) = self.thrust_impulse(tau);
        let inv_mass = 1.0 / (m - mass_per_impulse * i);
        StageMass {
            thrust_per_mass: f * inv_mass,
            inv_mass,
        }
    }
}

/// Growth of the coast steps of a rocket without drag: the last step is `1 + COAST_GROWTH_MIN`
/// times the first.
const COAST_GROWTH_MIN: f64 = 1.0;

/// The RK4 steps of a coast of duration `span` in `n` steps, growing geometrically so that each
/// step is a fixed share of the rocket's local time scale.
///
/// Right after burnout a fast rocket is slowed by drag as `v(t) ~ v_b / (1 + t / tau)`, with
/// the drag time scale `tau = m0 / (kd v_b)` (drag force `kd v^2`); the solution behaves like a
/// pole at `t = -tau`, for which steps proportional to `t + tau` are optimal, that is steps
/// growing geometrically by a factor `1 + span / tau` over the coast. Near the apex the motion
/// is nearly free fall and the large steps cost little accuracy. A rocket without drag still
/// gets steps growing by `1 + COAST_GROWTH_MIN`. Step `k` is `first ratio^k` long and the steps
/// add up to `span`. The mesh is a smooth function of `span` and `tau`, so `h_S` and `t_S` stay
/// smooth in `(m, K)` (`physics.md` §4); its accuracy is that of [`super::Steps::default`].
#[derive(Clone, Copy)]
pub(super) struct CoastMesh {
    first: f64,
    ratio: f64,
}

impl CoastMesh {
    /// The mesh of a coast of `span` seconds in `n` steps for a drag time scale `drag_time_s`
    /// (`> 0`, infinite without drag).
    pub(super) fn new(span: f64, n: u32, drag_time_s: f64) -> Self {
        let growth = COAST_GROWTH_MIN + span / drag_time_s;
        let q_minus_1 = (growth.ln_1p() / f64::from(n)).exp_m1();
        Self {
            first: span * q_minus_1 / growth,
            ratio: 1.0 + q_minus_1,
        }
    }

    /// A mesh of steps of zero length (a lane that rests).
    pub(super) const RESTING: Self = Self {
        first: 0.0,
        ratio: 1.0,
    };

    /// Length of the first step.
    #[inline(always)]
    pub(super) fn first(&self) -> f64 {
        self.first
    }

    /// Length of the step after one of length `dt`.
    #[inline(always)]
    pub(super) fn next(&self, dt: f64) -> f64 {
        dt * self.ratio
    }
}

/// One step of the burn of `N` lanes ([`BurnSteps`]), all on the same segment. With
/// `shared` (lanes of one mass) only lane 0 is filled and stands for every lane.
pub(super) struct BurnStep<'a, const N: usize> {
    /// The segment the step is on, the time into it where each lane's step starts, and what
    /// the stage masses need (liftoff masses, propellant per impulse).
    segment: &'a Segment,
    tau: [f64; N],
    m: [f64; N],
    mass_per_impulse: f64,
    shared: bool,
    /// Start and end of each lane's step, s from ignition.
    t_begin: [f64; N],
    t_end: [f64; N],
    /// Length of each lane's step and of the one after it, s.
    dt: [f64; N],
    dt_next: [f64; N],
    /// Each lane's stage masses at the start, middle and end of the step.
    stages: [Stages; N],
}

impl<const N: usize> BurnStep<'_, N> {
    /// The lane whose values lane `l` takes.
    #[inline(always)]
    fn of(&self, l: usize) -> usize {
        if self.shared { 0 } else { l }
    }

    /// Lane `l`'s step length, s.
    #[inline(always)]
    pub(super) fn dt(&self, l: usize) -> f64 {
        self.dt[self.of(l)]
    }

    /// The length of lane `l`'s next step, s.
    #[inline(always)]
    pub(super) fn dt_next(&self, l: usize) -> f64 {
        self.dt_next[self.of(l)]
    }

    /// Lane `l`'s stage masses at the start, middle and end of its step.
    #[inline(always)]
    pub(super) fn stages(&self, l: usize) -> Stages {
        self.stages[self.of(l)]
    }

    /// Start and end of lane `l`'s step, s from ignition.
    #[inline(always)]
    pub(super) fn times(&self, l: usize) -> (f64, f64) {
        let l = self.of(l);
        (self.t_begin[l], self.t_end[l])
    }

    /// The stage masses of lane `l` over the part of its step from `a` to `b` (s into it).
    pub(super) fn stages_between(&self, l: usize, a: f64, b: f64) -> Stages {
        let l = self.of(l);
        let at = |x: f64| {
            self.segment
                .stage_mass(self.m[l], self.mass_per_impulse, self.tau[l] + x)
        };
        [at(a), at(0.5 * (a + b)), at(b)]
    }
}

/// The steps of the burns of `N` lanes from liftoff: `steps` equal steps on each segment (on
/// the first, over the part after liftoff), the last ending exactly at the segment's end, so
/// every breakpoint of the curve is a step boundary. Iterates step `k` of `n` on segment `j`.
///
/// The lanes lift off on the same segment `j0` with steps left on it (so their burns take the
/// same number of steps), each at its own time `tau0[l]` into it and with its own liftoff mass;
/// lane `l`'s steps are those of a one-lane burn from its liftoff. With `shared` (all lanes of
/// one mass, lifting off together) lane 0 alone is computed and stands for the others.
pub(super) struct BurnSteps<'a, const N: usize> {
    segments: &'a [Segment],
    /// Liftoff masses, kg.
    m: [f64; N],
    shared: bool,
    mass_per_impulse: f64,
    j: usize,
    k: u32,
    n: u32,
    /// Where each lane's steps of segment `j` start (s into it), their length, and the first
    /// step's length after the segment.
    start: [f64; N],
    dt: [f64; N],
    dt_after: [f64; N],
    /// Each lane's stage mass at the start of step `k`.
    at_start: [StageMass; N],
}

impl<'a, const N: usize> BurnSteps<'a, N> {
    /// The steps from liftoff on segment `j0`, `tau0[l]` into it, for liftoff masses `m`
    /// (all equal if `shared`).
    pub(super) fn new(
        segments: &'a [Segment],
        (m, shared): ([f64; N], bool),
        mass_per_impulse: f64,
        (j0, tau0): (usize, [f64; N]),
    ) -> Self {
        let mut steps = Self {
            segments,
            m,
            shared,
            mass_per_impulse,
            j: j0,
            k: 0,
            n: 0,
            start: tau0,
            dt: [0.0; N],
            dt_after: [0.0; N],
            at_start: [StageMass::coast(1.0); N],
        };
        steps.enter(j0, tau0);
        steps
    }

    /// The lanes computed: lane 0 alone when all are the same.
    #[inline(always)]
    fn computed(&self) -> usize {
        if self.shared { 1 } else { N }
    }

    /// Starts segment `j` at `start[l]` into it for lane `l` (no steps if lane 0 has no
    /// length left; the lanes agree on that, see [`BurnSteps`]).
    #[inline(always)]
    fn enter(&mut self, j: usize, start: [f64; N]) {
        self.j = j;
        self.k = 0;
        self.n = 0;
        let Some(s) = self.segments.get(j) else {
            return;
        };
        if s.step_after(start[0]).is_none() {
            return;
        }
        self.n = s.steps;
        for (l, &start) in start.iter().enumerate().take(self.computed()) {
            let dt = s.step_after(start).unwrap_or(0.0);
            self.start[l] = start;
            self.dt[l] = dt;
            // The step length after segment `j` (whose steps are `dt` long): that of segment
            // `j + 1`, or `dt` after the last one (the coast then starts afresh).
            self.dt_after[l] = self
                .segments
                .get(j + 1)
                .map_or(dt, |next| next.dt / f64::from(next.steps));
            self.at_start[l] = s.stage_mass(self.m[l], self.mass_per_impulse, start);
        }
    }
}

impl<'a, const N: usize> Iterator for BurnSteps<'a, N> {
    type Item = BurnStep<'a, N>;

    #[inline(always)]
    fn next(&mut self) -> Option<BurnStep<'a, N>> {
        while self.k == self.n {
            if self.j >= self.segments.len() {
                return None;
            }
            self.enter(self.j + 1, [0.0; N]);
        }
        let s: &'a Segment = &self.segments[self.j];
        let k = self.k;
        let mut step = BurnStep {
            segment: s,
            tau: [0.0; N],
            m: self.m,
            mass_per_impulse: self.mass_per_impulse,
            shared: self.shared,
            t_begin: [0.0; N],
            t_end: [0.0; N],
            dt: [0.0; N],
            dt_next: [0.0; N],
            stages: [[StageMass::coast(1.0); 3]; N],
        };
        for l in 0..self.computed() {
            let (start, dt) = (self.start[l], self.dt[l]);
            let tau = start + f64::from(k) * dt;
            let (tau_e, dt_next) = if k + 1 == s.steps {
                (s.dt, self.dt_after[l])
            } else {
                (start + f64::from(k + 1) * dt, dt)
            };
            let end = s.stage_mass(self.m[l], self.mass_per_impulse, tau_e);
            step.stages[l] = [
                self.at_start[l],
                s.stage_mass(self.m[l], self.mass_per_impulse, tau + 0.5 * dt),
                end,
            ];
            self.at_start[l] = end;
            step.tau[l] = tau;
            step.t_begin[l] = s.t0 + tau;
            step.t_end[l] = s.t0 + tau_e;
            step.dt[l] = dt;
            step.dt_next[l] = dt_next;
        }
        self.k += 1;
        Some(step)
    }
}
