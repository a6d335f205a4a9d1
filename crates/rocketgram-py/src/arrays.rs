//! numpy arrays from Rust vectors (always float64 or uint8/bool, C order).

use numpy::ndarray::{Array, Dimension, IntoDimension, ShapeBuilder};
use numpy::{Element, IntoPyArray, PyArray, PyArray1, PyArray2, ToPyArray};
use pyo3::prelude::*;

use crate::error::PyRocketgramError;

/// A 1-D array copied from a slice.
pub fn vector<'py, T: Element>(py: Python<'py>, values: &[T]) -> Bound<'py, PyArray1<T>> {
    values.to_pyarray(py)
}

/// An array of `shape` (C order) owning `values`.
pub fn shaped<'py, T: Element, D: Dimension, S: IntoDimension<Dim = D>>(
    py: Python<'py>,
    values: Vec<T>,
    shape: S,
) -> PyResult<Bound<'py, PyArray<T, D>>> {
    let array = Array::from_shape_vec(shape.into_dimension().into_shape_with_order(), values)
        .map_err(|e| PyRocketgramError::Internal(format!("array shape: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// A 2-D float array `(rows, cols)` owning `values` (row-major).
pub fn matrix(
    py: Python<'_>,
    values: Vec<f64>,
    shape: (usize, usize),
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    shaped(py, values, [shape.0, shape.1])
}
