//! Higher-order digital nets: Dick's interlacing of Sobol nets.
//!
//! J. Dick, "Walsh spaces containing smooth functions and quasi-Monte Carlo rules of
//! arbitrary high order", SIAM J. Numer. Anal. 46 (2008) 1519–1553, and "Explicit
//! constructions of quasi-Monte Carlo rules for the numerical integration of
//! high-dimensional periodic functions", SIAM J. Numer. Anal. 45 (2007) 2141–2176: the
//! digit interlacing of order `α` of `α·d` dimensions of a digital (t, s)-sequence is a
//! digital sequence in `d` dimensions whose rules integrate functions with square-
//! integrable mixed derivatives of order `α` at the rate O(N^{−α} (log N)^{dα}).
//!
//! Output coordinate `j` takes its digit `t` (most significant first) from digit
//! `⌊t / α⌋` of Sobol dimension `jα + (t mod α)`: the generating matrix of `j` is the
//! row-interlacing of the matrices of `jα … jα + α − 1`. As in QMCPy's `DigitalNetB2`
//! (its default `t = 63`), the interlaced digits are kept to 63, so the unrandomised
//! points are the exact fractions `k / 2^63`, identical to QMCPy for every index below
//! 2^32 (its table's limit); later indices use the 64-bit Sobol columns.
//!
//! Randomisations keep the higher-order structure: a random digital shift of the
//! output, and Matoušek's linear scrambling applied to the `α·d` Sobol dimensions
//! before interlacing (followed by a digital shift), as QMCPy's `LMS DS`. The shift
//! leaves the dual net, hence Dick's quality parameter
//! ([`crate::sobol::netquality::higher_order_t_value`]), unchanged. The lower-triangular
//! scramble keeps the row space of every leading block of rows of each Sobol matrix,
//! hence the t-value `t'` of the `α·d`-dimensional net and Dick's propagation bound
//! `t ≤ α t' + d α(α − 1)/2` for the interlaced one, but not the interlaced net's own
//! `t` (it moves both ways). It is a linear relative of, not the same as, the nested
//! uniform scrambling before interlacing for which Dick (Ann. Statist. 39, 2011)
//! proves an RMSE of `O(N^{−α−1/2} (log N)^{…})`.

use crate::scramble::{apply_lms, derive_seed, lms_rows};
use crate::sobol::{MAX_DIMS, direction_vectors};
use crate::{Error, Result, Sequence, Sobol, SobolScramble};

/// Digits kept in an interlaced coordinate.
pub const DIGITS: u32 = 63;

/// The largest interlacing factor accepted (beyond it 63 digits hold fewer than 8
/// digits of each Sobol dimension).
pub const MAX_ALPHA: u32 = 8;

/// The randomisation of an interlaced Sobol net.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InterlacedScramble {
    /// The deterministic net.
    #[default]
    None,
    /// A random digital shift of the interlaced coordinates.
    Shift {
        /// Seed.
        seed: u64,
    },
    /// Linear scrambling of the `α·d` Sobol dimensions, then a digital shift.
    Lms {
        /// Seed.
        seed: u64,
    },
}

/// An interlaced (order-`α`) Sobol sequence.
///
/// ```
/// use sampling::{InterlacedSobol, Sequence};
/// let s = InterlacedSobol::new(2, 2).unwrap();
/// // Point 1 of Sobol dimensions 0 and 1 is (1/2, 1/2): digit 0 and digit 1 both set.
/// assert_eq!(s.sample(1, 0), 0.75);
/// assert!(InterlacedSobol::new(2, 0).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct InterlacedSobol {
    alpha: u32,
    vectors: Vec<[u64; 64]>,
    net: Sobol,
}

/// Interlaces the 64-bit fractions `parts` (α of them): digit `t` of the result is
/// digit `⌊t/α⌋` of `parts[t mod α]`, for `t < 63`.
///
/// ```
/// use sampling::sobol::interlaced::interlace;
/// assert_eq!(interlace(&[1 << 63, 0]), 1 << 63);
/// assert_eq!(interlace(&[0, 1 << 63]), 1 << 62);
/// assert_eq!(interlace(&[1 << 62, 0]), 1 << 61);
/// ```
pub fn interlace(parts: &[u64]) -> u64 {
    let alpha = parts.len() as u32;
    let mut out = 0u64;
    for t in 0..DIGITS {
        let part = parts[(t % alpha) as usize];
        let bit = (part >> (63 - t / alpha)) & 1;
        out |= bit << (63 - t);
    }
    out
}

impl InterlacedSobol {
    /// The unrandomised order-`alpha` net in `dims` dimensions.
    pub fn new(dims: usize, alpha: u32) -> Result<Self> {
        Self::scrambled(dims, alpha, InterlacedScramble::None)
    }

    /// A randomised order-`alpha` net.
    pub fn scrambled(dims: usize, alpha: u32, scramble: InterlacedScramble) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if !(1..=MAX_ALPHA).contains(&alpha) {
            return Err(Error::InvalidParameter(format!(
                "the interlacing factor alpha must be between 1 and {MAX_ALPHA} (got {alpha})"
            )));
        }
        let a = alpha as usize;
        let max = MAX_DIMS / a;
        if dims > max {
            return Err(Error::TooManyDimensions {
                what: "interlaced Sobol at this alpha",
                requested: dims,
                max,
            });
        }
        let mut parts = direction_vectors(dims * a);
        let mut shift = vec![0u64; dims];
        let mut seed_used = 0;
        match scramble {
            InterlacedScramble::None => {}
            InterlacedScramble::Shift { seed } => seed_used = seed,
            InterlacedScramble::Lms { seed } => {
                seed_used = seed;
                for (c, v) in parts.iter_mut().enumerate() {
                    let rows = lms_rows(derive_seed(seed ^ 0x1e7a_ced0, c as u64));
                    for x in v.iter_mut() {
                        *x = apply_lms(&rows, *x);
                    }
                }
            }
        }
        if scramble != InterlacedScramble::None {
            for (j, s) in shift.iter_mut().enumerate() {
                // A shift of the 63 kept digits: the values stay multiples of 2^-63.
                *s = derive_seed(seed_used ^ 0x5_41f7, j as u64) & !1;
            }
        }
        let vectors: Vec<[u64; 64]> = (0..dims)
            .map(|j| {
                let mut v = [0u64; 64];
                for (k, vk) in v.iter_mut().enumerate() {
                    let cols: Vec<u64> = (0..a).map(|i| parts[j * a + i][k]).collect();
                    *vk = interlace(&cols);
                }
                v
            })
            .collect();
        let label = match scramble {
            InterlacedScramble::None => SobolScramble::None,
            InterlacedScramble::Shift { seed } => SobolScramble::Shift { seed },
            InterlacedScramble::Lms { seed } => SobolScramble::Lms { seed },
        };
        let net = Sobol::from_parts(vectors.clone(), shift, Vec::new(), label);
        Ok(InterlacedSobol {
            alpha,
            vectors,
            net,
        })
    }

    /// The interlacing factor.
    pub fn alpha(&self) -> u32 {
        self.alpha
    }

    /// The generating matrices as columns: `matrices()[j][k]` is column `k` of output
    /// dimension `j`, a 64-bit fraction (row `r` is bit `63 − r`).
    pub fn matrices(&self) -> &[[u64; 64]] {
        &self.vectors
    }

    /// Coordinate `dim` of point `index` as a 64-bit fraction (its lowest bit is zero).
    #[inline]
    pub fn sample_bits(&self, index: u64, dim: usize) -> u64 {
        self.net.sample_bits(index, dim)
    }

    /// `f32` form of [`Sequence::fill`].
    pub fn fill_f32(&self, start: u64, out: &mut [f32]) {
        self.net.fill_f32(start, out);
    }
}

impl Sequence for InterlacedSobol {
    fn dims(&self) -> usize {
        self.net.dims()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        self.net.sample(index, dim)
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        self.net.sample_f32(index, dim)
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        self.net.point(index, out)
    }
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        self.net.point_f32(index, out)
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        self.net.fill(start, out)
    }
}
