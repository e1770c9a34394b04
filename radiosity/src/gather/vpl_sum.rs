//! The sum over one pass slice of VPLs at one shading point: the kernel every CPU gatherer,
//! and the bias compensation, calls for each camera hit. Two forms: a Lambertian receiver lit by
//! diffuse VPLs (36-byte VPLs, no BRDF evaluation), and any receiver BRDF lit by VPLs that may
//! carry a glossy lobe.

use crate::scene::brdf::{Brdf, phong_lobe};
use crate::scene::geometry::offset_origin;
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};
use std::f32::consts::PI;

/// A VPL as the gather loop wants it: 36 bytes, nothing it does not read.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GatherVpl {
    pub(crate) position: Vec3,
    pub(crate) normal: Vec3,
    pub(crate) power: Vec3,
}

/// A VPL as the general loop reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShadeVpl {
    pub(crate) position: Vec3,
    pub(crate) normal: Vec3,
    /// Diffuse flux (intensity `power·cosθ/π`).
    pub(crate) power: Vec3,
    /// Flux that arrived, for the glossy lobe (zero if none).
    pub(crate) incident: Vec3,
    pub(crate) incoming: Vec3,
    pub(crate) lobe_reflectance: Vec3,
    pub(crate) lobe_exponent: f32,
}

impl From<&GatherVpl> for ShadeVpl {
    /// The same VPL for the general loop: diffuse, without a delayed lobe.
    fn from(v: &GatherVpl) -> Self {
        Self {
            position: v.position,
            normal: v.normal,
            power: v.power,
            incident: Vec3::ZERO,
            incoming: Vec3::ZERO,
            lobe_reflectance: Vec3::ZERO,
            lobe_exponent: 0.0,
        }
    }
}

/// `Σ_v power_v · min(G, bound) · V` over the VPLs of `slice` at the surface point `x` with
/// unit normal `n` (facing the viewer), the energy the clamp removed from the visible ones,
/// and the number of shadow rays traced.
#[inline]
pub(crate) fn gather_point(
    scene: &Scene,
    x: Vec3,
    n: Vec3,
    slice: &[GatherVpl],
    bound: f32,
    eps: f32,
) -> (Vec3, Vec3, u64) {
    let origin = offset_origin(x, n, n, eps);
    // f64 sums: a pass may hold 10^6 VPLs, and an f32 running sum of that many same-sign
    // terms drifts by ~1e-3 (tests/radiosity/stress.rs).
    let mut acc = DVec3::ZERO;
    let mut removed = DVec3::ZERO;
    let mut rays = 0u64;
    for v in slice {
        let d = v.position - x;
        let cx = n.dot(d);
        let cy = -v.normal.dot(d);
        if cx <= 0.0 || cy <= 0.0 {
            continue; // facing away: no light, no shadow ray
        }
        let r2 = d.length_squared();
        // (cx/r²)(cy/r²) rather than cx·cy/r⁴: r⁴ underflows for a VPL within 1e-10 of
        // the point, r² does not until 1e-19.
        let g = (cx / r2) * (cy / r2);
        if !g.is_finite() {
            continue; // coincident points: measure zero, and no direction
        }
        let gc = g.min(bound);
        rays += 1;
        let end = v.position + v.normal * eps;
        if scene.segment_occluded(origin, end) {
            continue;
        }
        acc += (v.power * gc).as_dvec3();
        removed += (v.power * (g - gc)).as_dvec3();
    }
    (acc.as_vec3(), removed.as_vec3(), rays)
}

/// Radiance towards `wo` at the hit from the VPLs of `slice` (clamped geometry term), the
/// part the clamp removed, and the shadow rays traced.
#[inline]
pub(crate) fn shade_point(
    scene: &Scene,
    hit: &SurfaceHit,
    wo: Vec3,
    brdf: &Brdf,
    slice: &[ShadeVpl],
    bound: f32,
    eps: f32,
) -> (Vec3, Vec3, u64) {
    let (x, n) = (hit.position, hit.normal);
    let origin = offset_origin(x, n, n, eps);
    let mut acc = Vec3::ZERO;
    let mut removed = Vec3::ZERO;
    let mut rays = 0u64;
    for v in slice {
        let d = v.position - x;
        let cx = n.dot(d);
        let cy = -v.normal.dot(d);
        if cx <= 0.0 || cy <= 0.0 {
            continue;
        }
        let r2 = d.length_squared();
        let g = (cx / r2) * (cy / r2);
        if !g.is_finite() {
            continue;
        }
        let wi = d / r2.sqrt();
        let mut intensity = v.power * (1.0 / PI);
        if v.lobe_reflectance != Vec3::ZERO {
            intensity += v.incident
                * phong_lobe(
                    v.lobe_reflectance,
                    v.lobe_exponent,
                    v.normal,
                    v.incoming,
                    -wi,
                );
        }
        let e = brdf.eval(n, wi, wo) * intensity;
        if e == Vec3::ZERO {
            continue;
        }
        let gc = g.min(bound);
        rays += 1;
        let end = v.position + v.normal * eps;
        if scene.segment_occluded(origin, end) {
            continue;
        }
        acc += e * gc;
        removed += e * (g - gc);
    }
    (acc, removed, rays)
}
