//! Interleaved sampling (Keller & Heidrich 2001) and its geometry-aware filter (Wald et al.
//! 2002).
//!
//! With tile side `n > 1`, pixel `(x, y)` gathers only the VPL subset `(y mod n)·n + (x mod n)`
//! of each pass (its power scaled by `n²`); the irradiance is then averaged over the
//! `(2⌊n/2⌋+1)²` neighbours on the same surface, whose subsets together cover every VPL. The
//! subset of a VPL is its position within its pass slice (counted over the whole walk,
//! [`super::PassSlicing`]) mod `n²`, so each subset is itself a stratified sample. Only a pixel
//! whose primary hits over all passes lie on one plane gathers a single subset: the filter must
//! not mix the light of two surfaces, so a pixel crossed by an edge gathers every subset.

use super::GatherSettings;
use crate::error::Result;
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Whether every primary hit of a pixel lies on the first one's plane (normals within ~8°,
/// plane distance at most `tol`): only such a pixel may gather a single interleaving subset.
pub(crate) fn on_one_plane(hits: &[Option<SurfaceHit>], tol: f32) -> bool {
    let Some(f) = hits.first().copied().flatten() else {
        return false;
    };
    hits.iter().all(|h| {
        h.is_some_and(|h| {
            f.normal.dot(h.normal) > 0.99 && f.normal.dot(h.position - f.position).abs() <= tol
        })
    })
}

/// What interleaved sampling needs per pixel, for an accumulator that shades elsewhere (the
/// GPU): whether the pixel's primary hits over all passes lie on one plane, `Σ_k ρ_k`, and
/// that plane. From the same rays as the Lambertian CPU gather (the whole-image offsets of `s`), so a GPU
/// image is filtered exactly as the CPU image is.
pub(crate) struct InterleaveGeometry {
    pub one_plane: Vec<bool>,
    albedo: Vec<Vec3>,
    surface: Vec<Option<(Vec3, Vec3)>>,
    tol: f32,
}

impl InterleaveGeometry {
    pub(crate) fn new(scene: &Scene, s: &GatherSettings) -> Result<Self> {
        let frame = scene.camera().frame(s.width, s.height)?;
        let offsets = super::offsets::pass_offsets(s)?;
        let tol = 1e-3 * scene.bounds().diagonal();
        let w = s.width;
        type PixelGeometry = (bool, Vec3, Option<(Vec3, Vec3)>);
        let per_pixel: Vec<PixelGeometry> = (0..w * s.height)
            .into_par_iter()
            .map_init(Vec::new, |hits, p| {
                let (row, col) = (p / w, p % w);
                hits.clear();
                for off in &offsets {
                    let ray = frame.ray(col as f32 + off.x, row as f32 + off.y);
                    hits.push(scene.intersect(&ray, f32::INFINITY));
                }
                let albedo = hits
                    .iter()
                    .flatten()
                    .map(|h| scene.material(h.material).reflectance)
                    .sum();
                let one = on_one_plane(hits, tol);
                let surface = hits
                    .first()
                    .copied()
                    .flatten()
                    .filter(|_| one)
                    .map(|f| (f.position, f.normal));
                (one, albedo, surface)
            })
            .collect();
        let mut g = Self {
            one_plane: Vec::with_capacity(per_pixel.len()),
            albedo: Vec::with_capacity(per_pixel.len()),
            surface: Vec::with_capacity(per_pixel.len()),
            tol,
        };
        for (one, a, sf) in per_pixel {
            g.one_plane.push(one);
            g.albedo.push(a);
            g.surface.push(sf);
        }
        Ok(g)
    }

    /// The geometry-aware filter applied to a pixel sum of VPL light.
    pub(crate) fn filter(&self, light: &[DVec3], width: usize, interleave: u32) -> Vec<DVec3> {
        interleave_filter(
            light,
            &self.albedo,
            &self.surface,
            width,
            interleave as usize / 2,
            self.tol,
        )
    }
}

/// The geometry-aware filter of interleaved sampling: each pixel's light becomes its albedo
/// times the mean irradiance (`light / albedo`, per channel) of the pixels within `radius`
/// whose first hit lies on the same plane (normals within ~8°, plane distance below `tol`).
/// Pixels without a hit or with zero albedo keep their value.
pub(crate) fn interleave_filter(
    light: &[DVec3],
    albedo: &[Vec3],
    surface: &[Option<(Vec3, Vec3)>],
    w: usize,
    radius: usize,
    tol: f32,
) -> Vec<DVec3> {
    let h = light.len() / w.max(1);
    let irradiance: Vec<DVec3> = light
        .iter()
        .zip(albedo)
        .map(|(l, a)| {
            let a = a.as_dvec3();
            let div = |l: f64, a: f64| if a > 0.0 { l / a } else { 0.0 };
            DVec3::new(div(l.x, a.x), div(l.y, a.y), div(l.z, a.z))
        })
        .collect();
    (0..light.len())
        .into_par_iter()
        .map(|p| {
            let (Some((x, n)), a) = (surface[p], albedo[p]) else {
                return light[p];
            };
            if a == Vec3::ZERO {
                return light[p];
            }
            let (row, col) = (p / w, p % w);
            let mut sum = DVec3::ZERO;
            let mut count = 0u32;
            for r in row.saturating_sub(radius)..(row + radius + 1).min(h) {
                for c in col.saturating_sub(radius)..(col + radius + 1).min(w) {
                    let q = r * w + c;
                    let Some((y, m)) = surface[q] else { continue };
                    if n.dot(m) < 0.99 || n.dot(y - x).abs() > tol || albedo[q] == Vec3::ZERO {
                        continue;
                    }
                    sum += irradiance[q];
                    count += 1;
                }
            }
            // count ≥ 1: the pixel itself always qualifies.
            a.as_dvec3() * sum / f64::from(count.max(1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: usize = 9;
    const H: usize = 6;
    const N: usize = 3;

    /// A 9×6 image of two planes meeting at a crease: columns 0..5 on the floor `y = 0`
    /// (normal +y), columns 5..9 on the wall `x = 0` (normal +x); column 4 holds pixels whose
    /// passes hit both (no single plane).
    fn two_planes() -> (Vec<Option<(Vec3, Vec3)>>, Vec<Vec3>) {
        let mut surface = Vec::new();
        let mut albedo = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let (s, a) = match x {
                    0..4 => (
                        Some((Vec3::new(x as f32, 0.0, y as f32), Vec3::Y)),
                        Vec3::new(0.5, 0.4, 0.3),
                    ),
                    4 => (None, Vec3::splat(0.6)),
                    _ => (
                        Some((Vec3::new(0.0, x as f32, y as f32), Vec3::X)),
                        Vec3::new(0.2, 0.7, 0.1),
                    ),
                };
                surface.push(s);
                albedo.push(a);
            }
        }
        (surface, albedo)
    }

    /// The interleaving subset of pixel `(x, y)`.
    fn subset(x: usize, y: usize) -> usize {
        (y % N) * N + x % N
    }

    #[test]
    fn the_filter_does_not_mix_planes_and_interior_pixels_see_every_subset() {
        let (surface, albedo) = two_planes();
        // Each plane has its own irradiance, split into N² unequal subset sums; a pixel
        // gathers the n²-scaled sum of its subset. The crease pixels gather every subset.
        let floor: [f64; 9] = [0.3, 1.1, 0.2, 0.9, 0.5, 0.05, 0.7, 0.15, 1.4];
        let wall: [f64; 9] = [40.0, 10.0, 70.0, 25.0, 5.0, 90.0, 15.0, 60.0, 30.0];
        let (e_floor, e_wall) = (floor.iter().sum::<f64>(), wall.iter().sum::<f64>());
        let mut light = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let a = albedo[y * W + x].as_dvec3();
                light.push(match x {
                    0..4 => a * 9.0 * floor[subset(x, y)],
                    4 => a * (e_floor + e_wall) / 2.0,
                    _ => a * 9.0 * wall[subset(x, y)],
                });
            }
        }
        let out = interleave_filter(&light, &albedo, &surface, W, N / 2, 1e-3);
        for y in 0..H {
            for x in 0..W {
                let p = y * W + x;
                let a = albedo[p].as_dvec3();
                if surface[p].is_none() {
                    assert_eq!(out[p], light[p], "a crease pixel keeps its light");
                    continue;
                }
                let (lo, hi, plane) = if x < 4 { (0, 4, &floor) } else { (5, W, &wall) };
                // Expected: the mean n²-scaled subset sum over the neighbours on the plane.
                let mut sum = 0.0;
                let mut m = 0;
                for qy in y.saturating_sub(1)..(y + 2).min(H) {
                    for qx in x.saturating_sub(1).max(lo)..(x + 2).min(hi) {
                        sum += 9.0 * plane[subset(qx, qy)];
                        m += 1;
                    }
                }
                let want = a * sum / f64::from(m);
                assert!(
                    (out[p] - want).abs().max_element() <= 1e-12 * want.max_element(),
                    "pixel ({x}, {y}): {} vs {want} (light from the other plane?)",
                    out[p]
                );
                // A pixel whose whole 3×3 neighbourhood lies on its plane sees each subset
                // once: exactly the full sum, whatever the split.
                let interior = y > 0 && y + 1 < H && x > lo && x + 1 < hi;
                if interior {
                    let e = if x < 4 { e_floor } else { e_wall };
                    assert!(
                        (out[p] - a * e).abs().max_element() <= 1e-12 * e,
                        "interior pixel ({x}, {y}): {} vs {}",
                        out[p],
                        a * e
                    );
                }
            }
        }
    }

    #[test]
    fn only_pixels_whose_hits_share_one_plane_gather_a_single_subset() {
        let hit = |p: Vec3, n: Vec3| {
            Some(SurfaceHit {
                position: p,
                normal: n,
                front_face: true,
                t: 1.0,
                triangle: 0,
                material: 0,
            })
        };
        let on_floor = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.3, 0.0005, 0.2), Vec3::Y),
        ];
        assert!(on_one_plane(&on_floor, 1e-3));
        // Across the crease, above the floor's plane, off into the void: every subset.
        let crease = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.0, 0.3, 0.2), Vec3::X),
        ];
        assert!(!on_one_plane(&crease, 1e-3));
        let step = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.3, 0.01, 0.2), Vec3::Y),
        ];
        assert!(!on_one_plane(&step, 1e-3));
        let void = [hit(Vec3::ZERO, Vec3::Y), None];
        assert!(!on_one_plane(&void, 1e-3));
        assert!(!on_one_plane(&[None], 1e-3));
    }
}
