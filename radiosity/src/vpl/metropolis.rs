//! Metropolis Instant Radiosity (Segovia, Iehl and Péroche, Eurographics 2007): VPLs from light
//! paths sampled by a Metropolis–Hastings chain in proportion to their light on what the
//! camera sees.
//!
//! A light path is a function of its *primary sample* `u ∈ [0,1)^D`: the walk's coordinates
//! (light point, then two per bounce, as in [`crate::vpl`]) and one more that decides its
//! depth. A path's VPLs carry the flux of a one-path walk, with Russian roulette by Keller's `ρ̄`
//! in place of fractional absorption: the path reaches bounce `j` (up to the walk's deepest
//! bounce `L`) when the depth coordinate is below `ρ̄^j`, and its depth-`j` VPL is divided by
//! `ρ̄^j`. So `g(u)`, the image of the path's VPLs, has `E_uniform[g] =` the standard walk's
//! expected image, with the same truncation at `L`, and about as many VPLs per path.
//!
//! The chain's target is `f(u) = φ(u) + c·λ(u)`: `φ` the light of the path's VPLs on a jittered
//! grid of camera-visible points (the importance of [`crate::vpl::bidirectional`]), `λ` their total
//! flux, and `c = δ·φ̄/λ̄` (pilot means), a defensive term that keeps `f > 0` wherever the path
//! has light at all — on points between the grid's, or seen only through a mirror — so no part
//! of the image is lost. Mutations are Kelemen et al. 2002's: with probability `p_large` an
//! independent uniform `u` (a large step, which also keeps the chain ergodic), else every
//! coordinate moves by `±s₂·e^{−ln(s₂/s₁)·ξ}` (`s₁ = s₂/16`), wrapped into `[0,1)`. Both are
//! symmetric, so a proposal is accepted with probability `a = min(1, f(u')/f(u))`.
//!
//! The normalisation `b = E_uniform[f]` is estimated from the uniform pilot and every large
//! step. With Veach and Guibas 1997's expected values each step splats the current state with
//! weight `1 − a` and the proposal with weight `a`; a state splatted with total weight `w`
//! keeps its VPLs at `b·w/(f(u)·S)` of their power over `S` steps. Under the stationary
//! density `f/b`, `E[g·b/f] = E_uniform[g]`, so the image keeps the standard walk's
//! expectation. The chain starts from a pilot path drawn in proportion to `f` (Veach's
//! start-up resampling), which avoids a burn-in.
//!
//! Stored path `k` (a state or a rejected proposal) becomes path index `k` at every depth, and
//! every depth count is the number of stored paths, so the gather's passes partition them.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::geometry::mean3;
use crate::vpl::bidirectional::CameraPoints;
use crate::vpl::walk::{PathSpec, trace_path};
use crate::vpl::{Vpl, VplSet, WalkPlan};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use rayon::prelude::*;

/// The settings of [`metropolis`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetropolisSettings {
    /// `S`: the chain's steps (each stores at most one new path).
    pub chain_length: u32,
    /// `p_large`: the probability of a large step (an independent uniform proposal).
    pub large_step: f64,
    /// `s₂`: the largest small-step perturbation of a coordinate (Kelemen et al. 2002).
    pub mutation_size: f64,
    /// Uniform pilot paths (the start state, the defensive constant and part of `b`);
    /// `None`: `max(S/4, 32)`.
    pub pilot: Option<u32>,
    /// Independent chains the steps are shared among (each started from the pilot), in
    /// `1..=4096`: more chains, less correlation between the stored paths.
    pub chains: u32,
    /// `δ`: the weight of the defensive term relative to the mean importance.
    pub defensive: f64,
    /// Side of the jittered grid of image points the importance is measured on.
    pub grid: u32,
    /// Seed of the grid's jitter and of the chain.
    pub seed: u64,
}

impl Default for MetropolisSettings {
    fn default() -> Self {
        Self {
            chain_length: 1024,
            large_step: 0.3,
            mutation_size: 1.0 / 64.0,
            pilot: None,
            chains: 16,
            defensive: 0.2,
            grid: 16,
            seed: 0,
        }
    }
}

/// The longest chain: bounds the VPLs held (a few per step).
pub const MAX_CHAIN_LENGTH: u32 = 1 << 24;

impl MetropolisSettings {
    /// Checks the settings: `S` in `1..=2²⁴`, `p_large` in `(0, 1]`, `s₂` in `(0, 0.5]`, a
    /// pilot of `1..=2²⁰` paths, `1..=4096` chains, `δ` in `(0, 1]`, a grid side in
    /// `1..=256`.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, reason: String| Err(Error::InvalidSetting { name, reason });
        if !(1..=MAX_CHAIN_LENGTH).contains(&self.chain_length) {
            return bad(
                "chain-length",
                format!("{} must lie in 1..={MAX_CHAIN_LENGTH}", self.chain_length),
            );
        }
        if !(self.large_step > 0.0 && self.large_step <= 1.0) {
            return bad(
                "large-step",
                format!(
                    "{} must lie in (0, 1] (with no large steps the chain could stay in one mode)",
                    self.large_step
                ),
            );
        }
        if !(self.mutation_size > 0.0 && self.mutation_size <= 0.5) {
            return bad(
                "mutation-size",
                format!("{} must lie in (0, 0.5]", self.mutation_size),
            );
        }
        if let Some(p) = self.pilot
            && !(1..=1 << 20).contains(&p)
        {
            return bad("pilot", format!("{p} must lie in 1..={}", 1 << 20));
        }
        if !(1..=4096).contains(&self.chains) {
            return bad("chains", format!("{} must lie in 1..=4096", self.chains));
        }
        if !(self.defensive > 0.0 && self.defensive <= 1.0) {
            return bad(
                "defensive",
                format!(
                    "{} must lie in (0, 1]: without it paths the grid misses are lost",
                    self.defensive
                ),
            );
        }
        if !(1..=256).contains(&self.grid) {
            return bad("camera-grid", format!("{} must lie in 1..=256", self.grid));
        }
        Ok(())
    }

    /// The pilot size used.
    pub fn pilot_paths(&self) -> u32 {
        self.pilot.unwrap_or((self.chain_length / 4).max(32))
    }
}

/// What [`metropolis`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetropolisReport {
    /// `S`, the chain's steps.
    pub chain_length: usize,
    /// Share of the proposals accepted.
    pub acceptance: f64,
    /// The estimate of `b = E_uniform[f]`.
    pub normalisation: f64,
    /// Uniform samples it was estimated from (the pilot and the large steps).
    pub normalisation_samples: usize,
    /// Uniform pilot paths.
    pub pilot: usize,
    /// Paths stored (states and rejected proposals with weight).
    pub paths: usize,
    /// VPLs made.
    pub vpls: usize,
    /// Share of the VPLs whose light reaches a camera-visible grid point.
    pub vpls_reaching: f64,
    /// Camera-visible grid points the importance was measured on.
    pub camera_points: usize,
}

/// The value of a path for the chain: `φ` (importance) and `λ` (the defensive measure).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Target {
    pub phi: f64,
    pub light: f64,
}

/// One stored sample of a chain: what the evaluation returned, its `f` and its splat weight.
pub(crate) struct Splat<T> {
    pub item: T,
    pub f: f64,
    pub weight: f64,
}

/// What a chain made.
pub(crate) struct ChainOutput<T> {
    /// Stored samples; their weights sum to the steps.
    pub splats: Vec<Splat<T>>,
    /// The estimate of `b`.
    pub b: f64,
    /// Uniform samples `b` was estimated from.
    pub b_samples: usize,
    /// Accepted proposals.
    pub accepted: usize,
}

/// The largest `f32` below 1: a coordinate rounded to `f32` stays in `[0,1)`.
const BELOW_ONE: f32 = 1.0 - f32::EPSILON / 2.0;

/// Kelemen et al. 2002's small step of one coordinate: `±s₂·e^{−ln(s₂/s₁)·ξ}`, wrapped.
fn perturb(x: f64, s2: f64, rng: &mut SmallRng) -> f64 {
    let s1 = s2 / 16.0;
    let d = s2 * (-(s2 / s1).ln() * rng.random::<f64>()).exp();
    let y = if rng.random::<bool>() { x + d } else { x - d };
    let y = y - y.floor();
    if y < 1.0 { y } else { 0.0 }
}

/// Runs the Metropolis–Hastings chains on `[0,1)^dims` with the target `f = φ + c·λ` of the
/// module documentation, `eval` giving each primary sample's item and [`Target`]; returns the
/// splats (with Veach and Guibas 1997's expected values) and the estimate of `b`. No splats
/// when the pilot finds `f = 0` everywhere (nothing to sample: the estimate is zero).
pub(crate) fn run_chain<T: Send>(
    dims: usize,
    s: &MetropolisSettings,
    eval: &(dyn Fn(&[f32]) -> (T, Target) + Sync),
) -> ChainOutput<T> {
    let mut rng = SmallRng::seed_from_u64(s.seed ^ 0x3e7a_0b01_1500_u64);
    let pilot_n = s.pilot_paths() as usize;
    let pilot_u: Vec<Vec<f64>> = (0..pilot_n)
        .map(|_| (0..dims).map(|_| rng.random::<f64>()).collect())
        .collect();
    let pilot: Vec<Target> = pilot_u.par_iter().map(|u| eval(&to_f32(u)).1).collect();
    let n = pilot_n as f64;
    let phi_mean = pilot.iter().map(|p| p.phi).sum::<f64>() / n;
    let light_mean = pilot.iter().map(|p| p.light).sum::<f64>() / n;
    // c·λ̄ = δ·φ̄: the defensive part holds a share δ of the importance's mean; where the grid
    // sees no light at all, the chain samples by flux alone.
    let c = match (phi_mean > 0.0, light_mean > 0.0) {
        (_, false) => 0.0,
        (true, true) => s.defensive * phi_mean / light_mean,
        (false, true) => 1.0,
    };
    let f_of = move |t: Target| t.phi + c * t.light;
    let mut cdf = Vec::with_capacity(pilot_n);
    let mut b_sum = 0.0f64;
    for t in &pilot {
        b_sum += f_of(*t);
        cdf.push(b_sum);
    }
    let mut out = ChainOutput {
        splats: Vec::new(),
        b: 0.0,
        b_samples: pilot_n,
        accepted: 0,
    };
    if b_sum <= 0.0 || !b_sum.is_finite() {
        return out;
    }
    // Each chain starts from a pilot path drawn in proportion to f (a zero-f path has no width
    // in the cdf, so it is never drawn), with its own seed.
    let chains = s.chains.min(s.chain_length) as usize;
    let starts: Vec<(usize, u64)> = (0..chains)
        .map(|_| {
            let pick = rng.random::<f64>() * b_sum;
            let i = cdf.partition_point(|&x| x <= pick).min(pilot_n - 1);
            (i, rng.random::<u64>())
        })
        .collect();
    let total = s.chain_length as usize;
    let runs: Vec<OneChain<T>> = starts
        .into_par_iter()
        .enumerate()
        .map(|(k, (start, seed))| {
            let steps = total / chains + usize::from(k < total % chains);
            one_chain(dims, s, eval, &f_of, &pilot_u[start], steps, seed)
        })
        .collect();
    let mut b_samples = pilot_n;
    for r in runs {
        out.splats.extend(r.splats);
        b_sum += r.b_sum;
        b_samples += r.b_samples;
        out.accepted += r.accepted;
    }
    out.b = b_sum / b_samples as f64;
    out.b_samples = b_samples;
    out
}

/// A primary sample as the walk's `f32` coordinates, each kept below 1.
fn to_f32(u: &[f64]) -> Vec<f32> {
    u.iter().map(|&x| (x as f32).min(BELOW_ONE)).collect()
}

/// What one chain made: its splats, and its large steps' sum of `f` and count.
struct OneChain<T> {
    splats: Vec<Splat<T>>,
    b_sum: f64,
    b_samples: usize,
    accepted: usize,
}

/// One chain of `steps` steps from `start` (Kelemen et al. 2002's mutations, Veach and
/// Guibas 1997's expected values: the current state is splatted with `1 − a`, the proposal
/// with `a`; consecutive splats of one state are merged).
fn one_chain<T>(
    dims: usize,
    s: &MetropolisSettings,
    eval: &(dyn Fn(&[f32]) -> (T, Target) + Sync),
    f_of: &(dyn Fn(Target) -> f64 + Sync),
    start: &[f64],
    steps: usize,
    seed: u64,
) -> OneChain<T> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut out = OneChain {
        splats: Vec::new(),
        b_sum: 0.0,
        b_samples: 0,
        accepted: 0,
    };
    let mut u = start.to_vec();
    let (mut cur_item, t) = eval(&to_f32(&u));
    let mut cur_f = f_of(t);
    let mut cur_w = 0.0f64;
    for _ in 0..steps {
        let large = rng.random::<f64>() < s.large_step;
        let v: Vec<f64> = if large {
            (0..dims).map(|_| rng.random::<f64>()).collect()
        } else {
            u.iter()
                .map(|&x| perturb(x, s.mutation_size, &mut rng))
                .collect()
        };
        let (item, t) = eval(&to_f32(&v));
        let f = f_of(t);
        if large {
            out.b_sum += f;
            out.b_samples += 1;
        }
        let a = if f > 0.0 { (f / cur_f).min(1.0) } else { 0.0 };
        cur_w += 1.0 - a;
        if rng.random::<f64>() < a {
            out.accepted += 1;
            let old = std::mem::replace(&mut cur_item, item);
            if cur_w > 0.0 {
                out.splats.push(Splat {
                    item: old,
                    f: cur_f,
                    weight: cur_w,
                });
            }
            u = v;
            cur_f = f;
            cur_w = a;
        } else if a > 0.0 {
            out.splats.push(Splat { item, f, weight: a });
        }
    }
    if cur_w > 0.0 {
        out.splats.push(Splat {
            item: cur_item,
            f: cur_f,
            weight: cur_w,
        });
    }
    out
}

/// Makes VPLs for `scene`'s camera (image aspect `aspect`) with the Metropolis chain of the
/// module documentation; `plan` gives `ρ̄` and the deepest bounce `L` (those of the standard
/// walk it replaces).
///
/// ```
/// use radiosity::vpl::metropolis::{MetropolisSettings, metropolis};
/// use radiosity::{WalkPlan, WalkSettings, scene::builtin};
/// let (scene, _) = builtin::scene("two-rooms")?.expect("built in");
/// let plan = WalkPlan::new(&scene, &WalkSettings { paths: 64, ..Default::default() })?;
/// let s = MetropolisSettings { chain_length: 64, grid: 4, ..Default::default() };
/// let (set, report) = metropolis(&scene, &plan, 1.0, &s)?;
/// assert_eq!(report.vpls, set.vpls.len());
/// // Each step stores at most one new path; each chain one more (its start).
/// assert!(report.normalisation > 0.0 && report.paths <= 64 + s.chains as usize);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn metropolis(
    scene: &Scene,
    plan: &WalkPlan,
    aspect: f32,
    s: &MetropolisSettings,
) -> Result<(VplSet, MetropolisReport)> {
    s.check()?;
    if !(aspect.is_finite() && aspect > 0.0) {
        return Err(Error::InvalidSetting {
            name: "aspect",
            reason: format!("{aspect} must be a positive number"),
        });
    }
    let points = CameraPoints::new(scene, aspect, s.grid, s.seed)?;
    let deepest = plan.depth_counts.len().saturating_sub(1);
    let rho = f64::from(plan.absorption);
    // P(depth ≥ j) = ρ̄^j, so dividing by it keeps each depth's expected flux.
    let survive: Vec<f64> = (0..=deepest).map(|j| rho.powi(j as i32)).collect();
    let divisors: Vec<f32> = survive.iter().map(|&p| p as f32).collect();
    let depth_dim = plan.dims();
    let specular = scene.has_specular();
    // A path's VPLs and how many of them reach a grid point.
    let eval = |u: &[f32]| -> ((Vec<Vpl>, usize), Target) {
        let x = f64::from(u[depth_dim]);
        let bounces = survive[1..].iter().take_while(|&&p| x < p).count();
        let spec = PathSpec {
            key: 0,
            index: 0,
            bounces,
            divisors: &divisors,
            specular,
            aim: None,
        };
        let mut vpls = Vec::with_capacity(bounces + 1);
        trace_path(scene, &|d| u[d], &spec, &mut vpls);
        let phis: Vec<f64> = vpls
            .par_iter()
            .map(|v| points.importance(scene, v))
            .collect();
        let light = vpls
            .iter()
            .map(|v| f64::from(mean3(v.power + v.incident)))
            .sum();
        let reaching = phis.iter().filter(|&&p| p > 0.0).count();
        let t = Target {
            phi: phis.iter().sum(),
            light,
        };
        ((vpls, reaching), t)
    };
    let chain = run_chain(depth_dim + 1, s, &eval);
    let steps = f64::from(s.chain_length);
    let mut vpls = Vec::new();
    let mut reaching = 0usize;
    for (k, sp) in chain.splats.iter().enumerate() {
        let scale = (chain.b * sp.weight / (sp.f * steps)) as f32;
        reaching += sp.item.1;
        vpls.extend(sp.item.0.iter().map(|v| Vpl {
            power: v.power * scale,
            incident: v.incident * scale,
            path: k as u32,
            ..*v
        }));
    }
    let paths = chain.splats.len();
    let report = MetropolisReport {
        chain_length: s.chain_length as usize,
        acceptance: chain.accepted as f64 / steps,
        normalisation: chain.b,
        normalisation_samples: chain.b_samples,
        pilot: s.pilot_paths() as usize,
        paths,
        vpls: vpls.len(),
        vpls_reaching: reaching as f64 / vpls.len().max(1) as f64,
        camera_points: points.len(),
    };
    let set = VplSet {
        vpls,
        depth_counts: vec![paths.max(1) as u64; deepest + 1],
        absorption: plan.absorption,
    };
    Ok((set, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On `f(u) = 1 + 0.9·sin(2πu)` (so `b = 1`), the chain's estimator of `E_uniform[g]`
    /// for `g(u) = u²` is `1/3`, and `b` is estimated as 1.
    #[test]
    fn the_kernel_estimates_uniform_expectations_on_a_known_target() {
        let f = |u: f64| 1.0 + 0.9 * (2.0 * std::f64::consts::PI * u).sin();
        let eval = |u: &[f32]| {
            let x = f64::from(u[0]);
            (
                x * x,
                Target {
                    phi: f(x),
                    light: 0.0,
                },
            )
        };
        let runs = 40;
        let mut est = Vec::new();
        let mut bs = Vec::new();
        for seed in 0..runs {
            let s = MetropolisSettings {
                chain_length: 4000,
                seed,
                ..Default::default()
            };
            let out = run_chain(1, &s, &eval);
            let total_w: f64 = out.splats.iter().map(|s| s.weight).sum();
            assert!((total_w - 4000.0).abs() < 1e-6, "{total_w}");
            let e: f64 = out
                .splats
                .iter()
                .map(|sp| sp.item * sp.weight * out.b / (sp.f * 4000.0))
                .sum();
            est.push(e);
            bs.push(out.b);
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let se = |v: &[f64]| {
            let m = mean(v);
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt()
                / (v.len() as f64).sqrt()
        };
        let (m, e) = (mean(&est), se(&est));
        assert!((m - 1.0 / 3.0).abs() < 3.5 * e + 1e-3, "{m} ± {e}");
        assert!(e < 0.01, "{e}");
        assert!(
            (mean(&bs) - 1.0).abs() < 3.5 * se(&bs) + 1e-3,
            "{}",
            mean(&bs)
        );
        // Biased weights are caught: 10 % on g/f moves the estimate far outside the error.
        assert!((1.1 * m - 1.0 / 3.0).abs() > 3.5 * e);
    }

    #[test]
    fn small_steps_stay_in_the_unit_interval() {
        let mut rng = SmallRng::seed_from_u64(3);
        for i in 0..10_000 {
            let x = f64::from(i) / 10_000.0;
            let y = perturb(x, 1.0 / 64.0, &mut rng);
            assert!((0.0..1.0).contains(&y), "{x} → {y}");
            let d = (y - x).abs().min(1.0 - (y - x).abs());
            assert!(
                (1.0 / 1024.0 - 1e-12..=1.0 / 64.0 + 1e-12).contains(&d),
                "{d}"
            );
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        let d = MetropolisSettings::default();
        for s in [
            MetropolisSettings {
                chain_length: 0,
                ..d
            },
            MetropolisSettings {
                large_step: 0.0,
                ..d
            },
            MetropolisSettings {
                large_step: f64::NAN,
                ..d
            },
            MetropolisSettings {
                mutation_size: 0.0,
                ..d
            },
            MetropolisSettings {
                mutation_size: 0.6,
                ..d
            },
            MetropolisSettings {
                pilot: Some(0),
                ..d
            },
            MetropolisSettings {
                defensive: 0.0,
                ..d
            },
            MetropolisSettings { chains: 0, ..d },
            MetropolisSettings { grid: 0, ..d },
        ] {
            assert!(s.check().is_err(), "{s:?}");
        }
        assert!(d.check().is_ok());
    }
}
