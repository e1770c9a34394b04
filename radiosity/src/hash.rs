//! Hashed randomness for the gather and the probes: a well-mixed 64-bit hash of a few words
//! (chained splitmix64 finalisers) and its conversion to a point of the unit square. Every
//! decision that must be reproducible per pixel and pass, independent of thread scheduling,
//! draws from here.

use glam::Vec2;

/// A well-mixed 64-bit hash of three words (splitmix64 finaliser chained).
pub(crate) fn hash3(a: u64, b: u64, c: u64) -> u64 {
    sampling::scramble::splitmix64(
        sampling::scramble::splitmix64(sampling::scramble::splitmix64(a) ^ b) ^ c,
    )
}

/// A point of `[0, 1)²` from a hash: the top 24 bits for `x`, bits 16..40 for `y` (24 bits
/// each, so both are exact f32 multiples of `2⁻²⁴` below 1).
#[inline]
pub(crate) fn unit2(h: u64) -> Vec2 {
    const SCALE: f32 = 1.0 / (1u64 << 24) as f32;
    Vec2::new(
        (h >> 40) as f32 * SCALE,
        ((h >> 16) & 0xff_ffff) as f32 * SCALE,
    )
}

/// The point of `[0, 1)²` for the ray of recursion level `level` of the decision keyed by
/// `key` (seed, pixel, pass) and `salt` (which kind of ray).
#[inline]
pub(crate) fn keyed_unit2(key: [u64; 3], level: u32, salt: u64) -> Vec2 {
    unit2(hash3(key[0] ^ salt, key[1], key[2] * 8 + u64::from(level)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit2_stays_inside_the_half_open_square() {
        for h in [0, 1, u64::MAX, u64::MAX - 1, 1 << 63, 0xffff_ff00_0000_0000] {
            let u = unit2(h);
            assert!(
                (0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y),
                "{h:#x}: {u}"
            );
        }
        // All bits set: the largest value, 1 − 2⁻²⁴, in both coordinates.
        assert_eq!(
            unit2(u64::MAX),
            Vec2::splat(1.0 - 1.0 / (1u64 << 24) as f32)
        );
        // Division by 2²⁴ and multiplication by its reciprocal are the same (a power of two).
        let h = hash3(1, 2, 3);
        assert_eq!(unit2(h).x, (h >> 40) as f32 / (1u64 << 24) as f32);
    }
}
