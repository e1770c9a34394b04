//! The built-in scenes, by name: the measured Cornell box and its material variants
//! ([`crate::scene::cornell`]), and the two-room scene.
//!
//! The two-room scene is two 4 × 3 × 5 m rooms (metres, y up) joined by a 1 × 2.2 m door in
//! their shared wall x = 4. The only light, a 1 m² ceiling panel, is in room B (x > 4); the
//! camera is in room A and sees the door but not the light, so everything it sees in room A is
//! lit indirectly through the door. It is the case where a walk from the light puts most VPLs
//! where the camera does not look. Its OBJ, MTL and scene file are built into the binary and
//! read by the same loader as user scenes ([`crate::scene::loader::load_scene_with`]), so the built-in
//! scene is exactly those files.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::cornell::{CORNELL_VARIANTS, cornell_variant};
use crate::scene::loader::{RenderDefaults, load_scene_with};
use std::path::Path;

/// The name of the two-room scene.
pub const TWO_ROOMS: &str = "two-rooms";

const TWO_ROOMS_TOML: &str = include_str!("../../data/two_rooms/two_rooms.toml");
const TWO_ROOMS_OBJ: &str = include_str!("../../data/two_rooms/two_rooms.obj");
const TWO_ROOMS_MTL: &str = include_str!("../../data/two_rooms/two_rooms.mtl");

/// Every built-in scene name.
///
/// ```
/// assert!(radiosity::scene::builtin::names().any(|n| n == "two-rooms"));
/// assert!(radiosity::scene::builtin::names().any(|n| n == "cornell"));
/// ```
pub fn names() -> impl Iterator<Item = &'static str> {
    CORNELL_VARIANTS.iter().copied().chain([TWO_ROOMS])
}

/// The built-in scene `name` with its render defaults (the two-room scene's file asks for
/// 256 × 256), or `None` if `name` is not built in.
///
/// ```
/// let (scene, defaults) = radiosity::scene::builtin::scene("two-rooms")?.unwrap();
/// assert_eq!(defaults.width, Some(256));
/// // One 1 m² panel of radiance (40, 36, 30): power π·L·A.
/// let p = scene.lights().power();
/// assert!((p.x - std::f32::consts::PI * 40.0).abs() < 1e-3 * p.x);
/// assert!(radiosity::scene::builtin::scene("three-rooms")?.is_none());
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn scene(name: &str) -> Result<Option<(Scene, RenderDefaults)>> {
    if CORNELL_VARIANTS.contains(&name) {
        return Ok(Some((cornell_variant(name)?, RenderDefaults::default())));
    }
    if name != TWO_ROOMS {
        return Ok(None);
    }
    let files = |p: &Path| -> std::io::Result<String> {
        match p.file_name().and_then(|n| n.to_str()) {
            Some("two_rooms.toml") => Ok(TWO_ROOMS_TOML.into()),
            Some("two_rooms.obj") => Ok(TWO_ROOMS_OBJ.into()),
            Some("two_rooms.mtl") => Ok(TWO_ROOMS_MTL.into()),
            _ => Err(std::io::ErrorKind::NotFound.into()),
        }
    };
    let path = Path::new("two-rooms (built in)/two_rooms.toml");
    load_scene_with(path, &files)
        .map(Some)
        .map_err(|e| Error::SceneFile {
            path: path.into(),
            reason: format!("the built-in scene does not load: {e}"),
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn two_rooms_keeps_the_files_geometry_materials_and_camera() {
        let (s, _) = scene(TWO_ROOMS).unwrap().unwrap();
        // Bounds: x from 0 to 8 (two 4 m rooms), y 0…3, z 0…5.
        let b = s.bounds();
        assert!(b.min.abs_diff_eq(Vec3::ZERO, 1e-6), "{:?}", b.min);
        assert!(
            b.max.abs_diff_eq(Vec3::new(8.0, 3.0, 5.0), 1e-6),
            "{:?}",
            b.max
        );
        // Power π·A·Le of the one 1 m² panel, per channel.
        let p = s.lights().power() / std::f32::consts::PI;
        assert!(p.abs_diff_eq(Vec3::new(40.0, 36.0, 30.0), 1e-3), "{p}");
        let cam = s.camera();
        assert!(cam.position.abs_diff_eq(Vec3::new(0.4, 1.5, 0.35), 1e-6));
        let to = (Vec3::new(3.6, 1.05, 4.6) - cam.position).normalize();
        assert!(cam.direction.abs_diff_eq(to, 1e-6));
        assert_eq!(cam.fov_y_deg, 65.0);
        // Five materials, all Lambertian: white, floor, red, blue, light.
        assert!(!s.has_glossy() && !s.has_mirror());
    }
}
