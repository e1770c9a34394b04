//! The per-coordinate kernels of the L2 discrepancies (the table of the `l2` module's docs),
//! each written so that the pair loop of [`super::l2`] is branch-free and vectorises.

/// One coordinate's kernel, written so that the pair loop is branch-free and vectorises.
///
/// `own(x)` is a per-row constant and `aux(y)` a per-column one (both `|· − ½|` terms for
/// CD and MD), so the inner loop only has `|x − y|` left to compute.
pub(super) trait Kernel: Copy + Send + Sync + 'static {
    const USES_AUX: bool;
    /// `∫∫ k` as a ratio (numerator, denominator) of small integers.
    const FULL: (f64, f64);
    fn own(x: f64) -> f64;
    fn aux(y: f64) -> f64;
    fn pair(x: f64, cx: f64, y: f64, hy: f64) -> f64;
    /// `∫ k(x, y) dy`.
    fn single(x: f64) -> f64;
}

#[derive(Clone, Copy)]
pub(super) struct Star;
impl Kernel for Star {
    // `1 − max(x, y) = min(1 − x, 1 − y)` exactly (rounding is monotone), so with the
    // complements precomputed the pair factor is one `min`; written as a comparison, not
    // `f64::min`, whose NaN rule costs two more vector instructions (there are no NaNs:
    // `PointSet` checks every coordinate is in [0, 1]).
    const USES_AUX: bool = true;
    const FULL: (f64, f64) = (1.0, 3.0);
    #[inline(always)]
    fn own(x: f64) -> f64 {
        1.0 - x
    }
    #[inline(always)]
    fn aux(y: f64) -> f64 {
        1.0 - y
    }
    #[inline(always)]
    fn pair(_: f64, cx: f64, _: f64, hy: f64) -> f64 {
        if cx < hy { cx } else { hy }
    }
    #[inline(always)]
    fn single(x: f64) -> f64 {
        0.5 * (1.0 - x * x)
    }
}

#[derive(Clone, Copy)]
pub(super) struct Centered;
impl Kernel for Centered {
    const USES_AUX: bool = true;
    const FULL: (f64, f64) = (13.0, 12.0);
    #[inline(always)]
    fn own(x: f64) -> f64 {
        1.0 + 0.5 * (x - 0.5).abs()
    }
    #[inline(always)]
    fn aux(y: f64) -> f64 {
        0.5 * (y - 0.5).abs()
    }
    #[inline(always)]
    fn pair(x: f64, cx: f64, y: f64, hy: f64) -> f64 {
        cx + hy - 0.5 * (x - y).abs()
    }
    #[inline(always)]
    fn single(x: f64) -> f64 {
        let a = (x - 0.5).abs();
        1.0 + 0.5 * a - 0.5 * a * a
    }
}

#[derive(Clone, Copy)]
pub(super) struct Wrap;
impl Kernel for Wrap {
    const USES_AUX: bool = false;
    const FULL: (f64, f64) = (4.0, 3.0);
    #[inline(always)]
    fn own(_: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn aux(_: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn pair(x: f64, _: f64, y: f64, _: f64) -> f64 {
        let u = (x - y).abs();
        1.5 - u * (1.0 - u)
    }
    #[inline(always)]
    fn single(_: f64) -> f64 {
        // never used: the single sum of WD is N·(4/3)^d exactly, see `combine`
        4.0 / 3.0
    }
}

#[derive(Clone, Copy)]
pub(super) struct Mixture;
impl Kernel for Mixture {
    const USES_AUX: bool = true;
    const FULL: (f64, f64) = (19.0, 12.0);
    #[inline(always)]
    fn own(x: f64) -> f64 {
        15.0 / 8.0 - 0.25 * (x - 0.5).abs()
    }
    #[inline(always)]
    fn aux(y: f64) -> f64 {
        0.25 * (y - 0.5).abs()
    }
    #[inline(always)]
    fn pair(x: f64, cx: f64, y: f64, hy: f64) -> f64 {
        let u = (x - y).abs();
        cx - hy - 0.75 * u + 0.5 * u * u
    }
    #[inline(always)]
    fn single(x: f64) -> f64 {
        let a = (x - 0.5).abs();
        5.0 / 3.0 - 0.25 * a - 0.25 * a * a
    }
}

#[derive(Clone, Copy)]
pub(super) struct Symmetric;
impl Kernel for Symmetric {
    const USES_AUX: bool = false;
    const FULL: (f64, f64) = (4.0, 3.0);
    #[inline(always)]
    fn own(_: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn aux(_: f64) -> f64 {
        0.0
    }
    #[inline(always)]
    fn pair(x: f64, _: f64, y: f64, _: f64) -> f64 {
        2.0 - 2.0 * (x - y).abs()
    }
    #[inline(always)]
    fn single(x: f64) -> f64 {
        1.0 + 2.0 * x - 2.0 * x * x
    }
}
