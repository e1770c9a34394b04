//! Conversions from exact fixed-point and rational values to floats that stay in `[0,1)`.
//!
//! A correctly rounded value may be `1.0` (e.g. `1 − 3^-40` in `f64`); the sampling
//! contract is a half-open cube, so such values become the largest float below one.

/// The largest `f64` below one, `1 − 2^-53`.
pub const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;
/// The largest `f32` below one, `1 − 2^-24`.
pub const ONE_MINUS_EPSILON_F32: f32 = 1.0 - f32::EPSILON / 2.0;

const TWO_POW_M64: f64 = 1.0 / 18_446_744_073_709_551_616.0;

/// The 64-bit binary fraction `x / 2^64`, correctly rounded to `f64` and kept below one.
///
/// ```
/// use sampling::float::{fixed_to_f64, ONE_MINUS_EPSILON};
/// assert_eq!(fixed_to_f64(1 << 63), 0.5);
/// assert_eq!(fixed_to_f64(u64::MAX), ONE_MINUS_EPSILON);
/// ```
#[inline(always)]
pub fn fixed_to_f64(x: u64) -> f64 {
    // `as` rounds to nearest, ties to even; the power-of-two scale is exact.
    ((x as f64) * TWO_POW_M64).min(ONE_MINUS_EPSILON)
}

/// The 64-bit binary fraction `x / 2^64`, correctly rounded to `f32` and kept below one.
///
/// ```
/// use sampling::float::{fixed_to_f32, ONE_MINUS_EPSILON_F32};
/// assert_eq!(fixed_to_f32(3 << 62), 0.75);
/// assert_eq!(fixed_to_f32(u64::MAX - 1), ONE_MINUS_EPSILON_F32);
/// ```
#[inline(always)]
pub fn fixed_to_f32(x: u64) -> f32 {
    // Branch-free, so that fills vectorise: a value below 2^52 is exact in `f64`; a larger
    // one keeps its top 52 bits with the 12 dropped ones folded into the lowest (a sticky
    // bit). That bit lies below the `f32` rounding position (the leading bit is at 52 or
    // above, so 24 kept bits plus the rounding bit end at bit 16 or above of `x`, bit 4
    // or above of the shortened value), so the one rounding `f64 → f32` sees the same
    // kept bits, rounding bit and sticky as `x` and rounds it correctly.
    // Masks and integer arithmetic rather than `if`, which the compiler turns into a branch.
    let big = u64::from(x >> 52 != 0);
    let keep_low = big.wrapping_sub(1); // all ones when x < 2^52
    let sticky = u64::from(x & 0xfff != 0);
    let a = (((x >> 12) | sticky) & !keep_low) | (x & keep_low);
    // a < 2^52: its f64 is the bit pattern of 2^52 + a minus 2^52, exactly.
    let f = f64::from_bits(a | TWO_POW_52_BITS) - TWO_POW_52;
    // 2^-64, or 2^-52 (twelve more in the exponent field) for the shortened value.
    let scale = f64::from_bits(TWO_POW_M64.to_bits() + ((big * 12) << 52));
    ((f * scale) as f32).min(ONE_MINUS_EPSILON_F32)
}

const TWO_POW_52: f64 = 4_503_599_627_370_496.0;
const TWO_POW_52_BITS: u64 = 0x4330_0000_0000_0000;

/// `num / den` (with `num < den`) correctly rounded to a float with `mantissa` significant
/// bits (53 for `f64`, 24 for `f32`), as an `f64`, by exact integer arithmetic.
///
/// Values that would round to one are returned as the largest such float below one.
/// Needs `den < 2^87` (radical inverses of `u64` indices in bases below 2^23 satisfy it).
///
/// ```
/// use sampling::float::round_ratio;
/// assert_eq!(round_ratio(1, 3, 53), 1.0 / 3.0);
/// assert_eq!(round_ratio(1, 3, 24), (1.0f32 / 3.0) as f64);
/// ```
pub fn round_ratio(num: u128, den: u128, mantissa: u32) -> f64 {
    debug_assert!(num < den && den < (1u128 << 87));
    if num == 0 {
        return 0.0;
    }
    // Normalise so that r/den lies in [1, 2): v = (r/den) * 2^-t.
    let mut t = (128 - den.leading_zeros()) - (128 - num.leading_zeros());
    let mut r = num << t;
    if r < den {
        r <<= 1;
        t += 1;
    }
    // 81 quotient bits in two exact steps (r < 2^88, so the shifts cannot overflow).
    let q1 = (r << 40) / den;
    let r1 = (r << 40) % den;
    let q2 = (r1 << 40) / den;
    let sticky = !(r1 << 40).is_multiple_of(den);
    let full = (q1 << 40) | q2; // in [2^80, 2^81)
    let drop = 81 - mantissa;
    let mut m = full >> drop;
    let rem = full & ((1u128 << drop) - 1);
    let half = 1u128 << (drop - 1);
    if rem > half || (rem == half && (sticky || m & 1 == 1)) {
        m += 1;
    }
    if m == 1u128 << mantissa {
        m >>= 1;
        t -= 1;
    }
    if t == 0 {
        // The value rounded up to one: return the predecessor of one.
        return 1.0 - pow2(-(mantissa as i32));
    }
    (m as f64) * pow2(-((mantissa - 1 + t) as i32))
}

/// `2^k` exactly, for normal results (`-1022 <= k <= 1023`).
#[inline]
pub(crate) fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// The `f64` quotient `q` of two exact integers rounded again to `f32` is the correctly
/// rounded `f32` unless `q` sits exactly on an `f32` rounding midpoint (double rounding);
/// this tells when the slow exact path is needed.
#[inline(always)]
pub(crate) fn on_f32_midpoint(q: f64) -> bool {
    // Below 2^-126 f32 is subnormal; radical inverses never get that small.
    q.to_bits() & ((1u64 << 29) - 1) == 1u64 << 28
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x / 2^64` rounded to `f32` by exact integer arithmetic.
    fn exact_f32(x: u64) -> f32 {
        if x == 0 {
            return 0.0;
        }
        round_ratio(u128::from(x), 1u128 << 64, 24) as f32
    }

    #[test]
    fn fixed_to_f32_rounds_like_exact_arithmetic() {
        let mut s = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        for _ in 0..200_000 {
            let r = next();
            // every magnitude, and the f32 midpoints (kept bits, a one, then zeros or a
            // single low bit) where a double rounding through f64 would go wrong
            let x = r >> (r % 64);
            let lead = 63 - (x | 1).leading_zeros();
            let mid = if lead >= 25 {
                (x >> (lead - 24) << (lead - 24)) | (1 << (lead - 25))
            } else {
                x
            };
            for v in [
                x,
                mid,
                mid.wrapping_add(1),
                mid.wrapping_sub(1),
                mid | 1 << 11,
                mid | 1 << 12,
            ] {
                assert_eq!(fixed_to_f32(v), exact_f32(v), "{v:#x}");
            }
        }
        for v in [
            0,
            1,
            (1 << 52) - 1,
            1 << 52,
            (1 << 52) + 1,
            u64::MAX,
            u64::MAX - 1,
        ] {
            assert_eq!(fixed_to_f32(v), exact_f32(v), "{v:#x}");
        }
    }
}

/// A number as a message shows it: the shortest text that reads back as the same `f64`, in
/// exponent form outside `[1e-4, 1e16)` so that `1e300` is `1e300` and not 301 digits.
///
/// ```
/// use sampling::float::Shown;
/// assert_eq!(Shown(1e300).to_string(), "1e300");
/// assert_eq!(Shown(2.5e-8).to_string(), "2.5e-8");
/// assert_eq!(Shown(0.125).to_string(), "0.125");
/// assert_eq!(Shown(1e15).to_string(), "1000000000000000");
/// assert_eq!(Shown(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown(pub f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || a == 0.0 || (1e-4..1e16).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}
