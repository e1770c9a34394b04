//! The Monte Carlo baseline: independent uniform points from `rand`, behind the same trait.

use crate::scramble::derive_seed;
use crate::{Error, Result, Sequence};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// Independent uniform random points. Point `i` comes from a `rand` generator seeded by
/// `(seed, i)`, so random access and sequential generation give the same points.
///
/// ```
/// use sampling::{Random, Sequence};
/// let r = Random::new(3, 7).unwrap();
/// let x = r.sample(10, 2);
/// assert!((0.0..1.0).contains(&x));
/// assert_eq!(x, Random::new(3, 7).unwrap().sample(10, 2));
/// ```
#[derive(Clone, Debug)]
pub struct Random {
    dims: usize,
    seed: u64,
}

impl Random {
    /// Largest dimension accepted (a point of 2^20 coordinates is already 8 MiB).
    pub const MAX_DIMS: usize = 1 << 20;

    /// `dims`-dimensional random points with `seed`.
    pub fn new(dims: usize, seed: u64) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        if dims > Self::MAX_DIMS {
            return Err(Error::TooManyDimensions {
                what: "Random",
                requested: dims,
                max: Self::MAX_DIMS,
            });
        }
        Ok(Random { dims, seed })
    }

    /// Seeds the baseline from any `rand` generator.
    ///
    /// ```
    /// use rand::SeedableRng;
    /// let mut rng = rand::rngs::SmallRng::seed_from_u64(1);
    /// let r = sampling::Random::from_rng(2, &mut rng).unwrap();
    /// ```
    pub fn from_rng<R: Rng + ?Sized>(dims: usize, rng: &mut R) -> Result<Self> {
        Self::new(dims, rng.random())
    }

    #[inline]
    fn rng(&self, index: u64) -> SmallRng {
        SmallRng::seed_from_u64(derive_seed(self.seed, index))
    }
}

impl Sequence for Random {
    fn dims(&self) -> usize {
        self.dims
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        assert!(
            dim < self.dims,
            "dimension {dim} of a {}-D sequence",
            self.dims
        );
        let mut rng = self.rng(index);
        (0..dim).for_each(|_| {
            rng.random::<u64>();
        });
        rng.random::<f64>()
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        assert!(
            dim < self.dims,
            "dimension {dim} of a {}-D sequence",
            self.dims
        );
        let mut rng = self.rng(index);
        (0..dim).for_each(|_| {
            rng.random::<u64>();
        });
        rng.random::<f32>()
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        let mut rng = self.rng(index);
        for x in out {
            *x = rng.random::<f64>();
        }
    }
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        let mut rng = self.rng(index);
        for x in out {
            // One u64 per coordinate, as in `sample_f32`, so both paths agree.
            *x = rng.random::<f32>();
        }
    }
}
