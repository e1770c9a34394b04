//! Skipping the first `k` points of a sequence (a remedy the literature uses against the
//! start-up correlation of high Halton bases, and a way to continue a sequence).

use crate::{Error, Result, Sequence};

/// `inner` with its first `k` points dropped: point `i` is `inner`'s point `i + k`.
/// Indices whose shifted index would pass `u64::MAX` are out of range (never wrapped).
///
/// ```
/// use sampling::{Halton, Skip, Sequence};
/// let s = Skip::new(Halton::new(2).unwrap(), 20).unwrap();
/// assert_eq!(s.sample(0, 1), Halton::new(2).unwrap().sample(20, 1));
/// assert!(s.get(u64::MAX, 0).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct Skip<S> {
    inner: S,
    k: u64,
}

impl<S: Sequence> Skip<S> {
    /// Drops the first `k` points of `inner`.
    pub fn new(inner: S, k: u64) -> Result<Self> {
        if let Some(len) = inner.len()
            && k >= len
        {
            return Err(Error::IndexOutOfRange { index: k, len });
        }
        Ok(Skip { inner, k })
    }

    /// The wrapped sequence.
    pub fn inner(&self) -> &S {
        &self.inner
    }
}

impl<S: Sequence> Sequence for Skip<S> {
    fn dims(&self) -> usize {
        self.inner.dims()
    }
    fn len(&self) -> Option<u64> {
        match (self.inner.len(), self.k) {
            (Some(len), k) => Some(len - k),
            (None, 0) => None,
            (None, k) => Some(u64::MAX - k + 1),
        }
    }
    #[inline]
    fn sample(&self, index: u64, dim: usize) -> f64 {
        self.inner.sample(index.wrapping_add(self.k), dim)
    }
    #[inline]
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        self.inner.sample_f32(index.wrapping_add(self.k), dim)
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        self.inner.point(index.wrapping_add(self.k), out)
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        self.inner.fill(start.wrapping_add(self.k), out)
    }
}
