//! Guaranteed cubature on digital nets: the Walsh-coefficient stopping rule.
//!
//! F. J. Hickernell and Ll. A. Jiménez Rugama, "Reliable adaptive cubature using
//! digital sequences", in Monte Carlo and Quasi-Monte Carlo Methods 2014, Springer
//! (2016) 367–383. For integrands in a cone of functions whose Walsh coefficients do
//! not decay erratically, the error of the mean of the first 2^m points of a digital
//! sequence (in natural order) is bounded by `fudge(m) · Σ |ỹ_κ|` over the 2^{m−r−1}
//! fast-Walsh coefficients `ỹ` of the sampled values at wavenumbers `κ` in
//! `[2^{m−r−1}, 2^{m−r})` — after the map `κ ↦ k̃(κ)` that makes the coefficients of
//! the same aliasing class appear in decreasing size. The sample size doubles until
//! the bound meets the tolerance.
//!
//! The rule, its constants (`r = 4`, `fudge(m) = 5 · 2^{−m}`, 2^10 initial points),
//! the update of the transform and of the map after each doubling, and the combined
//! absolute/relative criterion (`max(ε_a, ε_r |μ|)`) are those of QMCPy's `CubQMCNetG`
//! (GAIL's `cubSobol_g`), so that the two stop at the same `N` on the same values.
//!
//! [`cub_lattice_g`] is the same cone rule for rank-1 lattices with Fourier
//! coefficients in place of Walsh coefficients (QMCPy's `CubQMCLatticeG`).

pub mod integrands;
pub mod rqmc;

use crate::{Error, Result, Sequence};

mod coefficients;
mod cone;
mod lattice;

use coefficients::Ordered;
use cone::ConeCheck;
pub use cone::ConeViolation;

pub use lattice::{
    LatticeRule, Periodization, cub_lattice_g, cub_lattice_g_blocks, cub_lattice_g_points,
};

/// Error tolerances: the bound must be below `max(abs, rel · |estimate|)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Absolute tolerance (0 for a purely relative one).
    pub abs: f64,
    /// Relative tolerance (0 for a purely absolute one).
    pub rel: f64,
}

impl Tolerance {
    /// Checks that both are finite, non-negative, and not both zero.
    pub fn check(&self) -> Result<()> {
        let ok = |t: f64| t.is_finite() && t >= 0.0;
        if !ok(self.abs) || !ok(self.rel) || (self.abs == 0.0 && self.rel == 0.0) {
            return Err(Error::InvalidParameter(format!(
                "tolerances must be positive finite numbers (abs {}, rel {})",
                crate::float::Shown(self.abs),
                crate::float::Shown(self.rel)
            )));
        }
        Ok(())
    }

    fn of(&self, s: f64) -> f64 {
        self.abs.max(s.abs() * self.rel)
    }
}

/// The outcome of an adaptive cubature.
#[derive(Clone, Debug, PartialEq)]
pub struct Cubature {
    /// The estimate (the midpoint of the bounds, adjusted for a relative tolerance).
    pub estimate: f64,
    /// The guaranteed error bound half-width at the stop.
    pub error_bound: f64,
    /// Points used.
    pub n: u64,
    /// Whether the tolerance was met (false when `n_limit` stopped the doubling).
    pub met: bool,
    /// Evidence from the samples that the integrand is outside the cone the bound assumes
    /// (see [`ConeViolation`]), disjoint intervals first; empty when nothing contradicted
    /// it, which is no proof that it holds (a stop at the first sample size has nothing to
    /// compare).
    pub cone: Vec<ConeViolation>,
    /// The number of sample sizes (doublings plus one) whose data the cone check compared.
    pub levels: u32,
}

impl Cubature {
    /// Whether the tolerance was met and nothing contradicted the cone condition: the
    /// error is then within the bound for every integrand of the cone.
    pub fn guaranteed(&self) -> bool {
        self.met && self.cone.is_empty()
    }
}

/// Settings of the stopping rule (the defaults are QMCPy's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetRule {
    /// log2 of the initial sample size.
    pub m_init: u32,
    /// log2 of the largest sample size.
    pub m_limit: u32,
}

impl Default for NetRule {
    fn default() -> Self {
        NetRule {
            m_init: 10,
            m_limit: 35,
        }
    }
}

impl NetRule {
    /// Bytes per point the rule holds at its peak: the values (8), the coefficients (8) and
    /// their map (8), the new half's transform (4) and the doubling's copy of the
    /// coefficients (4).
    pub const BYTES_PER_POINT: u64 = 32;

    /// Estimated peak memory (bytes) of a run that reaches `2^m_limit` points.
    pub fn peak_bytes(&self) -> u64 {
        1u64.checked_shl(self.m_limit)
            .unwrap_or(u64::MAX)
            .saturating_mul(Self::BYTES_PER_POINT)
    }
}

/// Grows `v` by `extra` elements' capacity, or the typed error of a failed allocation
/// (instead of the abort of `Vec`'s own growth).
pub(crate) fn reserve<T>(v: &mut Vec<T>, extra: usize, what: &'static str) -> Result<()> {
    v.try_reserve_exact(extra).map_err(|_| Error::OutOfMemory {
        what,
        bytes: (extra as u64).saturating_mul(std::mem::size_of::<T>() as u64),
    })
}

/// The lag `r` between the level whose coefficients bound the error and the sample size.
const R_LAG: u32 = 4;

fn fudge(m: u32) -> f64 {
    5.0 * 2f64.powi(-(m as i32))
}

/// The stopping step of both rules after `n` points (`2^m`): the result if the interval
/// `mean ± bound` meets `tol` or the next doubling would pass `2^m_limit`, else `None`.
fn finish(
    tol: Tolerance,
    mean: f64,
    bound: f64,
    n: usize,
    (m, m_limit): (u32, u32),
    cone: &ConeCheck,
) -> Option<Cubature> {
    let (estimate, met) = combine(tol, mean, bound);
    (met || m + 1 > m_limit).then(|| Cubature {
        estimate,
        error_bound: bound,
        n: n as u64,
        met,
        cone: cone.violations(),
        levels: cone.levels,
    })
}

/// The mean magnitude of `y` (the scale of the transforms' rounding noise).
fn mean_abs(y: &[f64]) -> f64 {
    y.iter().map(|v| v.abs()).sum::<f64>() / y.len().max(1) as f64
}

/// QMCPy's combined criterion on the interval `mean ± bound`: the estimate that
/// minimises the worst tolerance-relative error, and whether the interval is narrow
/// enough for `max(ε_a, ε_r |μ|)` at both ends.
fn combine(tol: Tolerance, mean: f64, bound: f64) -> (f64, bool) {
    let (lo, hi) = (mean - bound, mean + bound);
    // The tolerances' difference first: `lo + hi + tol(lo) − tol(hi)` in QMCPy's order loses
    // the whole mean when the tolerance is far larger than the value (1 + 1e-218 − 1 = 0).
    let estimate = 0.5 * (lo + hi) + 0.5 * (tol.of(lo) - tol.of(hi));
    (estimate, hi - lo <= tol.of(lo) + tol.of(hi))
}

/// Points per block of [`sample_values`]: large enough to amortise a block's random-access
/// start and the task hand-off, small enough for the block's coordinates to stay in L1/L2.
const BLOCK: usize = 1024;

/// Fills `values[j]` with `f` at point `start + j` of `points`, each point first passed
/// through `map`. Blocks of points are generated and evaluated on rayon's threads, each in
/// its own small buffer, so the `n × d` coordinates never exist at once; every value
/// depends only on its index, so the result is the same on any number of threads.
fn sample_values(
    points: &dyn Sequence,
    start: u64,
    values: &mut [f64],
    f: &(impl Fn(&[f64]) -> f64 + Sync),
    map: impl Fn(&mut [f64]) + Sync,
) {
    use rayon::prelude::*;
    let d = points.dims();
    let block = |buf: &mut [f64], first: u64, vals: &mut [f64]| {
        let buf = &mut buf[..vals.len() * d];
        points.fill(first, buf);
        map(buf);
        for (v, x) in vals.iter_mut().zip(buf.chunks_exact(d)) {
            *v = f(x);
        }
    };
    if values.len() <= BLOCK {
        // One block: on this thread, without rayon's hand-off.
        return block(&mut vec![0.0; values.len() * d], start, values);
    }
    values.par_chunks_mut(BLOCK).enumerate().for_each_init(
        || vec![0.0; BLOCK * d],
        |buf, (b, vals)| block(buf, start + (b * BLOCK) as u64, vals),
    );
}

/// Fills `values[j]` with the caller's `f` at point `start + j`, a block of at most `block`
/// points per call: the block's points are generated (on rayon's threads when large),
/// passed through `map`, and handed to `f` as `rows × d` coordinates with the `rows` values
/// to write. `f` runs on the calling thread, so it may hold a lock or an interpreter; its
/// error ends the sampling.
fn sample_blocks<E>(
    points: &dyn Sequence,
    start: u64,
    values: &mut [f64],
    block: usize,
    f: &mut impl FnMut(&[f64], &mut [f64]) -> std::result::Result<(), E>,
    map: impl Fn(&mut [f64]) + Sync,
) -> std::result::Result<(), E> {
    use rayon::prelude::*;
    let d = points.dims();
    let mut buf = vec![0.0; block.min(values.len()) * d];
    for (b, vals) in values.chunks_mut(block).enumerate() {
        let first = start + (b * block) as u64;
        let pts = &mut buf[..vals.len() * d];
        if vals.len() <= BLOCK {
            points.fill(first, pts);
            map(pts);
        } else {
            pts.par_chunks_mut(BLOCK * d)
                .enumerate()
                .for_each(|(k, chunk)| {
                    points.fill(first + (k * BLOCK) as u64, chunk);
                    map(chunk);
                });
        }
        f(pts, vals)?;
    }
    Ok(())
}

/// Checks the points per call of a block-evaluated rule.
fn check_block(block: usize) -> Result<()> {
    if block == 0 {
        return Err(Error::InvalidParameter(
            "the block of points per integrand call must hold at least one point".into(),
        ));
    }
    Ok(())
}

/// The fast Walsh–Hadamard transform in natural (Hadamard) order, in place.
///
/// The first levels run inside cache-sized blocks, the rest pair whole blocks, both on
/// rayon's threads; every value goes through the same butterflies in the same order as in
/// the textbook loop, so the result is bit-identical to it.
///
/// # Panics
/// If the length is not a power of two (or zero).
///
/// ```
/// use sampling::cubature::fwht;
/// let mut y = [1.0, 2.0, 3.0, 4.0];
/// fwht(&mut y);
/// assert_eq!(y, [10.0, -2.0, -4.0, 0.0]);
/// ```
pub fn fwht(y: &mut [f64]) {
    use rayon::prelude::*;
    /// 2^13 values (64 KiB): a block and its butterflies stay in L1/L2.
    const FWHT_BLOCK: usize = 1 << 13;
    fn butterflies(a: &mut [f64], b: &mut [f64]) {
        for (x, z) in a.iter_mut().zip(b.iter_mut()) {
            let (s, d) = (*x + *z, *x - *z);
            *x = s;
            *z = d;
        }
    }
    fn levels(y: &mut [f64], mut h: usize, end: usize) {
        while h < end {
            for block in y.chunks_exact_mut(2 * h) {
                let (a, b) = block.split_at_mut(h);
                butterflies(a, b);
            }
            h *= 2;
        }
    }
    let n = y.len();
    assert!(
        n.is_power_of_two() || n == 0,
        "fwht needs a power-of-two length"
    );
    if n <= FWHT_BLOCK {
        return levels(y, 1, n);
    }
    y.par_chunks_mut(FWHT_BLOCK)
        .for_each(|block| levels(block, 1, FWHT_BLOCK));
    let mut h = FWHT_BLOCK;
    while h < n {
        y.chunks_exact_mut(2 * h).for_each(|pair| {
            let (a, b) = pair.split_at_mut(h);
            a.par_chunks_mut(FWHT_BLOCK)
                .zip(b.par_chunks_mut(FWHT_BLOCK))
                .for_each(|(a, b)| butterflies(a, b));
        });
        h *= 2;
    }
}

/// The sample sizes `2^m_init … 2^m_limit` both rules accept: enough points for the `r_lag`
/// coefficients the stopping criterion reads, at most 2^40.
pub(crate) fn check_sizes(m_init: u32, m_limit: u32) -> Result<()> {
    if m_init < R_LAG + 1 || m_limit < m_init || m_limit > 40 {
        return Err(Error::InvalidParameter(format!(
            "need {} <= m_init <= m_limit <= 40 (got {m_init} and {m_limit})",
            R_LAG + 1
        )));
    }
    Ok(())
}

/// Integrates `f` over `[0,1)^d` with the points of the digital net `net` (natural
/// order, e.g. a digitally shifted or linearly scrambled Sobol sequence) to `tol`.
///
/// ```
/// use sampling::cubature::{cub_net_g, NetRule, Tolerance};
/// use sampling::{Sobol, SobolScramble};
/// let net = Sobol::scrambled(2, SobolScramble::Lms { seed: 1 }).unwrap();
/// let tol = Tolerance { abs: 1e-6, rel: 0.0 };
/// let r = cub_net_g(&net, |x| x[0] * x[1], tol, NetRule::default()).unwrap();
/// assert!((r.estimate - 0.25).abs() <= 1e-6 && r.met);
/// ```
pub fn cub_net_g(
    net: &dyn Sequence,
    f: impl Fn(&[f64]) -> f64 + Sync,
    tol: Tolerance,
    rule: NetRule,
) -> Result<Cubature> {
    in_pool(|| {
        net_g(tol, rule, |start, values| {
            sample_values(net, start, values, &f, |_| {});
            Ok::<(), Error>(())
        })
    })
}

/// [`cub_net_g`] with an integrand that the caller evaluates a block of points at a time:
/// `f(points, values)` gets `rows × d` coordinates (row-major, at most `block` rows) and
/// writes the `rows` values. It runs on the calling thread, in index order, and may fail:
/// its error (or the rule's own, converted by `From`) ends the rule. The same points and
/// the same stopping rule as [`cub_net_g`], so the same result for the same values; for
/// integrands written in another language, evaluated in bulk, or interruptible.
///
/// ```
/// use sampling::cubature::{cub_net_g_blocks, NetRule, Tolerance};
/// use sampling::{Error, Sobol, SobolScramble};
/// let net = Sobol::scrambled(2, SobolScramble::Lms { seed: 1 }).unwrap();
/// let tol = Tolerance { abs: 1e-6, rel: 0.0 };
/// let f = |x: &[f64], v: &mut [f64]| {
///     for (v, p) in v.iter_mut().zip(x.chunks_exact(2)) {
///         *v = p[0] * p[1];
///     }
///     Ok::<(), Error>(())
/// };
/// let r = cub_net_g_blocks(&net, f, tol, NetRule::default(), 4096).unwrap();
/// assert!((r.estimate - 0.25).abs() <= 1e-6 && r.met);
/// ```
pub fn cub_net_g_blocks<E: From<Error>>(
    net: &dyn Sequence,
    mut f: impl FnMut(&[f64], &mut [f64]) -> std::result::Result<(), E>,
    tol: Tolerance,
    rule: NetRule,
    block: usize,
) -> std::result::Result<Cubature, E> {
    check_block(block)?;
    net_g(tol, rule, |start, values| {
        sample_blocks(net, start, values, block, &mut f, |_| {})
    })
}

/// Runs `body` on a worker of rayon's pool: its parallel loops then split or run inline
/// there, instead of each one handing its work from the calling thread to the pool and
/// waiting (a round trip per loop, which dominated the rule's time at small sizes).
pub(crate) fn in_pool<R: Send>(body: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| body())
}

/// The rule itself; `sample(start, values)` writes the integrand's values at the points
/// `start..start + values.len()` of the net.
fn net_g<E: From<Error>>(
    tol: Tolerance,
    rule: NetRule,
    mut sample: impl FnMut(u64, &mut [f64]) -> std::result::Result<(), E>,
) -> std::result::Result<Cubature, E> {
    tol.check()?;
    check_sizes(rule.m_init, rule.m_limit)?;
    let mut y: Vec<f64> = Vec::new();
    let mut coef: Option<Ordered<f64>> = None;
    let mut cone = ConeCheck::new(rule.m_init, rule.m_limit);
    let mut m = rule.m_init;
    loop {
        let (n_min, n_max) = if y.is_empty() {
            (0, 1usize << m)
        } else {
            (y.len(), 2 * y.len())
        };
        m = n_max.trailing_zeros();
        reserve(&mut y, n_max - n_min, "the sampled values")?;
        y.resize(n_max, 0.0);
        sample(n_min as u64, &mut y[n_min..])?;
        let mut next = Vec::new();
        reserve(&mut next, n_max - n_min, "the Walsh transform")?;
        next.extend_from_slice(&y[n_min..]);
        fwht(&mut next);
        let mll = m as i64 - R_LAG as i64 - 1;
        // ỹ = H y / n: the estimated Walsh coefficients (QMCPy's orthonormal transform
        // divided by √n once more).
        let c = match coef.as_mut() {
            None => {
                let s = n_max as f64;
                coef.insert(Ordered::new(
                    next.iter().map(|v| v / s).collect(),
                    m,
                    |v: &f64| v.abs(),
                ))
            }
            Some(c) => {
                let s = n_min as f64;
                c.double(|k, t| {
                    let w = next[k] / s;
                    ((t + w) / 2.0, (t - w) / 2.0)
                })?;
                c.reorder(m as i64 - 1, mll, m, |v| v.abs());
                c
            }
        };
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let bound = c.bound(m, mll, |v| v.abs());
        cone.observe(m, mean, bound, mean_abs(&y), |l| {
            c.level_sum(l, |v| v.abs())
        });
        if let Some(done) = finish(tol, mean, bound, y.len(), (m, rule.m_limit), &cone) {
            return Ok(done);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blocked_parallel_fwht_is_bit_identical_to_the_textbook_loop() {
        for n in [1usize << 13, 1 << 14, 1 << 17] {
            let y: Vec<f64> = (0..n)
                .map(|i| ((i as f64 * 0.618_033_988_749_895).fract() - 0.5) * (1.0 + i as f64).ln())
                .collect();
            let mut textbook = y.clone();
            let mut h = 1;
            while h < n {
                for block in textbook.chunks_exact_mut(2 * h) {
                    let (a, b) = block.split_at_mut(h);
                    for (x, z) in a.iter_mut().zip(b.iter_mut()) {
                        (*x, *z) = (*x + *z, *x - *z);
                    }
                }
                h *= 2;
            }
            let mut fast = y;
            fwht(&mut fast);
            assert!(
                fast.iter()
                    .zip(&textbook)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "n {n}"
            );
        }
    }
}
