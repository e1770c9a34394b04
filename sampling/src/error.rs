//! Typed errors for every constructor and checked accessor of the crate.

use thiserror::Error;

/// What can go wrong when building or querying a sequence.
///
/// ```
/// use sampling::{Halton, Error};
/// assert!(matches!(Halton::new(0), Err(Error::ZeroDimensions)));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Error {
    /// A sequence needs at least one dimension.
    #[error("a sequence needs at least one dimension (got 0)")]
    ZeroDimensions,
    /// More dimensions than the construction's table holds.
    #[error("{what} supports at most {max} dimensions (asked for {requested})")]
    TooManyDimensions {
        /// Which construction refused.
        what: &'static str,
        /// Dimensions asked for.
        requested: usize,
        /// The table's size.
        max: usize,
    },
    /// A radical-inverse base must be a prime ≥ 2.
    #[error("base {0} is not a prime (radical inverses need a prime base ≥ 2)")]
    NotPrime(u64),
    /// A point set or estimate needs at least one point.
    #[error("a point set needs at least one point (got N = 0)")]
    ZeroPoints,
    /// An index outside a finite point set (or past what the construction can represent).
    #[error("index {index} is outside the point set of {len} points")]
    IndexOutOfRange {
        /// The index asked for.
        index: u64,
        /// The number of points the set has.
        len: u64,
    },
    /// More points than a construction is built for (a lattice generating vector's N).
    #[error("{requested} points is past the {max} points the generating vector is built for")]
    TooManyPoints {
        /// Points asked for (start + count).
        requested: u64,
        /// The construction's limit.
        max: u64,
    },
    /// A coordinate index past the sequence's dimension.
    #[error("dimension {dim} is outside the sequence's {dims} dimensions")]
    DimensionOutOfRange {
        /// The coordinate asked for.
        dim: usize,
        /// Dimensions the sequence has.
        dims: usize,
    },
    /// An unknown sequence name (see [`crate::SequenceKind`]).
    #[error("unknown sequence '{0}' (expected one of: {list})", list = crate::SequenceKind::NAMES.join(", "))]
    UnknownSequence(String),
    /// A parameter outside its valid range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// An allocation the computation needs failed (the process's memory limit, or the
    /// machine's memory): reported instead of the abort of a failed `Vec` growth.
    #[error("cannot allocate {bytes} bytes for {what}")]
    OutOfMemory {
        /// What the memory was for.
        what: &'static str,
        /// The size of the failed allocation.
        bytes: u64,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
