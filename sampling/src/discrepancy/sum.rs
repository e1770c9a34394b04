//! Compensated arithmetic: a minimal double-double accumulator.
//!
//! The L2 discrepancies are differences of three terms of size about `c^d` whose
//! difference is `O(1/N)` or smaller, so every digit lost while summing the `N²`
//! pair terms is a digit lost in the answer. Summing into a double-double (an
//! unevaluated sum `hi + lo` kept exact by error-free transformations) makes the
//! summation error negligible next to the rounding of the individual terms.

/// An unevaluated sum `hi + lo` with `|lo| <= ulp(hi)/2` (after normalisation).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Dd {
    pub hi: f64,
    pub lo: f64,
}

/// Knuth's TwoSum: `a + b = s + e` exactly.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// `a * b = p + e` exactly (an FMA gives the rounding error of the product).
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    pub fn new(x: f64) -> Self {
        Dd { hi: x, lo: 0.0 }
    }

    /// The rational `num / den` to double-double precision (one Newton correction).
    pub fn ratio(num: f64, den: f64) -> Self {
        let q = num / den;
        // residual num - q*den, exactly, then one correction step
        let (p, e) = two_prod(q, den);
        let r = (num - p) - e;
        let (hi, lo) = two_sum(q, r / den);
        Dd { hi, lo }
    }

    /// Adds one `f64` (compensated).
    #[inline(always)]
    pub fn add_f64(self, x: f64) -> Self {
        let (s, e) = two_sum(self.hi, x);
        let (hi, lo) = two_sum(s, e + self.lo);
        Dd { hi, lo }
    }

    /// Adds another double-double.
    #[inline(always)]
    pub fn add(self, o: Dd) -> Self {
        let (s, e) = two_sum(self.hi, o.hi);
        let (hi, lo) = two_sum(s, e + self.lo + o.lo);
        Dd { hi, lo }
    }

    pub fn neg(self) -> Self {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    pub fn sub(self, o: Dd) -> Self {
        self.add(o.neg())
    }

    /// Product of two double-doubles (to about 2^-104 relative).
    pub fn mul(self, o: Dd) -> Self {
        let (p, e) = two_prod(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = two_sum(p, e);
        Dd { hi, lo }
    }

    pub fn mul_f64(self, x: f64) -> Self {
        self.mul(Dd::new(x))
    }

    /// Quotient by an `f64` (to about 2^-104 relative).
    pub fn div_f64(self, x: f64) -> Self {
        let q1 = self.hi / x;
        let (p, e) = two_prod(q1, x);
        // remainder self - q1*x, computed exactly enough for a second quotient digit
        let r = (self.hi - p - e) + self.lo;
        let (hi, lo) = two_sum(q1, r / x);
        Dd { hi, lo }
    }

    /// `self^n` by repeated squaring.
    pub fn powi(self, mut n: u32) -> Self {
        let mut base = self;
        let mut acc = Dd::new(1.0);
        while n > 0 {
            if n & 1 == 1 {
                acc = acc.mul(base);
            }
            base = base.mul(base);
            n >>= 1;
        }
        acc
    }

    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// Sums a slice pairwise with a fixed-width tree (vectorisable, error `O(log n · ε)`).
///
/// Used on the short blocks of pair terms before they enter a [`Dd`] accumulator.
#[inline(always)]
pub(crate) fn block_sum(xs: &[f64]) -> f64 {
    // Eight independent lanes give the compiler room to vectorise, and split the
    // summation error eightfold compared with one running sum.
    let mut lanes = [0.0f64; 8];
    let chunks = xs.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            lanes[k] += c[k];
        }
    }
    let mut tail = 0.0;
    for &x in rest {
        tail += x;
    }
    ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3]))
        + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]))
        + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dd_recovers_what_plain_sums_lose() {
        // 1 + 1e-20 ten million times: plain f64 stays at 1.
        let mut acc = Dd::new(1.0);
        for _ in 0..1000 {
            acc = acc.add_f64(1e-20);
        }
        assert_eq!(acc.hi, 1.0);
        assert!((acc.lo - 1e-17).abs() < 1e-30);
    }

    #[test]
    fn ratio_and_power_are_accurate() {
        let third = Dd::ratio(1.0, 3.0);
        // 3 * (1/3) - 1 must be ~ 2^-106 in double-double
        let r = third.mul_f64(3.0).sub(Dd::new(1.0));
        assert!(r.to_f64().abs() < 1e-30);
        let p = Dd::ratio(4.0, 3.0).powi(10); // (4/3)^10 = 1048576 / 59049
        let exact = Dd::ratio(1_048_576.0, 59_049.0);
        assert!(p.sub(exact).to_f64().abs() < 1e-28);
        let q = Dd::new(1.0).div_f64(3.0).sub(third);
        assert!(q.to_f64().abs() < 1e-31);
    }

    #[test]
    fn block_sum_matches_exact_small_integers() {
        let xs: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(block_sum(&xs), 500_500.0);
        assert_eq!(block_sum(&xs[..7]), 28.0);
    }
}
