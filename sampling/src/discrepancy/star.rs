//! The star discrepancy `D* = sup_y |A([0,y))/N − λ([0,y))|`, open and closed boxes both.
//!
//! The supremum is attained on the *critical grid*: the corner `y` has every coordinate
//! equal to some point's coordinate or to 1. Writing `δ(y) = λ([0,y)) − A([0,y))/N` for
//! open boxes and `δ̄(y) = A([0,y])/N − λ([0,y])` for closed ones,
//! `D* = max(sup δ, sup δ̄)`, and the two suprema can be searched separately:
//!
//! * `sup δ` is reached where the volume is as large as possible for a given count,
//!   i.e. at `yₖ ∈ {xᵢₖ} ∪ {1}` counting the points *strictly* below;
//! * `sup δ̄` at `yₖ ∈ {xᵢₖ}` counting the points *up to and including* `y`.
//!
//! What is computed:
//!
//! * `d = 1`: the closed form on sorted points, `max_i max(i/N − x₍ᵢ₎, x₍ᵢ₎ − (i−1)/N)`.
//! * `d = 2`: a sweep in `x` keeping the `y` of the points passed in a sorted array; at
//!   each critical `x` both suprema over `y` are a single pass over that array, so the
//!   whole computation is `O(N²)` with a small constant (brute force is `O(N³)`).
//! * `d ≥ 3`, exactly: enumeration of the critical values of the first `d − 2`
//!   coordinates (restricting the points as it goes, and pruning branches whose volume or
//!   count cannot beat the best value so far), with the 2-D sweep on the last two:
//!   `O(N^d)` in the worst case.
//! * `d ≥ 3`, bounds: a branch-and-bound over boxes of corners `[a, b]`. For every
//!   `y ∈ [a, b]`, `δ(y) ≤ λ(b) − A([0,a))/N` and `δ̄(y) ≤ A([0,b])/N − λ(a)`, which bounds
//!   the supremum over the cell from above, while the four boxes at the corners are real
//!   boxes whose local discrepancy bounds `D*` from below. Cells are split (at a point
//!   coordinate near the middle of their widest side) in order of their upper bound
//!   until the gap closes or the budget is spent; the result is an interval that
//!   always contains `D*`. The lower bound starts from the exact star discrepancies of
//!   all 2-D projections (each is the local discrepancy of a real `d`-dimensional box).
//!   Rigorous upper bounds are expensive by nature (the problem is NP-hard; any cover
//!   of the boxes to a gap `δ` needs of the order of `δ^-d` cells), so in five or more
//!   dimensions at thousands of points expect the upper bound to stay loose.
//!
//! All values are computed in `f64`; the exact algorithms are exact up to the rounding of
//! the volume products (a few units of 2⁻⁵³), and the bracketing widens its interval by
//! `(d + 2)·2⁻⁵²` on each side to cover that rounding.

use super::{DiscrepancyError, PointSet};
use rayon::prelude::*;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering as AtomicOrdering};

/// An anchored box `[0, corner)` (open) or `[0, corner]` (closed), with the number of
/// points it holds: the box at which a star-discrepancy value is attained.
///
/// ```
/// use sampling::discrepancy::{star_exact, PointSet};
/// let p = PointSet::new(&[0.3], 1)?;
/// let w = star_exact(&p).witness;
/// // the closed box [0, 0.3] holds the point and has volume 0.3: 1 − 0.3 = 0.7
/// assert_eq!((w.corner.as_slice(), w.closed, w.count), (&[0.3][..], true, 1));
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AnchoredBox {
    /// The corner `y` opposite the origin.
    pub corner: Vec<f64>,
    /// Whether the box is closed `[0, y]` (count above volume) or open `[0, y)`
    /// (volume above count).
    pub closed: bool,
    /// Number of points in the box.
    pub count: usize,
}

impl AnchoredBox {
    /// The local discrepancy `|count/N − λ|` of the box, for a set of `n` points.
    ///
    /// ```
    /// use sampling::discrepancy::AnchoredBox;
    /// let b = AnchoredBox { corner: vec![0.5, 0.5], closed: false, count: 0 };
    /// assert_eq!(b.local_discrepancy(4), 0.25);
    /// ```
    pub fn local_discrepancy(&self, n: usize) -> f64 {
        let vol: f64 = self.corner.iter().product();
        (self.count as f64 / n as f64 - vol).abs()
    }
}

/// A star discrepancy: exact (`lower == upper`) or a rigorous bracketing interval.
///
/// ```
/// use sampling::discrepancy::{star_exact, PointSet};
/// let p = PointSet::new(&[0.25, 0.75], 1)?;
/// let s = star_exact(&p);
/// assert!(s.is_exact());
/// assert_eq!(s.value(), Some(0.25)); // 1/(2N)
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StarDiscrepancy {
    /// A lower bound: the local discrepancy of [`StarDiscrepancy::witness`].
    pub lower: f64,
    /// An upper bound (equal to `lower` when the value is exact).
    pub upper: f64,
    /// The box with the largest local discrepancy found.
    pub witness: AnchoredBox,
}

impl StarDiscrepancy {
    /// Whether the interval is a single value.
    ///
    /// ```
    /// use sampling::discrepancy::{star_exact, PointSet};
    /// assert!(star_exact(&PointSet::new(&[0.5], 1).unwrap()).is_exact());
    /// ```
    pub fn is_exact(&self) -> bool {
        self.lower == self.upper
    }

    /// The value if exact, `None` for a bracketing interval.
    ///
    /// ```
    /// use sampling::discrepancy::{star_exact, PointSet};
    /// assert_eq!(star_exact(&PointSet::new(&[0.5], 1).unwrap()).value(), Some(0.5));
    /// ```
    pub fn value(&self) -> Option<f64> {
        self.is_exact().then_some(self.lower)
    }

    /// The middle of the interval (the value, when exact).
    ///
    /// ```
    /// use sampling::discrepancy::StarDiscrepancy;
    /// # use sampling::discrepancy::AnchoredBox;
    /// let s = StarDiscrepancy { lower: 0.1, upper: 0.3, witness: AnchoredBox { corner: vec![], closed: false, count: 0 } };
    /// assert!((s.midpoint() - 0.2).abs() < 1e-16);
    /// ```
    pub fn midpoint(&self) -> f64 {
        0.5 * (self.lower + self.upper)
    }
}

impl std::fmt::Display for StarDiscrepancy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_exact() {
            write!(f, "{}", self.lower)
        } else {
            write!(f, "[{}, {}]", self.lower, self.upper)
        }
    }
}

/// Settings of [`star_discrepancy`](super::star_discrepancy).
///
/// ```
/// use sampling::discrepancy::StarOptions;
/// let o = StarOptions { max_cells: 10_000, ..StarOptions::default() };
/// assert!(o.exact_work_limit > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StarOptions {
    /// Largest estimated work (see [`star_exact_work`]) for which `d ≥ 3` is computed
    /// exactly; beyond it [`star_bounds`](super::star_bounds) is used. Default `2e9`.
    pub exact_work_limit: f64,
    /// Budget of the bracketing: the number of cells split. Default `200_000`.
    pub max_cells: usize,
    /// The bracketing stops once `upper − lower ≤ tolerance`. Default `0`.
    pub tolerance: f64,
}

impl Default for StarOptions {
    fn default() -> Self {
        StarOptions {
            exact_work_limit: 2e9,
            max_cells: 200_000,
            tolerance: 0.0,
        }
    }
}

/// The worst-case work of [`star_exact`] in elementary steps: `N` in 1-D, `N²` in 2-D,
/// `(N+1)^(d−2)·N²` beyond (pruning usually does much better).
///
/// ```
/// use sampling::discrepancy::star_exact_work;
/// assert_eq!(star_exact_work(100, 2), 1e4);
/// assert_eq!(star_exact_work(9, 3), 810.0);
/// ```
pub fn star_exact_work(n: usize, dims: usize) -> f64 {
    let n = n as f64;
    match dims {
        0 | 1 => n,
        2 => n * n,
        d => (n + 1.0).powi(d as i32 - 2) * n * n,
    }
}

/// The exact star discrepancy (see the module docs for the algorithms and their cost).
///
/// ```
/// use sampling::discrepancy::{star_exact, PointSet};
/// // the four points (i/4, radical inverse of i): N·D* = 2
/// let p = PointSet::new(&[0.0, 0.0, 0.25, 0.5, 0.5, 0.25, 0.75, 0.75], 2)?;
/// assert_eq!(star_exact(&p).value(), Some(0.5));
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn star_exact(points: &PointSet<'_>) -> StarDiscrepancy {
    match points.dims() {
        1 => star_1d(points.as_slice()),
        2 => {
            let mut pts: Vec<[f64; 2]> = (0..points.len())
                .map(|i| [points.point(i)[0], points.point(i)[1]])
                .collect();
            pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
            let best = sweep2(&pts, &fractions(points.len()), 1.0, true, true);
            best.into_result(Vec::new())
        }
        _ => star_nd(points),
    }
}

/// `j/N` for `j = 0..=N`.
pub(super) fn fractions(n: usize) -> Vec<f64> {
    (0..=n).map(|j| j as f64 / n as f64).collect()
}

fn star_1d(xs: &[f64]) -> StarDiscrepancy {
    let mut xs = xs.to_vec();
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    let mut best = Best::NONE;
    for (i, &x) in xs.iter().enumerate() {
        // closed [0, x]: at least i+1 points (exactly, for the last of a run of ties)
        best.offer((i + 1) as f64 / n - x, x, 1.0, true, i + 1);
        // open [0, x): at most i points (exactly, for the first of a run of ties)
        best.offer(x - i as f64 / n, x, 1.0, false, i);
    }
    let mut r = best.into_result(Vec::new());
    r.witness.corner.truncate(1);
    r
}

/// The best box of a search: value, the last two corner coordinates, kind and count.
#[derive(Debug, Clone, Copy)]
pub(super) struct Best {
    pub(super) value: f64,
    pub(super) xi: f64,
    pub(super) eta: f64,
    pub(super) closed: bool,
    count: usize,
}

impl Best {
    const NONE: Best = Best {
        value: f64::NEG_INFINITY,
        xi: 0.0,
        eta: 0.0,
        closed: false,
        count: 0,
    };

    #[inline]
    fn offer(&mut self, value: f64, xi: f64, eta: f64, closed: bool, count: usize) {
        if value > self.value {
            *self = Best {
                value,
                xi,
                eta,
                closed,
                count,
            };
        }
    }

    fn into_result(self, mut prefix: Vec<f64>) -> StarDiscrepancy {
        prefix.push(self.xi);
        prefix.push(self.eta);
        // A set always has a box of local discrepancy ≥ 0 (the empty open box at 0).
        let value = self.value.max(0.0);
        StarDiscrepancy {
            lower: value,
            upper: value,
            witness: AnchoredBox {
                corner: prefix,
                closed: self.closed,
                count: self.count,
            },
        }
    }
}

/// Both suprema over the last two coordinates, for points sorted by their first one.
///
/// `scale` is the volume of the box in the coordinates already fixed and `fracs[j]` is `j/N`
/// for the whole set (the points given may be a subset; a table rather than `j·(1/N)` so
/// that every count is rounded once, like `j as f64 / N as f64`). `open` and `closed` select which
/// supremum to search: the enumeration of `d ≥ 3` gives the two different subsets.
pub(super) fn sweep2(
    pts: &[[f64; 2]],
    fracs: &[f64],
    scale: f64,
    open: bool,
    closed: bool,
) -> Best {
    let mut best = Best::NONE;
    let mut ys: Vec<f64> = Vec::with_capacity(pts.len());
    let mut g = 0;
    let mut last_x = None;
    while g < pts.len() {
        let xi = pts[g][0];
        let mut end = g;
        while end < pts.len() && pts[end][0] == xi {
            end += 1;
        }
        if open {
            // points strictly left of xi are in ys
            open_pass(&ys, xi, scale, fracs, &mut best);
        }
        for p in &pts[g..end] {
            let at = ys.partition_point(|&v| v <= p[1]);
            ys.insert(at, p[1]);
        }
        if closed {
            closed_pass(&ys, xi, scale, fracs, &mut best);
        }
        last_x = Some(xi);
        g = end;
    }
    if open && last_x.is_none_or(|x| x < 1.0) {
        open_pass(&ys, 1.0, scale, fracs, &mut best);
    }
    best
}

/// `max_j scale·ξ·η_j − j/N` with `η_j = ys[j]` (and `η_m = 1`): the open box up to the
/// `j`-th `y` holds at most `j` points (exactly `j` for the first of a run of ties).
#[inline]
fn open_pass(ys: &[f64], xi: f64, scale: f64, fracs: &[f64], best: &mut Best) {
    let s = scale * xi;
    let fr = &fracs[..ys.len()];
    // a first pass for the maximum only (vectorisable); the witness is looked up after
    let mut top = f64::NEG_INFINITY;
    for (&y, &f) in ys.iter().zip(fr) {
        top = top.max(s * y - f);
    }
    let last = s - fracs[ys.len()];
    top = top.max(last);
    if top > best.value {
        if last == top {
            best.offer(last, xi, 1.0, false, ys.len());
        } else if let Some(j) = ys.iter().zip(fr).position(|(&y, &f)| s * y - f == top) {
            best.offer(top, xi, ys[j], false, j);
        }
    }
}

/// `max_j (j+1)/N − scale·ξ·ys[j]`: the closed box up to `ys[j]` holds at least `j+1` points.
#[inline]
fn closed_pass(ys: &[f64], xi: f64, scale: f64, fracs: &[f64], best: &mut Best) {
    let s = scale * xi;
    let fr = &fracs[1..=ys.len()];
    let mut top = f64::NEG_INFINITY;
    for (&y, &f) in ys.iter().zip(fr) {
        top = top.max(f - s * y);
    }
    // the witness is looked up only when the maximum improves on the best so far
    let at = if top > best.value {
        ys.iter().zip(fr).rposition(|(&y, &f)| f - s * y == top)
    } else {
        None
    };
    if let Some(j) = at {
        best.offer(top, xi, ys[j], true, j + 1);
    }
}

/// Shared state of the `d ≥ 3` enumeration: the best value (as bits, for pruning across
/// threads; non-negative floats order like their bits) and its box.
struct Shared {
    bits: AtomicU64,
    best: Mutex<Option<(f64, AnchoredBox)>>,
}

impl Shared {
    fn value(&self) -> f64 {
        f64::from_bits(self.bits.load(AtomicOrdering::Relaxed))
    }
    fn offer(&self, b: Best, prefix: &[f64]) {
        if b.value <= self.value() {
            return;
        }
        let mut guard = match self.best.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        if guard.as_ref().is_none_or(|(v, _)| b.value > *v) {
            let mut corner = prefix.to_vec();
            corner.push(b.xi);
            corner.push(b.eta);
            *guard = Some((
                b.value,
                AnchoredBox {
                    corner,
                    closed: b.closed,
                    count: b.count,
                },
            ));
            self.bits
                .fetch_max(b.value.max(0.0).to_bits(), AtomicOrdering::Relaxed);
        }
    }
}

fn star_nd(points: &PointSet<'_>) -> StarDiscrepancy {
    let n = points.len();
    let shared = Shared {
        bits: AtomicU64::new(0.0f64.to_bits()),
        best: Mutex::new(None),
    };
    let all: Vec<u32> = (0..n as u32).collect();
    let fracs = fractions(n);
    let ctx = Ctx {
        points,
        fracs: &fracs,
        shared: &shared,
    };
    rayon::join(
        || ctx.level(&all, 0, 1.0, &[], false),
        || ctx.level(&all, 0, 1.0, &[], true),
    );
    let found = match shared.best.into_inner() {
        Ok(b) => b,
        Err(p) => p.into_inner(),
    };
    match found {
        Some((v, w)) => StarDiscrepancy {
            lower: v.max(0.0),
            upper: v.max(0.0),
            witness: w,
        },
        // every search offers at least one box; this is the empty open box, value 0
        None => StarDiscrepancy {
            lower: 0.0,
            upper: 0.0,
            witness: AnchoredBox {
                corner: vec![0.0; points.dims()],
                closed: false,
                count: 0,
            },
        },
    }
}

struct Ctx<'p, 'a> {
    points: &'p PointSet<'a>,
    fracs: &'p [f64],
    shared: &'p Shared,
}

impl Ctx<'_, '_> {
    /// Enumerates coordinate `k` (of the first `d − 2`) for the open (`closed = false`) or
    /// closed supremum, over the subset `idx` of points inside the box so far.
    fn level(&self, idx: &[u32], k: usize, scale: f64, prefix: &[f64], closed: bool) {
        let d = self.points.dims();
        if k == d - 2 {
            let mut pts: Vec<[f64; 2]> = idx
                .iter()
                .map(|&i| {
                    let p = self.points.point(i as usize);
                    [p[d - 2], p[d - 1]]
                })
                .collect();
            pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
            let b = sweep2(&pts, self.fracs, scale, !closed, closed);
            if b.value > f64::NEG_INFINITY {
                self.shared.offer(b, prefix);
            }
            return;
        }
        let mut sorted: Vec<u32> = idx.to_vec();
        sorted.sort_by(|&a, &b| self.coord(a, k).total_cmp(&self.coord(b, k)));
        // candidate values v, each with the prefix length of the subset it keeps
        let mut cands: Vec<(f64, usize)> = Vec::new();
        let mut s = 0;
        while s < sorted.len() {
            let v = self.coord(sorted[s], k);
            let mut e = s;
            while e < sorted.len() && self.coord(sorted[e], k) == v {
                e += 1;
            }
            // open: points strictly below v; closed: points up to v
            cands.push((v, if closed { e } else { s }));
            s = e;
        }
        if !closed && cands.last().is_none_or(|&(v, _)| v < 1.0) {
            cands.push((1.0, sorted.len()));
        }
        let visit = |&(v, len): &(f64, usize)| {
            // Bounds on what this branch can reach: an open box has volume at most
            // scale·v and a closed one at most `len` points.
            let reach = if closed { self.fracs[len] } else { scale * v };
            if reach <= self.shared.value() {
                return;
            }
            let mut prefix = prefix.to_vec();
            prefix.push(v);
            self.level(&sorted[..len], k + 1, scale * v, &prefix, closed);
        };
        // Most promising first (large boxes), so the pruning bites early.
        if k == 0 {
            cands.par_iter().rev().for_each(visit);
        } else {
            cands.iter().rev().for_each(visit);
        }
    }

    #[inline]
    fn coord(&self, i: u32, k: usize) -> f64 {
        self.points.point(i as usize)[k]
    }
}

/// Checks a [`StarOptions`] (the command line builds them from user input).
///
/// ```
/// use sampling::discrepancy::{check_star_options, StarOptions};
/// assert!(check_star_options(&StarOptions::default()).is_ok());
/// assert!(check_star_options(&StarOptions { tolerance: -1.0, ..StarOptions::default() }).is_err());
/// ```
pub fn check_star_options(o: &StarOptions) -> Result<(), DiscrepancyError> {
    if o.tolerance.is_nan() || o.tolerance < 0.0 {
        return Err(DiscrepancyError::InvalidParameter(format!(
            "tolerance {} must be ≥ 0",
            o.tolerance
        )));
    }
    if o.exact_work_limit.is_nan() || o.exact_work_limit < 0.0 {
        return Err(DiscrepancyError::InvalidParameter(format!(
            "exact work limit {} must be ≥ 0",
            o.exact_work_limit
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discrepancy::star_bounds;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    /// Brute force over the full critical grid: `O(N^(d+1))`, the reference.
    fn brute(points: &PointSet<'_>) -> f64 {
        let n = points.len();
        let d = points.dims();
        let grids: Vec<Vec<f64>> = (0..d)
            .map(|k| {
                let mut g = points.column(k);
                g.push(1.0);
                g.sort_by(f64::total_cmp);
                g.dedup();
                g
            })
            .collect();
        let mut best = 0.0f64;
        let mut idx = vec![0usize; d];
        loop {
            let y: Vec<f64> = (0..d).map(|k| grids[k][idx[k]]).collect();
            let vol: f64 = y.iter().product();
            let open = (0..n)
                .filter(|&i| points.point(i).iter().zip(&y).all(|(a, b)| a < b))
                .count();
            let closed = (0..n)
                .filter(|&i| points.point(i).iter().zip(&y).all(|(a, b)| a <= b))
                .count();
            best = best
                .max(vol - open as f64 / n as f64)
                .max(closed as f64 / n as f64 - vol);
            let mut k = 0;
            loop {
                if k == d {
                    return best;
                }
                idx[k] += 1;
                if idx[k] < grids[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }

    /// Dyadic points on a coarse grid: exact in f64 and full of ties.
    fn grid_points(n: usize, d: usize, q: u32, seed: u64) -> Vec<f64> {
        let mut rng = SmallRng::seed_from_u64(seed);
        let m = 1u32 << q;
        (0..n * d)
            .map(|_| rng.random_range(0..=m) as f64 / m as f64)
            .collect()
    }

    #[test]
    fn exact_algorithms_match_brute_force_with_ties_and_ones() {
        for d in 1..=4 {
            for seed in 0..12 {
                let n = 1 + (seed as usize * 7) % 13;
                let data = grid_points(n, d, 3, seed + 100 * d as u64);
                let p = PointSet::new(&data, d).unwrap();
                let s = star_exact(&p);
                assert_eq!(s.lower, brute(&p), "d={d} seed={seed} data={data:?}");
                assert_eq!(
                    s.witness.local_discrepancy(n),
                    s.lower,
                    "witness d={d} seed={seed}"
                );
                assert_eq!(s.witness.corner.len(), d);
            }
        }
    }

    #[test]
    fn bounds_bracket_the_exact_value() {
        for d in 2..=4 {
            for seed in 0..6 {
                let n = 5 + seed as usize * 9;
                let data = grid_points(n, d, 5, seed + 7);
                let p = PointSet::new(&data, d).unwrap();
                let e = star_exact(&p).lower;
                for cells in [0, 10, 300, 100_000] {
                    let b = star_bounds(
                        &p,
                        &StarOptions {
                            max_cells: cells,
                            ..StarOptions::default()
                        },
                    );
                    assert!(
                        b.lower <= e && e <= b.upper,
                        "d={d} seed={seed} cells={cells}: {b:?} vs {e}"
                    );
                    assert!(b.witness.local_discrepancy(n) >= b.lower);
                }
                // with a large budget the interval closes onto the exact value
                let b = star_bounds(
                    &p,
                    &StarOptions {
                        max_cells: 1_000_000,
                        ..StarOptions::default()
                    },
                );
                assert!(b.upper - b.lower < 1e-12, "d={d} seed={seed}: {b:?}");
            }
        }
    }
}
