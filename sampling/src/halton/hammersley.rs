//! Hammersley point sets and the jittered Hammersley set used for pixel super-sampling.

use crate::float::{ONE_MINUS_EPSILON, ONE_MINUS_EPSILON_F32, fixed_to_f64};
use crate::halton::digits::ratio_to_f32;
use crate::halton::digits::ratio_to_f64;
use crate::halton::primes::{PRIMES, check_base};
use crate::halton::radical_inverse::Radix;
use crate::scramble::derive_seed;
use crate::{Error, Result, Sequence};

/// The `N`-point Hammersley set in `d` dimensions: point `i` is
/// `(i/N, Φ_2(i), Φ_3(i), …, Φ_{p_{d−1}}(i))`.
///
/// ```
/// use sampling::{Hammersley, Sequence};
/// let h = Hammersley::new(2, 4).unwrap();
/// let pts: Vec<[f64; 2]> = (0..4).map(|i| [h.sample(i, 0), h.sample(i, 1)]).collect();
/// assert_eq!(pts, [[0.0, 0.0], [0.25, 0.5], [0.5, 0.25], [0.75, 0.75]]);
/// assert!(h.get(4, 0).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct Hammersley {
    n: u64,
    radices: Vec<Radix>,
}

impl Hammersley {
    /// The `n`-point set in `dims` dimensions (bases 2, 3, 5, … after the first coordinate).
    pub fn new(dims: usize, n: u64) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if dims > PRIMES.len() + 1 {
            return Err(Error::TooManyDimensions {
                what: "Hammersley",
                requested: dims,
                max: PRIMES.len() + 1,
            });
        }
        let bases: Vec<u64> = PRIMES[..dims - 1].iter().map(|&p| p as u64).collect();
        Self::with_bases(n, &bases)
    }

    /// The `n`-point set `(i/N, Φ_{b_1}(i), …)` with explicit prime bases (e.g. `[7]` or `[17]`).
    ///
    /// ```
    /// use sampling::{Hammersley, Sequence};
    /// let h = Hammersley::with_bases(49, &[7]).unwrap();
    /// assert_eq!(h.sample(1, 1), 1.0 / 7.0);
    /// ```
    pub fn with_bases(n: u64, bases: &[u64]) -> Result<Self> {
        if n == 0 {
            return Err(Error::ZeroPoints);
        }
        let mut radices = Vec::with_capacity(bases.len());
        for &b in bases {
            radices.push(Radix::new(check_base(b)?, None));
        }
        Ok(Hammersley { n, radices })
    }
}

impl Sequence for Hammersley {
    fn dims(&self) -> usize {
        self.radices.len() + 1
    }
    fn len(&self) -> Option<u64> {
        Some(self.n)
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        let i = index % self.n;
        if dim == 0 {
            ratio_to_f64((i as u128, self.n as u128))
        } else {
            self.radices[dim - 1].f64(i)
        }
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        let i = index % self.n;
        if dim == 0 {
            ratio_to_f32((i as u128, self.n as u128))
        } else {
            self.radices[dim - 1].f32(i)
        }
    }
}

/// The jittered Hammersley set of Keller's accumulation-buffer anti-aliasing:
/// `x_i = (i + ξ_i)/N` with a seeded uniform jitter ξ_i ∈ [0,1), and `y_i = Φ_2(i)`.
/// Exactly one point falls in each column `[i/N, (i+1)/N)`, even after rounding.
///
/// ```
/// use sampling::{JitteredHammersley, Sequence};
/// let j = JitteredHammersley::new(8, 42).unwrap();
/// for i in 0..8 {
///     let x = j.sample(i, 0);
///     assert!(x >= i as f64 / 8.0 && x < (i + 1) as f64 / 8.0);
/// }
/// assert_eq!(j.sample(1, 1), 0.5);
/// ```
#[derive(Clone, Debug)]
pub struct JitteredHammersley {
    n: u64,
    seed: u64,
}

impl JitteredHammersley {
    /// `n` points jittered with `seed`; `n` is at most 2^53, beyond which `f64` cannot
    /// tell the columns `[i/N, (i+1)/N)` apart.
    pub fn new(n: u64, seed: u64) -> Result<Self> {
        if n == 0 {
            return Err(Error::ZeroPoints);
        }
        if n > 1 << 53 {
            return Err(Error::InvalidParameter(format!(
                "a jittered Hammersley set has at most 2^53 points (asked for {n})"
            )));
        }
        Ok(JitteredHammersley { n, seed })
    }

    /// The jitter of point `i`, uniform in [0,1).
    #[inline]
    fn jitter(&self, i: u64) -> f64 {
        fixed_to_f64(derive_seed(self.seed, i) & !0x7ff)
    }

    /// `[lo, hi)` of column `i` as floats: the point is kept inside them after rounding.
    #[inline]
    fn column(&self, i: u64) -> f64 {
        let n = self.n as f64;
        let lo = i as f64 / n;
        let hi = if i + 1 == self.n {
            1.0
        } else {
            (i + 1) as f64 / n
        };
        let x = (i as f64 + self.jitter(i)) / n;
        x.clamp(lo, hi.next_down())
    }
}

impl Sequence for JitteredHammersley {
    fn dims(&self) -> usize {
        2
    }
    fn len(&self) -> Option<u64> {
        Some(self.n)
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        let i = index % self.n;
        match dim {
            0 => self.column(i).min(ONE_MINUS_EPSILON),
            1 => fixed_to_f64(i.reverse_bits()),
            _ => panic!("dimension {dim} of a 2-D point set"),
        }
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        let i = index % self.n;
        match dim {
            0 => {
                // Round the f64 down to f32 so the point stays at or above its column's start.
                let x = self.column(i);
                let v = x as f32;
                let v = if (v as f64) > x { v.next_down() } else { v };
                v.min(ONE_MINUS_EPSILON_F32)
            }
            1 => crate::float::fixed_to_f32(i.reverse_bits()),
            _ => panic!("dimension {dim} of a 2-D point set"),
        }
    }
}
