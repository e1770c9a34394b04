//! A validated point set: the input every discrepancy function takes.

use super::DiscrepancyError;
use std::borrow::Cow;

/// `N` points of dimension `d` in the closed unit cube `[0,1]^d`, stored row-major
/// (point `i` is `data[i*d .. (i+1)*d]`), checked once on construction so the
/// measures themselves cannot fail.
///
/// ```
/// use sampling::discrepancy::PointSet;
/// let p = PointSet::new(&[0.0, 0.5, 0.25, 0.75], 2)?;
/// assert_eq!((p.len(), p.dims()), (2, 2));
/// assert_eq!(p.point(1), &[0.25, 0.75]);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet<'a> {
    data: Cow<'a, [f64]>,
    dims: usize,
}

fn validate(data: &[f64], dims: usize) -> Result<(), DiscrepancyError> {
    if dims == 0 {
        return Err(DiscrepancyError::ZeroDimensions);
    }
    // (not `is_multiple_of`, which is newer than the workspace's rust-version 1.85)
    if data.len() / dims * dims != data.len() {
        return Err(DiscrepancyError::LengthNotMultiple {
            len: data.len(),
            dims,
        });
    }
    if data.is_empty() {
        return Err(DiscrepancyError::EmptySet);
    }
    for (k, &v) in data.iter().enumerate() {
        let (point, dim) = (k / dims, k % dims);
        if v.is_nan() {
            return Err(DiscrepancyError::NaN { point, dim });
        }
        if !(0.0..=1.0).contains(&v) {
            return Err(DiscrepancyError::NotInUnitCube {
                point,
                dim,
                value: v,
            });
        }
    }
    Ok(())
}

impl<'a> PointSet<'a> {
    /// Borrows a row-major buffer of points of dimension `dims`, after checking it:
    /// `dims > 0`, whole points, at least one point, every coordinate a number in `[0, 1]`.
    ///
    /// ```
    /// use sampling::discrepancy::{PointSet, DiscrepancyError};
    /// assert!(PointSet::new(&[0.1, 0.2, 0.3], 1).is_ok());
    /// assert_eq!(
    ///     PointSet::new(&[0.1, f64::NAN], 1).unwrap_err(),
    ///     DiscrepancyError::NaN { point: 1, dim: 0 }
    /// );
    /// ```
    pub fn new(data: &'a [f64], dims: usize) -> Result<Self, DiscrepancyError> {
        validate(data, dims)?;
        Ok(PointSet {
            data: Cow::Borrowed(data),
            dims,
        })
    }

    /// Takes ownership of a row-major buffer (same checks as [`PointSet::new`]).
    ///
    /// ```
    /// use sampling::discrepancy::PointSet;
    /// let p = PointSet::from_vec(vec![0.5; 6], 3)?;
    /// assert_eq!(p.len(), 2);
    /// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
    /// ```
    pub fn from_vec(data: Vec<f64>, dims: usize) -> Result<PointSet<'static>, DiscrepancyError> {
        validate(&data, dims)?;
        Ok(PointSet {
            data: Cow::Owned(data),
            dims,
        })
    }

    /// Builds a set from rows, which must all have the same length.
    ///
    /// ```
    /// use sampling::discrepancy::{PointSet, DiscrepancyError};
    /// let p = PointSet::from_rows(vec![vec![0.1, 0.2], vec![0.3, 0.4]])?;
    /// assert_eq!(p.dims(), 2);
    /// let bad = PointSet::from_rows(vec![vec![0.1, 0.2], vec![0.3]]).unwrap_err();
    /// assert_eq!(bad, DiscrepancyError::MixedDimensions { point: 1, expected: 2, found: 1 });
    /// # Ok::<(), DiscrepancyError>(())
    /// ```
    pub fn from_rows<R, I>(rows: I) -> Result<PointSet<'static>, DiscrepancyError>
    where
        R: AsRef<[f64]>,
        I: IntoIterator<Item = R>,
    {
        let mut data = Vec::new();
        let mut dims = None;
        for (i, row) in rows.into_iter().enumerate() {
            let row = row.as_ref();
            match dims {
                None => dims = Some(row.len()),
                Some(d) if d != row.len() => {
                    return Err(DiscrepancyError::MixedDimensions {
                        point: i,
                        expected: d,
                        found: row.len(),
                    });
                }
                Some(_) => {}
            }
            data.extend_from_slice(row);
        }
        match dims {
            None => Err(DiscrepancyError::EmptySet),
            Some(d) => PointSet::from_vec(data, d),
        }
    }

    /// Internal constructor for data already known to be valid (projections).
    pub(crate) fn trusted(data: Vec<f64>, dims: usize) -> PointSet<'static> {
        debug_assert!(validate(&data, dims).is_ok());
        PointSet {
            data: Cow::Owned(data),
            dims,
        }
    }

    /// Number of points `N` (at least one).
    ///
    /// ```
    /// # use sampling::discrepancy::PointSet;
    /// assert_eq!(PointSet::new(&[0.5; 4], 2).unwrap().len(), 2);
    /// ```
    pub fn len(&self) -> usize {
        self.data.len() / self.dims
    }

    /// Always `false`: a [`PointSet`] holds at least one point.
    ///
    /// ```
    /// # use sampling::discrepancy::PointSet;
    /// assert!(!PointSet::new(&[0.5], 1).unwrap().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Dimension `d` of the points.
    ///
    /// ```
    /// # use sampling::discrepancy::PointSet;
    /// assert_eq!(PointSet::new(&[0.5; 6], 3).unwrap().dims(), 3);
    /// ```
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The coordinates of point `i`.
    ///
    /// # Panics
    /// If `i >= self.len()`, like slice indexing.
    ///
    /// ```
    /// # use sampling::discrepancy::PointSet;
    /// let p = PointSet::new(&[0.1, 0.2, 0.3, 0.4], 2).unwrap();
    /// assert_eq!(p.point(0), &[0.1, 0.2]);
    /// ```
    pub fn point(&self, i: usize) -> &[f64] {
        &self.data[i * self.dims..(i + 1) * self.dims]
    }

    /// The row-major buffer.
    ///
    /// ```
    /// # use sampling::discrepancy::PointSet;
    /// let p = PointSet::new(&[0.1, 0.2], 1).unwrap();
    /// assert_eq!(p.as_slice(), &[0.1, 0.2]);
    /// ```
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Coordinate `k` of every point, as one contiguous column.
    #[cfg(test)]
    pub(crate) fn column(&self, k: usize) -> Vec<f64> {
        self.data
            .iter()
            .skip(k)
            .step_by(self.dims)
            .copied()
            .collect()
    }

    /// The projection onto the coordinates `dims` (in that order).
    ///
    /// Returns [`DiscrepancyError::InvalidParameter`] if `dims` is empty or names a
    /// coordinate past the set's dimension.
    ///
    /// ```
    /// use sampling::discrepancy::PointSet;
    /// let p = PointSet::new(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 3)?;
    /// let q = p.project(&[2, 0])?;
    /// assert_eq!(q.as_slice(), &[0.3, 0.1, 0.6, 0.4]);
    /// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
    /// ```
    pub fn project(&self, dims: &[usize]) -> Result<PointSet<'static>, DiscrepancyError> {
        if dims.is_empty() {
            return Err(DiscrepancyError::InvalidParameter(
                "a projection needs at least one coordinate".into(),
            ));
        }
        if let Some(&bad) = dims.iter().find(|&&k| k >= self.dims) {
            return Err(DiscrepancyError::InvalidParameter(format!(
                "coordinate {bad} is outside the set's {} dimensions",
                self.dims
            )));
        }
        let mut data = Vec::with_capacity(self.len() * dims.len());
        for i in 0..self.len() {
            let p = self.point(i);
            data.extend(dims.iter().map(|&k| p[k]));
        }
        Ok(PointSet::trusted(data, dims.len()))
    }
}
