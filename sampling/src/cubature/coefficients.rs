//! The coefficient estimates both stopping rules keep, stored in the order of the map
//! `κ ↦ k̃(κ)` that lists each aliasing class's coefficients in decreasing size.
//!
//! Position `p` holds the coefficient of wavenumber `kappa[p]`. Keeping the values in
//! position order rather than wavenumber order makes the rules' inner loops sequential:
//! the reordering compares positions `i` and `i + 2^l`, and the bound sums positions
//! `2^{m−r−1} … 2^{m−r}`; the one scattered read left per position is the new
//! half-transform's value at `kappa[p]` after a doubling. The arithmetic on every
//! coefficient is that of the wavenumber-ordered form (QMCPy's `_update_kappanumap`), so
//! the rules stop where QMCPy's do.

use super::reserve;
use crate::Result;
use rayon::prelude::*;

/// Work per rayon task: below it the loops run on the calling thread.
const MIN_TASK: usize = 1 << 14;

/// Coefficients in `κ` order, with the map itself.
pub(super) struct Ordered<T> {
    kappa: Vec<usize>,
    coef: Vec<T>,
}

impl<T: Copy + Send + Sync> Ordered<T> {
    /// The `2^m` coefficients of the first transform (in wavenumber order), reordered at
    /// every level.
    pub(super) fn new(coef: Vec<T>, m: u32, mag: impl Fn(&T) -> f64 + Sync) -> Self {
        debug_assert_eq!(coef.len(), 1 << m);
        let mut s = Ordered {
            kappa: (0..coef.len()).collect(),
            coef,
        };
        s.reorder(m as i64 - 1, 0, m, mag);
        s
    }

    /// After the sample size doubles from `n` to `2n`: `split(k, c)` gives the new
    /// coefficients of wavenumbers `k` and `k + n` from the old one `c` of `k`; the map
    /// extends by `k ↦ k + n` on the new positions.
    pub(super) fn double(&mut self, split: impl Fn(usize, T) -> (T, T) + Sync) -> Result<()> {
        let n = self.kappa.len();
        let mut upper = Vec::new();
        reserve(&mut upper, n, "the coefficients")?;
        upper.extend_from_slice(&self.coef);
        reserve(&mut self.coef, n, "the coefficients")?;
        reserve(&mut self.kappa, n, "the coefficient map")?;
        self.coef
            .par_iter_mut()
            .zip(upper.par_iter_mut())
            .zip(self.kappa.par_iter())
            .with_min_len(MIN_TASK)
            .for_each(|((lo, hi), &k)| (*lo, *hi) = split(k, *lo));
        self.coef.extend(upper);
        self.kappa.extend_from_within(..);
        self.kappa[n..]
            .par_iter_mut()
            .with_min_len(MIN_TASK)
            .for_each(|k| *k += n);
        Ok(())
    }

    /// Level by level from `from` down to `to + 1`, puts the larger (by `mag`) of each pair
    /// of aliased coefficients first, in every block of `2^(l+1)` positions.
    pub(super) fn reorder(&mut self, from: i64, to: i64, m: u32, mag: impl Fn(&T) -> f64 + Sync) {
        debug_assert_eq!(self.kappa.len(), 1 << m);
        let mut l = from;
        while l > to {
            let nl = 1usize << l;
            let coef = &self.coef;
            let larger = |&i: &usize| mag(&coef[nl + i]) > mag(&coef[i]);
            // Small levels on this thread: rayon's plumbing costs more than they do.
            let flips: Vec<usize> = if nl < MIN_TASK {
                (1..nl).filter(larger).collect()
            } else {
                (1..nl)
                    .into_par_iter()
                    .with_min_len(MIN_TASK)
                    .filter(larger)
                    .collect()
            };
            let swap = |(kappa, coef): (&mut [usize], &mut [T])| {
                for &f in &flips {
                    kappa.swap(f, nl + f);
                    coef.swap(f, nl + f);
                }
            };
            if self.kappa.len() < MIN_TASK {
                self.kappa
                    .chunks_mut(2 * nl)
                    .zip(self.coef.chunks_mut(2 * nl))
                    .for_each(swap);
            } else {
                self.kappa
                    .par_chunks_mut(2 * nl)
                    .zip(self.coef.par_chunks_mut(2 * nl))
                    .with_min_len(MIN_TASK / (2 * nl) + 1)
                    .for_each(swap);
            }
            l -= 1;
        }
    }

    /// The data-driven error bound: the inflation factor times the sum of the magnitudes
    /// at positions `2^mll … 2^(mll+1)` (Hickernell & Jiménez Rugama's `S̃_{m−r}(m)`).
    pub(super) fn bound(&self, m: u32, mll: i64, mag: impl Fn(&T) -> f64) -> f64 {
        let nll = 1usize << mll;
        super::fudge(m) * self.coef[nll..2 * nll].iter().map(mag).sum::<f64>()
    }

    /// The sum of the magnitudes at positions `2^(l−1) … 2^l` (level `l ≥ 1`), `S̃_l(m)`.
    pub(super) fn level_sum(&self, l: u32, mag: impl Fn(&T) -> f64) -> f64 {
        let lo = 1usize << (l - 1);
        self.coef[lo..(2 * lo).min(self.coef.len())]
            .iter()
            .map(mag)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wavenumber-ordered form of the same steps, as QMCPy writes them.
    fn reorder_by_wavenumber(kappa: &mut [usize], yt: &[f64], from: i64, to: i64, m: u32) {
        let mut l = from;
        while l > to {
            let nl = 1usize << l;
            let flips: Vec<usize> = (1..nl)
                .filter(|&i| yt[kappa[nl + i]].abs() > yt[kappa[i]].abs())
                .collect();
            for a in (0..(1usize << m) - 1).step_by(2 * nl) {
                for &f in &flips {
                    kappa.swap(a + f, a + nl + f);
                }
            }
            l -= 1;
        }
    }

    #[test]
    fn position_order_reproduces_the_wavenumber_ordered_map_through_doublings() {
        let value = |k: usize| ((k as f64 * 0.754_877_666).fract() - 0.5) / (1.0 + k as f64);
        let m0 = 10u32;
        let mut yt: Vec<f64> = (0..1usize << m0).map(value).collect();
        let mut kappa: Vec<usize> = (0..yt.len()).collect();
        reorder_by_wavenumber(&mut kappa, &yt, m0 as i64 - 1, 0, m0);
        let mut ordered = Ordered::new(yt.clone(), m0, |v: &f64| v.abs());
        for m in m0 + 1..=17 {
            let n = yt.len();
            let w: Vec<f64> = (0..n).map(|k| value(k + 7 * n) * 0.5).collect();
            let upper: Vec<f64> = yt.iter().zip(&w).map(|(t, w)| (t - w) / 2.0).collect();
            for (t, w) in yt.iter_mut().zip(&w) {
                *t = (*t + w) / 2.0;
            }
            yt.extend(upper);
            let shifted: Vec<usize> = kappa.iter().map(|k| k + n).collect();
            kappa.extend(shifted);
            let mll = m as i64 - 5;
            reorder_by_wavenumber(&mut kappa, &yt, m as i64 - 1, mll, m);
            ordered
                .double(|k, t| ((t + w[k]) / 2.0, (t - w[k]) / 2.0))
                .unwrap();
            ordered.reorder(m as i64 - 1, mll, m, |v| v.abs());
            assert_eq!(ordered.kappa, kappa, "m {m}");
            assert!(
                kappa
                    .iter()
                    .zip(&ordered.coef)
                    .all(|(&k, c)| c.to_bits() == yt[k].to_bits())
            );
            let direct: f64 = kappa[1 << mll..2 << mll].iter().map(|&k| yt[k].abs()).sum();
            assert_eq!(
                ordered.bound(m, mll, |v| v.abs()),
                super::super::fudge(m) * direct
            );
        }
    }
}
