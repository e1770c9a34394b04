//! Radical inverse Φ_b and the van der Corput sequence.
//!
//! Φ_b(i) mirrors the base-`b` digits of `i` about the radix point:
//! `i = Σ d_k b^k  ↦  Φ_b(i) = Σ d_k b^(−k−1)`. Base 2 is a bit reversal; other bases
//! use the chunked kernel of [`crate::halton::digits`]. Results are the correctly rounded value
//! of the exact rational (kept below one), in `f64` and in `f32`.

use crate::float::{fixed_to_f32, fixed_to_f64};
use crate::halton::digits::{DigitReverser, ratio_to_f32, ratio_to_f64};
use crate::halton::primes::check_base;
use crate::{Result, Sequence};

/// The exact radical inverse of `index` in `base` as `(numerator, denominator)`,
/// by plain digit-by-digit arithmetic — the reference the fast kernels are tested against.
///
/// ```
/// assert_eq!(sampling::halton::radical_inverse::exact(6, 3), (2, 9)); // 6 = 20₃ → 0.02₃
/// ```
pub fn exact(index: u64, base: u64) -> (u128, u128) {
    let (mut i, mut rev, mut den) = (index, 0u128, 1u128);
    while i != 0 {
        rev = rev * base as u128 + (i % base) as u128;
        den *= base as u128;
        i /= base;
    }
    (rev, den)
}

/// Φ_base(index) as `f64`, correctly rounded and in `[0,1)`; `base` must be prime.
///
/// A convenience for one-off values (it validates the base each call); build a
/// [`VanDerCorput`] or [`crate::Halton`] for many values.
///
/// ```
/// use sampling::radical_inverse;
/// assert_eq!(radical_inverse(2, 3).unwrap(), 0.75);
/// assert_eq!(radical_inverse(3, 1).unwrap(), 1.0 / 3.0);
/// assert!(radical_inverse(4, 1).is_err());
/// ```
pub fn radical_inverse(base: u64, index: u64) -> Result<f64> {
    if check_base(base)? == 2 {
        return Ok(fixed_to_f64(index.reverse_bits()));
    }
    Ok(ratio_to_f64(exact(index, base)))
}

/// Φ_base(index) as `f32`, correctly rounded from the exact value and in `[0,1)`.
///
/// ```
/// assert_eq!(sampling::radical_inverse_f32(3, 2).unwrap(), 2.0f32 / 3.0);
/// ```
pub fn radical_inverse_f32(base: u64, index: u64) -> Result<f32> {
    if check_base(base)? == 2 {
        return Ok(fixed_to_f32(index.reverse_bits()));
    }
    Ok(ratio_to_f32(exact(index, base)))
}

/// One radical-inverse dimension: base 2 by bit reversal, others by digit tables.
#[derive(Clone, Debug)]
pub(crate) enum Radix {
    Two,
    Odd(DigitReverser),
}

impl Radix {
    pub(crate) fn new(base: u32, permutation: Option<&[u32]>) -> Self {
        if base == 2 && permutation.is_none() {
            Radix::Two
        } else {
            Radix::Odd(DigitReverser::new(base, permutation))
        }
    }
    #[inline(always)]
    pub(crate) fn f64(&self, index: u64) -> f64 {
        match self {
            Radix::Two => fixed_to_f64(index.reverse_bits()),
            Radix::Odd(r) => r.to_f64(index),
        }
    }
    #[inline(always)]
    pub(crate) fn f32(&self, index: u64) -> f32 {
        match self {
            Radix::Two => fixed_to_f32(index.reverse_bits()),
            Radix::Odd(r) => r.to_f32(index),
        }
    }
}

/// The van der Corput sequence in a prime base: the 1-D sequence Φ_b(0), Φ_b(1), …
///
/// ```
/// use sampling::{VanDerCorput, Sequence};
/// let v = VanDerCorput::new(2).unwrap();
/// let first: Vec<f64> = (1..8).map(|i| v.sample(i, 0)).collect();
/// assert_eq!(first, [0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875]);
/// assert!(VanDerCorput::new(9).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct VanDerCorput {
    radix: Radix,
}

impl VanDerCorput {
    /// The sequence in `base`, which must be a prime below 2^23.
    pub fn new(base: u64) -> Result<Self> {
        Ok(VanDerCorput {
            radix: Radix::new(check_base(base)?, None),
        })
    }
}

impl Sequence for VanDerCorput {
    fn dims(&self) -> usize {
        1
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        assert!(dim == 0, "dimension {dim} of a 1-D sequence");
        self.radix.f64(index)
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        assert!(dim == 0, "dimension {dim} of a 1-D sequence");
        self.radix.f32(index)
    }
}
