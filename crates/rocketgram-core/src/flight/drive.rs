//! The one flight driver: liftoff, the fixed-step burn, the Newton search for the apex over the
//! fixed-step coast (`physics.md` §3–4), for `N` rockets of the same liftoff mass in lockstep.
//! A single flight is the one-lane case (`N = 1`), which alone can also record its trajectory.
//!
//! Lanes share the liftoff, the burn steps and the stage masses; each has its own drag, coast
//! steps and Newton iterations. The RK4 chain of one flight is latency-bound, so `N`
//! independent chains interleave and fill the pipeline. Every lane performs exactly the
//! operations of a one-lane flight with its `(m, K)`, so lanes are bit-identical to single
//! flights (test `lockstep_lanes_are_bit_identical_to_single_apex_calls`).

use super::air::{Environment, StageAir, StageMass};
use super::kinks::{Kinks, bracket, first_upward_root};
use super::mesh::{BurnSteps, CoastMesh};
use super::model::FlightModel;
use super::outputs::{Apex, FlightStatus, Sample};
use super::rk4::{Stages, StepAir};
use crate::closed_form;
use crate::error::{Error, Result};

/// Maximum Newton iterations of the apex search.
const MAX_NEWTON: u32 = 50;
/// Convergence of the apex time, s.
const APEX_TOL_S: f64 = 1e-10;
/// Largest accepted drag rate `K |v| dt / m` of one RK4 step. RK4 is stable on the negative
/// real axis up to 2.785; beyond 1 its error is no longer small, and a rocket this draggy is no
/// model rocket (K = 20 kg/m on 0.7 kg reaches it). Densities above the site are lower than at
/// the site, so the site `K` bounds the rate in every model.
const MAX_DRAG_RATE: f64 = 1.0;
/// The apex search accepts a coast integration once the rest to the apex, continued by the
/// closed form ([`FlightModel::local_coast`]), is at most this share of the coast; the closed
/// form's error is then below 1e-12 s (see [`FlightModel::fine_next`]).
const ACCEPT_SHARE: f64 = 0.03;

/// How the RK4 stages evaluate the air, as a type: the driver is compiled once per kind, with
/// the other kinds' branches removed.
pub(super) trait StageKernel {
    /// The kind.
    const AIR: StageAir;
}

/// [`StageAir::Constant`].
pub(super) struct ConstantAirSteps;
/// [`StageAir::Linearised`].
pub(super) struct LinearisedAirSteps;
/// [`StageAir::Exact`].
pub(super) struct ExactAirSteps;

impl StageKernel for ConstantAirSteps {
    const AIR: StageAir = StageAir::Constant;
}
impl StageKernel for LinearisedAirSteps {
    const AIR: StageAir = StageAir::Linearised;
}
impl StageKernel for ExactAirSteps {
    const AIR: StageAir = StageAir::Exact;
}

/// Collects the trajectory of a one-lane flight, or nothing (the hot path).
pub(super) trait Recorder {
    /// Whether anything is recorded (a constant, so the hot path carries no sample code).
    const ON: bool;
    /// Records a sample.
    fn push(&mut self, s: Sample);
}

impl Recorder for () {
    const ON: bool = false;
    fn push(&mut self, _: Sample) {}
}

impl Recorder for Vec<Sample> {
    const ON: bool = true;
    fn push(&mut self, s: Sample) {
        Vec::push(self, s);
    }
}

/// Maxima of the burn so far.
#[derive(Debug, Clone, Copy, Default)]
struct BurnMax {
    max_v: f64,
    /// Largest Mach number of the nodes evaluated so far (see [`BurnMax::settled`]).
    max_mach: f64,
    max_h: f64,
    t_max_h: f64,
    /// `(h, v)` of the latest candidate node whose Mach number is not evaluated yet; it is at
    /// least that of every candidate dropped unevaluated since the last evaluation.
    pending: (f64, f64),
}

impl BurnMax {
    /// The maxima with the pending node's Mach number included (the burn is over).
    #[inline(always)]
    fn settled<const STANDARD_AIR: bool>(mut self, env: &Environment<'_, STANDARD_AIR>) -> Self {
        let (h, v) = self.pending;
        self.max_mach = self.max_mach.max(env.mach(h, v));
        self
    }
}

/// State at the end of the burn phase.
#[derive(Debug, Clone, Copy)]
struct Burnout {
    status: FlightStatus,
    h: f64,
    v: f64,
    max: BurnMax,
}

impl Burnout {
    /// Burnout reached at `(h, v)`: an apex follows if the rocket is still climbing.
    fn at_end(h: f64, v: f64, max: BurnMax) -> Self {
        let status = if v > 0.0 {
            FlightStatus::Apex
        } else {
            FlightStatus::SinksBeforeBurnout
        };
        Self { status, h, v, max }
    }
}

/// The apex `(t_S, h_S)` of one lane and the end time of its last integrated coast (`t_B` if
/// none: the coast was exact).
type ApexFound = (f64, f64, f64);

/// The outcome of one Newton pass of the apex search.
enum FineStep {
    /// Integrate again to this end time.
    Again(f64),
    /// Converged (or failed).
    Done(Result<ApexFound>),
}

impl FlightModel {
    /// The apexes of `N` rockets of liftoff masses `m` in the environments `envs` (one per
    /// `K`), with the trajectory of lane 0 recorded into `rec` (only with `N = 1`). Lanes of
    /// different masses fly in lockstep when they lift off on the same thrust segment with
    /// steps left on it (then their burns take the same number of steps); otherwise each lane
    /// flies alone. Either way every lane is the one-lane flight of its `(m, K)`.
    pub(super) fn fly<const STANDARD_AIR: bool, K: StageKernel, const N: usize, R: Recorder>(
        &self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        m: [f64; N],
        rec: &mut R,
    ) -> [Result<Apex>; N] {
        debug_assert!(
            !R::ON || N == 1,
            "only a single flight records a trajectory"
        );
        // Liftoff depends on the mass and the pad gravity only.
        let shared = m.iter().all(|x| x.to_bits() == m[0].to_bits());
        let g_pad = envs[0].gravity(0.0);
        let first = self.liftoff(m[0], g_pad);
        let liftoffs: [Option<(usize, f64)>; N] = if shared {
            [first; N]
        } else {
            std::array::from_fn(|l| self.liftoff(m[l], g_pad))
        };
        let steps_from = |lo: Option<(usize, f64)>| {
            lo.map(|(j, tau)| (j, self.segments[j].step_after(tau).is_some()))
        };
        if N > 1
            && liftoffs
                .iter()
                .any(|&lo| steps_from(lo) != steps_from(first))
        {
            return std::array::from_fn(|l| {
                let [apex] = self.fly::<STANDARD_AIR, K, 1, ()>(
                    std::array::from_ref(&envs[l]),
                    [m[l]],
                    &mut (),
                );
                apex
            });
        }
        let ttw: [f64; N] = std::array::from_fn(|l| self.thrust_to_weight(m[l]));
        let Some((j0, _)) = first else {
            if R::ON {
                self.pad_samples(m[0], self.burn_time_s, rec);
            }
            return std::array::from_fn(|l| {
                Ok(Apex::grounded(
                    FlightStatus::NoLiftoff,
                    self.burn_time_s,
                    ttw[l],
                ))
            });
        };
        let tau0: [f64; N] = std::array::from_fn(|l| liftoffs[l].map_or(0.0, |(_, tau)| tau));
        let t_0: [f64; N] = std::array::from_fn(|l| self.segments[j0].t0 + tau0[l]);
        if R::ON {
            self.pad_samples(m[0], t_0[0], rec);
        }
        let burns = self.burn::<STANDARD_AIR, K, N, R>(envs, (&m, shared), (j0, &tau0), rec);
        let m0: [f64; N] = std::array::from_fn(|l| m[l] - self.propellant_mass_kg);
        let flying: [bool; N] =
            std::array::from_fn(|l| matches!(&burns[l], Ok(b) if b.status == FlightStatus::Apex));
        let hb: [f64; N] = std::array::from_fn(|l| burns[l].as_ref().map_or(0.0, |b| b.h));
        let vb: [f64; N] = std::array::from_fn(|l| burns[l].as_ref().map_or(0.0, |b| b.v));
        let mut searches = self.apex_search::<STANDARD_AIR, K, N>(envs, &m0, (&hb, &vb), flying);
        if R::ON
            && flying[0]
            && let Ok(found) = searches[0]
            && let Err(e) = self.coast_samples::<STANDARD_AIR, K, R>(
                &envs[0],
                m0[0],
                (hb[0], vb[0]),
                found,
                rec,
            )
        {
            searches[0] = Err(e);
        }
        let mut out: [Result<Apex>; N] =
            std::array::from_fn(|_| Ok(Apex::grounded(FlightStatus::NoLiftoff, 0.0, 0.0)));
        for (l, (burn, o)) in burns.into_iter().zip(out.iter_mut()).enumerate() {
            *o = burn.and_then(|b| {
                let mut apex = self.apex_at_burnout(t_0[l], ttw[l], &b);
                if flying[l] {
                    let (t_s, h_s, _) = std::mem::replace(&mut searches[l], Ok((0.0, 0.0, 0.0)))?;
                    apex.t_s = t_s;
                    apex.h_s = h_s;
                }
                Ok(apex)
            });
        }
        out
    }

    /// Liftoff: the segment and the time into it where thrust first exceeds weight.
    ///
    /// On a linear segment `F - m g = a tau^2 + b tau + c` exactly (the mass is quadratic).
    fn liftoff(&self, m: f64, g_pad: f64) -> Option<(usize, f64)> {
        let cm = self.mass_per_impulse;
        for (j, s) in self.segments.iter().enumerate() {
            let c = s.f0 - g_pad * (m - cm * s.i0);
            if c > 0.0 {
                return Some((j, 0.0));
            }
            let a = 0.5 * g_pad * cm * s.slope;
            let b = s.slope + g_pad * cm * s.f0;
            if let Some(tau) = first_upward_root(a, b, c, s.dt) {
                return Some((j, tau));
            }
        }
        None
    }

    /// The apex record at burnout (`t_s`, `h_s`: the highest node so far).
    fn apex_at_burnout(&self, t_0: f64, thrust_to_weight: f64, b: &Burnout) -> Apex {
        Apex {
            status: b.status,
            t_0,
            t_b: self.burn_time_s,
            h_b: b.h,
            v_b: b.v,
            t_s: b.max.t_max_h,
            h_s: b.max.max_h,
            max_velocity_m_s: b.max.max_v,
            max_mach: b.max.max_mach,
            thrust_to_weight,
        }
    }

    /// Samples of the rocket resting on the pad from ignition to `t_end`.
    fn pad_samples<R: Recorder>(&self, m: f64, t_end: f64, rec: &mut R) {
        let mut push = |t: f64| {
            rec.push(Sample {
                time_s: t,
                h_m: 0.0,
                v_m_s: 0.0,
                a_m_s2: 0.0,
                mass_kg: m - self.mass_per_impulse * self.impulse_at(t),
                mach: 0.0,
            });
        };
        push(0.0);
        if t_end > 0.0 {
            push(t_end);
        }
    }

    /// RK4 over the burn of `N` lanes of liftoff masses `m` from liftoff (segment `j0`,
    /// `tau0[l]` into it) to burnout: each lane's burnout, or its error. With `shared` (all
    /// masses equal) the steps and stage masses are computed once for all lanes. A lane that
    /// ends early (sinking, diverged, too stiff) is parked on the pad with its air: its values
    /// are no longer used, and garbage (NaN after a divergence) would take the slow path of
    /// every table lookup.
    fn burn<const STANDARD_AIR: bool, K: StageKernel, const N: usize, R: Recorder>(
        &self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        (m, shared): (&[f64; N], bool),
        (j0, tau0): (usize, &[f64; N]),
        rec: &mut R,
    ) -> [Result<Burnout>; N] {
        let mut h = [0.0_f64; N];
        let mut v = [0.0_f64; N];
        let mut max = [BurnMax::default(); N];
        // At rest on the pad: every stage of the first step is at the ground.
        let pad = StepAir::new(envs, &h, &v, &[0.0; N]);
        let mut air = pad;
        let mut ended: [Option<Result<Burnout>>; N] = std::array::from_fn(|_| None);
        let mut running = N;
        let kinks = self.kinks::<STANDARD_AIR>();
        let mut layer = [bracket(kinks.heights_m, 0.0); N];
        let steps = BurnSteps::new(
            &self.segments,
            (*m, shared),
            self.mass_per_impulse,
            (j0, *tau0),
        );
        for step in steps {
            let dt: [f64; N] = std::array::from_fn(|l| step.dt(l));
            let dt_next: [f64; N] = std::array::from_fn(|l| step.dt_next(l));
            match K::AIR {
                StageAir::Linearised => {
                    let (h0, v0) = (h, v);
                    air.step(envs, (&mut h, &mut v), (&dt, &dt_next), |l| step.stages(l));
                    for l in 0..N {
                        if ended[l].is_none() {
                            let start = (h0[l], v0[l]);
                            (h[l], v[l]) = self.split_at_kinks(
                                (&envs[l], &kinks),
                                (&mut air, l),
                                (start, (h[l], v[l])),
                                (dt[l], dt_next[l]),
                                &|a, b| step.stages_between(l, a, b),
                                &mut layer[l],
                            );
                        }
                    }
                }
                StageAir::Constant => {
                    for l in 0..N {
                        if ended[l].is_none() {
                            (h[l], v[l]) =
                                envs[l].step_constant_air((h[l], v[l]), dt[l], step.stages(l));
                        }
                    }
                }
                StageAir::Exact => {
                    for l in 0..N {
                        if ended[l].is_none() {
                            let start = (h[l], v[l]);
                            let end = envs[l].step_exact(start, dt[l], step.stages(l));
                            (h[l], v[l]) = if kinks.crossed(&envs[l], start, end) {
                                kinks
                                    .split(&envs[l], (start, end), dt[l], &|a, b| {
                                        step.stages_between(l, a, b)
                                    })
                                    .unwrap_or(end)
                            } else {
                                end
                            };
                        }
                    }
                }
            }
            for l in 0..N {
                if ended[l].is_none() {
                    let times = step.times(l);
                    let end_mass = step.stages(l)[2];
                    if let Some(end) =
                        self.burn_check(&envs[l], &mut max[l], (h[l], v[l]), times, dt[l], end_mass)
                    {
                        ended[l] = Some(end);
                        running -= 1;
                    }
                }
                if K::AIR == StageAir::Linearised && ended[l].is_some() {
                    (h[l], v[l]) = (0.0, 0.0);
                    air.set_lane_from(l, &pad, l);
                }
            }
            if R::ON && ended[0].is_none() {
                let env = &envs[0];
                let end_mass = step.stages(0)[2];
                rec.push(Sample {
                    time_s: step.times(0).1,
                    h_m: h[0],
                    v_m_s: v[0],
                    a_m_s2: env.accel(h[0], v[0], end_mass),
                    mass_kg: 1.0 / end_mass.inv_mass,
                    mach: env.mach(h[0], v[0]),
                });
            }
            if running == 0 {
                break;
            }
        }
        std::array::from_fn(|l| {
            ended[l]
                .take()
                .unwrap_or_else(|| Ok(Burnout::at_end(h[l], v[l], max[l].settled(&envs[l]))))
        })
    }

    /// The checks after one burn step that ended at `(h, v)` at time `t` (the step began at
    /// `t_begin`, `dt` long, with stage mass `end_mass` at its end): an error, the end of the
    /// flight (sinking), or `None` to go on; updates the maxima.
    #[inline(always)]
    fn burn_check<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        max: &mut BurnMax,
        (h, v): (f64, f64),
        (t_begin, t): (f64, f64),
        dt: f64,
        end_mass: StageMass,
    ) -> Option<Result<Burnout>> {
        if !(h.is_finite() && v.is_finite()) {
            return Some(Err(Error::Diverged {
                phase: "burn",
                time_s: t_begin,
            }));
        }
        let drag_rate = 2.0 * env.drag_factor * v.abs() * end_mass.inv_mass * dt;
        if drag_rate > MAX_DRAG_RATE {
            return Some(Err(Error::TooStiff {
                phase: "burn",
                time_s: t,
                stiffness: drag_rate,
                limit: MAX_DRAG_RATE,
            }));
        }
        if h < 0.0 {
            return Some(Ok(Burnout {
                status: FlightStatus::SinksBeforeBurnout,
                h: 0.0,
                v: 0.0,
                max: max.settled(env),
            }));
        }
        if h > max.max_h {
            max.max_h = h;
            max.t_max_h = t;
        }
        if v > max.max_v {
            max.max_v = v;
        }
        // Mach only where it can beat the maximum so far (a >= min_speed_of_sound), and lazily:
        // a candidate replaces the pending one unevaluated if it is at least as fast and as high
        // below the tropopause (the speed of sound falls with height there; constant in
        // constant air), which holds at nearly every step while the rocket accelerates.
        if v > max.max_mach * self.min_speed_of_sound_m_s {
            let (h_p, v_p) = max.pending;
            let dominates = v >= v_p && h >= h_p && (!STANDARD_AIR || h <= self.tropopause_h_m);
            if !dominates {
                max.max_mach = max.max_mach.max(env.mach(h_p, v_p));
            }
            max.pending = (h, v);
        }
        None
    }

    /// `N` coasts in lockstep from burnout `(hb, vb)` to the end times `t_end` in `n` steps
    /// each ([`CoastMesh`]); lanes not `active` rest at `(0, 0)` with steps of zero length.
    /// Lane 0's nodes go to `rec`. A coast in constant air is exact and never integrated
    /// ([`FlightModel::apex_search`]).
    #[allow(clippy::too_many_arguments)]
    fn coast<const STANDARD_AIR: bool, K: StageKernel, const N: usize, R: Recorder>(
        &self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        m0: &[f64; N],
        (hb, vb): (&[f64; N], &[f64; N]),
        t_end: &[f64; N],
        n: u32,
        active: &[bool; N],
        rec: &mut R,
    ) -> [Result<((f64, f64), f64)>; N] {
        let coast: [StageMass; N] = std::array::from_fn(|l| StageMass::coast(m0[l]));
        let mesh: [CoastMesh; N] = std::array::from_fn(|l| {
            if active[l] {
                let kd = envs[l].air(hb[l], vb[l]).1;
                let drag_time_s = m0[l] / (kd * vb[l].abs()).max(f64::MIN_POSITIVE);
                CoastMesh::new(t_end[l] - self.burn_time_s, n, drag_time_s)
            } else {
                CoastMesh::RESTING
            }
        });
        let mut h: [f64; N] = std::array::from_fn(|l| if active[l] { hb[l] } else { 0.0 });
        let mut v: [f64; N] = std::array::from_fn(|l| if active[l] { vb[l] } else { 0.0 });
        let mut dt: [f64; N] = std::array::from_fn(|l| mesh[l].first());
        let mut air = StepAir::new(envs, &h, &v, &dt);
        let kinks = self.kinks::<STANDARD_AIR>();
        let mut layer = h.map(|h| bracket(kinks.heights_m, h));
        let mut elapsed = 0.0;
        let mut max_v_dt = [0.0_f64; N];
        for _ in 0..n {
            let dt_next = std::array::from_fn(|l| mesh[l].next(dt[l]));
            for l in 0..N {
                max_v_dt[l] = max_v_dt[l].max(v[l].abs() * dt[l]);
            }
            match K::AIR {
                StageAir::Linearised => {
                    let (h0, v0) = (h, v);
                    air.step(envs, (&mut h, &mut v), (&dt, &dt_next), |l| [coast[l]; 3]);
                    {
                        for l in 0..N {
                            (h[l], v[l]) = self.split_at_kinks(
                                (&envs[l], &kinks),
                                (&mut air, l),
                                ((h0[l], v0[l]), (h[l], v[l])),
                                (dt[l], dt_next[l]),
                                &|_, _| [coast[l]; 3],
                                &mut layer[l],
                            );
                        }
                    }
                }
                StageAir::Exact => {
                    for l in 0..N {
                        let start = (h[l], v[l]);
                        let end = envs[l].step_exact(start, dt[l], [coast[l]; 3]);
                        (h[l], v[l]) = if kinks.crossed(&envs[l], start, end) {
                            kinks
                                .split(&envs[l], (start, end), dt[l], &|_, _| [coast[l]; 3])
                                .unwrap_or(end)
                        } else {
                            end
                        };
                    }
                }
                StageAir::Constant => {
                    for l in 0..N {
                        (h[l], v[l]) =
                            envs[l].step_constant_air((h[l], v[l]), dt[l], [coast[l]; 3]);
                    }
                }
            }
            if R::ON {
                elapsed += dt[0];
                rec.push(Sample {
                    time_s: self.burn_time_s + elapsed,
                    h_m: h[0],
                    v_m_s: v[0],
                    a_m_s2: envs[0].accel(h[0], v[0], coast[0]),
                    mass_kg: m0[0],
                    mach: envs[0].mach(h[0], v[0]),
                });
            }
            dt = dt_next;
        }
        std::array::from_fn(|l| self.coast_end(h[l], v[l]).map(|hv| (hv, max_v_dt[l])))
    }

    /// The kinks of this model's flights ([`Kinks`]).
    fn kinks<const STANDARD_AIR: bool>(&self) -> Kinks<'_> {
        Kinks {
            heights_m: if STANDARD_AIR {
                &self.layer_boundaries_h_m
            } else {
                &[]
            },
            machs: self.drag_shape.as_ref().map_or(&[], |s| s.machs()),
        }
    }

    /// After a linearised-air step of lane `l` from `start` to `end`: the lane's state, taken
    /// again split at its kinks ([`Kinks::split`]) if the step left the lane's layer bracket
    /// `layer` or changed the sign of the velocity, with the lane's air for the next step
    /// (`dt_next` long) looked up afresh. The check costs three comparisons per lane and step;
    /// `layer` follows the lane.
    #[inline(always)]
    fn split_at_kinks<const STANDARD_AIR: bool, const N: usize>(
        &self,
        (env, kinks): (&Environment<'_, STANDARD_AIR>, &Kinks<'_>),
        (air, l): (&mut StepAir<N>, usize),
        (start, end): ((f64, f64), (f64, f64)),
        (dt, dt_next): (f64, f64),
        stages: &dyn Fn(f64, f64) -> Stages,
        layer: &mut (f64, f64),
    ) -> (f64, f64) {
        let (below, above) = *layer;
        if end.0 < above && end.0 >= below && (end.1 > 0.0) == (start.1 > 0.0) {
            return end;
        }
        let mut hv = end;
        if let Some(split) = kinks.split(env, (start, end), dt, stages) {
            hv = split;
            let fresh = StepAir::new(std::array::from_ref(env), &[hv.0], &[hv.1], &[dt_next]);
            air.set_lane_from(l, &fresh, 0);
        }
        *layer = bracket(kinks.heights_m, hv.0);
        hv
    }

    /// The end of a coast integration, or the error if it diverged.
    fn coast_end(&self, h: f64, v: f64) -> Result<(f64, f64)> {
        if h.is_finite() && v.is_finite() {
            Ok((h, v))
        } else {
            Err(Error::Diverged {
                phase: "coast",
                time_s: self.burn_time_s,
            })
        }
    }

    /// The rest of the coast from `(h, v)` to the apex, `(t_S - t, h_S - h)` (negative time if
    /// the apex was passed, `v < 0`), by the closed form of a coast at constant drag and
    /// gravity, both taken halfway up the remaining arc; `None` if falling at or above the
    /// terminal speed. Exact in constant air. Elsewhere its error is second order in the arc:
    /// the density's and gravity's change over the arc is linear to first order and the
    /// midpoint cancels that (see [`Self::fine_next`]).
    #[inline(always)]
    fn local_coast<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        m0: f64,
        h: f64,
        v: f64,
    ) -> Option<(f64, f64)> {
        let arc = |h_air: f64| {
            let (g, kd) = env.air(h_air, 0.5 * v);
            let k = 2.0 * kd;
            if v >= 0.0 {
                Some(closed_form::coast(v, m0, k, g))
            } else {
                closed_form::fall_since_apex(-v, m0, k, g).map(|(dt, dh)| (-dt, dh))
            }
        };
        let first = arc(h)?;
        if env.constant_air() {
            return Some(first);
        }
        arc(h + 0.5 * first.1)
    }

    /// The first estimate of the apex time: [`Self::local_coast`] from burnout.
    fn coast_start<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        m0: f64,
        h_b: f64,
        v_b: f64,
    ) -> f64 {
        let d = self
            .local_coast(env, m0, h_b, v_b)
            .map_or_else(|| v_b / env.gravity(h_b), |c| c.0);
        self.burn_time_s + d
    }

    /// The next coast end time `t_end + d`, kept after burnout.
    #[inline(always)]
    fn next_end(&self, t_end: f64, d: f64) -> f64 {
        let t_b = self.burn_time_s;
        let next = t_end + d;
        if next.is_nan() || next <= t_b {
            t_b + 0.5 * (t_end - t_b)
        } else {
            next
        }
    }

    /// One Newton pass of the apex search ended at `(h, v)` at `t_end`: done once the rest of
    /// the coast to the apex is short enough for [`Self::local_coast`], else the next end
    /// time; `last` keeps the last correction for the error message, `max_v_dt` is the largest
    /// `|v| dt` of the pass (for the [`MAX_DRAG_RATE`] check).
    ///
    /// The result is the RK4 coast to `t_end` continued by the closed form, not a fixed point
    /// `t_end = t_S`: the step size then differs by `|d| / T` (`T` the coast) from the one
    /// ending at the apex, which changes the RK4 error `E` by about `4 E |d| / T`, a small
    /// fraction of the error itself. The closed form's own error is second order in the arc
    /// height `dh`: about `|d| y^2 (dh / H_rho)^2 + |d| (dh / R)^2`, `y^2` the drag-to-weight
    /// ratio of the arc, below 1e-12 s for the accepted `|d| <= 3 %` of the coast.
    #[inline(always)]
    fn fine_next<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        m0: f64,
        t_end: f64,
        ((h, v), max_v_dt): ((f64, f64), f64),
        last: &mut f64,
    ) -> FineStep {
        let t_b = self.burn_time_s;
        let local = self.local_coast(env, m0, h, v);
        let d = local.map_or_else(|| v / env.gravity(h), |c| c.0);
        *last = d;
        if let Some((d, dh)) = local
            && (d.abs() < APEX_TOL_S || d.abs() <= ACCEPT_SHARE * (t_end - t_b))
        {
            // The largest drag rate `K |v| dt / m` of the pass, with the site's `K` (the
            // density only falls above the site).
            let drag_rate = 2.0 * env.drag_factor * max_v_dt / m0;
            if drag_rate > MAX_DRAG_RATE {
                return FineStep::Done(Err(Error::TooStiff {
                    phase: "coast",
                    time_s: t_b,
                    stiffness: drag_rate,
                    limit: MAX_DRAG_RATE,
                }));
            }
            return FineStep::Done(Ok((t_end + d, h + dh, t_end)));
        }
        FineStep::Again(self.next_end(t_end, d))
    }

    /// The apexes of `N` lanes from burnout: the closed form where exact (constant air), else
    /// RK4 coasts from the closed-form estimate, each continued by [`Self::local_coast`],
    /// until the rest is short (see [`Self::fine_next`]). Lanes not `flying` are left alone
    /// (their result is meaningless).
    fn apex_search<const STANDARD_AIR: bool, K: StageKernel, const N: usize>(
        &self,
        envs: &[Environment<'_, STANDARD_AIR>; N],
        m0: &[f64; N],
        (hb, vb): (&[f64; N], &[f64; N]),
        flying: [bool; N],
    ) -> [Result<ApexFound>; N] {
        if K::AIR == StageAir::Constant {
            return std::array::from_fn(|l| {
                if flying[l] {
                    self.exact_apex(&envs[l], m0[l], hb[l], vb[l])
                } else {
                    Ok((0.0, 0.0, 0.0))
                }
            });
        }
        let mut done: [Option<Result<ApexFound>>; N] = std::array::from_fn(|l| {
            if flying[l] {
                None
            } else {
                Some(Ok((0.0, 0.0, 0.0)))
            }
        });
        let mut t_end: [f64; N] = std::array::from_fn(|l| {
            if flying[l] {
                self.coast_start(&envs[l], m0[l], hb[l], vb[l])
            } else {
                0.0
            }
        });
        let mut last = [f64::INFINITY; N];
        for _ in 0..MAX_NEWTON {
            let active: [bool; N] = std::array::from_fn(|l| done[l].is_none());
            if !active.contains(&true) {
                break;
            }
            let n = self.steps.coast;
            let ends = self.coast::<STANDARD_AIR, K, N, ()>(
                envs,
                m0,
                (hb, vb),
                &t_end,
                n,
                &active,
                &mut (),
            );
            for (l, end) in ends.into_iter().enumerate() {
                if !active[l] {
                    continue;
                }
                match end {
                    Err(e) => done[l] = Some(Err(e)),
                    Ok(end) => match self.fine_next(&envs[l], m0[l], t_end[l], end, &mut last[l]) {
                        FineStep::Again(next) => t_end[l] = next,
                        FineStep::Done(result) => done[l] = Some(result),
                    },
                }
            }
        }
        std::array::from_fn(|l| {
            done[l].take().unwrap_or(Err(Error::ApexNotConverged {
                iterations: MAX_NEWTON,
                last_step_s: last[l],
            }))
        })
    }

    /// The exact apex of a coast in constant air (burnout has `v_b > 0`).
    fn exact_apex<const STANDARD_AIR: bool>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        m0: f64,
        h_b: f64,
        v_b: f64,
    ) -> Result<ApexFound> {
        match self.local_coast(env, m0, h_b, v_b) {
            Some((dt, dh)) if dt.is_finite() && dh.is_finite() => {
                Ok((self.burn_time_s + dt, h_b + dh, self.burn_time_s))
            }
            _ => Err(Error::Diverged {
                phase: "coast",
                time_s: self.burn_time_s,
            }),
        }
    }

    /// Samples of the coast of a one-lane flight: the nodes of the last RK4 coast (ending at
    /// `t_fine`) or, for an exact coast, 80 points of the closed form; those up to the apex,
    /// then the apex `(t_s, h_s)` itself.
    fn coast_samples<const STANDARD_AIR: bool, K: StageKernel, R: Recorder>(
        &self,
        env: &Environment<'_, STANDARD_AIR>,
        m0: f64,
        (h_b, v_b): (f64, f64),
        (t_s, h_s, t_fine): ApexFound,
        rec: &mut R,
    ) -> Result<()> {
        let coast = StageMass::coast(m0);
        let mut nodes: Vec<Sample> = Vec::new();
        if K::AIR == StageAir::Constant {
            let (g, kd) = env.air(h_b, v_b);
            for i in 1..80 {
                let tau = (t_s - self.burn_time_s) * f64::from(i) / 80.0;
                let (v, dh) = closed_form::coast_state(v_b, m0, 2.0 * kd, g, tau);
                let h = h_b + dh;
                nodes.push(Sample {
                    time_s: self.burn_time_s + tau,
                    h_m: h,
                    v_m_s: v,
                    a_m_s2: env.accel(h, v, coast),
                    mass_kg: m0,
                    mach: env.mach(h, v),
                });
            }
        } else {
            let [end] = self.coast::<STANDARD_AIR, K, 1, Vec<Sample>>(
                std::array::from_ref(env),
                &[m0],
                (&[h_b], &[v_b]),
                &[t_fine],
                self.steps.coast,
                &[true],
                &mut nodes,
            );
            end?;
        }
        for s in nodes.into_iter().take_while(|s| s.time_s < t_s) {
            rec.push(s);
        }
        rec.push(Sample {
            time_s: t_s,
            h_m: h_s,
            v_m_s: 0.0,
            a_m_s2: env.accel(h_s, 0.0, coast),
            mass_kg: m0,
            mach: 0.0,
        });
        Ok(())
    }
}
