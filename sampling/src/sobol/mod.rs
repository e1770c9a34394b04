//! The Sobol sequence from the Joe–Kuo `new-joe-kuo-6.21201` direction numbers.
//!
//! Direction numbers: S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
//! two-dimensional projections", SIAM J. Sci. Comput. 30 (2008) 2635–2654; the data file
//! (in `data/`, distributed by its authors under a BSD-style licence) is parsed at build
//! time into a compact table. Dimension 0 is the van der Corput sequence in base 2.
//!
//! Direction vectors have 64 bits, so every `u64` index is a distinct point and
//! nothing wraps: the first 2^32 points are the classical 32-bit Sobol points (their
//! top 32 bits), and later indices keep refining the lower bits. Iteration ends after
//! index `u64::MAX` instead of wrapping.
//!
//! Randomisations ([`SobolScramble`]), all seeded and all preserving the t-values of
//! every projection: a random digital shift, Matoušek's random linear scrambling (with
//! a digital shift), and hash-based nested uniform (Owen) scrambling.

pub mod interlaced;
pub mod netquality;

use crate::float::{fixed_to_f32, fixed_to_f64};
use crate::scramble::{OwenKey, apply_lms, derive_seed, lms_rows};
use crate::{Error, Result, Sequence};

mod owen_f32;
use owen_f32::OwenF32;

static JOE_KUO: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/joe_kuo.bin"));

/// Number of dimensions of the embedded table (dimension 0 plus 21,200 from Joe–Kuo).
pub const MAX_DIMS: usize = 21_201;

/// The primitive polynomial data of one Joe–Kuo dimension.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Polynomial {
    /// Degree `s`.
    pub degree: u32,
    /// Interior coefficients `a` (bit `s−2` … bit 0 are those of x^(s−1) … x).
    pub coefficients: u32,
    /// The `s` initial direction integers `m_1 … m_s`.
    pub initial: Vec<u32>,
}

/// The Joe–Kuo data of dimensions `1..dims` (dimension 0 has none), read from the table.
///
/// ```
/// let p = sampling::sobol::polynomials(3);
/// assert_eq!(p[1].degree, 2);
/// assert_eq!(p[1].initial, [1, 3]);
/// ```
pub fn polynomials(dims: usize) -> Vec<Polynomial> {
    let mut out = Vec::with_capacity(dims.saturating_sub(1));
    let mut at = 0usize;
    let read = |at: usize| {
        u32::from_le_bytes([
            JOE_KUO[at],
            JOE_KUO[at + 1],
            JOE_KUO[at + 2],
            JOE_KUO[at + 3],
        ])
    };
    while out.len() + 1 < dims && at < JOE_KUO.len() {
        let s = JOE_KUO[at] as u32;
        let a = read(at + 1);
        let initial = (0..s as usize).map(|i| read(at + 5 + 4 * i)).collect();
        at += 5 + 4 * s as usize;
        out.push(Polynomial {
            degree: s,
            coefficients: a,
            initial,
        });
    }
    out
}

/// The 64 direction vectors `v_1 … v_64` (as 64-bit binary fractions) of each dimension.
pub fn direction_vectors(dims: usize) -> Vec<[u64; 64]> {
    let mut out = Vec::with_capacity(dims);
    let mut vdc = [0u64; 64];
    for (k, v) in vdc.iter_mut().enumerate() {
        *v = 1u64 << (63 - k);
    }
    out.push(vdc);
    for p in polynomials(dims) {
        let s = p.degree as usize;
        let mut v = [0u64; 64];
        for (k, (vk, &m)) in v.iter_mut().zip(&p.initial).enumerate() {
            *vk = (m as u64) << (63 - k);
        }
        for k in s..64 {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            for j in 1..s {
                if (p.coefficients >> (s - 1 - j)) & 1 == 1 {
                    x ^= v[k - j];
                }
            }
            v[k] = x;
        }
        out.push(v);
    }
    out
}

/// The randomisation applied to a Sobol sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SobolScramble {
    /// The deterministic sequence.
    #[default]
    None,
    /// A random digital shift (XOR with a random vector per dimension).
    Shift {
        /// Seed.
        seed: u64,
    },
    /// Matoušek's random linear scrambling plus a random digital shift.
    Lms {
        /// Seed.
        seed: u64,
    },
    /// Nested uniform (Owen) scrambling, hash-based.
    Owen {
        /// Seed.
        seed: u64,
    },
}

/// The Sobol sequence.
///
/// ```
/// use sampling::{Sobol, SobolScramble, Sequence};
/// let s = Sobol::new(2).unwrap();
/// let p: Vec<[f64; 2]> = (0..4).map(|i| [s.sample(i, 0), s.sample(i, 1)]).collect();
/// assert_eq!(p, [[0.0, 0.0], [0.5, 0.5], [0.25, 0.75], [0.75, 0.25]]);
/// let o = Sobol::scrambled(2, SobolScramble::Owen { seed: 3 }).unwrap();
/// assert!((0.0..1.0).contains(&o.sample(0, 1)));
/// ```
#[derive(Clone, Debug)]
pub struct Sobol {
    dims: usize,
    /// Direction vectors, bit-major: `dirs[k * dims + d]` is `v_{k+1}` of dimension `d`,
    /// so one index bit updates all dimensions from contiguous memory.
    dirs: Vec<u64>,
    /// `cum[k * dims + d]` = v_1 ^ … ^ v_{k+1}: the change from index `i` to `i + 1`
    /// when `i + 1` has `k` trailing zeros (natural-order stepping, one XOR per point).
    cum: Vec<u64>,
    /// Random-access tables of the first [`TABLE_DIMS`] dimensions:
    /// `bytes[(d * 8 + p) * 256 + b]` is the XOR of the direction vectors selected by
    /// byte value `b` at byte position `p` of the index, so a 32-bit index costs four
    /// lookups instead of up to 32 dependent XORs.
    bytes: Vec<u64>,
    shift: Vec<u64>,
    /// Per-dimension Owen keys (empty unless Owen-scrambled).
    owen: Vec<OwenKey>,
    /// The 32-bit form of the Owen-scrambled tables, for `f32` points of indices below 2^32.
    owen_f32: Option<OwenF32>,
    scramble: SobolScramble,
}

/// Dimensions that get byte tables (16 KiB each); higher ones walk the index bits.
pub const TABLE_DIMS: usize = 64;

impl Sobol {
    /// The Sobol sequence in `dims` dimensions (at most [`MAX_DIMS`]).
    pub fn new(dims: usize) -> Result<Self> {
        Self::scrambled(dims, SobolScramble::None)
    }

    /// A randomised Sobol sequence.
    pub fn scrambled(dims: usize, scramble: SobolScramble) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if dims > MAX_DIMS {
            return Err(Error::TooManyDimensions {
                what: "Sobol",
                requested: dims,
                max: MAX_DIMS,
            });
        }
        let mut vectors = direction_vectors(dims);
        let mut shift = vec![0u64; dims];
        let mut owen_seeds = Vec::new();
        match scramble {
            SobolScramble::None => {}
            SobolScramble::Shift { seed } => {
                for (d, s) in shift.iter_mut().enumerate() {
                    *s = derive_seed(seed, d as u64);
                }
            }
            SobolScramble::Lms { seed } => {
                for (d, v) in vectors.iter_mut().enumerate() {
                    // The scrambled generator matrix is L·C: apply L to every column.
                    let rows = lms_rows(derive_seed(seed, 2 * d as u64));
                    for x in v.iter_mut() {
                        *x = apply_lms(&rows, *x);
                    }
                    shift[d] = derive_seed(seed, 2 * d as u64 + 1);
                }
            }
            SobolScramble::Owen { seed } => {
                owen_seeds = (0..dims)
                    .map(|d| derive_seed(seed ^ 0x5eed_0ed0, d as u64))
                    .collect();
            }
        }
        Ok(Self::from_parts(vectors, shift, owen_seeds, scramble))
    }

    /// Assembles the tables of a sequence from its (possibly scrambled) direction
    /// vectors, digital shift and Owen seeds; shared with the interlaced nets.
    pub(crate) fn from_parts(
        mut vectors: Vec<[u64; 64]>,
        shift: Vec<u64>,
        owen_seeds: Vec<u64>,
        scramble: SobolScramble,
    ) -> Sobol {
        let dims = vectors.len();
        if !owen_seeds.is_empty() {
            // Owen scrambling hashes the bit-reversed fraction; XOR commutes with bit
            // reversal, so storing reversed vectors saves one reversal per coordinate.
            for v in vectors.iter_mut() {
                for x in v.iter_mut() {
                    *x = x.reverse_bits();
                }
            }
        }
        let mut dirs = vec![0u64; 64 * dims];
        let mut cum = vec![0u64; 64 * dims];
        for (d, v) in vectors.iter().enumerate() {
            let mut acc = 0u64;
            for k in 0..64 {
                dirs[k * dims + d] = v[k];
                acc ^= v[k];
                cum[k * dims + d] = acc;
            }
        }
        let table_dims = dims.min(TABLE_DIMS);
        let mut bytes = vec![0u64; table_dims * 8 * 256];
        for (d, v) in vectors.iter().take(table_dims).enumerate() {
            for p in 0..8 {
                let t = &mut bytes[(d * 8 + p) * 256..(d * 8 + p + 1) * 256];
                for b in 1..256usize {
                    // b = (b with its lowest bit cleared) + that bit.
                    t[b] = t[b & (b - 1)] ^ v[p * 8 + b.trailing_zeros() as usize];
                }
            }
        }
        let owen: Vec<OwenKey> = owen_seeds.into_iter().map(OwenKey::new).collect();
        let owen_f32 = (!owen.is_empty()).then(|| OwenF32::new(&bytes, &owen));
        Sobol {
            dims,
            dirs,
            cum,
            bytes,
            shift,
            owen,
            owen_f32,
            scramble,
        }
    }

    /// The randomisation in use.
    pub fn scramble(&self) -> SobolScramble {
        self.scramble
    }

    /// The unrandomised-or-linearly-scrambled 64-bit integer coordinate (before shift/Owen;
    /// bit-reversed when Owen-scrambled).
    #[inline(always)]
    fn raw(&self, mut index: u64, dim: usize) -> u64 {
        let mut x = 0u64;
        if dim < TABLE_DIMS {
            let t = &self.bytes[dim * 8 * 256..(dim + 1) * 8 * 256];
            let mut p = 0;
            while index != 0 {
                x ^= t[p * 256 + (index & 255) as usize];
                index >>= 8;
                p += 1;
            }
            return x;
        }
        while index != 0 {
            let k = index.trailing_zeros() as usize;
            x ^= self.dirs[k * self.dims + dim];
            index &= index - 1;
        }
        x
    }

    #[inline(always)]
    fn finish(&self, x: u64, dim: usize) -> u64 {
        if self.owen.is_empty() {
            x ^ self.shift[dim]
        } else {
            self.owen[dim].scramble_reversed(x).reverse_bits()
        }
    }

    /// Coordinate `dim` of point `index` as a 64-bit binary fraction (`value · 2^64`).
    ///
    /// ```
    /// use sampling::Sobol;
    /// assert_eq!(Sobol::new(1).unwrap().sample_bits(1, 0), 1 << 63);
    /// ```
    #[inline]
    pub fn sample_bits(&self, index: u64, dim: usize) -> u64 {
        self.finish(self.raw(index, dim), dim)
    }

    /// A Gray-code iterator starting at Gray-code position `start` (see [`SobolIter`]).
    pub fn gray_iter(&self, start: u64) -> SobolIter<'_> {
        SobolIter::new(self, start)
    }

    /// Writes the coordinates of consecutive points from `start` (natural order) into
    /// `out` (row-major), applying `emit` to each 64-bit fraction.
    #[inline]
    fn fill_with<T: Copy>(&self, start: u64, out: &mut [T], emit: impl Fn(u64) -> T + Copy) {
        self.fill_walk(start, start, &self.cum, out, emit)
    }

    /// Writes the points of consecutive positions from `position` into `out`: the state
    /// starts at the raw point of index `first` and, stepping to position `p`, is XORed
    /// with row `ctz(p)` of `steps` (`cum` walks the natural order, `dirs` the Gray code).
    #[inline]
    fn fill_walk<T: Copy>(
        &self,
        position: u64,
        first: u64,
        steps: &[u64],
        out: &mut [T],
        emit: impl Fn(u64) -> T + Copy,
    ) {
        let walk = Walk {
            position,
            first,
            steps,
        };
        if !self.owen.is_empty() {
            return self.fill_owen(walk, out, emit);
        }
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("bmi1") {
            // SAFETY: the CPU was just checked to support AVX2 and BMI1, the only
            // requirement of the target-feature function.
            return unsafe { self.fill_linear_avx2(walk, out, emit) };
        }
        self.fill_linear(walk, out, emit)
    }

    /// [`Sobol::fill_linear`] compiled for AVX2 (four 64-bit lanes: the XOR and the
    /// integer-to-float conversion of four coordinates per instruction) and BMI1 (`tzcnt`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,bmi1")]
    fn fill_linear_avx2<T: Copy>(
        &self,
        walk: Walk<'_>,
        out: &mut [T],
        emit: impl Fn(u64) -> T + Copy,
    ) {
        self.fill_linear(walk, out, emit)
    }

    /// The unscrambled, shifted and linearly scrambled sequences: the digital shift is
    /// folded into the state (XOR commutes), so each coordinate costs one XOR and one
    /// conversion, a loop the compiler vectorises.
    #[inline(always)]
    fn fill_linear<T: Copy>(&self, walk: Walk<'_>, out: &mut [T], emit: impl Fn(u64) -> T + Copy) {
        // Few dimensions: fixed-size state in registers, no per-row slicing.
        match self.dims {
            1 => self.fill_small::<1, T>(walk, out, emit),
            2 => self.fill_small::<2, T>(walk, out, emit),
            3 => self.fill_small::<3, T>(walk, out, emit),
            4 => self.fill_small::<4, T>(walk, out, emit),
            _ => self.fill_any(walk, out, emit),
        }
    }

    #[inline(always)]
    fn fill_small<const D: usize, T: Copy>(
        &self,
        walk: Walk<'_>,
        out: &mut [T],
        emit: impl Fn(u64) -> T,
    ) {
        let mut state = [0u64; D];
        let mut steps = [[0u64; D]; 64];
        for j in 0..D {
            state[j] = self.raw(walk.first, j) ^ self.shift[j];
            for (k, c) in steps.iter_mut().enumerate() {
                c[j] = walk.steps[k * D + j];
            }
        }
        let mut rows = out.chunks_exact_mut(D);
        let Some(first) = rows.next() else { return };
        for j in 0..D {
            first[j] = emit(state[j]);
        }
        let mut position = walk.position;
        for row in rows {
            let Some(p) = position.checked_add(1) else {
                break;
            };
            position = p;
            let c = &steps[position.trailing_zeros() as usize];
            for j in 0..D {
                state[j] ^= c[j];
                row[j] = emit(state[j]);
            }
        }
    }

    #[inline(always)]
    fn fill_any<T: Copy>(&self, walk: Walk<'_>, out: &mut [T], emit: impl Fn(u64) -> T) {
        let d = self.dims;
        let mut state: Vec<u64> = (0..d)
            .map(|j| self.raw(walk.first, j) ^ self.shift[j])
            .collect();
        let mut rows = out.chunks_exact_mut(d);
        let Some(first) = rows.next() else { return };
        for (o, &s) in first.iter_mut().zip(&state) {
            *o = emit(s);
        }
        let mut position = walk.position;
        for row in rows {
            // past u64::MAX: nothing more to write
            let Some(p) = position.checked_add(1) else {
                break;
            };
            position = p;
            let k = position.trailing_zeros() as usize;
            let step = &walk.steps[k * d..(k + 1) * d];
            for ((o, s), c) in row.iter_mut().zip(state.iter_mut()).zip(step) {
                *s ^= c;
                *o = emit(*s);
            }
        }
    }

    /// Owen-scrambled fill: the state walks the (reversed) unscrambled points and each
    /// coordinate is hashed on the way out.
    fn fill_owen<T: Copy>(&self, walk: Walk<'_>, out: &mut [T], emit: impl Fn(u64) -> T) {
        let d = self.dims;
        let mut state: Vec<u64> = (0..d).map(|j| self.raw(walk.first, j)).collect();
        let mut position = walk.position;
        for (n, row) in out.chunks_exact_mut(d).enumerate() {
            if n > 0 {
                let Some(p) = position.checked_add(1) else {
                    break;
                };
                position = p;
                let k = position.trailing_zeros() as usize;
                for (s, c) in state.iter_mut().zip(&walk.steps[k * d..(k + 1) * d]) {
                    *s ^= c;
                }
            }
            for ((o, &s), key) in row.iter_mut().zip(&state).zip(&self.owen) {
                *o = emit(key.scramble_reversed(s).reverse_bits());
            }
        }
    }

    /// [`OwenF32::point_avx2`]: eight 32-bit lanes per instruction.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn owen_point_f32_avx2(&self, fast: &OwenF32, index: u32, out: &mut [f32]) {
        // SAFETY: this function is only compiled for and called on AVX2 CPUs.
        unsafe { fast.point_avx2(self, index, out) }
    }

    /// Coordinate `dim` of an Owen-scrambled point in `f32` by the full 64-bit computation.
    #[inline(never)]
    fn owen_f32_exact(&self, index: u64, dim: usize) -> f32 {
        fixed_to_f32(self.finish(self.raw(index, dim), dim))
    }

    /// `f32` form of [`Sequence::fill`].
    pub fn fill_f32(&self, start: u64, out: &mut [f32]) {
        self.fill_with(start, out, fixed_to_f32);
    }

    /// Fills `out` (row-major, `dims()` values per point) with the points of the Gray-code
    /// positions `position, position + 1, …` (see [`SobolIter`]): position `n` is the point
    /// of index `n ^ (n >> 1)`, the order of scipy's `qmc.Sobol`. One XOR per coordinate,
    /// like [`Sequence::fill`]; every block of `2^m` positions starting at a multiple of
    /// `2^m` holds the same points as the natural-order block. Rows past position
    /// `u64::MAX` are left as they are.
    ///
    /// ```
    /// use sampling::{Sequence, Sobol};
    /// let s = Sobol::new(2).unwrap();
    /// let mut out = [0.0; 8];
    /// s.fill_gray(0, &mut out);
    /// assert_eq!(out, [0.0, 0.0, 0.5, 0.5, 0.75, 0.25, 0.25, 0.75]);
    /// let mut p = [0.0; 2];
    /// s.point(3, &mut p); // position 2 is index 3
    /// assert_eq!(out[4..6], p);
    /// ```
    pub fn fill_gray(&self, position: u64, out: &mut [f64]) {
        let first = position ^ (position >> 1);
        self.fill_walk(position, first, &self.dirs, out, fixed_to_f64);
    }

    /// `f32` form of [`Sobol::fill_gray`] (each coordinate rounded once from its 64-bit
    /// fraction, as [`Sequence::sample_f32`]).
    pub fn fill_gray_f32(&self, position: u64, out: &mut [f32]) {
        let first = position ^ (position >> 1);
        self.fill_walk(position, first, &self.dirs, out, fixed_to_f32);
    }
}

/// Where a block fill starts and how it steps: the first row is the raw point of index
/// `first` (at position `position`); moving to position `p` XORs row `ctz(p)` of `steps`.
#[derive(Clone, Copy)]
struct Walk<'a> {
    position: u64,
    first: u64,
    steps: &'a [u64],
}

impl Sequence for Sobol {
    fn dims(&self) -> usize {
        self.dims
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        assert!(
            dim < self.dims,
            "dimension {dim} of a {}-D Sobol sequence",
            self.dims
        );
        fixed_to_f64(self.sample_bits(index, dim))
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        assert!(
            dim < self.dims,
            "dimension {dim} of a {}-D Sobol sequence",
            self.dims
        );
        fixed_to_f32(self.sample_bits(index, dim))
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        assert!(
            out.len() <= self.dims,
            "{} coordinates of a {}-D Sobol sequence",
            out.len(),
            self.dims
        );
        for (j, o) in out.iter_mut().enumerate() {
            *o = fixed_to_f64(self.finish(self.raw(index, j), j));
        }
    }
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        assert!(
            out.len() <= self.dims,
            "{} coordinates of a {}-D Sobol sequence",
            out.len(),
            self.dims
        );
        if let Some(fast) = &self.owen_f32
            && let Ok(index) = u32::try_from(index)
            && out.len() <= fast.dims()
            // Below one full set of lanes the scalar 64-bit loop is as fast.
            && out.len() >= owen_f32::LANES
        {
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU was just checked to support AVX2, the only requirement
                // of the target-feature function.
                return unsafe { self.owen_point_f32_avx2(fast, index, out) };
            }
            return fast.point(self, index, out);
        }
        for (j, o) in out.iter_mut().enumerate() {
            *o = fixed_to_f32(self.finish(self.raw(index, j), j));
        }
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        self.fill_with(start, out, fixed_to_f64);
    }
}

/// Gray-code iteration (Antonov–Saleev): position `n` yields the point of index
/// `n ^ (n >> 1)`, one XOR per coordinate per step. The first `2^m` positions are the
/// same set as the first `2^m` natural-order points. Ends after position `u64::MAX`.
///
/// ```
/// use sampling::{Sobol, Sequence};
/// let s = Sobol::new(2).unwrap();
/// let mut it = s.gray_iter(0);
/// it.fast_forward(2); // positions 0, 1 skipped
/// let p = it.next().unwrap(); // position 2 = index 3
/// assert_eq!(p, vec![s.sample(3, 0), s.sample(3, 1)]);
/// ```
#[derive(Debug)]
pub struct SobolIter<'a> {
    sobol: &'a Sobol,
    position: Option<u64>,
    state: Vec<u64>,
}

impl<'a> SobolIter<'a> {
    fn new(sobol: &'a Sobol, start: u64) -> Self {
        let g = start ^ (start >> 1);
        let state = (0..sobol.dims).map(|j| sobol.raw(g, j)).collect();
        SobolIter {
            sobol,
            position: Some(start),
            state,
        }
    }

    /// Jumps ahead by `n` positions in O(dims · 64) (saturating at the end).
    pub fn fast_forward(&mut self, n: u64) {
        if let Some(p) = self.position {
            *self = match p.checked_add(n) {
                Some(q) => SobolIter::new(self.sobol, q),
                None => SobolIter {
                    sobol: self.sobol,
                    position: None,
                    state: Vec::new(),
                },
            };
        }
    }

    /// The Gray-code position of the next point, `None` when exhausted.
    pub fn position(&self) -> Option<u64> {
        self.position
    }

    /// Writes the next point into `out` (as `f64`), returning false when exhausted.
    pub fn next_into(&mut self, out: &mut [f64]) -> bool {
        let Some(p) = self.position else { return false };
        for (j, (o, &s)) in out.iter_mut().zip(&self.state).enumerate() {
            *o = fixed_to_f64(self.sobol.finish(s, j));
        }
        match p.checked_add(1) {
            Some(q) => {
                // Gray code of q differs from that of p in bit ctz(q).
                let k = q.trailing_zeros() as usize;
                let d = self.sobol.dims;
                for (s, v) in self
                    .state
                    .iter_mut()
                    .zip(&self.sobol.dirs[k * d..(k + 1) * d])
                {
                    *s ^= v;
                }
                self.position = Some(q);
            }
            None => self.position = None,
        }
        true
    }
}

impl Iterator for SobolIter<'_> {
    type Item = Vec<f64>;
    fn next(&mut self) -> Option<Vec<f64>> {
        let mut p = vec![0.0; self.sobol.dims];
        self.next_into(&mut p).then_some(p)
    }
}
