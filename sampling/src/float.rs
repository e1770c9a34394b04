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
    // x86 converts u64 → f64 without a branch but u64 → f32 with one that random bits
    // mispredict half the time; going through f64 is correct unless the f64 lands exactly
    // on an f32 rounding midpoint (double rounding), which the cold path settles exactly.
    let d = x as f64;
    let v = if on_f32_midpoint(d) {
        f32_from_midpoint(x, d)
    } else {
        d as f32
    };
    (v * (TWO_POW_M64 as f32)).min(ONE_MINUS_EPSILON_F32)
}

/// `x` correctly rounded to `f32` when its `f64` rounding `d` is an `f32` midpoint.
#[cold]
#[inline(never)]
fn f32_from_midpoint(x: u64, d: f64) -> f32 {
    let even = d as f32; // ties-to-even: right when x is exactly the midpoint
    let other = if (even as f64) > d {
        even.next_down()
    } else {
        even.next_up()
    };
    let (lo, hi) = if (even as f64) > d {
        (other, even)
    } else {
        (even, other)
    };
    // d is an integer-valued f64 below 2^64 here (a power of two is never a midpoint).
    let mid = d as u64;
    if x > mid {
        hi
    } else if x < mid {
        lo
    } else {
        even
    }
}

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
