//! `qmcsampling._core`: the Python bindings of the `sampling` crate.
//!
//! The crate computes every number; this layer converts arguments, allocates the numpy
//! arrays the crate fills in place, releases the GIL while it works and polls for Ctrl-C
//! between blocks. The scipy-compatible classes, docstrings and argument checks of the
//! public API live in the pure-Python package `qmcsampling` around this module.

mod cubature;
mod discrepancy;
mod engines;
mod errors;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<engines::Engine>()?;
    m.add_function(wrap_pyfunction!(discrepancy::l2_discrepancy, m)?)?;
    m.add_function(wrap_pyfunction!(discrepancy::star_discrepancy, m)?)?;
    m.add_function(wrap_pyfunction!(cubature::integrate, m)?)?;
    m.add_function(wrap_pyfunction!(cubature::rqmc_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(cubature::builtin_names, m)?)?;
    m.add("SOBOL_MAX_DIMS", sampling::sobol::MAX_DIMS)?;
    m.add("HALTON_MAX_DIMS", sampling::Halton::MAX_DIMS)?;
    m.add("LATTICE_MAX_DIMS", sampling::lattice::KUO_DIMS)?;
    m.add(
        "LATTICE_MAX_LOG2_POINTS",
        sampling::lattice::KUO_LOG2_POINTS,
    )?;
    m.add(
        "INTERLACED_MAX_ALPHA",
        sampling::sobol::interlaced::MAX_ALPHA,
    )?;
    Ok(())
}
