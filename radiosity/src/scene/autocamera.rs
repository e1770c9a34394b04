//! A camera for a mesh that comes without one (an `.obj` given directly): of the six
//! axis-aligned views of its bounding box, the one whose probe rays see the most directly lit
//! surface. Models are exported facing any axis, and a Cornell box that opens towards +z seen
//! from −z shows only the unlit outside of its back wall; counting lit probe hits finds the
//! opening, or the lit side of a model, without knowing the exporter's convention.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::camera::Camera;
use glam::{Vec2, Vec3};

/// Probe rays per side of a view's probe grid.
const PROBE_GRID: usize = 16;
/// Light samples each probe hit is tested against.
const LIGHT_SAMPLES: usize = 16;
/// Distance of the camera from the box centre, in box diagonals.
const DISTANCE: f32 = 1.6;
/// Vertical field of view of the automatic camera, degrees.
pub const FOV_DEG: f32 = 40.0;

/// The automatic camera of `scene`: looking at the centre of its bounding box from
/// `1.6` diagonals away along one of the six axes, with a 40° field of view; the view whose
/// 16 × 16 probe rays find the most (hit, light sample) pairs that see each other (an
/// emitter's front face seen directly counts fully). Ties keep the first of +z, −z, +x, −x,
/// −y, +y (viewing directions): a scene nothing lights is seen along +z.
///
/// ```
/// use radiosity::{scene::autocamera::auto_camera, cornell_box};
/// // The measured box is open towards −z: the automatic camera looks into it along +z.
/// let c = auto_camera(&cornell_box()?)?;
/// assert!(c.direction.z > 0.99);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn auto_camera(scene: &Scene) -> Result<Camera> {
    let b = scene.bounds();
    let centre = (b.min + b.max) * 0.5;
    let r = (b.max - b.min).length().max(f32::MIN_POSITIVE);
    let lights: Vec<_> = (0..LIGHT_SAMPLES)
        .map(|i| {
            let u = Vec2::new(
                (i as f32 + 0.5) / LIGHT_SAMPLES as f32,
                (i as u32).reverse_bits() as f32 * (1.0 / 4_294_967_296.0),
            );
            scene.lights().sample(u)
        })
        .collect();
    let mut best: (usize, Option<Camera>) = (0, None);
    for dir in [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::X, -Vec3::Y, Vec3::Y] {
        let up = if dir.y != 0.0 { Vec3::Z } else { Vec3::Y };
        let camera = Camera::new(centre - dir * (DISTANCE * r), dir, up, FOV_DEG)?;
        let frame = camera.frame(PROBE_GRID, PROBE_GRID)?;
        let mut score = 0;
        for k in 0..PROBE_GRID * PROBE_GRID {
            let (x, y) = ((k % PROBE_GRID) as f32 + 0.5, (k / PROBE_GRID) as f32 + 0.5);
            let Some(h) = scene.intersect(&frame.ray(x, y), f32::INFINITY) else {
                continue;
            };
            let m = scene.material(h.material);
            if h.front_face && m.emission.max_element() > 0.0 {
                score += LIGHT_SAMPLES;
                continue;
            }
            score += lights
                .iter()
                .filter(|l| {
                    let d = l.position - h.position;
                    h.normal.dot(d) > 0.0
                        && l.normal.dot(-d) > 0.0
                        && scene.visible(h.position, h.normal, l.position, l.normal)
                })
                .count();
        }
        if best.1.is_none() || score > best.0 {
            best = (score, Some(camera));
        }
    }
    best.1
        .ok_or_else(|| Error::InvalidCamera("no automatic view could be placed".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, SceneBuilder};

    /// A closed-on-five-sides unit box, open towards `open` (a unit axis), lit by a small
    /// downward-facing panel under its ceiling.
    fn box_open_towards(open: Vec3) -> Scene {
        let mut b = SceneBuilder::new();
        let white = b.material(Material::diffuse("white", Vec3::splat(0.7)));
        let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, Vec3::splat(10.0)));
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for side in [-1.0f32, 1.0] {
                let n = axis * side;
                if n == open {
                    continue;
                }
                let (u, v) = n.any_orthonormal_pair();
                let c = n * 0.5;
                b.quad(
                    format!("wall{n}"),
                    [
                        c - u * 0.5 - v * 0.5,
                        c + u * 0.5 - v * 0.5,
                        c + u * 0.5 + v * 0.5,
                        c - u * 0.5 + v * 0.5,
                    ],
                    white,
                );
            }
        }
        // The panel faces down (−y): wound so that its normal is −y.
        let y = 0.49;
        b.quad(
            "lamp",
            [
                Vec3::new(-0.1, y, -0.1),
                Vec3::new(0.1, y, -0.1),
                Vec3::new(0.1, y, 0.1),
                Vec3::new(-0.1, y, 0.1),
            ],
            lamp,
        );
        b.camera(Camera::look_at(Vec3::new(0.0, 0.0, -3.0), Vec3::ZERO, Vec3::Y, 40.0).unwrap());
        b.build().unwrap()
    }

    #[test]
    fn the_view_looks_into_the_opening_whichever_way_it_faces() {
        for open in [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::X] {
            let s = box_open_towards(open);
            let c = auto_camera(&s).unwrap();
            // Looking into a box that opens towards `open` means looking along −open.
            assert!(
                c.direction.dot(-open) > 0.99,
                "open towards {open}: the camera looks along {}",
                c.direction
            );
        }
    }
}
