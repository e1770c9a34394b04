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
