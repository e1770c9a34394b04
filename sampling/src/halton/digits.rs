//! The radical-inverse kernel: digit reversal of an index in a prime base, a chunk of
//! digits at a time, without a hardware division per digit.
//!
//! An index is split into chunks of `k` base-`b` digits (`B = b^k`, at most 4096) by a
//! multiply-high division by the constant `B` (Granlund–Montgomery), and each chunk is
//! reversed (and optionally permuted) by a table lookup. The result is the exact
//! rational `rev / den`, so every float conversion can be correctly rounded.

use crate::float::{ONE_MINUS_EPSILON_F32, on_f32_midpoint, round_ratio};

/// Unsigned 64-bit division by a constant fixed at run time, by multiply-high.
///
/// ```
/// use sampling::halton::digits::FastDiv;
/// let by7 = FastDiv::new(7);
/// assert_eq!(by7.div(u64::MAX), u64::MAX / 7);
/// assert_eq!(by7.div(48), 6);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FastDiv {
    divisor: u64,
    magic: u64,
    shift: u32,
    power_of_two: bool,
}

impl FastDiv {
    /// Prepares division by `divisor` (values below 1 are treated as 1).
    pub fn new(divisor: u64) -> Self {
        let d = divisor.max(1);
        if d.is_power_of_two() {
            return FastDiv {
                divisor: d,
                magic: 0,
                shift: d.trailing_zeros(),
                power_of_two: true,
            };
        }
        // l = ceil(log2 d); m' = floor(2^64 (2^l - d) / d) + 1 fits in 64 bits.
        let l = 64 - (d - 1).leading_zeros();
        let magic = (((1u128 << 64) * ((1u128 << l) - d as u128)) / d as u128 + 1) as u64;
        FastDiv {
            divisor: d,
            magic,
            shift: l - 1,
            power_of_two: false,
        }
    }

    /// The divisor.
    pub fn divisor(&self) -> u64 {
        self.divisor
    }

    /// `n / divisor`, exactly, for every `u64` `n`.
    #[inline(always)]
    pub fn div(&self, n: u64) -> u64 {
        if self.power_of_two {
            return n >> self.shift;
        }
        let t = ((self.magic as u128 * n as u128) >> 64) as u64;
        (t + ((n - t) >> 1)) >> self.shift
    }

    /// `(n / divisor, n % divisor)`.
    #[inline(always)]
    pub fn div_rem(&self, n: u64) -> (u64, u64) {
        let q = self.div(n);
        (q, n - q * self.divisor)
    }
}

/// Largest chunk `B = b^k` of digits reversed by one table lookup.
const MAX_CHUNK: u64 = 4096;

/// Reverses the base-`b` digits of an index, optionally applying one digit permutation
/// `σ` with `σ(0) = 0` to every digit (identity for Halton, Faure's permutations for the
/// deterministic scrambled Halton). Since `σ(0) = 0` the infinite tail of zero digits
/// stays zero and the result is an exact rational.
///
/// ```
/// use sampling::halton::digits::DigitReverser;
/// let r = DigitReverser::new(3, None);
/// // 5 = 12 in base 3 → 0.21 in base 3 = 7/9
/// let (rev, den) = r.reverse(5); // a power of the chunk size 3^7 as denominator
/// assert_eq!(rev * 9, den * 7);
/// assert_eq!(r.to_f64(5), 7.0 / 9.0);
/// ```
#[derive(Clone, Debug)]
pub struct DigitReverser {
    base: u32,
    chunk: u64,
    div: FastDiv,
    table: Vec<u32>,
    /// Largest denominator that can take one more chunk in `u64` arithmetic.
    den_limit: u64,
    /// `⌈2^64 / chunk⌉`: division and remainder of 32-bit values by one multiply each
    /// (Lemire, Kaser & Kurz 2019).
    inverse: u64,
}

impl DigitReverser {
    /// A reverser for `base` (≥ 2) with an optional permutation of `0..base` that fixes 0.
    pub fn new(base: u32, permutation: Option<&[u32]>) -> Self {
        let b = base.max(2) as u64;
        let mut chunk = b;
        let mut k = 1u32;
        while chunk * b <= MAX_CHUNK {
            chunk *= b;
            k += 1;
        }
        let sigma = |d: u64| -> u64 { permutation.map_or(d, |p| p[d as usize] as u64) };
        let table = (0..chunk)
            .map(|c| {
                let (mut c, mut rev) = (c, 0u64);
                for _ in 0..k {
                    rev = rev * b + sigma(c % b);
                    c /= b;
                }
                rev as u32
            })
            .collect();
        DigitReverser {
            base: b as u32,
            chunk,
            div: FastDiv::new(chunk),
            table,
            den_limit: u64::MAX / chunk,
            inverse: ((1u128 << 64).div_ceil(u128::from(chunk))) as u64,
        }
    }

    /// The base.
    pub fn base(&self) -> u32 {
        self.base
    }

    /// The digit reversal of `index` as the exact fraction `(rev, den)`, `rev < den`,
    /// `den` a power of the chunk size (not reduced).
    #[inline]
    pub fn reverse(&self, index: u64) -> (u128, u128) {
        match self.reverse_narrow(index) {
            Some((rev, den)) => (rev as u128, den as u128),
            None => self.reverse_wide(index, 0, 1),
        }
    }

    #[cold]
    fn reverse_wide(&self, mut index: u64, mut rev: u128, mut den: u128) -> (u128, u128) {
        while index != 0 {
            let (q, c) = self.div.div_rem(index);
            rev = rev * self.chunk as u128 + self.table[c as usize] as u128;
            den *= self.chunk as u128;
            index = q;
        }
        (rev, den)
    }

    /// The reversal in `u64` arithmetic, `None` when the denominator outgrows it.
    #[inline(always)]
    fn reverse_narrow(&self, mut index: u64) -> Option<(u64, u64)> {
        let (mut rev, mut den) = (0u64, 1u64);
        while index != 0 {
            if den > self.den_limit {
                return None;
            }
            let (q, c) = self.div.div_rem(index);
            rev = rev * self.chunk + self.table[c as usize] as u64;
            den *= self.chunk;
            index = q;
        }
        Some((rev, den))
    }

    /// Fills `out[k * stride]` with the radical inverses of `start + k` — sequential
    /// generation: while the digits above the lowest chunk stay fixed (runs of up to `B`
    /// indices), each value costs one multiply-add and one division, no digit loop.
    pub fn fill_strided<T: Copy>(
        &self,
        start: u64,
        out: &mut [T],
        stride: usize,
        emit: impl Fn((u64, u64)) -> Option<T>,
        slow: impl Fn(u64) -> T,
    ) {
        let count = out.len().div_ceil(stride.max(1));
        let mut k = 0usize;
        let mut index = start;
        while k < count {
            let (high, c0) = self.div.div_rem(index);
            let run = ((self.chunk - c0) as usize).min(count - k);
            // rev(i) = table[c0] · den(high) + rev(high), den(i) = den(high) · B.
            let parts = if high == 0 {
                Some((0, 1))
            } else {
                self.reverse_narrow(high)
            };
            match parts {
                Some((rh, dh)) if dh <= (1u64 << 53) / self.chunk => {
                    let den = dh * self.chunk;
                    for c in 0..run {
                        let rev = self.table[(c0 as usize) + c] as u64 * dh + rh;
                        let i = index + c as u64;
                        out[(k + c) * stride] = emit((rev, den)).unwrap_or_else(|| slow(i));
                    }
                }
                _ => {
                    for c in 0..run {
                        out[(k + c) * stride] = slow(index + c as u64);
                    }
                }
            }
            k += run;
            match index.checked_add(run as u64) {
                Some(i) => index = i,
                None => break,
            }
        }
    }

    /// The reversal of an index below 2^32: every quotient and remainder from one
    /// multiply each, and a denominator below `2^32 · chunk ≤ 2^44`.
    #[inline(always)]
    fn reverse_small(&self, index: u64) -> (u64, u64) {
        debug_assert!(index < 1 << 32);
        let (mut n, mut rev, mut den) = (index, 0u64, 1u64);
        while n != 0 {
            let low = self.inverse.wrapping_mul(n);
            let q = ((u128::from(self.inverse) * u128::from(n)) >> 64) as u64;
            let c = ((u128::from(low) * u128::from(self.chunk)) >> 64) as usize;
            rev = rev * self.chunk + u64::from(self.table[c]);
            den *= self.chunk;
            n = q;
        }
        (rev, den)
    }

    /// The radical inverse of `index`, correctly rounded to `f64`, in `[0,1)`.
    #[inline]
    pub fn to_f64(&self, index: u64) -> f64 {
        if index < 1 << 32 {
            // Both below 2^53, so exact as signed integers (one conversion instruction
            // each); IEEE division rounds the exact quotient, and (den − 1)/den stays
            // below one.
            let (rev, den) = self.reverse_small(index);
            return rev as i64 as f64 / den as i64 as f64;
        }
        match self.reverse_narrow(index) {
            // Both operands exact in f64: IEEE division rounds the exact quotient, and
            // (den − 1)/den ≤ 1 − 2^-53 stays below one.
            Some((rev, den)) if den <= 1 << 53 => rev as i64 as f64 / den as i64 as f64,
            _ => ratio_to_f64(self.reverse(index)),
        }
    }

    /// The radical inverse of `index`, correctly rounded to `f32`, in `[0,1)`.
    #[inline]
    pub fn to_f32(&self, index: u64) -> f32 {
        let narrow = if index < 1 << 32 {
            Some(self.reverse_small(index))
        } else {
            self.reverse_narrow(index)
        };
        if let Some((rev, den)) = narrow
            && den <= 1 << 53
        {
            let q = rev as i64 as f64 / den as i64 as f64;
            if !on_f32_midpoint(q) {
                return (q as f32).min(ONE_MINUS_EPSILON_F32);
            }
        }
        ratio_to_f32(self.reverse(index))
    }
}

const TWO_POW_53: u128 = 1 << 53;

/// `rev/den` correctly rounded to `f64` (IEEE division is exact-then-rounded when both
/// operands are exactly representable).
#[inline(always)]
pub(crate) fn ratio_to_f64((rev, den): (u128, u128)) -> f64 {
    if den <= TWO_POW_53 {
        // (den - 1)/den ≤ 1 − 2^-53 rounds below one here.
        rev as f64 / den as f64
    } else {
        round_ratio(rev, den, 53)
    }
}

/// `rev/den` correctly rounded to `f32`, kept below one.
#[inline(always)]
pub(crate) fn ratio_to_f32((rev, den): (u128, u128)) -> f32 {
    if den <= TWO_POW_53 {
        let q = rev as f64 / den as f64;
        if !on_f32_midpoint(q) {
            let v = q as f32;
            return if v < 1.0 { v } else { ONE_MINUS_EPSILON_F32 };
        }
    }
    round_ratio(rev, den, 24) as f32
}
