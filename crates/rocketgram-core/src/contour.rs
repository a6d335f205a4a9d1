//! Level lines `f(x, y) = c` of a smooth surface, traced from a grid and refined on the surface.
//!
//! Works in plot coordinates: the unit square `[0, 1]²`, which the caller maps to its axes
//! (linear in mass, linear or logarithmic in `K`). Steps:
//!
//! 1. Marching squares on the grid finds the cells the line crosses and chains them into
//!    polylines; a line that leaves the chart and comes back becomes several pieces, and a target
//!    outside the grid's values gives no piece at all.
//! 2. Each piece gets `support_points` points equally spaced by arc length (so steep parts get as
//!    many points as flat ones), each refined on the true surface by a bracketing root finder
//!    (regula falsi, Anderson–Björck variant) along the local normal — end points along their chart edge — to
//!    `|f - c| <= tol |c|`.
//! 3. A parametric cubic spline through them becomes Bézier segments ([`crate::spline`]); the
//!    worst relative deviation of the true surface at the segment midpoints is reported.

use std::cell::RefCell;
use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::spline::{Bezier, Point, bezier_spline, distance};

/// Values of a surface on a regular grid over the unit square.
///
/// `values[j * nx + i]` is the value at `(i / (nx - 1), j / (ny - 1))`; non-finite values mark
/// points where the surface is not defined.
#[derive(Debug, Clone, PartialEq)]
pub struct GridValues<'a> {
    /// Number of grid columns (x), >= 2.
    pub nx: usize,
    /// Number of grid rows (y), >= 2.
    pub ny: usize,
    /// Row-major values, `nx * ny` of them.
    pub values: &'a [f64],
}

/// Most support points of one line piece, the caller's starting points and those the fit adds
/// together: each is refined on the surface (a few flights), and a piece needing more than this
/// to meet its deviation goal is a surface the grid does not resolve. Also the largest
/// `support_points` a nomogram accepts ([`crate::nomogram::NomogramOptions::validate`]).
pub const MAX_SUPPORT_POINTS: usize = 640;

/// Settings of the tracer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// Support points per piece to start with (at least 2), equally spaced by arc length.
    pub support_points: usize,
    /// Relative tolerance of the refined support points, `|f - c| <= tol |c|`.
    pub rel_tol: f64,
    /// Goal for the spline: where a segment's midpoint deviates more than this (relative),
    /// a support point is added there and the spline refitted.
    pub max_rel_deviation: f64,
    /// Upper bound on the support points of one piece, added points included.
    pub max_support_points: usize,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            support_points: 40,
            rel_tol: 1e-9,
            // A tenth of the 1e-3 the charts promise, so that rounding in the plot never matters.
            max_rel_deviation: 1e-4,
            max_support_points: MAX_SUPPORT_POINTS,
        }
    }
}

/// One connected piece of a level line in plot coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelPiece {
    /// Support points on the surface, in order along the line.
    pub support: Vec<Point>,
    /// Bézier segments of the spline through them (`support.len() - 1`).
    pub segments: Vec<Bezier>,
    /// Worst `|f - c| / |c|` of the true surface at the segment midpoints.
    pub max_rel_deviation: f64,
    /// Whether the piece is a closed loop.
    pub closed: bool,
}

/// Grid edge: horizontal from node `(i, j)` to `(i + 1, j)`, or vertical to `(i, j + 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

struct Marching<'a> {
    grid: &'a GridValues<'a>,
    target: f64,
}

impl Marching<'_> {
    fn value(&self, i: usize, j: usize) -> f64 {
        self.grid.values[j * self.grid.nx + i]
    }

    fn node(&self, i: usize, j: usize) -> Point {
        [
            i as f64 / (self.grid.nx - 1) as f64,
            j as f64 / (self.grid.ny - 1) as f64,
        ]
    }

    fn ends(edge: Edge) -> ((usize, usize), (usize, usize)) {
        match edge {
            Edge::H(i, j) => ((i, j), (i + 1, j)),
            Edge::V(i, j) => ((i, j), (i, j + 1)),
        }
    }

    /// Slope of the grid's bilinear interpolant along `dir` at `p`, per unit of plot length
    /// (None where it cannot tell: undefined corners or no slope).
    fn slope_along(&self, p: Point, dir: Point) -> Option<f64> {
        let (nx, ny) = (self.grid.nx - 1, self.grid.ny - 1);
        let (x, y) = (p[0] * nx as f64, p[1] * ny as f64);
        let (i, j) = (
            (x.floor() as usize).min(nx - 1),
            (y.floor() as usize).min(ny - 1),
        );
        let (tx, ty) = (x - i as f64, y - j as f64);
        let (v00, v10) = (self.value(i, j), self.value(i + 1, j));
        let (v01, v11) = (self.value(i, j + 1), self.value(i + 1, j + 1));
        let dfdx = ((v10 - v00) * (1.0 - ty) + (v11 - v01) * ty) * nx as f64;
        let dfdy = ((v01 - v00) * (1.0 - tx) + (v11 - v10) * tx) * ny as f64;
        let slope = dfdx * dir[0] + dfdy * dir[1];
        (slope.is_finite() && slope != 0.0).then_some(slope)
    }

    /// Where the linear interpolant crosses the target on `edge`, if it does.
    fn crossing(&self, edge: Edge) -> Option<Point> {
        let ((i0, j0), (i1, j1)) = Self::ends(edge);
        let (v0, v1) = (self.value(i0, j0), self.value(i1, j1));
        if !(v0.is_finite() && v1.is_finite()) || (v0 >= self.target) == (v1 >= self.target) {
            return None;
        }
        let w = (self.target - v0) / (v1 - v0);
        let (p0, p1) = (self.node(i0, j0), self.node(i1, j1));
        Some([p0[0] + w * (p1[0] - p0[0]), p0[1] + w * (p1[1] - p0[1])])
    }

    /// Segments of the level line inside cell `(i, j)`, as pairs of crossed edges.
    fn cell_segments(&self, i: usize, j: usize, out: &mut Vec<(Edge, Edge)>) {
        let edges = [
            Edge::H(i, j),
            Edge::V(i + 1, j),
            Edge::H(i, j + 1),
            Edge::V(i, j),
        ];
        let corners = [
            self.value(i, j),
            self.value(i + 1, j),
            self.value(i + 1, j + 1),
            self.value(i, j + 1),
        ];
        // Most cells are wholly above or below the target: nothing to look at there (this is
        // run for every cell of every line).
        let above = corners.map(|v| v >= self.target);
        let finite = corners.map(f64::is_finite);
        if finite.iter().all(|&f| f) && above.iter().all(|&a| a == above[0]) {
            return;
        }
        // An edge is crossed where both its corners are defined and on opposite sides (what
        // [`Self::crossing`] tests, from the corners already read).
        let ends = [(0, 1), (1, 2), (3, 2), (0, 3)];
        let mut crossed = [edges[0]; 4];
        let mut n = 0;
        for (&e, (a, b)) in edges.iter().zip(ends) {
            if finite[a] && finite[b] && above[a] != above[b] {
                crossed[n] = e;
                n += 1;
            }
        }
        match n {
            2 => out.push((crossed[0], crossed[1])),
            4 => {
                // Saddle: the cell centre (mean of the corners) decides which corners connect.
                let centre_above = corners.iter().sum::<f64>() / 4.0 >= self.target;
                let first_above = above[0];
                let [bottom, right, top, left] = edges;
                if centre_above == first_above {
                    // Corners 0 and 2 join through the centre: cut off corners 1 and 3.
                    out.push((bottom, right));
                    out.push((top, left));
                } else {
                    out.push((left, bottom));
                    out.push((right, top));
                }
            }
            _ => {}
        }
    }

    /// Polylines of crossed edges, each a chain of edges in order; bool = closed loop.
    fn chains(&self) -> Vec<(Vec<Edge>, bool)> {
        use std::collections::BTreeMap;
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let mut segments = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                self.cell_segments(i, j, &mut segments);
            }
        }
        let mut neighbours: BTreeMap<Edge, Vec<usize>> = BTreeMap::new();
        for (k, &(a, b)) in segments.iter().enumerate() {
            neighbours.entry(a).or_default().push(k);
            neighbours.entry(b).or_default().push(k);
        }
        let mut used = vec![false; segments.len()];
        let mut chains = Vec::new();
        let walk = |start: Edge, used: &mut Vec<bool>| -> Vec<Edge> {
            let mut chain = vec![start];
            let mut at = start;
            while let Some(&k) = neighbours[&at].iter().find(|&&k| !used[k]) {
                used[k] = true;
                let (a, b) = segments[k];
                at = if a == at { b } else { a };
                chain.push(at);
            }
            chain
        };
        // Open pieces start at an edge with one segment (the chart boundary, or the border of
        // an undefined region); what remains are closed loops.
        let starts: Vec<Edge> = neighbours
            .iter()
            .filter(|(_, ks)| ks.len() == 1)
            .map(|(&e, _)| e)
            .collect();
        for start in starts {
            if neighbours[&start].iter().any(|&k| !used[k]) {
                chains.push((walk(start, &mut used), false));
            }
        }
        for k in 0..segments.len() {
            if !used[k] {
                chains.push((walk(segments[k].0, &mut used), true));
            }
        }
        chains
    }
}

/// [`anderson_bjorck`] on a fallible `f`: a root in the bracket `(a, fa)`, `(b, fb)` to
/// `|f| <= tol`; the first error of `f` if it failed, else [`Error::SearchFailed`] naming the
/// `parameter` searched, the `target` condition and the bracket.
pub(crate) fn bracketed_root(
    parameter: &'static str,
    target: &'static str,
    f: &dyn Fn(f64) -> Result<f64>,
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    tol: f64,
) -> Result<f64> {
    let failure = std::cell::RefCell::new(None);
    let g = |x: f64| match f(x) {
        Ok(v) => Some(v),
        Err(e) => {
            failure.borrow_mut().get_or_insert(e);
            None
        }
    };
    anderson_bjorck(&g, a, b, fa, fb, tol).ok_or_else(|| {
        failure.take().unwrap_or(Error::SearchFailed {
            parameter,
            target,
            low: a.min(b),
            high: a.max(b),
        })
    })
}

/// Regula falsi (Anderson–Björck variant) on `[a, b]` with `g(a)`, `g(b)` of opposite signs
/// (or one of them 0): a root `x` with `|g(x)| <= tol`, or `None` when `g` is undefined at a
/// trial point or 100 steps do not get there. The one bracketing root finder of the core: the
/// tracer's support points and, through [`bracketed_root`], the ceiling's masses and drag
/// ([`crate::ceiling`]) and the calibrated drag ([`crate::calibrate`]).
pub(crate) fn anderson_bjorck(
    g: &dyn Fn(f64) -> Option<f64>,
    a: f64,
    b: f64,
    ga: f64,
    gb: f64,
    tol: f64,
) -> Option<f64> {
    let (mut a, mut b, mut ga, mut gb) = (a, b, ga, gb);
    let mut side = 0i8;
    for _ in 0..100 {
        let x = (a * gb - b * ga) / (gb - ga);
        let gx = g(x)?;
        if gx.abs() <= tol || (b - a).abs() <= 1e-15 {
            return Some(x);
        }
        // Anderson–Björck: when the same end is kept twice, shrink its value by
        // 1 - g(x)/g(replaced) (halve if that is not positive) instead of Illinois' plain halving;
        // it keeps the superlinear convergence with fewer surface evaluations.
        if (gx > 0.0) == (gb > 0.0) {
            let m = 1.0 - gx / gb;
            b = x;
            gb = gx;
            if side == 1 {
                ga *= if m > 0.0 { m } else { 0.5 };
            }
            side = 1;
        } else {
            let m = 1.0 - gx / ga;
            a = x;
            ga = gx;
            if side == -1 {
                gb *= if m > 0.0 { m } else { 0.5 };
            }
            side = -1;
        }
    }
    None
}

/// Length of the part of the line `p + λ d` inside the unit square for `λ >= 0`.
fn reach_inside(p: Point, d: Point) -> f64 {
    let mut reach = f64::INFINITY;
    for k in 0..2 {
        if d[k] > 0.0 {
            reach = reach.min((1.0 - p[k]) / d[k]);
        } else if d[k] < 0.0 {
            reach = reach.min(-p[k] / d[k]);
        }
    }
    reach.max(0.0)
}

/// The search line of [`refine_along`]: `p + l dir` for `|l|` up to `max_reach`, inside the
/// chart (`fwd` and `back` are the lengths inside the unit square on either side).
#[derive(Clone, Copy)]
struct Ray {
    p: Point,
    dir: Point,
    fwd: f64,
    back: f64,
    max_reach: f64,
}

impl Ray {
    fn new(p: Point, dir: Point, max_reach: f64) -> Self {
        Self {
            p,
            dir,
            fwd: reach_inside(p, dir),
            back: reach_inside(p, [-dir[0], -dir[1]]),
            max_reach,
        }
    }

    /// The ray from `p` along `dir` only (nothing behind `p`).
    fn forward_only(p: Point, dir: Point, max_reach: f64) -> Self {
        Self {
            back: 0.0,
            ..Self::new(p, dir, max_reach)
        }
    }

    fn at(&self, l: f64) -> Point {
        [self.p[0] + l * self.dir[0], self.p[1] + l * self.dir[1]]
    }

    /// Whether a secant iterate `l` may be tried: finite, non-zero, within reach and inside
    /// the chart.
    fn within(&self, l: f64) -> bool {
        l.is_finite() && l != 0.0 && l.abs() <= self.max_reach && l < self.fwd && -l < self.back
    }
}

/// One point to refine onto a level: from `ray.p` along `ray.dir`, bracketing from
/// `first_reach` out to the ray's reach, with the grid's slope along `dir` if it has one.
#[derive(Clone, Copy)]
struct Refinement {
    ray: Ray,
    first_reach: f64,
    slope: Option<f64>,
}

impl Refinement {
    fn new(p: Point, dir: Point, (first_reach, max_reach): (f64, f64), slope: Option<f64>) -> Self {
        Self {
            ray: Ray::new(p, dir, max_reach),
            first_reach,
            slope,
        }
    }

    /// The first secant iterate of [`refine_along`] once `g0 = f(p) - target` is known: the
    /// grid's Newton step `-g0 / slope`, if it may be tried.
    fn newton_probe(&self, g0: f64) -> Option<f64> {
        let l = -g0 / self.slope?;
        self.ray.within(l).then_some(l)
    }
}

/// Refines `job.ray.p` onto the level `target` along the ray, searching from
/// `job.first_reach` out to the ray's reach.
///
/// With the grid's slope along the ray it first tries secant steps started by the grid's
/// Newton step (the grid slope is a few per cent off, so two or three evaluations usually
/// reach the tolerance, and a sign change on the way hands over to the bracketing solver).
/// Otherwise, or if those steps leave the reach, it brackets the root nearest to `p` by
/// doubling probes, the side of the root first when the slope's sign is known.
fn refine_along(
    f: &dyn Fn(f64, f64) -> Option<f64>,
    target: f64,
    tol: f64,
    job: &Refinement,
) -> Option<Point> {
    let Refinement {
        ray,
        first_reach,
        slope: slope_along_dir,
    } = *job;
    let at = |l: f64| ray.at(l);
    let g = |l: f64| {
        let q = at(l);
        f(q[0], q[1]).map(|v| v - target).filter(|v| v.is_finite())
    };
    let g0 = g(0.0)?;
    if g0.abs() <= tol {
        return Some(ray.p);
    }
    let (fwd, back, max_reach) = (ray.fwd, ray.back, ray.max_reach);
    // Nearest sign change first: start small and double. Where two branches of a line run
    // close together (the narrow top of an arch), a wide first bracket can hold the other
    // branch's root and the line would fold back on itself.
    let opposite = |gv: f64| (gv > 0.0) != (g0 > 0.0);
    if let Some(first) = job.newton_probe(g0) {
        let (mut l0, mut gl0, mut l1) = (0.0, g0, first);
        for _ in 0..4 {
            if !ray.within(l1) {
                break;
            }
            let Some(gl1) = g(l1) else { break };
            if gl1.abs() <= tol {
                return Some(at(l1));
            }
            if (gl1 > 0.0) != (gl0 > 0.0) {
                return anderson_bjorck(&g, l0, l1, gl0, gl1, tol).map(at);
            }
            let next = l1 - gl1 * (l1 - l0) / (gl1 - gl0);
            (l0, gl0) = (l1, gl1);
            l1 = next;
        }
    }
    // Where the grid tells which way the surface rises, probe the side of the root first.
    let backward_first = slope_along_dir.is_some_and(|s| (s > 0.0) == (g0 > 0.0));
    let mut reach = first_reach;
    loop {
        for side in if backward_first {
            [-1.0, 1.0]
        } else {
            [1.0, -1.0]
        } {
            let l = side * reach.min(if side > 0.0 { fwd } else { back });
            if l == 0.0 {
                continue;
            }
            if let Some(gl) = g(l).filter(|&gl| opposite(gl)) {
                let (a, b, ga, gb) = if l > 0.0 {
                    (0.0, l, g0, gl)
                } else {
                    (l, 0.0, gl, g0)
                };
                return anderson_bjorck(&g, a, b, ga, gb, tol).map(at);
            }
        }
        if reach >= max_reach || (reach >= fwd && reach >= back) {
            return None;
        }
        reach *= 2.0;
    }
}

/// Where both end points of an open piece refined onto the same point (a line meeting the
/// chart's edge twice within a cell, the narrow foot of an arch, where the secant steps of one
/// end reach the other end's root), searches the end that moved farther from its seed again by
/// bracketing alone, on each side of its seed in turn, for a root apart from the other end
/// (farther than `apart`, which is far more than the root finder's tolerance); without one it
/// is left out. Test `nomogram::arches_meeting_the_edge_within_one_cell_keep_both_feet`
/// (tests/it).
fn separate_ends(
    ev: &Evaluator<'_>,
    target: f64,
    tol: f64,
    jobs: &[Refinement],
    refined: &mut [Option<Point>],
    apart: f64,
) {
    let last = refined.len().saturating_sub(1);
    let (Some(&Some(a)), Some(&Some(b))) = (refined.first(), refined.get(last)) else {
        return;
    };
    if last == 0 || distance(a, b) > apart {
        return;
    }
    let (end, other) = if distance(a, jobs[0].ray.p) > distance(b, jobs[last].ray.p) {
        (0, b)
    } else {
        (last, a)
    };
    let job = jobs[end];
    let f = |x: f64, y: f64| ev.value(x, y);
    refined[end] = [1.0, -1.0].into_iter().find_map(|side| {
        let one_sided = Refinement {
            ray: Ray::forward_only(job.ray.p, job.ray.dir.map(|d| side * d), job.ray.max_reach),
            slope: None,
            ..job
        };
        refine_along(&f, target, tol, &one_sided).filter(|&q| distance(q, other) > apart)
    });
}

/// Direction along the chart edge on which boundary point `p` lies (None if not on an edge).
fn boundary_direction(p: Point) -> Option<Point> {
    const EPS: f64 = 1e-12;
    if p[0] <= EPS || p[0] >= 1.0 - EPS {
        Some([0.0, 1.0])
    } else if p[1] <= EPS || p[1] >= 1.0 - EPS {
        Some([1.0, 0.0])
    } else {
        None
    }
}

/// Resamples a polyline to `n` points equally spaced by arc length; also returns unit normals.
fn resample(line: &[Point], n: usize) -> Vec<(Point, Point)> {
    let mut cum = vec![0.0];
    for w in line.windows(2) {
        let d = distance(w[0], w[1]);
        cum.push(cum[cum.len() - 1] + d);
    }
    let total = cum[cum.len() - 1];
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for k in 0..n {
        let s = total * k as f64 / (n - 1) as f64;
        while seg + 2 < cum.len() && cum[seg + 1] < s {
            seg += 1;
        }
        let (a, b) = (line[seg], line[seg + 1]);
        let len = cum[seg + 1] - cum[seg];
        let w = if len > 0.0 {
            ((s - cum[seg]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let p = [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])];
        let t = [b[0] - a[0], b[1] - a[1]];
        let tn = t[0].hypot(t[1]).max(f64::MIN_POSITIVE);
        out.push((p, [-t[1] / tn, t[0] / tn]));
    }
    out
}

/// The true surface as the tracer evaluates it: `one` point at a time, or `many` at once for
/// the points the tracer knows it will need next (seeds, their first secant steps, segment
/// midpoints), which the caller may fly in lockstep lanes. Every value is kept, so a point
/// asked for twice (a midpoint checked and then refined from) is evaluated once; the values
/// are those `one` would give, so the trace is the same as point by point.
struct Evaluator<'a> {
    one: &'a dyn Fn(f64, f64) -> Option<f64>,
    many: &'a dyn Fn(&[Point]) -> Vec<Option<f64>>,
    known: RefCell<HashMap<[u64; 2], Option<f64>>>,
}

impl Evaluator<'_> {
    fn key(p: Point) -> [u64; 2] {
        p.map(f64::to_bits)
    }

    /// The surface at `(x, y)`.
    fn value(&self, x: f64, y: f64) -> Option<f64> {
        let key = Self::key([x, y]);
        if let Some(&v) = self.known.borrow().get(&key) {
            return v;
        }
        let v = (self.one)(x, y);
        self.known.borrow_mut().insert(key, v);
        v
    }

    /// The surface at `points`, the ones not known yet evaluated as one batch.
    fn values(&self, points: &[Point]) -> Vec<Option<f64>> {
        let missing: Vec<Point> = {
            let known = self.known.borrow();
            points
                .iter()
                .copied()
                .filter(|&p| !known.contains_key(&Self::key(p)))
                .collect()
        };
        if !missing.is_empty() {
            let values = (self.many)(&missing);
            let mut known = self.known.borrow_mut();
            for (p, v) in missing.into_iter().zip(values) {
                known.insert(Self::key(p), v);
            }
        }
        let known = self.known.borrow();
        points.iter().map(|&p| known[&Self::key(p)]).collect()
    }

    /// Evaluates ahead, as one batch each, what [`refine_along`] asks for first for each of
    /// `jobs`: the start point, then the grid's Newton step from it.
    fn prefetch(&self, target: f64, tol: f64, jobs: &[Refinement]) {
        let starts: Vec<Point> = jobs.iter().map(|j| j.ray.at(0.0)).collect();
        let probes: Vec<Point> = jobs
            .iter()
            .zip(self.values(&starts))
            .filter_map(|(job, v)| {
                let g0 = v.map(|v| v - target).filter(|v| v.is_finite())?;
                (g0.abs() > tol)
                    .then(|| job.newton_probe(g0))?
                    .map(|l| job.ray.at(l))
            })
            .collect();
        self.values(&probes);
    }

    /// [`refine_along`] for each of `jobs`, their first evaluations in batches.
    fn refine(&self, target: f64, tol: f64, jobs: &[Refinement]) -> Vec<Option<Point>> {
        self.prefetch(target, tol, jobs);
        let f = |x: f64, y: f64| self.value(x, y);
        jobs.iter()
            .map(|job| refine_along(&f, target, tol, job))
            .collect()
    }
}

/// Fits the spline through `support` and, where a segment's midpoint misses the level by more
/// than `options.max_rel_deviation`, inserts that midpoint refined onto the level (along the
/// normal of the segment's chord) and fits again. Sharp bends (near the best mass, in the
/// high-Mach corner of short-burn motors) get the extra points they need; smooth lines keep
/// their equal arc-length spacing. Returns the support, the segments and the worst deviation.
fn fit_adaptively(
    ev: &Evaluator<'_>,
    target: f64,
    tol: f64,
    mut support: Vec<Point>,
    options: &TraceOptions,
    slope_along: &dyn Fn(Point, Point) -> Option<f64>,
) -> Result<(Vec<Point>, Vec<Bezier>, f64)> {
    loop {
        let segments = bezier_spline(&support)?;
        let mids: Vec<Point> = segments.iter().map(|seg| seg.at(0.5)).collect();
        let deviations: Vec<f64> = ev
            .values(&mids)
            .into_iter()
            .map(|v| v.map_or(f64::INFINITY, |v| ((v - target) / target).abs()))
            .collect();
        let worst = deviations.iter().copied().fold(0.0, f64::max);
        if worst <= options.max_rel_deviation || support.len() >= options.max_support_points {
            return Ok((support, segments, worst));
        }
        // From the curve's midpoint, or the chord's where the curve bulges out of the chart
        // (a line entering almost parallel to an edge), along the normal of the chord.
        let jobs: Vec<Option<Refinement>> = segments
            .iter()
            .enumerate()
            .map(|(i, seg)| {
                if deviations[i] <= options.max_rel_deviation {
                    return None;
                }
                let (a, b) = (support[i], support[i + 1]);
                let chord = distance(a, b);
                let normal = [-(b[1] - a[1]) / chord, (b[0] - a[0]) / chord];
                let bezier_mid = seg.at(0.5);
                let inside = |p: Point| (0.0..=1.0).contains(&p[0]) && (0.0..=1.0).contains(&p[1]);
                let mid = if inside(bezier_mid) {
                    bezier_mid
                } else {
                    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
                };
                Some(Refinement::new(
                    mid,
                    normal,
                    (0.02 * chord, chord),
                    slope_along(mid, normal),
                ))
            })
            .collect();
        ev.prefetch(
            target,
            tol,
            &jobs.iter().flatten().copied().collect::<Vec<_>>(),
        );
        let f = |x: f64, y: f64| ev.value(x, y);
        let mut refined = Vec::with_capacity(2 * support.len());
        let mut added = 0;
        for (i, job) in jobs.iter().enumerate() {
            refined.push(support[i]);
            if let Some(job) = job
                && support.len() + added < options.max_support_points
                && let Some(q) = refine_along(&f, target, tol, job)
            {
                let (a, b) = (support[i], support[i + 1]);
                let chord = distance(a, b);
                let apart = |p: Point| distance(p, q) > 1e-6 * chord;
                if apart(a) && apart(b) {
                    refined.push(q);
                    added += 1;
                }
            }
        }
        refined.push(support[support.len() - 1]);
        if added == 0 {
            return Ok((support, segments, worst));
        }
        support = refined;
    }
}

/// Traces the level line `f = target` from grid values, refined on `f` itself.
///
/// `f(x, y)` evaluates the true surface at plot coordinates in the unit square (`None` where it
/// is not defined). Returns no pieces when the target lies outside the grid's values.
///
/// # Errors
/// Only if a spline cannot be fitted (which the support-point clean-up prevents in practice).
pub fn trace_level(
    f: &dyn Fn(f64, f64) -> Option<f64>,
    grid: &GridValues<'_>,
    target: f64,
    options: &TraceOptions,
) -> Result<Vec<LevelPiece>> {
    let many = |points: &[Point]| points.iter().map(|p| f(p[0], p[1])).collect();
    trace_level_batched(f, &many, grid, target, options)
}

/// [`trace_level`] with `many(points)`, the values of `f` at `points` in order, for the
/// evaluations the tracer can ask for together: the seeds of a piece and their first secant
/// steps, the midpoints of a fit and the first steps of the points inserted there. A caller
/// that flies them in lockstep lanes gets the same pieces, faster (test
/// `batched_trace_is_the_trace_point_by_point`).
///
/// # Errors
/// As [`trace_level`].
pub fn trace_level_batched(
    f: &dyn Fn(f64, f64) -> Option<f64>,
    many: &dyn Fn(&[Point]) -> Vec<Option<f64>>,
    grid: &GridValues<'_>,
    target: f64,
    options: &TraceOptions,
) -> Result<Vec<LevelPiece>> {
    if grid.nx < 2 || grid.ny < 2 || grid.values.len() != grid.nx * grid.ny || !target.is_finite() {
        return Ok(Vec::new());
    }
    let ev = Evaluator {
        one: f,
        many,
        known: RefCell::new(HashMap::new()),
    };
    let marching = Marching { grid, target };
    let tol = options.rel_tol * target.abs().max(f64::MIN_POSITIVE);
    let cell = 1.0 / ((grid.nx.max(grid.ny) - 1) as f64);
    let n_support = options.support_points.max(2);
    let mut pieces = Vec::new();
    for (edges, closed) in marching.chains() {
        let line: Vec<Point> = edges.iter().filter_map(|&e| marching.crossing(e)).collect();
        if line.len() < 2 {
            continue;
        }
        // The linear interpolant is within a fraction of a cell of the true line, so each seed
        // searches at most half a cell: a root farther away belongs to another branch (the
        // narrow top of an arch) and the point is left out; the adaptive fit fills such gaps.
        // End points of an open piece move along their chart edge, the others along the normal.
        let jobs: Vec<Refinement> = resample(&line, n_support)
            .into_iter()
            .enumerate()
            .map(|(k, (p, normal))| {
                let at_end = !closed && (k == 0 || k == n_support - 1);
                let dir = boundary_direction(p).filter(|_| at_end).unwrap_or(normal);
                let slope = marching.slope_along(p, dir);
                Refinement::new(p, dir, (cell / 16.0, 0.5 * cell), slope)
            })
            .collect();
        let mut refined = ev.refine(target, tol, &jobs);
        if !closed {
            separate_ends(&ev, target, tol, &jobs, &mut refined, 1e-6 * cell);
        }
        let mut support: Vec<Point> = Vec::with_capacity(n_support);
        for q in refined.into_iter().flatten() {
            // Drop points that refined onto (almost) the same spot as their predecessor.
            let far_enough = support
                .last()
                .is_none_or(|&l: &Point| distance(l, q) > 1e-9 * cell);
            if far_enough {
                support.push(q);
            }
        }
        if support.len() < 2 {
            continue;
        }
        let (support, segments, max_rel_deviation) =
            fit_adaptively(&ev, target, tol, support, options, &|q, d| {
                marching.slope_along(q, d)
            })?;
        pieces.push(LevelPiece {
            support,
            segments,
            max_rel_deviation,
            closed,
        });
    }
    Ok(pieces)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(f: &dyn Fn(f64, f64) -> Option<f64>, n: usize) -> Vec<f64> {
        let mut v = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
                v.push(f(x, y).unwrap_or(f64::NAN));
            }
        }
        v
    }

    #[test]
    fn circle_quadrant_is_traced_exactly() {
        // f = x² + y²: the level c is a quarter circle of radius sqrt(c) from edge to edge.
        let f = |x: f64, y: f64| Some(x * x + y * y);
        let values = sample(&f, 17);
        let grid = GridValues {
            nx: 17,
            ny: 17,
            values: &values,
        };
        let pieces = trace_level(&f, &grid, 0.5, &TraceOptions::default()).unwrap();
        assert_eq!(pieces.len(), 1);
        let piece = &pieces[0];
        assert!(!piece.closed);
        assert_eq!(piece.support.len(), 40);
        for p in &piece.support {
            assert!((p[0] * p[0] + p[1] * p[1] - 0.5).abs() <= 1e-9 * 0.5);
        }
        // End points lie on the chart edges x = 0 and y = 0 at radius sqrt(0.5).
        let r = 0.5f64.sqrt();
        let (a, b) = (piece.support[0], piece.support[39]);
        let on_axis = |p: Point| {
            (p[0].abs() < 1e-12 && (p[1] - r).abs() < 1e-9)
                || (p[1].abs() < 1e-12 && (p[0] - r).abs() < 1e-9)
        };
        assert!(on_axis(a) && on_axis(b));
        assert!(
            piece.max_rel_deviation < 1e-5,
            "{}",
            piece.max_rel_deviation
        );
        // Equal arc-length spacing: neighbouring chords agree within a few percent.
        let chords: Vec<f64> = piece
            .support
            .windows(2)
            .map(|w| distance(w[0], w[1]))
            .collect();
        let mean = chords.iter().sum::<f64>() / chords.len() as f64;
        assert!(chords.iter().all(|c| (c / mean - 1.0).abs() < 0.05));
    }

    /// The batched tracer gives the pieces of the point-by-point tracer, bit for bit, on a
    /// surface with a sharp bend (which the fit refines with inserted points) and a corner
    /// where it is undefined, at two deviation goals; it asks for the seeds, first steps and
    /// midpoints in batches (some of several points), and in all evaluates no more points.
    #[test]
    fn batched_trace_is_the_trace_point_by_point() {
        use std::cell::Cell;
        let f = |x: f64, y: f64| {
            (x < 0.9 || y < 0.9).then(|| 1.0 / (x + 0.02) + 3.0 * (y - 0.4).powi(2))
        };
        let values = sample(&f, 21);
        let grid = GridValues {
            nx: 21,
            ny: 21,
            values: &values,
        };
        for goal in [1e-4, 1e-7] {
            let options = TraceOptions {
                support_points: 12,
                max_rel_deviation: goal,
                ..TraceOptions::default()
            };
            for target in [2.0, 5.0, 20.0] {
                let alone = Cell::new(0_usize);
                let one_by_one = |x: f64, y: f64| {
                    alone.set(alone.get() + 1);
                    f(x, y)
                };
                let want = trace_level(&one_by_one, &grid, target, &options).unwrap();
                let (singles, batched, widest) = (Cell::new(0), Cell::new(0), Cell::new(0));
                let single = |x: f64, y: f64| {
                    singles.set(singles.get() + 1);
                    f(x, y)
                };
                let many = |points: &[Point]| {
                    batched.set(batched.get() + points.len());
                    widest.set(widest.get().max(points.len()));
                    points.iter().map(|p| f(p[0], p[1])).collect()
                };
                let got = trace_level_batched(&single, &many, &grid, target, &options).unwrap();
                assert!(!want.is_empty());
                assert_eq!(got, want, "target {target}, goal {goal}");
                assert!(widest.get() >= 12, "widest batch {}", widest.get());
                assert!(
                    singles.get() + batched.get() <= alone.get(),
                    "{} + {} evaluations against {}",
                    singles.get(),
                    batched.get(),
                    alone.get()
                );
            }
        }
    }

    #[test]
    fn closed_loop_and_out_of_range_target() {
        // A bump centred in the chart: its level 0.5 is a closed circle of radius 0.3.
        let f = |x: f64, y: f64| {
            let r2 = (x - 0.5).powi(2) + (y - 0.5).powi(2);
            Some((-r2 / 0.09 * 0.5f64.ln().abs()).exp())
        };
        let values = sample(&f, 33);
        let grid = GridValues {
            nx: 33,
            ny: 33,
            values: &values,
        };
        let pieces = trace_level(&f, &grid, 0.5, &TraceOptions::default()).unwrap();
        assert_eq!(pieces.len(), 1);
        assert!(pieces[0].closed);
        for p in &pieces[0].support {
            let r = (p[0] - 0.5).hypot(p[1] - 0.5);
            assert!((r - 0.3).abs() < 1e-8, "r = {r}");
        }
        assert!(
            trace_level(&f, &grid, 2.0, &TraceOptions::default())
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn line_leaving_and_reentering_is_two_pieces() {
        // f = y - 0.3 sin(2 pi x) - 0.95 at level 0: the wave leaves through the top edge.
        let f =
            |x: f64, y: f64| Some(y + 0.3 * (2.0 * std::f64::consts::PI * x).sin() - 0.95 + 1.0);
        let values = sample(&f, 25);
        let grid = GridValues {
            nx: 25,
            ny: 25,
            values: &values,
        };
        let pieces = trace_level(&f, &grid, 1.0, &TraceOptions::default()).unwrap();
        assert_eq!(pieces.len(), 2, "{}", pieces.len());
        for piece in &pieces {
            assert!(piece.max_rel_deviation < 1e-4);
            for p in &piece.support {
                assert!((f(p[0], p[1]).unwrap() - 1.0).abs() <= 1e-9);
            }
        }
    }
}
