//! Convergence studies: measured error against sample count and against run time, with fitted
//! rates (`ir converge`).
//!
//! * [`integrals`]: study 1, integrals with known values ([`sampling::cubature::integrands`]: Genz's
//!   families in `d = 2…32`, a disc and a triangle in 2-D), and study 2, anti-aliasing of
//!   pixels crossed by an edge.
//! * [`higher_order`]: study 1's series of Dick's interlaced Sobol nets of order 1…4 on smooth,
//!   non-periodic integrands.
//! * [`images`]: study 3, the Cornell box image against the number of VPLs, and study 4,
//!   error against wall time for Instant Radiosity (Keller's walk, and the VPLs sampled where
//!   the camera looks) and the path tracer, on the Cornell box or the two rooms.
//!
//! Every study returns [`Row`]s, one per sequence × N × repetition, which [`summarise`] groups
//! into [`Series`] (RMSE over the repetitions at each N) with a least-squares [`fit::LogLogFit`].
//!
//! # Randomising deterministic sequences
//! An RMSE over `R` repetitions needs `R` independent estimates. Randomised kinds (random,
//! scrambled Halton, Owen-Sobol, jittered Hammersley, …) get a new seed per repetition. The
//! deterministic ones (Halton, Sobol, Hammersley) get a Cranley–Patterson rotation: the whole
//! point set shifted by one uniform random vector modulo 1, a new one per repetition. The
//! rotation keeps the estimator unbiased and keeps the low discrepancy (up to a factor `2^d`),
//! so the rate is the deterministic sequence's, while the alternative — one unrandomised run
//! (`R = 1`) — gives an error that oscillates with `N` by orders of magnitude and a slope whose
//! least-squares error bar means little. The price: a rotated Sobol set is no longer a digital
//! net, so it does not show the `N^{-3/2}` of Owen scrambling; that is what Owen-Sobol is for.
//! Study 2 does not rotate: there the random edge is the randomisation, as in a rendered image
//! where every pixel uses the same pattern and edges fall where they fall.

pub mod fit;
pub mod higher_order;
pub mod images;
pub mod integrals;
pub mod parts;

use crate::error::{Error, Result};
use fit::{LogLogFit, fit_loglog};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One measurement: one sequence, one `N`, one repetition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Study name (`integrals`, `pixels`, …).
    pub study: String,
    /// The test case inside the study (an integrand name such as `gaussian-d2`).
    pub case: String,
    /// Dimension of the integrand.
    pub dims: usize,
    /// Sequence or sampler name.
    pub sequence: String,
    /// Number of samples.
    pub n: u64,
    /// Repetition index.
    pub rep: u32,
    /// Seed of the repetition's randomisation.
    pub seed: u64,
    /// The estimate.
    pub estimate: f64,
    /// The exact value.
    pub exact: f64,
    /// The error: relative, `|estimate − exact| / scale`, for integrals (the scale is `|exact|`,
    /// or the L2 norm for the oscillatory family: [`sampling::cubature::integrands::Integrand::error_scale`]);
    /// the absolute coverage error for pixels.
    pub error: f64,
    /// Wall time of the estimate on one thread, seconds (point generation and evaluation).
    pub wall_s: f64,
}

/// The RMSE of one sequence on one case at one `N`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeriesPoint {
    /// Number of samples.
    pub n: u64,
    /// Root mean square of the repetitions' errors.
    pub rmse: f64,
    /// Mean wall time of one estimate, seconds.
    pub wall_s: f64,
    /// Repetitions averaged.
    pub reps: usize,
}

/// One sequence on one case: its RMSE curve and the fitted rate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    /// Study name.
    pub study: String,
    /// Test case.
    pub case: String,
    /// Dimension.
    pub dims: usize,
    /// Sequence name.
    pub sequence: String,
    /// RMSE by `N`, ascending.
    pub points: Vec<SeriesPoint>,
    /// Fit of `ln RMSE` against `ln N`; `None` where fewer than three points have a positive RMSE.
    pub fit: Option<LogLogFit>,
    /// The rate theory predicts for this sequence and case, where there is a clear one.
    pub expected_slope: Option<f64>,
}

/// Groups rows by (study, case, sequence), computes the RMSE at each `N` and fits the slope.
/// `expected(case_dims, smooth-or-not, sequence)` supplies the theoretical rate.
pub fn summarise(rows: &[Row], expected: impl Fn(&Row) -> Option<f64>) -> Vec<Series> {
    // BTreeMap keeps the output order stable from run to run.
    let mut groups: BTreeMap<(String, String, String), BTreeMap<u64, Vec<&Row>>> = BTreeMap::new();
    for r in rows {
        groups
            .entry((r.study.clone(), r.case.clone(), r.sequence.clone()))
            .or_default()
            .entry(r.n)
            .or_default()
            .push(r);
    }
    groups
        .into_iter()
        .map(|((study, case, sequence), by_n)| {
            let first = by_n.values().next().and_then(|v| v.first().copied());
            let dims = first.map_or(0, |r| r.dims);
            let expected_slope = first.and_then(&expected);
            let points: Vec<SeriesPoint> = by_n
                .into_iter()
                .map(|(n, rs)| {
                    let k = rs.len() as f64;
                    SeriesPoint {
                        n,
                        rmse: (rs.iter().map(|r| r.error * r.error).sum::<f64>() / k).sqrt(),
                        wall_s: rs.iter().map(|r| r.wall_s).sum::<f64>() / k,
                        reps: rs.len(),
                    }
                })
                .collect();
            // Exact zeros (a QMC rule that happens to hit the value) cannot enter a log fit.
            let (xs, ys): (Vec<f64>, Vec<f64>) = points
                .iter()
                .filter(|p| p.rmse > 0.0)
                .map(|p| (p.n as f64, p.rmse))
                .unzip();
            let fit = fit_loglog(&xs, &ys).ok();
            Series {
                study,
                case,
                dims,
                sequence,
                points,
                fit,
                expected_slope,
            }
        })
        .collect()
}

/// The rows as CSV with a header line.
///
/// ```
/// use radiosity::convergence::{Row, to_csv};
/// let row = Row { study: "integrals".into(), case: "disc".into(), dims: 2, sequence: "sobol".into(),
///     n: 16, rep: 0, seed: 7, estimate: 0.3, exact: 0.31, error: 0.032, wall_s: 1e-6 };
/// let csv = to_csv(&[row]);
/// assert!(csv.starts_with("study,case,dims,sequence,n,rep,seed,estimate,exact,error,wall_s\n"));
/// assert_eq!(csv.lines().count(), 2);
/// ```
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("study,case,dims,sequence,n,rep,seed,estimate,exact,error,wall_s\n");
    for r in rows {
        // Names are generated by the crate (no commas or quotes), so no quoting is needed.
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{:e},{:e},{:e},{:e}",
            r.study,
            r.case,
            r.dims,
            r.sequence,
            r.n,
            r.rep,
            r.seed,
            r.estimate,
            r.exact,
            r.error,
            r.wall_s
        );
    }
    s
}

/// The `log2 N` range of a study: checked once for every study.
pub(crate) fn check_range(log2_min: u32, log2_max: u32, max: u32) -> Result<()> {
    if log2_min > log2_max || log2_max > max {
        return Err(Error::InvalidSetting {
            name: "log2-n",
            reason: format!("need log2_min ≤ log2_max ≤ {max} (got {log2_min}..={log2_max})"),
        });
    }
    if log2_max - log2_min < 2 {
        return Err(Error::InvalidSetting {
            name: "log2-n",
            reason: format!(
                "a slope needs at least 3 values of N (got 2^{log2_min}..=2^{log2_max})"
            ),
        });
    }
    Ok(())
}

/// A seed for repetition `rep` of a study seeded with `base`, well mixed so that nearby
/// repetitions get unrelated randomisations.
pub(crate) fn rep_seed(base: u64, salt: u64, rep: u32) -> u64 {
    // SplitMix64 finaliser.
    let mut z = base ^ salt.rotate_left(32) ^ u64::from(rep).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(seq: &str, n: u64, rep: u32, error: f64) -> Row {
        Row {
            study: "s".into(),
            case: "c".into(),
            dims: 2,
            sequence: seq.into(),
            n,
            rep,
            seed: 0,
            estimate: 0.0,
            exact: 1.0,
            error,
            wall_s: 1.0,
        }
    }

    #[test]
    fn summarise_takes_the_rms_over_repetitions_and_fits_it() {
        let mut rows = Vec::new();
        for k in 2..8u32 {
            let n = 1u64 << k;
            // Errors ±e with e = N^{-1/2}: the RMS is exactly e.
            let e = (n as f64).powf(-0.5);
            rows.push(row("a", n, 0, e));
            rows.push(row("a", n, 1, -e));
        }
        rows.push(row("b", 4, 0, 0.1));
        let s = summarise(&rows, |_| Some(-0.5));
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].points.len(), 6);
        assert!((s[0].points[0].rmse - 0.5).abs() < 1e-15);
        let fit = s[0].fit.unwrap();
        assert!((fit.slope + 0.5).abs() < 1e-12);
        // One point: no fit, but still reported.
        assert!(s[1].fit.is_none());
        assert_eq!(s[0].expected_slope, Some(-0.5));
    }
}
