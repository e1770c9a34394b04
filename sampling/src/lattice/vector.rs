//! Generating vectors of rank-1 lattice rules: the embedded Kuo–Nuyens vector, vectors
//! read from text, and Korobov vectors.
//!
//! The built-in vector is `kuo.lattice-33002-1024-1048576.9125` of F. Y. Kuo and
//! D. Nuyens (9,125 dimensions, an embedded rule good for every N = 2^m up to 2^20),
//! from F. Y. Kuo's lattice-rule pages ("Lattice rule generating vectors", UNSW) and as
//! distributed with QMCPy; it is built by the fast component-by-component method of
//! D. Nuyens and R. Cools, "Fast algorithms for component-by-component construction of
//! rank-1 lattice rules in shift-invariant reproducing kernel Hilbert spaces",
//! Math. Comp. 75 (2006) 903–920, extended to embedded rules by R. Cools, F. Y. Kuo and
//! D. Nuyens, SIAM J. Sci. Comput. 28 (2006) 2162–2188.

use crate::{Error, Result};

include!(concat!(env!("OUT_DIR"), "/kuo_lattice.rs"));

/// Dimensions of the built-in Kuo–Nuyens vector.
pub const KUO_DIMS: usize = 9125;
/// log2 of the largest point count the built-in vector is built for (2^20 points).
pub const KUO_LOG2_POINTS: u32 = 20;

/// A generating vector `z` and the largest point count it is meant for.
///
/// ```
/// use sampling::lattice::GeneratingVector;
/// let z = GeneratingVector::kuo();
/// assert_eq!(&z.components()[..5], &[1, 182667, 213731, 255351, 96013]);
/// assert_eq!(z.max_points(), 1 << 20);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratingVector {
    z: Vec<u64>,
    max_points: u64,
}

impl GeneratingVector {
    /// The built-in Kuo–Nuyens embedded vector (9,125 dimensions, up to 2^20 points).
    pub fn kuo() -> Self {
        GeneratingVector {
            z: KUO_LATTICE.iter().map(|&c| c as u64).collect(),
            max_points: 1 << KUO_LOG2_POINTS,
        }
    }

    /// A vector for rules of at most `max_points` points; each component must be
    /// coprime to `max_points` (odd, for the power-of-two counts of embedded rules), so
    /// that every one-dimensional projection is the full grid `{k / N}`.
    ///
    /// ```
    /// use sampling::lattice::GeneratingVector;
    /// assert!(GeneratingVector::new(vec![1, 5], 8).is_ok());
    /// assert!(GeneratingVector::new(vec![1, 4], 8).is_err());
    /// assert!(GeneratingVector::new(vec![], 8).is_err());
    /// ```
    pub fn new(z: Vec<u64>, max_points: u64) -> Result<Self> {
        if max_points == 0 {
            return Err(Error::ZeroPoints);
        }
        if z.is_empty() {
            return Err(Error::ZeroDimensions);
        }
        for (j, &c) in z.iter().enumerate() {
            if c == 0 {
                return Err(Error::InvalidParameter(format!(
                    "generating vector component {} is zero",
                    j + 1
                )));
            }
            if max_points > 1 && gcd(c, max_points) != 1 {
                return Err(Error::InvalidParameter(format!(
                    "generating vector component {} = {c} is not coprime to N = {max_points}{}",
                    j + 1,
                    if max_points.is_power_of_two() {
                        " (components of a base-2 rule must be odd)"
                    } else {
                        ""
                    }
                )));
            }
        }
        Ok(GeneratingVector { z, max_points })
    }

    /// Parses a vector from text: one positive integer per line; blank lines and lines
    /// starting with `#` are skipped, except a header `# max_points = N` that gives the
    /// point count the vector was built for (else `max_points` must be given).
    ///
    /// ```
    /// use sampling::lattice::GeneratingVector;
    /// let z = GeneratingVector::parse("# max_points = 1024\n1\n433\n", None).unwrap();
    /// assert_eq!(z.components(), &[1, 433]);
    /// assert_eq!(z.max_points(), 1024);
    /// assert!(GeneratingVector::parse("1\n2.5\n", Some(8)).is_err());
    /// assert!(GeneratingVector::parse("1\n3\n", None).is_err()); // no point count
    /// ```
    pub fn parse(text: &str, max_points: Option<u64>) -> Result<Self> {
        let mut header = None;
        let mut z = Vec::new();
        for (no, line) in text.lines().enumerate() {
            let line = line.trim();
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once('=')
                    && key.trim() == "max_points"
                {
                    header = Some(value.trim().parse::<u64>().map_err(|_| {
                        Error::InvalidParameter(format!(
                            "line {}: max_points '{}' is not a positive integer",
                            no + 1,
                            value.trim()
                        ))
                    })?);
                }
                continue;
            }
            if line.is_empty() {
                continue;
            }
            let c: u64 = line.parse().map_err(|_| {
                Error::InvalidParameter(format!(
                    "line {}: '{line}' is not a positive integer",
                    no + 1
                ))
            })?;
            z.push(c);
        }
        let n = max_points.or(header).ok_or_else(|| {
            Error::InvalidParameter(
                "the vector does not say how many points it is built for (a '# max_points = N' line)"
                    .to_string(),
            )
        })?;
        Self::new(z, n)
    }

    /// The Korobov vector `(1, a, a², …, a^{d−1}) mod n` for an `n`-point rule.
    ///
    /// ```
    /// use sampling::lattice::GeneratingVector;
    /// let z = GeneratingVector::korobov(3, 4, 16).unwrap();
    /// assert_eq!(z.components(), &[1, 3, 9, 11]);
    /// ```
    pub fn korobov(a: u64, dims: usize, n: u64) -> Result<Self> {
        if n < 2 {
            return Err(Error::InvalidParameter(format!(
                "a Korobov rule needs N >= 2 (got {n})"
            )));
        }
        let mut z = Vec::with_capacity(dims);
        let mut c = 1u64;
        for _ in 0..dims {
            z.push(c);
            c = ((c as u128 * a as u128) % n as u128) as u64;
        }
        Self::new(z, n)
    }

    /// The components `z_1 … z_d`.
    pub fn components(&self) -> &[u64] {
        &self.z
    }

    /// Dimensions available.
    pub fn dims(&self) -> usize {
        self.z.len()
    }

    /// The largest point count the vector is built for.
    pub fn max_points(&self) -> u64 {
        self.max_points
    }
}

/// Greatest common divisor.
pub(crate) fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}
