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
    let r = match radiosity::io::read_linear_image(p) {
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
        Some(radiosity::io::read_linear_image(&vp)?)
    } else {
        None
    };
    Ok((r, var))
}

pub(super) fn compare(scene: &Scene, im: &Image, r: &Image, var: Option<&Image>) -> Result<Value> {
    let mask = radiosity::metrics::luminaire_mask(scene, im.width, im.height, 1)?;
    let raw = radiosity::metrics::relative_rmse(im, r, Some(&mask))?;
    let mut v = json!({ "relative_rmse_raw": raw, "mask": "outside the luminaire and its one-pixel border",
        "pixels_compared": mask.iter().filter(|&&m| m).count() });
    if let Some(var) = var {
        let (corr, _, noise) = radiosity::metrics::relative_rmse_debiased(im, r, var, Some(&mask))?;
        v["relative_rmse_noise_corrected"] = json!(corr);
        v["reference_noise"] = json!(noise);
    }
    Ok(v)
}
