//! Least-squares fits of `log error = c + slope · log N`, with the slope's standard error,
//! Student-t confidence intervals and the confidence band of the fitted line.

use crate::error::{Error, Result};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A fitted straight line on log–log data (natural logarithms of both axes; the slope does not
/// depend on the base).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LogLogFit {
    /// Fitted slope (the convergence rate: error ∝ N^slope).
    pub slope: f64,
    /// Standard error of the slope.
    pub slope_se: f64,
    /// Intercept: `ln error` at `ln N = 0`.
    pub intercept: f64,
    /// Lower end of the 95 % confidence interval of the slope.
    pub slope_ci_low: f64,
    /// Upper end of the 95 % confidence interval of the slope.
    pub slope_ci_high: f64,
    /// Number of points fitted.
    pub points: usize,
    /// Coefficient of determination.
    pub r2: f64,
    /// Mean of the fitted `ln N` (for the confidence band).
    pub x_mean: f64,
    /// `Σ (ln N − mean)²` (for the confidence band).
    pub sxx: f64,
    /// Residual standard deviation.
    pub residual_sd: f64,
    /// The two-sided 95 % Student-t quantile with `points − 2` degrees of freedom.
    pub t95: f64,
}

impl LogLogFit {
    /// The fitted error at `n`.
    pub fn predict(&self, n: f64) -> f64 {
        (self.intercept + self.slope * n.ln()).exp()
    }

    /// The 95 % confidence band of the fitted *line* (not of single observations) at `n`.
    pub fn band(&self, n: f64) -> (f64, f64) {
        let x = n.ln();
        let y = self.intercept + self.slope * x;
        let half = self.t95
            * self.residual_sd
            * (1.0 / self.points as f64 + (x - self.x_mean).powi(2) / self.sxx).sqrt();
        ((y - half).exp(), (y + half).exp())
    }
}

/// Fits `ln y = c + slope · ln x` by ordinary least squares.
///
/// Needs at least three points (two leave no residual to estimate the error from) with
/// positive, finite coordinates and at least two distinct `x`.
///
/// ```
/// use radiosity::convergence::fit::fit_loglog;
/// let xs = [16.0, 64.0, 256.0, 1024.0];
/// let ys: Vec<f64> = xs.iter().map(|x: &f64| 3.0 * x.powf(-0.5)).collect();
/// let f = fit_loglog(&xs, &ys).unwrap();
/// assert!((f.slope + 0.5).abs() < 1e-12 && f.slope_se < 1e-12);
/// assert!(fit_loglog(&[1.0, 2.0], &[1.0, 0.5]).is_err());
/// ```
pub fn fit_loglog(xs: &[f64], ys: &[f64]) -> Result<LogLogFit> {
    let bad = |reason: String| Error::InvalidSetting {
        name: "fit",
        reason,
    };
    if xs.len() != ys.len() {
        return Err(bad(format!(
            "{} abscissae but {} ordinates",
            xs.len(),
            ys.len()
        )));
    }
    if xs.len() < 3 {
        return Err(bad(format!(
            "a slope with an error bar needs at least 3 points (got {})",
            xs.len()
        )));
    }
    if let Some((x, y)) = xs
        .iter()
        .zip(ys)
        .find(|(x, y)| !(x.is_finite() && **x > 0.0 && y.is_finite() && **y > 0.0))
    {
        return Err(bad(format!(
            "log–log data must be positive and finite (got ({x}, {y}))"
        )));
    }
    let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
    let m = lx.len() as f64;
    let x_mean = lx.iter().sum::<f64>() / m;
    let y_mean = ly.iter().sum::<f64>() / m;
    let sxx: f64 = lx.iter().map(|x| (x - x_mean).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return Err(bad("all abscissae are equal".into()));
    }
    let sxy: f64 = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (x - x_mean) * (y - y_mean))
        .sum();
    let syy: f64 = ly.iter().map(|y| (y - y_mean).powi(2)).sum();
    let slope = sxy / sxx;
    let intercept = y_mean - slope * x_mean;
    let sse: f64 = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (y - intercept - slope * x).powi(2))
        .sum();
    let dof = m - 2.0;
    let residual_sd = (sse / dof).sqrt();
    let slope_se = residual_sd / sxx.sqrt();
    let t95 = StudentsT::new(0.0, 1.0, dof)
        .map_err(|e| bad(format!("Student-t: {e}")))?
        .inverse_cdf(0.975);
    let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    Ok(LogLogFit {
        slope,
        slope_se,
        intercept,
        slope_ci_low: slope - t95 * slope_se,
        slope_ci_high: slope + t95 * slope_se,
        points: lx.len(),
        r2,
        x_mean,
        sxx,
        residual_sd,
        t95,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_noisy_power_law_within_its_interval() {
        // Deterministic "noise" with zero mean: the fit must find the slope within its CI.
        let xs: Vec<f64> = (4..=14).map(|k| f64::from(1u32 << k)).collect();
        let noise = [
            0.1, -0.05, 0.02, -0.12, 0.07, 0.0, -0.03, 0.09, -0.08, 0.04, -0.04,
        ];
        let ys: Vec<f64> = xs
            .iter()
            .zip(noise)
            .map(|(x, e)| 2.0 * x.powf(-0.75) * f64::exp(e))
            .collect();
        let f = fit_loglog(&xs, &ys).unwrap();
        assert!(f.slope_ci_low < -0.75 && -0.75 < f.slope_ci_high, "{f:?}");
        assert!(f.slope_se > 0.0 && f.slope_se < 0.02);
        // The t quantile for 9 degrees of freedom.
        assert!((f.t95 - 2.262_157).abs() < 1e-5);
        let (lo, hi) = f.band(256.0);
        assert!(lo < f.predict(256.0) && f.predict(256.0) < hi);
    }

    #[test]
    fn rejects_bad_data() {
        assert!(fit_loglog(&[1.0, 2.0, 4.0], &[1.0, 0.0, 0.5]).is_err());
        assert!(fit_loglog(&[2.0, 2.0, 2.0], &[1.0, 0.9, 0.5]).is_err());
        assert!(fit_loglog(&[1.0, 2.0, 4.0], &[1.0, f64::NAN, 0.5]).is_err());
        assert!(fit_loglog(&[1.0, 2.0, 4.0], &[1.0, 0.5]).is_err());
    }
}
