//! The crate's errors as Python exceptions, and the last-resort guard against panics.

use pyo3::exceptions::{PyOverflowError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sampling::Error;
use sampling::discrepancy::DiscrepancyError;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A crate error as the Python exception a scipy user expects: a bad argument is a
/// `ValueError`, an index past what the construction can represent an `OverflowError`;
/// the message is the crate's.
pub fn to_py(e: Error) -> PyErr {
    match e {
        Error::IndexOutOfRange { .. } => PyOverflowError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A discrepancy input error (NaN, a coordinate outside the cube, no points) as a `ValueError`.
pub fn discrepancy_to_py(e: DiscrepancyError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The error type of the block-evaluated rules: a Python exception (the integrand's own,
/// unchanged, or a crate error converted by [`to_py`]).
pub struct Failure(pub PyErr);

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure(to_py(e))
    }
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Failure(e)
    }
}

/// Runs `body`, turning a panic into a `RuntimeError`, so that Python never sees pyo3's
/// `PanicException` (a `BaseException` that `except Exception` does not catch). Every
/// argument is validated before the crate sees it; this only catches what validation
/// missed.
pub fn guard<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(PyRuntimeError::new_err(format!(
                "internal error in qmcsampling (please report it): {what}"
            )))
        }
    }
}
