//! The cached path-traced references of studies 3 and 4: computed once, read by every run
//! (and every part of a sharded run) after that.

use crate::error::{Error, Result};
use crate::reference::{ReferenceImage, ReferenceSettings, path_trace};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// The converged reference of the Cornell box: loaded from `cache`
/// (`reference_cornell_WxH_Sspp_seedK.exr` and its `_var.exr` variance) if present, else
/// path-traced and, with a cache directory, saved there. The cache is keyed by the settings
/// only: delete it after changing the scene or the path tracer.
pub fn reference(
    scene: &Scene,
    width: usize,
    height: usize,
    spp: u32,
    seed: u64,
    cache: Option<&Path>,
) -> Result<ReferenceImage> {
    if let Some(dir) = cache
        && let Some(r) = cached_reference(width, height, spp, seed, dir)?
    {
        return Ok(r);
    }
    let paths = cache.map(|d| reference_paths(width, height, spp, seed, d));
    let r = path_trace(
        scene,
        &ReferenceSettings {
            width,
            height,
            spp,
            seed,
            ..ReferenceSettings::default()
        },
        &|_| {},
    )?;
    if let Some((m, v)) = &paths {
        for (path, im) in [(m, &r.mean), (v, &r.variance)] {
            let mut bytes = Vec::new();
            crate::io::write_exr(im, &mut bytes)?;
            // Beside the target, then renamed: an interrupted run never leaves a truncated
            // cache entry that a later run would trust.
            let tmp = path.with_extension(format!("exr.tmp{}", std::process::id()));
            let io = |e| Error::Io {
                path: path.clone(),
                source: e,
            };
            std::fs::write(&tmp, bytes).map_err(io)?;
            std::fs::rename(&tmp, path).map_err(io)?;
        }
    }
    Ok(r)
}

/// The cache files of a reference: the mean and its variance.
fn reference_paths(
    width: usize,
    height: usize,
    spp: u32,
    seed: u64,
    dir: &Path,
) -> (PathBuf, PathBuf) {
    let stem = format!("reference_cornell_{width}x{height}_{spp}spp_seed{seed}");
    (
        dir.join(format!("{stem}.exr")),
        dir.join(format!("{stem}_var.exr")),
    )
}

/// The reference [`reference()`] caches in `dir`, if it is there at the right size; `None`
/// if it is not (nothing is computed).
pub fn cached_reference(
    width: usize,
    height: usize,
    spp: u32,
    seed: u64,
    dir: &Path,
) -> Result<Option<ReferenceImage>> {
    let (m, v) = reference_paths(width, height, spp, seed, dir);
    if !(m.is_file() && v.is_file()) {
        return Ok(None);
    }
    let mean = crate::io::read_image(&m)?;
    let variance = crate::io::read_image(&v)?;
    if (mean.width, mean.height) == (width, height)
        && (variance.width, variance.height) == (width, height)
    {
        return Ok(Some(ReferenceImage {
            mean,
            variance,
            spp,
        }));
    }
    Ok(None)
}

/// The study's reference: from `cache` if there, else path-traced (and cached) when
/// `compute` is set, else an error naming the missing file: a part of a sharded study only
/// reads the reference, which one run computes beforehand.
pub(super) fn study_reference(
    scene: &Scene,
    (width, height, spp, seed): (usize, usize, u32, u64),
    cache: Option<&Path>,
    compute: bool,
) -> Result<ReferenceImage> {
    if compute {
        return reference(scene, width, height, spp, seed, cache);
    }
    let dir = cache.ok_or_else(|| Error::InvalidSetting {
        name: "reference-cache",
        reason: "a part that does not compute the reference needs a cache directory".into(),
    })?;
    cached_reference(width, height, spp, seed, dir)?.ok_or_else(|| Error::Io {
        path: reference_paths(width, height, spp, seed, dir).0,
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "no cached reference (compute it once before the parts run)",
        ),
    })
}
