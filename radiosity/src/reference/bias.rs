//! The bias of a renderer per pixel, measured against a reference over independent seeds.
//!
//! The mean `m` of `K` renders with independent seeds and a reference `r̂` with per-pixel
//! variance `v` (of its mean) give, per pixel and channel,
//! `E(m − r̂)² = b² + σ²/K + v`, where `b` is the pixel's bias and `σ²` the variance of one
//! render. With `s²` the renders' sample variance (an unbiased estimate of `σ²`), the
//! relative RMS bias over a set of pixels `P` is estimated as
//!
//! `B = sqrt( Σ_P [ (m − r̂)² − s²/K − v ] / Σ_P r̂² )`,
//!
//! channels summed — the per-pixel bias a relative RMSE would keep however many seeds were
//! averaged. The signed mean bias `Σ_P (m − r̂) / Σ_P r̂` tells whether the set is too bright
//! or too dark. [`surface_labels`] splits an image into the surfaces the camera sees, so the
//! bias is stated per surface as well as over the image.

use crate::error::{Error, Result};
use crate::image::Image;
use crate::scene::Scene;
use glam::DVec3;

/// The renders of independent seeds, for their per-pixel mean and sample variance and for
/// jackknife errors.
#[derive(Clone, Debug)]
pub struct SeedSums {
    width: usize,
    height: usize,
    renders: u32,
    sum: Vec<DVec3>,
    sum_sq: Vec<DVec3>,
    images: Vec<Image>,
}

/// The bias of one set of pixels (a surface, or the whole image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetBias {
    /// Pixels in the set.
    pub pixels: usize,
    /// The estimated relative RMS bias `B` (0 where the estimate of `B²` is negative: the
    /// bias is below what the noise lets one see).
    pub rms: f64,
    /// The estimate of `B²` itself, which may be negative.
    pub rms_squared: f64,
    /// Its standard error: the jackknife over the renders (leave one out), which counts
    /// the correlation of a render's errors across pixels (a VPL lights a whole region).
    pub rms_squared_error: f64,
    /// The signed mean bias `Σ (m − r̂) / Σ r̂`.
    pub mean: f64,
    /// Its standard error: from the spread of the renders' own means over the set, and the
    /// reference's variance.
    pub mean_error: f64,
}

impl SetBias {
    /// The RMS bias at `z` standard errors above its estimate: the largest bias the data
    /// leave plausible (`sqrt(max(0, B² + z·SE))`).
    pub fn rms_upper(&self, z: f64) -> f64 {
        (self.rms_squared + z * self.rms_squared_error)
            .max(0.0)
            .sqrt()
    }

    /// The RMS bias at `z` standard errors below its estimate: the smallest bias the data
    /// leave plausible (`sqrt(max(0, B² − z·SE))`). Above a bound, the data show a bias
    /// beyond it.
    ///
    /// ```
    /// use radiosity::reference::bias::SetBias;
    /// let b = SetBias { pixels: 1, rms: 0.02, rms_squared: 4e-4, rms_squared_error: 1e-4,
    ///                   mean: 0.0, mean_error: 0.0 };
    /// assert!((b.rms_lower(2.0) - 0.02f64.sqrt() / 10.0).abs() < 1e-12);
    /// assert!((b.rms_upper(2.0) - 6e-4f64.sqrt()).abs() < 1e-12);
    /// ```
    pub fn rms_lower(&self, z: f64) -> f64 {
        (self.rms_squared - z * self.rms_squared_error)
            .max(0.0)
            .sqrt()
    }
}

impl SeedSums {
    /// No renders yet, for `width × height` images.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            renders: 0,
            sum: vec![DVec3::ZERO; width * height],
            sum_sq: vec![DVec3::ZERO; width * height],
            images: Vec::new(),
        }
    }

    /// Adds one render (of an independent seed).
    pub fn add(&mut self, im: &Image) -> Result<()> {
        if (im.width, im.height) != (self.width, self.height) {
            return Err(Error::SizeMismatch {
                a: (im.width, im.height),
                b: (self.width, self.height),
            });
        }
        for ((s, q), p) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(&im.pixels) {
            let p = p.as_dvec3();
            *s += p;
            *q += p * p;
        }
        self.renders += 1;
        self.images.push(im.clone());
        Ok(())
    }

    /// The variance of the mean image per pixel and channel (the sample variance over the
    /// renders divided by their number).
    pub fn variance_of_mean(&self) -> Image {
        let k = f64::from(self.renders.max(2));
        Image {
            width: self.width,
            height: self.height,
            pixels: self
                .sum
                .iter()
                .zip(&self.sum_sq)
                .map(|(s, q)| (((*q - *s * *s / k) / (k - 1.0)).max(DVec3::ZERO) / k).as_vec3())
                .collect(),
        }
    }

    /// Renders added.
    pub fn renders(&self) -> u32 {
        self.renders
    }

    /// The renders added, in order.
    pub fn images(&self) -> &[Image] {
        &self.images
    }

    /// The mean image.
    pub fn mean(&self) -> Image {
        let k = f64::from(self.renders.max(1));
        Image {
            width: self.width,
            height: self.height,
            pixels: self.sum.iter().map(|s| (*s / k).as_vec3()).collect(),
        }
    }

    /// The bias against the reference `r` (with the variance of its mean `var`) of every set
    /// of pixels: `groups[p]` names pixel `p`'s set (`None`: left out). Returns the sets in
    /// order of their labels, each with its label, and the union of all of them last (label
    /// `u32::MAX`).
    ///
    /// ```
    /// use radiosity::{Image, glam::Vec3, reference::bias::SeedSums};
    /// // Four renders of a 2-pixel image: pixel 0 is 10 % bright, pixel 1 is right on average.
    /// let r = Image { width: 2, height: 1, pixels: vec![Vec3::ONE; 2] };
    /// let var = Image { width: 2, height: 1, pixels: vec![Vec3::ZERO; 2] };
    /// let mut s = SeedSums::new(2, 1);
    /// for d in [0.0, 0.02, -0.02, 0.0] {
    ///     s.add(&Image { width: 2, height: 1, pixels: vec![Vec3::splat(1.1), Vec3::splat(1.0 + d)] })?;
    /// }
    /// let b = s.bias(&r, &var, &[Some(0), Some(1)])?;
    /// assert!((b[0].1.rms - 0.1).abs() < 1e-6 && (b[0].1.mean - 0.1).abs() < 1e-6);
    /// assert!(b[1].1.rms_squared < 1e-6); // the spread of pixel 1 is noise, not bias
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn bias(
        &self,
        r: &Image,
        var: &Image,
        groups: &[Option<u32>],
    ) -> Result<Vec<(u32, SetBias)>> {
        let n = self.width * self.height;
        for im in [r, var] {
            if (im.width, im.height) != (self.width, self.height) {
                return Err(Error::SizeMismatch {
                    a: (im.width, im.height),
                    b: (self.width, self.height),
                });
            }
        }
        if groups.len() != n || self.renders < 2 {
            return Err(Error::InvalidSetting {
                name: "renders",
                reason: format!(
                    "a bias over seeds needs at least 2 renders and one label per pixel (got {} renders, {} labels for {n} pixels)",
                    self.renders,
                    groups.len()
                ),
            });
        }
        let on = Against { r, var, groups };
        let mut labels: Vec<u32> = groups.iter().flatten().copied().collect();
        labels.sort_unstable();
        labels.dedup();
        let mut out: Vec<(u32, SetBias)> = labels
            .iter()
            .map(|&l| (l, self.set_bias(&on, &|g| g == l)))
            .collect();
        out.push((u32::MAX, self.set_bias(&on, &|_| true)));
        Ok(out)
    }

    /// `B²` and the mean bias over the pixels whose label `keep` takes, from the sums
    /// `sum`, `sum_sq` of `k` renders.
    fn estimate(
        sum: &[DVec3],
        sum_sq: &[DVec3],
        k: f64,
        on: &Against,
        keep: &dyn Fn(u32) -> bool,
    ) -> (usize, f64, f64) {
        let (r, var, groups) = (on.r, on.var, on.groups);
        let (mut count, mut num, mut den, mut diff, mut rsum) = (0, 0.0, 0.0, 0.0, 0.0);
        for p in 0..sum.len() {
            if !groups[p].is_some_and(keep) {
                continue;
            }
            let m = sum[p] / k;
            let s2 = ((sum_sq[p] - sum[p] * sum[p] / k) / (k - 1.0)).max(DVec3::ZERO);
            let rv = r.pixels[p].as_dvec3();
            let d = m - rv;
            num += d.length_squared()
                - (s2 / k).element_sum()
                - var.pixels[p].as_dvec3().element_sum();
            den += rv.length_squared();
            diff += d.element_sum();
            rsum += rv.element_sum();
            count += 1;
        }
        let tiny = f64::MIN_POSITIVE;
        (count, num / den.max(tiny), diff / rsum.max(tiny))
    }

    fn set_bias(&self, on: &Against, keep: &dyn Fn(u32) -> bool) -> SetBias {
        let k = f64::from(self.renders);
        let (pixels, b2, mean) = Self::estimate(&self.sum, &self.sum_sq, k, on, keep);
        // Jackknife: the estimates with each render left out, and their spread.
        let (mut jb, mut jm) = (Vec::new(), Vec::new());
        if self.renders >= 3 {
            for im in &self.images {
                let s: Vec<DVec3> = self
                    .sum
                    .iter()
                    .zip(&im.pixels)
                    .map(|(s, p)| *s - p.as_dvec3())
                    .collect();
                let q: Vec<DVec3> = self
                    .sum_sq
                    .iter()
                    .zip(&im.pixels)
                    .map(|(q, p)| *q - p.as_dvec3() * p.as_dvec3())
                    .collect();
                let (_, b, m) = Self::estimate(&s, &q, k - 1.0, on, keep);
                jb.push(b);
                jm.push(m);
            }
        }
        let jack = |v: &[f64]| {
            if v.is_empty() {
                return f64::INFINITY;
            }
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            ((n - 1.0) / n * v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>()).sqrt()
        };
        // The reference's own noise on the mean bias, beside the renders' spread.
        let (mut rv, mut rsum) = (0.0, 0.0);
        for ((g, v), rp) in on.groups.iter().zip(&on.var.pixels).zip(&on.r.pixels) {
            if g.is_some_and(keep) {
                rv += v.as_dvec3().element_sum();
                rsum += rp.as_dvec3().element_sum();
            }
        }
        let ref_noise = rv.sqrt() / rsum.max(f64::MIN_POSITIVE);
        SetBias {
            pixels,
            rms: b2.max(0.0).sqrt(),
            rms_squared: b2,
            rms_squared_error: jack(&jb),
            mean,
            mean_error: (jack(&jm).powi(2) + ref_noise * ref_noise).sqrt(),
        }
    }
}

/// The reference, its variance and the pixels' sets, as one bias is measured against them.
struct Against<'a> {
    r: &'a Image,
    var: &'a Image,
    groups: &'a [Option<u32>],
}

/// The surface each pixel's centre sees, as a label: one per material and plane (a plane by
/// its normal's dominant axis and sign and its offset along it, to 10⁻³ of the scene's
/// diagonal), numbered in order of first appearance; `None` where the centre sees nothing or
/// `keep[p]` is false. The faces of a box that share a material get labels of their own.
///
/// ```
/// use radiosity::reference::bias::surface_labels;
/// let (scene, _) = radiosity::scene::builtin::scene("cornell")?.unwrap();
/// let labels = surface_labels(&scene, 32, 32, &[true; 32 * 32])?;
/// let surfaces = labels.iter().flatten().max().unwrap() + 1;
/// // Five walls and the blocks' visible faces, each its own surface.
/// assert!(surfaces >= 8, "{surfaces}");
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn surface_labels(
    scene: &Scene,
    width: usize,
    height: usize,
    keep: &[bool],
) -> Result<Vec<Option<u32>>> {
    let frame = scene.camera().frame(width, height)?;
    let tol = 1e-3 * f64::from(scene.bounds().diagonal().max(f32::MIN_POSITIVE));
    let mut planes: Vec<(u32, u32, i64)> = Vec::new();
    let mut out = Vec::with_capacity(width * height);
    for y in 0..height {
        for x in 0..width {
            if !keep.get(y * width + x).copied().unwrap_or(false) {
                out.push(None);
                continue;
            }
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            let Some(h) = scene.intersect(&ray, f32::INFINITY) else {
                out.push(None);
                continue;
            };
            let n = h.normal.as_dvec3();
            let axis = (0..3)
                .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
                .unwrap_or(0);
            let side = u32::from(n[axis] > 0.0);
            let offset = (n.dot(h.position.as_dvec3()) / tol).round() as i64;
            let face = axis as u32 * 2 + side;
            let key = (h.material, face, offset);
            // Offsets within one step of each other are one plane (rounding near a boundary).
            let same =
                |p: &(u32, u32, i64)| p.0 == key.0 && p.1 == face && (p.2 - offset).abs() <= 1;
            let label = match planes.iter().position(same) {
                Some(i) => i,
                None => {
                    planes.push(key);
                    planes.len() - 1
                }
            };
            out.push(Some(label as u32));
        }
    }
    Ok(out)
}
