//! The one trait every point sequence implements.

pub mod kind;
pub mod random;
pub mod skip;

use crate::{Error, Result};

/// A (quasi-)random sequence of points in the unit cube `[0,1)^d`.
///
/// Every sequence answers random-access queries by `u64` index (index 0 first) and
/// fills blocks of consecutive points quickly; scramblings and randomisations are
/// policies inside the implementors, so code that consumes points (an integrator,
/// a renderer) is written once against this trait.
///
/// All outputs are strictly inside `[0,1)`, in `f64` and in `f32`: a value whose
/// correct rounding would be `1.0` is returned as the largest float below one.
///
/// ```
/// use sampling::{Halton, Sequence};
/// let h = Halton::new(2).unwrap();
/// assert_eq!(h.sample(1, 0), 0.5);
/// assert_eq!(h.sample(1, 1), 1.0 / 3.0);
/// let mut p = [0.0; 2];
/// h.point(3, &mut p);
/// assert_eq!(p, [0.75, 1.0 / 9.0]);
/// ```
pub trait Sequence: Send + Sync {
    /// Number of coordinates of each point.
    fn dims(&self) -> usize;

    /// Number of points for finite point sets (Hammersley), `None` for infinite sequences.
    fn len(&self) -> Option<u64> {
        None
    }

    /// Whether the set is empty (never, for the sequences of this crate).
    fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// Coordinate `dim` of point `index`, as `f64`.
    ///
    /// # Panics
    /// If `dim >= self.dims()` (like slice indexing; [`Sequence::get`] checks instead).
    /// For finite sets the index is taken modulo [`Sequence::len`].
    fn sample(&self, index: u64, dim: usize) -> f64;

    /// Coordinate `dim` of point `index`, as `f32` (rounded from the exact value, not from the `f64`).
    ///
    /// # Panics
    /// If `dim >= self.dims()`.
    fn sample_f32(&self, index: u64, dim: usize) -> f32;

    /// Checked form of [`Sequence::sample`]: a typed error instead of a panic.
    ///
    /// ```
    /// use sampling::{Halton, Sequence, Error};
    /// let h = Halton::new(3).unwrap();
    /// assert!(matches!(h.get(0, 3), Err(Error::DimensionOutOfRange { dim: 3, dims: 3 })));
    /// ```
    fn get(&self, index: u64, dim: usize) -> Result<f64> {
        if dim >= self.dims() {
            return Err(Error::DimensionOutOfRange {
                dim,
                dims: self.dims(),
            });
        }
        if let Some(len) = self.len()
            && index >= len
        {
            return Err(Error::IndexOutOfRange { index, len });
        }
        Ok(self.sample(index, dim))
    }

    /// Writes the first `out.len()` coordinates of point `index` into `out`.
    ///
    /// # Panics
    /// If `out.len() > self.dims()`.
    fn point(&self, index: u64, out: &mut [f64]) {
        for (dim, x) in out.iter_mut().enumerate() {
            *x = self.sample(index, dim);
        }
    }

    /// `f32` form of [`Sequence::point`].
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        for (dim, x) in out.iter_mut().enumerate() {
            *x = self.sample_f32(index, dim);
        }
    }

    /// Fills `out` (row-major, `dims()` values per point) with the points
    /// `start, start + 1, …`; `out.len()` must be a multiple of `dims()`.
    ///
    /// Implementors override this with their fast sequential algorithm (Gray code
    /// for Sobol, digit odometers for Halton); the result equals random access.
    fn fill(&self, start: u64, out: &mut [f64]) {
        let d = self.dims();
        for (k, row) in out.chunks_exact_mut(d).enumerate() {
            self.point(start.wrapping_add(k as u64), row);
        }
    }

    /// Collects the points `start..start + count` as rows.
    ///
    /// ```
    /// use sampling::{Sobol, Sequence};
    /// let s = Sobol::new(2).unwrap();
    /// let pts = s.points(0, 4);
    /// assert_eq!(pts[1], vec![0.5, 0.5]);
    /// ```
    fn points(&self, start: u64, count: usize) -> Vec<Vec<f64>> {
        let d = self.dims();
        let mut flat = vec![0.0; count * d];
        self.fill(start, &mut flat);
        flat.chunks_exact(d).map(|r| r.to_vec()).collect()
    }

    /// An iterator over the points from `start` on, each as a `Vec<f64>`.
    ///
    /// ```
    /// use sampling::{VanDerCorput, Sequence};
    /// let firsts: Vec<f64> = VanDerCorput::new(2).unwrap().sample_iter(1).take(3).map(|p| p[0]).collect();
    /// assert_eq!(firsts, [0.5, 0.25, 0.75]);
    /// ```
    fn sample_iter(&self, start: u64) -> SampleIter<'_, Self>
    where
        Self: Sized,
    {
        SampleIter {
            seq: self,
            next: Some(start),
        }
    }
}

/// Iterator returned by [`Sequence::sample_iter`]; ends after index `u64::MAX`
/// (or after the last point of a finite set) instead of wrapping.
#[derive(Debug)]
pub struct SampleIter<'a, S: Sequence> {
    seq: &'a S,
    next: Option<u64>,
}

impl<S: Sequence> Iterator for SampleIter<'_, S> {
    type Item = Vec<f64>;
    fn next(&mut self) -> Option<Vec<f64>> {
        let i = self.next?;
        if let Some(len) = self.seq.len()
            && i >= len
        {
            self.next = None;
            return None;
        }
        self.next = i.checked_add(1);
        let mut p = vec![0.0; self.seq.dims()];
        self.seq.point(i, &mut p);
        Some(p)
    }
}

impl<S: Sequence + ?Sized> Sequence for Box<S> {
    fn dims(&self) -> usize {
        (**self).dims()
    }
    fn len(&self) -> Option<u64> {
        (**self).len()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        (**self).sample(index, dim)
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        (**self).sample_f32(index, dim)
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        (**self).point(index, out)
    }
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        (**self).point_f32(index, out)
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        (**self).fill(start, out)
    }
}

impl<S: Sequence + ?Sized> Sequence for std::sync::Arc<S> {
    fn dims(&self) -> usize {
        (**self).dims()
    }
    fn len(&self) -> Option<u64> {
        (**self).len()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        (**self).sample(index, dim)
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        (**self).sample_f32(index, dim)
    }
    fn point(&self, index: u64, out: &mut [f64]) {
        (**self).point(index, out)
    }
    fn point_f32(&self, index: u64, out: &mut [f32]) {
        (**self).point_f32(index, out)
    }
    fn fill(&self, start: u64, out: &mut [f64]) {
        (**self).fill(start, out)
    }
}
