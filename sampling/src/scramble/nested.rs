//! Nested uniform (Owen) scrambling of radical inverses in a small prime base, a chunk of
//! digits per table lookup.
//!
//! Owen's scrambling (Owen 1995) permutes digit `m` of a radical inverse by a uniformly
//! random permutation chosen by the digits before it. Here the digits are taken `k` at a
//! time — a chunk of `B = b^k ≤ 256` values — and each chunk is mapped by a *nested chunk
//! scramble*: a table of `B` entries built from an explicit tree of independent uniform
//! random permutations of the digits, one per prefix inside the chunk (`(B − 1)/(b − 1)` of
//! them), so that inside a chunk the map is exactly Owen's. Which table a chunk uses is
//! picked from a per-dimension pool of [`POOL`] such tables by a hash of the chunks before
//! it, as hash-based Owen scrambling does per digit (Laine & Karras 2011; Burley 2020):
//! every digit's permutation still depends only on the seed and the digits before it, so
//! the whole map is a nested scrambling; every chunk's table is a uniformly random nested
//! scramble; tables of two different prefixes coincide with probability `1/POOL`.
//!
//! Digits are produced down to `2^-64`, the index's infinite tail of zero digits included
//! (their images are random digits too), and summed in 64-bit fixed point with an error of
//! a few units of `2^-64`.

use crate::halton::digits::FastDiv;
use crate::scramble::{permutation_rng, random_permutation};

/// Largest chunk of digits scrambled by one lookup (table entries are bytes).
pub(crate) const CHUNK_LIMIT: u64 = 256;
/// log2 of the pool size.
const POOL_BITS: u32 = 5;
/// Nested chunk tables per dimension.
pub(crate) const POOL: usize = 1 << POOL_BITS;
/// Odd multiplier of the prefix hash (the golden-ratio constant of SplitMix64).
const MIX: u64 = 0x9e37_79b9_7f4a_7c15;

/// The nested scrambling of one dimension (prime base `b ≥ 3`, `b ≤ CHUNK_LIMIT`).
#[derive(Clone, Debug)]
pub(crate) struct NestedChunks {
    div: FastDiv,
    chunk: usize,
    seed: u64,
    /// `tables[p * chunk + c]`: the scrambled digits of chunk value `c` under pool table
    /// `p`, reversed (first digit most significant), i.e. `B` times the chunk's fraction.
    tables: Vec<u8>,
    /// `zero[p] = tables[p * chunk]`: the image of an all-zero chunk (the index's tail).
    zero: [u8; POOL],
    /// Per chunk position `j`: `(w, s)` with `w = ⌊2^(64+s) / B^(j+1)⌋`, so that
    /// `(v·w) >> s` is `⌊2^64 · v / B^(j+1)⌋` to within one unit.
    weights: Vec<(u64, u32)>,
}

impl NestedChunks {
    /// The scrambling of base `base` (an odd prime at most [`CHUNK_LIMIT`]) for dimension
    /// `dim` under `seed`.
    pub(crate) fn new(base: u32, seed: u64, dim: u64) -> Self {
        let b = u64::from(base);
        debug_assert!((3..=CHUNK_LIMIT).contains(&b));
        let (mut chunk, mut k) = (b, 1u32);
        while chunk * b <= CHUNK_LIMIT {
            chunk *= b;
            k += 1;
        }
        let mut rng = permutation_rng(seed, dim);
        let mut tables = Vec::with_capacity(POOL * chunk as usize);
        let pow = |t: u32| b.pow(t);
        for _ in 0..POOL {
            // One uniform permutation per (level t, prefix of t digits).
            let tree: Vec<Vec<Vec<u32>>> = (0..k)
                .map(|t| {
                    (0..pow(t))
                        .map(|_| random_permutation(base, &mut rng))
                        .collect()
                })
                .collect();
            for c in 0..chunk {
                let mut out = 0u64;
                for (t, level) in tree.iter().enumerate() {
                    let t = t as u32;
                    let digit = (c / pow(t)) % b;
                    let prefix = c % pow(t);
                    out += u64::from(level[prefix as usize][digit as usize]) * pow(k - 1 - t);
                }
                tables.push(out as u8);
            }
        }
        let mut zero = [0u8; POOL];
        for (p, z) in zero.iter_mut().enumerate() {
            *z = tables[p * chunk as usize];
        }
        // Enough positions for every u64 index and for 2^-64 resolution.
        let mut weights = Vec::new();
        let mut den = 1u128;
        while den < 1u128 << 64 {
            den *= u128::from(chunk);
            let s = (127 - den.leading_zeros()).min(63);
            weights.push((((1u128 << (64 + s)) / den) as u64, s));
        }
        NestedChunks {
            div: FastDiv::new(chunk),
            chunk: chunk as usize,
            seed,
            tables,
            zero,
            weights,
        }
    }

    /// The scrambled radical inverse of `index` as a 64-bit binary fraction.
    #[inline]
    pub(crate) fn fixed(&self, mut index: u64) -> u64 {
        let mut h = self.seed;
        let mut acc = 0u64;
        let mut positions = self.weights.iter();
        // The index's digits: chunk c at position j, the pool table chosen by the hash of
        // the chunks before it.
        while index != 0 {
            let Some(&(w, s)) = positions.next() else {
                break;
            };
            let (q, c) = self.div.div_rem(index);
            let p = (h >> (64 - POOL_BITS)) as usize;
            let v = self.tables[p * self.chunk + c as usize];
            acc += ((u128::from(v) * u128::from(w)) >> s) as u64;
            h = next_hash(h, c);
            index = q;
        }
        // The tail of zero chunks: the same recurrence with c = 0.
        for &(w, s) in positions {
            let v = self.zero[(h >> (64 - POOL_BITS)) as usize];
            acc += ((u128::from(v) * u128::from(w)) >> s) as u64;
            h = next_hash(h, 0);
        }
        acc
    }
}

/// The prefix hash after one more chunk `c`: a multiply (whose high bits, the ones that
/// pick the table, depend on every bit of `h` and `c`) after folding the high half down.
#[inline(always)]
fn next_hash(h: u64, c: u64) -> u64 {
    (h ^ (h >> 32) ^ c).wrapping_mul(MIX)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pool table is a nested scramble of the chunk's digits: a bijection of the
    /// chunk values under which values sharing their first `t` digits (equal mod `b^t`)
    /// land in one interval of `b^-t` (share their first `t` output digits).
    #[test]
    fn every_pool_table_is_a_nested_bijection() {
        for base in [3u32, 5, 7, 11, 13, 17, 31, 127, 131, 251] {
            let n = NestedChunks::new(base, 77, 3);
            let b = base as usize;
            let levels = (n.chunk as f64).log(b as f64).round() as u32;
            for p in 0..POOL {
                let t = &n.tables[p * n.chunk..(p + 1) * n.chunk];
                let mut seen = vec![false; n.chunk];
                for &v in t {
                    assert!(!seen[v as usize], "base {base} table {p}: not a bijection");
                    seen[v as usize] = true;
                }
                for level in 1..levels {
                    let bt = b.pow(level);
                    let cell = n.chunk / bt; // output values per interval of b^-level
                    for c in 0..n.chunk {
                        let c2 = (c + bt) % n.chunk;
                        if c2 % bt == c % bt {
                            assert_eq!(t[c] as usize / cell, t[c2] as usize / cell);
                        }
                    }
                }
            }
        }
    }

    /// The fixed-point sum agrees with the exact rational value of the same digits.
    #[test]
    fn fixed_point_sum_is_within_a_few_units_of_the_exact_value() {
        let n = NestedChunks::new(3, 5, 0);
        for index in [0u64, 1, 2, 242, 243, 1 << 40, u64::MAX] {
            // Replay the digits exactly: value = Σ v_j / B^(j+1), in units of 2^-64.
            let (mut i, mut h) = (index, n.seed);
            let mut exact = 0f64;
            let mut scale = 1f64;
            for _ in 0..n.weights.len() {
                let (q, c) = n.div.div_rem(i);
                let p = (h >> (64 - POOL_BITS)) as usize;
                scale /= n.chunk as f64;
                exact += f64::from(n.tables[p * n.chunk + c as usize]) * scale;
                h = next_hash(h, c);
                i = q;
            }
            let got = n.fixed(index) as f64 / 2f64.powi(64);
            assert!((got - exact).abs() < 1e-15, "{index}: {got} vs {exact}");
        }
    }
}
