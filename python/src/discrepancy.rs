//! Discrepancies of a sample: the L2 family (scipy's four and the symmetric one) and the
//! exact or bracketed star discrepancy.

use crate::errors::{discrepancy_to_py, guard};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sampling::discrepancy::{
    L2Accumulator, L2Method, PointSet, StarOptions, check_star_options, star_discrepancy as star,
};

/// Points per chunk added to the accumulator between two Ctrl-C polls: large enough to keep
/// the accumulator's parallel loop busy (its cross terms are `O(chunk · N · d)`).
const CHUNK: usize = 4096;

/// A copy of the sample's coordinates (the computation runs without the GIL, when another
/// Python thread could write to the caller's array) and its dimension.
fn coordinates(sample: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, usize)> {
    let d = sample.shape()[1];
    let data = sample
        .as_slice()
        .map_err(|e| PyValueError::new_err(e.to_string()))?
        .to_vec();
    Ok((data, d))
}

/// The L2 discrepancy `method` (l2-star, centered, wrap-around, mixture or symmetric) of an
/// `(n, d)` C-contiguous sample: `D²` if `squared`, else `D`.
#[pyfunction]
pub fn l2_discrepancy(
    py: Python<'_>,
    sample: PyReadonlyArray2<'_, f64>,
    method: &str,
    squared: bool,
) -> PyResult<f64> {
    guard(|| {
        let method: L2Method = method.parse().map_err(discrepancy_to_py)?;
        let (data, d) = coordinates(&sample)?;
        // Checks the whole set first (NaN, outside [0, 1], no points), so a bad value far
        // down the sample fails at once rather than after the chunks before it.
        let all = PointSet::new(&data, d).map_err(discrepancy_to_py)?;
        let mut acc = L2Accumulator::new(method, d).map_err(discrepancy_to_py)?;
        let n = all.len();
        let mut done = 0;
        while done < n {
            let end = (done + CHUNK).min(n);
            let chunk = PointSet::new(&data[done * d..end * d], d).map_err(discrepancy_to_py)?;
            py.detach(|| acc.extend(&chunk))
                .map_err(discrepancy_to_py)?;
            py.check_signals()?;
            done = end;
        }
        if squared { acc.squared() } else { acc.value() }.map_err(discrepancy_to_py)
    })
}

/// The star discrepancy of an `(n, d)` sample: `(lower, upper, exact, corner, count,
/// closed)`, the interval and the anchored box `[0, corner)` (or `[0, corner]`) holding
/// `count` points that attains the lower bound.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn star_discrepancy(
    py: Python<'_>,
    sample: PyReadonlyArray2<'_, f64>,
    exact_work: f64,
    max_cells: usize,
    tolerance: f64,
) -> PyResult<(f64, f64, bool, Vec<f64>, usize, bool)> {
    guard(|| {
        let options = StarOptions {
            exact_work_limit: exact_work,
            max_cells,
            tolerance,
        };
        check_star_options(&options).map_err(discrepancy_to_py)?;
        let (data, d) = coordinates(&sample)?;
        let points = PointSet::new(&data, d).map_err(discrepancy_to_py)?;
        let s = py.detach(|| star(&points, &options));
        let exact = s.is_exact();
        let w = s.witness;
        Ok((s.lower, s.upper, exact, w.corner, w.count, w.closed))
    })
}
