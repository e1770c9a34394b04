//! Phase 2 for scenes beyond Lambertian: glossy BRDFs at both ends of every VPL connection and
//! ideal-mirror chains. [`crate::render::gather`] sends a scene here only if it has a glossy or
//! a mirror material; Lambertian scenes keep the fast path (which gives the same image, up to
//! float rounding: `tests/materials.rs` checks it).
//!
//! Per camera ray and pass:
//! * the ray follows mirror reflections (throughput × the mirror's reflectance, at most
//!   [`MAX_MIRROR_CHAIN`] in a row) to the first diffuse or glossy hit `x`;
//! * every VPL `v` of the pass's slice contributes `f_x(ω_v, ω_o) · I_v · min(G, bound) · V`,
//!   with `I_v = power/π + incident · f_s,v(ω_in,v, −ω_v)`: the VPL's own glossy lobe evaluated
//!   towards `x` ("delayed last BRDF evaluation");
//! * the light the clamp removed is added back by Kollig–Keller compensation, as in the
//!   Lambertian path but with BRDF-sampled rays and `f·cos/pdf` weights;
//! * with mirrors in the scene, one BRDF-sampled ray per hit and pass estimates the light
//!   arriving *via mirrors* (which no straight shadow ray to a VPL can carry): if it hits a
//!   mirror, the chain is followed to `y` and `f cos/pdf · L_y` is added, `L_y` being the pass's
//!   VPL radiance at `y` towards the chain plus `Le/M`. This is what shows the luminaire and
//!   its caustics in and through a mirror. Light that needs two such mirror detours (x ← mirror
//!   ← y ← mirror ← z) is not counted.

use crate::brdf::{Brdf, Specular, phong_lobe};
use crate::error::Result;
use crate::geometry::{Ray, offset_origin};
use crate::render::{
    Accumulation, AntiAliasing, GatherSettings, hash3, pass_of, strata_grid, stratified_offset,
};
use crate::scene::{Scene, SurfaceHit, mean3};
use crate::vpl::VplSet;
use glam::{DVec3, Vec2, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Most ideal-mirror reflections followed in a row (a path between two parallel mirrors
/// would otherwise never end); after it the path is dropped. Its share of the light is below
/// `ρ_mirror^16`.
pub const MAX_MIRROR_CHAIN: u32 = 16;

/// Largest number of compensation bounces (as in the Lambertian path).
const MAX_COMPENSATION_DEPTH: u32 = 4;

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

/// Which parts of the general shading loop run (each is skipped where the scene does not
/// need it; the bench switches them to measure what a skip saves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadeOptions {
    /// Follow camera rays through mirrors and trace the via-mirror ray at each hit.
    pub specular_chains: bool,
}

impl ShadeOptions {
    /// What `scene` needs: specular chains only if it has a mirror.
    pub fn for_scene(scene: &Scene) -> Self {
        Self {
            specular_chains: scene.has_mirror(),
        }
    }
}

/// A VPL as the general loop reads it.
#[derive(Clone, Copy, Debug)]
struct ShadeVpl {
    position: Vec3,
    normal: Vec3,
    /// Diffuse flux (intensity `power·cosθ/π`).
    power: Vec3,
    /// Flux that arrived, for the glossy lobe (zero if none).
    incident: Vec3,
    incoming: Vec3,
    lobe_reflectance: Vec3,
    lobe_exponent: f32,
}

/// Gathers with glossy BRDFs and mirror chains; same settings, passes, clamp, compensation and
/// accounting as [`crate::render::gather`] (which calls it for non-Lambertian scenes). Callable
/// directly on any scene (the bench times the Lambertian fast path against it).
pub fn gather_general(
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    opts: &ShadeOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Accumulation> {
    let range = crate::render::validate(s, vpls)?;
    let frame = scene.camera().frame(s.width, s.height)?;
    let m = s.passes as usize;
    let mut slices: Vec<Vec<ShadeVpl>> = vec![Vec::new(); m];
    // The emission terms of compensation and of the via-mirror rays are not sums over VPLs:
    // one part of a `--vpl-range` split adds them per pass (see `render::gather`), the part
    // holding the pass's first shaded VPL, or the part at 0 for a pass without any.
    let mut owns_emission = vec![range.start == 0; m];
    let mut owner_set = vec![false; m];
    for (i, v) in vpls.vpls.iter().enumerate() {
        if v.power == Vec3::ZERO && v.incident == Vec3::ZERO {
            continue;
        }
        let Some(&count) = vpls.depth_counts.get(v.depth as usize) else {
            continue; // validate() has refused such a set already
        };
        let k = (pass_of(v.path, count, s.passes) as usize).min(m - 1);
        if !owner_set[k] {
            owner_set[k] = true;
            owns_emission[k] = range.contains(&i);
        }
    }
    for v in &vpls.vpls[range.clone()] {
        if v.power == Vec3::ZERO && v.incident == Vec3::ZERO {
            continue;
        }
        let (lobe_reflectance, lobe_exponent) = match scene.materials().get(v.material as usize) {
            Some(mat) => match mat.specular {
                Specular::Glossy {
                    reflectance,
                    exponent,
                } if v.incident != Vec3::ZERO => (reflectance, exponent),
                _ => (Vec3::ZERO, 0.0),
            },
            None => (Vec3::ZERO, 0.0),
        };
        let k = pass_of(v.path, vpls.depth_counts[v.depth as usize], s.passes) as usize;
        slices[k.min(m - 1)].push(ShadeVpl {
            position: v.position,
            normal: v.normal,
            power: v.power,
            incident: v.incident,
            incoming: v.incoming,
            lobe_reflectance,
            lobe_exponent,
        });
    }
    let offsets = crate::render::pass_offsets(s)?; // empty for stratified: per pixel
    let grid = strata_grid(m);
    let diag = scene.bounds().diagonal();
    let bound = s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag));
    let eps = scene.ray_epsilon();
    let chains = opts.specular_chains;
    let w = s.width;
    let mut vpl_sum = vec![DVec3::ZERO; w * s.height];
    let mut emitted_sum = vec![DVec3::ZERO; w * s.height];
    let stats: Vec<crate::render::RowStats> = vpl_sum
        .par_chunks_mut(w)
        .zip(emitted_sum.par_chunks_mut(w))
        .enumerate()
        .map(|(row, (vrow, erow))| {
            let (mut kept, mut clamped, mut compensated, mut rays) = (0.0f64, 0.0f64, 0.0f64, 0u64);
            for col in 0..w {
                let pixel = (row * w + col) as u64;
                let mut vacc = DVec3::ZERO;
                let mut eacc = DVec3::ZERO;
                let shift = (hash3(s.seed, pixel, u64::MAX) % m as u64) as usize;
                for (k, slice) in slices.iter().enumerate() {
                    let off = match s.aa {
                        AntiAliasing::Stratified => {
                            stratified_offset(grid, (k + shift) % m, s.seed, pixel, k as u64)
                        }
                        _ => offsets[k],
                    };
                    let ray = frame.ray(col as f32 + off.x, row as f32 + off.y);
                    let mut thr = Vec3::ONE;
                    let found = if chains {
                        follow_mirrors(scene, ray, &mut thr)
                    } else {
                        scene.intersect(&ray, f32::INFINITY).map(|h| (h, ray))
                    };
                    let Some((hit, ray)) = found else {
                        continue;
                    };
                    let mat = scene.material(hit.material);
                    if hit.front_face {
                        eacc += (thr * mat.emission).as_dvec3();
                    }
                    let brdf = mat.brdf();
                    if (brdf.diffuse == Vec3::ZERO && !brdf.is_glossy()) || brdf.is_mirror() {
                        continue;
                    }
                    let wo = -ray.dir.normalize();
                    let key = [s.seed, pixel, k as u64];
                    if !slice.is_empty() {
                        let (acc, removed, n) =
                            shade_point(scene, &hit, wo, &brdf, slice, bound, eps);
                        rays += n;
                        let c = thr * acc;
                        kept += f64::from(mean3(c));
                        clamped += f64::from(mean3(thr * removed));
                        let mut c = c.as_dvec3();
                        if s.compensate && bound.is_finite() {
                            let (comp, n) = compensate(
                                scene,
                                &hit,
                                wo,
                                brdf,
                                slice,
                                bound,
                                eps,
                                m,
                                owns_emission[k],
                                key,
                            );
                            rays += n;
                            let comp = (thr * comp).as_dvec3();
                            compensated += (comp.x + comp.y + comp.z) / 3.0;
                            c += comp;
                        }
                        vacc += c;
                    }
                    if chains {
                        let (l, n) = via_mirror(
                            scene,
                            &hit,
                            wo,
                            &brdf,
                            slice,
                            bound,
                            eps,
                            m,
                            owns_emission[k],
                            key,
                        );
                        rays += n;
                        vacc += (thr * l).as_dvec3();
                    }
                }
                vrow[col] = vacc;
                erow[col] = eacc;
            }
            progress(1);
            (kept, clamped, compensated, rays)
        })
        .collect();
    Ok(Accumulation::from_rows(
        s,
        range,
        vpls.vpls.len(),
        vpl_sum,
        emitted_sum,
        &stats,
    ))
}

/// Radiance towards `wo` at the hit from the VPLs of `slice` (clamped geometry term), the
/// part the clamp removed, and the shadow rays traced.
#[inline]
fn shade_point(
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

/// A hashed point of the unit square for (key, level, salt).
fn hashed_u(key: [u64; 3], level: u32, salt: u64) -> Vec2 {
    let h = hash3(key[0] ^ salt, key[1], key[2] * 8 + u64::from(level));
    Vec2::new(
        (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32),
        ((h >> 16) & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32),
    )
}

/// Kollig–Keller compensation with BRDF sampling: the clamped-away light at `x` is
/// `∫ f_x L(y) (1 − bound/G)₊ cosθ dω`, estimated by `f cos/pdf · (1 − bound/G)₊ · L(y)`,
/// recursing where the clamp acts again (see [`crate::render`]).
#[allow(clippy::too_many_arguments)]
fn compensate(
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
    let mut out = Vec3::ZERO;
    let mut rays = 0;
    let mut weight = Vec3::ONE;
    let (mut x, mut n, mut wo, mut brdf) = (hit.position, hit.normal, wo, brdf);
    for level in 0..MAX_COMPENSATION_DEPTH {
        let Some(smp) = brdf.sample(n, wo, hashed_u(key, level, 0x636f_6d70_656e_7361)) else {
            break;
        };
        let ray = Ray::new(offset_origin(x, n, smp.dir, eps), smp.dir);
        let Some(y) = scene.intersect(&ray, f32::INFINITY) else {
            break;
        };
        let my = scene.material(y.material);
        if my.brdf().is_mirror() {
            break; // the via-mirror ray carries mirror light, unclamped
        }
        let d = y.position - x;
        let r2 = d.length_squared();
        let g = (n.dot(d) / r2) * (-y.normal.dot(d) / r2);
        if !g.is_finite() || g <= bound {
            break;
        }
        weight *= smp.weight * (1.0 - bound / g);
        let wo_y = -smp.dir;
        let (acc, _, nrays) = shade_point(scene, &y, wo_y, &my.brdf(), slice, bound, eps);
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

/// Light arriving at the hit via mirrors: one BRDF-sampled ray; if its first hit is a mirror,
/// the chain is followed to `y` and `f cos/pdf · ρ_chain · L(y)` returned, `L(y)` being the
/// slice's VPL radiance at `y` towards the chain plus `Le/M`.
#[allow(clippy::too_many_arguments)]
fn via_mirror(
    scene: &Scene,
    hit: &SurfaceHit,
    wo: Vec3,
    brdf: &Brdf,
    slice: &[ShadeVpl],
    bound: f32,
    eps: f32,
    passes: usize,
    emission: bool,
    key: [u64; 3],
) -> (Vec3, u64) {
    let Some(smp) = brdf.sample(hit.normal, wo, hashed_u(key, 0, 0x6d69_7272_6f72_7321)) else {
        return (Vec3::ZERO, 0);
    };
    let ray = Ray::new(
        offset_origin(hit.position, hit.normal, smp.dir, eps),
        smp.dir,
    );
    let Some(first) = scene.intersect(&ray, f32::INFINITY) else {
        return (Vec3::ZERO, 0);
    };
    let Specular::Mirror { reflectance } = scene.material(first.material).specular else {
        return (Vec3::ZERO, 1); // straight light: the VPLs carry it
    };
    let mut thr = smp.weight * reflectance;
    let dir = crate::brdf::reflect(-smp.dir, first.normal);
    let next = Ray::new(offset_origin(first.position, first.normal, dir, eps), dir);
    let Some((y, last)) = follow_mirrors(scene, next, &mut thr) else {
        return (Vec3::ZERO, 1);
    };
    let my = scene.material(y.material);
    let mut ly = Vec3::ZERO;
    if emission && y.front_face {
        ly += my.emission / passes as f32;
    }
    let mut rays = 1;
    if !slice.is_empty() {
        let (acc, _, n) = shade_point(
            scene,
            &y,
            -last.dir.normalize(),
            &my.brdf(),
            slice,
            bound,
            eps,
        );
        rays += n;
        ly += acc;
    }
    (thr * ly, rays)
}
