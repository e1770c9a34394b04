//! Study 1 (integrals with known values) and study 2 (pixels crossed by an edge).

use super::higher_order::{self, HigherOrderNet, Source};
use super::parts::{PartRows, UnitRows};
use super::{Row, check_range, rep_seed};
use crate::error::{Error, Result};
use crate::shard::Shard;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use sampling::cubature::integrands::{GenzFamily, Integrand};
use sampling::cubature::rqmc::Neumaier;
use sampling::{Halton, JitteredHammersley, Random, Sequence, SequenceKind};
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

/// Points generated per block: large enough to amortise the per-call cost of `fill`, small
/// enough to stay in L1/L2 in 32 dimensions.
const BLOCK: usize = 512;

/// Seed of the integrands' own parameters: fixed, so that every sequence and every repetition
/// integrates the very same functions.
const INTEGRAND_SEED: u64 = 2026;

/// Offset of the seed salts of the higher-order units, above every Genz unit's.
const HIGHER_ORDER_SALT: u64 = 1 << 40;

/// Study 1: RMSE of (randomised) QMC estimates of integrals with known values.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralStudy {
    /// Genz families to integrate.
    pub families: Vec<GenzFamily>,
    /// Dimensions of the Genz integrands.
    pub dims: Vec<usize>,
    /// Whether to add the 2-D disc and triangle indicators.
    pub indicators: bool,
    /// Sequences to compare. `jittered-hammersley` (2-D only) is used on the 2-D cases only.
    pub sequences: Vec<SequenceKind>,
    /// Smallest `log2 N`.
    pub log2_min: u32,
    /// Largest `log2 N`.
    pub log2_max: u32,
    /// Repetitions `R` (independent randomisations).
    pub reps: u32,
    /// Base seed of the randomisations.
    pub seed: u64,
    /// Higher-order series (interlaced Sobol nets, [`super::higher_order`]), run on the
    /// smooth cases of [`higher_order::cases`] only, each up to its
    /// [`HigherOrderNet::log2_cap`].
    pub higher_order: Vec<HigherOrderNet>,
    /// Dimensions of the higher-order cases (1…[`higher_order::MAX_DIMS`]).
    pub higher_order_dims: Vec<usize>,
}

impl IntegralStudy {
    /// The sequences of the study: random, Halton, scrambled Halton, Sobol, Owen-Sobol,
    /// Hammersley and jittered Hammersley.
    pub const SEQUENCES: [SequenceKind; 7] = [
        SequenceKind::Random,
        SequenceKind::Halton,
        SequenceKind::ScrambledHalton,
        SequenceKind::Sobol,
        SequenceKind::OwenSobol,
        SequenceKind::Hammersley,
        SequenceKind::JitteredHammersley,
    ];

    /// The reduced study of `ir converge --quick` (a few seconds): all six families in 2-D and
    /// 8-D and the indicators, `N = 2^4 … 2^14`, `R = 32`.
    pub fn quick() -> Self {
        Self {
            families: GenzFamily::ALL.to_vec(),
            dims: vec![2, 8],
            indicators: true,
            sequences: Self::SEQUENCES.to_vec(),
            log2_min: 4,
            log2_max: 14,
            reps: 32,
            seed: 1,
            higher_order: HigherOrderNet::STUDY.to_vec(),
            higher_order_dims: vec![2],
        }
    }

    /// The full study: `d = 2, 4, 8, 16, 32`, `N = 2^4 … 2^16`, `R = 32`; the higher-order
    /// series in 2-D and 3-D.
    pub fn full() -> Self {
        Self {
            dims: vec![2, 4, 8, 16, 32],
            log2_max: 16,
            higher_order_dims: vec![2, 3],
            ..Self::quick()
        }
    }

    /// The integrands of the study, in a fixed order.
    pub fn cases(&self) -> Result<Vec<Integrand>> {
        let mut cases = Vec::new();
        for &d in &self.dims {
            for &family in &self.families {
                cases.push(Integrand::genz(family, d, INTEGRAND_SEED)?);
            }
            if d == 2 && self.indicators {
                cases.push(Integrand::disc([0.53, 0.47], 0.31)?);
                cases.push(Integrand::triangle([
                    [0.1, 0.15],
                    [0.9, 0.3],
                    [0.35, 0.85],
                ])?);
            }
        }
        if self.indicators && !self.dims.contains(&2) {
            cases.push(Integrand::disc([0.53, 0.47], 0.31)?);
            cases.push(Integrand::triangle([
                [0.1, 0.15],
                [0.9, 0.3],
                [0.35, 0.85],
            ])?);
        }
        Ok(cases)
    }

    /// Checks the settings without running anything (what [`IntegralStudy::run`] checks first).
    pub fn check(&self) -> Result<()> {
        check_range(self.log2_min, self.log2_max, 30)?;
        if self.reps < 2 {
            return Err(Error::InvalidSetting {
                name: "reps",
                reason: format!("an RMSE needs at least 2 repetitions (got {})", self.reps),
            });
        }
        if self.sequences.is_empty() && self.higher_order.is_empty() {
            return Err(Error::InvalidSetting {
                name: "sequences",
                reason: "no sequence to study".into(),
            });
        }
        for net in &self.higher_order {
            net.check()?;
            check_range(self.log2_min, self.log2_max.min(net.log2_cap()), 30).map_err(|_| {
                Error::InvalidSetting {
                    name: "higher-order",
                    reason: format!(
                        "{net} stops at N = 2^{} (its error floor), which leaves fewer than 3 values of N from 2^{}",
                        net.log2_cap(),
                        self.log2_min
                    ),
                }
            })?;
        }
        if !self.higher_order.is_empty() {
            for &d in &self.higher_order_dims {
                higher_order::cases(d)?;
            }
        }
        if let Some(&d) = self.dims.iter().find(|&&d| d == 0 || d > 64) {
            return Err(Error::InvalidSetting {
                name: "dims",
                reason: format!("dimension {d} is outside 1…64"),
            });
        }
        if self.sequences.contains(&SequenceKind::Vdc) {
            return Err(Error::InvalidSetting {
                name: "sequences",
                reason: "vdc is one-dimensional".into(),
            });
        }
        Ok(())
    }

    /// Runs the study on all cores: one [`Row`] per case × sequence × `N` × repetition.
    pub fn run(&self) -> Result<Vec<Row>> {
        Ok(self.run_shard(Shard::WHOLE)?.into_rows())
    }

    /// Runs part `shard` of the study: the work units are case × sequence × repetition (all
    /// `N` of a unit from one prefix sum), in the order [`IntegralStudy::run`] writes them.
    pub fn run_shard(&self, shard: Shard) -> Result<PartRows> {
        self.check()?;
        let mut cases: Vec<(String, Integrand)> =
            self.cases()?.into_iter().map(|f| (f.name(), f)).collect();
        let genz_cases = cases.len();
        if !self.higher_order.is_empty() {
            for &d in &self.higher_order_dims {
                cases.extend(higher_order::cases(d)?);
            }
        }
        // Units: case × source × repetition; the higher-order cases come last, with the nets
        // only, so that adding them leaves the seeds of every other unit as they were.
        let mut jobs = Vec::new();
        for (ci, (_, case)) in cases.iter().enumerate() {
            let sources: Vec<Source> = if ci < genz_cases {
                self.sequences.iter().map(|&k| Source::Kind(k)).collect()
            } else {
                self.higher_order.iter().map(|&n| Source::Net(n)).collect()
            };
            for (si, &source) in sources.iter().enumerate() {
                if matches!(source, Source::Kind(SequenceKind::JitteredHammersley))
                    && case.dims() != 2
                {
                    continue;
                }
                let log2_max = match source {
                    Source::Net(net) => self.log2_max.min(net.log2_cap()),
                    Source::Kind(_) => self.log2_max,
                };
                for rep in 0..self.reps {
                    jobs.push((ci, si, source, log2_max, rep));
                }
            }
        }
        let units_total = jobs.len();
        let mine: Vec<_> = jobs
            .into_iter()
            .enumerate()
            .filter(|(u, _)| shard.contains(*u))
            .collect();
        let units: Result<Vec<UnitRows>> = mine
            .into_par_iter()
            .map(|(unit, (ci, si, source, log2_max, rep))| {
                // The higher-order units' seeds depend on their own indices only, so that a
                // study of the nets alone repeats the randomisations of the whole study.
                let salt = match ci.checked_sub(genz_cases) {
                    Some(hi) => HIGHER_ORDER_SALT + (hi * 64 + si) as u64,
                    None => (ci * 64 + si) as u64,
                };
                let seed = rep_seed(self.seed, salt, rep);
                let (name, f) = &cases[ci];
                let rows = integrate(name, f, source, rep, seed, self.log2_min, log2_max)?;
                Ok(UnitRows { unit, rows })
            })
            .collect();
        Ok(PartRows {
            units_total,
            units: units?,
        })
    }
}

/// The rate theory predicts for a study-1 or study-2 row (see the module docs of
/// [`super`]): −1/2 for random points; −3/4 (= −(d+1)/(2d) in 2-D) for stratified and
/// low-discrepancy points on non-axis-aligned discontinuities; −1 (up to log factors) for QMC
/// on integrands of bounded variation (smooth, C0, and Genz's axis-aligned discontinuity);
/// −3/2 for Owen-scrambled nets on smooth integrands (none for Owen on C0); −α for the
/// interlaced nets of order α ([`HigherOrderNet::expected_slope`]).
pub fn expected_slope(row: &Row) -> Option<f64> {
    let seq = row.sequence.as_str();
    if let Ok(net) = seq.parse::<HigherOrderNet>() {
        return Some(net.expected_slope());
    }
    if seq == "random" {
        return Some(-0.5);
    }
    let kinked = row.case == "disc" || row.case == "triangle" || row.case == "edge";
    if kinked {
        return Some(-0.75);
    }
    let family = row
        .case
        .split("-d")
        .next()
        .and_then(|f| f.parse::<GenzFamily>().ok())?;
    if seq == "owen-sobol" {
        // Owen's N^{-3/2} needs continuous mixed partials; C0's kinks break that without a
        // clean replacement rate, and an axis-aligned jump gives the −1 of bounded variation.
        return match family {
            GenzFamily::C0 => None,
            GenzFamily::Discontinuous => Some(-1.0),
            _ => Some(-1.5),
        };
    }
    Some(-1.0)
}

/// One case, one sequence, one repetition, every `N = 2^k`.
fn integrate(
    case: &str,
    f: &Integrand,
    source: Source,
    rep: u32,
    seed: u64,
    log2_min: u32,
    log2_max: u32,
) -> Result<Vec<Row>> {
    let d = f.dims();
    let exact = f.exact();
    let scale = f.error_scale();
    // Deterministic kinds get a Cranley–Patterson rotation (see the module docs).
    let shift: Option<Vec<f64>> = source.rotated().then(|| {
        let mut rng = SmallRng::seed_from_u64(seed);
        (0..d).map(|_| rng.random::<f64>()).collect()
    });
    let row = |n: u64, sum: f64, wall_s: f64| {
        let estimate = sum / n as f64;
        Row {
            study: "integrals".into(),
            case: case.into(),
            dims: d,
            sequence: source.name(),
            n,
            rep,
            seed,
            estimate,
            exact,
            error: (estimate - exact).abs() / scale,
            wall_s,
        }
    };
    let mut buf = vec![0.0; d * BLOCK];
    let mut accumulate = |seq: &dyn Sequence, start: u64, count: usize, sum: &mut Neumaier| {
        let block = &mut buf[..count * d];
        seq.fill(start, block);
        for p in block.chunks_exact_mut(d) {
            if let Some(s) = &shift {
                for (x, s) in p.iter_mut().zip(s) {
                    *x += s;
                    if *x >= 1.0 {
                        *x -= 1.0;
                    }
                }
            }
            sum.add(f.eval(p));
        }
    };
    let mut rows = Vec::with_capacity((log2_max - log2_min + 1) as usize);
    if source.needs_count() {
        // A finite set is a different set for every N: build and sum each one.
        for k in log2_min..=log2_max {
            let n = 1u64 << k;
            let t = Instant::now();
            let seq = source.build(d, seed, Some(n))?;
            let mut sum = Neumaier::default();
            let mut start = 0;
            while start < n {
                let c = (n - start).min(BLOCK as u64) as usize;
                accumulate(seq.as_ref(), start, c, &mut sum);
                start += c as u64;
            }
            rows.push(row(n, sum.value(), t.elapsed().as_secs_f64()));
        }
    } else {
        // An infinite sequence's estimate at N is a prefix sum: one pass serves every N, and
        // the wall time at N is the time to the N-th point.
        let t = Instant::now();
        let seq = source.build(d, seed, None)?;
        let mut sum = Neumaier::default();
        let mut start = 0u64;
        for k in log2_min..=log2_max {
            let target = 1u64 << k;
            while start < target {
                let c = (target - start).min(BLOCK as u64) as usize;
                accumulate(seq.as_ref(), start, c, &mut sum);
                start += c as u64;
            }
            rows.push(row(target, sum.value(), t.elapsed().as_secs_f64()));
        }
    }
    Ok(rows)
}

/// A sub-pixel sampling pattern of study 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PixelSampler {
    /// Keller's jittered Hammersley set.
    JitteredHammersley,
    /// Independent uniform points.
    Random,
    /// A jittered `n_x × n_y` grid (`n_x = 2^⌈k/2⌉`, `n_y = 2^⌊k/2⌋` for `N = 2^k`).
    Stratified,
    /// The first `N` points of the plain 2-D Halton sequence.
    Halton,
}

impl PixelSampler {
    /// All samplers, in the order of [`PixelSampler::NAMES`].
    pub const ALL: [PixelSampler; 4] = [
        PixelSampler::JitteredHammersley,
        PixelSampler::Random,
        PixelSampler::Stratified,
        PixelSampler::Halton,
    ];
    /// Names accepted by [`FromStr`].
    pub const NAMES: [&'static str; 4] = ["jittered-hammersley", "random", "stratified", "halton"];

    /// The name.
    pub fn name(self) -> &'static str {
        let i = Self::ALL.iter().position(|&s| s == self).unwrap_or(0);
        Self::NAMES[i]
    }

    /// Writes the `n` points (row-major, 2 per point) into `out`. `halton` is built once by
    /// the caller: the sequence is the same for every pixel, as in a renderer, so its set-up
    /// is not part of the per-pixel cost.
    fn points(self, n: u64, seed: u64, halton: &Halton, out: &mut Vec<f64>) -> Result<()> {
        out.clear();
        out.resize(2 * n as usize, 0.0);
        match self {
            PixelSampler::JitteredHammersley => JitteredHammersley::new(n, seed)?.fill(0, out),
            PixelSampler::Random => Random::new(2, seed)?.fill(0, out),
            PixelSampler::Halton => halton.fill(0, out),
            PixelSampler::Stratified => {
                let k = 63 - n.leading_zeros();
                if !n.is_power_of_two() {
                    return Err(Error::InvalidSetting {
                        name: "n",
                        reason: format!("stratified needs N = 2^k (got {n})"),
                    });
                }
                let (nx, ny) = (1u64 << k.div_ceil(2), 1u64 << (k / 2));
                let mut rng = SmallRng::seed_from_u64(seed);
                for (i, p) in out.chunks_exact_mut(2).enumerate() {
                    let (cx, cy) = (i as u64 % nx, i as u64 / nx);
                    p[0] = (cx as f64 + rng.random::<f64>()) / nx as f64;
                    p[1] = (cy as f64 + rng.random::<f64>()) / ny as f64;
                }
            }
        }
        Ok(())
    }
}

impl fmt::Display for PixelSampler {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PixelSampler {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::NAMES
            .iter()
            .position(|&n| n == s)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| Error::InvalidSetting {
                name: "sampler",
                reason: format!(
                    "unknown pixel sampler '{s}' (expected one of: {})",
                    Self::NAMES.join(", ")
                ),
            })
    }
}

/// Study 2: anti-aliasing error of pixels crossed by a straight edge, against the exact
/// coverage. Each repetition is a new random edge (uniform point in the pixel, uniform
/// direction) and, for the randomised samplers, a new seed.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelStudy {
    /// Number of random edges (repetitions).
    pub edges: u32,
    /// Samplers to compare.
    pub samplers: Vec<PixelSampler>,
    /// Smallest `log2 N`.
    pub log2_min: u32,
    /// Largest `log2 N`.
    pub log2_max: u32,
    /// Base seed.
    pub seed: u64,
}

impl PixelStudy {
    /// The reduced study of `ir converge --quick`: 1024 edges, `N = 4 … 4096`.
    pub fn quick() -> Self {
        Self {
            edges: 1024,
            samplers: PixelSampler::ALL.to_vec(),
            log2_min: 2,
            log2_max: 12,
            seed: 1,
        }
    }

    /// The full study: 8192 edges, `N = 4 … 16384`.
    pub fn full() -> Self {
        Self {
            edges: 8192,
            log2_max: 14,
            ..Self::quick()
        }
    }

    /// Checks the settings without running anything (what [`PixelStudy::run`] checks first).
    pub fn check(&self) -> Result<()> {
        check_range(self.log2_min, self.log2_max, 24)?;
        if self.edges < 2 {
            return Err(Error::InvalidSetting {
                name: "edges",
                reason: format!("an RMSE needs at least 2 edges (got {})", self.edges),
            });
        }
        if self.samplers.is_empty() {
            return Err(Error::InvalidSetting {
                name: "samplers",
                reason: "no sampler to study".into(),
            });
        }
        Ok(())
    }

    /// Runs the study on all cores.
    pub fn run(&self) -> Result<Vec<Row>> {
        Ok(self.run_shard(Shard::WHOLE)?.into_rows())
    }

    /// Runs part `shard` of the study: the work units are edge × sampler, in the order
    /// [`PixelStudy::run`] writes them.
    pub fn run_shard(&self, shard: Shard) -> Result<PartRows> {
        self.check()?;
        let units_total = self.edges as usize * self.samplers.len();
        let jobs: Vec<(usize, u32, usize)> = (0..self.edges)
            .flat_map(|e| (0..self.samplers.len()).map(move |s| (e, s)))
            .enumerate()
            .filter(|(u, _)| shard.contains(*u))
            .map(|(u, (e, s))| (u, e, s))
            .collect();
        let units: Result<Vec<UnitRows>> = jobs
            .into_par_iter()
            .map(|(unit, e, si)| {
                let sampler = self.samplers[si];
                let edge = Integrand::random_edge(rep_seed(self.seed, 0xed6e, e));
                let exact = edge.exact();
                let seed = rep_seed(self.seed, si as u64 + 1, e);
                let halton = Halton::new(2)?;
                let mut pts = Vec::new();
                let mut rows = Vec::new();
                for k in self.log2_min..=self.log2_max {
                    let n = 1u64 << k;
                    let t = Instant::now();
                    sampler.points(n, seed, &halton, &mut pts)?;
                    let hits: f64 = pts.chunks_exact(2).map(|p| edge.eval(p)).sum();
                    let estimate = hits / n as f64;
                    rows.push(Row {
                        study: "pixels".into(),
                        case: "edge".into(),
                        dims: 2,
                        sequence: sampler.name().into(),
                        n,
                        rep: e,
                        seed,
                        estimate,
                        exact,
                        error: (estimate - exact).abs(),
                        wall_s: t.elapsed().as_secs_f64(),
                    });
                }
                Ok(UnitRows { unit, rows })
            })
            .collect();
        Ok(PartRows {
            units_total,
            units: units?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convergence::summarise;

    #[test]
    fn every_row_is_an_honest_estimate() {
        let study = IntegralStudy {
            families: vec![GenzFamily::Gaussian],
            dims: vec![2],
            indicators: true,
            sequences: IntegralStudy::SEQUENCES.to_vec(),
            log2_min: 4,
            log2_max: 8,
            reps: 3,
            seed: 5,
            higher_order: Vec::new(),
            higher_order_dims: Vec::new(),
        };
        let rows = study.run().unwrap();
        // 3 cases × 7 sequences × 5 N × 3 reps.
        assert_eq!(rows.len(), 3 * 7 * 5 * 3);
        for r in &rows {
            assert!(
                r.estimate.is_finite() && r.error >= 0.0 && r.wall_s >= 0.0,
                "{r:?}"
            );
            // Indicators estimate a probability: every estimate is in [0, 1].
            if r.case != "gaussian-d2" {
                assert!((0.0..=1.0).contains(&r.estimate));
            }
            // Even 16 points of any method get a Gaussian bump's integral within 100 %.
            assert!(r.error < 1.0, "{r:?}");
        }
        // Different repetitions of the same deterministic sequence differ (they are rotated).
        let sobol: Vec<f64> = rows
            .iter()
            .filter(|r| r.sequence == "sobol" && r.n == 16 && r.case == "disc")
            .map(|r| r.estimate)
            .collect();
        assert_eq!(sobol.len(), 3);
        assert!(sobol[0] != sobol[1] || sobol[1] != sobol[2]);
    }

    #[test]
    fn owen_sobol_beats_random_by_orders_of_magnitude_on_a_smooth_integrand() {
        let study = IntegralStudy {
            families: vec![GenzFamily::ProductPeak],
            dims: vec![2],
            indicators: false,
            sequences: vec![SequenceKind::Random, SequenceKind::OwenSobol],
            log2_min: 4,
            log2_max: 12,
            reps: 8,
            seed: 3,
            higher_order: Vec::new(),
            higher_order_dims: Vec::new(),
        };
        let series = summarise(&study.run().unwrap(), expected_slope);
        let at = |seq: &str| {
            series
                .iter()
                .find(|s| s.sequence == seq)
                .unwrap()
                .points
                .last()
                .unwrap()
                .rmse
        };
        assert!(
            at("owen-sobol") < at("random") / 100.0,
            "{} vs {}",
            at("owen-sobol"),
            at("random")
        );
    }

    #[test]
    fn stratified_pixels_have_one_point_per_cell() {
        let mut pts = Vec::new();
        PixelSampler::Stratified
            .points(32, 9, &Halton::new(2).unwrap(), &mut pts)
            .unwrap();
        let mut cells = vec![0; 32];
        for p in pts.chunks_exact(2) {
            // 8 × 4 grid.
            cells[(p[1] * 4.0) as usize * 8 + (p[0] * 8.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
    }

    #[test]
    fn bad_settings_are_typed_errors() {
        let mut s = IntegralStudy::quick();
        s.reps = 1;
        assert!(matches!(
            s.run(),
            Err(Error::InvalidSetting { name: "reps", .. })
        ));
        let mut s = IntegralStudy::quick();
        s.log2_max = s.log2_min + 1;
        assert!(s.run().is_err());
        // Order 4 stops at 2^9: from 2^8 that leaves two values of N.
        let mut s = IntegralStudy::quick();
        s.log2_min = 8;
        s.higher_order = vec![HigherOrderNet::shift(4)];
        assert!(matches!(
            s.check(),
            Err(Error::InvalidSetting {
                name: "higher-order",
                ..
            })
        ));
        let mut s = IntegralStudy::quick();
        s.higher_order_dims = vec![4];
        assert!(s.check().is_err());
        let mut p = PixelStudy::quick();
        p.samplers.clear();
        assert!(p.run().is_err());
        assert!("blue-noise".parse::<PixelSampler>().is_err());
    }
}
