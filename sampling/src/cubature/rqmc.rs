//! Randomised quasi-Monte Carlo: `R` independent randomisations of a point set give an
//! unbiased estimate with an honest error bar.

use crate::{Error, Result, Sequence};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The result of [`rqmc_estimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RqmcEstimate {
    /// Mean of the `R` replicate estimates.
    pub mean: f64,
    /// Standard error of the mean (sample standard deviation / √R).
    pub std_error: f64,
    /// Lower end of the Student-t confidence interval.
    pub ci_low: f64,
    /// Upper end of the Student-t confidence interval.
    pub ci_high: f64,
    /// Number of replicates `R`.
    pub replicates: usize,
    /// Points per replicate `N`.
    pub points: u64,
}

impl RqmcEstimate {
    /// Whether `value` lies inside the confidence interval.
    pub fn covers(&self, value: f64) -> bool {
        self.ci_low <= value && value <= self.ci_high
    }
}

/// Estimates `∫ f` over `[0,1)^d` from `replicates` independent randomisations.
///
/// `make(r)` builds replicate `r` (e.g. a scrambled sequence seeded by `r`); each
/// replicate averages `f` over its first `points` points; the replicate means are
/// combined into a mean, its standard error and a two-sided Student-t interval at
/// `confidence` (e.g. 0.95). The `R` means are summed in compensated (Neumaier) form.
///
/// ```
/// use sampling::{rqmc_estimate, Sobol, SobolScramble};
/// let est = rqmc_estimate(|r| Sobol::scrambled(2, SobolScramble::Owen { seed: r }), 1024, 16, 0.99,
///     |x| x[0] * x[1]).unwrap();
/// assert!(est.covers(0.25));
/// assert!(est.std_error < 1e-4);
/// ```
pub fn rqmc_estimate<S, M, F>(
    make: M,
    points: u64,
    replicates: usize,
    confidence: f64,
    f: F,
) -> Result<RqmcEstimate>
where
    S: Sequence,
    M: Fn(u64) -> Result<S>,
    F: Fn(&[f64]) -> f64,
{
    let f = |x: &[f64], values: &mut [f64]| {
        let d = x.len() / values.len();
        for (v, p) in values.iter_mut().zip(x.chunks_exact(d)) {
            *v = f(p);
        }
        Ok::<(), Error>(())
    };
    rqmc_estimate_blocks(make, points, replicates, confidence, 256, f)
}

/// [`rqmc_estimate`] with an integrand that the caller evaluates a block of points at a
/// time: `f(points, values)` gets `rows × d` coordinates (row-major, at most `block` rows,
/// in index order, on the calling thread) and writes the `rows` values; its error (or the
/// estimate's own, converted by `From`) ends the estimate. The values are summed in the
/// same order as by [`rqmc_estimate`], so the same values give the same estimate.
///
/// ```
/// use sampling::cubature::rqmc::rqmc_estimate_blocks;
/// use sampling::{Error, Sobol, SobolScramble};
/// let make = |r| Sobol::scrambled(2, SobolScramble::Owen { seed: r });
/// let f = |x: &[f64], v: &mut [f64]| {
///     for (v, p) in v.iter_mut().zip(x.chunks_exact(2)) {
///         *v = p[0] * p[1];
///     }
///     Ok::<(), Error>(())
/// };
/// let est = rqmc_estimate_blocks(make, 1024, 16, 0.99, 512, f).unwrap();
/// assert!(est.covers(0.25));
/// ```
pub fn rqmc_estimate_blocks<S, M, F, E>(
    make: M,
    points: u64,
    replicates: usize,
    confidence: f64,
    block: usize,
    mut f: F,
) -> std::result::Result<RqmcEstimate, E>
where
    S: Sequence,
    M: Fn(u64) -> Result<S>,
    F: FnMut(&[f64], &mut [f64]) -> std::result::Result<(), E>,
    E: From<Error>,
{
    if points == 0 {
        return Err(Error::ZeroPoints.into());
    }
    if replicates < 2 {
        return Err(Error::InvalidParameter(format!(
            "an RQMC estimate needs at least 2 replicates (got {replicates})"
        ))
        .into());
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(Error::InvalidParameter(format!(
            "confidence {confidence} is not inside (0, 1)"
        ))
        .into());
    }
    if block == 0 {
        return Err(Error::InvalidParameter(
            "the block of points per integrand call must hold at least one point".into(),
        )
        .into());
    }
    let mut means = Vec::with_capacity(replicates);
    for r in 0..replicates {
        let seq = make(r as u64)?;
        let d = seq.dims();
        let rows = (block as u64).min(points) as usize;
        let mut buf = vec![0.0; d * rows];
        let mut values = vec![0.0; rows];
        let mut sum = Neumaier::default();
        let mut start = 0u64;
        while start < points {
            let n = (points - start).min(rows as u64) as usize;
            seq.fill(start, &mut buf[..n * d]);
            f(&buf[..n * d], &mut values[..n])?;
            for &v in &values[..n] {
                sum.add(v);
            }
            start += n as u64;
        }
        means.push(sum.value() / points as f64);
    }
    let r = replicates as f64;
    let mean = means.iter().fold(Neumaier::default(), |mut s, &m| {
        s.add(m);
        s
    });
    let mean = mean.value() / r;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (r - 1.0);
    let std_error = (var / r).sqrt();
    let t = StudentsT::new(0.0, 1.0, r - 1.0)
        .map_err(|e| Error::InvalidParameter(format!("Student-t: {e}")))?
        .inverse_cdf(0.5 + confidence / 2.0);
    Ok(RqmcEstimate {
        mean,
        std_error,
        ci_low: mean - t * std_error,
        ci_high: mean + t * std_error,
        replicates,
        points,
    })
}

/// What [`rqmc_to_tolerance`] ends with: the last estimate, whether its interval met the
/// tolerance, and the points it used in all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RqmcOutcome {
    /// The last estimate (its interval's half-width is the error bound).
    pub estimate: RqmcEstimate,
    /// Whether the half-width met the tolerance (else the budget stopped it).
    pub met: bool,
    /// Points of all replicates of the last estimate.
    pub points: u64,
}

impl RqmcOutcome {
    /// Half the width of the confidence interval: the error bound.
    pub fn half_width(&self) -> f64 {
        0.5 * (self.estimate.ci_high - self.estimate.ci_low)
    }
}

/// Integrates `f` over `[0,1)^dims` by Owen-scrambled Sobol points (16 replicates seeded from
/// `seed`), doubling the points per replicate from 64 until the 99 % Student-t interval's
/// half-width is within `tol` of the estimate, or until the next doubling would pass `budget`
/// points in all.
///
/// ```
/// use sampling::cubature::{Tolerance, rqmc::rqmc_to_tolerance};
/// let tol = Tolerance { abs: 1e-4, rel: 0.0 };
/// let out = rqmc_to_tolerance(&|x: &[f64]| x[0] * x[1], 2, 1, tol, 1 << 20)?;
/// assert!(out.met && out.half_width() <= 1e-4 && (out.estimate.mean - 0.25).abs() < 1e-3);
/// let small = rqmc_to_tolerance(&|x: &[f64]| x[0] * x[1], 2, 1, tol, 512);
/// assert!(small.is_err()); // less than the first step's 16 × 64 points
/// # Ok::<(), sampling::Error>(())
/// ```
pub fn rqmc_to_tolerance(
    f: &dyn Fn(&[f64]) -> f64,
    dims: usize,
    seed: u64,
    tol: crate::cubature::Tolerance,
    budget: u64,
) -> Result<RqmcOutcome> {
    const REPLICATES: u64 = 16;
    let mut points = 64u64;
    if points * REPLICATES > budget {
        return Err(Error::InvalidParameter(format!(
            "a budget of {budget} points is less than the {} points of the first step",
            points * REPLICATES
        )));
    }
    loop {
        let estimate = rqmc_estimate(
            |r| {
                crate::Sobol::scrambled(
                    dims,
                    crate::SobolScramble::Owen {
                        seed: seed.wrapping_mul(1000).wrapping_add(r),
                    },
                )
            },
            points,
            REPLICATES as usize,
            0.99,
            f,
        )?;
        let half = 0.5 * (estimate.ci_high - estimate.ci_low);
        let met = half <= tol.abs.max(tol.rel * estimate.mean.abs());
        if met || 2 * points * REPLICATES > budget {
            return Ok(RqmcOutcome {
                estimate,
                met,
                points: points * REPLICATES,
            });
        }
        points *= 2;
    }
}

/// Neumaier's compensated sum: keeps the digits a plain running sum loses.
///
/// ```
/// use sampling::cubature::rqmc::Neumaier;
/// let mut s = Neumaier::default();
/// for x in [1.0, 1e100, 1.0, -1e100] { s.add(x); }
/// assert_eq!(s.value(), 2.0);
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct Neumaier {
    sum: f64,
    compensation: f64,
}

impl Neumaier {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }
    /// The compensated total.
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}
