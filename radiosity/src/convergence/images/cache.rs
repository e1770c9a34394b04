//! The cached path-traced references of studies 3 and 4: computed once, read by every run
//! (and every part of a sharded run) after that.

use crate::error::{Error, Result};
use crate::reference::{ReferenceImage, ReferenceSettings, path_trace};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// What a cached reference is filed under: the scene's name and the path tracer's settings.
/// Two scenes' references never share a file, whatever their sizes and seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReferenceKey<'a> {
    /// The scene's name (`cornell`, `two-rooms`): letters, digits, `-` and `_` only, since it
    /// becomes part of a file name.
    pub scene: &'a str,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of the path tracer.
    pub seed: u64,
}

impl ReferenceKey<'_> {
    /// Checks that the scene's name can be part of a file name (and names no other directory).
    fn check(&self) -> Result<()> {
        let ok = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
        if self.scene.is_empty() || !self.scene.chars().all(ok) {
            return Err(Error::InvalidSetting {
                name: "scene",
                reason: format!(
                    "'{}' cannot name a cached reference (letters, digits, '-' and '_' only)",
                    self.scene
                ),
            });
        }
        Ok(())
    }

    /// The cache files: the mean and its variance.
    fn paths(&self, dir: &Path) -> (PathBuf, PathBuf) {
        let ReferenceKey {
            scene,
            width,
            height,
            spp,
            seed,
        } = self;
        let stem = format!("reference_{scene}_{width}x{height}_{spp}spp_seed{seed}");
        (
            dir.join(format!("{stem}.exr")),
            dir.join(format!("{stem}_var.exr")),
        )
    }
}

/// The converged reference of `scene`: loaded from `cache`
/// (`reference_SCENE_WxH_Sspp_seedK.exr` and its `_var.exr` variance) if present, else
/// path-traced and, with a cache directory, saved there. The cache is keyed by the scene's
/// name and the settings only: delete it after changing the scene or the path tracer.
///
/// ```
/// use radiosity::convergence::images::{ReferenceKey, reference};
/// let scene = radiosity::cornell_box()?;
/// let key = ReferenceKey { scene: "cornell", width: 4, height: 4, spp: 8, seed: 1 };
/// let r = reference(&scene, &key, None)?;
/// assert_eq!((r.mean.width, r.spp), (4, 8));
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn reference(
    scene: &Scene,
    key: &ReferenceKey,
    cache: Option<&Path>,
) -> Result<ReferenceImage> {
    key.check()?;
    if let Some(dir) = cache
        && let Some(r) = cached_reference(key, dir)?
    {
        return Ok(r);
    }
    let r = path_trace(
        scene,
        &ReferenceSettings {
            width: key.width,
            height: key.height,
            spp: key.spp,
            seed: key.seed,
            ..ReferenceSettings::default()
        },
        &|_| {},
    )?;
    if let Some((m, v)) = cache.map(|d| key.paths(d)) {
        for (path, im) in [(&m, &r.mean), (&v, &r.variance)] {
            let mut bytes = Vec::new();
            crate::output::write_exr(im, &mut bytes)?;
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

/// The reference [`reference()`] caches in `dir` under `key`, if it is there at the right
/// size; `None` if it is not (nothing is computed).
pub fn cached_reference(key: &ReferenceKey, dir: &Path) -> Result<Option<ReferenceImage>> {
    key.check()?;
    let (m, v) = key.paths(dir);
    if !(m.is_file() && v.is_file()) {
        return Ok(None);
    }
    let mean = crate::output::read_image(&m)?;
    let variance = crate::output::read_image(&v)?;
    let size = (key.width, key.height);
    if (mean.width, mean.height) == size && (variance.width, variance.height) == size {
        return Ok(Some(ReferenceImage {
            mean,
            variance,
            spp: key.spp,
        }));
    }
    Ok(None)
}

/// The study's reference: from `cache` if there, else path-traced (and cached) when
/// `compute` is set, else an error naming the missing file: a part of a sharded study only
/// reads the reference, which one run computes beforehand.
pub(super) fn study_reference(
    scene: &Scene,
    key: &ReferenceKey,
    cache: Option<&Path>,
    compute: bool,
) -> Result<ReferenceImage> {
    if compute {
        return reference(scene, key, cache);
    }
    let dir = cache.ok_or_else(|| Error::InvalidSetting {
        name: "reference-cache",
        reason: "a part that does not compute the reference needs a cache directory".into(),
    })?;
    cached_reference(key, dir)?.ok_or_else(|| Error::Io {
        path: key.paths(dir).0,
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "no cached reference (compute it once before the parts run)",
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_is_part_of_the_file_name_and_must_be_one() {
        let key = |scene| ReferenceKey {
            scene,
            width: 8,
            height: 8,
            spp: 16,
            seed: 3,
        };
        let dir = Path::new("refs");
        let (a, _) = key("cornell").paths(dir);
        let (b, _) = key("two-rooms").paths(dir);
        assert_eq!(a, dir.join("reference_cornell_8x8_16spp_seed3.exr"));
        assert_eq!(b, dir.join("reference_two-rooms_8x8_16spp_seed3.exr"));
        for bad in ["", "../x", "a b", "a/b"] {
            assert!(key(bad).check().is_err(), "{bad:?}");
        }
    }
}
