//! The unbiased reference: a Monte Carlo path tracer with next-event estimation, cosine
//! sampling and Russian roulette. It shares nothing with the VPL code but the scene and its
//! BVH, so agreement between the two is evidence for both.
//!
//! Estimator: at every path vertex one light point is sampled by area (light chosen by power)
//! and connected with a shadow ray; the continuation direction is cosine-weighted, so the path
//! weight only picks up the reflectance. Emission found by the continuation rays is *not* added
//! (next-event estimation already counted it), except on the camera ray, where it is the
//! directly seen luminaire, and after an ideal-mirror reflection or a glass interface (which
//! next-event estimation cannot see through: glass occludes shadow rays here as in the VPL
//! gather). Glossy vertices evaluate their BRDF for next-event estimation and
//! importance-sample it ([`crate::scene::brdf::Brdf::sample`]) for the continuation; mirror
//! reflections and glass interfaces (reflected or refracted by the Fresnel probability, the
//! path's radiance throughput × tint/η² per refraction, [`crate::scene::dielectric`]) are followed
//! without counting as bounces. Light from a luminaire via one planar mirror (a caustic path
//! that cosine sampling finds only by chance) is also sampled directly at Lambertian vertices
//! through the luminaires' virtual images in the large planar mirrors
//! ([`crate::trace::mirror_images::MirrorImages::worth_it`]; a curved mirror's facets are left
//! to the continuation), and the continuation that reaches a luminaire after exactly one such
//! mirror is weighted by the balance heuristic (Veach 1997) against it. After [`RR_START`] bounces a path survives with probability equal to
//! its largest weight channel (at most 0.95) and is reweighted, which keeps it unbiased.

use crate::error::{Error, Result};
use crate::hash::hash3;
use crate::image::Image;
use crate::scene::Scene;
use crate::scene::brdf::Specular;
use crate::scene::camera::check_resolution;
use crate::scene::geometry::{Frame, Ray, offset_origin};
use crate::trace::mirror_images::MirrorImages;
use glam::{DVec3, Vec2, Vec3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Bounces before Russian roulette starts.
pub const RR_START: u32 = 3;
/// A hard stop far beyond where roulette ends any path in practice: its bias is below
/// `0.95^(MAX_DEPTH − RR_START)` ≈ 1e-11 of the light.
pub const MAX_DEPTH: u32 = 512;

/// Reference settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Samples per pixel (uniform over the pixel: a box filter).
    pub spp: u32,
    /// Seed; each pixel's random stream is derived from it and the pixel index.
    pub seed: u64,
    /// Largest number of bounces after the camera hit (`None`: unbounded, the unbiased
    /// estimate). `Some(0)` is direct light only; it matches `ir render --bounces B`.
    pub max_bounces: Option<u32>,
    /// Next-event estimation through one planar mirror as well ([`crate::trace::mirror_images`]): the
    /// luminaires' virtual images in every large planar mirror are sampled at Lambertian
    /// vertices and combined with the continuation rays by the balance heuristic. `false`
    /// leaves that light to the continuation rays alone (the same expectation, far noisier).
    pub mirror_nee: bool,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            spp: 256,
            seed: 0,
            max_bounces: None,
            mirror_nee: true,
        }
    }
}

/// A reference image with its per-pixel uncertainty.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    /// Mean radiance.
    pub mean: Image,
    /// Per pixel and channel, the estimated variance *of the mean* (sample variance / spp).
    pub variance: Image,
    /// Samples per pixel.
    pub spp: u32,
}

/// Renders the reference. Deterministic for a seed, whatever the thread count.
pub fn path_trace(
    scene: &Scene,
    s: &ReferenceSettings,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ReferenceImage> {
    check_resolution(s.width, s.height)?;
    if s.spp == 0 {
        return Err(Error::InvalidSetting {
            name: "spp",
            reason: "at least one sample per pixel is needed".into(),
        });
    }
    let frame = scene.camera().frame(s.width, s.height)?;
    let w = s.width;
    let mirrors = if s.mirror_nee {
        MirrorImages::worth_it(scene)
    } else {
        MirrorImages::default()
    };
    let mut mean = vec![Vec3::ZERO; w * s.height];
    let mut var = vec![Vec3::ZERO; w * s.height];
    mean.par_chunks_mut(w)
        .zip(var.par_chunks_mut(w))
        .enumerate()
        .for_each(|(row, (mrow, vrow))| {
            for col in 0..w {
                let pixel = (row * w + col) as u64;
                let mut rng = SmallRng::seed_from_u64(hash3(s.seed, pixel, 0x7265_6665_7265_6e63));
                let mut sum = DVec3::ZERO;
                let mut sum2 = DVec3::ZERO;
                for _ in 0..s.spp {
                    let (ox, oy): (f32, f32) = (rng.random(), rng.random());
                    let l = radiance(
                        scene,
                        frame.ray(col as f32 + ox, row as f32 + oy),
                        s.max_bounces,
                        &mirrors,
                        &mut rng,
                    )
                    .as_dvec3();
                    sum += l;
                    sum2 += l * l;
                }
                let n = f64::from(s.spp);
                let m = sum / n;
                mrow[col] = m.as_vec3();
                vrow[col] = if s.spp > 1 {
                    ((sum2 - sum * m) / (n - 1.0)).max(DVec3::ZERO).as_vec3() / s.spp as f32
                } else {
                    Vec3::INFINITY // unknown with one sample
                };
            }
            progress(1);
        });
    Ok(ReferenceImage {
        mean: Image {
            width: w,
            height: s.height,
            pixels: mean,
        },
        variance: Image {
            width: w,
            height: s.height,
            pixels: var,
        },
        spp: s.spp,
    })
}

/// One path-traced radiance sample along a camera ray, with at most `max_bounces` bounces
/// after the camera hit (`None`: unbounded), sampling the luminaires' images in `mirrors`
/// (empty: none; see [`MirrorImages::new`]).
pub fn radiance(
    scene: &Scene,
    mut ray: Ray,
    max_bounces: Option<u32>,
    mirrors: &MirrorImages,
    rng: &mut SmallRng,
) -> Vec3 {
    let last = max_bounces.map_or(MAX_DEPTH, |b| b.min(MAX_DEPTH - 1) + 1);
    let eps = scene.ray_epsilon();
    let mut l = Vec3::ZERO;
    let mut beta = Vec3::ONE;
    // Emission found by a ray counts on the camera ray and after a mirror or glass (where
    // next-event estimation cannot reach); specular bounces do not count as bounces (as in
    // the walk).
    let mut count_emission = true;
    let mut mirror_run = 0u32;
    let mut depth = 0u32;
    // A continuation from a Lambertian vertex whose one-mirror light was also sampled through
    // the mirror images: its MIS weight if it reaches a luminaire after exactly one mirror.
    let mut via: Option<Via> = None;
    while depth < last {
        let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
            break;
        };
        let mat = scene.material(hit.material);
        let dist = hit.t * ray.dir.length();
        let mut w_emission = 1.0;
        match via.take() {
            Some(v) if v.mirrored => {
                let cos_light = -ray.dir.normalize().dot(hit.normal);
                w_emission = MirrorImages::continuation_weight(
                    scene,
                    hit.triangle,
                    v.cos_x,
                    cos_light,
                    v.unfolded + dist,
                );
            }
            Some(v)
                if matches!(mat.specular, Specular::Mirror { .. })
                    && mirrors.has_window(hit.triangle) =>
            {
                via = Some(Via {
                    cos_x: v.cos_x,
                    unfolded: dist,
                    mirrored: true,
                });
            }
            _ => {}
        }
        if count_emission && hit.front_face {
            l += beta * mat.emission * w_emission;
        }
        let brdf = mat.brdf();
        if !brdf.is_lambertian() {
            // Glossy, mirror or glass vertex: BRDF-weighted NEE (none on a mirror or glass),
            // BRDF sampling.
            let Some(next) = general_vertex(scene, &hit, &ray, &brdf, beta, rng, &mut l) else {
                break;
            };
            let (dir, weight, specular) = next;
            beta *= weight;
            if specular {
                mirror_run += 1;
                if mirror_run > crate::trace::specular_chain::MAX_MIRROR_CHAIN {
                    break;
                }
            } else {
                mirror_run = 0;
                depth += 1;
            }
            count_emission = specular;
            if !specular && depth >= RR_START {
                let q = beta.max_element().min(0.95);
                if rng.random::<f32>() >= q {
                    break;
                }
                beta /= q;
            }
            ray = Ray::new(offset_origin(hit.position, hit.normal, dir, eps), dir);
            continue;
        }
        count_emission = false;
        mirror_run = 0;
        let rho = mat.reflectance;
        if rho == Vec3::ZERO {
            break;
        }
        let x = hit.position;
        let n = hit.normal;
        // Next-event estimation: one light point by area.
        if let Some((_, le, g_pdf)) = next_event(scene, x, n, rng) {
            l += beta * rho / PI * le * g_pdf;
        }
        // ... and through each planar mirror, where the continuation could still count it.
        let through_mirrors = !mirrors.is_empty() && depth + 1 < last;
        if through_mirrors {
            l += beta * rho / PI * mirrors.sample(scene, x, n, true, rng);
        }
        // Continue with a cosine-weighted direction: weight × ρ.
        beta *= rho;
        if depth + 1 >= RR_START {
            let q = beta.max_element().min(0.95);
            if rng.random::<f32>() >= q {
                break;
            }
            beta /= q;
        }
        let u = Vec2::new(rng.random(), rng.random());
        let dir = Frame::from_normal(n).to_world(sampling::warp::cosine_hemisphere_f32(u));
        if through_mirrors {
            via = Some(Via {
                cos_x: n.dot(dir),
                unfolded: 0.0,
                mirrored: false,
            });
        }
        ray = Ray::new(offset_origin(x, n, dir, eps), dir);
        depth += 1;
    }
    l
}

/// The state of a cosine-sampled continuation from a Lambertian vertex whose light via one
/// mirror was also sampled through the mirror images ([`crate::trace::mirror_images`]).
#[derive(Clone, Copy, Debug)]
struct Via {
    /// Cosine at the vertex (its direction's pdf is `cos_x / π`).
    cos_x: f32,
    /// Distance travelled to the mirror.
    unfolded: f32,
    /// Whether the first hit was a mirror (then the next hit, if a luminaire, is weighted).
    mirrored: bool,
}

/// One light point sampled by area for next-event estimation at `x` (unit normal `n`): the
/// unit direction towards it, its `Le` and `G / pdf_area`, or `None` when it faces away or is
/// occluded. The estimate is `f · Le · G / pdf_area`.
fn next_event(scene: &Scene, x: Vec3, n: Vec3, rng: &mut SmallRng) -> Option<(Vec3, Vec3, f32)> {
    let ls = scene.lights().sample(Vec2::new(rng.random(), rng.random()));
    let d = ls.position - x;
    let r2 = d.length_squared();
    let cx = n.dot(d);
    let cl = -ls.normal.dot(d);
    if cx > 0.0 && cl > 0.0 && r2 > 0.0 && scene.visible(x, n, ls.position, ls.normal) {
        let g = (cx / r2) * (cl / r2);
        Some((d / r2.sqrt(), ls.emission, g / ls.pdf_area))
    } else {
        None
    }
}

/// Next-event estimation with the BRDF at a glossy vertex (none at a mirror or glass), then a
/// BRDF-sampled continuation: `(direction, f·cos/pdf, whether it is specular)`. Glass picks
/// its reflected or refracted lobe by the Fresnel probability, carrying radiance.
fn general_vertex(
    scene: &Scene,
    hit: &crate::scene::SurfaceHit,
    ray: &Ray,
    brdf: &crate::scene::brdf::Brdf,
    beta: Vec3,
    rng: &mut SmallRng,
    l: &mut Vec3,
) -> Option<(Vec3, Vec3, bool)> {
    let (x, n) = (hit.position, hit.normal);
    let wo = -ray.dir.normalize();
    if let crate::scene::brdf::Specular::Dielectric { ior, tint } = brdf.specular {
        let radiance = crate::scene::dielectric::Transport::Radiance;
        let u: f32 = rng.random();
        let s = crate::scene::dielectric::sample(ior, tint, n, wo, hit.front_face, u, radiance);
        return Some((s.dir, s.weight, true));
    }
    if !brdf.is_specular()
        && let Some((dir, le, g_pdf)) = next_event(scene, x, n, rng)
    {
        *l += beta * brdf.eval(n, dir, wo) * le * g_pdf;
    }
    let s = brdf.sample(n, wo, Vec2::new(rng.random(), rng.random()))?;
    Some((s.dir, s.weight, s.specular))
}
