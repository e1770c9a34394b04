//! The Halton sequence and its scrambled variants.
//!
//! Dimension `j` is the radical inverse in the `j`-th prime (`2, 3, 5, …`), for up to
//! 10,000 dimensions. A [`Randomizer`] policy chooses how digits are scrambled:
//!
//! | policy | digits | exact? |
//! |---|---|---|
//! | [`Randomizer::None`] | as they are | correctly rounded rational |
//! | [`Randomizer::Faure`] | Faure's deterministic σ_b, every digit | correctly rounded rational |
//! | [`Randomizer::Permutation`] | a uniform random permutation per digit position, the infinite tail of zeros included | to 2^-64 |
//! | [`Randomizer::Owen`] | nested uniform: the permutation of digit `k` depends on digits `< k`; tail included | to 2^-64 |
//!
//! Owen scrambling in bases up to 256 takes the digits a chunk at a time (`b^k ≤ 256`),
//! each chunk mapped by an exact tree of uniform digit permutations picked, by a hash of
//! the digits before it, from a pool of such trees (see `nested.rs`); larger bases hash
//! every digit.
//!
//! The high-dimensional correlation of plain Halton (bases 17 and 19: the first 16
//! points lie on a line) is what scrambling, leaping ([`Halton::leaped`]) and skipping
//! ([`crate::Skip`]) address.

pub mod digits;
pub mod hammersley;
pub mod primes;
pub mod radical_inverse;

use crate::float::{fixed_to_f32, fixed_to_f64};
use crate::halton::digits::FastDiv;
use crate::halton::primes::{PRIMES, check_base};
use crate::halton::radical_inverse::Radix;
use crate::scramble::nested::{self, NestedChunks};
use crate::scramble::{
    OwenKey, derive_seed, faure_permutation, hashed_permutation, permutation_rng,
    random_permutation,
};
use crate::{Error, Result, Sequence};

/// How the digits of each radical inverse are scrambled (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Randomizer {
    /// Plain radical inverses.
    #[default]
    None,
    /// Faure's deterministic permutations (generalised Halton).
    Faure,
    /// Seeded uniform random permutations, one per dimension and digit position.
    Permutation {
        /// Seed of the permutations.
        seed: u64,
    },
    /// Seeded nested uniform (Owen) scrambling.
    Owen {
        /// Seed of the scrambling.
        seed: u64,
    },
}

/// Bases up to this size keep explicit permutation tables; larger ones hash.
const TABLE_BASE_LIMIT: u32 = 1024;
/// Chunk size of the permutation tables (digits per lookup).
const PERM_CHUNK_LIMIT: u64 = 256;

#[derive(Clone, Debug)]
enum Kernel {
    /// Exact rational: identity or Faure permutation.
    Exact(Radix),
    /// Per-position permutation tables of fixed-point contributions, a chunk of digits per lookup.
    Tables(PermTables),
    /// Per-position hashed permutations (large bases).
    Hashed(DigitWeights),
    /// Nested (Owen) scrambling a chunk of digits per lookup (bases up to 256).
    Nested(NestedChunks),
    /// Nested (Owen) hashed permutations, one digit at a time (larger bases).
    Owen(DigitWeights),
    /// Owen scrambling in base 2: the binary nested hash on the bit-reversed index.
    Owen2(OwenKey),
}

/// Per-position fixed-point contributions of permuted digit chunks.
#[derive(Clone, Debug)]
struct PermTables {
    div: FastDiv,
    chunk: usize,
    /// `tables[j * chunk + c]` = floor(2^64 · value of chunk `c` at chunk position `j`).
    tables: Vec<u64>,
    /// `tail[n]` = the contribution of zero chunks at positions `n..`.
    tail: Vec<u64>,
}

/// Digit weights `floor(2^64 / b^(k+1))` and the seed of one hashed dimension.
#[derive(Clone, Debug)]
struct DigitWeights {
    base: u32,
    div: FastDiv,
    weights: Vec<u64>,
    seed: u64,
}

impl DigitWeights {
    fn new(base: u32, seed: u64) -> Self {
        let b = base as u128;
        let mut weights = Vec::new();
        let mut pow = b;
        while pow <= 1u128 << 64 {
            weights.push(((1u128 << 64) / pow) as u64);
            pow *= b;
        }
        DigitWeights {
            base,
            div: FastDiv::new(base as u64),
            weights,
            seed,
        }
    }

    /// Independent permutation per position: a hash of (seed, position).
    #[inline]
    fn permuted(&self, mut index: u64) -> u64 {
        let mut acc = 0u64;
        for (k, &w) in self.weights.iter().enumerate() {
            let (q, d) = self.div.div_rem(index);
            let h = derive_seed(self.seed, k as u64);
            let p = hashed_permutation(d as u32, self.base, h) as u64;
            acc += p * w;
            index = q;
        }
        acc
    }

    /// Nested permutation: the hash carries the digits seen so far.
    #[inline]
    fn owen(&self, mut index: u64) -> u64 {
        let mut acc = 0u64;
        let mut h = self.seed;
        for &w in &self.weights {
            let (q, d) = self.div.div_rem(index);
            let p = hashed_permutation(d as u32, self.base, h) as u64;
            acc += p * w;
            // The next digit's permutation depends on this one's (unscrambled) value.
            h = crate::scramble::splitmix64(h ^ (d + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
            index = q;
        }
        acc
    }
}

impl PermTables {
    fn new(base: u32, seed: u64, dim: u64) -> Self {
        let b = base as u64;
        let (mut chunk, mut k) = (b, 1usize);
        while chunk * b <= PERM_CHUNK_LIMIT {
            chunk *= b;
            k += 1;
        }
        // Enough chunk positions for every u64 index and for 2^-64 resolution.
        let mut positions = 1usize;
        let mut pow = chunk as u128;
        while pow <= 1u128 << 64 {
            pow *= chunk as u128;
            positions += 1;
        }
        let mut rng = permutation_rng(seed, dim);
        let perms: Vec<Vec<u32>> = (0..positions * k)
            .map(|_| random_permutation(base, &mut rng))
            .collect();
        let mut tables = Vec::with_capacity(positions);
        let mut den = chunk as u128; // chunk^(j+1)
        for j in 0..positions {
            let table: Vec<u64> = (0..chunk)
                .map(|c| {
                    let (mut c, mut r) = (c, 0u128);
                    for t in 0..k {
                        r = r * b as u128 + perms[j * k + t][(c % b) as usize] as u128;
                        c /= b;
                    }
                    // floor(2^64 r / den), with den ≤ chunk^positions < 2^72.
                    ((r << 64) / den) as u64
                })
                .collect();
            tables.push(table);
            den = den.saturating_mul(chunk as u128);
        }
        let mut tail = vec![0u64; positions + 1];
        for n in (0..positions).rev() {
            tail[n] = tail[n + 1] + tables[n][0];
        }
        let tables = tables.concat();
        PermTables {
            chunk: chunk as usize,
            div: FastDiv::new(chunk),
            tables,
            tail,
        }
    }

    #[inline]
    fn fixed(&self, mut index: u64) -> u64 {
        let mut acc = 0u64;
        let mut j = 0;
        let mut base = 0usize;
        while index != 0 {
            let (q, c) = self.div.div_rem(index);
            acc += self.tables[base + c as usize];
            index = q;
            j += 1;
            base += self.chunk;
        }
        acc + self.tail[j]
    }
}

impl PermTables {
    /// Sequential form of [`PermTables::fixed`]: the chunks above the lowest one are
    /// summed once per run of `B` indices.
    fn fill_strided(&self, start: u64, out: &mut [f64], stride: usize) {
        let count = out.len().div_ceil(stride.max(1));
        let (mut k, mut index) = (0usize, start);
        while k < count {
            let (mut high, c0) = self.div.div_rem(index);
            let run = ((self.chunk as u64 - c0) as usize).min(count - k);
            let (mut above, mut j) = (0u64, 1usize);
            while high != 0 {
                let (q, c) = self.div.div_rem(high);
                above += self.tables[j * self.chunk + c as usize];
                high = q;
                j += 1;
            }
            above += self.tail[j];
            for c in 0..run {
                out[(k + c) * stride] = fixed_to_f64(self.tables[c0 as usize + c] + above);
            }
            k += run;
            match index.checked_add(run as u64) {
                Some(i) => index = i,
                None => break,
            }
        }
    }
}

impl Kernel {
    fn new(base: u32, randomizer: Randomizer, dim: u64) -> Self {
        match randomizer {
            Randomizer::None => Kernel::Exact(Radix::new(base, None)),
            Randomizer::Faure => Kernel::Exact(Radix::new(base, Some(&faure_permutation(base)))),
            Randomizer::Permutation { seed } if base <= TABLE_BASE_LIMIT => {
                Kernel::Tables(PermTables::new(base, seed, dim))
            }
            Randomizer::Permutation { seed } => {
                Kernel::Hashed(DigitWeights::new(base, derive_seed(seed, dim)))
            }
            Randomizer::Owen { seed } if base == 2 => {
                Kernel::Owen2(OwenKey::new(derive_seed(seed ^ 0x0e0e, dim)))
            }
            Randomizer::Owen { seed } if u64::from(base) <= nested::CHUNK_LIMIT => Kernel::Nested(
                NestedChunks::new(base, derive_seed(seed ^ 0x0e0e, dim), dim),
            ),
            Randomizer::Owen { seed } => {
                Kernel::Owen(DigitWeights::new(base, derive_seed(seed ^ 0x0e0e, dim)))
            }
        }
    }
    #[inline(always)]
    fn f64(&self, index: u64) -> f64 {
        match self {
            Kernel::Exact(r) => r.f64(index),
            Kernel::Tables(t) => fixed_to_f64(t.fixed(index)),
            Kernel::Hashed(w) => fixed_to_f64(w.permuted(index)),
            Kernel::Nested(n) => fixed_to_f64(n.fixed(index)),
            Kernel::Owen(w) => fixed_to_f64(w.owen(index)),
            // Φ_2(i) reversed is i itself.
            Kernel::Owen2(key) => fixed_to_f64(key.scramble_reversed(index).reverse_bits()),
        }
    }
    /// Writes dimension values of the points `start..` to `out[k * stride]`.
    fn fill_strided(&self, start: u64, out: &mut [f64], stride: usize) {
        match self {
            Kernel::Exact(Radix::Odd(r)) => r.fill_strided(
                start,
                out,
                stride,
                |(rev, den)| Some(rev as f64 / den as f64),
                |i| r.to_f64(i),
            ),
            Kernel::Tables(t) => t.fill_strided(start, out, stride),
            _ => {
                for (k, o) in out.iter_mut().step_by(stride).enumerate() {
                    *o = self.f64(start.wrapping_add(k as u64));
                }
            }
        }
    }
    #[inline(always)]
    fn f32(&self, index: u64) -> f32 {
        match self {
            Kernel::Exact(r) => r.f32(index),
            Kernel::Tables(t) => fixed_to_f32(t.fixed(index)),
            Kernel::Hashed(w) => fixed_to_f32(w.permuted(index)),
            Kernel::Nested(n) => fixed_to_f32(n.fixed(index)),
            Kernel::Owen(w) => fixed_to_f32(w.owen(index)),
            Kernel::Owen2(key) => fixed_to_f32(key.scramble_reversed(index).reverse_bits()),
        }
    }
}

/// The Halton sequence (optionally scrambled or leaped).
///
/// ```
/// use sampling::{Halton, Randomizer, Sequence};
/// let h = Halton::new(3).unwrap();
/// assert_eq!(h.sample(0, 2), 0.0); // index 0 is the origin
/// assert_eq!(h.sample(1, 2), 0.2); // base 5
/// let s = Halton::scrambled(3, Randomizer::Owen { seed: 1 }).unwrap();
/// assert!(s.sample(0, 0) > 0.0); // scrambled: no longer stuck on the origin
/// ```
#[derive(Clone, Debug)]
pub struct Halton {
    bases: Vec<u32>,
    kernels: Vec<Kernel>,
    leap: u64,
    randomizer: Randomizer,
}

impl Halton {
    /// Largest number of dimensions (the size of the prime table).
    pub const MAX_DIMS: usize = PRIMES.len();

    /// Plain Halton in `dims` dimensions (bases 2, 3, 5, …).
    pub fn new(dims: usize) -> Result<Self> {
        Self::scrambled(dims, Randomizer::None)
    }

    /// Halton in `dims` dimensions with a digit randomizer.
    pub fn scrambled(dims: usize, randomizer: Randomizer) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if dims > Self::MAX_DIMS {
            return Err(Error::TooManyDimensions {
                what: "Halton",
                requested: dims,
                max: Self::MAX_DIMS,
            });
        }
        Self::build(PRIMES[..dims].to_vec(), randomizer, 1)
    }

    /// Halton with explicit prime bases (e.g. `[17, 19]` to look at a bad projection).
    ///
    /// ```
    /// use sampling::{Halton, Randomizer, Sequence, Error};
    /// let h = Halton::with_bases(&[17, 19], Randomizer::None).unwrap();
    /// assert_eq!(h.sample(1, 1), 1.0 / 19.0);
    /// assert_eq!(Halton::with_bases(&[15], Randomizer::None).unwrap_err(), Error::NotPrime(15));
    /// ```
    pub fn with_bases(bases: &[u64], randomizer: Randomizer) -> Result<Self> {
        if bases.is_empty() {
            return Err(Error::ZeroDimensions);
        }
        let mut out = Vec::with_capacity(bases.len());
        for &b in bases {
            out.push(check_base(b)?);
        }
        Self::build(out, randomizer, 1)
    }

    /// Leaped Halton (Kocis & Whiten 1997): point `i` is plain point `i·leap`, which breaks
    /// the correlation between high bases. `leap` should be a prime that is not a base;
    /// indices are limited to `i ≤ u64::MAX / leap` (see [`Sequence::len`]) instead of wrapping.
    ///
    /// ```
    /// use sampling::{Halton, Sequence};
    /// let h = Halton::leaped(2, 409).unwrap();
    /// assert_eq!(h.sample(1, 0), Halton::new(2).unwrap().sample(409, 0));
    /// assert!(h.get(u64::MAX, 0).is_err());
    /// ```
    pub fn leaped(dims: usize, leap: u64) -> Result<Self> {
        if leap == 0 {
            return Err(Error::InvalidParameter("leap must be at least 1".into()));
        }
        let plain = Self::new(dims)?;
        if plain.bases.iter().any(|&b| b as u64 == leap) {
            return Err(Error::InvalidParameter(format!(
                "leap {leap} is one of the bases"
            )));
        }
        Ok(Halton { leap, ..plain })
    }

    /// The leap Kocis & Whiten recommend (409) when it is not a base, else the first prime above
    /// the largest base.
    pub fn default_leap(dims: usize) -> u64 {
        if dims < 79 {
            409
        } else {
            PRIMES.get(dims).map_or(104_743, |&p| p as u64)
        }
    }

    fn build(bases: Vec<u32>, randomizer: Randomizer, leap: u64) -> Result<Self> {
        let kernels = bases
            .iter()
            .enumerate()
            .map(|(d, &b)| Kernel::new(b, randomizer, d as u64))
            .collect();
        Ok(Halton {
            bases,
            kernels,
            leap,
            randomizer,
        })
    }

    /// The base of each dimension.
    pub fn bases(&self) -> &[u32] {
        &self.bases
    }

    /// The randomizer in use.
    pub fn randomizer(&self) -> Randomizer {
        self.randomizer
    }

    /// The leap (1 unless built by [`Halton::leaped`]).
    pub fn leap(&self) -> u64 {
        self.leap
    }

    #[inline(always)]
    fn plain_index(&self, index: u64) -> u64 {
        index.wrapping_mul(self.leap)
    }
}

impl Sequence for Halton {
    fn dims(&self) -> usize {
        self.bases.len()
    }
    fn len(&self) -> Option<u64> {
        if self.leap == 1 {
            None
        } else {
            Some(u64::MAX / self.leap + 1)
        }
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        self.kernels[dim].f64(self.plain_index(index))
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        self.kernels[dim].f32(self.plain_index(index))
    }
    #[inline]
    fn point(&self, index: u64, out: &mut [f64]) {
        let i = self.plain_index(index);
        for (x, k) in out.iter_mut().zip(&self.kernels) {
            *x = k.f64(i);
        }
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        if self.leap != 1 {
            // Leaped indices are not consecutive: random access per point.
            let d = self.dims();
            for (k, row) in out.chunks_exact_mut(d).enumerate() {
                self.point(start.wrapping_add(k as u64), row);
            }
            return;
        }
        let d = self.dims();
        let rows = out.len() / d;
        if rows == 0 {
            return;
        }
        for (j, kernel) in self.kernels.iter().enumerate() {
            // Column j of the row-major block: every d-th value from offset j.
            let len = (rows - 1) * d + 1;
            kernel.fill_strided(start, &mut out[j..j + len], d);
        }
    }
}
