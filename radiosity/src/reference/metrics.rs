//! Comparing images: relative RMSE over a mask, with an optional correction for the noise of
//! a Monte Carlo reference, the mask that leaves out the luminaire and the mask of the pixels
//! whose primary hit lies in a region.

use crate::error::{Error, Result};
use crate::image::Image;
use crate::scene::Scene;
use glam::Vec3;

/// Relative RMSE `‖x − r‖₂ / ‖r‖₂` over the pixels where `mask` is true (all pixels for
/// `None`), all three channels.
///
/// ```
/// use radiosity::{Image, reference::metrics::relative_rmse};
/// let mut r = Image::new(2, 1);
/// r.pixels = vec![glam::Vec3::ONE; 2];
/// let mut x = r.clone();
/// x.pixels[0] *= 1.1;
/// x.pixels[1] *= 0.9;
/// assert!((relative_rmse(&x, &r, None).unwrap() - 0.1).abs() < 1e-6);
/// ```
pub fn relative_rmse(x: &Image, r: &Image, mask: Option<&[bool]>) -> Result<f64> {
    let (e, n, _) = sums(x, r, None, mask)?;
    Ok((e / n).sqrt())
}

/// Like [`relative_rmse`], but with the reference's own noise taken out: `E‖x − r̂‖² =
/// ‖x − r‖² + Σ Var(r̂)`, so `ref_variance` (the per-pixel variance of the reference mean)
/// is subtracted from the squared error. Returns `(corrected, raw, reference noise)`, the
/// last being `sqrt(Σ Var) / ‖r̂‖`.
pub fn relative_rmse_debiased(
    x: &Image,
    r: &Image,
    ref_variance: &Image,
    mask: Option<&[bool]>,
) -> Result<(f64, f64, f64)> {
    let (e, n, v) = sums(x, r, Some(ref_variance), mask)?;
    Ok((
        ((e - v) / n).max(0.0).sqrt(),
        (e / n).sqrt(),
        (v / n).sqrt(),
    ))
}

fn sums(
    x: &Image,
    r: &Image,
    var: Option<&Image>,
    mask: Option<&[bool]>,
) -> Result<(f64, f64, f64)> {
    let dims = |i: &Image| (i.width, i.height);
    for other in [Some(r), var].into_iter().flatten() {
        if dims(x) != dims(other) {
            return Err(Error::SizeMismatch {
                a: dims(x),
                b: dims(other),
            });
        }
    }
    if let Some(m) = mask.filter(|m| m.len() != x.pixels.len()) {
        return Err(Error::SizeMismatch {
            a: dims(x),
            b: (m.len(), 1),
        });
    }
    let (mut e, mut n, mut v) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..x.pixels.len() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let d = (x.pixels[i] - r.pixels[i]).as_dvec3();
        e += d.length_squared();
        n += r.pixels[i].as_dvec3().length_squared();
        if let Some(var) = var {
            let s = var.pixels[i].as_dvec3();
            v += s.x + s.y + s.z;
        }
    }
    if n.is_nan() || n <= 0.0 {
        return Err(Error::InvalidSetting {
            name: "reference",
            reason: "the reference is black over the mask".into(),
        });
    }
    Ok((e, n, v))
}

/// The comparison mask: true for pixels whose footprint shows no front face of a luminaire,
/// then shrunk by `border` pixels around the luminaire (the pixels next to it mix in its very
/// bright edge and are dominated by sub-pixel placement, not by light transport).
///
/// The footprint is probed on an 8×8 grid of sub-pixel positions.
pub fn luminaire_mask(
    scene: &Scene,
    width: usize,
    height: usize,
    border: usize,
) -> Result<Vec<bool>> {
    let frame = scene.camera().frame(width, height)?;
    let mut lum = vec![false; width * height];
    for y in 0..height {
        for x in 0..width {
            'probe: for j in 0..8 {
                for i in 0..8 {
                    let ray = frame.ray(
                        x as f32 + (i as f32 + 0.5) / 8.0,
                        y as f32 + (j as f32 + 0.5) / 8.0,
                    );
                    let seen = scene.intersect(&ray, f32::INFINITY);
                    if seen
                        .is_some_and(|h| h.front_face && scene.material(h.material).is_emissive())
                    {
                        lum[y * width + x] = true;
                        break 'probe;
                    }
                }
            }
        }
    }
    let b = border as isize;
    let mut keep = vec![true; width * height];
    for y in 0..height as isize {
        for x in 0..width as isize {
            if !lum[(y as usize) * width + x as usize] {
                continue;
            }
            for dy in -b..=b {
                for dx in -b..=b {
                    let (xx, yy) = (x + dx, y + dy);
                    if xx >= 0 && yy >= 0 && (xx as usize) < width && (yy as usize) < height {
                        keep[yy as usize * width + xx as usize] = false;
                    }
                }
            }
        }
    }
    Ok(keep)
}

/// The mask of the pixels whose primary hit, through the pixel's centre, satisfies `keep`
/// (a pixel whose ray hits nothing is false): a region of the scene as the camera sees it,
/// for example one room of several.
///
/// ```
/// use radiosity::reference::metrics::primary_hit_mask;
/// let scene = radiosity::cornell_box()?;
/// let b = scene.bounds();
/// let mid = 0.5 * (b.min.x + b.max.x);
/// // Each half of the box is seen by some pixels, and no pixel sees both.
/// let left = primary_hit_mask(&scene, 8, 8, |p| p.x < mid)?;
/// let right = primary_hit_mask(&scene, 8, 8, |p| p.x >= mid)?;
/// assert!(left.iter().zip(&right).all(|(a, b)| !(*a && *b)));
/// assert!(left.iter().any(|&m| m) && right.iter().any(|&m| m));
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn primary_hit_mask(
    scene: &Scene,
    width: usize,
    height: usize,
    keep: impl Fn(Vec3) -> bool,
) -> Result<Vec<bool>> {
    let frame = scene.camera().frame(width, height)?;
    let mut mask = Vec::with_capacity(width * height);
    for y in 0..height {
        for x in 0..width {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            let hit = scene.intersect(&ray, f32::INFINITY);
            mask.push(hit.is_some_and(|h| keep(h.position)));
        }
    }
    Ok(mask)
}

/// The fraction of the pixels in `mask` with a nonzero reference whose relative error
/// `‖x − r‖ / ‖r‖` (RGB norm, the per-pixel term of the relative RMSE) exceeds `threshold`,
/// and how many pixels were counted. Lightcuts bound each cluster's error by ε of the pixel
/// estimate (Walter et al. 2005), so with `threshold` = ε this says how often the cut's
/// summed errors leave a whole pixel off by more than its clusters were allowed.
///
/// ```
/// use radiosity::{Image, glam::Vec3, reference::metrics::fraction_over};
/// let r = Image { width: 2, height: 1, pixels: vec![Vec3::ONE; 2] };
/// let x = Image { width: 2, height: 1, pixels: vec![Vec3::ONE, Vec3::splat(1.1)] };
/// assert_eq!(fraction_over(&x, &r, &[true, true], 0.05)?, (0.5, 2));
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn fraction_over(x: &Image, r: &Image, mask: &[bool], threshold: f64) -> Result<(f64, usize)> {
    if (x.width, x.height) != (r.width, r.height) || mask.len() != r.pixels.len() {
        return Err(Error::SizeMismatch {
            a: (x.width, x.height),
            b: (r.width, r.height),
        });
    }
    let (mut over, mut counted) = (0usize, 0usize);
    for ((a, b), _) in x
        .pixels
        .iter()
        .zip(&r.pixels)
        .zip(mask)
        .filter(|(_, m)| **m)
    {
        let norm = f64::from(b.length());
        if norm > 0.0 {
            counted += 1;
            over += usize::from(f64::from((*a - *b).length()) > threshold * norm);
        }
    }
    Ok((over as f64 / counted.max(1) as f64, counted))
}

/// An image against a reference (and its variance image, if known) outside the luminaire
/// and its one-pixel border: what `ir render --compare` records. Fields serialise in
/// alphabetical order.
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Which pixels were compared.
    pub mask: &'static str,
    /// How many.
    pub pixels_compared: usize,
    /// The pixels whose relative error exceeds a threshold ([`fraction_over`]).
    pub pixels_over_threshold: OverThreshold,
    /// The reference's own relative noise, with a variance image.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_noise: Option<f64>,
    /// The relative RMSE with the reference's noise subtracted, with a variance image.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_rmse_noise_corrected: Option<f64>,
    /// The relative RMSE as measured.
    pub relative_rmse_raw: f64,
}

/// The `pixels_over_threshold` part of a [`Comparison`].
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct OverThreshold {
    /// What the error of a pixel is.
    pub error: &'static str,
    /// The share of the counted pixels over the threshold.
    pub fraction: f64,
    /// Pixels counted (those with a nonzero reference).
    pub pixels: usize,
    /// The relative error threshold.
    pub threshold: f64,
}

/// Compares `im` with the reference `r` (and its variance image `var`) outside the
/// luminaire and its one-pixel border, counting the pixels off by more than `threshold`.
///
/// ```
/// use radiosity::{Image, cornell_box, glam::Vec3, reference::metrics::compare};
/// let scene = cornell_box()?;
/// let r = Image { width: 4, height: 4, pixels: vec![Vec3::ONE; 16] };
/// let c = compare(&scene, &r, &r, None, 0.02)?;
/// assert_eq!((c.relative_rmse_raw, c.pixels_over_threshold.fraction), (0.0, 0.0));
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn compare(
    scene: &Scene,
    im: &Image,
    r: &Image,
    var: Option<&Image>,
    threshold: f64,
) -> Result<Comparison> {
    let mask = luminaire_mask(scene, im.width, im.height, 1)?;
    let raw = relative_rmse(im, r, Some(&mask))?;
    let (fraction, counted) = fraction_over(im, r, &mask, threshold)?;
    let (corrected, noise) = match var {
        Some(var) => {
            let (c, _, n) = relative_rmse_debiased(im, r, var, Some(&mask))?;
            (Some(c), Some(n))
        }
        None => (None, None),
    };
    Ok(Comparison {
        mask: "outside the luminaire and its one-pixel border",
        pixels_compared: mask.iter().filter(|&&m| m).count(),
        pixels_over_threshold: OverThreshold {
            error: "‖x − r‖ / ‖r‖ per pixel (RGB), pixels with r > 0",
            fraction,
            pixels: counted,
            threshold,
        },
        reference_noise: noise,
        relative_rmse_noise_corrected: corrected,
        relative_rmse_raw: raw,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn fraction_over_counts_the_pixels_past_the_threshold() {
        // Ten pixels: reference 1 (one of them 0, not counted; one masked out); errors of
        // 0 %, 1 %, …, 7 % on the eight counted ones: with a 2.5 % threshold, 5 of 8 are over.
        let r = Image {
            width: 5,
            height: 2,
            pixels: (0..10)
                .map(|i| if i == 9 { Vec3::ZERO } else { Vec3::ONE })
                .collect(),
        };
        let mut x = r.clone();
        for (i, p) in x.pixels.iter_mut().enumerate().take(8) {
            *p *= 1.0 + 0.01 * i as f32;
        }
        x.pixels[8] *= 3.0; // masked out
        let mask: Vec<bool> = (0..10).map(|i| i != 8).collect();
        let (f, n) = fraction_over(&x, &r, &mask, 0.025).unwrap();
        assert_eq!(n, 8);
        assert!((f - 5.0 / 8.0).abs() < 1e-12, "{f}");
        assert_eq!(fraction_over(&r, &r, &mask, 0.0).unwrap(), (0.0, 8));
        assert!(fraction_over(&x, &r, &mask[..3], 0.02).is_err());
    }
}
