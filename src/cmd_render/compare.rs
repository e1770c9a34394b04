//! `ir render --compare`: the render against a reference image (and its variance image, if
//! one lies beside it), outside the luminaire.

use anyhow::{Context, Result, bail};
use radiosity::{Image, Scene};
use serde_json::Value;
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
/// image) outside the luminaire ([`radiosity::reference::metrics::compare`]).
pub(super) fn compare(
    scene: &Scene,
    im: &Image,
    r: &Image,
    var: Option<&Image>,
    threshold: f64,
) -> Result<Value> {
    let c = radiosity::reference::metrics::compare(scene, im, r, var, threshold)?;
    Ok(serde_json::to_value(c)?)
}
