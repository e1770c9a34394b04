//! The hemicube face size of a gather, chosen per scene by a pilot against ray-traced
//! visibility.
//!
//! The shadow maps' error is a visibility error concentrated where an occluder is close to
//! its receivers: the bands of a texel's width around contact edges, and light let through a
//! single sheet seen at a grazing angle. Its size depends on the scene far more than on the
//! image (a thin sheet between a lit and an unlit room needs four times the texels that the
//! Cornell box's thick blocks need for the same error), so no fixed face suits both; and it
//! falls as the inverse of the face side (measured: 8.4, 4.1 and 2.1 % for faces of 128²,
//! 256² and 512² texels on the two-room scene, 1.5, 0.78 and 0.46 % on the Cornell box).
//!
//! So the pilot measures it: a small image of the same view, with a few hundred of the
//! gather's own VPLs, is gathered on the GPU with [`PILOT_FACE`]² faces and on the CPU with
//! shadow rays, and the face is scaled by the ratio of the measured relative RMSE of the VPL
//! light to [`TARGET_RMSE`] — the inverse law — within [`MIN_FACE`] and the device's
//! bound. The pilot costs a 32-pixel-wide image of 256 VPLs on each side.
//!
//! ```
//! use radiosity::gpu::face::{self, face_for_pilot};
//! // The pilot's own face meets the target exactly when its error is the target.
//! assert_eq!(face_for_pilot(face::TARGET_RMSE, face::MAX_FACE), face::PILOT_FACE);
//! assert!(face::MIN_FACE <= face::MAX_FACE_SOFTWARE && face::MAX_FACE_SOFTWARE <= face::MAX_FACE);
//! ```

use super::{GpuDevice, GpuSettings};
use crate::error::Result;
use crate::gather::{self, AntiAliasing, GatherSettings, GeneralGather, PassSlicing, ShadeOptions};
use crate::scene::Scene;
use crate::vpl::VplSet;

/// Face side of the pilot gather, in texels.
pub const PILOT_FACE: u32 = 128;
/// Relative RMSE of the VPL light against ray-traced visibility that the chosen face aims
/// at (measured by the pilot, scaled by the inverse law).
pub const TARGET_RMSE: f64 = 0.01;
/// The smallest face chosen.
pub const MIN_FACE: u32 = 128;
/// The largest face chosen on a software rasteriser (lavapipe), where the shadow maps'
/// cost grows as the face's area on the CPU's cores; elsewhere [`MAX_FACE`].
pub const MAX_FACE_SOFTWARE: u32 = 512;
/// The largest face chosen on a GPU.
pub const MAX_FACE: u32 = 1024;
/// The most bytes of one shadow atlas of a chosen face: the VPLs per atlas are lowered to
/// keep it (a 1024² face holds 21 hemicubes in it).
pub const ATLAS_BYTES: u64 = 256 << 20;
/// Side of the pilot image (its longer side, in pixels).
const PILOT_SIDE: usize = 32;
/// The most VPLs the pilot gathers.
const PILOT_VPLS: usize = 256;
/// Chosen faces are multiples of this (aligned atlas rectangles).
const FACE_STEP: u32 = 32;

/// The hemicube face a gather ran with, and how it was chosen.
///
/// ```no_run
/// use radiosity::gpu::{GpuDevice, GpuSettings};
/// use radiosity::{RenderConfig, cornell_box};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig::default();
/// cfg.gather.compensate = false;
/// let vpls = radiosity::walk(&scene, &cfg)?;
/// let mut gpu = GpuDevice::new()?;
/// gpu.gather(&scene, &vpls, &cfg.gather, &GpuSettings::default())?;
/// let choice = gpu.last_face().expect("a gather ran");
/// assert!(choice.pilot_rmse.is_some()); // no face given: the pilot chose it
/// println!("{}² faces, {} VPLs per atlas", choice.face, choice.vpls_per_group);
/// # Ok::<(), radiosity::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceChoice {
    /// Side of a hemicube's front face, in texels.
    pub face: u32,
    /// VPLs whose hemicubes share one atlas.
    pub vpls_per_group: u32,
    /// The pilot's relative RMSE of the VPL light at [`PILOT_FACE`]² faces, when the face
    /// was chosen by the pilot (`None`: given in [`GpuSettings::shadow_size`]).
    pub pilot_rmse: Option<f64>,
}

/// The face for a measured pilot error `rmse` at [`PILOT_FACE`], within
/// `[MIN_FACE, max_face]`, rounded up to a multiple of 32 texels.
///
/// ```
/// use radiosity::gpu::face::face_for_pilot;
/// // Twice the target at the pilot's face: twice the face.
/// assert_eq!(face_for_pilot(0.02, 512), 256);
/// // No measurable error: the smallest face; far too much: the bound.
/// assert_eq!(face_for_pilot(0.0, 512), 128);
/// assert_eq!(face_for_pilot(0.5, 512), 512);
/// ```
pub fn face_for_pilot(rmse: f64, max_face: u32) -> u32 {
    let want = f64::from(PILOT_FACE) * rmse / TARGET_RMSE;
    let max_face = max_face.max(MIN_FACE);
    if !want.is_finite() || want <= f64::from(MIN_FACE) {
        return MIN_FACE.min(max_face);
    }
    let stepped = (want / f64::from(FACE_STEP)).ceil() * f64::from(FACE_STEP);
    (stepped.min(f64::from(max_face)) as u32).max(MIN_FACE) & !1
}

/// The largest face `max_texture` and the device type allow (even, three faces wide).
pub(super) fn max_face(max_texture: u32, software: bool) -> u32 {
    let cap = if software {
        MAX_FACE_SOFTWARE
    } else {
        MAX_FACE
    };
    cap.min(max_texture / 3) & !1
}

/// VPLs per atlas for `face`: `per_group` at most, within [`ATLAS_BYTES`] (`Depth32Float`,
/// three faces' area per hemicube).
pub(super) fn group_for(face: u32, per_group: u32) -> u32 {
    let per_hemicube = 12 * u64::from(face) * u64::from(face);
    let fits = (ATLAS_BYTES / per_hemicube.max(1)).max(1);
    per_group.min(fits.min(u64::from(u32::MAX)) as u32).max(1)
}

/// The pilot image's size: the render's aspect, the longer side [`PILOT_SIDE`] pixels.
fn pilot_size(width: usize, height: usize) -> (usize, usize) {
    let scale = |a: usize, b: usize| (PILOT_SIDE * a).div_ceil(b.max(1)).clamp(1, PILOT_SIDE);
    if width >= height {
        (PILOT_SIDE.min(width), scale(height, width).min(height))
    } else {
        (scale(width, height).min(width), PILOT_SIDE.min(height))
    }
}

/// Chooses the face of a gather of `vpls` with settings `s`: the one in `g`, or the
/// pilot's (see the module's documentation), which depends on the VPL set and not on the
/// range gathered.
pub(super) fn choose(
    gpu: &mut GpuDevice,
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    g: &GpuSettings,
) -> Result<FaceChoice> {
    if let Some(face) = g.shadow_size {
        return Ok(FaceChoice {
            face,
            vpls_per_group: g.vpls_per_group,
            pilot_rmse: None,
        });
    }
    let (width, height) = pilot_size(s.width, s.height);
    let pilot = GatherSettings {
        width,
        height,
        passes: 1,
        interleave: 1,
        compensate: false,
        aa: AntiAliasing::None,
        // The walk's first VPLs whatever the range, so that every part of a split render
        // chooses the same face and the parts merge into the whole render.
        vpl_range: Some(0..PILOT_VPLS.min(vpls.vpls.len())),
        ..s.clone()
    };
    let at_pilot = GpuSettings {
        shadow_size: Some(PILOT_FACE),
        ..g.clone()
    };
    let slicing = PassSlicing::new(vpls, 1)?;
    let shadow_mapped = gpu.gather_first_hits(scene, vpls, &pilot, &at_pilot, &slicing)?;
    // The same first hits on the CPU: without specular chains, a mirror or glass first hit
    // adds nothing there either.
    let mut cpu = GeneralGather {
        options: ShadeOptions {
            specular_chains: false,
            interleave: false,
        },
    };
    let traced = if scene.has_specular() {
        gather::run(&mut cpu, scene, vpls, &pilot, &|_| {})?
    } else {
        gather::cpu(scene, vpls, &pilot, &|_| {})?
    };
    let rmse = relative_rmse(&shadow_mapped.vpl_sum, &traced.vpl_sum);
    let face = face_for_pilot(rmse, max_face(gpu.max_texture(), gpu.is_software()));
    Ok(FaceChoice {
        face,
        vpls_per_group: group_for(face, g.vpls_per_group),
        pilot_rmse: Some(rmse),
    })
}

/// `sqrt(Σ|a − b|² / Σ|b|²)` over the pixels; 0 where `b` has no light.
fn relative_rmse(a: &[glam::DVec3], b: &[glam::DVec3]) -> f64 {
    let d2: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).length_squared())
        .sum();
    let r2: f64 = b.iter().map(|y| y.length_squared()).sum();
    if r2 > 0.0 { (d2 / r2).sqrt() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_face_scales_with_the_pilot_error_within_its_bounds() {
        assert_eq!(face_for_pilot(TARGET_RMSE, 1024), PILOT_FACE);
        assert_eq!(face_for_pilot(4.0 * TARGET_RMSE, 1024), 4 * PILOT_FACE);
        // 1.1 × 128 = 140.8, up to the next 32.
        assert_eq!(face_for_pilot(1.1 * TARGET_RMSE, 1024), 160);
        assert_eq!(face_for_pilot(f64::NAN, 1024), MIN_FACE);
        assert_eq!(face_for_pilot(1.0, 100), MIN_FACE);
        assert_eq!(max_face(16384, true), 512);
        assert_eq!(max_face(16384, false), 1024);
        assert_eq!(max_face(1000, false), 332);
    }

    #[test]
    fn the_atlas_stays_within_its_bytes() {
        assert_eq!(group_for(256, 64), 64);
        assert_eq!(group_for(1024, 64), 21);
        let bytes = |face: u64, group: u64| 12 * face * face * group;
        assert!(bytes(1024, 21) <= ATLAS_BYTES && bytes(1024, 22) > ATLAS_BYTES);
        assert_eq!(group_for(1 << 14, 64), 1);
    }

    #[test]
    fn the_pilot_keeps_the_aspect() {
        assert_eq!(pilot_size(256, 256), (32, 32));
        assert_eq!(pilot_size(512, 256), (32, 16));
        assert_eq!(pilot_size(100, 400), (8, 32));
        assert_eq!(pilot_size(16, 8), (16, 8));
        assert_eq!(pilot_size(1000, 1), (32, 1));
    }
}
