//! Study 3 (the Cornell box: image error against the number of VPLs, for several walk
//! sequences) and study 4 ([`TimeStudy`]: error against wall time, Instant Radiosity against
//! the path tracer, on the Cornell box or the two rooms).
//!
//! Both compare against a path-traced reference computed once at a high sample count and cached
//! ([`reference()`], keyed by the scene). The error is the relative RMSE with the reference's
//! own noise taken out ([`crate::reference::metrics::relative_rmse_debiased`]), reported twice: over all
//! pixels (case `all`) and over the scene's mask ([`StudyScene::mask`]): on the Cornell box
//! without the luminaire and its one-pixel border (case `masked`), whose anti-aliased edge
//! otherwise dominates; on the two rooms over the pixels that see room A (case `room-a`).

use super::parts::{PartRows, UnitRows};
use super::{Row, rep_seed};
use crate::error::{Error, Result};
use crate::image::Image;
use crate::reference::ReferenceImage;
use crate::reference::metrics::{luminaire_mask, relative_rmse_debiased};
use crate::scene::Scene;
use crate::shard::Shard;
use crate::{RenderConfig, WalkSettings};
use glam::DVec3;
use sampling::SequenceKind;
use std::path::Path;
use std::time::Instant;

mod cache;
mod scene;
mod time;
use cache::study_reference;
pub use cache::{ReferenceKey, cached_reference, reference};
pub use scene::{ROOM_A_END_X, StudyScene};
pub use time::TimeStudy;

/// The number of VPLs fractional absorption prescribes for `paths` light paths (`Σ_j ⌊N ρ̄^j⌋`):
/// the same for every sequence and seed, so rows group by it. The walk itself can store fewer,
/// and how many fewer depends on the sequence and seed: a path that leaves the scene (the Cornell
/// box is open towards the camera) ends early.
fn nominal_vpls(scene: &Scene, paths: u32) -> Result<u64> {
    let walk = WalkSettings {
        paths,
        ..WalkSettings::default()
    };
    Ok(crate::vpl::WalkPlan::new(scene, &walk)?.max_vpls())
}

/// Relative RMSE of `x` against the reference, over all pixels and over `mask`.
fn errors(x: &Image, r: &ReferenceImage, mask: &[bool]) -> Result<[f64; 2]> {
    let all = relative_rmse_debiased(x, &r.mean, &r.variance, None)?.0;
    let masked = relative_rmse_debiased(x, &r.mean, &r.variance, Some(mask))?.0;
    Ok([all, masked])
}

fn mean_radiance(im: &Image) -> f64 {
    let m = im.mean();
    f64::from(m.x + m.y + m.z) / 3.0
}

/// Study 3: relative RMSE of the Instant Radiosity image against the reference as the number
/// of light paths (and so of VPLs) grows, for several walk sequences.
#[derive(Clone, Debug, PartialEq)]
pub struct CornellStudy {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Numbers of light paths `N`; the rows report the nominal VPL count (≈ `N/(1 − ρ̄)`, see
    /// `nominal_vpls`), which does not depend on the sequence.
    pub paths: Vec<u32>,
    /// Walk sequences. Plain Halton is deterministic: its repetitions differ only in the
    /// sub-pixel jitter, so its spread is the anti-aliasing noise alone.
    pub sequences: Vec<SequenceKind>,
    /// Repetitions per sequence and `N`.
    pub reps: u32,
    /// Sub-pixel passes of the gather.
    pub passes: u32,
    /// Samples per pixel of the reference.
    pub reference_spp: u32,
    /// Also render scrambled Halton without the clamp's bias compensation, to show the bias
    /// floor the clamp leaves (series `scrambled-halton-clamped`).
    pub clamp_floor: bool,
    /// Base seed.
    pub seed: u64,
}

impl CornellStudy {
    /// The reduced study of `ir converge --quick`: 32×32, `N = 4 … 1024` paths (≈ 10 … 2 000
    /// VPLs), 4 repetitions, a 2048-spp reference.
    pub fn quick() -> Self {
        Self {
            width: 32,
            height: 32,
            paths: vec![4, 16, 64, 256, 1024],
            sequences: vec![
                SequenceKind::Halton,
                SequenceKind::ScrambledHalton,
                SequenceKind::OwenSobol,
                SequenceKind::Random,
            ],
            reps: 4,
            passes: 16,
            reference_spp: 2048,
            clamp_floor: true,
            seed: 1,
        }
    }

    /// The full study: 128×128, `N = 4 … 4096` paths (≈ 10 … 10^4 VPLs), 8 repetitions, a
    /// 16384-spp reference.
    pub fn full() -> Self {
        Self {
            width: 128,
            height: 128,
            paths: vec![4, 16, 64, 256, 1024, 4096],
            reps: 8,
            reference_spp: 16384,
            ..Self::quick()
        }
    }

    /// Runs the study (each render uses all cores). Rows: case `all` / `masked` (one per
    /// sequence × N × repetition, `error` = debiased relative RMSE) and `masked-bias` (one per
    /// sequence × N: the error of the mean of the repetitions, i.e. the bias once the variance
    /// is averaged away, up to a `1/√R` remainder).
    pub fn run(&self, scene: &Scene, cache: Option<&Path>) -> Result<Vec<Row>> {
        Ok(self
            .run_shard(scene, cache, Shard::WHOLE, true)?
            .into_rows())
    }

    /// The study's reference, from `cache` or path-traced (and then cached there).
    pub fn reference(&self, scene: &Scene, cache: Option<&Path>) -> Result<ReferenceImage> {
        self.check()?;
        reference(scene, &self.reference_key(), cache)
    }

    /// The key the study's reference is cached under (scene `cornell`).
    fn reference_key(&self) -> ReferenceKey<'static> {
        ReferenceKey {
            scene: "cornell",
            width: self.width,
            height: self.height,
            spp: self.reference_spp,
            seed: self.seed,
        }
    }

    /// Runs part `shard` of the study: the work units are sequence × `N`, each with all its
    /// repetitions (the `masked-bias` row needs their mean image). Without
    /// `compute_reference` the reference must be in `cache` already.
    pub fn run_shard(
        &self,
        scene: &Scene,
        cache: Option<&Path>,
        shard: Shard,
        compute_reference: bool,
    ) -> Result<PartRows> {
        self.check()?;
        let r = study_reference(scene, &self.reference_key(), cache, compute_reference)?;
        let mask = luminaire_mask(scene, self.width, self.height, 1)?;
        let mut variants: Vec<(String, SequenceKind, bool)> = self
            .sequences
            .iter()
            .map(|&k| (k.name().to_string(), k, true))
            .collect();
        if self.clamp_floor {
            variants.push((
                "scrambled-halton-clamped".into(),
                SequenceKind::ScrambledHalton,
                false,
            ));
        }
        let jobs: Vec<(usize, u32)> = (0..variants.len())
            .flat_map(|vi| self.paths.iter().map(move |&p| (vi, p)))
            .collect();
        let mut units = Vec::new();
        for (unit, &(vi, paths)) in jobs.iter().enumerate() {
            if shard.contains(unit) {
                let rows = self.run_unit(scene, &r, &mask, vi, &variants[vi], paths)?;
                units.push(UnitRows { unit, rows });
            }
        }
        Ok(PartRows {
            units_total: jobs.len(),
            units,
        })
    }

    /// Checks the settings without running anything (what [`CornellStudy::run`] checks first).
    pub fn check(&self) -> Result<()> {
        crate::scene::camera::check_resolution(self.width, self.height)?;
        if self.reps < 2 {
            return Err(Error::InvalidSetting {
                name: "reps",
                reason: format!("an RMSE needs at least 2 repetitions (got {})", self.reps),
            });
        }
        if self.paths.is_empty() || self.paths.contains(&0) {
            return Err(Error::InvalidSetting {
                name: "paths",
                reason: "need at least one positive path count".into(),
            });
        }
        if self.reference_spp == 0 || self.passes == 0 {
            return Err(Error::InvalidSetting {
                name: "reference_spp",
                reason: "the reference's samples and the passes must be positive".into(),
            });
        }
        Ok(())
    }

    /// One sequence at one path count: its repetitions and the error of their mean.
    fn run_unit(
        &self,
        scene: &Scene,
        r: &ReferenceImage,
        mask: &[bool],
        vi: usize,
        (name, kind, compensate): &(String, SequenceKind, bool),
        paths: u32,
    ) -> Result<Vec<Row>> {
        let mut rows = Vec::new();
        let mut sum = vec![DVec3::ZERO; self.width * self.height];
        let n_vpls = nominal_vpls(scene, paths)?;
        let mut walls = 0.0;
        for rep in 0..self.reps {
            let seed = rep_seed(self.seed, 0xc0 + vi as u64, rep);
            let mut cfg = RenderConfig {
                sequence: *kind,
                seed,
                ..RenderConfig::default()
            };
            cfg.walk = WalkSettings {
                paths,
                ..WalkSettings::default()
            };
            cfg.gather.width = self.width;
            cfg.gather.height = self.height;
            cfg.gather.passes = self.passes;
            cfg.gather.seed = seed;
            cfg.gather.compensate = *compensate;
            let t = Instant::now();
            let (_, acc) = crate::pipeline::walk_and_gather(scene, &cfg)?;
            let image = acc.image();
            let wall_s = t.elapsed().as_secs_f64();
            walls += wall_s;
            for (s, p) in sum.iter_mut().zip(&image.pixels) {
                *s += p.as_dvec3();
            }
            let [all, masked] = errors(&image, r, mask)?;
            for (case, error) in [("all", all), ("masked", masked)] {
                rows.push(Row {
                    study: "cornell".into(),
                    case: case.into(),
                    dims: 0,
                    sequence: name.clone(),
                    n: n_vpls,
                    rep,
                    seed,
                    estimate: mean_radiance(&image),
                    exact: mean_radiance(&r.mean),
                    error,
                    wall_s,
                });
            }
        }
        let k = f64::from(self.reps);
        let mean = Image {
            width: self.width,
            height: self.height,
            pixels: sum.iter().map(|s| (*s / k).as_vec3()).collect(),
        };
        let [_, masked] = errors(&mean, r, mask)?;
        rows.push(Row {
            study: "cornell".into(),
            case: "masked-bias".into(),
            dims: 0,
            sequence: name.clone(),
            n: n_vpls,
            rep: 0,
            seed: self.seed,
            estimate: mean_radiance(&mean),
            exact: mean_radiance(&r.mean),
            error: masked,
            wall_s: walls / k,
        });
        Ok(rows)
    }
}

/// How much faster method `fast` reaches the error `target` than method `slow`: the ratio of
/// their wall times at that error, each interpolated linearly in log error – log time between
/// the two measurements around it. `None` when either curve does not reach `target` (no
/// extrapolation) or the data are not positive.
///
/// ```
/// use radiosity::convergence::images::equal_error_speedup;
/// // slow: error 0.1 at 1 s, 0.01 at 100 s; fast: 0.1 at 0.01 s, 0.01 at 1 s.
/// let s = equal_error_speedup(&[(1.0, 0.1), (100.0, 0.01)], &[(0.01, 0.1), (1.0, 0.01)], 0.03).unwrap();
/// assert!((s - 100.0).abs() < 1e-9);
/// ```
pub fn equal_error_speedup(slow: &[(f64, f64)], fast: &[(f64, f64)], target: f64) -> Option<f64> {
    Some(time_at_error(slow, target)? / time_at_error(fast, target)?)
}

/// The error a (time, error) curve has at wall time `t`, interpolated in log–log between the
/// two measurements around it; `None` outside the measured times.
///
/// ```
/// use radiosity::convergence::images::error_at_time;
/// assert!((error_at_time(&[(1.0, 0.1), (100.0, 0.01)], 10.0).unwrap() - 0.1f64.powf(1.5)).abs() < 1e-12);
/// assert!(error_at_time(&[(1.0, 0.1), (100.0, 0.01)], 1000.0).is_none());
/// ```
pub fn error_at_time(curve: &[(f64, f64)], t: f64) -> Option<f64> {
    let swapped: Vec<(f64, f64)> = curve.iter().map(|&(t, e)| (e, t)).collect();
    // The same interpolation with the roles of the axes exchanged.
    time_at_error(&swapped, t)
}

/// Wall time at which a (time, error) curve reaches `target`, interpolated in log–log.
fn time_at_error(curve: &[(f64, f64)], target: f64) -> Option<f64> {
    if target.is_nan() || target <= 0.0 {
        return None;
    }
    let mut pts: Vec<(f64, f64)> = curve
        .iter()
        .copied()
        .filter(|&(t, e)| t > 0.0 && e > 0.0)
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts.windows(2).find_map(|w| {
        let ((t0, e0), (t1, e1)) = (w[0], w[1]);
        let (lo, hi) = (e0.min(e1), e0.max(e1));
        if !(lo <= target && target <= hi) || e0 == e1 {
            return None;
        }
        let u = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
        Some((t0.ln() + u * (t1.ln() - t0.ln())).exp())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_stays_inside_the_data() {
        let c = [(1.0, 0.1), (10.0, 0.05), (100.0, 0.01)];
        assert!((time_at_error(&c, 0.05).unwrap() - 10.0).abs() < 1e-9);
        assert!(time_at_error(&c, 0.001).is_none());
        assert!(time_at_error(&c, 0.5).is_none());
        assert!(time_at_error(&c, f64::NAN).is_none());
    }

    #[test]
    fn tiny_cornell_study_improves_with_more_vpls() {
        let scene = crate::cornell_box().unwrap();
        let study = CornellStudy {
            width: 8,
            height: 8,
            paths: vec![4, 64],
            sequences: vec![SequenceKind::ScrambledHalton],
            reps: 2,
            passes: 4,
            reference_spp: 256,
            clamp_floor: false,
            seed: 3,
        };
        let rows = study.run(&scene, None).unwrap();
        // (2 cases × 2 reps + 1 bias row) × 2 path counts.
        assert_eq!(rows.len(), 10);
        let few = rows
            .iter()
            .filter(|r| r.case == "masked")
            .map(|r| r.n)
            .min()
            .unwrap();
        let many = rows
            .iter()
            .filter(|r| r.case == "masked")
            .map(|r| r.n)
            .max()
            .unwrap();
        assert!(many > 10 * few);
        let mean_at = |n: u64| {
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| r.case == "masked" && r.n == n)
                .map(|r| r.error)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        assert!(
            mean_at(many) < mean_at(few),
            "{} vs {}",
            mean_at(many),
            mean_at(few)
        );
        assert!(rows.iter().all(|r| r.error.is_finite() && r.error >= 0.0));
    }
}
