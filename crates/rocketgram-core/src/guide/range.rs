//! The exact range of apogee, apex time and coast time (the ideal delay) over a box of liftoff
//! masses and drag parameters: the stated dry-mass and `Cd` uncertainties.
//!
//! **Rule.** A function that is monotone in each variable over a box takes its extremes at the
//! corners, so the range is the corner flights' ([`RangeMethod::Corners`]): exact and attained.
//! Monotonicity is checked, per quantity, on a [`CHECK_POINTS`] x [`CHECK_POINTS`] grid over
//! the box (every row and every column must move the same way). Apogee and apex time fall with
//! `K`, but not always with mass: a light, draggy rocket climbs higher with a little more mass
//! (its best mass lies inside the box). Where only one variable is monotone, the extremes lie
//! on that variable's two edges, and a golden-section search along each edge, from the grid's
//! bracket, finds an interior extreme (its position to `5e-7` of two grid steps, its value,
//! quadratic there, to about `1e-12`; [`RangeMethod::EdgeSearch`]). Where neither is monotone, the range is the extremes of a
//! [`SAMPLED_POINTS`] x [`SAMPLED_POINTS`] grid ([`RangeMethod::Sampled`]: not exact, said so).
//!
//! The coast time `t_S - t_B` (the ideal delay) is the apex time less the burn time, the same
//! for every flight of a motor, so its range is the apex time's ([`super::apex_range`]).
//!
//! Tests in `tests/it/guide.rs`: the corner range contains a 21 x 21 sampling of real motors'
//! boxes and is attained; a light rocket falls back to the edge search and contains its dense
//! sampling; the unit tests below drive the sampled fallback with a saddle.

use serde::{Deserialize, Serialize};

use crate::error::Result;

/// Points per axis of the monotonicity check.
pub const CHECK_POINTS: usize = 5;
/// Points per axis of the sampled fallback.
pub const SAMPLED_POINTS: usize = 17;
/// Golden-section iterations of the edge search: the bracket (two grid steps) shrinks by
/// `0.618^30 = 5e-7`; near a smooth extreme the value's error is quadratic in that, below
/// `1e-12` relative.
const SEARCH_ITERATIONS: usize = 30;

/// How a range was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RangeMethod {
    /// Monotone in mass and `K` (checked): the extremes of the four corner flights, exact.
    Corners,
    /// Monotone in one variable only: the extremes along its two edges, searched; exact to the
    /// search tolerance.
    EdgeSearch,
    /// Monotone in neither: the extremes of a sampled grid, not exact.
    Sampled,
}

crate::named_enum!(RangeMethod, "range method", [
    Corners => "corners": "monotone in mass and K (checked on a grid): the corner flights, exact",
    EdgeSearch => "edge_search": "monotone in one variable: a search along its edges, exact to 1e-12",
    Sampled => "sampled": "monotone in neither: the extremes of a 17 x 17 grid, not exact",
]);

/// The range of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lowest value.
    pub low: f64,
    /// Highest value.
    pub high: f64,
    /// How it was found.
    pub method: RangeMethod,
}

/// The ranges over the uncertainty box of one rocket on one motor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ApexRange {
    /// The liftoff masses of the box, kg.
    pub liftoff_mass_kg: (f64, f64),
    /// The drag parameters of the box, kg/m.
    pub k_kg_m: (f64, f64),
    /// Apogee, m.
    pub apogee_m: Interval,
    /// Time of the apex from ignition, s.
    pub apex_time_s: Interval,
    /// Coast time `t_S - t_B` (the ideal delay), s.
    pub coast_time_s: Interval,
    /// Flights computed.
    pub flights: usize,
}

/// The quantities of one flight (apogee and apex time), or `None` where it reaches no apex.
pub(crate) type Values = Option<[f64; 2]>;

/// What the range search flies.
pub(crate) trait Flyer {
    /// One flight.
    fn at(&mut self, m: f64, k: f64) -> Result<Values>;
    /// A row of [`CHECK_POINTS`] flights of one mass.
    fn row(&mut self, m: f64, ks: &[f64; CHECK_POINTS]) -> Result<[Values; CHECK_POINTS]> {
        let mut out = [None; CHECK_POINTS];
        for (o, &k) in out.iter_mut().zip(ks) {
            *o = self.at(m, k)?;
        }
        Ok(out)
    }
}

fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || n < 2 {
        return vec![lo];
    }
    (0..n)
        .map(|i| {
            if i == n - 1 {
                hi
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// The direction of a sequence: `Some(1)` rising, `Some(-1)` falling, `Some(0)` flat, `None`
/// both (steps within `1e-12` relative count as flat).
fn direction(seq: impl Iterator<Item = f64>) -> Option<i8> {
    let mut dir = 0i8;
    let mut prev: Option<f64> = None;
    for x in seq {
        if let Some(p) = prev {
            let d = x - p;
            let s = if d.abs() <= 1e-12 * p.abs().max(x.abs()) {
                0
            } else if d > 0.0 {
                1
            } else {
                -1
            };
            if s != 0 {
                if dir != 0 && dir != s {
                    return None;
                }
                dir = s;
            }
        }
        prev = Some(x);
    }
    Some(dir)
}

/// Whether every row (fixed second index) moves the same way along the first index.
fn monotone_along(values: &[Vec<[f64; 2]>], q: usize, along_first: bool) -> bool {
    let (n1, n2) = (values.len(), values[0].len());
    let mut overall = 0i8;
    let lines = if along_first { n2 } else { n1 };
    for l in 0..lines {
        let dir = if along_first {
            direction(values.iter().map(|row| row[l][q]))
        } else {
            direction((0..n2).map(|j| values[l][j][q]))
        };
        match dir {
            None => return false,
            Some(0) => {}
            Some(d) if overall == 0 => overall = d,
            Some(d) if d != overall => return false,
            Some(_) => {}
        }
    }
    true
}

/// The maximum of `f` on `[a, b]` by golden-section search (unimodal assumed).
fn golden_max(
    f: &mut dyn FnMut(f64) -> Result<Option<f64>>,
    a: f64,
    b: f64,
) -> Result<Option<f64>> {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut a, mut b) = (a, b);
    let mut c = b - R * (b - a);
    let mut d = a + R * (b - a);
    let (Some(mut fc), Some(mut fd)) = (f(c)?, f(d)?) else {
        return Ok(None);
    };
    for _ in 0..SEARCH_ITERATIONS {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - R * (b - a);
            let Some(v) = f(c)? else { return Ok(None) };
            fc = v;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + R * (b - a);
            let Some(v) = f(d)? else { return Ok(None) };
            fd = v;
        }
    }
    Ok(Some(fc.max(fd)))
}

/// The ranges of the two quantities of `f` over `[m_lo, m_hi] x [k_lo, k_hi]`, with the
/// number of flights; `None` when a flight of the box reaches no apex.
///
/// # Errors
/// The first error of `f`.
pub(crate) fn range_of(
    f: &mut dyn Flyer,
    mass: (f64, f64),
    k: (f64, f64),
) -> Result<Option<([Interval; 2], usize)>> {
    let ms = axis(mass.0, mass.1, CHECK_POINTS);
    let ks = axis(k.0, k.1, CHECK_POINTS);
    let mut flights = 0usize;
    let mut grid: Vec<Vec<[f64; 2]>> = Vec::with_capacity(ms.len());
    for &m in &ms {
        let row: Vec<Values> = match <&[f64; CHECK_POINTS]>::try_from(ks.as_slice()) {
            Ok(full) => f.row(m, full)?.to_vec(),
            Err(_) => ks.iter().map(|&kk| f.at(m, kk)).collect::<Result<_>>()?,
        };
        flights += row.len();
        let Some(row) = row.into_iter().collect::<Option<Vec<[f64; 2]>>>() else {
            return Ok(None);
        };
        grid.push(row);
    }
    let mut out = [Interval {
        low: 0.0,
        high: 0.0,
        method: RangeMethod::Corners,
    }; 2];
    for (q, slot) in out.iter_mut().enumerate() {
        let in_m = monotone_along(&grid, q, true);
        let in_k = monotone_along(&grid, q, false);
        let found = if in_m && in_k {
            let corners = [
                grid[0][0][q],
                grid[0][ks.len() - 1][q],
                grid[ms.len() - 1][0][q],
                grid[ms.len() - 1][ks.len() - 1][q],
            ];
            Some(Interval {
                low: corners.iter().copied().fold(f64::INFINITY, f64::min),
                high: corners.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                method: RangeMethod::Corners,
            })
        } else if in_m || in_k {
            edge_search(f, &grid, &ms, &ks, q, in_k, &mut flights)?
        } else {
            sampled(f, mass, k, q, &mut flights)?
        };
        match found {
            Some(iv) => *slot = iv,
            None => return Ok(None),
        }
    }
    Ok(Some((out, flights)))
}

/// Extremes along the two edges of the monotone variable (`monotone_in_k`: the edges `k =
/// k_lo` and `k = k_hi`, searched along mass; else the mass edges, searched along `k`).
fn edge_search(
    eval: &mut dyn Flyer,
    grid: &[Vec<[f64; 2]>],
    ms: &[f64],
    ks: &[f64],
    q: usize,
    monotone_in_k: bool,
    flights: &mut usize,
) -> Result<Option<Interval>> {
    let (along, edges) = if monotone_in_k {
        (ms, [0, ks.len() - 1])
    } else {
        (ks, [0, ms.len() - 1])
    };
    let value = |i: usize, e: usize| {
        if monotone_in_k {
            grid[i][e][q]
        } else {
            grid[e][i][q]
        }
    };
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for &e in &edges {
        let row: Vec<f64> = (0..along.len()).map(|i| value(i, e)).collect();
        for &v in &row {
            low = low.min(v);
            high = high.max(v);
        }
        for sign in [1.0, -1.0] {
            // The best grid point of this edge (for the max, or for the min with sign -1).
            let best = (0..row.len())
                .max_by(|&a, &b| (sign * row[a]).total_cmp(&(sign * row[b])))
                .unwrap_or(0);
            if best == 0 || best + 1 >= row.len() {
                continue;
            }
            let fixed = if monotone_in_k { ks[e] } else { ms[e] };
            let mut f = |t: f64| -> Result<Option<f64>> {
                *flights += 1;
                let (m, k) = if monotone_in_k {
                    (t, fixed)
                } else {
                    (fixed, t)
                };
                Ok(eval.at(m, k)?.map(|v| sign * v[q]))
            };
            let Some(found) = golden_max(&mut f, along[best - 1], along[best + 1])? else {
                return Ok(None);
            };
            let v = sign * found;
            low = low.min(v);
            high = high.max(v);
        }
    }
    Ok(Some(Interval {
        low,
        high,
        method: RangeMethod::EdgeSearch,
    }))
}

fn sampled(
    eval: &mut dyn Flyer,
    mass: (f64, f64),
    k: (f64, f64),
    q: usize,
    flights: &mut usize,
) -> Result<Option<Interval>> {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for &m in &axis(mass.0, mass.1, SAMPLED_POINTS) {
        for &kk in &axis(k.0, k.1, SAMPLED_POINTS) {
            *flights += 1;
            let Some(v) = eval.at(m, kk)? else {
                return Ok(None);
            };
            low = low.min(v[q]);
            high = high.max(v[q]);
        }
    }
    Ok(Some(Interval {
        low,
        high,
        method: RangeMethod::Sampled,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fun<F: Fn(f64, f64) -> Values>(F, usize);

    impl<F: Fn(f64, f64) -> Values> Flyer for Fun<F> {
        fn at(&mut self, m: f64, k: f64) -> Result<Values> {
            self.1 += 1;
            Ok((self.0)(m, k))
        }
    }

    fn run(f: impl Fn(f64, f64) -> f64, mass: (f64, f64), k: (f64, f64)) -> Interval {
        let mut fun = Fun(|m, k| Some([f(m, k), f(m, k)]), 0);
        range_of(&mut fun, mass, k).unwrap().unwrap().0[0]
    }

    #[test]
    fn monotone_functions_use_the_corners() {
        let iv = run(
            |m, k| 1000.0 - 50.0 * m - 2000.0 * k,
            (1.0, 2.0),
            (0.01, 0.02),
        );
        assert_eq!(iv.method, RangeMethod::Corners);
        assert_eq!(iv.high, 1000.0 - 50.0 - 20.0);
        assert_eq!(iv.low, 1000.0 - 100.0 - 40.0);
    }

    #[test]
    fn an_interior_best_mass_is_found_on_the_edges() {
        // Falls with k, peaks in m at 1.3 (inside the box, between grid points 1.25 and 1.5).
        let f = |m: f64, k: f64| 100.0 - (m - 1.3) * (m - 1.3) - 10.0 * k;
        let iv = run(f, (1.0, 2.0), (0.0, 1.0));
        assert_eq!(iv.method, RangeMethod::EdgeSearch);
        assert!((iv.high - 100.0).abs() < 1e-12, "{}", iv.high);
        assert!((iv.low - (100.0 - 0.49 - 10.0)).abs() < 1e-12);
    }

    #[test]
    fn a_saddle_falls_back_to_sampling() {
        // Neither monotone in m nor in k: a saddle centred in the box.
        let f = |m: f64, k: f64| (m - 1.5) * (m - 1.5) - (k - 0.5) * (k - 0.5);
        let iv = run(f, (1.0, 2.0), (0.0, 1.0));
        assert_eq!(iv.method, RangeMethod::Sampled);
        // The 17-point grid holds m = 1, 1.5, 2 and k = 0, 0.5, 1, so it finds the extremes.
        assert!((iv.high - 0.25).abs() < 1e-12 && (iv.low + 0.25).abs() < 1e-12);
    }

    #[test]
    fn a_box_without_width_is_one_flight() {
        let mut one = Fun(|_, _| Some([1.0, 2.0]), 0);
        let (iv, flights) = range_of(&mut one, (1.0, 1.0), (0.5, 0.5)).unwrap().unwrap();
        assert_eq!((flights, one.1, iv[1].low, iv[1].high), (1, 1, 2.0, 2.0));
        let mut none = Fun(|_, _| None, 0);
        assert!(
            range_of(&mut none, (1.0, 2.0), (0.5, 0.6))
                .unwrap()
                .is_none()
        );
    }
}
