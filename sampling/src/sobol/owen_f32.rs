//! Owen-scrambled Sobol points in `f32` for indices below 2^32, eight dimensions at a time
//! in 32-bit arithmetic.
//!
//! An `f32` needs only the leading digits of the scrambled fraction. The nested hash makes
//! each output digit depend on the digits above it only, and in the bit-reversed form the
//! leading 32 digits are the low word, which 32-bit arithmetic computes exactly (see
//! `owen_hash_low32`). The index below 2^32 selects its direction vectors through four
//! byte tables of low words. From the leading 32 digits `top` of the fraction
//! `F = (top + r) · 2^-32`, `0 ≤ r < 1`, the correctly rounded `f32` is known whenever
//! `top ≥ 2^25` and `top` and `top | 1` round alike: rounding is monotone, and for an odd
//! `top` its lowest bit lies below the rounding position and already acts as the sticky
//! bit. Otherwise (below 2^-7, or a possible tie: under 1 % of coordinates) the lane falls
//! back to the full 64-bit computation, so the result is bit-identical to it.

use super::{Sobol, TABLE_DIMS};
use crate::float::ONE_MINUS_EPSILON_F32;
use crate::scramble::{OWEN_TREE_DIGITS, OwenKey};

/// Dimensions per step: one AVX2 register of 32-bit lanes.
pub(super) const LANES: usize = 8;

/// The 32-bit tables and keys of the first [`TABLE_DIMS`] dimensions.
#[derive(Clone, Debug)]
pub(super) struct OwenF32 {
    /// `tables[(d * 4 + p) * 256 + b]`: the low word of the XOR of the reversed direction
    /// vectors selected by byte value `b` at byte position `p` of the index.
    tables: Vec<u32>,
    /// Per set of [`LANES`] dimensions (the last one padded): the keys' low words.
    seed: Vec<[u32; LANES]>,
    mul: Vec<[u32; LANES]>,
    flips: Vec<[u8; 1 << OWEN_TREE_DIGITS]>,
}

impl OwenF32 {
    /// From the Owen-scrambled sequence's 64-bit byte tables and keys.
    pub(super) fn new(bytes: &[u64], keys: &[OwenKey]) -> Self {
        let dims = keys.len().min(TABLE_DIMS);
        let mut tables = Vec::with_capacity(dims * 4 * 256);
        for d in 0..dims {
            for p in 0..4 {
                let t = &bytes[(d * 8 + p) * 256..(d * 8 + p + 1) * 256];
                tables.extend(t.iter().map(|&x| x as u32));
            }
        }
        let sets = dims.div_ceil(LANES);
        let (mut seed, mut mul) = (vec![[0; LANES]; sets], vec![[1; LANES]; sets]);
        let mut flips = Vec::new();
        for (d, key) in keys.iter().take(dims).enumerate() {
            let (s, m, f) = key.low32();
            (seed[d / LANES][d % LANES], mul[d / LANES][d % LANES]) = (s, m);
            flips.push(f);
        }
        // Padding for the four-byte gathers of the last dimension's flips.
        flips.push([0; 1 << OWEN_TREE_DIGITS]);
        Self {
            tables,
            seed,
            mul,
            flips,
        }
    }

    /// Dimensions covered.
    pub(super) fn dims(&self) -> usize {
        self.flips.len() - 1
    }

    /// Coordinates `0..out.len()` (at most [`OwenF32::dims`]) of point `index`.
    #[inline(always)]
    pub(super) fn point(&self, sobol: &Sobol, index: u32, out: &mut [f32]) {
        let b = index.to_le_bytes().map(usize::from);
        for (c, chunk) in out.chunks_mut(LANES).enumerate() {
            let d0 = c * LANES;
            let (mut x, mut flip) = ([0u32; LANES], [0u32; LANES]);
            for l in 0..chunk.len() {
                let t = &self.tables[(d0 + l) * 1024..(d0 + l + 1) * 1024];
                x[l] = t[b[0]] ^ t[256 + b[1]] ^ t[512 + b[2]] ^ t[768 + b[3]];
                flip[l] = u32::from(self.flip_table()[(d0 + l) * 64 + (x[l] & LOW) as usize]);
            }
            self.finish(sobol, index, d0, &x, &flip, chunk);
        }
    }

    /// [`OwenF32::point`] with the table and flip lookups as AVX2 gathers: eight lanes
    /// per instruction, and no scalar stores for the vector code to reload.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn point_avx2(&self, sobol: &Sobol, index: u32, out: &mut [f32]) {
        use std::arch::x86_64::*;
        let b = index.to_le_bytes().map(i32::from);
        // Byte positions whose byte is zero select the zero entry: skip them.
        let positions = 4 - (index.leading_zeros() / 8) as usize;
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let flips = self.flip_table();
        for (c, chunk) in out.chunks_mut(LANES).enumerate() {
            let d0 = c * LANES;
            let dims = _mm256_add_epi32(_mm256_set1_epi32(d0 as i32), lane);
            // Lanes past the last dimension read dimension 0's tables; their values are
            // not stored.
            let valid = _mm256_cmpgt_epi32(_mm256_set1_epi32(self.dims() as i32), dims);
            let dims = _mm256_and_si256(dims, valid);
            let base = _mm256_slli_epi32::<10>(dims);
            let mut x = _mm256_setzero_si256();
            for (p, &byte) in b.iter().enumerate().take(positions) {
                let offset = _mm256_add_epi32(base, _mm256_set1_epi32(p as i32 * 256 + byte));
                // SAFETY: every offset is below dims · 1024, the table's length.
                let t = unsafe { _mm256_i32gather_epi32::<4>(self.tables.as_ptr().cast(), offset) };
                x = _mm256_xor_si256(x, t);
            }
            let at = _mm256_add_epi32(
                _mm256_slli_epi32::<6>(dims),
                _mm256_and_si256(x, _mm256_set1_epi32(LOW as i32)),
            );
            // SAFETY: the offsets are below dims · 64 and the flip table has 64 bytes of
            // padding past them, so the four bytes read at each are in bounds.
            let f = unsafe { _mm256_i32gather_epi32::<1>(flips.as_ptr().cast(), at) };
            let f = _mm256_and_si256(f, _mm256_set1_epi32(0xff));
            let (mut xs, mut fs) = ([0u32; LANES], [0u32; LANES]);
            // SAFETY: both arrays hold eight u32, one 256-bit store each.
            unsafe {
                _mm256_storeu_si256(xs.as_mut_ptr().cast(), x);
                _mm256_storeu_si256(fs.as_mut_ptr().cast(), f);
            }
            self.finish(sobol, index, d0, &xs, &fs, chunk);
        }
    }

    /// The flip tables as one byte array, with one table of padding at the end.
    fn flip_table(&self) -> &[u8] {
        self.flips.as_flattened()
    }

    /// The hash, the bit reversal and the conversions on whole lane arrays (which the
    /// compiler vectorises), then the exact fallback for the lanes they leave open.
    #[inline(always)]
    fn finish(
        &self,
        sobol: &Sobol,
        index: u32,
        d0: usize,
        x: &[u32; LANES],
        flip: &[u32; LANES],
        out: &mut [f32],
    ) {
        let (seed, mul) = (&self.seed[d0 / LANES], &self.mul[d0 / LANES]);
        let (mut value, mut known) = ([0f32; LANES], [false; LANES]);
        for l in 0..LANES {
            let h = crate::scramble::owen_hash_low32(x[l], seed[l], mul[l]);
            let top = ((h & !LOW) | ((x[l] ^ flip[l]) & LOW)).reverse_bits();
            let (lo, hi) = (top as f32, (top | 1) as f32);
            known[l] = top >= 1 << 25 && lo == hi;
            value[l] = (lo * TWO_POW_M32).min(ONE_MINUS_EPSILON_F32);
        }
        for (l, o) in out.iter_mut().enumerate() {
            *o = if known[l] {
                value[l]
            } else {
                sobol.owen_f32_exact(u64::from(index), d0 + l)
            };
        }
    }
}

/// The digits the tree scrambles, as a mask of the reversed fraction.
const LOW: u32 = (1 << OWEN_TREE_DIGITS) - 1;

/// 2^-32, exact in `f32`.
const TWO_POW_M32: f32 = 1.0 / 4_294_967_296.0;

#[cfg(test)]
mod tests {
    use crate::scramble::{OwenKey, splitmix64};
    use crate::{Sequence, Sobol, SobolScramble};

    #[test]
    fn the_low_word_of_the_scramble_needs_only_low_words() {
        let mut x = 0x0123_4567_89ab_cdefu64;
        for seed in [0u64, 1, 42, u64::MAX, 0x5eed_0ed0] {
            let key = OwenKey::new(seed);
            let (s, m, f) = key.low32();
            for _ in 0..2000 {
                x = splitmix64(x);
                let low = OwenKey::scramble_reversed_low32(s, m, &f, x as u32);
                assert_eq!(key.scramble_reversed(x) as u32, low, "seed {seed} x {x:#x}");
                let other = (x & 0xffff_ffff) | (splitmix64(x) << 32);
                assert_eq!(key.scramble_reversed(other) as u32, low);
            }
        }
    }

    #[test]
    fn the_32_bit_points_are_bit_identical_to_the_64_bit_coordinates() {
        // 70 dimensions: the first 64 take the 32-bit path, a 70-D point the 64-bit one.
        let mut indices: Vec<u64> = vec![0, 1, 2, 3, (1 << 31) - 1, 1 << 31, u32::MAX as u64];
        indices.extend((0..32).map(|k| 1u64 << k));
        indices.extend((0..32).map(|k| (1u64 << k) - 1));
        let mut x = 7u64;
        indices.extend((0..3000).map(|_| {
            x = splitmix64(x);
            x & 0xffff_ffff
        }));
        indices.extend((0..200).map(|_| {
            x = splitmix64(x);
            x & 0xffff
        }));
        let (mut fast, mut slow) = (0usize, 0usize);
        for seed in [0u64, 3, 7, 1 << 40] {
            let s = Sobol::scrambled(70, SobolScramble::Owen { seed }).unwrap();
            for &i in &indices {
                for d in [1usize, 4, 8, 13, 32, 64, 70] {
                    let mut p = vec![0f32; d];
                    s.point_f32(i, &mut p);
                    if let (Some(lanes), Ok(i32b)) = (&s.owen_f32, u32::try_from(i))
                        && d <= lanes.dims()
                    {
                        // The portable form, whichever form `point_f32` took.
                        let mut q = vec![0f32; d];
                        lanes.point(&s, i32b, &mut q);
                        assert_eq!(p, q, "seed {seed} i {i} d {d}");
                    }
                    for (j, &v) in p.iter().enumerate() {
                        let exact = s.sample_f32(i, j);
                        assert_eq!(
                            v.to_bits(),
                            exact.to_bits(),
                            "seed {seed} i {i} d {d} j {j}"
                        );
                        assert!((0.0..1.0).contains(&v));
                        if v >= 1.0 / 128.0 {
                            fast += 1
                        } else {
                            slow += 1
                        }
                    }
                }
            }
        }
        assert!(fast > 50 * slow, "{fast} {slow}");
    }
}
