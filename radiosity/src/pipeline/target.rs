//! Rendering to an error target: independent batches of VPLs until the image's estimated
//! relative RMSE falls below a target.
//!
//! Each batch is a whole Instant Radiosity render with its own scrambling of the walk's
//! sequence and its own sub-pixel offsets (randomised QMC). The batches are therefore
//! independent, identically distributed estimates of the same image, and the spread between
//! them estimates the error of their mean without any reference:
//!
//! ```text
//! RMSE²(mean of k) ≈ Σ_pixels Σ_channels s²_p / k,       relative: ÷ Σ_pixels |mean_p|²,
//! ```
//!
//! with `s²_p` the unbiased sample variance of pixel `p` over the batches. Only the variance is
//! in this estimate: the clamp's bias (without compensation) and the blur of the interleaving
//! filter are the same in every batch and cannot be seen from their spread. With compensation
//! on (the default) the remaining bias is the filter's, which is small at the default 3×3
//! (measured in `docs/renderer.md`). Stopping when the estimate first falls below the target makes
//! the stopped estimate slightly optimistic; [`TargetSettings::min_batches`] keeps its own
//! noise down (with `k` batches it has about `√(2/(k−1))` relative spread per pixel, much
//! less summed over an image).

use crate::error::{Error, Result};
use crate::gather::Accumulation;
use crate::image::Image;
use glam::DVec3;

/// When to stop adding batches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetSettings {
    /// Target relative RMSE of the image (e.g. `0.02` for 2 %).
    pub target: f64,
    /// Batches rendered before the estimate is trusted (at least 2; default 4).
    pub min_batches: u32,
    /// Batches after which the render stops even if the target is not met (default 256).
    pub max_batches: u32,
}

impl Default for TargetSettings {
    fn default() -> Self {
        Self {
            target: 0.02,
            min_batches: 4,
            max_batches: 256,
        }
    }
}

impl TargetSettings {
    /// Checks the settings.
    ///
    /// ```
    /// use radiosity::pipeline::target::TargetSettings;
    /// assert!(TargetSettings { target: 0.01, ..Default::default() }.check().is_ok());
    /// assert!(TargetSettings { target: f64::NAN, ..Default::default() }.check().is_err());
    /// assert!(TargetSettings { min_batches: 1, ..Default::default() }.check().is_err());
    /// ```
    pub fn check(&self) -> Result<()> {
        if !(self.target.is_finite() && self.target > 0.0 && self.target < 1.0) {
            return Err(Error::InvalidSetting {
                // `target-rmse`, as the command line spells the flag, which names it.
                name: "target-rmse",
                reason: format!(
                    "the target relative RMSE must lie in (0, 1) (got {})",
                    sampling::float::Shown(self.target)
                ),
            });
        }
        if self.min_batches < 2 || self.max_batches < self.min_batches {
            return Err(Error::InvalidSetting {
                name: "min_batches",
                reason: format!(
                    "need 2 ≤ min_batches ≤ max_batches (got {} and {}): a spread needs two batches",
                    self.min_batches, self.max_batches
                ),
            });
        }
        Ok(())
    }
}

/// What [`render_to_target`] returns.
#[derive(Clone, Debug)]
pub struct TargetOutcome {
    /// The mean of the batches' accumulations (pixel sums and energies divided by the count).
    pub mean: Accumulation,
    /// Batches rendered.
    pub batches: u32,
    /// The estimated relative RMSE of the mean after each batch from the second on.
    pub estimates: Vec<f64>,
    /// Whether the last estimate met the target (else `max_batches` stopped it).
    pub met: bool,
}

impl TargetOutcome {
    /// The final estimated relative RMSE.
    pub fn estimate(&self) -> f64 {
        self.estimates.last().copied().unwrap_or(f64::INFINITY)
    }
}

/// Running per-pixel mean and variance of the batch images (Welford, in f64).
struct PixelMoments {
    n: u32,
    mean: Vec<DVec3>,
    m2: Vec<DVec3>,
}

impl PixelMoments {
    fn new(len: usize) -> Self {
        Self {
            n: 0,
            mean: vec![DVec3::ZERO; len],
            m2: vec![DVec3::ZERO; len],
        }
    }

    fn add(&mut self, image: &Image) {
        self.n += 1;
        let k = f64::from(self.n);
        for ((m, s), p) in self.mean.iter_mut().zip(&mut self.m2).zip(&image.pixels) {
            let x = p.as_dvec3();
            let d = x - *m;
            *m += d / k;
            *s += d * (x - *m);
        }
    }

    /// Estimated relative RMSE of the mean over the pixels where `mask` is true.
    fn relative_rmse(&self, mask: Option<&[bool]>) -> f64 {
        if self.n < 2 {
            return f64::INFINITY;
        }
        let k = f64::from(self.n);
        let (mut var, mut norm) = (0.0f64, 0.0f64);
        for (i, (m, s)) in self.mean.iter().zip(&self.m2).enumerate() {
            if mask.is_none_or(|mask| mask[i]) {
                var += (s.x + s.y + s.z) / (k - 1.0) / k;
                norm += m.length_squared();
            }
        }
        if norm > 0.0 {
            (var / norm).sqrt()
        } else {
            f64::INFINITY
        }
    }
}

/// Renders batches with `render_batch(b)` (`b` = 0, 1, …; each must be an independent
/// randomisation of the same estimator, e.g. the walk and the gather seeded by `b`) until the
/// estimated relative RMSE of their mean over `mask` (all pixels if `None`) is at most the
/// target, or `max_batches` are done. `progress(batches, estimate)` is called after each batch.
///
/// ```
/// use radiosity::pipeline::walk_and_gather as render;
/// use radiosity::pipeline::target::{TargetSettings, render_to_target};
/// use radiosity::{RenderConfig, WalkSettings, cornell_box};
/// let scene = cornell_box()?;
/// let base = RenderConfig {
///     walk: WalkSettings { paths: 64, ..Default::default() },
///     ..Default::default()
/// };
/// let settings = TargetSettings { target: 0.2, ..Default::default() };
/// let out = render_to_target::<_, radiosity::Error>(&settings, None, |b| {
///     let mut c = base.clone();
///     c.gather.width = 8;
///     c.gather.height = 8;
///     c.gather.passes = 4;
///     c.seed = b;
///     c.gather.seed = b;
///     Ok(render(&scene, &c)?.1)
/// }, &|_, _| {})?;
/// assert!(out.met && out.estimate() <= 0.2 && out.batches >= 4);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn render_to_target<F, E>(
    settings: &TargetSettings,
    mask: Option<&[bool]>,
    mut render_batch: F,
    progress: &dyn Fn(u32, f64),
) -> std::result::Result<TargetOutcome, E>
where
    F: FnMut(u64) -> std::result::Result<Accumulation, E>,
    E: From<Error>,
{
    settings.check()?;
    let mut sum: Option<Accumulation> = None;
    let mut moments = None;
    let mut estimates = Vec::new();
    let mut batches = 0u32;
    let mut met = false;
    while batches < settings.max_batches {
        let acc = render_batch(u64::from(batches))?;
        let image = acc.image();
        if let Some(mask) = mask
            && mask.len() != image.pixels.len()
        {
            return Err(E::from(Error::InvalidSetting {
                name: "mask",
                reason: format!(
                    "{} mask entries for {} pixels",
                    mask.len(),
                    image.pixels.len()
                ),
            }));
        }
        let m = moments.get_or_insert_with(|| PixelMoments::new(image.pixels.len()));
        if image.pixels.len() != m.mean.len() {
            return Err(E::from(Error::InvalidSetting {
                name: "batches",
                reason: "the batches differ in size".into(),
            }));
        }
        m.add(&image);
        sum = Some(match sum {
            None => acc,
            Some(mut s) => {
                add_into(&mut s, &acc)?;
                s
            }
        });
        batches += 1;
        if batches >= 2 {
            let e = m.relative_rmse(mask);
            estimates.push(e);
            progress(batches, e);
            if batches >= settings.min_batches && e <= settings.target {
                met = true;
                break;
            }
        } else {
            progress(batches, f64::INFINITY);
        }
    }
    let mut mean = sum.ok_or_else(|| {
        E::from(Error::InvalidSetting {
            name: "max_batches",
            reason: "no batch rendered".into(),
        })
    })?;
    scale(&mut mean, 1.0 / f64::from(batches));
    Ok(TargetOutcome {
        mean,
        batches,
        estimates,
        met,
    })
}

/// `a += b` for two whole renders of the same size (not VPL ranges of one render: those are
/// merged with [`Accumulation::merge`]).
fn add_into(a: &mut Accumulation, b: &Accumulation) -> Result<()> {
    if (a.width, a.height, a.passes) != (b.width, b.height, b.passes) {
        return Err(Error::InvalidSetting {
            name: "batches",
            reason: "the batches differ in size or passes".into(),
        });
    }
    for (x, y) in a.vpl_sum.iter_mut().zip(&b.vpl_sum) {
        *x += *y;
    }
    for (x, y) in a.emitted_sum.iter_mut().zip(&b.emitted_sum) {
        *x += *y;
    }
    a.kept_energy += b.kept_energy;
    a.clamped_energy += b.clamped_energy;
    a.compensated_energy += b.compensated_energy;
    a.shadow_rays += b.shadow_rays;
    a.total_vpls += b.total_vpls;
    // One range covering every VPL of every batch, so the mean counts as complete.
    #[allow(clippy::single_range_in_vec_init)]
    {
        a.vpl_ranges = vec![0..a.total_vpls];
    }
    Ok(())
}

/// Scales the pixel sums and energies (not the ray count or the VPL count).
fn scale(a: &mut Accumulation, f: f64) {
    for x in a.vpl_sum.iter_mut().chain(a.emitted_sum.iter_mut()) {
        *x *= f;
    }
    a.kept_energy *= f;
    a.clamped_energy *= f;
    a.compensated_energy *= f;
}
