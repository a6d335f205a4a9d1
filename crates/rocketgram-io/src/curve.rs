//! Turning the points of a file into a [`ThrustCurve`], the same way for both formats.

use std::path::Path;

use rocketgram_core::ThrustCurve;

use crate::error::{Error, Location, Result};
use crate::parsed::{Warning, WarningKind};

/// One point as read: time s, thrust N (both finite and `>= 0`, checked by the parser, which
/// knows the line), and RockSim's propellant remaining, g.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Point {
    pub t: f64,
    pub f: f64,
    pub m: Option<f64>,
}

/// Builds the curve: points out of time order are sorted (stably, so vertical steps keep their
/// order) with a [`WarningKind::PointsReordered`] warning, and a curve starting after `t = 0`
/// gets the implicit `(0, 0)` start of RASP (its `m` is the first point's).
///
/// Returns the curve, the points it was built from (sorted, with the start) and the warnings.
///
/// # Errors
/// [`Error::Parse`] at `location` when the points make no curve (no points, zero impulse...).
pub(crate) fn build_curve(
    mut points: Vec<Point>,
    path: &Path,
    location: Location,
) -> Result<(ThrustCurve, Vec<Point>, Vec<Warning>)> {
    let mut warnings = Vec::new();
    let Some(first) = points.first().copied() else {
        return Err(Error::parse(path, location, "no data points"));
    };
    if let Some(i) = points.windows(2).position(|w| w[1].t < w[0].t) {
        let (before, after) = (points[i].t, points[i + 1].t);
        points.sort_by(|a, b| a.t.total_cmp(&b.t));
        warnings.push(Warning {
            kind: WarningKind::PointsReordered,
            message: format!(
                "time goes back from {before} s to {after} s (point {}); points sorted by time",
                i + 2
            ),
        });
    }
    let first = points.first().copied().unwrap_or(first);
    if first.t > 0.0 {
        points.insert(
            0,
            Point {
                t: 0.0,
                f: 0.0,
                m: first.m,
            },
        );
    }
    let pairs: Vec<(f64, f64)> = points.iter().map(|p| (p.t, p.f)).collect();
    let curve =
        ThrustCurve::new(&pairs).map_err(|e| Error::parse(path, location, e.to_string()))?;
    Ok((curve, points, warnings))
}
