//! The point engines: one Python class over every sequence of the crate, which fills
//! numpy arrays in place on rayon's threads with the GIL released.

use crate::errors::{guard, to_py};
use numpy::{Element, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use sampling::{
    Halton, Hammersley, InterlacedScramble, InterlacedSobol, Lattice, Randomizer, Sequence, Skip,
    Sobol, SobolScramble,
};

/// How an engine was asked for: enough to build it again with another seed (the
/// replicates of an RQMC estimate).
#[derive(Clone, Debug)]
pub enum Spec {
    /// Sobol; `randomization` is none, shift, lms or owen; `gray` picks scipy's order.
    Sobol {
        d: usize,
        randomization: String,
        gray: bool,
    },
    /// Halton; `randomization` is none, permutation or owen; `leap` 1 is plain.
    Halton {
        d: usize,
        randomization: String,
        leap: u64,
        skip: u64,
    },
    /// The Kuo–Nuyens rank-1 lattice in radical-inverse order.
    Lattice { d: usize, shift: bool, baker: bool },
    /// Dick's interlaced Sobol net of order `alpha`; none, shift or lms.
    Interlaced {
        d: usize,
        alpha: u32,
        randomization: String,
    },
    /// The `n`-point Hammersley set.
    Hammersley { d: usize, n: u64 },
}

/// A built sequence; Sobol and the lattice keep their concrete type for their `f32`
/// block fills (and Sobol for its Gray-code fill).
pub enum Seq {
    Sobol { sobol: Sobol, gray: bool },
    Lattice(Lattice),
    Other(Box<dyn Sequence>),
}

/// Sobol in Gray-code order as a [`Sequence`]: point `n` is the point of index
/// `n ^ (n >> 1)`, for the crate's functions that take any sequence (RQMC replicates).
struct GraySobol(Sobol);

impl Sequence for GraySobol {
    fn dims(&self) -> usize {
        self.0.dims()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        self.0.sample(index ^ (index >> 1), dim)
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        self.0.sample_f32(index ^ (index >> 1), dim)
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        self.0.fill_gray(start, out)
    }
}

fn unknown(kind: &str, randomization: &str, known: &str) -> PyErr {
    PyValueError::new_err(format!(
        "unknown randomization {randomization:?} for {kind} (expected one of: {known})"
    ))
}

impl Spec {
    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        match self {
            Spec::Sobol { d, .. }
            | Spec::Halton { d, .. }
            | Spec::Lattice { d, .. }
            | Spec::Interlaced { d, .. }
            | Spec::Hammersley { d, .. } => *d,
        }
    }

    /// Whether `seed` changes the points.
    pub fn is_randomized(&self) -> bool {
        match self {
            Spec::Sobol { randomization, .. }
            | Spec::Halton { randomization, .. }
            | Spec::Interlaced { randomization, .. } => randomization != "none",
            Spec::Lattice { shift, .. } => *shift,
            Spec::Hammersley { .. } => false,
        }
    }

    /// Builds the sequence with `seed`.
    pub fn build(&self, seed: u64) -> PyResult<Seq> {
        Ok(match self {
            Spec::Sobol {
                d,
                randomization,
                gray,
            } => {
                let scramble = match randomization.as_str() {
                    "none" => SobolScramble::None,
                    "shift" => SobolScramble::Shift { seed },
                    "lms" => SobolScramble::Lms { seed },
                    "owen" => SobolScramble::Owen { seed },
                    r => return Err(unknown("Sobol", r, "owen, lms, shift")),
                };
                Seq::Sobol {
                    sobol: Sobol::scrambled(*d, scramble).map_err(to_py)?,
                    gray: *gray,
                }
            }
            Spec::Halton {
                d,
                randomization,
                leap,
                skip,
            } => {
                let randomizer = match randomization.as_str() {
                    "none" => Randomizer::None,
                    "permutation" => Randomizer::Permutation { seed },
                    "owen" => Randomizer::Owen { seed },
                    r => return Err(unknown("Halton", r, "owen, permutation")),
                };
                let halton = if *leap == 1 {
                    Halton::scrambled(*d, randomizer)
                } else if randomizer == Randomizer::None {
                    Halton::leaped(*d, *leap)
                } else {
                    return Err(PyValueError::new_err(
                        "a leaped Halton sequence is not scrambled (the crate leaps plain Halton only)",
                    ));
                }
                .map_err(to_py)?;
                if *skip == 0 {
                    Seq::Other(Box::new(halton))
                } else {
                    Seq::Other(Box::new(Skip::new(halton, *skip).map_err(to_py)?))
                }
            }
            Spec::Lattice { d, shift, baker } => {
                let mut l = Lattice::new(*d).map_err(to_py)?;
                if *shift {
                    l = l.shifted(seed);
                }
                if *baker {
                    l = l.with_tent();
                }
                Seq::Lattice(l)
            }
            Spec::Interlaced {
                d,
                alpha,
                randomization,
            } => {
                let scramble = match randomization.as_str() {
                    "none" => InterlacedScramble::None,
                    "shift" => InterlacedScramble::Shift { seed },
                    "lms" => InterlacedScramble::Lms { seed },
                    r => return Err(unknown("InterlacedSobol", r, "lms, shift")),
                };
                let s = InterlacedSobol::scrambled(*d, *alpha, scramble).map_err(to_py)?;
                Seq::Other(Box::new(s))
            }
            Spec::Hammersley { d, n } => {
                Seq::Other(Box::new(Hammersley::new(*d, *n).map_err(to_py)?))
            }
        })
    }
}

impl Seq {
    fn dims(&self) -> usize {
        match self {
            Seq::Sobol { sobol, .. } => sobol.dims(),
            Seq::Lattice(l) => l.dims(),
            Seq::Other(s) => s.dims(),
        }
    }

    /// Points in the set: `len()`, or 2^64 for the infinite sequences (every `u64` index).
    fn limit(&self) -> u128 {
        let len = match self {
            Seq::Sobol { .. } => None,
            Seq::Lattice(l) => Some(l.max_points()),
            Seq::Other(s) => s.len(),
        };
        len.map_or(1u128 << 64, u128::from)
    }

    /// The sequence for the crate's generic functions, in this engine's order.
    pub fn into_dyn(self) -> Box<dyn Sequence> {
        match self {
            Seq::Sobol { sobol, gray: true } => Box::new(GraySobol(sobol)),
            Seq::Sobol { sobol, gray: false } => Box::new(sobol),
            Seq::Lattice(l) => Box::new(l),
            Seq::Other(s) => s,
        }
    }

    fn fill_f64(&self, start: u64, out: &mut [f64]) {
        match self {
            Seq::Sobol { sobol, gray: true } => sobol.fill_gray(start, out),
            Seq::Sobol { sobol, gray: false } => sobol.fill(start, out),
            Seq::Lattice(l) => l.fill(start, out),
            Seq::Other(s) => s.fill(start, out),
        }
    }

    fn fill_f32(&self, start: u64, out: &mut [f32]) {
        match self {
            Seq::Sobol { sobol, gray: true } => sobol.fill_gray_f32(start, out),
            Seq::Sobol { sobol, gray: false } => sobol.fill_f32(start, out),
            Seq::Lattice(l) => l.fill_f32(start, out),
            Seq::Other(s) => {
                // Each coordinate rounded once from its exact value (the crate's f32 path).
                let d = s.dims();
                for (k, row) in out.chunks_exact_mut(d).enumerate() {
                    s.point_f32(start + k as u64, row);
                }
            }
        }
    }
}

/// Coordinates per parallel task: enough to amortise a task's random-access start.
const TASK_COORDS: usize = 1 << 14;
/// Coordinates per slab: the GIL is retaken and Ctrl-C polled between slabs (32 MiB of
/// `f64`, some milliseconds of work).
const SLAB_COORDS: usize = 1 << 22;

/// Fills `out` (`rows × d`) with the points from `start`, in parallel tasks of whole rows.
fn fill_parallel<T: Send>(
    d: usize,
    start: u64,
    out: &mut [T],
    fill: &(impl Fn(u64, &mut [T]) + Sync),
) {
    let task_rows = (TASK_COORDS / d).max(64);
    if out.len() <= task_rows * d {
        return fill(start, out);
    }
    out.par_chunks_mut(task_rows * d)
        .enumerate()
        .for_each(|(k, chunk)| fill(start + (k * task_rows) as u64, chunk));
}

/// One engine of the Python layer (`qmcsampling.Sobol`, `Halton`, …): the built sequence,
/// its spec and its 64-bit seed.
#[pyclass(frozen, module = "qmcsampling._core")]
pub struct Engine {
    spec: Spec,
    seed: u64,
    seq: Seq,
}

impl Engine {
    fn make(spec: Spec, seed: u64) -> PyResult<Engine> {
        guard(|| {
            let seq = spec.build(seed)?;
            Ok(Engine { spec, seed, seq })
        })
    }

    /// The spec and seed, for the RQMC replicates.
    pub fn spec(&self) -> (&Spec, u64) {
        (&self.spec, self.seed)
    }

    /// Checks that the points `start .. start + n` exist.
    fn check_range(&self, start: u64, n: usize) -> PyResult<()> {
        let end = u128::from(start) + n as u128;
        if end > self.seq.limit() {
            return Err(PyOverflowError::new_err(format!(
                "points {start}..{end} are past the {} points of this sequence",
                self.seq.limit()
            )));
        }
        Ok(())
    }

    /// Writes the points from `start` into `out` (whole rows), a slab at a time with the
    /// GIL released, polling Ctrl-C between slabs.
    fn fill_slice<T: Send>(
        &self,
        py: Python<'_>,
        start: u64,
        out: &mut [T],
        fill: &(impl Fn(&Seq, u64, &mut [T]) + Sync),
    ) -> PyResult<()> {
        let d = self.seq.dims();
        let slab_rows = (SLAB_COORDS / d).max(1);
        for (s, slab) in out.chunks_mut(slab_rows * d).enumerate() {
            let first = start + (s * slab_rows) as u64;
            py.detach(|| fill_parallel(d, first, slab, &|i, o| fill(&self.seq, i, o)));
            py.check_signals()?;
        }
        Ok(())
    }

    fn fill_new<'py, T: Element + Copy + Send>(
        &self,
        py: Python<'py>,
        start: u64,
        n: usize,
        dtype: &str,
        fill: impl Fn(&Seq, u64, &mut [T]) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = self.seq.dims();
        self.check_range(start, n)?;
        if n.checked_mul(d)
            .and_then(|c| c.checked_mul(8))
            .is_none_or(|b| b > isize::MAX as usize)
        {
            return Err(PyOverflowError::new_err(format!(
                "{n} points of {d} coordinates do not fit in memory"
            )));
        }
        // numpy allocates the array (zeroed pages come from the OS for free); the crate
        // then writes the points straight into it.
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", dtype)?;
        let array = py
            .import("numpy")?
            .getattr("zeros")?
            .call(((n, d),), Some(&kwargs))?;
        let typed = array.cast::<PyArray2<T>>()?;
        let mut rw = typed.try_readwrite()?;
        let out = rw
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.fill_slice(py, start, out, &fill)?;
        drop(rw);
        Ok(array)
    }

    fn fill_existing<T: Element + Copy + Send>(
        &self,
        py: Python<'_>,
        start: u64,
        array: &Bound<'_, PyArray2<T>>,
        fill: impl Fn(&Seq, u64, &mut [T]) + Sync,
    ) -> PyResult<()> {
        let d = self.seq.dims();
        let shape = array.shape();
        if shape[1] != d {
            return Err(PyValueError::new_err(format!(
                "out has {} columns for points of {d} coordinates",
                shape[1]
            )));
        }
        self.check_range(start, shape[0])?;
        let mut rw = array.try_readwrite()?;
        let out = rw
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("out must be a C-contiguous array"))?;
        self.fill_slice(py, start, out, &fill)
    }
}

#[pymethods]
impl Engine {
    /// Sobol (Joe–Kuo) with `randomization` none, shift, lms or owen; Gray-code (scipy's)
    /// or natural order.
    #[staticmethod]
    fn sobol(d: usize, randomization: String, seed: u64, gray: bool) -> PyResult<Engine> {
        Engine::make(
            Spec::Sobol {
                d,
                randomization,
                gray,
            },
            seed,
        )
    }

    /// Halton with `randomization` none, permutation or owen; `leap` 1 for none.
    #[staticmethod]
    fn halton(
        d: usize,
        randomization: String,
        seed: u64,
        leap: u64,
        skip: u64,
    ) -> PyResult<Engine> {
        Engine::make(
            Spec::Halton {
                d,
                randomization,
                leap,
                skip,
            },
            seed,
        )
    }

    /// The Kuo–Nuyens lattice, optionally shifted by `seed` and tent-transformed.
    #[staticmethod]
    fn lattice(d: usize, shift: bool, seed: u64, baker: bool) -> PyResult<Engine> {
        Engine::make(Spec::Lattice { d, shift, baker }, seed)
    }

    /// Interlaced Sobol of order `alpha` with `randomization` none, shift or lms.
    #[staticmethod]
    fn interlaced(d: usize, alpha: u32, randomization: String, seed: u64) -> PyResult<Engine> {
        Engine::make(
            Spec::Interlaced {
                d,
                alpha,
                randomization,
            },
            seed,
        )
    }

    /// The `n`-point Hammersley set.
    #[staticmethod]
    fn hammersley(d: usize, n: u64) -> PyResult<Engine> {
        Engine::make(Spec::Hammersley { d, n }, 0)
    }

    /// The leap Kocis & Whiten recommend for `d` dimensions (the crate's default leap).
    #[staticmethod]
    fn halton_default_leap(d: usize) -> u64 {
        Halton::default_leap(d)
    }

    /// The same engine with another seed.
    fn reseeded(&self, seed: u64) -> PyResult<Engine> {
        Engine::make(self.spec.clone(), seed)
    }

    /// Dimensions.
    #[getter]
    fn d(&self) -> usize {
        self.seq.dims()
    }

    /// The number of points of the sequence (2^64 for the infinite ones).
    #[getter]
    fn limit(&self) -> u128 {
        self.seq.limit()
    }

    /// Whether the seed changes the points.
    #[getter]
    fn randomized(&self) -> bool {
        self.spec.is_randomized()
    }

    /// The 64-bit seed the crate was given.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The points `start .. start + n` as a new `(n, d)` array of `float64` (or `float32`).
    #[pyo3(signature = (start, n, f32 = false))]
    fn fill<'py>(
        &self,
        py: Python<'py>,
        start: u64,
        n: usize,
        f32: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            if f32 {
                self.fill_new::<f32>(py, start, n, "float32", |s, i, o| s.fill_f32(i, o))
            } else {
                self.fill_new::<f64>(py, start, n, "float64", |s, i, o| s.fill_f64(i, o))
            }
        })
    }

    /// Writes the points from `start` into `out`, an existing writable C-contiguous
    /// `(n, d)` array of `float64` or `float32`.
    fn fill_out(&self, py: Python<'_>, start: u64, out: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            if let Ok(a) = out.cast::<PyArray2<f64>>() {
                self.fill_existing(py, start, a, |s, i, o| s.fill_f64(i, o))
            } else if let Ok(a) = out.cast::<PyArray2<f32>>() {
                self.fill_existing(py, start, a, |s, i, o| s.fill_f32(i, o))
            } else {
                Err(PyTypeError::new_err(
                    "out must be a 2-D numpy array of float64 or float32",
                ))
            }
        })
    }

    fn __repr__(&self) -> String {
        format!("Engine({:?}, seed={})", self.spec, self.seed)
    }
}
