//! Parametric cubic splines through level-line support points, emitted as cubic Bézier segments.
//!
//! The support points `P_i = (x_i, y_i)` (plot coordinates) get the chord-length parameter
//! `s_0 = 0, s_{i+1} = s_i + |P_{i+1} - P_i|`. Each coordinate is a C² cubic spline in `s` with
//! not-a-knot end conditions (it reproduces any cubic exactly, which natural end conditions do
//! not: their zero curvature at the ends bends the line where it leaves the chart). The slopes
//! `P'(s_i)` solve one tridiagonal system for both coordinates (the Thomas algorithm, `O(n)`:
//! the not-a-knot end rows are tridiagonal too). Segment `i` is the
//! Bézier curve with control points (physics.md §6, not the paper's swapped formula)
//!
//! ```text
//! B0 = P_i,  B1 = P_i + h/3 P'(s_i),  B2 = P_{i+1} - h/3 P'(s_{i+1}),  B3 = P_{i+1},  h = s_{i+1} - s_i.
//! ```

use nalgebra::{DVector, Dyn, OMatrix, U2};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A point of the plane (plot coordinates).
pub type Point = [f64; 2];

/// The Euclidean distance from `a` to `b`.
#[must_use]
pub(crate) fn distance(a: Point, b: Point) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// One cubic Bézier segment: start, two control points, end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bezier {
    /// The four control points `B0..B3`.
    pub points: [Point; 4],
}

impl Bezier {
    /// The point at curve parameter `u` in `[0, 1]` (de Casteljau).
    #[must_use]
    pub fn at(&self, u: f64) -> Point {
        let [b0, b1, b2, b3] = self.points;
        let w = 1.0 - u;
        let c0 = w * w * w;
        let c1 = 3.0 * w * w * u;
        let c2 = 3.0 * w * u * u;
        let c3 = u * u * u;
        [
            c0 * b0[0] + c1 * b1[0] + c2 * b2[0] + c3 * b3[0],
            c0 * b0[1] + c1 * b1[1] + c2 * b2[1] + c3 * b3[1],
        ]
    }
}

/// Slopes `dP/ds` at the knots of the not-a-knot cubic spline through `values` at `params`
/// (strictly increasing). Works on both coordinates at once: `values` is `n x 2`.
fn knot_slopes(params: &[f64], values: &OMatrix<f64, Dyn, U2>) -> Result<OMatrix<f64, Dyn, U2>> {
    let n = params.len();
    let h: Vec<f64> = params.windows(2).map(|w| w[1] - w[0]).collect();
    let delta = |i: usize, c: usize| (values[(i + 1, c)] - values[(i, c)]) / h[i];
    // The three diagonals: row i is `lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1]`.
    let (mut lower, mut diag, mut upper) = (
        DVector::<f64>::zeros(n),
        DVector::<f64>::zeros(n),
        DVector::<f64>::zeros(n),
    );
    let mut rhs = OMatrix::<f64, Dyn, U2>::zeros(n);
    if n == 2 {
        for c in 0..2 {
            rhs[(0, c)] = delta(0, c);
            rhs[(1, c)] = delta(0, c);
        }
        return Ok(rhs);
    }
    if n == 3 {
        // Not-a-knot with three points is the parabola through them.
        let (h0, h1) = (h[0], h[1]);
        for c in 0..2 {
            let (d0, d1) = (delta(0, c), delta(1, c));
            let curvature = (d1 - d0) / (h0 + h1); // half the second derivative
            rhs[(0, c)] = d0 - curvature * h0;
            rhs[(1, c)] = d0 + curvature * h0;
            rhs[(2, c)] = d1 + curvature * h1;
        }
        return Ok(rhs);
    }
    // Interior rows: C² continuity at knot i.
    for i in 1..n - 1 {
        lower[i] = h[i];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        upper[i] = h[i - 1];
        for c in 0..2 {
            rhs[(i, c)] = 3.0 * (h[i] * delta(i - 1, c) + h[i - 1] * delta(i, c));
        }
    }
    // Not-a-knot ends: the third derivative is continuous at the second and last-but-one knot.
    let (h0, h1) = (h[0], h[1]);
    diag[0] = h1;
    upper[0] = h0 + h1;
    let (hl, hm) = (h[n - 2], h[n - 3]);
    lower[n - 1] = hl + hm;
    diag[n - 1] = hm;
    for c in 0..2 {
        rhs[(0, c)] =
            ((h0 + 2.0 * (h0 + h1)) * h1 * delta(0, c) + h0 * h0 * delta(1, c)) / (h0 + h1);
        rhs[(n - 1, c)] =
            (hl * hl * delta(n - 3, c) + (2.0 * (hm + hl) + hl) * hm * delta(n - 2, c)) / (hm + hl);
    }
    solve_tridiagonal(&lower, &mut diag, &upper, rhs).ok_or_else(|| Error::InvalidSpline {
        reason: "the spline's linear system is singular".to_owned(),
    })
}

/// Solves the tridiagonal system `(lower, diag, upper) x = rhs` for both columns of `rhs` by
/// the Thomas algorithm (elimination without pivoting, `O(n)`): stable for the spline's
/// system, whose interior rows are diagonally dominant and whose first elimination step turns
/// the not-a-knot row's pivot `h1` into `h0 + h1 > 0` (tests `reproduces_any_cubic_exactly`,
/// `tridiagonal_solve_equals_a_dense_lu`).
/// `None` where a pivot is zero or not finite.
fn solve_tridiagonal(
    lower: &DVector<f64>,
    diag: &mut DVector<f64>,
    upper: &DVector<f64>,
    mut rhs: OMatrix<f64, Dyn, U2>,
) -> Option<OMatrix<f64, Dyn, U2>> {
    let n = diag.len();
    for i in 1..n {
        let pivot = diag[i - 1];
        if !(pivot.is_finite() && pivot != 0.0) {
            return None;
        }
        let factor = lower[i] / pivot;
        diag[i] -= factor * upper[i - 1];
        for c in 0..2 {
            rhs[(i, c)] -= factor * rhs[(i - 1, c)];
        }
    }
    for i in (0..n).rev() {
        if !(diag[i].is_finite() && diag[i] != 0.0) {
            return None;
        }
        for c in 0..2 {
            let next = if i + 1 < n {
                upper[i] * rhs[(i + 1, c)]
            } else {
                0.0
            };
            rhs[(i, c)] = (rhs[(i, c)] - next) / diag[i];
        }
    }
    Some(rhs)
}

/// The not-a-knot cubic spline through `points` as Bézier segments (one per pair of points).
///
/// # Errors
/// [`Error::InvalidSpline`] with fewer than two points, a non-finite point, or two consecutive
/// equal points (zero chord length).
pub fn bezier_spline(points: &[Point]) -> Result<Vec<Bezier>> {
    if points.len() < 2 {
        return Err(Error::InvalidSpline {
            reason: format!("needs at least 2 support points, has {}", points.len()),
        });
    }
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::InvalidSpline {
            reason: "a support point is not finite".to_owned(),
        });
    }
    let mut params = Vec::with_capacity(points.len());
    let mut s = 0.0;
    params.push(s);
    for (i, w) in points.windows(2).enumerate() {
        let chord = distance(w[0], w[1]);
        if chord <= 0.0 {
            return Err(Error::InvalidSpline {
                reason: format!("support points {i} and {} coincide", i + 1),
            });
        }
        s += chord;
        params.push(s);
    }
    let values = OMatrix::<f64, Dyn, U2>::from_fn(points.len(), |r, c| points[r][c]);
    hermite_to_bezier(&params, &values)
}

/// Bézier segments of the C² spline through `values` (n x 2) at parameters `params`.
fn hermite_to_bezier(params: &[f64], values: &OMatrix<f64, Dyn, U2>) -> Result<Vec<Bezier>> {
    let slopes = knot_slopes(params, values)?;
    let point = |i: usize| [values[(i, 0)], values[(i, 1)]];
    Ok((0..params.len() - 1)
        .map(|i| {
            let h3 = (params[i + 1] - params[i]) / 3.0;
            let (p0, p3) = (point(i), point(i + 1));
            Bezier {
                points: [
                    p0,
                    [p0[0] + h3 * slopes[(i, 0)], p0[1] + h3 * slopes[(i, 1)]],
                    [
                        p3[0] - h3 * slopes[(i + 1, 0)],
                        p3[1] - h3 * slopes[(i + 1, 1)],
                    ],
                    p3,
                ],
            }
        })
        .collect())
}

/// Cubic spline through `(params[i], values[i])` as Bézier segments in the `(s, value)` plane:
/// the one-dimensional form used to check the end conditions against closed forms.
#[cfg(test)]
fn spline_1d(params: &[f64], values: &[f64]) -> Vec<Bezier> {
    let v =
        OMatrix::<f64, Dyn, U2>::from_fn(
            values.len(),
            |r, c| if c == 0 { params[r] } else { values[r] },
        );
    hermite_to_bezier(params, &v).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_any_cubic_exactly() {
        // Not-a-knot splines are exact for cubics: f(s) = 2 - s + 0.5 s^2 - 0.3 s^3 on uneven knots.
        let f = |s: f64| 2.0 - s + 0.5 * s * s - 0.3 * s * s * s;
        let params = [0.0, 0.4, 1.0, 1.3, 2.2, 3.0, 3.1];
        let values: Vec<f64> = params.iter().map(|&s| f(s)).collect();
        for (n_points, segs) in [
            (7, spline_1d(&params, &values)),
            (4, spline_1d(&params[..4], &values[..4])),
        ] {
            assert_eq!(segs.len(), n_points - 1);
            for seg in segs {
                for u in [0.1, 0.5, 0.77] {
                    let [s, v] = seg.at(u);
                    assert!((v - f(s)).abs() < 1e-12, "at s = {s}: {v} vs {}", f(s));
                }
            }
        }
    }

    /// The Thomas solve equals nalgebra's dense LU on the spline systems of uneven knots, and
    /// a spline of 100 000 points (a size a dense solve could not hold) still reproduces a
    /// cubic.
    #[test]
    fn tridiagonal_solve_equals_a_dense_lu() {
        for n in [4usize, 5, 9, 40] {
            // Uneven knot spacings from a fixed sequence.
            let params: Vec<f64> = (0..n)
                .scan(0.0, |s, i| {
                    *s += 0.2 + ((i * 7919) % 13) as f64 / 10.0;
                    Some(*s)
                })
                .collect();
            let h: Vec<f64> = params.windows(2).map(|w| w[1] - w[0]).collect();
            let (mut lower, mut diag, mut upper) = (
                DVector::<f64>::zeros(n),
                DVector::<f64>::zeros(n),
                DVector::<f64>::zeros(n),
            );
            for i in 1..n - 1 {
                (lower[i], diag[i], upper[i]) = (h[i], 2.0 * (h[i - 1] + h[i]), h[i - 1]);
            }
            (diag[0], upper[0]) = (h[1], h[0] + h[1]);
            (lower[n - 1], diag[n - 1]) = (h[n - 2] + h[n - 3], h[n - 3]);
            let rhs = OMatrix::<f64, Dyn, U2>::from_fn(n, |r, c| (r as f64 + 1.0).sin() + c as f64);
            let dense =
                nalgebra::DMatrix::<f64>::from_fn(n, n, |r, c| match c as isize - r as isize {
                    -1 => lower[r],
                    0 => diag[r],
                    1 => upper[r],
                    _ => 0.0,
                });
            let expected = dense.lu().solve(&rhs).unwrap();
            let got = solve_tridiagonal(&lower, &mut diag.clone(), &upper, rhs).unwrap();
            let scale = expected.amax();
            assert!((got - expected).amax() < 1e-12 * scale, "n = {n}");
        }
        let f = |s: f64| 1.0 + s - 0.25 * s * s * s;
        let params: Vec<f64> = (0..100_000).map(|i| f64::from(i) * 1e-4).collect();
        let values: Vec<f64> = params.iter().map(|&s| f(s)).collect();
        for seg in spline_1d(&params, &values).iter().step_by(9973) {
            let [s, v] = seg.at(0.5);
            assert!((v - f(s)).abs() < 1e-9, "at s = {s}");
        }
    }

    #[test]
    fn three_points_give_the_parabola() {
        let f = |s: f64| 1.0 + 2.0 * s - 3.0 * s * s;
        let params = [0.0, 0.3, 1.0];
        let values: Vec<f64> = params.iter().map(|&s| f(s)).collect();
        for seg in spline_1d(&params, &values) {
            let [s, v] = seg.at(0.4);
            assert!((v - f(s)).abs() < 1e-13);
        }
    }

    #[test]
    fn passes_through_support_points_and_is_c1() {
        // Points on a unit circle arc: the spline interpolates them and the tangent is continuous.
        let points: Vec<Point> = (0..12)
            .map(|i| {
                let a = 0.1 * f64::from(i);
                [a.cos(), a.sin()]
            })
            .collect();
        let segs = bezier_spline(&points).unwrap();
        for (i, seg) in segs.iter().enumerate() {
            assert_eq!(seg.at(0.0), points[i]);
            assert_eq!(seg.at(1.0), points[i + 1]);
            // Midpoint stays on the circle to the accuracy of a 0.1 rad cubic spline.
            let [x, y] = seg.at(0.5);
            assert!((x.hypot(y) - 1.0).abs() < 1e-5);
        }
        for w in segs.windows(2) {
            let out = [
                w[0].points[3][0] - w[0].points[2][0],
                w[0].points[3][1] - w[0].points[2][1],
            ];
            let inn = [
                w[1].points[1][0] - w[1].points[0][0],
                w[1].points[1][1] - w[1].points[0][1],
            ];
            let cross = out[0] * inn[1] - out[1] * inn[0];
            assert!(cross.abs() < 1e-12, "kink between segments");
        }
    }

    #[test]
    fn two_points_give_a_straight_segment() {
        let segs = bezier_spline(&[[0.0, 0.0], [3.0, 3.0]]).unwrap();
        let [x, y] = segs[0].at(0.25);
        assert!((x - 0.75).abs() < 1e-15 && (y - 0.75).abs() < 1e-15);
    }

    #[test]
    fn rejects_degenerate_input() {
        assert!(bezier_spline(&[[0.0, 0.0]]).is_err());
        assert!(bezier_spline(&[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]).is_err());
        assert!(bezier_spline(&[[0.0, f64::NAN], [1.0, 1.0]]).is_err());
    }
}
