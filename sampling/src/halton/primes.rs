//! The prime table behind Halton's bases, and primality checks for user bases.

include!(concat!(env!("OUT_DIR"), "/primes.rs"));

/// The `n`-th prime, from zero: `nth_prime(0) == Some(2)`; `None` past the table.
///
/// ```
/// use sampling::halton::primes::nth_prime;
/// assert_eq!(nth_prime(0), Some(2));
/// assert_eq!(nth_prime(999), Some(7919));
/// assert_eq!(nth_prime(10_000), None);
/// ```
pub fn nth_prime(n: usize) -> Option<u32> {
    PRIMES.get(n).copied()
}

/// Whether `n` is prime (deterministic trial division; bases are small).
///
/// ```
/// use sampling::halton::primes::is_prime;
/// assert!(is_prime(7919));
/// assert!(!is_prime(1) && !is_prime(91));
/// ```
pub fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    if n.is_multiple_of(2) {
        return n == 2;
    }
    let mut d = 3u64;
    while d.saturating_mul(d) <= n {
        if n.is_multiple_of(d) {
            return false;
        }
        d += 2;
    }
    true
}

/// Largest radical-inverse base (exclusive): the exact kernels need `b^n < 2^87` for every
/// `u64` index.
pub const MAX_BASE: u64 = 1 << 23;

/// Validates a radical-inverse base: a prime below [`MAX_BASE`].
///
/// ```
/// use sampling::{Error, halton::primes::check_base};
/// assert_eq!(check_base(7), Ok(7));
/// assert_eq!(check_base(9), Err(Error::NotPrime(9)));
/// assert!(check_base(16_777_259).is_err()); // prime, but too large
/// ```
pub fn check_base(base: u64) -> crate::Result<u32> {
    if !is_prime(base) {
        return Err(crate::Error::NotPrime(base));
    }
    if base >= MAX_BASE {
        return Err(crate::Error::InvalidParameter(format!(
            "base {base} is too large (at most 2^23)"
        )));
    }
    Ok(base as u32)
}
