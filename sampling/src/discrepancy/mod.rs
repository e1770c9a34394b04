//! Discrepancy measures: how uniformly a point set fills the unit cube.
//!
//! * [`star_exact`], [`star_bounds`], [`star_discrepancy`]: the star discrepancy `D*`,
//!   exact (closed form in 1-D, an `O(N²)` sweep in 2-D, critical-grid enumeration in
//!   any dimension) or as a rigorous interval ([`StarDiscrepancy`]).
//! * [`l2_star`], [`centered`], [`wrap_around`], [`mixture`], [`symmetric`] and their
//!   `_squared` companions: the L2 discrepancies of Warnock and Hickernell (see [`l2`](mod@l2)
//!   for the formulas). **The plain functions return `D`, the `_squared` ones `D²`;**
//!   `scipy.stats.qmc.discrepancy` returns `D²` for CD/WD/MD but `D` for L2-star.
//! * [`L2Accumulator`]: an L2 discrepancy kept up to date while points are added.
//! * [`projections`]: the discrepancy of every `k`-dimensional coordinate projection,
//!   which is where the correlations of plain Halton in high dimension show.
//!
//! Every function takes a [`PointSet`], which checks its input once (no NaN, every
//! coordinate in `[0, 1]`, at least one point) and reports bad input as a
//! [`DiscrepancyError`].
//!
//! ```
//! use sampling::discrepancy::{PointSet, star_exact, centered_squared, l2_star};
//! let pts = [0.125, 0.625, 0.375, 0.125, 0.625, 0.875, 0.875, 0.375];
//! let p = PointSet::new(&pts, 2)?;
//! let star = star_exact(&p);
//! assert!(star.is_exact() && star.lower > 0.0);
//! assert!(centered_squared(&p) > 0.0 && l2_star(&p) > 0.0);
//! # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
//! ```

mod bracket;
mod error;
pub mod l2;
mod l2_kernel;
mod points;
mod star;
mod sum;

pub use bracket::{MAX_FRONTIER_BYTES, star_bounds};
pub use error::DiscrepancyError;
pub use l2::{
    L2Accumulator, L2Method, centered, centered_squared, l2, l2_squared, l2_star, l2_star_squared,
    mixture, mixture_squared, symmetric, symmetric_squared, wrap_around, wrap_around_squared,
};
pub use points::PointSet;
pub use star::{
    AnchoredBox, StarDiscrepancy, StarOptions, check_star_options, star_exact, star_exact_work,
};

/// The star discrepancy, exactly when that is affordable, else a bracketing interval.
///
/// Exact in one and two dimensions always, and in higher dimension when
/// [`star_exact_work`] is at most `options.exact_work_limit`; otherwise [`star_bounds`].
///
/// ```
/// use sampling::discrepancy::{star_discrepancy, PointSet, StarOptions};
/// let p = PointSet::new(&[0.1, 0.6, 0.3, 0.6, 0.1, 0.8, 0.9, 0.2, 0.5], 3)?;
/// let s = star_discrepancy(&p, &StarOptions::default());
/// assert!(s.is_exact());
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn star_discrepancy(points: &PointSet<'_>, options: &StarOptions) -> StarDiscrepancy {
    if points.dims() <= 2
        || star_exact_work(points.len(), points.dims()) <= options.exact_work_limit
    {
        star_exact(points)
    } else {
        star_bounds(points, options)
    }
}

/// Any of the measures of this module, by name (what the command line offers).
///
/// ```
/// use sampling::discrepancy::{Method, L2Method};
/// assert_eq!("star".parse::<Method>().unwrap(), Method::Star);
/// assert_eq!("l2-star".parse::<Method>().unwrap(), Method::L2(L2Method::L2Star));
/// assert!("cd".parse::<Method>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The star discrepancy `D*` (exact or bracketed).
    Star,
    /// One of the L2 discrepancies.
    L2(L2Method),
}

impl Method {
    /// The names `FromStr` accepts.
    pub const NAMES: [&'static str; 6] = [
        "star",
        "l2-star",
        "centered",
        "wrap-around",
        "mixture",
        "symmetric",
    ];

    /// The method's name.
    ///
    /// ```
    /// use sampling::discrepancy::{Method, L2Method};
    /// assert_eq!(Method::L2(L2Method::Mixture).name(), "mixture");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Method::Star => "star",
            Method::L2(m) => m.name(),
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = DiscrepancyError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.eq_ignore_ascii_case("star") {
            return Ok(Method::Star);
        }
        s.parse::<L2Method>()
            .map(Method::L2)
            .map_err(|_| DiscrepancyError::UnknownMethod(s.to_string()))
    }
}

/// The value of one measure: a star-discrepancy interval or an L2 value.
///
/// ```
/// use sampling::discrepancy::{measure, Method, L2Method, PointSet, StarOptions, Value};
/// let p = PointSet::new(&[0.25, 0.75], 1)?;
/// let v = measure(&p, Method::L2(L2Method::L2Star), false, &StarOptions::default());
/// assert!(matches!(v, Value::L2(x) if x > 0.0));
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A star discrepancy (exact or bracketed).
    Star(StarDiscrepancy),
    /// An L2 discrepancy (`D`, or `D²` if it was asked for squared).
    L2(f64),
}

impl Value {
    /// A single number: the L2 value, the exact star value, or the middle of a star interval.
    ///
    /// ```
    /// use sampling::discrepancy::Value;
    /// assert_eq!(Value::L2(0.5).point_estimate(), 0.5);
    /// ```
    pub fn point_estimate(&self) -> f64 {
        match self {
            Value::Star(s) => s.midpoint(),
            Value::L2(x) => *x,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Star(s) => s.fmt(f),
            Value::L2(x) => write!(f, "{x}"),
        }
    }
}

/// Computes `method` on `points`; `squared` asks the L2 measures for `D²` (it squares
/// the bounds of a star interval too).
///
/// ```
/// use sampling::discrepancy::{measure, Method, PointSet, StarOptions, Value};
/// let p = PointSet::new(&[0.25, 0.75], 1)?;
/// let v = measure(&p, Method::Star, false, &StarOptions::default());
/// assert_eq!(v.point_estimate(), 0.25);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn measure(
    points: &PointSet<'_>,
    method: Method,
    squared: bool,
    options: &StarOptions,
) -> Value {
    match method {
        Method::Star => {
            let mut s = star_discrepancy(points, options);
            if squared {
                s.lower *= s.lower;
                s.upper *= s.upper;
            }
            Value::Star(s)
        }
        Method::L2(m) => Value::L2(if squared {
            l2_squared(points, m)
        } else {
            l2(points, m)
        }),
    }
}

/// The discrepancy of one coordinate projection.
///
/// ```
/// use sampling::discrepancy::{projections, Method, PointSet, StarOptions};
/// let p = PointSet::new(&[0.1, 0.2, 0.3, 0.7, 0.8, 0.9], 3)?;
/// let all = projections(&p, Method::Star, 2, false, &StarOptions::default())?;
/// assert_eq!(all[0].dims, vec![0, 1]);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The coordinates kept, in increasing order.
    pub dims: Vec<usize>,
    /// The discrepancy of the projected set.
    pub value: Value,
}

/// The discrepancy of every projection of `points` onto `order` of its coordinates
/// (all `C(d, order)` subsets, in lexicographic order), computed in parallel.
///
/// Returns [`DiscrepancyError::InvalidParameter`] if `order` is 0 or exceeds the dimension.
///
/// ```
/// use sampling::discrepancy::{projections, Method, L2Method, PointSet, StarOptions};
/// let data: Vec<f64> = (0..40).map(|i| ((i * 7919) % 97) as f64 / 97.0).collect();
/// let p = PointSet::new(&data, 4)?;
/// let pr = projections(&p, Method::L2(L2Method::Centered), 2, false, &StarOptions::default())?;
/// assert_eq!(pr.len(), 6);
/// assert!(projections(&p, Method::Star, 5, false, &StarOptions::default()).is_err());
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn projections(
    points: &PointSet<'_>,
    method: Method,
    order: usize,
    squared: bool,
    options: &StarOptions,
) -> Result<Vec<Projection>, DiscrepancyError> {
    let d = points.dims();
    if order == 0 || order > d {
        return Err(DiscrepancyError::InvalidParameter(format!(
            "projection order {order} must be between 1 and the dimension {d}"
        )));
    }
    // C(d, order), saturating: refuse before enumerating an astronomical number of subsets.
    let count = (0..order).fold(1u128, |c, i| {
        c.saturating_mul((d - i) as u128) / (i as u128 + 1)
    });
    if count > MAX_PROJECTIONS as u128 {
        return Err(DiscrepancyError::InvalidParameter(format!(
            "{order}-dimensional projections of {d} dimensions number {count}, more than {MAX_PROJECTIONS}"
        )));
    }
    let subsets = combinations(d, order);
    use rayon::prelude::*;
    subsets
        .into_par_iter()
        .map(|dims| {
            let q = points.project(&dims)?;
            Ok(Projection {
                value: measure(&q, method, squared, options),
                dims,
            })
        })
        .collect()
}

/// Most projections [`projections`] computes in one call.
pub const MAX_PROJECTIONS: usize = 1 << 20;

/// All `k`-subsets of `0..n`, in lexicographic order.
fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut c: Vec<usize> = (0..k).collect();
    loop {
        out.push(c.clone());
        // advance the rightmost index that can still move
        let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
            return out;
        };
        c[i] += 1;
        for j in i + 1..k {
            c[j] = c[j - 1] + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_all_subsets() {
        assert_eq!(
            combinations(4, 2),
            vec![
                vec![0, 1],
                vec![0, 2],
                vec![0, 3],
                vec![1, 2],
                vec![1, 3],
                vec![2, 3]
            ]
        );
        assert_eq!(combinations(3, 3), vec![vec![0, 1, 2]]);
        assert_eq!(combinations(10, 3).len(), 120);
    }

    #[test]
    fn method_names_round_trip() {
        for name in Method::NAMES {
            assert_eq!(name.parse::<Method>().unwrap().name(), name);
        }
    }
}
