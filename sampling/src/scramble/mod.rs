//! Randomisation primitives shared by the sequences: seed mixing, digit permutations
//! (Faure's deterministic ones, uniform random ones, hashed ones), nested (Owen)
//! binary scrambling by hashing, and random linear (Matoušek) scrambling matrices.

pub(crate) mod nested;

use rand::SeedableRng;
use rand::rngs::SmallRng;
use rand::seq::SliceRandom;

/// SplitMix64 finaliser: a bijective, well-mixing 64-bit hash.
///
/// ```
/// use sampling::scramble::splitmix64;
/// assert_ne!(splitmix64(1), splitmix64(2));
/// ```
#[inline(always)]
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// Derives an independent 64-bit seed for `(seed, stream)`, e.g. one per dimension.
///
/// ```
/// use sampling::scramble::derive_seed;
/// assert_ne!(derive_seed(7, 0), derive_seed(7, 1));
/// ```
#[inline(always)]
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03))
}

/// Faure's permutation σ_b of `0..b` (Faure 1992): σ_2 = (0, 1); for even b, the
/// doubled σ_{b/2} followed by the doubled-plus-one; for odd b, σ_{b−1} with the middle
/// value (b−1)/2 inserted in the middle. σ_b(0) = 0.
///
/// ```
/// use sampling::scramble::faure_permutation;
/// assert_eq!(faure_permutation(5), [0, 3, 2, 1, 4]);
/// assert_eq!(faure_permutation(7), [0, 2, 5, 3, 1, 4, 6]);
/// ```
pub fn faure_permutation(b: u32) -> Vec<u32> {
    match b {
        0 | 1 => vec![0],
        2 => vec![0, 1],
        _ if b.is_multiple_of(2) => {
            let half = faure_permutation(b / 2);
            half.iter()
                .map(|&s| 2 * s)
                .chain(half.iter().map(|&s| 2 * s + 1))
                .collect()
        }
        _ => {
            let c = (b - 1) / 2;
            let prev = faure_permutation(b - 1);
            let lift = |s: u32| if s >= c { s + 1 } else { s };
            let mut out: Vec<u32> = prev[..c as usize].iter().map(|&s| lift(s)).collect();
            out.push(c);
            out.extend(prev[c as usize..].iter().map(|&s| lift(s)));
            out
        }
    }
}

/// A uniformly random permutation of `0..b` drawn from `rng` (Fisher–Yates).
pub fn random_permutation(b: u32, rng: &mut SmallRng) -> Vec<u32> {
    let mut p: Vec<u32> = (0..b).collect();
    p.shuffle(rng);
    p
}

/// A seeded generator for the permutations of one dimension.
pub fn permutation_rng(seed: u64, dim: u64) -> SmallRng {
    SmallRng::seed_from_u64(derive_seed(seed, dim))
}

/// Image of digit `d` under a pseudo-random permutation of `0..b` chosen by `hash`:
/// a bijection on `k = ⌈log2 b⌉` bits walked until it lands in `0..b` (cycle walking),
/// followed by a rotation by `hash`-chosen `r` mod b, which makes every digit's image
/// exactly uniform over the choice of `r` — the property unbiasedness needs.
///
/// ```
/// use sampling::scramble::hashed_permutation;
/// let mut seen: Vec<u32> = (0..7).map(|d| hashed_permutation(d, 7, 12345)).collect();
/// seen.sort();
/// assert_eq!(seen, [0, 1, 2, 3, 4, 5, 6]);
/// ```
#[inline]
pub fn hashed_permutation(d: u32, b: u32, hash: u64) -> u32 {
    if b <= 1 {
        return 0;
    }
    let bits = 32 - (b - 1).leading_zeros();
    let mask = if bits >= 32 {
        u32::MAX
    } else {
        (1u32 << bits) - 1
    };
    let h0 = hash as u32;
    let h1 = (hash >> 32) as u32;
    let half = bits.div_ceil(2);
    let mut x = d;
    loop {
        // Each step is a bijection of the k-bit values.
        x ^= h0 & mask;
        x = x.wrapping_mul(h1 | 1) & mask;
        x ^= x >> half;
        x = x.wrapping_mul(0x2c1b_3c6d | 1) & mask;
        x = x.wrapping_add(h0 >> 11) & mask;
        x ^= x >> half;
        if x < b {
            break;
        }
    }
    let r = ((hash >> 17) % b as u64) as u32;
    let y = x + r;
    if y >= b { y - b } else { y }
}

/// Nested uniform (Owen) scrambling of a 64-bit binary fraction by hashing, in the
/// style of Laine–Karras and Burley: the fraction's bits are reversed so that its
/// leading digit becomes the lowest bit, then only operations whose output bit `k`
/// is input bit `k` XOR a function of the lower bits (addition, multiplication by an
/// odd constant, XOR with a multiple by an even constant) are applied — so each digit
/// is flipped by a function of the seed and the digits before it, which is exactly
/// the structure of a nested scrambling, and the map is a bijection. The first
/// [`OWEN_TREE_DIGITS`] digits are scrambled exactly instead (see
/// [`owen_scramble_reversed`]).
///
/// ```
/// use sampling::scramble::owen_scramble;
/// // The leading bit is flipped or not, independently of the rest: elementary
/// // intervals map to elementary intervals.
/// let a = owen_scramble(0x0000_0000_0000_0000, 99) >> 63;
/// let b = owen_scramble(0x7fff_ffff_ffff_ffff, 99) >> 63;
/// assert_eq!(a, b);
/// ```
#[inline(always)]
pub fn owen_scramble(x: u64, seed: u64) -> u64 {
    owen_scramble_reversed(x.reverse_bits(), seed).reverse_bits()
}

/// Leading digits that [`owen_scramble_reversed`] scrambles with an explicit tree of
/// independent flips: the `2^6 − 1 = 63` flips of digits 1…6 (one per prefix) are the
/// bits of one 64-bit hash of the seed.
pub const OWEN_TREE_DIGITS: u32 = 6;

/// The core of [`owen_scramble`] on an already bit-reversed fraction (leading digit in
/// bit 0); returns the scrambled fraction, still reversed.
///
/// A hash of this kind cannot make the flips of the lowest bits independent fair coins
/// per prefix: there only a few seed bits reach a digit, and across 4096 seeds the flips
/// of digit 4 for prefixes that differ in digit 2 agreed far from half the time (z ≈ 15
/// with one hash round, 5 with two). Owen's variance needs exactly that pairwise
/// independence, and the leading digits matter most, so digit `k < 6` is flipped by bit
/// `2^k − 1 + prefix` of a 64-bit hash of the seed: a nested uniform scrambling there.
/// The hash's multiplier is mixed from the seed: `(seed >> 1) | 1` put seed bit k at
/// multiplier bit k−1, where (times input bit 1) it cancels the seed bit k that the
/// addition puts into digit k for half of all inputs, and biased every digit's flip over
/// seeds (z ≈ 8 at 1024 seeds).
#[inline(always)]
pub fn owen_scramble_reversed(v: u64, seed: u64) -> u64 {
    let tree = splitmix64(seed ^ 0x7ee);
    let mut flips = 0u64;
    for k in 0..OWEN_TREE_DIGITS {
        let prefix = v & ((1 << k) - 1);
        flips |= ((tree >> ((1 << k) - 1 + prefix)) & 1) << k;
    }
    owen_combine(v, owen_hash(v, seed, owen_multiplier(seed)), flips)
}

/// The odd multiplier of [`owen_hash`], mixed from the seed.
#[inline(always)]
fn owen_multiplier(seed: u64) -> u64 {
    seed.wrapping_mul(0xd1b5_4a32_d192_ed03).rotate_left(32) | 1
}

/// The Laine–Karras-style nested hash of the reversed fraction `v`.
#[inline(always)]
fn owen_hash(v: u64, seed: u64, m: u64) -> u64 {
    let mut h = v.wrapping_add(seed);
    h ^= h.wrapping_mul(HASH_MUL[0]);
    h = h.wrapping_mul(m);
    h ^= h.wrapping_mul(HASH_MUL[1]);
    h ^= h.wrapping_mul(HASH_MUL[2]);
    h
}

/// The fixed multipliers of [`owen_hash`].
const HASH_MUL: [u64; 3] = [
    0x6c50_b47c_d1e2_8a3e,
    0xb82f_1e52_9c4a_07d6,
    0xc7af_e638_21f3_95ba,
];

/// The low 32 bits of [`owen_hash`] in 32-bit arithmetic: wrapping addition,
/// multiplication and XOR make each low bit of the result depend only on the operands'
/// low bits, so truncating the operands gives the same low word. The low word of the
/// reversed fraction is its 32 leading digits, which a 32-bit kernel (or a SIMD lane) can
/// scramble exactly.
#[inline(always)]
pub(crate) fn owen_hash_low32(v: u32, seed: u32, m: u32) -> u32 {
    let mut h = v.wrapping_add(seed);
    h ^= h.wrapping_mul(HASH_MUL[0] as u32);
    h = h.wrapping_mul(m);
    h ^= h.wrapping_mul(HASH_MUL[1] as u32);
    h ^= h.wrapping_mul(HASH_MUL[2] as u32);
    h
}

/// The hash's digits past the tree, the tree's flips on the first [`OWEN_TREE_DIGITS`].
#[inline(always)]
fn owen_combine(v: u64, h: u64, flips: u64) -> u64 {
    let low = (1u64 << OWEN_TREE_DIGITS) - 1;
    (h & !low) | ((v ^ flips) & low)
}

/// [`owen_scramble_reversed`] with its per-seed work done once: the hash multiplier, and
/// the flips of the tree digits tabulated by their prefix (the flip of digit `k` depends
/// only on digits `< k`, so the six low bits of the reversed fraction select all six).
/// Same output as [`owen_scramble_reversed`]; for scrambling many coordinates under one seed.
///
/// ```
/// use sampling::scramble::{OwenKey, owen_scramble_reversed};
/// let key = OwenKey::new(42);
/// for v in [0u64, 1, 0xdead_beef, u64::MAX] {
///     assert_eq!(key.scramble_reversed(v), owen_scramble_reversed(v, 42));
/// }
/// ```
#[derive(Clone, Debug)]
pub struct OwenKey {
    seed: u64,
    mul: u64,
    flips: [u8; 1 << OWEN_TREE_DIGITS],
}

impl OwenKey {
    /// The key of `seed`.
    pub fn new(seed: u64) -> Self {
        let tree = splitmix64(seed ^ 0x7ee);
        let mut flips = [0u8; 1 << OWEN_TREE_DIGITS];
        for (low, f) in flips.iter_mut().enumerate() {
            let v = low as u64;
            for k in 0..OWEN_TREE_DIGITS {
                let prefix = v & ((1 << k) - 1);
                *f |= (((tree >> ((1 << k) - 1 + prefix)) & 1) << k) as u8;
            }
        }
        OwenKey {
            seed,
            mul: owen_multiplier(seed),
            flips,
        }
    }

    /// The low words of the seed and the multiplier, and the tree's flips, for the 32-bit
    /// form of [`OwenKey::scramble_reversed`] (see [`owen_hash_low32`]).
    pub(crate) fn low32(&self) -> (u32, u32, [u8; 1 << OWEN_TREE_DIGITS]) {
        (self.seed as u32, self.mul as u32, self.flips)
    }

    /// The low 32 bits of [`OwenKey::scramble_reversed`]`(v)` for any `v` with low word `v`.
    #[cfg(test)]
    pub(crate) fn scramble_reversed_low32(seed: u32, mul: u32, flips: &[u8; 64], v: u32) -> u32 {
        let low = (1u32 << OWEN_TREE_DIGITS) - 1;
        let h = owen_hash_low32(v, seed, mul);
        (h & !low) | ((v ^ u32::from(flips[(v & low) as usize])) & low)
    }

    /// [`owen_scramble_reversed`]`(v, seed)`.
    #[inline(always)]
    pub fn scramble_reversed(&self, v: u64) -> u64 {
        let low = (1u64 << OWEN_TREE_DIGITS) - 1;
        let flips = u64::from(self.flips[(v & low) as usize]);
        owen_combine(v, owen_hash(v, self.seed, self.mul), flips)
    }
}

/// A random lower-triangular binary matrix with unit diagonal for Matoušek's random
/// linear scrambling, as 64 row masks: row `p` (output digit `p`, most significant
/// first) has bit `63 − p` set and random bits among the more significant positions.
pub fn lms_rows(seed: u64) -> [u64; 64] {
    let mut rows = [0u64; 64];
    for (p, row) in rows.iter_mut().enumerate() {
        let diag = 1u64 << (63 - p);
        let above = if p == 0 { 0 } else { !((1u64 << (64 - p)) - 1) };
        *row = diag | (derive_seed(seed, p as u64) & above);
    }
    rows
}

/// Applies the matrix of [`lms_rows`] to a 64-bit digit vector (most significant digit first).
///
/// ```
/// use sampling::scramble::{lms_rows, apply_lms};
/// let rows = lms_rows(5);
/// // The leading digit is kept (the diagonal is one and nothing lies above row 0).
/// assert_eq!(apply_lms(&rows, 1 << 63) >> 63, 1);
/// ```
pub fn apply_lms(rows: &[u64; 64], v: u64) -> u64 {
    rows.iter().enumerate().fold(0u64, |acc, (p, &row)| {
        acc | (((row & v).count_ones() as u64 & 1) << (63 - p))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owen_key_scrambles_like_the_direct_form() {
        for seed in [0u64, 1, 7, 0x5eed, u64::MAX] {
            let key = OwenKey::new(seed);
            let mut v = seed;
            for _ in 0..10_000 {
                v = splitmix64(v);
                // also the short (small-index) values, whose tree digits vary most
                for x in [v, v & 0xffff, v & 63] {
                    assert_eq!(key.scramble_reversed(x), owen_scramble_reversed(x, seed));
                }
            }
        }
    }
}
