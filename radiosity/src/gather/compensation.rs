//! Bias compensation for the clamped geometry term (Kollig & Keller 2004).
//!
//! The clamp `min(G, bound)` removes the 1/r² splotches VPLs make on nearby surfaces at the
//! price of a bias; the light it removed at `x` is `∫ f_x L(y) (1 − bound/G)₊ cosθ dω`. One
//! sampled ray per camera hit and pass estimates it from the radiance the pass's VPL slice
//! gives the hit point `y`, recursing only where the clamp acts again (near geometry), so the
//! extra cost is small away from corners.

use super::vpl_sum::{GatherVpl, ShadeVpl, gather_point, shade_point};
use crate::hash::keyed_unit2;
use crate::scene::brdf::Brdf;
use crate::scene::geometry::{Frame, Ray, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use glam::Vec3;
use std::f32::consts::PI;

/// Largest number of compensation bounces; each needs the clamp to have acted again, so
/// deeper levels are rare and their share of the light is far below the noise.
pub(crate) const MAX_COMPENSATION_DEPTH: u32 = 4;

/// Salt of the compensation rays' hash (ASCII "compensa").
const COMPENSATION_SALT: u64 = 0x636f_6d70_656e_7361;

/// Bias compensation for the clamp (Kollig & Keller 2004): the light the clamp removed at `x`
/// is `∫ ρ/π · L(y) · (G − bound)₊ dA_y = ∫ ρ/π · L(y) · (1 − bound/G)₊ cosθ dω`. One
/// cosine-sampled ray estimates it as `ρ · (1 − bound/G)₊ · L(y)`, where `L(y)` is the IR
/// radiance at the hit (this pass's VPL slice, plus `Le/M` on a luminaire's front face) plus,
/// recursively, its own compensation. Only rays that land where the clamp acts (`G > bound`,
/// near geometry) contribute, so the extra cost is small away from corners.
#[allow(clippy::too_many_arguments)]
pub(crate) fn compensate_diffuse(
    scene: &Scene,
    hit: &SurfaceHit,
    slice: &[GatherVpl],
    bound: f32,
    eps: f32,
    passes: usize,
    emission: bool,
    key: [u64; 3],
) -> (Vec3, u64) {
    let mut out = Vec3::ZERO;
    let mut rays = 0;
    let mut weight = scene.material(hit.material).reflectance;
    let (mut x, mut n) = (hit.position, hit.normal);
    for level in 0..MAX_COMPENSATION_DEPTH {
        let u = keyed_unit2(key, level, COMPENSATION_SALT);
        let dir = Frame::from_normal(n).to_world(sampling::warp::cosine_hemisphere_f32(u));
        let ray = Ray::new(offset_origin(x, n, dir, eps), dir);
        let Some(y) = scene.intersect(&ray, f32::INFINITY) else {
            break;
        };
        let d = y.position - x;
        let r2 = d.length_squared();
        let g = (n.dot(d) / r2) * (-y.normal.dot(d) / r2);
        if !g.is_finite() || g <= bound {
            break;
        }
        weight *= 1.0 - bound / g;
        let my = scene.material(y.material);
        let (acc, _, nrays) = gather_point(scene, y.position, y.normal, slice, bound, eps);
        rays += nrays;
        let mut ly = acc * my.reflectance / (PI * PI);
        if emission && y.front_face {
            ly += my.emission / passes as f32;
        }
        out += weight * ly;
        weight *= my.reflectance;
        if weight == Vec3::ZERO {
            break;
        }
        x = y.position;
        n = y.normal;
    }
    (out, rays)
}

/// Kollig–Keller compensation with BRDF sampling: the clamped-away light at `x` is
/// `∫ f_x L(y) (1 − bound/G)₊ cosθ dω`, estimated by `f cos/pdf · (1 − bound/G)₊ · L(y)`,
/// recursing where the clamp acts again (as [`compensate_diffuse`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn compensate_brdf(
    scene: &Scene,
    hit: &SurfaceHit,
    wo: Vec3,
    brdf: Brdf,
    slice: &[ShadeVpl],
    bound: f32,
    eps: f32,
    passes: usize,
    emission: bool,
    key: [u64; 3],
) -> (Vec3, u64) {
    let radiance = |y: &SurfaceHit, wo_y: Vec3, brdf_y: &Brdf| {
        let (acc, _, n) = shade_point(scene, y, wo_y, brdf_y, slice, bound, eps);
        (acc, n)
    };
    compensate_with(
        scene, hit, wo, brdf, bound, eps, passes, emission, key, radiance,
    )
}

/// [`compensate_brdf`] with the VPL radiance at the compensation hits supplied by `radiance`
/// (`radiance(y, ω_o, f_y)` returns the clamped, visible VPL radiance leaving `y` towards
/// `ω_o` and the shadow rays it traced): the brute-force sum over a slice, or a lightcut over
/// a light tree of the same VPLs.
#[allow(clippy::too_many_arguments)]
pub(crate) fn compensate_with<F>(
    scene: &Scene,
    hit: &SurfaceHit,
    wo: Vec3,
    brdf: Brdf,
    bound: f32,
    eps: f32,
    passes: usize,
    emission: bool,
    key: [u64; 3],
    mut radiance: F,
) -> (Vec3, u64)
where
    F: FnMut(&SurfaceHit, Vec3, &Brdf) -> (Vec3, u64),
{
    let mut out = Vec3::ZERO;
    let mut rays = 0;
    let mut weight = Vec3::ONE;
    let (mut x, mut n, mut wo, mut brdf) = (hit.position, hit.normal, wo, brdf);
    for level in 0..MAX_COMPENSATION_DEPTH {
        let Some(smp) = brdf.sample(n, wo, keyed_unit2(key, level, COMPENSATION_SALT)) else {
            break;
        };
        let ray = Ray::new(offset_origin(x, n, smp.dir, eps), smp.dir);
        let Some(y) = scene.intersect(&ray, f32::INFINITY) else {
            break;
        };
        let my = scene.material(y.material);
        if my.brdf().is_specular() {
            break; // the caustic photons carry mirror and glass light, unclamped
        }
        let d = y.position - x;
        let r2 = d.length_squared();
        let g = (n.dot(d) / r2) * (-y.normal.dot(d) / r2);
        if !g.is_finite() || g <= bound {
            break;
        }
        weight *= smp.weight * (1.0 - bound / g);
        let wo_y = -smp.dir;
        let (acc, nrays) = radiance(&y, wo_y, &my.brdf());
        rays += nrays;
        let mut ly = acc;
        if emission && y.front_face {
            ly += my.emission / passes as f32;
        }
        out += weight * ly;
        if weight == Vec3::ZERO {
            break;
        }
        (x, n, wo, brdf) = (y.position, y.normal, wo_y, my.brdf());
    }
    (out, rays)
}
