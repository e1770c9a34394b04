//! The typed errors of the discrepancy module.

use thiserror::Error;

/// What can go wrong when building a point set or asking for a discrepancy.
///
/// Every variant names the offending point (0-based, in input order) and coordinate,
/// so a caller reading a file can translate it to a line number.
///
/// ```
/// use sampling::discrepancy::{DiscrepancyError, PointSet};
/// let err = PointSet::new(&[0.5, 1.5], 2).unwrap_err();
/// assert_eq!(err, DiscrepancyError::NotInUnitCube { point: 0, dim: 1, value: 1.5 });
/// assert!(matches!(PointSet::new(&[], 2), Err(DiscrepancyError::EmptySet)));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DiscrepancyError {
    /// A discrepancy needs at least one point.
    #[error("the point set is empty (a discrepancy needs at least one point)")]
    EmptySet,
    /// Points need at least one coordinate.
    #[error("points need at least one coordinate (got dimension 0)")]
    ZeroDimensions,
    /// A flat row-major buffer whose length is not a multiple of the dimension.
    #[error("a buffer of {len} numbers does not hold whole points of dimension {dims}")]
    LengthNotMultiple {
        /// Length of the buffer.
        len: usize,
        /// Dimension asked for.
        dims: usize,
    },
    /// A coordinate that is not a number.
    #[error("point {point}, coordinate {dim} is NaN")]
    NaN {
        /// Index of the point (0-based).
        point: usize,
        /// Index of the coordinate (0-based).
        dim: usize,
    },
    /// A coordinate outside the closed unit interval `[0, 1]`.
    #[error("point {point}, coordinate {dim} is {shown}, outside the unit cube [0, 1]", shown = crate::float::Shown(*value))]
    NotInUnitCube {
        /// Index of the point (0-based).
        point: usize,
        /// Index of the coordinate (0-based).
        dim: usize,
        /// The offending value.
        value: f64,
    },
    /// A point whose dimension differs from the set's.
    #[error("point {point} has {found} coordinates, but the set has dimension {expected}")]
    MixedDimensions {
        /// Index of the point (0-based).
        point: usize,
        /// The set's dimension.
        expected: usize,
        /// The point's number of coordinates.
        found: usize,
    },
    /// A parameter outside its valid range (projection order, budget, ...).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// An unknown method name (see [`crate::discrepancy::Method::NAMES`]).
    #[error("unknown discrepancy method '{0}' (expected one of: {list})", list = crate::discrepancy::Method::NAMES.join(", "))]
    UnknownMethod(String),
}
