//! Specular chains: following a ray through a run of ideal-mirror reflections and glass
//! interfaces (reflections and refractions, [`crate::scene::dielectric`]). The walk (a light path
//! carried on without leaving a VPL), the general gather (camera rays), the caustic photon walk,
//! the VPL culling probes and the reference path tracer all bound their chains the same way.
//!
//! At a glass surface the chain takes the reflected lobe with the Fresnel probability and the
//! refracted one otherwise ([`crate::scene::dielectric::sample`]); the choice draws from a hash of the
//! chain's key and the step, so it is reproducible per pixel, pass and light path whatever the
//! thread scheduling. Mirrors need no random number and never touch the hash.

use crate::hash::{hash3, unit2};
use crate::scene::brdf::Specular;
use crate::scene::dielectric::Transport;
use crate::scene::geometry::{Ray, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use glam::Vec3;

/// Most specular bounces (mirror reflections, glass reflections or refractions) followed in a
/// row (a path between two parallel mirrors would otherwise never end); after it the path is
/// dropped. Between mirrors its share of the light is below `ρ_mirror^256`. Glass needs the
/// long bound: a tessellated sphere traps the rays that enter near grazing incidence by total
/// internal reflection (each facet tilts the next hit past the critical angle, which a smooth
/// sphere never does), and they circle inside for tens to a few hundred bounces without losing
/// light before a facet lets them out. Measured on a 24 × 48-facet sphere, refracting wherever
/// possible: of rays aimed at it, 0.5 % need more than 16 bounces and 0.03 % more than 200.
pub const MAX_MIRROR_CHAIN: u32 = 256;

/// Salt of the glass interfaces' reflect-or-refract decisions (ASCII "fresnel!").
const FRESNEL_SALT: u64 = 0x6672_6573_6e65_6c21;

/// The specular bounce of a ray along `dir` at `hit`, whose material has the specular part
/// `specular`: the new direction and the factor the throughput picks up, or `None` if the
/// surface is not specular (a mirror or glass). `u ∈ [0, 1)` chooses a glass's lobe.
///
/// ```
/// use radiosity::scene::brdf::Specular;
/// use radiosity::scene::dielectric::Transport;
/// use radiosity::trace::specular_chain::specular_bounce;
/// use radiosity::scene::SurfaceHit;
/// use glam::Vec3;
/// let hit = SurfaceHit { position: Vec3::ZERO, normal: Vec3::Z, front_face: true, t: 1.0, triangle: 0, material: 0 };
/// let mirror = Specular::Mirror { reflectance: Vec3::splat(0.9) };
/// let (dir, w) = specular_bounce(&mirror, &hit, Vec3::new(0.6, 0.0, -0.8), 0.5, Transport::Flux).unwrap();
/// assert!((dir - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6 && w == Vec3::splat(0.9));
/// assert!(specular_bounce(&Specular::None, &hit, -Vec3::Z, 0.5, Transport::Flux).is_none());
/// ```
#[inline]
pub fn specular_bounce(
    specular: &Specular,
    hit: &SurfaceHit,
    dir: Vec3,
    u: f32,
    transport: Transport,
) -> Option<(Vec3, Vec3)> {
    let wo = -dir.normalize();
    match *specular {
        Specular::Mirror { reflectance } => {
            Some((crate::scene::brdf::reflect(wo, hit.normal), reflectance))
        }
        Specular::Dielectric { ior, tint } => {
            let s = crate::scene::dielectric::sample(
                ior,
                tint,
                hit.normal,
                wo,
                hit.front_face,
                u,
                transport,
            );
            Some((s.dir, s.weight))
        }
        Specular::None | Specular::Glossy { .. } => None,
    }
}

/// The uniform number for step `step` of the chain keyed by `key`.
#[inline]
pub(crate) fn chain_unit(key: u64, step: u32) -> f32 {
    unit2(hash3(key, u64::from(step), FRESNEL_SALT)).x
}

/// Traces `ray` and follows specular bounces (mirrors and glass, see
/// [`specular_bounce`]) to the first non-specular hit, multiplying `throughput` by each
/// bounce's factor. `transport` says whether the path carries radiance or flux (see
/// [`crate::scene::dielectric`]); `key` seeds the glass decisions (callers derive it from their
/// pixel, pass or light path). Returns that hit and the ray that reached it; `None` if the
/// ray escapes or the chain is longer than [`MAX_MIRROR_CHAIN`].
pub fn follow_specular(
    scene: &Scene,
    ray: Ray,
    throughput: &mut Vec3,
    transport: Transport,
    key: u64,
) -> Option<(SurfaceHit, Ray)> {
    follow_specular_from(scene, ray, throughput, transport, key, 0)
}

/// [`follow_specular`] with the first `done` steps of the chain already taken (a caller that
/// made the first bounce itself continues the same chain of decisions).
pub(crate) fn follow_specular_from(
    scene: &Scene,
    ray: Ray,
    throughput: &mut Vec3,
    transport: Transport,
    key: u64,
    done: u32,
) -> Option<(SurfaceHit, Ray)> {
    follow_specular_counted(scene, ray, throughput, transport, key, done).map(|(h, r, _)| (h, r))
}

/// [`follow_specular_from`], also returning how many specular bounces the whole chain made
/// (the `done` ones included).
pub(crate) fn follow_specular_counted(
    scene: &Scene,
    ray: Ray,
    throughput: &mut Vec3,
    transport: Transport,
    key: u64,
    done: u32,
) -> Option<(SurfaceHit, Ray, u32)> {
    follow_specular_traced(scene, ray, throughput, transport, key, done)
        .map(|(h, r, c)| (h, r, c.bounces))
}

/// What a specular chain went through before its non-specular end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chain {
    /// Specular bounces made (0: the ray hit a non-specular surface straight away).
    pub bounces: u32,
    /// The triangle of the first specular bounce this call made (`None` without one).
    pub first: Option<u32>,
    /// Whether every bounce was off an ideal mirror (no glass).
    pub mirrors_only: bool,
}

/// [`follow_specular_counted`], with what the chain went through.
pub(crate) fn follow_specular_traced(
    scene: &Scene,
    mut ray: Ray,
    throughput: &mut Vec3,
    transport: Transport,
    key: u64,
    done: u32,
) -> Option<(SurfaceHit, Ray, Chain)> {
    let eps = scene.ray_epsilon();
    let mut chain = Chain {
        bounces: done,
        first: None,
        mirrors_only: true,
    };
    for step in done..=MAX_MIRROR_CHAIN {
        let hit = scene.intersect(&ray, f32::INFINITY)?;
        let specular = &scene.material(hit.material).specular;
        let glass = matches!(specular, Specular::Dielectric { .. });
        let u = if glass { chain_unit(key, step) } else { 0.0 };
        let Some((dir, weight)) = specular_bounce(specular, &hit, ray.dir, u, transport) else {
            chain.bounces = step;
            return Some((hit, ray, chain));
        };
        chain.first = chain.first.or(Some(hit.triangle));
        chain.mirrors_only &= !glass;
        *throughput *= weight;
        ray = Ray::new(offset_origin(hit.position, hit.normal, dir, eps), dir);
    }
    None
}
