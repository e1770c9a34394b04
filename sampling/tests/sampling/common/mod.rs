//! Shared helpers of the sequence tests: exact rational checks and net counting.
#![allow(dead_code)]

use num_bigint::BigInt;
use num_traits::{One, Zero};

/// Whether `x` is the correctly rounded (ties-to-even) value of `num/den` with
/// `mantissa` significant bits — or, when that rounding is 1, the largest float below 1.
/// Checked with exact integer arithmetic, independently of the crate's rounding code.
pub fn is_correctly_rounded(x: f64, num: u128, den: u128, mantissa: u32) -> bool {
    assert!(num < den);
    if !(0.0..1.0).contains(&x) {
        return false;
    }
    if num == 0 {
        return x == 0.0;
    }
    let (num, den) = (BigInt::from(num), BigInt::from(den));
    // Exponent e with 2^(e-1) <= num/den < 2^e, e <= 0.
    let mut e: i32 = 0;
    // v < 2^(e-1)  <=>  num * 2^(1-e) < den
    while &num * pow2(1 - e) < den {
        e -= 1;
    }
    // ulp = 2^(e - mantissa); candidates are k * ulp.
    let s = mantissa as i32 - e; // x = k / 2^s
    let scaled = x * 2f64.powi(s);
    if scaled.fract() != 0.0 {
        return false;
    }
    let k = BigInt::from(scaled as u128);
    // |num/den - k/2^s| <= 1/2^(s+1)  <=>  |2 num 2^s - 2 k den| <= den
    let lhs = BigInt::from(2) * &num * pow2(s) - BigInt::from(2) * &k * &den;
    let abs = if lhs < BigInt::zero() {
        -lhs.clone()
    } else {
        lhs.clone()
    };
    let one_minus = 1.0 - 2f64.powi(-(mantissa as i32));
    if abs < den {
        true
    } else if abs == den {
        // A tie cannot happen for odd denominators, but check ties-to-even anyway.
        &k % BigInt::from(2) == BigInt::zero()
    } else {
        // Rounding would give 1.0; then the predecessor of one is the contract.
        x == one_minus && num_close_to_one(&num, &den, mantissa)
    }
}

fn num_close_to_one(num: &BigInt, den: &BigInt, mantissa: u32) -> bool {
    // num/den >= 1 - 2^-(mantissa+1)  <=>  2^(m+1) num >= (2^(m+1) - 1) den
    let p = pow2(mantissa as i32 + 1);
    &p * num >= (&p - BigInt::one()) * den
}

fn pow2(k: i32) -> BigInt {
    assert!(k >= 0);
    BigInt::one() << (k as usize)
}

/// For `points` in [0,1)^2, whether every elementary box 2^-a × 2^-(m-t-a), a = 0..=m-t,
/// holds exactly 2^t points (the first 2^m points form a (t, m, 2)-net in base 2).
pub fn is_net_2d(points: &[(f64, f64)], m: u32, t: u32) -> bool {
    assert_eq!(points.len(), 1 << m);
    let k = m - t;
    for a in 0..=k {
        let b = k - a;
        let mut counts = vec![0u32; 1 << k];
        for &(x, y) in points {
            let i = (x * (1u64 << a) as f64) as usize;
            let j = (y * (1u64 << b) as f64) as usize;
            counts[(i << b) | j] += 1;
        }
        if counts.iter().any(|&c| c != 1 << t) {
            return false;
        }
    }
    true
}

/// The smallest t for which the first 2^m points form a (t, m, 2)-net.
pub fn t_value_2d(points: &[(f64, f64)], m: u32) -> u32 {
    (0..=m).find(|&t| is_net_2d(points, m, t)).unwrap_or(m)
}
