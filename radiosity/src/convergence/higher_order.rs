//! Study 1's higher-order series: Dick's interlaced Sobol nets of order `α`
//! ([`sampling::InterlacedSobol`]) on integrands smooth enough for their rate.
//!
//! Dick (SIAM J. Numer. Anal. 46, 2008) proves a worst-case error
//! `O(N^{−α} (log N)^{αd})` for order-`α` digital nets on functions whose mixed partial
//! derivatives up to order `α` in each variable are square integrable; a random digital shift
//! keeps the point set a digital net of the same quality, so the RMSE over shifts has the same
//! rate. For *Owen-scrambled* nets interlaced after scrambling, Dick (Ann. Statist. 39, 2011)
//! proves `O(N^{−α−1/2} (log N)^{…})`. The `lms` series here use Matoušek's random linear
//! scrambling of the `α·d` Sobol dimensions before interlacing, plus a digital shift (QMCPy's
//! `LMS DS`): every scrambled net is still an order-`α` net within Dick's propagation bound on
//! its quality (see [`sampling::sobol::interlaced`]), so the `−α` rate holds for it, but it is not
//! the nested uniform scrambling of the `−α − 1/2` theorem, which is not claimed for it.
//!
//! The integrands are smooth and *not* periodic (a lattice rule would not reach these rates on
//! them), with closed-form integrals accurate to a few ulps: a product of exponentials and a
//! cosine of a linear form. The `N` range of order `α` stops where `N^{−α}` reaches `10^{−12}`
//! ([`HigherOrderNet::log2_cap`]), three orders of magnitude above the round-off of the
//! (compensated) sums, so that the fitted slopes measure the rule and not the arithmetic.

use crate::error::{Error, Result};
use sampling::cubature::integrands::{GenzFamily, Integrand};
use sampling::{
    InterlacedScramble, InterlacedSobol, Sequence, SequenceKind, SequenceOptions, build_sequence,
};
use std::fmt;
use std::str::FromStr;

/// The randomisation of a higher-order series.
///
/// ```
/// use radiosity::convergence::higher_order::{HigherOrderNet, NetRandomisation};
/// assert_eq!(HigherOrderNet::lms(2).randomisation, NetRandomisation::Lms);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NetRandomisation {
    /// A random digital shift of the interlaced points.
    Shift,
    /// Matoušek's linear scrambling of the `α·d` Sobol dimensions, then a digital shift.
    Lms,
}

/// One higher-order series: interlacing order `alpha` and its randomisation.
///
/// ```
/// use radiosity::convergence::higher_order::{HigherOrderNet, NetRandomisation};
/// let net = HigherOrderNet { alpha: 3, randomisation: NetRandomisation::Shift };
/// assert_eq!(net.to_string(), "shift-interlaced-sobol-a3");
/// assert_eq!("shift-interlaced-sobol-a3".parse::<HigherOrderNet>().unwrap(), net);
/// assert_eq!(net.expected_slope(), -3.0);
/// assert_eq!(net.log2_cap(), 13);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct HigherOrderNet {
    /// Interlacing factor (order of the net), 1…[`HigherOrderNet::MAX_ALPHA`].
    pub alpha: u32,
    /// Randomisation.
    pub randomisation: NetRandomisation,
}

/// Decimal digits of error the higher-order series may reach: `N^{−α} ≥ 10^{−12}`.
const ERROR_FLOOR_DIGITS: f64 = 12.0;

impl HigherOrderNet {
    /// The largest order studied: beyond it `N^{−α}` reaches the floor before `N = 2^8`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert!(HigherOrderNet::shift(HigherOrderNet::MAX_ALPHA).log2_cap() >= 8);
    /// ```
    pub const MAX_ALPHA: u32 = 4;

    /// The series of both presets: digitally shifted orders 1 (plain Sobol, the baseline),
    /// 2 and 3, and the linearly scrambled orders 2 and 3.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert!(HigherOrderNet::STUDY.contains(&HigherOrderNet::lms(3)));
    /// ```
    pub const STUDY: [HigherOrderNet; 5] = [
        HigherOrderNet::shift(1),
        HigherOrderNet::shift(2),
        HigherOrderNet::shift(3),
        HigherOrderNet::lms(2),
        HigherOrderNet::lms(3),
    ];

    /// The digitally shifted net of order `alpha`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert_eq!(HigherOrderNet::shift(2).to_string(), "shift-interlaced-sobol-a2");
    /// ```
    pub const fn shift(alpha: u32) -> Self {
        Self {
            alpha,
            randomisation: NetRandomisation::Shift,
        }
    }

    /// The linearly scrambled and shifted net of order `alpha`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert_eq!(HigherOrderNet::lms(3).to_string(), "lms-interlaced-sobol-a3");
    /// ```
    pub const fn lms(alpha: u32) -> Self {
        Self {
            alpha,
            randomisation: NetRandomisation::Lms,
        }
    }

    /// The largest `log2 N` of the series: the last `N = 2^k` with `N^{−α} ≥ 10^{−12}`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert_eq!(HigherOrderNet::shift(2).log2_cap(), 19);
    /// ```
    pub fn log2_cap(self) -> u32 {
        (ERROR_FLOOR_DIGITS * std::f64::consts::LOG2_10 / f64::from(self.alpha.max(1))) as u32
    }

    /// Dick's worst-case rate `−α` (without its log factor), which both randomisations keep.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert_eq!(HigherOrderNet::lms(2).expected_slope(), -2.0);
    /// ```
    pub fn expected_slope(self) -> f64 {
        -f64::from(self.alpha)
    }

    /// The net in `dims` dimensions randomised from `seed`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// use sampling::Sequence;
    /// let a = HigherOrderNet::shift(2).build(2, 1).unwrap();
    /// let b = HigherOrderNet::shift(2).build(2, 2).unwrap();
    /// assert_eq!((a.alpha(), a.dims()), (2, 2));
    /// assert_ne!(a.sample(0, 0), b.sample(0, 0));
    /// ```
    pub fn build(self, dims: usize, seed: u64) -> Result<InterlacedSobol> {
        let scramble = match self.randomisation {
            NetRandomisation::Shift => InterlacedScramble::Shift { seed },
            NetRandomisation::Lms => InterlacedScramble::Lms { seed },
        };
        Ok(InterlacedSobol::scrambled(dims, self.alpha, scramble)?)
    }

    /// An error unless the order is in `1…MAX_ALPHA`.
    ///
    /// ```
    /// use radiosity::convergence::higher_order::HigherOrderNet;
    /// assert!(HigherOrderNet::shift(3).check().is_ok());
    /// assert!(HigherOrderNet::shift(5).check().is_err());
    /// ```
    pub fn check(self) -> Result<()> {
        if !(1..=Self::MAX_ALPHA).contains(&self.alpha) {
            return Err(Error::InvalidSetting {
                name: "higher-order",
                reason: format!(
                    "the interlacing order must be between 1 and {} (got {})",
                    Self::MAX_ALPHA,
                    self.alpha
                ),
            });
        }
        Ok(())
    }
}

impl fmt::Display for HigherOrderNet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = match self.randomisation {
            NetRandomisation::Shift => "shift",
            NetRandomisation::Lms => "lms",
        };
        write!(f, "{r}-interlaced-sobol-a{}", self.alpha)
    }
}

impl FromStr for HigherOrderNet {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::InvalidSetting {
            name: "higher-order",
            reason: format!(
                "unknown higher-order series '{s}' (expected shift-interlaced-sobol-aK or lms-interlaced-sobol-aK)"
            ),
        };
        let (r, alpha) = s.split_once("-interlaced-sobol-a").ok_or_else(bad)?;
        let randomisation = match r {
            "shift" => NetRandomisation::Shift,
            "lms" => NetRandomisation::Lms,
            _ => return Err(bad()),
        };
        let alpha: u32 = alpha.parse().map_err(|_| bad())?;
        let net = HigherOrderNet {
            alpha,
            randomisation,
        };
        net.check()?;
        Ok(net)
    }
}

/// Rates of the product of exponentials, per coordinate.
const EXP_RATES: [f64; 3] = [0.8, 1.3, 1.0];
/// Frequencies of the cosine, per coordinate.
const COS_FREQUENCIES: [f64; 3] = [1.7, 2.3, 1.1];

/// The largest dimension of the higher-order cases (beyond it the `(log N)^{αd}` factor
/// hides the rate at any `N` the floor allows).
///
/// ```
/// use radiosity::convergence::higher_order::{MAX_DIMS, cases};
/// assert!(cases(MAX_DIMS).is_ok() && cases(MAX_DIMS + 1).is_err());
/// ```
pub const MAX_DIMS: usize = EXP_RATES.len();

/// The higher-order cases in `dims` dimensions (`1…MAX_DIMS`), with their names:
/// `exp-dD`, `exp(−Σ a_i x_i)` with `a = (0.8, 1.3, 1.0)` (Genz's C0 family with its kink at
/// the origin corner, hence smooth on the cube; integral `Π (1 − e^{−a_i}) / a_i`), and
/// `cosine-dD`, `cos(Σ a_i x_i)` with `a = (1.7, 2.3, 1.1)` (Genz's oscillatory family with
/// `u_1 = 0` and a gentler frequency; integral `cos(Σ a_i / 2) Π sinc(a_i / 2)`).
///
/// ```
/// use radiosity::convergence::higher_order::cases;
/// let c = cases(2).unwrap();
/// assert_eq!(c[0].0, "exp-d2");
/// let exact = (1.0 - (-0.8f64).exp()) / 0.8 * (1.0 - (-1.3f64).exp()) / 1.3;
/// assert!((c[0].1.exact() - exact).abs() < 1e-15);
/// assert!(cases(4).is_err());
/// ```
pub fn cases(dims: usize) -> Result<Vec<(String, Integrand)>> {
    if !(1..=MAX_DIMS).contains(&dims) {
        return Err(Error::InvalidSetting {
            name: "higher-order-dims",
            reason: format!("the higher-order cases exist in 1…{MAX_DIMS} dimensions (got {dims})"),
        });
    }
    Ok(vec![
        (
            format!("exp-d{dims}"),
            Integrand::Genz {
                family: GenzFamily::C0,
                a: EXP_RATES[..dims].to_vec(),
                u: vec![0.0; dims],
            },
        ),
        (
            format!("cosine-d{dims}"),
            Integrand::Genz {
                family: GenzFamily::Oscillatory,
                a: COS_FREQUENCIES[..dims].to_vec(),
                u: vec![0.0; dims],
            },
        ),
    ])
}

/// Where a series' points come from: a [`SequenceKind`] or an interlaced net.
#[derive(Clone, Copy, Debug)]
pub(super) enum Source {
    /// A sequence of [`sampling::build_sequence`].
    Kind(SequenceKind),
    /// An interlaced net.
    Net(HigherOrderNet),
}

impl Source {
    pub(super) fn name(self) -> String {
        match self {
            Source::Kind(k) => k.name().into(),
            Source::Net(n) => n.to_string(),
        }
    }

    /// Whether the points get a Cranley–Patterson rotation (the deterministic kinds; the
    /// interlaced nets are digitally shifted instead, which keeps them digital nets).
    pub(super) fn rotated(self) -> bool {
        matches!(self, Source::Kind(k) if !k.is_randomized())
    }

    pub(super) fn needs_count(self) -> bool {
        matches!(self, Source::Kind(k) if k.needs_count())
    }

    pub(super) fn build(
        self,
        d: usize,
        seed: u64,
        count: Option<u64>,
    ) -> Result<Box<dyn Sequence>> {
        Ok(match self {
            Source::Kind(kind) => build_sequence(
                kind,
                d,
                &SequenceOptions {
                    seed,
                    skip: 0,
                    count,
                },
            )?,
            Source::Net(net) => Box::new(net.build(d, seed)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convergence::Row;
    use crate::convergence::integrals::{IntegralStudy, expected_slope};

    #[test]
    fn names_round_trip_and_bad_ones_are_typed_errors() {
        for net in HigherOrderNet::STUDY {
            assert_eq!(net.to_string().parse::<HigherOrderNet>().unwrap(), net);
        }
        for bad in [
            "shift-interlaced-sobol-a0",
            "shift-interlaced-sobol-a9",
            "owen-interlaced-sobol-a2",
            "shift-interlaced-sobol-ax",
            "sobol",
        ] {
            assert!(matches!(
                bad.parse::<HigherOrderNet>(),
                Err(Error::InvalidSetting { .. })
            ));
        }
    }

    #[test]
    fn caps_keep_n_to_the_minus_alpha_above_the_floor() {
        for alpha in 1..=HigherOrderNet::MAX_ALPHA {
            let k = HigherOrderNet::shift(alpha).log2_cap();
            let at = |k: u32| 2f64.powi(-(k as i32) * alpha as i32);
            assert!(at(k) >= 1e-12 && at(k + 1) < 1e-12, "alpha {alpha}: {k}");
        }
        assert_eq!(HigherOrderNet::shift(2).log2_cap(), 19);
    }

    #[test]
    fn cases_are_what_their_names_say() {
        // Midpoint-rule check of both closed forms on a fine grid: exp and cosine are smooth,
        // so 400² midpoints are good to about 1e-6.
        for (name, f) in cases(2).unwrap() {
            let n = 400;
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let x = [(i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64];
                    sum += f.eval(&x);
                }
            }
            let mid = sum / (n * n) as f64;
            assert!(
                (mid - f.exact()).abs() < 1e-5,
                "{name}: {mid} vs {}",
                f.exact()
            );
        }
        let exp = &cases(2).unwrap()[0].1;
        assert!((exp.eval(&[0.5, 0.25]) - (-0.4f64 - 0.325).exp()).abs() < 1e-15);
        let cos = &cases(2).unwrap()[1].1;
        assert!((cos.eval(&[0.5, 0.25]) - (0.85f64 + 0.575).cos()).abs() < 1e-15);
    }

    #[test]
    fn higher_order_series_stop_at_their_floor_and_keep_their_seeds() {
        let study = IntegralStudy {
            families: Vec::new(),
            dims: Vec::new(),
            indicators: false,
            sequences: Vec::new(),
            log2_min: 4,
            log2_max: 16,
            reps: 2,
            seed: 4,
            higher_order: vec![HigherOrderNet::shift(3), HigherOrderNet::lms(2)],
            higher_order_dims: vec![2],
        };
        let rows = study.run().unwrap();
        // 2 cases × (10 N of order 3 up to its cap 2^13 + 13 N of order 2) × 2 reps.
        assert_eq!(rows.len(), 2 * (10 + 13) * 2);
        let max_n = |seq: &str| rows.iter().filter(|r| r.sequence == seq).map(|r| r.n).max();
        assert_eq!(max_n("shift-interlaced-sobol-a3"), Some(1 << 13));
        assert_eq!(max_n("lms-interlaced-sobol-a2"), Some(1 << 16));
        for r in &rows {
            assert!(r.case == "exp-d2" || r.case == "cosine-d2", "{r:?}");
            // 2^13 points of an order-3 net are far better than 1e-4 on these integrands.
            assert!(r.n < 1 << 13 || r.error < 1e-4, "{r:?}");
        }
        // The same units inside a larger study get the same randomisations.
        let mut larger = study.clone();
        larger.families = vec![GenzFamily::Gaussian];
        larger.dims = vec![2];
        larger.sequences = vec![SequenceKind::Random];
        let more = larger.run().unwrap();
        let ours: Vec<&Row> = more.iter().filter(|r| r.sequence != "random").collect();
        assert_eq!(ours.len(), rows.len());
        for (a, b) in ours.iter().zip(&rows) {
            assert_eq!((a.seed, a.estimate), (b.seed, b.estimate));
        }
        assert_eq!(
            expected_slope(&rows[0]),
            Some(if rows[0].sequence.contains("-a3") {
                -3.0
            } else {
                -2.0
            })
        );
    }
}
