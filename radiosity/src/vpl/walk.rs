//! Phase 1 of Instant Radiosity: Keller's quasi-random walk, which turns the light leaving the
//! luminaires into a set of virtual point lights (VPLs).
//!
//! Path `i` starts on a luminaire at the point given by coordinates 0 and 1 of point `i` of a
//! (quasi-)random sequence (area sampling, light chosen by power); after `j` bounces it leaves in
//! the cosine-weighted direction given by coordinates `2j+2` and `2j+3`. With a Halton sequence
//! these are the bases `p_{2j+2}, p_{2j+3}` of the paper. Every vertex stores a VPL.
//!
//! Glossy surfaces sample their BRDF ([`crate::scene::brdf::Brdf::sample`], from the same two
//! coordinates) and their VPLs keep the incoming flux and direction; ideal mirrors leave no VPL:
//! the path is reflected on (its flux times the mirror's reflectance) without using a coordinate
//! or a depth, up to [`crate::trace::specular_chain::MAX_MIRROR_CHAIN`] mirrors in a row (Keller's treatment).
//! Glass is passed through the same way, reflected or refracted by the Fresnel probability
//! ([`crate::scene::dielectric`]); the flux a path carries is multiplied by the glass's tint on a
//! refraction and not rescaled by `η²` (flux, unlike radiance, is not concentrated by
//! refraction). That choice draws from a hash of the bounce's two sequence coordinates and the
//! path index rather than from further dimensions, so the walk keeps two dimensions per
//! bounce and independent random walks make independent choices.
//!
//! *Fractional absorption* (Keller 1997, §3): instead of Russian roulette, of `N` paths exactly
//! `N_j = ⌊N·ρ̄^j⌋` reach bounce `j` — the paths with the lowest indices, so every depth uses a
//! prefix of the sequence — and the power of a depth-`j` VPL is divided by `N_j` rather than `N`.
//! Deep bounces therefore cost what they contribute, and the estimate stays unbiased whatever
//! `ρ̄` is; `ρ̄` only moves work between depths.

use crate::RenderConfig;
use crate::error::{Error, Result};
use crate::scene::geometry::{Frame, Ray, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use crate::trace::specular_chain::{Chain, follow_specular_traced};
use crate::vpl::{Vpl, VplSet};
use glam::{Vec2, Vec3};
use sampling::{Sequence, SequenceOptions, build_sequence};
use std::f32::consts::PI;

/// Settings of the walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSettings {
    /// Number of light paths `N` (the number of depth-0 VPLs).
    pub paths: u32,
    /// Largest number of reflections (`None`: until fractional absorption leaves no path).
    pub max_bounces: Option<u32>,
    /// Keller's `ρ̄`, the fraction of paths continuing at each bounce (`None`: the scene's
    /// area-weighted mean reflectance).
    pub absorption: Option<f32>,
}

impl Default for WalkSettings {
    fn default() -> Self {
        Self {
            paths: 1024,
            max_bounces: None,
            absorption: None,
        }
    }
}

/// `N_j = ⌊N·ρ̄^j⌋` for `j = 0, 1, …` while positive (and `j ≤ max_bounces`), computed as in
/// Keller's listing by repeated multiplication.
///
/// ```
/// assert_eq!(radiosity::vpl::depth_counts(100, 0.5, None), vec![100, 50, 25, 12, 6, 3, 1]);
/// assert_eq!(radiosity::vpl::depth_counts(100, 0.5, Some(2)), vec![100, 50, 25]);
/// ```
pub fn depth_counts(paths: u32, absorption: f32, max_bounces: Option<u32>) -> Vec<u64> {
    let mut out = Vec::new();
    let mut start = f64::from(paths);
    let cap = max_bounces.map_or(usize::MAX, |b| b as usize);
    while out.len() <= cap {
        let n = start.floor() as u64;
        if n == 0 {
            break;
        }
        out.push(n);
        start *= f64::from(absorption);
    }
    out
}

/// Number of sequence dimensions the walk needs: 2 for the light point, 2 per bounce.
pub fn walk_dims(depth_counts: &[u64]) -> usize {
    2 * depth_counts.len().max(1)
}

/// Checks the walk settings against the scene and returns the `ρ̄` to use.
///
/// A given `ρ̄` must lie in `[0, 1)`: it is the fraction of paths continued at each bounce, and
/// at 1 or more fractional absorption would never end. `0` continues none: direct light only,
/// as `max_bounces = Some(0)`. Without one, `ρ̄` is the scene's mean reflectance, which is `0`
/// for a scene whose surfaces all are black (or that holds only its luminaires): such a scene
/// has no indirect light, so the walk then makes only the luminaire VPLs and the render is its
/// direct light, which is the right image (`ir render` says so in a note).
pub fn resolve_absorption(scene: &Scene, s: &WalkSettings) -> Result<f32> {
    if s.paths == 0 {
        return Err(Error::InvalidSetting {
            name: "paths",
            reason: "the number of light paths must be at least 1".into(),
        });
    }
    let in_range = |rho: f32| (0.0..1.0).contains(&rho);
    match s.absorption {
        Some(rho) if !in_range(rho) => Err(Error::InvalidSetting {
            name: "absorption",
            reason: format!(
                "ρ̄ = {rho} is out of range: it is the fraction of light paths continued at each \
                 bounce and must lie in [0, 1) (0: direct light only)"
            ),
        }),
        Some(rho) => Ok(rho),
        None => {
            let rho = scene.average_reflectivity();
            // Material validation keeps every reflectance in [0, 1), so the area-weighted
            // mean is too; this guards the arithmetic of that mean.
            if in_range(rho) {
                Ok(rho)
            } else {
                Err(Error::InvalidSetting {
                    name: "absorption",
                    reason: format!(
                        "the scene's mean reflectance {rho} is not in [0, 1); give ρ̄ explicitly"
                    ),
                })
            }
        }
    }
}

/// The note of a walk whose `ρ̄` is the scene's mean reflectance and is 0: only the luminaire
/// VPLs, so the render is the direct light (`None` for any other walk).
pub fn direct_only_note(plan: &WalkPlan, s: &WalkSettings) -> Option<String> {
    (s.absorption.is_none() && plan.absorption == 0.0).then(|| {
        "the scene reflects no light (mean reflectance 0): the render is its direct light, from \
         the luminaire VPLs only"
            .to_string()
    })
}

/// The walk's plan, worked out once per render from the scene and the walk settings: Keller's
/// `ρ̄` and the per-depth path counts `N_j` (hence the sequence's dimensions and the number of
/// VPLs at most). The memory check, the walk and the studies all read it.
///
/// ```
/// use radiosity::vpl::{WalkPlan, WalkSettings};
/// let scene = radiosity::cornell_box().unwrap();
/// let plan = WalkPlan::new(&scene, &WalkSettings { paths: 100, absorption: Some(0.5), ..Default::default() }).unwrap();
/// assert_eq!(plan.depth_counts, [100, 50, 25, 12, 6, 3, 1]);
/// assert_eq!((plan.dims(), plan.max_vpls()), (14, 197));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct WalkPlan {
    /// The `ρ̄` used (the setting, else the scene's mean reflectance).
    pub absorption: f32,
    /// `N_j` for `j = 0, 1, …` ([`depth_counts`]).
    pub depth_counts: Vec<u64>,
}

impl WalkPlan {
    /// Checks the walk settings against the scene and plans the walk.
    pub fn new(scene: &Scene, s: &WalkSettings) -> Result<Self> {
        let absorption = resolve_absorption(scene, s)?;
        Ok(Self {
            absorption,
            depth_counts: depth_counts(s.paths, absorption, s.max_bounces),
        })
    }

    /// Number of sequence dimensions the walk needs ([`walk_dims`]).
    pub fn dims(&self) -> usize {
        walk_dims(&self.depth_counts)
    }

    /// Number of light paths `N` (`N_0`).
    pub fn paths(&self) -> u64 {
        self.depth_counts.first().copied().unwrap_or(0)
    }

    /// The number of VPLs if no path escapes, `Σ_j N_j` (an upper bound).
    pub fn max_vpls(&self) -> u64 {
        self.depth_counts.iter().sum()
    }
}

/// Runs the quasi-random walk with the points of `seq` (which needs at least
/// [`walk_dims`] dimensions) and returns the VPLs.
///
/// ```
/// use radiosity::vpl::{generate_vpls, WalkPlan, WalkSettings};
/// let scene = radiosity::cornell_box().unwrap();
/// let plan = WalkPlan::new(&scene, &WalkSettings { paths: 64, ..Default::default() }).unwrap();
/// let seq = sampling::Halton::new(plan.dims()).unwrap();
/// let set = generate_vpls(&scene, &seq, &plan).unwrap();
/// // Every path leaves a VPL on the light; the first bounce power can only be smaller.
/// let p = set.power_by_depth();
/// assert!(((p[0] - scene.lights().power()) / scene.lights().power()).abs().max_element() < 1e-5);
/// assert!(p[1].x < p[0].x);
/// ```
pub fn generate_vpls(scene: &Scene, seq: &dyn Sequence, plan: &WalkPlan) -> Result<VplSet> {
    let absorption = plan.absorption;
    let counts = &plan.depth_counts;
    let dims = plan.dims();
    if seq.dims() < dims {
        return Err(Error::InvalidSetting {
            name: "sequence",
            reason: format!(
                "the walk needs {dims} dimensions but the sequence has {}",
                seq.dims()
            ),
        });
    }
    let total = plan.max_vpls();
    let paths = plan.paths();
    let mut vpls = Vec::new();
    // A typed error rather than an aborting allocation failure for absurd path counts.
    usize::try_from(total)
        .ok()
        .and_then(|n| vpls.try_reserve_exact(n).ok())
        .ok_or_else(|| Error::InvalidSetting {
            name: "paths",
            reason: format!("the walk's {total} VPLs ({paths} paths) do not fit in memory"),
        })?;
    let divisors: Vec<f32> = counts.iter().map(|&n| n as f32).collect();
    let specular = scene.has_specular();
    for i in 0..paths {
        // Depth of path i: the deepest j with i < N_j (the counts decrease, so a prefix).
        let depth = counts.iter().take_while(|&&n| i < n).count() - 1;
        let path = PathSpec {
            key: i,
            index: i as u32,
            bounces: depth,
            divisors: &divisors,
            specular,
            aim: None,
        };
        trace_path(scene, &|d| seq.sample_f32(i, d), &path, &mut vpls);
    }
    Ok(VplSet {
        vpls,
        depth_counts: counts.clone(),
        absorption,
    })
}

/// Builds the walk's sequence (with as many dimensions as the walk needs) and runs Phase 1.
pub fn walk(scene: &Scene, config: &RenderConfig) -> Result<VplSet> {
    walk_planned(scene, config, &WalkPlan::new(scene, &config.walk)?)
}

/// [`walk`] with the plan already worked out (it must be `WalkPlan::new(scene, &config.walk)`;
/// a caller that checked the plan, e.g. for memory, walks without planning again).
pub fn walk_planned(scene: &Scene, config: &RenderConfig, plan: &WalkPlan) -> Result<VplSet> {
    // Skip point 0: for the unscrambled sequences it is the origin, which starts path 0 exactly
    // on a luminaire vertex and sends it along the luminaire's edge lines, where it can slip
    // between faces that meet there (a measure-zero start that a sequence hits by design).
    let opts = SequenceOptions {
        seed: config.seed,
        skip: 1,
        count: Some(plan.paths() + 1),
    };
    let seq = build_sequence(config.sequence, plan.dims(), &opts)?;
    generate_vpls(scene, seq.as_ref(), plan)
}

/// What [`trace_path`] needs besides the coordinates: one light path's identity and weights.
pub(crate) struct PathSpec<'a> {
    /// Mixed into the hash that makes a glass's reflect-or-refract choice (with the bounce's
    /// coordinates), so independent paths make independent choices.
    pub key: u64,
    /// The path index the VPLs record.
    pub index: u32,
    /// Reflections to follow (the path stops earlier if it escapes or turns black).
    pub bounces: usize,
    /// What a depth-`j` VPL's flux is divided by (`N_j` in the walk); `bounces + 1` entries.
    pub divisors: &'a [f32],
    /// Whether the scene has mirrors or glass ([`Scene::has_specular`], asked once).
    pub specular: bool,
    /// How the first segment leaves the luminaire: cosine-distributed (`None`, the walk) or
    /// partly aimed at the specular surfaces (the caustic photon walk).
    pub aim: Option<&'a crate::vpl::emission_aim::EmissionAim>,
}

/// Where [`trace_path`] puts what a light path finds: the walk keeps its VPLs; the caustic
/// photon walk ([`crate::vpl::photons`]) keeps the arrivals through specular chains.
pub(crate) trait PathSink {
    /// A VPL the path leaves.
    fn vpl(&mut self, v: Vpl);
    /// The path arriving at a non-specular surface (depth ≥ 1), before its VPL there.
    fn arrival(&mut self, _a: &Arrival) {}
}

impl PathSink for Vec<Vpl> {
    fn vpl(&mut self, v: Vpl) {
        self.push(v);
    }
}

/// A light path arriving at a non-specular surface.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Arrival {
    /// The hit (its normal on the side the light arrived from).
    pub hit: SurfaceHit,
    /// Unit direction back along the last segment.
    pub incoming: Vec3,
    /// The flux arriving, divided by the depth's divisor (as a VPL's power, before the
    /// surface's reflectance).
    pub flux: Vec3,
    /// Depth of the vertex the segment left (0: a luminaire).
    pub from_depth: u32,
    /// The specular bounces between that vertex and this hit.
    pub chain: Chain,
}

/// Traces one light path whose sequence coordinates are `coord(d)` (see the module
/// documentation for which coordinate does what) and gives its VPLs to `out`: the walk's
/// per-path step, shared with the Metropolis chain ([`crate::vpl::metropolis`]), which traces a path
/// from any point of the primary sample space, and with the caustic photon walk.
pub(crate) fn trace_path(
    scene: &Scene,
    coord: &dyn Fn(usize) -> f32,
    p: &PathSpec,
    out: &mut dyn PathSink,
) {
    let eps = scene.ray_epsilon();
    let (i, depth, specular) = (p.key, p.bounces, p.specular);
    let ls = scene.lights().sample(Vec2::new(coord(0), coord(1)));
    // β: the flux this path carries, π·Le/pdf; E[β] = Φ, the luminaires' flux.
    let mut beta = PI * ls.emission / ls.pdf_area;
    let mut pos = ls.position;
    let mut normal = ls.normal;
    // On a glossy vertex: the flux that arrived, its direction and the BRDF to sample.
    let mut glossy: Option<(Vec3, Vec3, crate::scene::brdf::Brdf)> = None;
    out.vpl(Vpl {
        position: pos,
        normal,
        incoming: Vec3::ZERO,
        power: beta / p.divisors[0],
        incident: Vec3::ZERO,
        material: scene.triangle_material(ls.triangle as usize),
        path: p.index,
        depth: 0,
    });
    for j in 0..depth {
        let u = Vec2::new(coord(2 * j + 2), coord(2 * j + 3));
        let aim = if j == 0 { p.aim } else { None };
        let dir = match (glossy, aim) {
            (None, Some(aim)) => {
                let Some((dir, factor)) = aim.sample(pos, normal, u) else {
                    break; // aimed below the luminaire's face: no light leaves that way
                };
                beta *= factor;
                dir
            }
            (Some((incident, incoming, brdf)), _) => {
                let Some(s) = brdf.sample(normal, incoming, u) else {
                    break; // sampled below the horizon: the path carries nothing on
                };
                beta = incident * s.weight;
                s.dir
            }
            // Cosine sampling cancels the cosine and π of the Lambertian BRDF, so the
            // flux only picks up the reflectance at the next vertex.
            (None, None) => {
                Frame::from_normal(normal).to_world(sampling::warp::cosine_hemisphere_f32(u))
            }
        };
        let ray = Ray::new(offset_origin(pos, normal, dir, eps), dir);
        let straight = Chain {
            bounces: 0,
            first: None,
            mirrors_only: true,
        };
        let hit = if specular {
            let key = crate::hash::hash3(
                u64::from(u.x.to_bits()) << 32 | u64::from(u.y.to_bits()),
                i,
                j as u64,
            );
            let flux = crate::scene::dielectric::Transport::Flux;
            follow_specular_traced(scene, ray, &mut beta, flux, key, 0)
                .map(|(h, r, c)| (h, r.dir, c))
        } else {
            scene
                .intersect(&ray, f32::INFINITY)
                .map(|h| (h, dir, straight))
        };
        let Some((hit, last_dir, chain)) = hit else {
            break; // escaped through the open side: contributes nothing further
        };
        let incident = beta;
        let n_j = p.divisors[j + 1];
        out.arrival(&Arrival {
            hit,
            incoming: -last_dir.normalize(),
            flux: incident / n_j,
            from_depth: j as u32,
            chain,
        });
        let mat = scene.material(hit.material);
        beta *= mat.reflectance;
        pos = hit.position;
        normal = hit.normal;
        let power = beta / n_j;
        let brdf = mat.brdf();
        glossy = brdf.is_glossy().then(|| (incident, -last_dir, brdf));
        out.vpl(Vpl {
            position: pos,
            normal,
            incoming: -last_dir,
            power,
            incident: if glossy.is_some() {
                incident / n_j
            } else {
                Vec3::ZERO
            },
            material: hit.material,
            path: p.index,
            depth: j as u32 + 1,
        });
        if beta == Vec3::ZERO && glossy.is_none_or(|(f, _, _)| f == Vec3::ZERO) {
            break; // a black surface ends the path (its VPLs would carry nothing)
        }
    }
}
