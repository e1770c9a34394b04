//! The t-value of a digital net in base 2, from its generating matrices.
//!
//! The first 2^m points of a digital sequence with matrices `C_1 … C_d` form a
//! (t, m, d)-net — every elementary box of volume 2^{t−m} holds exactly 2^t points —
//! if and only if for every composition `k_1 + … + k_d = m − t` the first `k_j` rows of
//! the `m`-column matrices `C_j`, taken together, are linearly independent over GF(2)
//! (Niederreiter, "Random Number Generation and Quasi-Monte Carlo Methods", 1992,
//! Thm. 4.28). The t-value is the smallest such `t`.

use crate::{Error, Result};

/// Row `r` (most significant digit first) of the `m` leading columns of a matrix.
fn row(matrix: &[u64; 64], r: u32, m: u32) -> u64 {
    let mut v = 0u64;
    for k in 0..m {
        v |= ((matrix[k as usize] >> (63 - r)) & 1) << k;
    }
    v
}

/// A GF(2) basis in echelon form keyed by leading bit.
#[derive(Clone)]
struct Basis([u64; 64]);

impl Basis {
    /// Adds `v`; false if it depends on the basis.
    fn insert(&mut self, mut v: u64) -> bool {
        while v != 0 {
            let b = 63 - v.leading_zeros() as usize;
            if self.0[b] == 0 {
                self.0[b] = v;
                return true;
            }
            v ^= self.0[b];
        }
        false
    }
}

/// Whether every composition of `remaining` over dimensions `j..` gives independent rows.
fn all_independent(rows: &[Vec<u64>], j: usize, remaining: u32, basis: &Basis) -> bool {
    let mut b = basis.clone();
    if j + 1 == rows.len() {
        return rows[j][..remaining as usize].iter().all(|&r| b.insert(r));
    }
    for kj in 0..=remaining {
        if kj > 0 && !b.insert(rows[j][kj as usize - 1]) {
            return false;
        }
        if !all_independent(rows, j + 1, remaining - kj, &b) {
            return false;
        }
    }
    true
}

/// The t-value of the first 2^m points of the digital sequence whose generating
/// matrices are given as columns (`matrices[j][k]`: column `k` of dimension `j` as a
/// 64-bit fraction, row `r` in bit `63 − r`).
///
/// ```
/// use sampling::sobol::netquality::t_value;
/// // van der Corput and its bit-reversal (Hammersley): a (0, m, 2)-net.
/// let mut vdc = [0u64; 64];
/// for k in 0..64 { vdc[k] = 1 << (63 - k); }
/// let mut rev = [0u64; 64];
/// for k in 0..8 { rev[k] = 1 << (63 - (7 - k)); }
/// assert_eq!(t_value(&[vdc, rev], 8).unwrap(), 0);
/// // Two equal coordinates: only boxes cut along one axis are balanced, t = m − 1.
/// assert_eq!(t_value(&[vdc, vdc], 8).unwrap(), 7);
/// ```
pub fn t_value(matrices: &[[u64; 64]], m: u32) -> Result<u32> {
    if matrices.is_empty() {
        return Err(Error::ZeroDimensions);
    }
    if m > 63 {
        return Err(Error::InvalidParameter(format!(
            "t-values are computed for m ≤ 63 (got {m})"
        )));
    }
    let rows: Vec<Vec<u64>> = matrices
        .iter()
        .map(|c| (0..m).map(|r| row(c, r, m)).collect())
        .collect();
    let empty = Basis([0; 64]);
    let mut strength = 0;
    while strength < m && all_independent(&rows, 0, strength + 1, &empty) {
        strength += 1;
    }
    Ok(m - strength)
}

/// Dick's weight `μ_α(k)` of order `alpha` of a nonnegative integer: the sum of the `alpha`
/// largest positions of its nonzero binary digits (digit `2^{b}` is position `b + 1`). The
/// Walsh coefficients of a function of smoothness `α` decay like `2^{−μ_α(k)}`, which makes it
/// the weight the dual net of an order-`α` net is judged by ([`higher_order_t_value`]).
///
/// ```
/// use sampling::sobol::netquality::dick_weight;
/// // 13 = 2^3 + 2^2 + 2^0: positions 4, 3 and 1.
/// assert_eq!(dick_weight(13, 1), 4);
/// assert_eq!(dick_weight(13, 2), 7);
/// assert_eq!(dick_weight(13, 3), 8);
/// ```
pub fn dick_weight(mut k: u64, alpha: u32) -> u32 {
    let mut w = 0;
    for _ in 0..alpha {
        if k == 0 {
            break;
        }
        let b = 63 - k.leading_zeros();
        w += b + 1;
        k &= !(1u64 << b);
    }
    w
}

/// The search state of [`higher_order_t_value`]: the lightest dual vector found so far.
struct DualSearch<'a> {
    rows: &'a [Vec<u64>],
    alpha: usize,
    best: u32,
}

impl DualSearch<'_> {
    /// Tries every head (the up to `α` largest digit positions of `k_j`) of dimension `j`
    /// and of the ones after it. `sum` is the sum of the heads' rows so far, `free` the span
    /// of the rows below full heads (a dual vector may use them at no cost in weight).
    fn dims_from(&mut self, j: usize, weight: u32, sum: u64, free: &Basis, any: bool) {
        if weight >= self.best {
            return;
        }
        if j == self.rows.len() {
            let mut v = sum;
            // Reduce by the free rows: the heads close into a dual vector iff nothing is left.
            while v != 0 {
                let b = 63 - v.leading_zeros() as usize;
                if free.0[b] == 0 {
                    break;
                }
                v ^= free.0[b];
            }
            if any && v == 0 {
                self.best = weight;
            }
            return;
        }
        // The empty head, then heads by their largest position.
        self.dims_from(j + 1, weight, sum, free, any);
        let n = self.rows[j].len();
        let mut head = Vec::with_capacity(self.alpha);
        for top in 0..n {
            head.push(top);
            self.heads_below(
                j,
                &mut head,
                weight + top as u32 + 1,
                sum ^ self.rows[j][top],
                free,
            );
            head.pop();
        }
    }

    /// Extends the head of dimension `j` (positions in `head`, decreasing) by smaller
    /// positions, or closes it.
    fn heads_below(
        &mut self,
        j: usize,
        head: &mut Vec<usize>,
        weight: u32,
        sum: u64,
        free: &Basis,
    ) {
        if weight >= self.best {
            return;
        }
        let last = *head.last().unwrap_or(&0);
        if head.len() == self.alpha {
            // A full head: every row below its smallest position is free.
            let mut b = free.clone();
            for &r in &self.rows[j][..last] {
                b.insert(r);
            }
            self.dims_from(j + 1, weight, sum, &b, true);
            return;
        }
        // A short head: nothing below it.
        self.dims_from(j + 1, weight, sum, free, true);
        for next in 0..last {
            head.push(next);
            self.heads_below(
                j,
                head,
                weight + next as u32 + 1,
                sum ^ self.rows[j][next],
                free,
            );
            head.pop();
        }
    }
}

/// Dick's quality parameter `t` of the first 2^m points as a higher-order digital net of
/// order `alpha`: the smallest `t ≥ 0` such that every nonzero `k` of the dual net (the
/// `k ∈ {0 … 2^{αm} − 1}^d` with `Σ_j C_jᵀ k_j = 0`, over the `αm × m` matrices) has Dick
/// weight `μ_α(k) ≥ αm − t + 1`, where `μ_α(k_j)` is the sum of the `α` largest positions of
/// the nonzero digits of `k_j` (J. Dick and F. Pillichshammer, "Digital Nets and Sequences",
/// Cambridge 2010, Ch. 15). Order-`α` nets integrate functions of smoothness `α` with a
/// worst-case error `O(2^{t − αm} m^{αd})`, so a small `t` is what interlacing buys. For
/// `alpha = 1` this is the classical t-value ([`t_value`]).
///
/// The search enumerates each dimension's up to `α` leading digit positions (the rest of a
/// dual vector's digits cost no weight) with branch and bound; it is meant for small nets
/// (`αm` up to about 24 in 2 or 3 dimensions) and refuses searches over more than 2^36
/// head combinations.
///
/// ```
/// use sampling::sobol::netquality::{higher_order_t_value, t_value};
/// use sampling::InterlacedSobol;
/// let s = InterlacedSobol::new(2, 1).unwrap();
/// assert_eq!(higher_order_t_value(s.matrices(), 6, 1).unwrap(), t_value(s.matrices(), 6).unwrap());
/// let s2 = InterlacedSobol::new(2, 2).unwrap();
/// assert!(higher_order_t_value(s2.matrices(), 6, 2).unwrap() < 12);
/// assert!(higher_order_t_value(s2.matrices(), 40, 2).is_err());
/// ```
pub fn higher_order_t_value(matrices: &[[u64; 64]], m: u32, alpha: u32) -> Result<u32> {
    if matrices.is_empty() {
        return Err(Error::ZeroDimensions);
    }
    if alpha == 0 || m == 0 || alpha * m > 64 {
        return Err(Error::InvalidParameter(format!(
            "the order-alpha t-value needs alpha ≥ 1, m ≥ 1 and alpha·m ≤ 64 (got alpha = {alpha}, m = {m})"
        )));
    }
    let n = alpha * m;
    let heads: f64 = (0..=alpha.min(n))
        .map(|h| {
            (0..h)
                .map(|i| f64::from(n - i) / f64::from(i + 1))
                .product::<f64>()
        })
        .sum();
    if heads.powi(matrices.len() as i32) > 2f64.powi(36) {
        return Err(Error::InvalidParameter(format!(
            "the order-{alpha} t-value of {} dimensions at m = {m} is too large a search",
            matrices.len()
        )));
    }
    let rows: Vec<Vec<u64>> = matrices
        .iter()
        .map(|c| (0..n).map(|r| row(c, r, m)).collect())
        .collect();
    let mut search = DualSearch {
        rows: &rows,
        alpha: alpha as usize,
        // Nothing found yet: a net with no nonzero dual vector of αm digits has t = 0.
        best: u32::MAX,
    };
    search.dims_from(0, 0, 0, &Basis([0; 64]), false);
    Ok((n + 1).saturating_sub(search.best))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::InterlacedSobol;

    /// The minimum Dick weight over the nonzero dual net by enumerating every `k`.
    fn brute_force_t(matrices: &[[u64; 64]], m: u32, alpha: u32) -> u32 {
        let n = alpha * m;
        let d = matrices.len();
        let rows: Vec<Vec<u64>> = matrices
            .iter()
            .map(|c| (0..n).map(|r| row(c, r, m)).collect())
            .collect();
        let mut best = u32::MAX;
        for code in 1u64..(1 << (n as usize * d)) {
            let mut sum = 0u64;
            let mut weight = 0;
            for (j, rj) in rows.iter().enumerate() {
                let k = (code >> (j * n as usize)) & ((1u64 << n) - 1);
                for (b, r) in rj.iter().enumerate() {
                    if (k >> b) & 1 == 1 {
                        sum ^= r;
                    }
                }
                weight += dick_weight(k, alpha);
            }
            if sum == 0 {
                best = best.min(weight);
            }
        }
        (n + 1).saturating_sub(best)
    }

    #[test]
    fn dick_weight_sums_the_largest_positions() {
        // Digits at positions 1, 3 and 4.
        assert_eq!(dick_weight(0b1101, 1), 4);
        assert_eq!(dick_weight(0b1101, 2), 7);
        assert_eq!(dick_weight(0b1101, 3), 8);
        assert_eq!(dick_weight(0b1101, 5), 8);
        assert_eq!(dick_weight(0, 2), 0);
    }

    #[test]
    fn higher_order_t_matches_brute_force_on_small_nets() {
        for (d, alpha, m) in [(1, 2, 5), (2, 1, 6), (2, 2, 4), (2, 3, 3), (3, 2, 3)] {
            for net in [
                InterlacedSobol::new(d, alpha).unwrap(),
                InterlacedSobol::scrambled(d, alpha, crate::InterlacedScramble::Lms { seed: 9 })
                    .unwrap(),
            ] {
                for mm in 1..=m {
                    let fast = higher_order_t_value(net.matrices(), mm, alpha).unwrap();
                    let slow = brute_force_t(net.matrices(), mm, alpha);
                    assert_eq!(fast, slow, "d {d}, alpha {alpha}, m {mm}");
                }
            }
        }
    }

    #[test]
    fn order_one_is_the_classical_t_value() {
        let s = InterlacedSobol::new(3, 1).unwrap();
        for m in 1..=10 {
            assert_eq!(
                higher_order_t_value(s.matrices(), m, 1).unwrap(),
                t_value(s.matrices(), m).unwrap(),
                "m {m}"
            );
        }
    }

    #[test]
    fn interlaced_sobol_is_within_dicks_propagation_bound() {
        // Dick (SIAM J. Numer. Anal. 46, 2008): interlacing the d·α dimensions of a digital
        // (t', m, d·α)-net with factor α gives an order-α net with t ≤ α t' + d α(α − 1)/2.
        // Linear scrambling keeps the row spaces of every leading block of rows of each Sobol
        // matrix, hence t', hence the bound (though not the t of the unscrambled net).
        let lms = |seed| crate::InterlacedScramble::Lms { seed };
        for (d, alpha, m_max) in [(2u32, 2u32, 10u32), (2, 3, 7), (3, 2, 7), (1, 3, 8)] {
            let base = InterlacedSobol::new((d * alpha) as usize, 1).unwrap();
            for scramble in [crate::InterlacedScramble::None, lms(3), lms(4)] {
                let net = InterlacedSobol::scrambled(d as usize, alpha, scramble).unwrap();
                for m in 1..=m_max {
                    let t = higher_order_t_value(net.matrices(), m, alpha).unwrap();
                    let t_base = t_value(base.matrices(), m).unwrap();
                    let bound = alpha * t_base + d * alpha * (alpha - 1) / 2;
                    assert!(t <= bound, "d {d}, alpha {alpha}, m {m}: t {t} > {bound}");
                }
            }
        }
    }

    #[test]
    fn bad_arguments_are_typed_errors() {
        let s = InterlacedSobol::new(2, 2).unwrap();
        assert!(matches!(
            higher_order_t_value(&[], 4, 2),
            Err(Error::ZeroDimensions)
        ));
        assert!(higher_order_t_value(s.matrices(), 4, 0).is_err());
        assert!(higher_order_t_value(s.matrices(), 0, 2).is_err());
        assert!(higher_order_t_value(s.matrices(), 33, 2).is_err());
    }
}
