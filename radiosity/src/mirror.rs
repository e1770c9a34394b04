//! Ideal mirrors: following a ray through a chain of mirror reflections. The walk (a light
//! path reflected on without leaving a VPL), the general gather (camera rays and via-mirror
//! rays), the VPL culling probes and the reference path tracer all bound their chains the same
//! way.

use crate::brdf::Specular;
use crate::geometry::{Ray, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use glam::Vec3;

/// Most ideal-mirror reflections followed in a row (a path between two parallel mirrors
/// would otherwise never end); after it the path is dropped. Its share of the light is below
/// `ρ_mirror^16`.
pub const MAX_MIRROR_CHAIN: u32 = 16;

/// Traces `ray` and follows ideal-mirror reflections to the first non-mirror hit,
/// multiplying `throughput` by each mirror's reflectance. Returns that hit and the ray that
/// reached it; `None` if the ray escapes or the chain is longer than [`MAX_MIRROR_CHAIN`].
pub fn follow_mirrors(
    scene: &Scene,
    mut ray: Ray,
    throughput: &mut Vec3,
) -> Option<(SurfaceHit, Ray)> {
    let eps = scene.ray_epsilon();
    for _ in 0..=MAX_MIRROR_CHAIN {
        let hit = scene.intersect(&ray, f32::INFINITY)?;
        let Specular::Mirror { reflectance } = scene.material(hit.material).specular else {
            return Some((hit, ray));
        };
        *throughput *= reflectance;
        let wo = -ray.dir.normalize();
        let dir = crate::brdf::reflect(wo, hit.normal);
        ray = Ray::new(offset_origin(hit.position, hit.normal, dir, eps), dir);
    }
    None
}
