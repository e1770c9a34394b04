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
/// use sampling::netquality::t_value;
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
