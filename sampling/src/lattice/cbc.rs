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
//!
//! Extreme weights: the products `Π_j (1 + γ_j ω)` overflow for large `γ` (1e150 in three
//! dimensions is past `f64`), and `−1 + mean` loses every digit of `P_α` for small `γ`
//! (the candidates' errors then differ in the 16th digit, and every one ties with `z = 1`).
//! Both constructions therefore carry `q = Π_j (1 + γ_j ω) − 1` rather than the product,
//! updated as `q ← q (1 + γ ω) + γ ω`, so that `P_α = Σ_k q_k / N` has no cancellation
//! against the `−1`; and the fast one holds `q` as `e^L · q'` with `max |q'| = 1`, the
//! log-scale `L` tracked apart, so no weight in `(0, f64::MAX]` overflows or underflows it.
//! Which candidate is best does not depend on the common scale, and `P_α` is reported both
//! as an `f64` (infinite past `f64::MAX`) and as its base-10 logarithm.

use crate::cubature::rqmc::Neumaier;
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
                "weight {} is not a positive finite number",
                crate::float::Shown(*g)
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
    /// `P_α(z_1 … z_s)` after each component `s` (`+∞` where it is past `f64::MAX`).
    pub errors: Vec<f64>,
    /// `log10 P_α(z_1 … z_s)` after each component, finite wherever `P_α > 0` even past the
    /// range of `f64` (huge weights); `−∞` where `P_α` is below the rounding of its sum.
    pub log10_errors: Vec<f64>,
}

impl CbcRule {
    /// The first pair of components `(i, j)`, `i < j`, that are equal: their coordinates
    /// coincide for every point, so the rule's projection onto them is the diagonal. CBC
    /// cannot avoid this when `d` exceeds the `(N − 1) / 2` candidates.
    pub fn repeated_components(&self) -> Option<(usize, usize)> {
        (0..self.z.len()).find_map(|j| (0..j).find(|&i| self.z[i] == self.z[j]).map(|i| (i, j)))
    }
}

/// Most points the fast construction takes: its tables cost about [`cbc_bytes`] (4.5 GiB
/// at 2^26 points).
pub const CBC_MAX_POINTS: u64 = 1 << 26;

/// Estimated peak memory (bytes) of [`cbc`] with `n` points: the permutation, the kernel
/// values and their transform, the products and one component's factors, the correlation
/// buffer and the index table.
pub fn cbc_bytes(n: u64) -> u64 {
    n.saturating_mul(72)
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
    // Σ_k (Π_j (1 + γ_j ω) − 1) / N, each term carried as `q` (see the module docs): no
    // cancellation against the −1 when the weights are small.
    let mut sum = Neumaier::default();
    for k in 0..n {
        let mut q = 0.0f64;
        for (&c, &g) in z.iter().zip(&weights.0) {
            let r = (k as u128 * c as u128 % n as u128) as f64 / n as f64;
            let w = omega(alpha, r);
            q = q * (1.0 + g * w) + g * w;
        }
        sum.add(q);
    }
    Ok(sum.value() / n as f64)
}

fn check_cbc(dims: usize, n: u64, weights: &Weights, alpha: u32) -> Result<()> {
    check_alpha(alpha)?;
    if dims == 0 {
        return Err(Error::ZeroDimensions);
    }
    weights.check(dims)?;
    // The size first: a prime test of a count near 2^64 by trial division takes minutes.
    if n > CBC_MAX_POINTS {
        return Err(Error::TooManyPoints {
            requested: n,
            max: CBC_MAX_POINTS,
        });
    }
    if !is_prime(n) {
        return Err(Error::InvalidParameter(format!(
            "the fast CBC construction needs a prime number of points (got N = {n})"
        )));
    }
    Ok(())
}

/// The CBC choice among candidates `1 ..= (N−1)/2` (`z` and `N − z` give the same
/// error) given the part of their `P_α` that depends on them: the smallest `z` whose value
/// is the minimum up to rounding. Exact ties are common (`z` and `z⁻¹ mod N` tie in two
/// dimensions), and the fast and direct evaluations round differently, so equality is
/// judged with a tolerance of `1e-13 · scale`, where `scale` bounds what rounding can touch
/// (the sum of the magnitudes the values are made of): far above the rounding error of
/// either evaluation (about `ε · scale`) and below real differences. An absolute tolerance
/// would make every candidate tie when the weights, and with them the errors, are small.
fn argmin(errors: impl Iterator<Item = (u64, f64)> + Clone, scale: f64) -> u64 {
    let min = errors.clone().map(|e| e.1).fold(f64::INFINITY, f64::min);
    let tol = 1e-13 * scale;
    errors
        .into_iter()
        .find(|e| e.1 <= min + tol)
        .map_or(1, |e| e.0)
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
    let w_max = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(m.max(1));
    let ifft = planner.plan_fft_inverse(m.max(1));
    let mut w_hat: Vec<Complex<f64>> = w.iter().map(|&v| Complex::new(v, 0.0)).collect();
    fft.process(&mut w_hat);
    // q[a] = Π_{j<s} (1 + γ_j ω(g^a z_j / n)) − 1 = e^L q'[a], and q0 the k = 0 term's.
    let mut q = Scaled::new(m);
    let w0 = omega(alpha, 0.0);
    let mut z = Vec::with_capacity(dims);
    let mut errors = Vec::with_capacity(dims);
    let mut log10_errors = Vec::with_capacity(dims);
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
            // With candidate c, Σ_a q_new[a] = Σ q + γ Σ_a q[a] w[a + c] + γ Σ w: only the
            // correlation e[c] = Σ_a q'[a] w[a + c] (conj(Q̂)·Ŵ) depends on c, and γ e^L > 0.
            let mut buf: Vec<Complex<f64>> = q.v.iter().map(|&v| Complex::new(v, 0.0)).collect();
            fft.process(&mut buf);
            for (b, wh) in buf.iter_mut().zip(&w_hat) {
                *b = b.conj() * wh;
            }
            ifft.process(&mut buf);
            let scale = q.v.iter().map(|v| v.abs()).sum::<f64>() * w_max;
            let candidates = (1..=(n - 1) / 2).map(|c| (c, buf[index_of[c as usize]].re));
            argmin(candidates, scale)
        };
        let factors: Vec<f64> = perm
            .iter()
            .map(|&k| omega(alpha, (k as u128 * zs as u128 % n as u128) as f64 / nf))
            .collect();
        q.update(gamma, w0, &factors);
        z.push(zs);
        let (p, log10_p) = q.mean_over(nf);
        errors.push(p);
        log10_errors.push(log10_p);
    }
    Ok(CbcRule {
        z,
        points: n,
        errors,
        log10_errors,
    })
}

/// `q = e^L · (q0', q'[0 … m))`: the products minus one of the fast construction, with the
/// log-scale `L` apart and `max |q'| = 1` (or all zero).
struct Scaled {
    log_scale: f64,
    q0: f64,
    v: Vec<f64>,
}

impl Scaled {
    fn new(m: usize) -> Self {
        Scaled {
            log_scale: f64::NEG_INFINITY,
            q0: 0.0,
            v: vec![0.0; m],
        }
    }

    /// `q ← q (1 + γ ω) + γ ω` with `ω = w0` for the k = 0 term and `factors[a]` for the
    /// rest. The two terms have log-scales `L (+ ln γ)` and `ln γ`; both are brought to the
    /// larger, so every exponential is at most one, then `q'` is renormalised.
    fn update(&mut self, gamma: f64, w0: f64, factors: &[f64]) {
        let ln_g = gamma.ln();
        // q (1 + γ ω) = e^(L + ln γ) q (1/γ + ω) for γ > 1: no product past f64.
        let (l1, a, b) = if gamma > 1.0 {
            (self.log_scale + ln_g, 1.0 / gamma, 1.0)
        } else {
            (self.log_scale, 1.0, gamma)
        };
        let l = l1.max(ln_g);
        let (c1, c2) = ((l1 - l).exp(), (ln_g - l).exp());
        let step = |q: f64, w: f64| q * (a + b * w) * c1 + w * c2;
        self.q0 = step(self.q0, w0);
        for (q, &w) in self.v.iter_mut().zip(factors) {
            *q = step(*q, w);
        }
        self.log_scale = l;
        let big = self.v.iter().fold(self.q0.abs(), |m, q| m.max(q.abs()));
        if big > 0.0 && big.is_finite() {
            self.q0 /= big;
            self.v.iter_mut().for_each(|q| *q /= big);
            self.log_scale += big.ln();
        }
    }

    /// `P_α = Σ q / N`: as an `f64` and as its base-10 logarithm.
    fn mean_over(&self, n: f64) -> (f64, f64) {
        let mut sum = Neumaier::default();
        sum.add(self.q0);
        self.v.iter().for_each(|&q| sum.add(q));
        let mean = sum.value() / n;
        if mean > 0.0 {
            let ln_p = self.log_scale + mean.ln();
            (ln_p.exp(), ln_p / std::f64::consts::LN_10)
        } else if mean == 0.0 {
            (0.0, f64::NEG_INFINITY)
        } else {
            // Below zero only by rounding (P_α is a sum of squares, here below the sum's
            // resolution): the value kept, with its scale; zero for the logarithm.
            (-(self.log_scale + (-mean).ln()).exp(), f64::NEG_INFINITY)
        }
    }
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
            // The fast rule's scale in P units: γ_s max|ω| Σ_k |q_k| / N over the prefix.
            let scale = weights.0[s] * omega_max(alpha, n) * prefix_abs_mean(&z, n, weights, alpha);
            argmin(errors.iter().copied(), scale)
        };
        z.push(zs);
        errors.push(worst_case_error(&z, n, weights, alpha)?);
    }
    let log10_errors = errors.iter().map(|e| e.log10()).collect();
    Ok(CbcRule {
        z,
        points: n,
        errors,
        log10_errors,
    })
}

/// `max_k |ω(k / N)|`.
fn omega_max(alpha: u32, n: u64) -> f64 {
    (0..n).fold(0.0f64, |m, k| {
        m.max(omega(alpha, k as f64 / n as f64).abs())
    })
}

/// `Σ_k |Π_j (1 + γ_j ω(k z_j / N)) − 1| / N` of the vector `z`.
fn prefix_abs_mean(z: &[u64], n: u64, weights: &Weights, alpha: u32) -> f64 {
    let mut sum = 0.0;
    for k in 0..n {
        let mut q = 0.0f64;
        for (&c, &g) in z.iter().zip(&weights.0) {
            let w = omega(alpha, (k as u128 * c as u128 % n as u128) as f64 / n as f64);
            q = q * (1.0 + g * w) + g * w;
        }
        sum += q.abs();
    }
    sum / n as f64
}

fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    let mut d = 2u64;
    while d <= n / d {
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
    while d <= r / d {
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
