//! Guaranteed cubature (QMCPy's CubQMCNetG and CubQMCLatticeG stopping rules) and RQMC
//! estimates, for a vectorised Python callable or a built-in integrand evaluated in Rust.

use crate::engines::Engine;
use crate::errors::{Failure, guard, to_py};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use sampling::cubature::integrands::{GenzFamily, Integrand};
use sampling::cubature::rqmc::rqmc_estimate_blocks;
use sampling::cubature::{
    Cubature, LatticeRule, NetRule, Periodization, Tolerance, cub_lattice_g_blocks,
    cub_net_g_blocks,
};
use sampling::normal::{keister, keister_exact};
use sampling::scramble::derive_seed;
use sampling::{Lattice, Sobol, SobolScramble};
use std::time::Instant;

/// A pointwise integrand on `[0,1)^d`, callable from rayon's threads.
type PointFn = Box<dyn Fn(&[f64]) -> f64 + Sync + Send>;

/// A built-in integrand: its function on `[0,1)^d` and its exact integral.
struct Builtin {
    f: PointFn,
    exact: f64,
}

/// The names [`builtin`] knows: Keister's integrand and Genz's six families.
#[pyfunction]
pub fn builtin_names() -> Vec<&'static str> {
    let mut names = vec!["keister"];
    names.extend(GenzFamily::NAMES);
    names
}

/// The built-in integrand `name` in `d` dimensions (Genz parameters drawn from `seed`, as
/// `ir integrate` draws them).
fn builtin(name: &str, d: usize, seed: u64) -> PyResult<Builtin> {
    if name == "keister" {
        return Ok(Builtin {
            f: Box::new(keister),
            exact: keister_exact(d),
        });
    }
    let family: GenzFamily = name.parse().map_err(|_| {
        PyValueError::new_err(format!(
            "unknown integrand {name:?} (expected a callable or one of: {})",
            builtin_names().join(", ")
        ))
    })?;
    let g = Integrand::genz(family, d, seed).map_err(to_py)?;
    let exact = g.exact();
    Ok(Builtin {
        f: Box::new(move |x: &[f64]| g.eval(x)),
        exact,
    })
}

/// The integrand of a cubature: a Python callable (checked by the Python layer to return
/// `n` finite `float64` values for `n` points) or a built-in one.
enum Integrand01 {
    Python(Py<PyAny>),
    Rust(Builtin),
}

/// Points per parallel task of a built-in integrand's block.
const TASK_POINTS: usize = 1024;

impl Integrand01 {
    /// Writes `values[k]` = f(point k of `points`); polls Ctrl-C first. Runs without the
    /// GIL and takes it for the Python callable.
    fn eval(&self, d: usize, points: &[f64], values: &mut [f64]) -> Result<(), Failure> {
        match self {
            Integrand01::Rust(b) => {
                Python::attach(|py| py.check_signals())?;
                points
                    .par_chunks(TASK_POINTS * d)
                    .zip(values.par_chunks_mut(TASK_POINTS))
                    .for_each(|(x, v)| {
                        for (v, p) in v.iter_mut().zip(x.chunks_exact(d)) {
                            *v = (b.f)(p);
                        }
                    });
                Ok(())
            }
            Integrand01::Python(f) => Python::attach(|py| {
                py.check_signals()?;
                let rows = values.len();
                let x = PyArray1::from_slice(py, points).reshape([rows, d])?;
                let y = f.bind(py).call1((x,))?;
                let y: PyReadonlyArray1<'_, f64> = y.extract()?;
                let y = y
                    .as_slice()
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                if y.len() != rows {
                    return Err(PyValueError::new_err(format!(
                        "the integrand returned {} values for {rows} points",
                        y.len()
                    ))
                    .into());
                }
                values.copy_from_slice(y);
                Ok(())
            }),
        }
    }

    fn from_args(
        func: Option<Py<PyAny>>,
        name: Option<&str>,
        d: usize,
        seed: u64,
    ) -> PyResult<Self> {
        match (func, name) {
            (Some(f), None) => Ok(Integrand01::Python(f)),
            (None, Some(n)) => Ok(Integrand01::Rust(builtin(n, d, seed)?)),
            _ => Err(PyValueError::new_err(
                "give either a callable or the name of a built-in integrand",
            )),
        }
    }

    fn exact(&self) -> Option<f64> {
        match self {
            Integrand01::Rust(b) => Some(b.exact),
            Integrand01::Python(_) => None,
        }
    }
}

/// `(estimate, error_bound, n, met, time_s, exact)` of a guaranteed cubature.
type CubatureTuple = (f64, f64, u64, bool, f64, Option<f64>);

/// Integrates `func` (a vectorised callable) or the built-in `name` over `[0,1)^d` to
/// `max(abs_tol, rel_tol |I|)` with QMCPy's net (`method="net"`: linearly scrambled and
/// digitally shifted Sobol in natural order) or lattice rule (`"lattice"`: the shifted
/// Kuo–Nuyens lattice), from `2^m_init` to at most `2^m_limit` points.
#[pyfunction]
#[pyo3(signature = (func, name, d, abs_tol, rel_tol, method, m_init, m_limit, seed, scramble, baker, block))]
#[allow(clippy::too_many_arguments)]
pub fn integrate(
    py: Python<'_>,
    func: Option<Py<PyAny>>,
    name: Option<&str>,
    d: usize,
    abs_tol: f64,
    rel_tol: f64,
    method: &str,
    m_init: u32,
    m_limit: u32,
    seed: u64,
    scramble: bool,
    baker: bool,
    block: usize,
) -> PyResult<CubatureTuple> {
    guard(|| {
        let integrand = Integrand01::from_args(func, name, d, seed)?;
        let tol = Tolerance {
            abs: abs_tol,
            rel: rel_tol,
        };
        let eval = |x: &[f64], v: &mut [f64]| integrand.eval(d, x, v);
        // The points are built before the clock, as QMCPy builds its own before `integrate()`.
        let result: Result<(Cubature, f64), Failure> = match method {
            "net" => {
                let scramble = if scramble {
                    SobolScramble::Lms { seed }
                } else {
                    SobolScramble::None
                };
                let net = Sobol::scrambled(d, scramble).map_err(to_py)?;
                let rule = NetRule { m_init, m_limit };
                py.detach(|| {
                    let start = Instant::now();
                    let r = cub_net_g_blocks(&net, eval, tol, rule, block)?;
                    Ok((r, start.elapsed().as_secs_f64()))
                })
            }
            "lattice" => {
                let mut lattice = Lattice::new(d).map_err(to_py)?;
                if scramble {
                    lattice = lattice.shifted(seed);
                }
                let periodization = if baker {
                    Periodization::Baker
                } else {
                    Periodization::None
                };
                let rule = LatticeRule {
                    m_init,
                    m_limit,
                    periodization,
                };
                py.detach(|| {
                    let start = Instant::now();
                    let r = cub_lattice_g_blocks(&lattice, eval, tol, rule, block)?;
                    Ok((r, start.elapsed().as_secs_f64()))
                })
            }
            m => {
                return Err(PyValueError::new_err(format!(
                    "unknown method {m:?} (expected \"net\" or \"lattice\")"
                )));
            }
        };
        let (r, time_s) = result.map_err(|Failure(e)| e)?;
        Ok((
            r.estimate,
            r.error_bound,
            r.n,
            r.met,
            time_s,
            integrand.exact(),
        ))
    })
}

/// `(mean, std_error, ci_low, ci_high, replicates, points, exact)` of an RQMC estimate.
type RqmcTuple = (f64, f64, f64, f64, usize, u64, Option<f64>);

/// The RQMC estimate of `func` (or the built-in `name`) from `repetitions` independent
/// randomisations of `engine` (replicate `r` seeded by the crate's `derive_seed(seed, r)`),
/// each averaging its first `n` points, with a two-sided Student-t interval.
#[pyfunction]
#[pyo3(signature = (func, name, engine, n, repetitions, confidence, genz_seed, block))]
#[allow(clippy::too_many_arguments)]
pub fn rqmc_estimate(
    py: Python<'_>,
    func: Option<Py<PyAny>>,
    name: Option<&str>,
    engine: &Engine,
    n: u64,
    repetitions: usize,
    confidence: f64,
    genz_seed: u64,
    block: usize,
) -> PyResult<RqmcTuple> {
    guard(|| {
        let (spec, seed) = engine.spec();
        if !spec.is_randomized() {
            return Err(PyValueError::new_err(
                "an RQMC estimate needs a randomised engine (scramble=True): the replicates of an unrandomised one are all the same points",
            ));
        }
        let d = spec.dims();
        let integrand = Integrand01::from_args(func, name, d, genz_seed)?;
        let make = |r: u64| {
            // Each replicate is built when the estimate reaches it (its tables are freed
            // after it); a build error is impossible here, the engine itself was built.
            spec.build(derive_seed(seed, r))
                .map(|s| s.into_dyn())
                .map_err(|e| sampling::Error::InvalidParameter(e.to_string()))
        };
        let eval = |x: &[f64], v: &mut [f64]| integrand.eval(d, x, v);
        let r = py
            .detach(|| rqmc_estimate_blocks(make, n, repetitions, confidence, block, eval))
            .map_err(|Failure(e)| e)?;
        Ok((
            r.mean,
            r.std_error,
            r.ci_low,
            r.ci_high,
            r.replicates,
            r.points,
            integrand.exact(),
        ))
    })
}
