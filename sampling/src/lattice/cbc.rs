//! Component-by-component (CBC) construction of lattice generating vectors for the
//! weighted Korobov space with product weights, and the worst-case error `P_α`.
//!
//! For smoothness `α` (even) and product weights `γ_j`, the squared worst-case error
//! of the rule with vector `z` and `N` points is (Sloan and Joe 1994; Sloan and
//! Reztsov 2002)
//!
//! `P_α(z) = −1 + (1/N) Σ_{k<N} Π_j (1 + γ_j ω(frac(k z_j / N)))`,
//! `ω(x) = (−1)^{α/2+1} (2π)^α B_α(x) / α!` (B_α the Bernoulli polynomial).
//!
//! CBC picks `z_1 = 1` and then each `z_s` minimising `P_α` of `(z_1 … z_s)`. Done
//! naively that is O(d N²); for prime `N`, Nuyens and Cools (Math. Comp. 75 (2006)
//! 903–920) order `k` and `z` by powers of a primitive root `g`, which turns the
//! `(N−1) × (N−1)` matrix `ω(k z / N)` into a circulant, so each component costs one
//! FFT-based correlation: O(d N log N).

use crate::{Error, Result};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// Product weights `γ_1, γ_2, …` of the Korobov space (one per dimension, each > 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Weights(pub Vec<f64>);

impl Weights {
    /// The common default `γ_j = 1 / j²`.
    pub fn inverse_square(dims: usize) -> Self {
        Weights((1..=dims).map(|j| 1.0 / (j as f64 * j as f64)).collect())
    }

    fn check(&self, dims: usize) -> Result<()> {
        if self.0.len() < dims {
            return Err(Error::InvalidParameter(format!(
                "{} weights for {dims} dimensions",
                self.0.len()
            )));
        }
        if let Some(g) = self.0.iter().find(|g| !(g.is_finite() && **g > 0.0)) {
            return Err(Error::InvalidParameter(format!(
                "weight {g} is not a positive finite number"
            )));
        }
        Ok(())
    }
}

/// A generating vector built by CBC, with its squared worst-case error.
#[derive(Clone, Debug, PartialEq)]
pub struct CbcRule {
    /// The generating vector `z_1 … z_d`.
    pub z: Vec<u64>,
    /// The number of points `N`.
    pub points: u64,
    /// `P_α(z_1 … z_s)` after each component `s`.
    pub errors: Vec<f64>,
}

/// `ω(x)` of the Korobov kernel of smoothness `alpha` ∈ {2, 4, 6}.
fn omega(alpha: u32, x: f64) -> f64 {
    let x2 = x * x;
    match alpha {
        2 => 2.0 * PI * PI * (x2 - x + 1.0 / 6.0),
        4 => {
            let b4 = x2 * x2 - 2.0 * x2 * x + x2 - 1.0 / 30.0;
            -(2.0 * PI).powi(4) * b4 / 24.0
        }
        _ => {
            let b6 = x2 * x2 * x2 - 3.0 * x2 * x2 * x + 2.5 * x2 * x2 - 0.5 * x2 + 1.0 / 42.0;
            (2.0 * PI).powi(6) * b6 / 720.0
        }
    }
}

fn check_alpha(alpha: u32) -> Result<()> {
    if matches!(alpha, 2 | 4 | 6) {
        Ok(())
    } else {
        Err(Error::InvalidParameter(format!(
            "the Korobov-space smoothness alpha must be 2, 4 or 6 (got {alpha})"
        )))
    }
}

/// `P_α(z)` by its direct formula, O(N d).
///
/// ```
/// use sampling::lattice::{worst_case_error, Weights};
/// // One dimension, z = 1: P_2 = γ 2π² Σ_k B₂(k/N) / N = γ π² / (3 N²).
/// let p = worst_case_error(&[1], 16, &Weights(vec![1.0]), 2).unwrap();
/// assert!((p - std::f64::consts::PI.powi(2) / (3.0 * 256.0)).abs() < 1e-14);
/// ```
pub fn worst_case_error(z: &[u64], n: u64, weights: &Weights, alpha: u32) -> Result<f64> {
    check_alpha(alpha)?;
    weights.check(z.len())?;
    if n == 0 {
        return Err(Error::ZeroPoints);
    }
    let mut sum = 0.0;
    for k in 0..n {
        let mut prod = 1.0;
        for (&c, &g) in z.iter().zip(&weights.0) {
            let r = (k as u128 * c as u128 % n as u128) as f64 / n as f64;
            prod *= 1.0 + g * omega(alpha, r);
        }
        sum += prod;
    }
    Ok(sum / n as f64 - 1.0)
}

fn check_cbc(dims: usize, n: u64, weights: &Weights, alpha: u32) -> Result<()> {
    check_alpha(alpha)?;
    if dims == 0 {
        return Err(Error::ZeroDimensions);
    }
    weights.check(dims)?;
    if !is_prime(n) {
        return Err(Error::InvalidParameter(format!(
            "the fast CBC construction needs a prime number of points (got N = {n})"
        )));
    }
    if n > 1 << 26 {
        return Err(Error::TooManyPoints {
            requested: n,
            max: 1 << 26,
        });
    }
    Ok(())
}

/// The CBC choice among candidates `1 ..= (N−1)/2` (`z` and `N − z` give the same
/// error) given their `P_α`: the smallest `z` whose error is the minimum up to rounding.
/// Exact ties are common (`z` and `z⁻¹ mod N` tie in two dimensions), and the fast and
/// direct evaluations round differently, so equality is judged with a tolerance far
/// above the rounding error of either and far below real differences.
fn argmin(errors: &[(u64, f64)]) -> u64 {
    let min = errors.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
    let tol = 1e-10 * (1.0 + min.abs());
    errors.iter().find(|e| e.1 <= min + tol).map_or(1, |e| e.0)
}

/// Fast CBC (Nuyens–Cools) for a prime `n`: a vector of `dims` components for the
/// Korobov space of smoothness `alpha` with product `weights`.
///
/// ```
/// use sampling::lattice::{cbc, worst_case_error, Weights};
/// let w = Weights::inverse_square(4);
/// let rule = cbc(4, 1009, &w, 2).unwrap();
/// assert_eq!(rule.z[0], 1);
/// let direct = worst_case_error(&rule.z, 1009, &w, 2).unwrap();
/// assert!((rule.errors[3] - direct).abs() < 1e-13);
/// ```
pub fn cbc(dims: usize, n: u64, weights: &Weights, alpha: u32) -> Result<CbcRule> {
    check_cbc(dims, n, weights, alpha)?;
    let m = (n - 1) as usize;
    let nf = n as f64;
    let g = primitive_root(n);
    // perm[a] = g^a mod n, a = 0 … n−2.
    let mut perm = Vec::with_capacity(m);
    let mut x = 1u64;
    for _ in 0..m {
        perm.push(x);
        x = (x as u128 * g as u128 % n as u128) as u64;
    }
    let w: Vec<f64> = perm.iter().map(|&k| omega(alpha, k as f64 / nf)).collect();
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(m.max(1));
    let ifft = planner.plan_fft_inverse(m.max(1));
    let mut w_hat: Vec<Complex<f64>> = w.iter().map(|&v| Complex::new(v, 0.0)).collect();
    fft.process(&mut w_hat);
    // p[a] = Π_{j<s} (1 + γ_j ω(g^a z_j / n)); p0 the k = 0 term.
    let mut p = vec![1.0f64; m];
    let mut p0 = 1.0f64;
    let w0 = omega(alpha, 0.0);
    let mut z = Vec::with_capacity(dims);
    let mut errors = Vec::with_capacity(dims);
    // index_of[z] = c with g^c = z, to read the correlation at a candidate z.
    let mut index_of = vec![0usize; n as usize];
    for (a, &k) in perm.iter().enumerate() {
        index_of[k as usize] = a;
    }
    for s in 0..dims {
        let gamma = weights.0[s];
        let zs = if s == 0 || n <= 3 {
            1
        } else {
            // e[c] = Σ_a p[a] w[a + c]: a correlation, conj(P̂)·Ŵ.
            let mut buf: Vec<Complex<f64>> = p.iter().map(|&v| Complex::new(v, 0.0)).collect();
            fft.process(&mut buf);
            for (b, wh) in buf.iter_mut().zip(&w_hat) {
                *b = b.conj() * wh;
            }
            ifft.process(&mut buf);
            // P_α with candidate c: the k = 0 term, the k ≠ 0 terms' constant part, and
            // γ times the correlation.
            let base = p0 * (1.0 + gamma * w0) + p.iter().sum::<f64>();
            let errors: Vec<(u64, f64)> = (1..=(n - 1) / 2)
                .map(|c| {
                    let e = buf[index_of[c as usize]].re / m as f64;
                    (c, (base + gamma * e) / nf - 1.0)
                })
                .collect();
            argmin(&errors)
        };
        p0 *= 1.0 + gamma * w0;
        for (pa, &k) in p.iter_mut().zip(&perm) {
            let r = (k as u128 * zs as u128 % n as u128) as f64 / nf;
            *pa *= 1.0 + gamma * omega(alpha, r);
        }
        z.push(zs);
        errors.push((p0 + p.iter().sum::<f64>()) / nf - 1.0);
    }
    Ok(CbcRule {
        z,
        points: n,
        errors,
    })
}

/// The same construction by direct evaluation of every candidate, O(d N²): the
/// reference the fast construction is tested against.
pub fn cbc_brute_force(dims: usize, n: u64, weights: &Weights, alpha: u32) -> Result<CbcRule> {
    check_cbc(dims, n, weights, alpha)?;
    let mut z: Vec<u64> = Vec::with_capacity(dims);
    let mut errors = Vec::with_capacity(dims);
    for s in 0..dims {
        let zs = if s == 0 {
            1
        } else {
            let mut trial = z.clone();
            trial.push(0);
            let errors: Vec<(u64, f64)> = (1..=(n - 1) / 2)
                .map(|c| {
                    trial[s] = c;
                    let e = worst_case_error(&trial, n, weights, alpha).unwrap_or(f64::INFINITY);
                    (c, e)
                })
                .collect();
            argmin(&errors)
        };
        z.push(zs);
        errors.push(worst_case_error(&z, n, weights, alpha)?);
    }
    Ok(CbcRule {
        z,
        points: n,
        errors,
    })
}

fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    let mut d = 2u64;
    while d * d <= n {
        if n.is_multiple_of(d) {
            return false;
        }
        d += 1;
    }
    true
}

/// The smallest primitive root modulo the prime `n`.
fn primitive_root(n: u64) -> u64 {
    if n == 2 {
        return 1;
    }
    let phi = n - 1;
    let mut factors = Vec::new();
    let mut r = phi;
    let mut d = 2;
    while d * d <= r {
        if r.is_multiple_of(d) {
            factors.push(d);
            while r.is_multiple_of(d) {
                r /= d;
            }
        }
        d += 1;
    }
    if r > 1 {
        factors.push(r);
    }
    (2..n)
        .find(|&g| factors.iter().all(|&q| pow_mod(g, phi / q, n) != 1))
        .unwrap_or(1)
}

fn pow_mod(mut b: u64, mut e: u64, n: u64) -> u64 {
    let mut r = 1u128;
    let mut b128 = b as u128 % n as u128;
    while e > 0 {
        if e & 1 == 1 {
            r = r * b128 % n as u128;
        }
        b128 = b128 * b128 % n as u128;
        e >>= 1;
    }
    b = r as u64;
    b
}
