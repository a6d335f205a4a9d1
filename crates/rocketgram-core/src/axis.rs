//! Chart axes: a range, a scale (linear or logarithmic) and the grid of points along it.
//!
//! Plot coordinates run from 0 to 1 along an axis. Level lines are traced and splined in plot
//! coordinates, so a Bézier segment is exact on the chart whatever the scale: its control points
//! are mapped back to data values point by point ([`Axis::from_plot`]), which is exactly what a
//! plotting library does when it draws a `curveto` path on a logarithmic axis.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How data values map to plot coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `u = (v - min) / (max - min)`.
    Linear,
    /// `u = ln(v / min) / ln(max / min)`; needs `min > 0`.
    Log,
}

crate::named_enum!(Scale, "k_scale", [
    Linear => "linear": "evenly spaced values",
    Log => "log": "evenly spaced logarithms",
]);

/// A chart axis with `points` grid points from `min` to `max` (both included).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Axis {
    /// Smallest value (SI units of the quantity).
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Number of grid points, >= 2.
    pub points: usize,
    /// Linear or logarithmic.
    pub scale: Scale,
}

impl Axis {
    /// A validated axis.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless `min` and `max` are finite with `min < max` (and `min > 0`
    /// on a log scale) and `points >= 2`.
    pub fn new(
        name: &'static str,
        min: f64,
        max: f64,
        points: usize,
        scale: Scale,
    ) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(Error::OutOfRange {
                name,
                value: min,
                allowed: "finite with min < max",
            });
        }
        if scale == Scale::Log && min <= 0.0 {
            return Err(Error::OutOfRange {
                name,
                value: min,
                allowed: "> 0 on a log scale",
            });
        }
        if points < 2 {
            return Err(Error::OutOfRange {
                name: "grid points",
                value: points as f64,
                allowed: ">= 2 per axis",
            });
        }
        Ok(Self {
            min,
            max,
            points,
            scale,
        })
    }

    /// Plot coordinate of a data value.
    #[must_use]
    pub fn to_plot(&self, value: f64) -> f64 {
        match self.scale {
            Scale::Linear => (value - self.min) / (self.max - self.min),
            Scale::Log => (value / self.min).ln() / (self.max / self.min).ln(),
        }
    }

    /// Data value at a plot coordinate.
    #[must_use]
    pub fn from_plot(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        }
    }

    /// The data value of grid point `i` (exact at both ends).
    #[must_use]
    pub fn value(&self, i: usize) -> f64 {
        if i + 1 >= self.points {
            return self.max;
        }
        self.from_plot(i as f64 / (self.points - 1) as f64)
    }

    /// All grid values.
    #[must_use]
    pub fn values(&self) -> Vec<f64> {
        (0..self.points).map(|i| self.value(i)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_and_log_round_trip() {
        let lin = Axis::new("mass", 1.0, 5.0, 5, Scale::Linear).unwrap();
        assert_eq!(lin.values(), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        let log = Axis::new("K", 1e-3, 1e-1, 3, Scale::Log).unwrap();
        assert!((log.value(1) - 1e-2).abs() < 1e-15);
        for u in [0.0, 0.3, 1.0] {
            assert!((log.to_plot(log.from_plot(u)) - u).abs() < 1e-14);
            assert!((lin.to_plot(lin.from_plot(u)) - u).abs() < 1e-14);
        }
    }

    #[test]
    fn rejects_bad_axes() {
        assert!(Axis::new("K", 0.0, 1.0, 10, Scale::Log).is_err());
        assert!(Axis::new("mass", 2.0, 1.0, 10, Scale::Linear).is_err());
        assert!(Axis::new("mass", 1.0, 2.0, 1, Scale::Linear).is_err());
        assert!(Axis::new("mass", 1.0, f64::INFINITY, 5, Scale::Linear).is_err());
    }
}
