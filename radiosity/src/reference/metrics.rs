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
