//! VPLs where the camera looks: light-path VPL candidates kept in proportion to their
//! estimated contribution to the image (the selection step of Bidirectional Instant Radiosity,
//! Segovia, Iehl, Mitanchey and Péroche, EGSR 2006).
//!
//! Keller's walk puts VPLs where the light goes. In a scene seen through a door most of them
//! light surfaces the camera never sees, and the few that light what it does see decide the
//! image. Here the walk makes `K` times the VPLs as candidates; camera rays through a jittered
//! grid of image points find the surfaces the camera sees (the camera paths' first vertices),
//! and each candidate's importance `φᵢ` is its light on those points (clamped geometry term,
//! shadow rays, the receivers' reflectance). Then `N` draws (the walk's VPL count without the
//! factor `K`) are made by systematic resampling with the defensive mixture
//! `pᵢ = (1 − α)·φᵢ/Σφ + α/M` over the `M` candidates, and a candidate drawn `nᵢ` times keeps
//! `nᵢ/(N·pᵢ)` times its power. `E[nᵢ] = N·pᵢ`, so every candidate's expected power is its
//! own, and the image's expectation is that of the candidates' — the standard walk's — whatever
//! the importance estimate is; the mixture keeps `pᵢ > 0` for candidates the estimate misses
//! (lit only via a mirror, or between the grid's points), so the estimator stays unbiased.
//!
//! Drawn VPLs keep their path index and depth (and the walk's `N_j`), so they fall into the
//! same passes as in the candidate walk; the selection depends only on the scene, the camera,
//! the candidates and the seed, so the parts of a render split by VPL range agree.
//!
//! The paper's reverse VPLs (the camera paths' second vertices, lit by connecting them to the
//! light paths) are made by [`crate::vpl::reverse`]; here the camera paths only steer the selection.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::geometry::{mean3, offset_origin};
use crate::vpl::{Vpl, VplSet};
use glam::Vec3;
use rand::{Rng, SeedableRng, rngs::SmallRng};
use rayon::prelude::*;

/// The settings of [`select`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionSettings {
    /// `K`: candidates per kept VPL (the candidate walk has `K` times the paths).
    pub candidates: u32,
    /// `α`: the share of the draws made uniformly over the candidates (the defensive part of
    /// the mixture).
    pub uniform: f64,
    /// Side of the jittered grid of image points the importance is measured on.
    pub grid: u32,
    /// Seed of the grid's jitter and of the resampling.
    pub seed: u64,
}

impl Default for SelectionSettings {
    /// 16 candidates per kept VPL on an 8 × 8 grid: on the two rooms at 128² this has lower
    /// error than 8 candidates on 16 × 16 at every path count from 512 to 8,192 and takes no
    /// longer, since halving the grid's side quarters the shadow rays per candidate that
    /// doubling the candidates doubles (`docs/vpl-sampling.md`, "Tuning the selection").
    fn default() -> Self {
        Self {
            candidates: 16,
            uniform: 0.2,
            grid: 8,
            seed: 0,
        }
    }
}

impl SelectionSettings {
    /// Checks the settings: `K` in `1..=64`, `α` in `(0, 1]`, a grid side in `1..=256`.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, reason: String| Err(Error::InvalidSetting { name, reason });
        if !(1..=64).contains(&self.candidates) {
            return bad(
                "candidates",
                format!("{} must lie in 1..=64", self.candidates),
            );
        }
        if !(self.uniform > 0.0 && self.uniform <= 1.0) {
            return bad(
                "uniform-share",
                format!(
                    "{} must lie in (0, 1]: a zero share could skip candidates the camera sees",
                    self.uniform
                ),
            );
        }
        if !(1..=256).contains(&self.grid) {
            return bad("camera-grid", format!("{} must lie in 1..=256", self.grid));
        }
        Ok(())
    }
}

/// What [`select`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionReport {
    /// Candidates `M`.
    pub candidates: usize,
    /// Draws `N`.
    pub draws: usize,
    /// Distinct candidates drawn (the VPLs gathered).
    pub kept: usize,
    /// Share of the candidates whose light reaches a camera-visible grid point (`φᵢ > 0`).
    pub candidates_reaching: f64,
    /// Share of the draws that went to such candidates.
    pub kept_reaching: f64,
    /// Camera-visible grid points the importance was measured on.
    pub camera_points: usize,
}

/// Keeps `draws` of the `candidates` in proportion to their estimated contribution to the
/// image of `scene`'s camera (see the module documentation); returns the kept VPL set.
///
/// ```
/// use radiosity::vpl::bidirectional::{SelectionSettings, select};
/// use radiosity::{RenderConfig, walk, scene::builtin};
/// let (scene, _) = builtin::scene("two-rooms")?.expect("built in");
/// let mut cfg = RenderConfig::default();
/// cfg.walk.paths = 8 * 64;
/// let candidates = walk(&scene, &cfg)?;
/// let draws = candidates.vpls.len() / 8;
/// let s = SelectionSettings { grid: 8, ..Default::default() };
/// let (kept, report) = select(&scene, &candidates, draws, 1.0, &s)?;
/// // Drawn candidates are kept once, with their draws in their power.
/// assert_eq!(report.kept, kept.vpls.len());
/// assert!(kept.vpls.len() <= draws && report.draws == draws);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn select(
    scene: &Scene,
    candidates: &VplSet,
    draws: usize,
    aspect: f32,
    s: &SelectionSettings,
) -> Result<(VplSet, SelectionReport)> {
    s.check()?;
    if !(aspect.is_finite() && aspect > 0.0) {
        return Err(Error::InvalidSetting {
            name: "aspect",
            reason: format!("{aspect} must be a positive number"),
        });
    }
    let m = candidates.vpls.len();
    let (phi, camera_points) = importance(scene, candidates, aspect, s)?;
    let total: f64 = phi.iter().sum();
    let p: Vec<f64> = phi
        .iter()
        .map(|&f| {
            let share = if total > 0.0 { f / total } else { 0.0 };
            (1.0 - s.uniform) * share + s.uniform / m as f64
        })
        .collect();
    let counts = systematic(&p, draws, s.seed);
    let mut kept = Vec::new();
    let mut kept_reaching = 0usize;
    for (i, &n) in counts.iter().enumerate() {
        if n == 0 {
            continue;
        }
        let mut v = candidates.vpls[i];
        let scale = (n as f64 / (draws as f64 * p[i])) as f32;
        v.power *= scale;
        v.incident *= scale;
        kept.push(v);
        if phi[i] > 0.0 {
            kept_reaching += n;
        }
    }
    let reaching = phi.iter().filter(|&&f| f > 0.0).count();
    let report = SelectionReport {
        candidates: m,
        draws,
        kept: kept.len(),
        candidates_reaching: reaching as f64 / m.max(1) as f64,
        kept_reaching: kept_reaching as f64 / draws.max(1) as f64,
        camera_points,
    };
    let set = VplSet {
        vpls: kept,
        depth_counts: candidates.depth_counts.clone(),
        absorption: candidates.absorption,
    };
    Ok((set, report))
}

/// `φᵢ` of every candidate, and the number of camera-visible grid points.
fn importance(
    scene: &Scene,
    candidates: &VplSet,
    aspect: f32,
    s: &SelectionSettings,
) -> Result<(Vec<f64>, usize)> {
    let points = CameraPoints::new(scene, aspect, s.grid, s.seed)?;
    let phi = candidates
        .vpls
        .par_iter()
        .map(|v| points.importance(scene, v))
        .collect();
    Ok((phi, points.len()))
}

/// The surfaces the camera sees, as the first vertices of camera rays through a jittered grid
/// of image points (Segovia et al. 2006's camera paths), on which a VPL's importance — its
/// light on them — is measured. Shared by the selection and the Metropolis chain
/// ([`crate::vpl::metropolis`]).
pub(crate) struct CameraPoints {
    /// Position, normal and reflectance of each camera-visible, non-black grid point.
    points: Vec<(Vec3, Vec3, Vec3)>,
    /// The cap on the geometry term.
    cap: f32,
}

impl CameraPoints {
    /// The points of a `grid × grid` jittered grid over an image of aspect `aspect`, jittered
    /// by `seed`. The geometry term is capped at `1000/D²` (points closer than 3 % of the
    /// scene's diagonal) so that a VPL next to one grid point does not outweigh a VPL lighting
    /// many.
    pub(crate) fn new(scene: &Scene, aspect: f32, grid: u32, seed: u64) -> Result<Self> {
        // The grid spans the image, whatever its resolution: a nominal frame of the right aspect.
        let (w, h) = if aspect >= 1.0 {
            (1024, ((1024.0 / aspect).round() as usize).max(1))
        } else {
            (((1024.0 * aspect).round() as usize).max(1), 1024)
        };
        let frame = scene.camera().frame(w, h)?;
        let n = grid as usize;
        let mut rng = SmallRng::seed_from_u64(seed ^ 0x5e1e_c710_4b1d_u64);
        let mut points = Vec::with_capacity(n * n);
        for k in 0..n * n {
            let (i, j) = (k % n, k / n);
            let x = (i as f32 + rng.random::<f32>()) / n as f32 * w as f32;
            let y = (j as f32 + rng.random::<f32>()) / n as f32 * h as f32;
            let Some(hit) = scene.intersect(&frame.ray(x, y), f32::INFINITY) else {
                continue;
            };
            let rho = scene.material(hit.material).reflectance;
            if rho != Vec3::ZERO {
                points.push((hit.position, hit.normal, rho));
            }
        }
        let diag = scene.bounds().diagonal();
        Ok(Self {
            points,
            cap: 1000.0 / (diag * diag),
        })
    }

    /// Number of camera-visible grid points.
    pub(crate) fn len(&self) -> usize {
        self.points.len()
    }

    /// `φ` of one VPL: its light on the points (clamped geometry term, shadow rays, the
    /// receivers' reflectance).
    pub(crate) fn importance(&self, scene: &Scene, v: &Vpl) -> f64 {
        let eps = scene.ray_epsilon();
        let mut sum = 0.0f64;
        let light = v.power + v.incident;
        for &(x, nx, rho) in &self.points {
            let d = v.position - x;
            let (cx, cy) = (nx.dot(d), -v.normal.dot(d));
            if cx <= 0.0 || cy <= 0.0 {
                continue;
            }
            let r2 = d.length_squared();
            let g = ((cx / r2) * (cy / r2)).min(self.cap);
            if !g.is_finite() {
                continue;
            }
            let origin = offset_origin(x, nx, nx, eps);
            if !scene.segment_occluded(origin, v.position + v.normal * eps) {
                sum += f64::from(mean3(light * rho) * g);
            }
        }
        sum
    }
}

/// Systematic resampling: `draws` draws from the distribution `p` (summing to 1) with one
/// uniform offset; the count of each index. `E[countᵢ] = draws·pᵢ` exactly, and each count is
/// `⌊draws·pᵢ⌋` or one more (the lowest-variance unbiased scheme of the usual ones).
fn systematic(p: &[f64], draws: usize, seed: u64) -> Vec<usize> {
    let mut rng = SmallRng::seed_from_u64(seed ^ 0x7e5a_3b1e_u64);
    let u0: f64 = rng.random();
    let mut counts = vec![0usize; p.len()];
    let mut cdf = 0.0f64;
    let mut next = 0usize; // draws placed so far: the draw positions are (k + u0)/draws
    for (i, &pi) in p.iter().enumerate() {
        cdf += pi * draws as f64;
        // Every position (k + u0) below the running cdf (scaled by the draws) falls in i.
        let upto = if i + 1 == p.len() {
            draws
        } else {
            (cdf - u0).ceil().clamp(0.0, draws as f64) as usize
        };
        if upto > next {
            counts[i] = upto - next;
            next = upto;
        }
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn systematic_counts_are_unbiased_and_within_one_of_the_expectation() {
        let raw: Vec<f64> = (0..37).map(|i| 1.0 + ((i * 7) % 11) as f64).collect();
        let t: f64 = raw.iter().sum();
        let p: Vec<f64> = raw.iter().map(|r| r / t).collect();
        let draws = 23;
        let seeds = 20_000;
        let mut mean = vec![0.0f64; p.len()];
        for seed in 0..seeds {
            let c = systematic(&p, draws, seed);
            assert_eq!(c.iter().sum::<usize>(), draws);
            for (i, &n) in c.iter().enumerate() {
                let e = draws as f64 * p[i];
                assert!((n as f64 - e).abs() < 1.0 + 1e-9, "{i}: {n} vs {e}");
                mean[i] += n as f64 / seeds as f64;
            }
        }
        for (i, m) in mean.iter().enumerate() {
            let e = draws as f64 * p[i];
            // Each count is Bernoulli around ⌊e⌋: standard error ≤ 0.5/√seeds.
            assert!(
                (m - e).abs() < 5.0 * 0.5 / (seeds as f64).sqrt(),
                "{i}: {m} vs {e}"
            );
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        let d = SelectionSettings::default();
        for s in [
            SelectionSettings { candidates: 0, ..d },
            SelectionSettings { uniform: 0.0, ..d },
            SelectionSettings {
                uniform: f64::NAN,
                ..d
            },
            SelectionSettings { grid: 0, ..d },
        ] {
            assert!(s.check().is_err(), "{s:?}");
        }
        assert!(d.check().is_ok());
    }
}
