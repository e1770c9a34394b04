//! `ir render --compare`: the render against a reference image (and its variance image, if
//! one lies beside it), outside the luminaire.

use anyhow::{Context, Result, bail};
use radiosity::{Image, Scene};
use serde_json::{Value, json};
use std::path::Path;

pub(super) type RefPair = (Image, Option<Image>);

/// Reads the reference `p` (and its variance image beside it), which must hold linear
/// radiance of the render's size. A tone-mapped PNG is refused: comparing display values
/// with radiance reports an error of tens of percent for the same image.
pub(super) fn load_reference(p: &Path, width: usize, height: usize) -> Result<RefPair> {
    let r = match radiosity::output::read_linear_image(p) {
        Err(radiosity::Error::NotLinear { bits, .. }) => bail!(
            "reference '{}' holds {bits}-bit tone-mapped display values, not linear radiance: \
             pass the .exr that ir render or ir reference wrote beside it",
            p.display()
        ),
        r => r.with_context(|| format!("cannot read reference '{}'", p.display()))?,
    };
    if (r.width, r.height) != (width, height) {
        bail!(
            "reference '{}' is {}×{}, the render {width}×{height}",
            p.display(),
            r.width,
            r.height
        );
    }
    let vp = p.with_extension("var.exr");
    let var = if vp.is_file() {
        Some(radiosity::output::read_linear_image(&vp)?)
    } else {
        None
    };
    Ok((r, var))
}

/// The `compare` object of the record: `im` against the reference `r` (and its variance
/// image) outside the luminaire, and the fraction of those pixels whose relative error
/// exceeds `threshold` ([`fraction_over`]).
pub(super) fn compare(
    scene: &Scene,
    im: &Image,
    r: &Image,
    var: Option<&Image>,
    threshold: f64,
) -> Result<Value> {
    let mask = radiosity::reference::metrics::luminaire_mask(scene, im.width, im.height, 1)?;
    let raw = radiosity::reference::metrics::relative_rmse(im, r, Some(&mask))?;
    let (fraction, counted) = fraction_over(im, r, &mask, threshold)?;
    let mut v = json!({ "relative_rmse_raw": raw, "mask": "outside the luminaire and its one-pixel border",
        "pixels_compared": mask.iter().filter(|&&m| m).count(),
        "pixels_over_threshold": { "threshold": threshold, "fraction": fraction,
            "pixels": counted, "error": "‖x − r‖ / ‖r‖ per pixel (RGB), pixels with r > 0" } });
    if let Some(var) = var {
        let (corr, _, noise) =
            radiosity::reference::metrics::relative_rmse_debiased(im, r, var, Some(&mask))?;
        v["relative_rmse_noise_corrected"] = json!(corr);
        v["reference_noise"] = json!(noise);
    }
    Ok(v)
}

/// The fraction of the pixels in `mask` with a nonzero reference whose relative error
/// `‖x − r‖ / ‖r‖` (RGB norm, the per-pixel term of the relative RMSE) exceeds `threshold`,
/// and how many pixels were counted. Lightcuts bound each cluster's error by ε of the pixel
/// estimate (Walter et al. 2005), so with `threshold` = ε this says how often the cut's
/// summed errors leave a whole pixel off by more than its clusters were allowed.
pub(super) fn fraction_over(
    x: &Image,
    r: &Image,
    mask: &[bool],
    threshold: f64,
) -> Result<(f64, usize)> {
    if (x.width, x.height) != (r.width, r.height) || mask.len() != r.pixels.len() {
        bail!(
            "cannot compare a {}×{} image with a {}×{} reference ({} mask pixels)",
            x.width,
            x.height,
            r.width,
            r.height,
            mask.len()
        );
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

#[cfg(test)]
mod tests {
    use super::*;
    use radiosity::glam::Vec3;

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
