//! The L2 discrepancies: L2-star (Warnock), centered, wrap-around, mixture, symmetric.
//!
//! All five are *kernel discrepancies* (Hickernell 1998): with a kernel `K(x, y) = ∏ₖ k(xₖ, yₖ)`,
//!
//! ```text
//! D²(P) = ∫∫ K(x,y) dx dy − (2/N) Σᵢ ∫ K(xᵢ, y) dy + (1/N²) Σᵢ Σⱼ K(xᵢ, xⱼ)
//! ```
//!
//! and the per-coordinate kernels are (`u = |x − y|`, `a = |x − ½|`, `b = |y − ½|`):
//!
//! | method | `k(x, y)` | `∫ k(x, y) dy` | `∫∫ k` |
//! |---|---|---|---|
//! | L2-star (Warnock) | `1 − max(x, y)` | `(1 − x²)/2` | `1/3` |
//! | centered (CD) | `1 + a/2 + b/2 − u/2` | `1 + a/2 − a²/2` | `13/12` |
//! | wrap-around (WD) | `3/2 − u(1 − u)` | `4/3` | `4/3` |
//! | mixture (MD) | `15/8 − a/4 − b/4 − 3u/4 + u²/2` | `5/3 − a/4 − a²/4` | `19/12` |
//! | symmetric (SD) | `2(1 − u)` | `1 + 2x − 2x²` | `4/3` |
//!
//! These are the formulas of Fang, Li & Sudjianto, *Design and Modeling for Computer
//! Experiments* (2006), and of `scipy.stats.qmc.discrepancy`.
//!
//! **Squared or not.** The functions named after a measure return the discrepancy `D`
//! itself; the `_squared` functions return `D²`. `scipy.stats.qmc.discrepancy` returns
//! `D²` for CD, WD and MD but `D` for L2-star: compare `centered_squared` with scipy's
//! `"CD"` and `l2_star` with scipy's `"L2-star"`.
//!
//! **Precision.** The three terms are of size `c^d` while `D²` is `O(1/N)` or smaller, so
//! the sums are accumulated in double-double (`discrepancy::sum`) and the constant `c^d` and
//! the final combination are evaluated in double-double too; what remains is the rounding
//! of the individual products, a relative error of about `d·ε` per term.
//!
//! **Speed.** The `N²/2` pair terms are computed row by row, in blocks of columns laid
//! out coordinate-major so the inner loop is a straight vectorisable product; rows run in
//! parallel on rayon, with an AVX2+FMA build of the row kernel picked at run time. For
//! L2-star in one and two dimensions an `O(N log N)` algorithm replaces the `O(N²)` sum
//! (sorting in 1-D; a sweep with a Fenwick tree in 2-D, the 2-D case of Heinrich's
//! algorithm).

use super::l2_kernel::{Centered, Kernel, Mixture, Star, Symmetric, Wrap};
use super::sum::{Dd, block_sum};
use super::{DiscrepancyError, PointSet};
use rayon::prelude::*;

/// Which L2 discrepancy to compute.
///
/// ```
/// use sampling::discrepancy::L2Method;
/// assert_eq!("centered".parse::<L2Method>().unwrap(), L2Method::Centered);
/// assert_eq!(L2Method::WrapAround.name(), "wrap-around");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum L2Method {
    /// Warnock's L2-star discrepancy: the L2 norm of the local discrepancy of anchored boxes.
    L2Star,
    /// Hickernell's centered L2 discrepancy (boxes anchored at the nearest corner).
    Centered,
    /// Hickernell's wrap-around L2 discrepancy (boxes on the torus; shift invariant).
    WrapAround,
    /// Zhou, Fang & Ning's mixture discrepancy.
    Mixture,
    /// Hickernell's symmetric L2 discrepancy (invariant under every reflection `x ↦ 1 − x`).
    Symmetric,
}

impl L2Method {
    /// All methods, in the order of [`L2Method::NAMES`].
    pub const ALL: [L2Method; 5] = [
        L2Method::L2Star,
        L2Method::Centered,
        L2Method::WrapAround,
        L2Method::Mixture,
        L2Method::Symmetric,
    ];

    /// The names [`L2Method::name`] gives and `FromStr` accepts.
    pub const NAMES: [&'static str; 5] =
        ["l2-star", "centered", "wrap-around", "mixture", "symmetric"];

    /// The method's command-line name.
    ///
    /// ```
    /// use sampling::discrepancy::L2Method;
    /// assert_eq!(L2Method::L2Star.name(), "l2-star");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            L2Method::L2Star => "l2-star",
            L2Method::Centered => "centered",
            L2Method::WrapAround => "wrap-around",
            L2Method::Mixture => "mixture",
            L2Method::Symmetric => "symmetric",
        }
    }

    /// The expected squared discrepancy of `n` i.i.d. uniform points in dimension `dims`:
    /// `(E[K(x,x)] − ∫∫K)/N`, from the kernel form (e.g. `(2^-d − 3^-d)/N` for L2-star).
    ///
    /// ```
    /// use sampling::discrepancy::L2Method;
    /// let e = L2Method::L2Star.expected_squared_random(2, 100);
    /// assert!((e - (0.25 - 1.0 / 9.0) / 100.0).abs() < 1e-17);
    /// ```
    pub fn expected_squared_random(self, dims: usize, n: usize) -> f64 {
        // (mean of k(x, x) over x uniform, ∫∫ k) per coordinate
        let (diag, full) = match self {
            L2Method::L2Star => (1.0 / 2.0, 1.0 / 3.0),
            L2Method::Centered => (5.0 / 4.0, 13.0 / 12.0),
            L2Method::WrapAround => (3.0 / 2.0, 4.0 / 3.0),
            L2Method::Mixture => (7.0 / 4.0, 19.0 / 12.0),
            L2Method::Symmetric => (2.0, 4.0 / 3.0),
        };
        let d = dims as i32;
        (f64::powi(diag, d) - f64::powi(full, d)) / n as f64
    }
}

impl std::fmt::Display for L2Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for L2Method {
    type Err = DiscrepancyError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        L2Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| DiscrepancyError::UnknownMethod(s.to_string()))
    }
}

/// Pair terms computed side by side: the running products stay in registers while the
/// loop runs over the coordinates (4 AVX2 vectors: enough independent multiplications to
/// hide their latency), so each coordinate of each column point is loaded once.
const LANES: usize = 16;
/// Lane sums are folded into the double-double every this many pair terms, so no lane
/// sums more than `FOLD / LANES` terms in plain `f64`.
const FOLD: usize = 512;

/// `Σ_{j < end} K(p, x_j)` over the columns, for one row point `p`.
#[inline(always)]
fn row_sum_impl<K: Kernel>(p: &[f64], cols: &[Vec<f64>], aux: &[Vec<f64>], end: usize) -> Dd {
    // one small allocation per row, negligible next to the row's `end·d` pair factors
    let own: Vec<f64> = p.iter().map(|&x| K::own(x)).collect();
    let mut acc = Dd::ZERO;
    let mut sums = [0.0f64; LANES];
    let mut j = 0;
    let mut since_fold = 0;
    while j + LANES <= end {
        let mut prod = [1.0f64; LANES];
        for (k, &x) in p.iter().enumerate() {
            let cx = own[k];
            let ys = &cols[k][j..j + LANES];
            if K::USES_AUX {
                let hs = &aux[k][j..j + LANES];
                for ((pr, &y), &h) in prod.iter_mut().zip(ys).zip(hs) {
                    *pr *= K::pair(x, cx, y, h);
                }
            } else {
                for (pr, &y) in prod.iter_mut().zip(ys) {
                    *pr *= K::pair(x, cx, y, 0.0);
                }
            }
        }
        for (s, pr) in sums.iter_mut().zip(prod) {
            *s += pr;
        }
        j += LANES;
        since_fold += LANES;
        if since_fold >= FOLD {
            acc = acc.add_f64(block_sum(&sums));
            sums = [0.0; LANES];
            since_fold = 0;
        }
    }
    acc = acc.add_f64(block_sum(&sums));
    // the last few columns, one at a time
    for jj in j..end {
        let mut t = 1.0;
        for (k, &x) in p.iter().enumerate() {
            let h = if K::USES_AUX { aux[k][jj] } else { 0.0 };
            t *= K::pair(x, own[k], cols[k][jj], h);
        }
        acc = acc.add_f64(t);
    }
    acc
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn row_sum_avx2<K: Kernel>(p: &[f64], cols: &[Vec<f64>], aux: &[Vec<f64>], end: usize) -> Dd {
    row_sum_impl::<K>(p, cols, aux, end)
}

fn row_sum_plain<K: Kernel>(p: &[f64], cols: &[Vec<f64>], aux: &[Vec<f64>], end: usize) -> Dd {
    row_sum_impl::<K>(p, cols, aux, end)
}

type RowFn = fn(&[f64], &[Vec<f64>], &[Vec<f64>], usize) -> Dd;

/// The fastest row kernel this CPU runs.
fn row_fn<K: Kernel>() -> RowFn {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return |p, c, a, e| {
                // SAFETY: the CPU was just checked to support AVX2 and FMA, the only
                // requirement of the target-feature function.
                unsafe { row_sum_avx2::<K>(p, c, a, e) }
            };
        }
    }
    row_sum_plain::<K>
}

/// State of an L2 discrepancy under construction: the points (coordinate-major) and the
/// single and pair sums so far. Adding `M` points to `N` costs `O((N + M)·M·d)` instead
/// of recomputing `O((N + M)²·d)`.
///
/// ```
/// use sampling::discrepancy::{L2Accumulator, L2Method, PointSet, centered_squared};
/// let pts = [0.1, 0.7, 0.6, 0.2, 0.35, 0.45, 0.85, 0.95];
/// let mut acc = L2Accumulator::new(L2Method::Centered, 2)?;
/// acc.extend(&PointSet::new(&pts[..4], 2)?)?;
/// acc.push(&pts[4..6])?;
/// acc.push(&pts[6..])?;
/// let scratch = centered_squared(&PointSet::new(&pts, 2)?);
/// assert!((acc.squared()? - scratch).abs() < 1e-15);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone)]
pub struct L2Accumulator {
    method: L2Method,
    dims: usize,
    n: usize,
    cols: Vec<Vec<f64>>,
    aux: Vec<Vec<f64>>,
    single: Dd,
    pairs: Dd,
}

impl L2Accumulator {
    /// An empty accumulator for points of dimension `dims`.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method, DiscrepancyError};
    /// assert!(L2Accumulator::new(L2Method::L2Star, 3).unwrap().is_empty());
    /// assert_eq!(L2Accumulator::new(L2Method::L2Star, 0).unwrap_err(), DiscrepancyError::ZeroDimensions);
    /// ```
    pub fn new(method: L2Method, dims: usize) -> Result<Self, DiscrepancyError> {
        if dims == 0 {
            return Err(DiscrepancyError::ZeroDimensions);
        }
        Ok(L2Accumulator {
            method,
            dims,
            n: 0,
            cols: vec![Vec::new(); dims],
            aux: vec![Vec::new(); dims],
            single: Dd::ZERO,
            pairs: Dd::ZERO,
        })
    }

    /// The method being accumulated.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method};
    /// assert_eq!(L2Accumulator::new(L2Method::Mixture, 1).unwrap().method(), L2Method::Mixture);
    /// ```
    pub fn method(&self) -> L2Method {
        self.method
    }

    /// Dimension of the points.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method};
    /// assert_eq!(L2Accumulator::new(L2Method::Mixture, 4).unwrap().dims(), 4);
    /// ```
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Number of points added so far.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method};
    /// let mut acc = L2Accumulator::new(L2Method::Symmetric, 1).unwrap();
    /// acc.push(&[0.5]).unwrap();
    /// assert_eq!(acc.len(), 1);
    /// ```
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether no point has been added yet.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method};
    /// assert!(L2Accumulator::new(L2Method::Symmetric, 1).unwrap().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds one point (checked like a [`PointSet`]: its dimension, NaN, `[0, 1]`).
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method, DiscrepancyError};
    /// let mut acc = L2Accumulator::new(L2Method::WrapAround, 2).unwrap();
    /// assert!(acc.push(&[0.25, 0.75]).is_ok());
    /// assert!(matches!(acc.push(&[0.25]), Err(DiscrepancyError::MixedDimensions { point: 1, .. })));
    /// ```
    pub fn push(&mut self, point: &[f64]) -> Result<(), DiscrepancyError> {
        if point.len() != self.dims {
            return Err(DiscrepancyError::MixedDimensions {
                point: self.n,
                expected: self.dims,
                found: point.len(),
            });
        }
        let p = PointSet::new(point, self.dims).map_err(|e| match e {
            DiscrepancyError::NaN { dim, .. } => DiscrepancyError::NaN { point: self.n, dim },
            DiscrepancyError::NotInUnitCube { dim, value, .. } => DiscrepancyError::NotInUnitCube {
                point: self.n,
                dim,
                value,
            },
            other => other,
        })?;
        self.extend(&p)
    }

    /// Adds every point of `points`.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method, PointSet};
    /// let mut acc = L2Accumulator::new(L2Method::L2Star, 1)?;
    /// acc.extend(&PointSet::new(&[0.25, 0.75], 1)?)?;
    /// // Warnock in 1-D: {1/4, 3/4} has L2*² = 1/48
    /// assert!((acc.squared()? - 1.0 / 48.0).abs() < 1e-17);
    /// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
    /// ```
    pub fn extend(&mut self, points: &PointSet<'_>) -> Result<(), DiscrepancyError> {
        if points.dims() != self.dims {
            return Err(DiscrepancyError::MixedDimensions {
                point: self.n,
                expected: self.dims,
                found: points.dims(),
            });
        }
        match self.method {
            L2Method::L2Star => self.extend_with::<Star>(points),
            L2Method::Centered => self.extend_with::<Centered>(points),
            L2Method::WrapAround => self.extend_with::<Wrap>(points),
            L2Method::Mixture => self.extend_with::<Mixture>(points),
            L2Method::Symmetric => self.extend_with::<Symmetric>(points),
        }
        Ok(())
    }

    fn extend_with<K: Kernel>(&mut self, points: &PointSet<'_>) {
        let old = self.n;
        let m = points.len();
        for (k, (col, aux)) in self.cols.iter_mut().zip(&mut self.aux).enumerate() {
            col.extend(points.as_slice().iter().skip(k).step_by(self.dims));
            if K::USES_AUX {
                aux.extend(col[old..].iter().map(|&y| K::aux(y)));
            }
        }
        self.n = old + m;
        let row = row_fn::<K>();
        let (cols, aux) = (&self.cols, &self.aux);
        // Each new point i meets the points before it (old ones and earlier new ones):
        // every unordered pair once, the diagonal separately.
        let (off, diag, single) = (0..m)
            .into_par_iter()
            .fold(
                || (Dd::ZERO, Dd::ZERO, Dd::ZERO),
                |(off, diag, single), i| {
                    let p = points.point(i);
                    let cross = row(p, cols, aux, old + i);
                    let kii: f64 = p
                        .iter()
                        .map(|&x| K::pair(x, K::own(x), x, K::aux(x)))
                        .product();
                    let gi: f64 = p.iter().map(|&x| K::single(x)).product();
                    (off.add(cross), diag.add_f64(kii), single.add_f64(gi))
                },
            )
            .reduce(
                || (Dd::ZERO, Dd::ZERO, Dd::ZERO),
                |a, b| (a.0.add(b.0), a.1.add(b.1), a.2.add(b.2)),
            );
        self.pairs = self.pairs.add(off.add(off)).add(diag);
        self.single = self.single.add(single);
    }

    /// The squared discrepancy `D²` of the points added so far (clamped at 0, the value
    /// of an exact computation: `D²` is a squared norm).
    ///
    /// Returns [`DiscrepancyError::EmptySet`] before any point is added.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method, DiscrepancyError};
    /// let acc = L2Accumulator::new(L2Method::Centered, 2).unwrap();
    /// assert_eq!(acc.squared(), Err(DiscrepancyError::EmptySet));
    /// ```
    pub fn squared(&self) -> Result<f64, DiscrepancyError> {
        if self.n == 0 {
            return Err(DiscrepancyError::EmptySet);
        }
        let (num, den) = match self.method {
            L2Method::L2Star => Star::FULL,
            L2Method::Centered => Centered::FULL,
            L2Method::WrapAround => Wrap::FULL,
            L2Method::Mixture => Mixture::FULL,
            L2Method::Symmetric => Symmetric::FULL,
        };
        let full = Dd::ratio(num, den).powi(self.dims as u32);
        let n = self.n as f64;
        let single = if self.method == L2Method::WrapAround {
            // ∫k(x,y)dy = 4/3 for every x: the single term is exactly 2·(4/3)^d, taken
            // from the double-double constant rather than from N rounded products.
            full.add(full)
        } else {
            self.single.add(self.single).div_f64(n)
        };
        let pairs = self.pairs.div_f64(n).div_f64(n);
        Ok(full.sub(single).add(pairs).to_f64().max(0.0))
    }

    /// The discrepancy `D = √D²` of the points added so far.
    ///
    /// ```
    /// use sampling::discrepancy::{L2Accumulator, L2Method};
    /// let mut acc = L2Accumulator::new(L2Method::L2Star, 1).unwrap();
    /// acc.push(&[0.5]).unwrap();
    /// // one point at 1/2: L2*² = 1/3 − (1 − 1/4) + 1/2 = 1/12
    /// assert!((acc.value().unwrap() - (1.0f64 / 12.0).sqrt()).abs() < 1e-16);
    /// ```
    pub fn value(&self) -> Result<f64, DiscrepancyError> {
        Ok(self.squared()?.sqrt())
    }
}

/// The squared L2 discrepancy `D²` of `points` by `method` (see the module docs).
///
/// ```
/// use sampling::discrepancy::{l2_squared, L2Method, PointSet};
/// let p = PointSet::new(&[0.5], 1)?;
/// // one centred point: CD² = 13/12 − 2 + 1 = 1/12
/// assert!((l2_squared(&p, L2Method::Centered) - 1.0 / 12.0).abs() < 1e-16);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn l2_squared(points: &PointSet<'_>, method: L2Method) -> f64 {
    if method == L2Method::L2Star && points.dims() <= 2 {
        return l2_star_squared_low_dim(points);
    }
    l2_squared_quadratic(points, method)
}

/// The `O(N²·d)` evaluation, whatever the dimension (the fast L2-star paths are checked
/// against it).
pub(crate) fn l2_squared_quadratic(points: &PointSet<'_>, method: L2Method) -> f64 {
    let mut acc = match L2Accumulator::new(method, points.dims()) {
        Ok(a) => a,
        Err(_) => unreachable!("a PointSet has at least one dimension"),
    };
    match acc.extend(points).and_then(|()| acc.squared()) {
        Ok(v) => v,
        Err(_) => unreachable!("a PointSet is non-empty and of the accumulator's dimension"),
    }
}

/// The L2 discrepancy `D` (not squared) of `points` by `method`.
///
/// ```
/// use sampling::discrepancy::{l2, L2Method, PointSet};
/// let p = PointSet::new(&[0.5], 1)?;
/// assert!((l2(&p, L2Method::Centered) - (1.0f64 / 12.0).sqrt()).abs() < 1e-16);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn l2(points: &PointSet<'_>, method: L2Method) -> f64 {
    l2_squared(points, method).sqrt()
}

macro_rules! named {
    ($(#[$m:meta])* $name:ident, $sq:ident, $method:expr, $ex:literal, $exact:literal) => {
        $(#[$m])*
        ///
        /// Returns the discrepancy itself; see the `_squared` companion for `D²`.
        #[doc = concat!("For the two points `(0.2, 0.7)`, `(0.6, 0.1)`, `D² = ", $exact, "` exactly.")]
        ///
        /// ```
        /// use sampling::discrepancy::PointSet;
        #[doc = concat!("use sampling::discrepancy::{", stringify!($name), ", ", stringify!($sq), "};")]
        /// let p = PointSet::new(&[0.2, 0.7, 0.6, 0.1], 2)?;
        #[doc = concat!("let d = ", stringify!($name), "(&p);")]
        #[doc = concat!("assert!((d * d - ", stringify!($sq), "(&p)).abs() < 1e-15);")]
        #[doc = concat!("assert!((d - ", $ex, ").abs() < 1e-15);")]
        /// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
        /// ```
        pub fn $name(points: &PointSet<'_>) -> f64 {
            l2(points, $method)
        }

        #[doc = concat!("The square `D²` of [`", stringify!($name), "`].")]
        ///
        /// ```
        /// use sampling::discrepancy::PointSet;
        #[doc = concat!("use sampling::discrepancy::", stringify!($sq), ";")]
        /// let p = PointSet::new(&[0.2, 0.7, 0.6, 0.1], 2)?;
        #[doc = concat!("assert!(", stringify!($sq), "(&p) > 0.0);")]
        /// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
        /// ```
        pub fn $sq(points: &PointSet<'_>) -> f64 {
            l2_squared(points, $method)
        }
    };
}

named!(
    /// Warnock's L2-star discrepancy `(∫ (A([0,y))/N − λ([0,y)))² dy)^½`.
    l2_star, l2_star_squared, L2Method::L2Star, "0.20077627128500797", "907/22500"
);
named!(
    /// Hickernell's centered L2 discrepancy (CD).
    centered, centered_squared, L2Method::Centered, "0.2912234728024359", "7633/90000"
);
named!(
    /// Hickernell's wrap-around L2 discrepancy (WD).
    wrap_around, wrap_around_squared, L2Method::WrapAround, "0.37552925614687094", "3173/22500"
);
named!(
    /// The mixture discrepancy (MD) of Zhou, Fang & Ning (2013).
    mixture, mixture_squared, L2Method::Mixture, "0.37987571066804937", "1039/7200"
);
named!(
    /// Hickernell's symmetric L2 discrepancy (SD).
    symmetric, symmetric_squared, L2Method::Symmetric, "0.7981088758921164", "3583/5625"
);

/// L2-star in one or two dimensions in `O(N log N)`.
///
/// Only the pair sum `Σᵢⱼ ∏ₖ (1 − max(xᵢₖ, xⱼₖ))` is quadratic. In 1-D, after sorting, the
/// `r`-th smallest point is the larger of `2r + 1` ordered pairs (0-based). In 2-D, sweep in
/// increasing `x`: each pair is counted at its later point `i`, whose `x` is the larger, and
/// the `y` factor `Σ_{j before i} (1 − max(yᵢ, yⱼ))` splits into `count(yⱼ ≤ yᵢ)·(1 − yᵢ)`
/// plus `Σ_{yⱼ > yᵢ} (1 − yⱼ)`, both read from a Fenwick tree over the ranks of `y`.
pub(crate) fn l2_star_squared_low_dim(points: &PointSet<'_>) -> f64 {
    let n = points.len();
    let d = points.dims();
    let nf = n as f64;
    let data = points.as_slice();
    let mut single = Dd::ZERO;
    for i in 0..n {
        let g: f64 = points
            .point(i)
            .iter()
            .map(|&x| 0.5 * (1.0 - x * x))
            .product();
        single = single.add_f64(g);
    }
    let pairs = if d == 1 {
        let mut xs = data.to_vec();
        xs.sort_by(f64::total_cmp);
        let mut s = Dd::ZERO;
        for (r, &x) in xs.iter().enumerate() {
            s = s.add(Dd::new(1.0 - x).mul_f64((2 * r + 1) as f64));
        }
        s
    } else {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| data[2 * a].total_cmp(&data[2 * b]));
        let mut by_y: Vec<usize> = (0..n).collect();
        by_y.sort_by(|&a, &b| data[2 * a + 1].total_cmp(&data[2 * b + 1]));
        // rank[i] = 1-based position among the distinct y values, so ties share a rank
        let mut rank = vec![0usize; n];
        let mut r = 0;
        for (k, &i) in by_y.iter().enumerate() {
            if k == 0 || data[2 * i + 1] != data[2 * by_y[k - 1] + 1] {
                r += 1;
            }
            rank[i] = r;
        }
        let mut tree = Fenwick::new(r);
        let mut total = Dd::ZERO;
        let mut s = Dd::ZERO;
        for &i in &order {
            let (x, y) = (data[2 * i], data[2 * i + 1]);
            let (cnt_le, sum_le) = tree.prefix(rank[i]);
            let above = total.sub(sum_le);
            let yfac = Dd::new(1.0 - y).mul_f64(cnt_le as f64).add(above);
            // ordered pairs (i, j) and (j, i), plus the diagonal term
            let row = yfac.add(yfac).add_f64(1.0 - y);
            s = s.add(row.mul_f64(1.0 - x));
            tree.add(rank[i], 1.0 - y);
            total = total.add_f64(1.0 - y);
        }
        s
    };
    let full = Dd::ratio(1.0, 3.0).powi(d as u32);
    let single = single.add(single).div_f64(nf);
    let pairs = pairs.div_f64(nf).div_f64(nf);
    full.sub(single).add(pairs).to_f64().max(0.0)
}

/// A Fenwick (binary indexed) tree of counts and double-double sums.
struct Fenwick {
    count: Vec<usize>,
    sum: Vec<Dd>,
}

impl Fenwick {
    fn new(n: usize) -> Self {
        Fenwick {
            count: vec![0; n + 1],
            sum: vec![Dd::ZERO; n + 1],
        }
    }
    fn add(&mut self, mut i: usize, v: f64) {
        while i < self.count.len() {
            self.count[i] += 1;
            self.sum[i] = self.sum[i].add_f64(v);
            i += i & i.wrapping_neg();
        }
    }
    /// (count, sum) over ranks `1..=i`.
    fn prefix(&self, mut i: usize) -> (usize, Dd) {
        let (mut c, mut s) = (0, Dd::ZERO);
        while i > 0 {
            c += self.count[i];
            s = s.add(self.sum[i]);
            i &= i - 1;
        }
        (c, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    fn random(n: usize, d: usize, seed: u64) -> Vec<f64> {
        let mut rng = SmallRng::seed_from_u64(seed);
        (0..n * d).map(|_| rng.random::<f64>()).collect()
    }

    #[test]
    fn low_dim_l2_star_matches_the_quadratic_sum() {
        for d in 1..=2 {
            for (n, seed) in [(1, 1), (2, 2), (7, 3), (300, 4)] {
                let data = random(n, d, seed);
                let p = PointSet::new(&data, d).unwrap();
                let fast = l2_star_squared_low_dim(&p);
                let slow = l2_squared_quadratic(&p, L2Method::L2Star);
                // both are within a few ε of the O(1) terms they cancel (the exact-rational
                // integration tests check each against the truth)
                assert!(
                    (fast - slow).abs() <= 2e-16,
                    "d={d} n={n}: {fast} vs {slow}"
                );
            }
        }
        // ties in both coordinates
        let data = [0.5, 0.25, 0.5, 0.25, 0.5, 0.75, 0.125, 0.25];
        let p = PointSet::new(&data, 2).unwrap();
        let (fast, slow) = (
            l2_star_squared_low_dim(&p),
            l2_squared_quadratic(&p, L2Method::L2Star),
        );
        assert!((fast - slow).abs() < 1e-16);
    }

    #[test]
    fn plain_and_simd_rows_agree() {
        let data = random(600, 5, 9);
        let p = PointSet::new(&data, 5).unwrap();
        let cols: Vec<Vec<f64>> = (0..5).map(|k| p.column(k)).collect();
        let aux: Vec<Vec<f64>> = cols
            .iter()
            .map(|c| c.iter().map(|&y| Centered::aux(y)).collect())
            .collect();
        let a = row_sum_plain::<Centered>(p.point(599), &cols, &aux, 599).to_f64();
        let b = row_fn::<Centered>()(p.point(599), &cols, &aux, 599).to_f64();
        assert!((a - b).abs() <= 1e-13 * a);
    }
}
