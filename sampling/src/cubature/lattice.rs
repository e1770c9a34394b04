//! Guaranteed cubature on rank-1 lattices: the Fourier-coefficient stopping rule.
//!
//! Ll. A. Jiménez Rugama and F. J. Hickernell, "Adaptive multidimensional integration
//! based on rank-1 lattices", in Monte Carlo and Quasi-Monte Carlo Methods 2014,
//! Springer (2016) 407–422. The first 2^m points of an extensible lattice in
//! radical-inverse order are the full lattice `{frac(k z / 2^m)}`; the discrete Fourier
//! transform of the sampled values in the lattice's natural order `k` estimates the
//! integrand's Fourier coefficients on the dual lattice. For integrands in a cone whose
//! Fourier coefficients decay steadily, the error of the mean is bounded by
//! `fudge(m) · Σ |ỹ_κ|` over the 2^{m−r−1} coefficients at wavenumbers
//! `κ ∈ [2^{m−r−1}, 2^{m−r})`, after the same reordering map `κ ↦ k̃(κ)` as the
//! digital-net rule. After each doubling the new half of the transform comes from the
//! transform of the new points alone: the new points are the old lattice shifted by
//! `z / 2^m`, so their coefficients differ by the twiddle factors `e^{−πi k / 2^{m−1}}`.
//!
//! Constants (`r = 4`, `fudge(m) = 5 · 2^{−m}`, 2^10 initial points, the combined
//! absolute/relative criterion) and the default periodization (the baker's, or tent,
//! transform `1 − 2|x − 1/2|` applied to the points before the integrand) are those of
//! QMCPy's `CubQMCLatticeG` (GAIL's `cubLattice_g`). The cone-condition check of
//! [`super::cone`] (GAIL's necessary conditions) runs on the same data and does not change
//! where the rule stops.

use super::{ConeCheck, Cubature, Ordered, R_LAG, Tolerance, reserve};
use crate::lattice::{Lattice, LatticeOrder};
use crate::{Error, Result, Sequence};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// The transform applied to each coordinate of the points before the integrand, to make
/// a non-periodic integrand periodic so that its Fourier coefficients decay.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Periodization {
    /// The points as they are (for integrands that are already periodic).
    None,
    /// The baker's (tent) transform `x ↦ 1 − 2|x − 1/2|` (QMCPy's default, `'BAKER'`).
    #[default]
    Baker,
}

/// Settings of the lattice stopping rule (the defaults are QMCPy's, with the limit of
/// the built-in generating vector).
///
/// ```
/// use sampling::cubature::{LatticeRule, Periodization};
/// let r = LatticeRule::default();
/// assert_eq!((r.m_init, r.m_limit, r.periodization), (10, 20, Periodization::Baker));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LatticeRule {
    /// log2 of the initial sample size.
    pub m_init: u32,
    /// log2 of the largest sample size; past it the rule returns with `met == false`.
    pub m_limit: u32,
    /// The periodizing transform of the points.
    pub periodization: Periodization,
}

impl Default for LatticeRule {
    fn default() -> Self {
        LatticeRule {
            m_init: 10,
            m_limit: crate::lattice::KUO_LOG2_POINTS,
            periodization: Periodization::Baker,
        }
    }
}

impl LatticeRule {
    /// Bytes per point the rule holds at its peak: the values (8), the complex coefficients
    /// (16) and their map (8), the new half's transform (8) and the doubling's copy (8).
    pub const BYTES_PER_POINT: u64 = 48;

    /// Estimated peak memory (bytes) of a run that reaches `2^m_limit` points.
    pub fn peak_bytes(&self) -> u64 {
        1u64.checked_shl(self.m_limit)
            .unwrap_or(u64::MAX)
            .saturating_mul(Self::BYTES_PER_POINT)
    }
}

/// Integrates `f` over `[0,1)^d` to `tol` with the points of `lattice`, which must be in
/// radical-inverse order (usually randomly shifted, [`Lattice::shifted`]); the rule's
/// `m_limit` must stay within the points its generating vector is built for.
///
/// When the tolerance is still not met at `2^m_limit` points the result has
/// `met == false` and the bound reached (the sample budget is exhausted).
///
/// ```
/// use sampling::cubature::{cub_lattice_g, LatticeRule, Tolerance};
/// use sampling::{Error, Lattice};
/// let l = Lattice::new(2).unwrap().shifted(3);
/// let tol = Tolerance { abs: 1e-6, rel: 0.0 };
/// let r = cub_lattice_g(&l, |x| x[0] * x[1], tol, LatticeRule::default()).unwrap();
/// assert!((r.estimate - 0.25).abs() <= 1e-6 && r.met);
/// let past = LatticeRule { m_limit: 21, ..LatticeRule::default() };
/// assert!(matches!(cub_lattice_g(&l, |x| x[0], tol, past), Err(Error::TooManyPoints { .. })));
/// ```
pub fn cub_lattice_g(
    lattice: &Lattice,
    f: impl Fn(&[f64]) -> f64 + Sync,
    tol: Tolerance,
    rule: LatticeRule,
) -> Result<Cubature> {
    check_lattice(lattice, rule)?;
    cub_lattice_g_points(lattice, f, tol, rule)
}

/// [`cub_lattice_g`] on any sequence whose first 2^m points, for every m up to
/// `m_limit`, are a shifted rank-1 lattice in radical-inverse order (point `i` is
/// `frac(φ₂(i) z + Δ)`): for shifts or vectors a [`Lattice`] does not hold. The rule
/// cannot check this; other points give a meaningless bound.
///
/// ```
/// use sampling::cubature::{cub_lattice_g_points, LatticeRule, Tolerance};
/// use sampling::Lattice;
/// let l = Lattice::new(3).unwrap().shifted(1);
/// let tol = Tolerance { abs: 0.0, rel: 1e-5 };
/// let r = cub_lattice_g_points(&l, |x| x.iter().sum(), tol, LatticeRule::default()).unwrap();
/// assert!((r.estimate - 1.5).abs() <= 1.5e-5);
/// ```
pub fn cub_lattice_g_points(
    points: &dyn Sequence,
    f: impl Fn(&[f64]) -> f64 + Sync,
    tol: Tolerance,
    rule: LatticeRule,
) -> Result<Cubature> {
    super::in_pool(|| {
        lattice_g(tol, rule, |start, values, map| {
            super::sample_values(points, start, values, &f, map);
            Ok::<(), Error>(())
        })
    })
}

/// [`cub_lattice_g_points`] with an integrand that the caller evaluates a block of points
/// at a time (as [`super::cub_net_g_blocks`]): `f` gets the periodized points, at most
/// `block` rows per call, on the calling thread; its error ends the rule. Like
/// [`cub_lattice_g`], a [`Lattice`] must be in radical-inverse order and `m_limit` within
/// its generating vector.
///
/// ```
/// use sampling::cubature::{cub_lattice_g_blocks, LatticeRule, Tolerance};
/// use sampling::{Error, Lattice};
/// let l = Lattice::new(2).unwrap().shifted(3);
/// let tol = Tolerance { abs: 1e-6, rel: 0.0 };
/// let f = |x: &[f64], v: &mut [f64]| {
///     for (v, p) in v.iter_mut().zip(x.chunks_exact(2)) {
///         *v = p[0] * p[1];
///     }
///     Ok::<(), Error>(())
/// };
/// let r = cub_lattice_g_blocks(&l, f, tol, LatticeRule::default(), 4096).unwrap();
/// assert!((r.estimate - 0.25).abs() <= 1e-6 && r.met);
/// ```
pub fn cub_lattice_g_blocks<E: From<Error>>(
    lattice: &Lattice,
    mut f: impl FnMut(&[f64], &mut [f64]) -> std::result::Result<(), E>,
    tol: Tolerance,
    rule: LatticeRule,
    block: usize,
) -> std::result::Result<Cubature, E> {
    check_lattice(lattice, rule)?;
    super::check_block(block)?;
    lattice_g(tol, rule, |start, values, map| {
        super::sample_blocks(lattice, start, values, block, &mut f, map)
    })
}

/// What [`cub_lattice_g`] requires of its lattice: radical-inverse order, and `2^m_limit`
/// points within its generating vector.
fn check_lattice(lattice: &Lattice, rule: LatticeRule) -> Result<()> {
    if lattice.order() != LatticeOrder::RadicalInverse {
        return Err(Error::InvalidParameter(
            "the lattice stopping rule needs a lattice in radical-inverse order".into(),
        ));
    }
    let limit = lattice.max_points();
    if rule.m_limit >= 64 || 1u64 << rule.m_limit > limit {
        return Err(Error::TooManyPoints {
            requested: 1u64.checked_shl(rule.m_limit).unwrap_or(u64::MAX),
            max: limit,
        });
    }
    Ok(())
}

/// The rule itself; `sample(start, values, map)` writes the integrand's values at the
/// points `start..start + values.len()`, each point first passed through `map` (the
/// periodization).
fn lattice_g<E: From<Error>>(
    tol: Tolerance,
    rule: LatticeRule,
    mut sample: impl FnMut(u64, &mut [f64], &(dyn Fn(&mut [f64]) + Sync)) -> std::result::Result<(), E>,
) -> std::result::Result<Cubature, E> {
    tol.check()?;
    super::check_sizes(rule.m_init, rule.m_limit)?;
    let mut planner = FftPlanner::<f64>::new();
    let mut y: Vec<f64> = Vec::new();
    let mut coef: Option<Ordered<Complex<f64>>> = None;
    let mut cone = ConeCheck::new(rule.m_init, rule.m_limit);
    loop {
        let n_min = y.len();
        let n_max = if n_min == 0 {
            1 << rule.m_init
        } else {
            2 * n_min
        };
        let m = n_max.trailing_zeros();
        let len = n_max - n_min;
        let baker = rule.periodization == Periodization::Baker;
        reserve(&mut y, len, "the sampled values")?;
        y.resize(n_max, 0.0);
        sample(n_min as u64, &mut y[n_min..], &|x: &mut [f64]| {
            if baker {
                for v in x.iter_mut() {
                    *v = 1.0 - 2.0 * (*v - 0.5).abs();
                }
            }
        })?;
        let next = &y[n_min..];
        // Radical-inverse position i holds lattice index rev(i): bit reversal gives the
        // natural order in which the lattice is a cyclic group and the DFT diagonalises it.
        let bits = len.trailing_zeros();
        let mut c: Vec<Complex<f64>> = Vec::new();
        reserve(&mut c, len, "the Fourier transform")?;
        c.extend((0..len).map(|j| Complex::new(next[bit_reverse(j, bits)], 0.0)));
        planner.plan_fft_forward(len).process(&mut c);
        let s = len as f64;
        let mll = m as i64 - R_LAG as i64 - 1;
        let ordered = match coef.as_mut() {
            None => coef.insert(Ordered::new(
                c.iter().map(|v| v / s).collect(),
                m,
                |v: &Complex<f64>| v.norm(),
            )),
            Some(o) => {
                o.double(|k, t| {
                    let omega = Complex::from_polar(1.0, -PI * k as f64 / s);
                    let w = omega * c[k] / s;
                    ((t + w) / 2.0, (t - w) / 2.0)
                })?;
                o.reorder(m as i64 - 1, mll, m, |v| v.norm());
                o
            }
        };
        let mean = pairwise_sum(&y) / y.len() as f64;
        let bound = ordered.bound(m, mll, |v| v.norm());
        let scale = super::mean_abs(&y);
        cone.observe(m, mean, bound, scale, |l| {
            ordered.level_sum(l, |v| v.norm())
        });
        if let Some(done) = super::finish(tol, mean, bound, y.len(), (m, rule.m_limit), &cone) {
            return Ok(done);
        }
    }
}

/// `j` with its low `bits` bits reversed.
fn bit_reverse(j: usize, bits: u32) -> usize {
    if bits == 0 {
        0
    } else {
        j.reverse_bits() >> (usize::BITS - bits)
    }
}

/// Pairwise summation: rounding error `O(log n)` ulps, as numpy's mean, rather than the
/// `O(n)` of a running sum over a million values.
fn pairwise_sum(v: &[f64]) -> f64 {
    if v.len() <= 64 {
        v.iter().sum()
    } else {
        let (a, b) = v.split_at(v.len() / 2);
        pairwise_sum(a) + pairwise_sum(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_incremental_transform_is_the_dft_of_all_values_in_natural_order() {
        // Doubling from 32 to 64 values: the twiddled half-transforms equal the direct
        // DFT of the 64 values indexed by their lattice index k = rev6(i).
        let y: Vec<f64> = (0..64).map(|i| ((i * 37 + 5) % 17) as f64 - 8.0).collect();
        let dft = |vals: &[f64], bits: u32| -> Vec<Complex<f64>> {
            let n = vals.len();
            (0..n)
                .map(|kk| {
                    (0..n)
                        .map(|j| {
                            let v = vals[bit_reverse(j, bits)];
                            Complex::from_polar(v, -2.0 * PI * (kk * j) as f64 / n as f64)
                        })
                        .sum::<Complex<f64>>()
                        / n as f64
                })
                .collect()
        };
        let full = dft(&y, 6);
        let (lo, hi) = (dft(&y[..32], 5), dft(&y[32..], 5));
        for k in 0..32 {
            let w = Complex::from_polar(1.0, -PI * k as f64 / 32.0) * hi[k];
            assert!(((lo[k] + w) / 2.0 - full[k]).norm() < 1e-12);
            assert!(((lo[k] - w) / 2.0 - full[k + 32]).norm() < 1e-12);
        }
    }

    #[test]
    fn pairwise_sum_matches_an_exact_sum() {
        let v: Vec<f64> = (0..1000).map(|i| i as f64 * 0.5).collect();
        assert_eq!(pairwise_sum(&v), 0.5 * 999.0 * 1000.0 / 2.0);
    }
}
