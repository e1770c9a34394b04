//! Isolated bright pixels ("fireflies"): the share of the pixels of a mask that are brighter
//! than a multiple of the median of their neighbourhood. A renderer's estimator with a heavy
//! tail (a VPL next to a surface, a compensation ray that finds a small bright region) shows
//! as such pixels where the reference has none.

use crate::error::{Error, Result};
use crate::image::Image;

/// The share of the pixels `p` with `keep[p]` whose luminance (the channels' sum) exceeds
/// `factor` times the median luminance of the `(2·radius + 1)²` pixels around `p` (the image's
/// border pixels repeated outside it; `p` itself counted). `0` for an empty mask.
///
/// ```
/// use radiosity::{Image, glam::Vec3, reference::outliers::isolated_bright_share};
/// let mut im = Image::new(8, 8);
/// im.pixels = vec![Vec3::ONE; 64];
/// im.pixels[27] = Vec3::splat(6.0); // one firefly
/// assert_eq!(isolated_bright_share(&im, &[true; 64], 2, 5.0)?, 1.0 / 64.0);
/// // A bright half-plane is an edge, not a firefly.
/// for p in 0..64 { im.pixels[p] = Vec3::splat(if p % 8 < 4 { 1.0 } else { 10.0 }); }
/// assert_eq!(isolated_bright_share(&im, &[true; 64], 2, 5.0)?, 0.0);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn isolated_bright_share(im: &Image, keep: &[bool], radius: usize, factor: f64) -> Result<f64> {
    let (w, h) = (im.width, im.height);
    if keep.len() != w * h {
        return Err(Error::InvalidSetting {
            name: "mask",
            reason: format!("{} mask entries for a {w}×{h} image", keep.len()),
        });
    }
    if !(factor.is_finite() && factor > 0.0) {
        return Err(Error::InvalidSetting {
            name: "factor",
            reason: format!("{factor} must be a positive number"),
        });
    }
    let lum: Vec<f64> = im
        .pixels
        .iter()
        .map(|p| f64::from(p.element_sum()))
        .collect();
    let r = radius as isize;
    let clampi = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    let mut window = Vec::with_capacity((2 * radius + 1).pow(2));
    let (mut bright, mut count) = (0usize, 0usize);
    for y in 0..h {
        for x in 0..w {
            if !keep[y * w + x] {
                continue;
            }
            count += 1;
            window.clear();
            for dy in -r..=r {
                for dx in -r..=r {
                    let (xx, yy) = (clampi(x as isize + dx, w), clampi(y as isize + dy, h));
                    window.push(lum[yy * w + xx]);
                }
            }
            let mid = window.len() / 2;
            let (_, median, _) = window.select_nth_unstable_by(mid, f64::total_cmp);
            if lum[y * w + x] > factor * *median {
                bright += 1;
            }
        }
    }
    Ok(if count == 0 {
        0.0
    } else {
        bright as f64 / count as f64
    })
}
