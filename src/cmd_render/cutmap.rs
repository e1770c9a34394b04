//! `ir render --cut-map FILE.png`: a false-colour image of each pixel's mean lightcut size
//! (Walter et al. 2005 show such images to explain where a cut spends its clusters), and the
//! same numbers, linear, in FILE.exr beside it.

use crate::output::OutputSet;
use anyhow::{Result, bail};
use radiosity::Image;
use radiosity::glam::Vec3;
use serde::Serialize;
use std::path::Path;

/// Viridis (van der Walt and Smith 2015, matplotlib's default colormap) at t = 0, 0.1, …, 1:
/// perceptually uniform and ordered in lightness, so a brighter pixel means a larger cut
/// in grey print and to colour-blind readers too.
const VIRIDIS: [[u8; 3]; 11] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x24, 0x75],
    [0x41, 0x44, 0x87],
    [0x35, 0x5f, 0x8d],
    [0x2a, 0x78, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x22, 0xa8, 0x84],
    [0x44, 0xbf, 0x70],
    [0x7a, 0xd1, 0x51],
    [0xbd, 0xdf, 0x26],
    [0xfd, 0xe7, 0x25],
];

/// The viridis colour at `t ∈ [0, 1]` (clamped; NaN is 0), linear between control points in
/// the encoded sRGB values, as matplotlib's listed colormap interpolates.
pub(super) fn viridis(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f32;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f32;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|c| (f32::from(a[c]) * (1.0 - f) + f32::from(b[c]) * f + 0.5) as u8)
}

/// Where a mean cut size `v` lies on the log scale from 1 to `max`: cut sizes span three
/// decades (a lit wall's handful of clusters against a penumbra's hundreds), which a linear
/// scale would flatten into the bottom colour. Values below 1 (passes that shaded nothing)
/// sit at the bottom.
fn log_position(v: f32, max: f32) -> f32 {
    if max <= 1.0 {
        return 0.0;
    }
    v.max(1.0).ln() / max.ln()
}

/// The `lightcuts.cut_map` part of the record: where the map went and its colour scale.
#[derive(Serialize)]
pub(super) struct CutMapRecord {
    file: String,
    values_exr: String,
    values: &'static str,
    colormap: &'static str,
    min: f32,
    max: f32,
    scale: &'static str,
}

/// Refuses `--cut-map` where no whole-image tree gather runs, a file that is not a PNG, and
/// one whose PNG or EXR would be the render's own (`output`, whose PNG and EXR share a stem).
pub(super) fn check(path: Option<&Path>, output: &Path, tree: bool, partial: bool) -> Result<()> {
    let Some(p) = path else { return Ok(()) };
    if !tree {
        bail!("--cut-map needs --gather lightcuts or stochastic (brute force takes no cuts)");
    }
    if partial {
        bail!("--cut-map needs a whole render, not a --vpl-range or --shard part");
    }
    let png = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        bail!("--cut-map '{}': must name a .png file", p.display());
    }
    if p.with_extension("") == output.with_extension("") {
        bail!(
            "--cut-map '{}' would overwrite the render's own images: give it another name",
            p.display()
        );
    }
    Ok(())
}

/// The two files of `--cut-map FILE.png`: the map, and the values beside it as FILE.exr.
pub(super) struct Files<'a> {
    pub(super) png: &'a Path,
    pub(super) exr: std::path::PathBuf,
}

impl<'a> Files<'a> {
    pub(super) fn new(png: &'a Path) -> Self {
        Self {
            png,
            exr: png.with_extension("exr"),
        }
    }
}

/// Stages in `set` the cut map of a tree gather's per-pixel mean cut sizes `sizes` (`None`:
/// the gatherer `gatherer` recorded none): the PNG (viridis on a log scale from 1 to the
/// largest per-pixel mean) and the means as EXR (the value in all three channels: the
/// `image` crate's EXR encoder writes RGB or RGBA only).
pub(super) fn stage(
    set: &mut OutputSet,
    files: &Files,
    sizes: Option<&[f32]>,
    gatherer: &str,
    width: usize,
    height: usize,
) -> Result<CutMapRecord> {
    let Some(sizes) = sizes else {
        bail!("--cut-map: the {gatherer} gatherer records no cut sizes");
    };
    if sizes.len() != width * height {
        bail!(
            "--cut-map: {} cut sizes for a {width}×{height} render",
            sizes.len()
        );
    }
    let max = sizes.iter().copied().fold(1.0f32, f32::max);
    let rgb: Vec<u8> = sizes
        .iter()
        .flat_map(|&v| viridis(log_position(v, max)))
        .collect();
    let (path, exr) = (files.png, &files.exr);
    set.add(path, |w| {
        Ok(radiosity::output::write_rgb8_png(width, height, &rgb, w)?)
    })?;
    let values = Image {
        width,
        height,
        pixels: sizes.iter().map(|&v| Vec3::splat(v)).collect(),
    };
    set.add(exr, |w| Ok(radiosity::output::write_exr(&values, w)?))?;
    Ok(CutMapRecord {
        file: path.display().to_string(),
        values_exr: exr.display().to_string(),
        values: "mean cut size per pixel: the sum of its cuts' sizes over the passes / passes",
        colormap: "viridis",
        min: 1.0,
        max,
        scale: "log",
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_the_bottom_to_the_top_colour() {
        assert_eq!(viridis(0.0), VIRIDIS[0]);
        assert_eq!(viridis(1.0), VIRIDIS[10]);
        assert_eq!(viridis(0.5), VIRIDIS[5]);
        assert_eq!(viridis(f32::NAN), VIRIDIS[0]);
        assert_eq!(log_position(0.0, 100.0), 0.0);
        assert!((log_position(10.0, 100.0) - 0.5).abs() < 1e-6);
        assert_eq!(log_position(100.0, 100.0), 1.0);
        assert_eq!(log_position(1.0, 1.0), 0.0);
    }
}
