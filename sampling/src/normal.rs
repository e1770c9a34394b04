//! Gaussian transforms of uniform points: the inverse normal distribution function, a
//! multivariate normal with a given covariance, and the Keister integrand.
//!
//! B. D. Keister, "Multidimensional quadrature algorithms", Computers in Physics 10
//! (1996) 119–122: `∫_{R^d} cos‖x‖ e^{−‖x‖²} dx`, a standard test of QMC methods on
//! Gaussian-weighted integrals (as in QMCPy's `Keister`): with `x = Φ^{−1}(u)/√2`
//! it is `∫_{[0,1]^d} π^{d/2} cos(‖Φ^{−1}(u)‖/√2) du`.

use crate::{Error, Result};
use statrs::function::gamma::ln_gamma;
use std::f64::consts::PI;

/// The standard normal quantile `Φ^{−1}(u)` (`−∞` at 0, `+∞` at 1, NaN outside `[0,1]`).
///
/// Wichura's algorithm AS 241 (PPND16; M. J. Wichura, "The percentage points of the normal
/// distribution", Applied Statistics 37 (1988) 477–484): a rational minimax approximation of
/// degree 7/7 in `(u − ½)²` for `|u − ½| ≤ 0.425`, and of degree 7/7 in `√(−ln min(u, 1−u))`
/// in the tails, accurate to about 1 part in 10^16. The central branch, which 85 % of uniform
/// points take, needs no transcendental function; the tails take one logarithm and one
/// square root, and work from `min(u, 1 − u)` directly, so there is no cancellation near 0.
///
/// ```
/// use sampling::normal::inverse_normal_cdf;
/// assert_eq!(inverse_normal_cdf(0.5), 0.0);
/// assert!((inverse_normal_cdf(0.975) - 1.959963984540054).abs() < 1e-14);
/// assert!((inverse_normal_cdf(1e-10) + 6.361340902404056).abs() < 1e-13);
/// assert_eq!(inverse_normal_cdf(0.0), f64::NEG_INFINITY);
/// ```
#[inline(always)]
pub fn inverse_normal_cdf(u: f64) -> f64 {
    let q = u - 0.5;
    if q.abs() <= 0.425 {
        return q * ratio(&A, &B, 0.180_625 - q * q);
    }
    inverse_normal_tail(u, q)
}

// Wichura's coefficients: numerator and denominator of the central branch (A, B), of the
// tail branch for √(−ln p) ≤ 5 (C, D) and beyond (E, F), with the paper's 20 digits so
// that they can be checked against it (the compiler rounds them once).
#[allow(clippy::excessive_precision)]
const A: [f64; 8] = [
    3.387_132_872_796_366_608,
    1.331_416_678_917_843_774_5e2,
    1.971_590_950_306_551_442_7e3,
    1.373_169_376_550_946_112_5e4,
    4.592_195_393_154_987_145_7e4,
    6.726_577_092_700_870_085_3e4,
    3.343_057_558_358_812_810_5e4,
    2.509_080_928_730_122_672_7e3,
];
#[allow(clippy::excessive_precision)]
const B: [f64; 8] = [
    1.0,
    4.231_333_070_160_091_125_2e1,
    6.871_870_074_920_579_083e2,
    5.394_196_021_424_751_107_7e3,
    2.121_379_430_158_659_586_7e4,
    3.930_789_580_009_271_061e4,
    2.872_908_573_572_194_267_4e4,
    5.226_495_278_852_854_561e3,
];
#[allow(clippy::excessive_precision)]
const C: [f64; 8] = [
    1.423_437_110_749_683_577_34,
    4.630_337_846_156_545_295_9,
    5.769_497_221_460_691_405_5,
    3.647_848_324_763_204_605_04,
    1.270_458_252_452_368_382_58,
    2.417_807_251_774_506_117_7e-1,
    2.272_384_498_926_918_458_33e-2,
    7.745_450_142_783_414_076_4e-4,
];
#[allow(clippy::excessive_precision)]
const D: [f64; 8] = [
    1.0,
    2.053_191_626_637_758_821_87,
    1.676_384_830_183_803_849_4,
    6.897_673_349_851_000_045_5e-1,
    1.481_039_764_274_800_745_9e-1,
    1.519_866_656_361_645_719_66e-2,
    5.475_938_084_995_344_946e-4,
    1.050_750_071_644_416_843_24e-9,
];
#[allow(clippy::excessive_precision)]
const E: [f64; 8] = [
    6.657_904_643_501_103_777_2,
    5.463_784_911_164_114_369_9,
    1.784_826_539_917_291_335_8,
    2.965_605_718_285_048_912_3e-1,
    2.653_218_952_657_612_309_3e-2,
    1.242_660_947_388_078_438_6e-3,
    2.711_555_568_743_487_578_15e-5,
    2.010_334_399_292_288_132_65e-7,
];
#[allow(clippy::excessive_precision)]
const F: [f64; 8] = [
    1.0,
    5.998_322_065_558_879_376_9e-1,
    1.369_298_809_227_358_053_1e-1,
    1.487_536_129_085_061_485_25e-2,
    7.868_691_311_456_132_591e-4,
    1.846_318_317_510_054_681_8e-5,
    1.421_511_758_316_445_888_7e-7,
    2.044_263_103_389_939_785_64e-15,
];

/// The numerator over the denominator, both by Horner's rule.
#[inline(always)]
fn ratio(p: &[f64; 8], q: &[f64; 8], x: f64) -> f64 {
    let horner = |c: &[f64; 8]| c.iter().rev().fold(0.0, |acc, &k| acc * x + k);
    horner(p) / horner(q)
}

/// [`inverse_normal_cdf`] for `|u − ½| > 0.425` (and for NaN and values outside `[0,1]`),
/// out of line so that the central branch inlines into the caller's loop.
#[inline(never)]
fn inverse_normal_tail(u: f64, q: f64) -> f64 {
    let tail = if q < 0.0 { u } else { 1.0 - u };
    if tail.is_nan() || tail < 0.0 {
        return f64::NAN;
    }
    if tail == 0.0 {
        return if q < 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    }
    let r = (-tail.ln()).sqrt();
    let z = if r <= 5.0 {
        ratio(&C, &D, r - 1.6)
    } else {
        ratio(&E, &F, r - 5.0)
    };
    if q < 0.0 { -z } else { z }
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
        let out = &mut out[..d];
        for (o, &v) in out.iter_mut().zip(&u[..d]) {
            *o = inverse_normal_cdf(v);
        }
        // In place, last row first: row i reads z_0 … z_i, which rows below i have not
        // overwritten yet (no allocation per point).
        for i in (0..d).rev() {
            let row = &self.chol[i * d..i * d + i + 1];
            out[i] = self.mean[i] + row.iter().zip(&out[..=i]).map(|(a, b)| a * b).sum::<f64>();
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
    // π^{d/2} by multiplications (a `powf` per point would cost as much as the cosine).
    let d = u.len() as i32;
    let scale = PI.powi(d / 2) * if d % 2 == 1 { PI.sqrt() } else { 1.0 };
    scale * (0.5 * r2).sqrt().cos()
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

#[cfg(test)]
mod tests {
    use super::*;
    use statrs::function::erf::erfc_inv;

    /// An independent quantile: statrs' `erfc^{−1}` (Boost's rational approximations).
    fn via_erfc_inv(u: f64) -> f64 {
        -std::f64::consts::SQRT_2 * erfc_inv(2.0 * u)
    }

    #[test]
    fn as241_agrees_with_an_independent_quantile_across_the_centre_and_both_tails() {
        let mut worst = 0.0f64;
        let mut check = |u: f64| {
            let (a, b) = (inverse_normal_cdf(u), via_erfc_inv(u));
            let rel = (a - b).abs() / b.abs().max(1e-300);
            worst = worst.max(rel);
            assert!(rel <= 4e-15, "u {u:e}: {a} against {b} ({rel:e})");
        };
        for k in 1..20_000 {
            check(k as f64 / 20_000.0 + 1.3e-6);
        }
        // Log-spaced tails down to the smallest normal double, on both sides.
        for e in 0..3_000 {
            let u = 10f64.powf(-0.1 * e as f64 - 0.31);
            check(u);
            if 1.0 - u < 1.0 {
                check(1.0 - u);
            }
        }
        check(f64::MIN_POSITIVE);
        check(1.0 - f64::EPSILON / 2.0);
        assert!(
            worst > 0.0,
            "the two implementations should differ in rounding somewhere"
        );
    }

    #[test]
    fn the_quantile_is_odd_monotone_and_total() {
        // u and 1 − u are both exact for u = k / 2^20.
        for k in 1..(1 << 19) {
            let u = k as f64 / (1u64 << 20) as f64;
            assert_eq!(inverse_normal_cdf(1.0 - u), -inverse_normal_cdf(u), "{u}");
        }
        let mut last = f64::NEG_INFINITY;
        for k in 0..=200_000 {
            let z = inverse_normal_cdf(k as f64 / 200_000.0);
            assert!(z > last || k == 0, "not increasing at {k}");
            last = z;
        }
        assert_eq!(inverse_normal_cdf(0.0), f64::NEG_INFINITY);
        assert_eq!(inverse_normal_cdf(1.0), f64::INFINITY);
        assert!(inverse_normal_cdf(5e-324).is_finite() && inverse_normal_cdf(5e-324) < -38.0);
        for bad in [f64::NAN, -0.1, 1.1, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(inverse_normal_cdf(bad).is_nan(), "{bad}");
        }
    }
}
