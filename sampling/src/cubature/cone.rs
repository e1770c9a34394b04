//! Necessary conditions of the cone that the guaranteed rules' error bounds rest on, checked
//! on the rules' own data.
//!
//! The bound `fudge(m) · S̃_{m−r}(m)` of Hickernell and Jiménez Rugama (2016) for digital
//! nets, and of Jiménez Rugama and Hickernell (2016) for rank-1 lattices, holds for integrands
//! in a cone `C` whose Walsh (or Fourier) coefficients decay steadily. No finite sample can
//! show that an integrand lies in `C`, but the samples can contradict it, in two ways:
//!
//! 1. When `f ∈ C` every interval `mean_m ± bound_m` the rule forms contains `∫ f`, so the
//!    intervals of all the sample sizes it went through have a point in common. Disjoint
//!    intervals prove `f ∉ C`: the bound jumped between levels.
//! 2. For `ℓ* ≤ ℓ ≤ m` the papers' lemma brackets the true level sum `S_ℓ(f)` by the
//!    data-driven one, `S̃_ℓ(m) / (1 + ω̂ω̊(m−ℓ)) ≤ S_ℓ(f) ≤ S̃_ℓ(m) / (1 − ω̂ω̊(m−ℓ))` (the
//!    upper end where `ω̂ω̊ < 1`); brackets from different `m` that do not intersect prove
//!    `f ∉ C`. This is the check of GAIL's `cubSobol_g` and `cubLattice_g` (their exit flag
//!    2), with their constants: `ℓ* = m_init − r`, `ω̊(k) = 2^−k`,
//!    `ω̂(k) = fudge(k) / ((1 + fudge(r)) ω̊(r))`.
//!
//! A rule that stops at its first sample size has nothing to compare, so the check is silent
//! there; and passing it never proves that `f ∈ C`. Comparisons below the rounding noise of
//! the transforms are skipped, so that an integrand the rule integrates exactly (whose
//! coefficients are rounding noise) is not reported.

use super::{R_LAG, fudge};

/// Evidence, from the rule's own samples, that the integrand is outside the cone its error
/// bound assumes: the bound is then not guaranteed (and may be far too small).
#[derive(Clone, Debug, PartialEq)]
pub enum ConeViolation {
    /// The intervals `mean ± bound` at `first` and `second` points are disjoint, so at least
    /// one of them does not hold the integral.
    DisjointIntervals {
        /// Points of the interval with the larger lower end.
        first: u64,
        /// Points of the interval with the smaller upper end.
        second: u64,
    },
    /// The coefficient sums of level `level` at `first` and `second` points differ by more
    /// than the cone's decay allows.
    LevelSums {
        /// The level `ℓ` (coefficients `2^(ℓ−1) … 2^ℓ − 1` after the reordering).
        level: u32,
        /// Points of the sample whose sum gives the larger lower bracket.
        first: u64,
        /// Points of the sample whose sum gives the smaller upper bracket.
        second: u64,
    },
}

impl std::fmt::Display for ConeViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConeViolation::DisjointIntervals { first, second } => write!(
                f,
                "the error intervals at {first} and {second} points are disjoint (the bound jumped between sample sizes)"
            ),
            ConeViolation::LevelSums {
                level,
                first,
                second,
            } => write!(
                f,
                "the level-{level} coefficient sums at {first} and {second} points differ by more than the cone allows (the coefficients do not decay steadily)"
            ),
        }
    }
}

/// `ω̂(k) ω̊(k)` with GAIL's constants.
fn omega_product(k: u32) -> f64 {
    let circ = |k: u32| 2f64.powi(-(k as i32));
    let hat = fudge(k) / ((1.0 + fudge(R_LAG)) * circ(R_LAG));
    hat * circ(k)
}

/// The brackets and intervals seen so far.
pub(super) struct ConeCheck {
    l_star: u32,
    /// Per level `ℓ* + i`: the largest lower bracket and the smallest upper one, each with
    /// the sample size it came from.
    low: Vec<(f64, u64)>,
    up: Vec<(f64, u64)>,
    /// The largest lower end and smallest upper end of the intervals, with their sizes.
    lo: (f64, u64),
    hi: (f64, u64),
    /// Sample sizes observed.
    pub(super) levels: u32,
    /// The first violation of each kind.
    disjoint: Option<ConeViolation>,
    sums: Option<ConeViolation>,
}

impl ConeCheck {
    pub(super) fn new(m_init: u32, m_limit: u32) -> Self {
        let l_star = m_init.saturating_sub(R_LAG).max(1);
        let count = (m_limit + 1).saturating_sub(l_star) as usize;
        ConeCheck {
            l_star,
            low: vec![(f64::NEG_INFINITY, 0); count],
            up: vec![(f64::INFINITY, 0); count],
            lo: (f64::NEG_INFINITY, 0),
            hi: (f64::INFINITY, 0),
            levels: 0,
            disjoint: None,
            sums: None,
        }
    }

    /// The violations found: disjoint intervals first (the bound itself failed at some
    /// sample size), then inconsistent level sums (the cone's decay failed).
    pub(super) fn violations(&self) -> Vec<ConeViolation> {
        self.disjoint.iter().chain(&self.sums).cloned().collect()
    }

    /// Adds the sample of `2^m` points: its interval `mean ± bound`, and `level_sum(ℓ)`, the
    /// sum of the coefficient magnitudes at positions `2^(ℓ−1) … 2^ℓ` for `ℓ* ≤ ℓ ≤ m`.
    /// `scale` is the mean magnitude of the sampled values, which sets the rounding noise.
    pub(super) fn observe(
        &mut self,
        m: u32,
        mean: f64,
        bound: f64,
        scale: f64,
        level_sum: impl Fn(u32) -> f64,
    ) {
        let n = 1u64 << m;
        self.levels += 1;
        // Rounding of one transformed coefficient: about m ε of the values' magnitude.
        let noise = 4.0 * f64::from(m.max(1)) * f64::EPSILON * scale;
        if mean - bound > self.lo.0 {
            self.lo = (mean - bound, n);
        }
        if mean + bound < self.hi.0 {
            self.hi = (mean + bound, n);
        }
        if self.disjoint.is_none() && self.lo.0 - self.hi.0 > 16.0 * noise {
            self.disjoint = Some(ConeViolation::DisjointIntervals {
                first: self.lo.1,
                second: self.hi.1,
            });
        }
        for l in self.l_star..=m {
            let i = (l - self.l_star) as usize;
            if i >= self.low.len() {
                break;
            }
            let s = level_sum(l);
            // A sum within the noise of its 2^(ℓ−1) coefficients says nothing.
            if s.is_nan() || s <= noise * 2f64.powi(l as i32) {
                continue;
            }
            let c = omega_product(m - l);
            let lower = s / (1.0 + c);
            if lower > self.low[i].0 {
                self.low[i] = (lower, n);
            }
            if c < 1.0 {
                let upper = s / (1.0 - c);
                if upper < self.up[i].0 {
                    self.up[i] = (upper, n);
                }
            }
            if self.sums.is_none() && self.low[i].0 > self.up[i].0 {
                self.sums = Some(ConeViolation::LevelSums {
                    level: l,
                    first: self.low[i].1,
                    second: self.up[i].1,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gail_constants_give_an_upper_bracket_from_three_levels_apart() {
        // fudge(k) = 5·2^−k, r = 4: ω̂ω̊(k) = 80 / 1.3125 · 4^−k.
        assert!((omega_product(0) - 80.0 / 1.3125).abs() < 1e-12);
        assert!(omega_product(2) > 1.0 && omega_product(3) < 1.0);
    }

    #[test]
    fn disjoint_intervals_and_inconsistent_sums_are_reported() {
        let mut c = ConeCheck::new(10, 20);
        c.observe(10, 1.0, 0.01, 1.0, |_| 1.0);
        assert_eq!(c.violations(), []);
        c.observe(11, 1.1, 0.01, 1.0, |_| 1.0);
        assert_eq!(
            c.violations(),
            [ConeViolation::DisjointIntervals {
                first: 2048,
                second: 1024
            }]
        );
        // Level 6 seen with sum 1 at m = 10 (bracket up to 1/(1 − ω̂ω̊(4)) ≈ 1.3), then 100
        // at m = 11 (bracket from 100/(1 + ω̂ω̊(5)) ≈ 94).
        let mut c = ConeCheck::new(10, 20);
        c.observe(10, 1.0, 0.5, 1.0, |_| 1.0);
        c.observe(11, 1.0, 0.5, 1.0, |l| if l == 6 { 100.0 } else { 1.0 });
        assert!(
            matches!(
                c.violations()[..],
                [ConeViolation::LevelSums { level: 6, .. }]
            ),
            "{:?}",
            c.violations()
        );
        // Sums in the rounding noise are not compared.
        let mut c = ConeCheck::new(10, 20);
        c.observe(10, 1.0, 0.5, 1.0, |_| 1e-18);
        c.observe(11, 1.0, 0.5, 1.0, |_| 1e-14);
        assert_eq!(c.violations(), []);
    }
}
