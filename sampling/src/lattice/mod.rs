//! Rank-1 lattice rules: points `frac(k · z / N)` for a generating vector `z`.
//!
//! Three orders of the same points:
//! - [`LatticeOrder::RadicalInverse`] (extensible): point `i` is `frac(φ₂(i) · z)`, with
//!   φ₂ the base-2 radical inverse, so every prefix of 2^m points is the full lattice
//!   `{frac(k z / 2^m)}` (Hickernell, Hong, L'Ecuyer and Lemieux, "Extensible lattice
//!   sequences for quasi-Monte Carlo quadrature", SIAM J. Sci. Comput. 22 (2000)).
//! - [`LatticeOrder::Gray`]: point `n` is the radical-inverse point of index
//!   `n ^ (n >> 1)`; consecutive points differ by one term `± z / 2^(k+1)`, so
//!   sequential generation is one addition per coordinate. Prefixes of 2^m points are
//!   the same sets as in radical-inverse order.
//! - [`LatticeOrder::Natural`] for a fixed `N`: point `i` is `frac(i · z / N)`.
//!
//! Exactness: in the first two orders φ₂(i) is the 64-bit binary fraction
//! `reverse_bits(i) / 2^64`, so `frac(φ₂(i) · z)` is exactly the wrapping product
//! `reverse_bits(i) · z` read as a 64-bit fraction — every `u64` index gets its exact
//! point `k / 2^64`, rounded once to `f64` or `f32`. Natural order for a non-power-of-two
//! `N` rounds the exact rational `k / N` once, by integer arithmetic.
//!
//! Randomisation: a random shift modulo one (a 64-bit fraction per coordinate, so the
//! shifted point is still exact), and the tent (baker's) transform `1 − |2x − 1|`,
//! which makes a lattice rule integrate non-periodic smooth functions at the periodic
//! rate (Hickernell 2002).

mod cbc;
mod vector;

pub use cbc::{
    CBC_MAX_POINTS, CbcRule, Weights, cbc, cbc_brute_force, cbc_bytes, worst_case_error,
};
pub use vector::{GeneratingVector, KUO_DIMS, KUO_LOG2_POINTS};

use crate::float::{ONE_MINUS_EPSILON, fixed_to_f32, fixed_to_f64, round_ratio};
use crate::scramble::derive_seed;
use crate::{Error, Result, Sequence};

/// The order in which a lattice's points are enumerated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LatticeOrder {
    /// Extensible order: point `i` is `frac(φ₂(i) z)`.
    #[default]
    RadicalInverse,
    /// Gray-code order: point `n` is the radical-inverse point of `n ^ (n >> 1)`.
    Gray,
    /// Fixed-`N` order: point `i` is `frac(i z / N)`; a finite set of `points` points.
    Natural {
        /// The rule's `N`.
        points: u64,
    },
}

/// A rank-1 lattice rule (see the module documentation).
///
/// ```
/// use sampling::{Lattice, Sequence};
/// use sampling::lattice::{GeneratingVector, LatticeOrder};
/// let l = Lattice::new(2).unwrap(); // Kuo–Nuyens vector (1, 182667, …)
/// assert_eq!(l.sample(1, 1), 0.5);
/// assert_eq!(l.sample(2, 1), (182667.0 / 4.0) % 1.0);
/// let z = GeneratingVector::new(vec![1, 3], 5).unwrap();
/// let fib = Lattice::from_vector(&z, 2, LatticeOrder::Natural { points: 5 }).unwrap();
/// assert_eq!(fib.sample(2, 1), 1.0 / 5.0); // frac(2 · 3 / 5)
/// ```
#[derive(Clone, Debug)]
pub struct Lattice {
    z: Vec<u64>,
    order: LatticeOrder,
    max_points: u64,
    /// `z_j · 2^(64 − m)` for natural order with `N = 2^m`: one step of `i`.
    step: Vec<u64>,
    shift: Vec<u64>,
    tent: bool,
}

impl Lattice {
    /// The built-in Kuo–Nuyens lattice in `dims` dimensions, radical-inverse order,
    /// unshifted (point 0 is the origin).
    pub fn new(dims: usize) -> Result<Self> {
        Self::from_vector(&GeneratingVector::kuo(), dims, LatticeOrder::RadicalInverse)
    }

    /// The lattice of the first `dims` components of `vector`, in `order`.
    ///
    /// Natural order needs `points ≤ vector.max_points()` and components coprime to it.
    pub fn from_vector(
        vector: &GeneratingVector,
        dims: usize,
        order: LatticeOrder,
    ) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if dims > vector.dims() {
            return Err(Error::TooManyDimensions {
                what: "this lattice generating vector",
                requested: dims,
                max: vector.dims(),
            });
        }
        let z = vector.components()[..dims].to_vec();
        let mut step = Vec::new();
        if let LatticeOrder::Natural { points } = order {
            // Validates the components against this N (non-zero, coprime).
            GeneratingVector::new(z.clone(), points)?;
            if points > vector.max_points() {
                return Err(Error::TooManyPoints {
                    requested: points,
                    max: vector.max_points(),
                });
            }
            if points.is_power_of_two() {
                let m = points.trailing_zeros();
                step = z
                    .iter()
                    .map(|&c| if m == 0 { 0 } else { (c % points) << (64 - m) })
                    .collect();
            }
        } else if !vector.max_points().is_power_of_two() {
            return Err(Error::InvalidParameter(format!(
                "an extensible (radical-inverse or Gray) lattice needs a vector for N = 2^m points (this one is for N = {})",
                vector.max_points()
            )));
        }
        Ok(Lattice {
            shift: vec![0; dims],
            z,
            order,
            max_points: vector.max_points(),
            step,
            tent: false,
        })
    }

    /// The same lattice shifted modulo one by a seeded random vector.
    ///
    /// ```
    /// use sampling::{Lattice, Sequence};
    /// let l = Lattice::new(3).unwrap().shifted(7);
    /// assert_ne!(l.sample(0, 0), 0.0);
    /// ```
    pub fn shifted(mut self, seed: u64) -> Self {
        for (j, s) in self.shift.iter_mut().enumerate() {
            *s = derive_seed(seed ^ 0x1a77_1ce5, j as u64);
        }
        self
    }

    /// The same lattice with the tent (baker's) transform `x ↦ 1 − |2x − 1|` applied
    /// after the shift.
    ///
    /// ```
    /// use sampling::{Lattice, Sequence};
    /// let l = Lattice::new(2).unwrap().with_tent();
    /// assert_eq!(l.sample(2, 0), 0.5); // φ₂(2) = 1/4 ↦ 1/2
    /// ```
    pub fn with_tent(mut self) -> Self {
        self.tent = true;
        self
    }

    /// The order in use.
    pub fn order(&self) -> LatticeOrder {
        self.order
    }

    /// The generating vector's components in use.
    pub fn components(&self) -> &[u64] {
        &self.z
    }

    /// The number of points the generating vector is built for: the extensible orders
    /// give the designed quality for every prefix of 2^m ≤ this many points.
    pub fn max_points(&self) -> u64 {
        self.max_points
    }

    /// Checks that the points `start..start + count` stay within what the generating
    /// vector is built for (past it, the points exist but carry no quality guarantee).
    ///
    /// ```
    /// use sampling::{Lattice, Error};
    /// let l = Lattice::new(2).unwrap();
    /// assert!(l.check_points(0, 1 << 20).is_ok());
    /// assert!(matches!(l.check_points(1, 1 << 20), Err(Error::TooManyPoints { .. })));
    /// ```
    pub fn check_points(&self, start: u64, count: u64) -> Result<()> {
        let limit = match self.order {
            LatticeOrder::Natural { points } => points,
            _ => self.max_points,
        };
        match start.checked_add(count) {
            Some(end) if end <= limit => Ok(()),
            _ => Err(Error::TooManyPoints {
                requested: start.saturating_add(count),
                max: limit,
            }),
        }
    }

    /// Coordinate `dim` of point `index` as a 64-bit fraction, for every order whose
    /// denominator is a power of two; `None` for natural order with another `N`.
    #[inline(always)]
    fn bits(&self, index: u64, dim: usize) -> Option<u64> {
        let x = match self.order {
            LatticeOrder::RadicalInverse => index.reverse_bits().wrapping_mul(self.z[dim]),
            LatticeOrder::Gray => (index ^ (index >> 1))
                .reverse_bits()
                .wrapping_mul(self.z[dim]),
            LatticeOrder::Natural { .. } => {
                let step = *self.step.get(dim)?;
                index.wrapping_mul(step)
            }
        };
        Some(self.finish(x, dim))
    }

    #[inline(always)]
    fn finish(&self, x: u64, dim: usize) -> u64 {
        let x = x.wrapping_add(self.shift[dim]);
        if self.tent { tent_bits(x) } else { x }
    }

    /// The exact rational `(num, den)` of a natural-order coordinate with `N` not a
    /// power of two: `den = N · 2^b`, with the shift kept to `b` bits (`b = 64` for
    /// `N < 2^22`; fewer for larger `N`, so that `den < 2^87` as the rounding needs).
    fn rational(&self, index: u64, dim: usize, n: u64) -> (u128, u128) {
        let b = 64.min(86 - (64 - n.leading_zeros()));
        let den = (n as u128) << b;
        let k = ((index % n) as u128 * (self.z[dim] % n) as u128) % n as u128;
        let shift = (self.shift[dim] >> (64 - b)) as u128;
        let mut num = (k << b) + shift * n as u128;
        if num >= den {
            num -= den;
        }
        if self.tent {
            num = if num < den / 2 {
                2 * num
            } else {
                2 * (den - num)
            };
        }
        (num, den)
    }

    fn rational_f64(&self, index: u64, dim: usize, mantissa: u32) -> f64 {
        let LatticeOrder::Natural { points } = self.order else {
            return 0.0;
        };
        let (num, den) = self.rational(index, dim, points);
        if num >= den {
            // The tent's image of 1/2 is one: keep the half-open cube.
            return if mantissa == 24 {
                crate::float::ONE_MINUS_EPSILON_F32 as f64
            } else {
                ONE_MINUS_EPSILON
            };
        }
        round_ratio(num, den, mantissa)
    }

    #[inline(always)]
    fn step_fill<T: Copy>(&self, start: u64, out: &mut [T], emit: impl Fn(u64) -> T) {
        let d = self.z.len();
        let mut index = start;
        let mut state: Vec<u64> = match self.order {
            LatticeOrder::RadicalInverse => Vec::new(),
            LatticeOrder::Gray => self
                .z
                .iter()
                .map(|&c| (start ^ (start >> 1)).reverse_bits().wrapping_mul(c))
                .collect(),
            LatticeOrder::Natural { .. } => {
                self.step.iter().map(|&s| start.wrapping_mul(s)).collect()
            }
        };
        for (n, row) in out.chunks_exact_mut(d).enumerate() {
            if n > 0 {
                let Some(i) = index.checked_add(1) else { break };
                match self.order {
                    LatticeOrder::RadicalInverse => {}
                    LatticeOrder::Gray => {
                        // Gray code of i differs from that of i − 1 in bit k.
                        let k = i.trailing_zeros();
                        let set = ((i ^ (i >> 1)) >> k) & 1 == 1;
                        for (s, &c) in state.iter_mut().zip(&self.z) {
                            let delta = c.wrapping_shl(63 - k);
                            *s = if set {
                                s.wrapping_add(delta)
                            } else {
                                s.wrapping_sub(delta)
                            };
                        }
                    }
                    LatticeOrder::Natural { .. } => {
                        for (s, &c) in state.iter_mut().zip(&self.step) {
                            *s = s.wrapping_add(c);
                        }
                    }
                }
                index = i;
            }
            if self.order == LatticeOrder::RadicalInverse {
                let r = index.reverse_bits();
                for (j, (o, &c)) in row.iter_mut().zip(&self.z).enumerate() {
                    *o = emit(self.finish(r.wrapping_mul(c), j));
                }
            } else {
                for (j, (o, &s)) in row.iter_mut().zip(&state).enumerate() {
                    *o = emit(self.finish(s, j));
                }
            }
        }
    }

    /// Whether every coordinate is a 64-bit fraction (all but non-power-of-two natural order).
    fn is_binary(&self) -> bool {
        !matches!(self.order, LatticeOrder::Natural { points } if !points.is_power_of_two())
    }

    /// `f32` form of [`Sequence::fill`].
    pub fn fill_f32(&self, start: u64, out: &mut [f32]) {
        if self.is_binary() {
            self.step_fill(start, out, fixed_to_f32);
        } else {
            for (k, row) in out.chunks_exact_mut(self.z.len()).enumerate() {
                self.point_f32(start.wrapping_add(k as u64), row);
            }
        }
    }
}

/// The tent transform on a 64-bit fraction; the image of 1/2 (which is 1) saturates
/// to the largest fraction below one.
#[inline(always)]
fn tent_bits(x: u64) -> u64 {
    if x < 1 << 63 {
        x << 1
    } else if x == 1 << 63 {
        u64::MAX
    } else {
        x.wrapping_neg() << 1
    }
}

impl Sequence for Lattice {
    fn dims(&self) -> usize {
        self.z.len()
    }
    fn len(&self) -> Option<u64> {
        match self.order {
            LatticeOrder::Natural { points } => Some(points),
            _ => None,
        }
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        assert!(
            dim < self.z.len(),
            "dimension {dim} of a {}-D lattice",
            self.z.len()
        );
        match self.bits(index, dim) {
            Some(b) => fixed_to_f64(b),
            None => self.rational_f64(index, dim, 53),
        }
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        assert!(
            dim < self.z.len(),
            "dimension {dim} of a {}-D lattice",
            self.z.len()
        );
        match self.bits(index, dim) {
            Some(b) => fixed_to_f32(b),
            None => self.rational_f64(index, dim, 24) as f32,
        }
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        if self.is_binary() {
            self.step_fill(start, out, fixed_to_f64);
        } else {
            for (k, row) in out.chunks_exact_mut(self.z.len()).enumerate() {
                self.point(start.wrapping_add(k as u64), row);
            }
        }
    }
}
