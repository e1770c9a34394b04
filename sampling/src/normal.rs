//! Gaussian transforms of uniform points: the inverse normal distribution function, a
//! multivariate normal with a given covariance, and the Keister integrand.
//!
//! B. D. Keister, "Multidimensional quadrature algorithms", Computers in Physics 10
//! (1996) 119–122: `∫_{R^d} cos‖x‖ e^{−‖x‖²} dx`, a standard test of QMC methods on
//! Gaussian-weighted integrals (as in QMCPy's `Keister`): with `x = Φ^{−1}(u)/√2`
//! it is `∫_{[0,1]^d} π^{d/2} cos(‖Φ^{−1}(u)‖/√2) du`.

use crate::{Error, Result};
use statrs::function::erf::erfc_inv;
use statrs::function::gamma::ln_gamma;
use std::f64::consts::{PI, SQRT_2};

/// The standard normal quantile `Φ^{−1}(u)` (`−∞` at 0, `+∞` at 1).
///
/// ```
/// use sampling::normal::inverse_normal_cdf;
/// assert_eq!(inverse_normal_cdf(0.5), 0.0);
/// assert!((inverse_normal_cdf(0.975) - 1.959963984540054).abs() < 1e-14);
/// ```
#[inline]
pub fn inverse_normal_cdf(u: f64) -> f64 {
    // Φ^{−1}(u) = −√2 erfc^{−1}(2u), accurate in both tails (no cancellation near 0).
    if u == 0.5 {
        return 0.0;
    }
    -SQRT_2 * erfc_inv(2.0 * u)
}

/// A multivariate normal `N(μ, Σ)` as a transform of uniform points: `μ + L Φ^{−1}(u)`
/// with `L` the Cholesky factor of `Σ`.
///
/// ```
/// use sampling::normal::MultivariateNormal;
/// let mvn = MultivariateNormal::new(vec![1.0, 0.0], &[4.0, 2.0, 2.0, 2.0]).unwrap();
/// let mut x = [0.0; 2];
/// mvn.transform(&[0.5, 0.5], &mut x);
/// assert_eq!(x, [1.0, 0.0]);
/// assert!(MultivariateNormal::new(vec![0.0; 2], &[1.0, 2.0, 2.0, 1.0]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct MultivariateNormal {
    mean: Vec<f64>,
    /// Lower-triangular Cholesky factor, row-major `d × d`.
    chol: Vec<f64>,
}

impl MultivariateNormal {
    /// `N(mean, cov)` with `cov` row-major `d × d`, symmetric positive definite.
    pub fn new(mean: Vec<f64>, cov: &[f64]) -> Result<Self> {
        let d = mean.len();
        if d == 0 {
            return Err(Error::ZeroDimensions);
        }
        if cov.len() != d * d {
            return Err(Error::InvalidParameter(format!(
                "a {d}-D covariance needs {} entries (got {})",
                d * d,
                cov.len()
            )));
        }
        let mut l = vec![0.0; d * d];
        for i in 0..d {
            for j in 0..=i {
                if (cov[i * d + j] - cov[j * d + i]).abs() > 1e-12 * cov[i * d + j].abs().max(1.0) {
                    return Err(Error::InvalidParameter(
                        "the covariance is not symmetric".into(),
                    ));
                }
                let s: f64 = (0..j).map(|k| l[i * d + k] * l[j * d + k]).sum();
                if i == j {
                    let v = cov[i * d + i] - s;
                    if !(v > 0.0 && v.is_finite()) {
                        return Err(Error::InvalidParameter(
                            "the covariance is not positive definite".into(),
                        ));
                    }
                    l[i * d + i] = v.sqrt();
                } else {
                    l[i * d + j] = (cov[i * d + j] - s) / l[j * d + j];
                }
            }
        }
        Ok(MultivariateNormal { mean, chol: l })
    }

    /// Dimensions.
    pub fn dims(&self) -> usize {
        self.mean.len()
    }

    /// Maps a uniform point `u` to the normal point `out`.
    pub fn transform(&self, u: &[f64], out: &mut [f64]) {
        let d = self.mean.len();
        let z: Vec<f64> = u[..d].iter().map(|&v| inverse_normal_cdf(v)).collect();
        for (i, (o, m)) in out.iter_mut().zip(&self.mean).enumerate() {
            let row = &self.chol[i * d..i * d + i + 1];
            *o = m + row.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>();
        }
    }
}

/// The Keister integrand on the unit cube: `π^{d/2} cos(‖Φ^{−1}(u)‖ / √2)`.
///
/// ```
/// use sampling::normal::keister;
/// assert_eq!(keister(&[0.5, 0.5]), std::f64::consts::PI);
/// ```
pub fn keister(u: &[f64]) -> f64 {
    let r2: f64 = u.iter().map(|&v| inverse_normal_cdf(v).powi(2)).sum();
    PI.powf(u.len() as f64 / 2.0) * (0.5 * r2).sqrt().cos()
}

/// The exact Keister integral in `d` dimensions: `S_{d−1} ∫_0^∞ cos(r) e^{−r²} r^{d−1} dr`
/// with `S_{d−1} = 2π^{d/2}/Γ(d/2)`, the radial integral by composite Simpson on
/// `[0, 12]` (the integrand is analytic; beyond 12 it is below e^{−140}).
///
/// ```
/// use sampling::normal::keister_exact;
/// // d = 1: √π e^{−1/4}; d = 3: π^{3/2} e^{−1/4} / 2.
/// let pi = std::f64::consts::PI;
/// assert!((keister_exact(1) - pi.sqrt() * (-0.25f64).exp()).abs() < 1e-13);
/// assert!((keister_exact(3) - pi.powf(1.5) * (-0.25f64).exp() / 2.0).abs() < 1e-13);
/// ```
pub fn keister_exact(d: usize) -> f64 {
    let n = 24_000;
    let h = 12.0 / n as f64;
    let g = |r: f64| r.cos() * (-r * r).exp() * r.powi(d as i32 - 1);
    let mut s = g(0.0) + g(12.0);
    for k in 1..n {
        s += g(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    let radial = s * h / 3.0;
    let sphere = 2.0 * (0.5 * d as f64 * PI.ln() - ln_gamma(0.5 * d as f64)).exp();
    sphere * radial
}
