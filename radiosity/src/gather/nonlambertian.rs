//! The CPU gatherer for scenes beyond Lambertian: glossy BRDFs at both ends of every VPL
//! connection and specular chains (ideal mirrors and glass). [`crate::gather::cpu_for`] picks
//! it only for a scene with a glossy, mirror or glass material; Lambertian scenes keep [`super::LambertianGather`] (which
//! gives the same image, up to float rounding: `tests/radiosity/materials.rs` checks it).
//!
//! Per camera ray and pass:
//! * the ray follows mirror reflections (throughput × the mirror's reflectance) and glass
//!   interfaces (reflected or refracted by the Fresnel probability, throughput × the tint and
//!   `1/η²` per refraction: camera paths carry radiance, see [`crate::scene::dielectric`]), at most
//!   [`crate::trace::specular_chain::MAX_MIRROR_CHAIN`] in a row, to the first diffuse or glossy hit `x`;
//! * every VPL `v` of the pass's slice contributes `f_x(ω_v, ω_o) · I_v · min(G, bound) · V`,
//!   with `I_v = power/π + incident · f_s,v(ω_in,v, −ω_v)`: the VPL's own glossy lobe evaluated
//!   towards `x` ("delayed last BRDF evaluation");
//! * the light the clamp removed is added back by Kollig–Keller compensation, as in the
//!   Lambertian gatherer but with BRDF-sampled rays and `f·cos/pdf` weights;
//! * with mirrors or glass in the scene, the light that arrives at `x` through a specular
//!   chain (which no straight shadow ray to a VPL can carry: glass occludes shadow rays, as a
//!   mirror does) — the luminaire and the room seen in a mirror or through glass, and their
//!   caustics — comes from the caustic photons ([`crate::vpl::photons`]), gathered with a
//!   radius that shrinks from pass to pass ([`super::caustics`]); light with several such
//!   specular detours is counted too, since the photon walk carries it;
//! * the luminaire's direct light via one planar mirror is not left to the photons: every
//!   depth-0 VPL (on a luminaire) of the pass has a virtual image in each ideal-mirror
//!   triangle, shaded as a VPL with visibility through the reflection point
//!   ([`crate::trace::mirror_images`]), and the photon walk leaves out the photons those
//!   images carry. This turns the speckled caustic of the luminaire's reflection into smooth
//!   light.
//!
//! In scenes without glossy lobes it interleaves as the Lambertian gatherer does
//! ([`super::interleave`]): a pixel whose camera rays all meet one Lambertian plane directly
//! gathers one VPL subset per pass, and the filter with its control variate averages what the
//! shadow rays removed; pixels seen through mirrors or glass, or crossed by an edge, gather
//! every VPL. The mirror images and the photons are added after the filter. Glossy scenes do
//! not interleave: their [`Capabilities`] say so, and [`super::fit`] runs them with
//! `interleave = 1`.

use super::caustics::{Caustics, Progressive};
use super::compensation::compensate_brdf;
use super::interleave::{
    FilterPixel, filter_pixels, on_one_plane, pixel_subset, subset_owners, subset_shift,
    subset_slices,
};
use super::offsets::SubPixel;
use super::unshadowed::{UnshadowedPass, unshadowed_passes};
use super::vpl_sum::{ShadeVpl, shade_point};
use super::{Accumulation, Capabilities, GatherSettings, Gatherer, Job, Materials, Progress};
use crate::error::Result;
use crate::gather::accumulation::RowStats;
use crate::hash::hash3;
use crate::scene::brdf::{Specular, reflect};
use crate::scene::camera::CameraFrame;
use crate::scene::dielectric::Transport;
use crate::scene::dielectric::fresnel;
use crate::scene::geometry::mean3;
use crate::scene::geometry::{Ray, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use crate::trace::mirror_images::MirrorImages;
use crate::trace::specular_chain::{chain_unit, follow_specular_counted, specular_bounce};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Salt of the camera chains' glass decisions (ASCII "camchain").
const CAMERA_CHAIN_SALT: u64 = 0x6361_6d63_6861_696e;

/// Which parts of the general shading loop run (each is skipped where the scene does not
/// need it; the bench switches them to measure what a skip saves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadeOptions {
    /// Follow camera rays through mirrors and glass and gather the caustic photons at each hit.
    pub specular_chains: bool,
    /// Interleave the VPL sums at first hits on Lambertian surfaces (interleaved sampling,
    /// [`crate::GatherSettings::interleave`]);
    /// only for scenes without glossy lobes, whose VPLs the filter's control variate knows.
    pub interleave: bool,
}

impl ShadeOptions {
    /// What `scene` needs: specular chains only if it has a mirror or glass; interleaving
    /// where it has no glossy material.
    pub fn for_scene(scene: &Scene) -> Self {
        Self {
            specular_chains: scene.has_specular(),
            interleave: !scene.has_glossy(),
        }
    }
}

/// The CPU gatherer for any material (glossy lobes, mirror and glass chains; see the module).
///
/// ```
/// use radiosity::gather::{self, GeneralGather};
/// use radiosity::{RenderConfig, WalkSettings, walk};
/// let scene = radiosity::scene::cornell::cornell_variant("cornell-mirror")?;
/// let mut cfg = RenderConfig { walk: WalkSettings { paths: 32, ..Default::default() }, ..Default::default() };
/// cfg.gather.width = 8;
/// cfg.gather.height = 8;
/// cfg.gather.passes = 4;
/// cfg.gather.interleave = 1; // this gatherer does not interleave
/// let vpls = walk(&scene, &cfg)?;
/// let acc = gather::run(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &cfg.gather, &|_| {})?;
/// assert!(acc.image().is_finite());
/// # Ok::<(), radiosity::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeneralGather {
    /// Which parts of the shading loop run.
    pub options: ShadeOptions,
}

impl GeneralGather {
    /// The gatherer with the parts `scene` needs.
    pub fn for_scene(scene: &Scene) -> Self {
        Self {
            options: ShadeOptions::for_scene(scene),
        }
    }
}

impl Gatherer for GeneralGather {
    fn name(&self) -> &'static str {
        "cpu-general"
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            materials: Materials::All,
            compensation: true,
            interleave: self.options.interleave,
            interleave_specular: self.options.interleave,
            stratified: true,
        }
    }

    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation> {
        gather(self.options, job, progress, Terms::All)
    }
}

/// What a general gather adds up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Terms {
    /// The whole render.
    All,
    /// All but what a rasteriser of the camera's first hits gives (the GPU's share): the
    /// VPL sums and the emission where the camera ray's first hit is not specular are left
    /// out; the compensation everywhere, and with mirrors or glass the light past a camera
    /// chain's specular bounces, the luminaires' mirror images and the caustic photons, stay.
    BeyondFirstHits,
}

/// What [`GeneralGather`] adds beyond the camera's first hits (same camera rays, chains,
/// BRDF-sampled paths and keys), for a gatherer that sums the VPLs at those hits elsewhere
/// (the GPU): without mirrors or glass, the compensation alone. Its accumulation adds to the
/// other gatherer's uncompensated first-hit gather of the same VPLs and settings to give the
/// whole render.
pub(crate) fn gather_beyond_first_hits(job: &Job, progress: Progress) -> Result<Accumulation> {
    gather(
        ShadeOptions::for_scene(job.scene),
        job,
        progress,
        Terms::BeyondFirstHits,
    )
}

/// The general gather of `terms`.
fn gather(
    options: ShadeOptions,
    job: &Job,
    progress: Progress,
    terms: Terms,
) -> Result<Accumulation> {
    let chains = options.specular_chains;
    let mirrors = if chains {
        MirrorImages::worth_it(job.scene)
    } else {
        MirrorImages::default()
    };
    let mut slices = Slices::new(job, !mirrors.is_empty());
    // Interleaving needs the whole render's first hits (the GPU's share has them elsewhere).
    let il = if options.interleave && terms == Terms::All {
        job.settings.interleave as usize
    } else {
        1
    };
    if il > 1 {
        slices.interleave(job, il);
    }
    // The photons are not a sum over the range's VPLs: the part at the start of the walk
    // adds them, over all passes (their radius shrinks from pass to pass).
    let s = job.settings;
    let frame = job.scene.camera().frame(s.width, s.height)?;
    let caustics = if chains && job.range.start == 0 {
        Caustics::trace(job, &mirrors, frame.pixel_angle())?
    } else {
        None
    };
    let diag = job.scene.bounds().diagonal();
    let ctx = Shading {
        scene: job.scene,
        s,
        frame,
        jitter: SubPixel::new(s)?,
        slices: &slices,
        bound: s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag)),
        eps: job.scene.ray_epsilon(),
        chains,
        mirrors,
        passes: s.passes as usize,
        terms,
        caustics: caustics.as_ref(),
        il,
        plane_tol: 1e-3 * diag,
        subset_shift: subset_shift(s.seed),
    };
    let w = s.width;
    let n = w * s.height;
    let mut vpl_sum = vec![DVec3::ZERO; n];
    let mut emitted_sum = vec![DVec3::ZERO; n];
    let mut extra = vec![DVec3::ZERO; n];
    let mut filter = vec![FilterPixel::default(); n];
    let stats: Vec<RowStats> = vpl_sum
        .par_chunks_mut(w)
        .zip(emitted_sum.par_chunks_mut(w))
        .zip(extra.par_chunks_mut(w))
        .zip(filter.par_chunks_mut(w))
        .enumerate()
        .map(|(row, (((vrow, erow), xrow), frow))| {
            let mut st = RowStats::default();
            let mut ends = Vec::with_capacity(ctx.passes);
            for col in 0..w {
                let p = ctx.pixel(row, col, &mut ends, &mut st);
                (vrow[col], erow[col], xrow[col], frow[col]) =
                    (p.light, p.emitted, p.extra, p.filter);
            }
            progress(1);
            st
        })
        .collect();
    if il > 1 {
        vpl_sum = filter_pixels(&vpl_sum, &filter, w, il / 2, ctx.plane_tol);
    }
    for (v, x) in vpl_sum.iter_mut().zip(&extra) {
        *v += *x;
    }
    Ok(Accumulation::from_rows(
        s,
        job.range.clone(),
        job.vpls.vpls.len(),
        vpl_sum,
        emitted_sum,
        &stats,
    ))
}

/// The VPLs of the range, per pass, as the loop reads them, and which passes' emission terms
/// this part of a VPL-range split adds.
struct Slices {
    slices: Vec<Vec<ShadeVpl>>,
    /// The emission terms of compensation are not sums over VPLs:
    /// one part of a VPL-range split adds them per pass, the part holding the pass's first
    /// shaded VPL, or the part at 0 for a pass without any.
    owns_emission: Vec<bool>,
    /// Per pass, the depth-0 VPLs (on the luminaires) as `(position, normal, power)`, whose
    /// virtual images in the planar mirrors are shaded as VPLs too (empty without mirrors).
    images: Vec<Vec<(Vec3, Vec3, Vec3)>>,
    /// With interleaving: per pass, the slice split into `il²` subsets (powers scaled by
    /// `il²`, [`subset_slices`]), which part owns each subset's emission terms, and every
    /// pass's VPLs for the filter's control variate (all empty without).
    subsets: Vec<Vec<Vec<ShadeVpl>>>,
    subset_owns: Vec<Vec<bool>>,
    unshadowed: Vec<UnshadowedPass>,
}

impl Slices {
    /// The subsets of interleaving with tile side `il` (see the fields).
    fn interleave(&mut self, job: &Job, il: usize) {
        let gather = subset_slices(job.vpls, job.slicing, &job.range, il);
        self.subset_owns = subset_owners(job.slicing, &job.range, il);
        self.subsets = gather
            .iter()
            .map(|pass| {
                pass.iter()
                    .map(|sub| sub.iter().map(ShadeVpl::from).collect())
                    .collect()
            })
            .collect();
        self.unshadowed = unshadowed_passes(&gather);
    }

    fn new(job: &Job, mirrors: bool) -> Self {
        let (scene, vpls, range) = (job.scene, job.vpls, &job.range);
        let shaded = |v: &crate::vpl::Vpl| v.power != Vec3::ZERO || v.incident != Vec3::ZERO;
        let m = job.slicing.passes();
        let mut slices: Vec<Vec<ShadeVpl>> = vec![Vec::new(); m];
        let mut owns_emission = vec![range.start == 0; m];
        let mut images = vec![Vec::new(); m];
        for (k, pass) in job.slicing.iter() {
            if let Some(&first) = pass.iter().find(|&&i| shaded(&vpls.vpls[i as usize])) {
                owns_emission[k] = range.contains(&(first as usize));
            }
            for &i in pass {
                let v = &vpls.vpls[i as usize];
                if !range.contains(&(i as usize)) || !shaded(v) {
                    continue;
                }
                if mirrors && v.depth == 0 && v.power != Vec3::ZERO {
                    images[k].push((v.position, v.normal, v.power));
                }
                let (lobe_reflectance, lobe_exponent) =
                    v.delayed_lobe(scene).unwrap_or((Vec3::ZERO, 0.0));
                slices[k].push(ShadeVpl {
                    position: v.position,
                    normal: v.normal,
                    power: v.power,
                    incident: v.incident,
                    incoming: v.incoming,
                    lobe_reflectance,
                    lobe_exponent,
                });
            }
        }
        Self {
            slices,
            owns_emission,
            images,
            subsets: Vec::new(),
            subset_owns: Vec::new(),
            unshadowed: Vec::new(),
        }
    }
}

/// What every pixel of one gather shares.
struct Shading<'a> {
    scene: &'a Scene,
    s: &'a GatherSettings,
    frame: CameraFrame,
    jitter: SubPixel,
    slices: &'a Slices,
    bound: f32,
    eps: f32,
    chains: bool,
    /// The planar mirrors, for the luminaire VPLs' virtual images (empty: none).
    mirrors: MirrorImages,
    passes: usize,
    /// What the pixels add up.
    terms: Terms,
    /// The caustic photons (`None`: the scene has no mirror or glass, or another part of a
    /// VPL-range split adds them).
    caustics: Option<&'a Caustics>,
    /// Interleaving tile side (1: none).
    il: usize,
    plane_tol: f32,
    subset_shift: u32,
}

/// One pixel's sums over the passes.
struct PixelSums {
    /// The VPL sums and the compensation (what the interleaving filter averages).
    light: DVec3,
    /// The mirror images and the photons (added after the filter).
    extra: DVec3,
    emitted: DVec3,
    filter: FilterPixel,
}

/// One pass's camera chain: its non-specular end, the ray that reached it, the chain's
/// bounces, whether the end's emission counts, and the chain's throughput.
type CameraEnd = Option<(SurfaceHit, Ray, u32, bool, Vec3)>;

impl Shading<'_> {
    /// The camera chains of every pass of pixel `(row, col)` into `ends`; the emission seen
    /// by the split at a first glass surface is added to `emitted`.
    fn camera_ends(&self, row: usize, col: usize, ends: &mut Vec<CameraEnd>, emitted: &mut DVec3) {
        let (scene, s) = (self.scene, self.s);
        let pixel = (row * s.width + col) as u64;
        let shift = self.jitter.shift(pixel);
        ends.clear();
        for k in 0..self.passes {
            let off = self.jitter.offset(pixel, shift, k);
            let ray = self.frame.ray(col as f32 + off.x, row as f32 + off.y);
            let mut thr = Vec3::ONE;
            let end = if self.chains {
                let chain = hash3(s.seed ^ CAMERA_CHAIN_SALT, pixel, k as u64);
                let c = camera_chain(scene, ray, &mut thr, chain);
                *emitted += c.reflected_emission.as_dvec3();
                c.end
            } else {
                scene
                    .intersect(&ray, f32::INFINITY)
                    .map(|h| (h, ray, 0, true))
            };
            ends.push(end.map(|(h, r, n, e)| (h, r, n, e, thr)));
        }
    }

    /// Whether the pixel gathers one interleaving subset per pass: every camera ray meets
    /// one Lambertian plane directly.
    fn gathers_one_subset(&self, ends: &[CameraEnd]) -> bool {
        let direct_lambertian = |e: &CameraEnd| match e {
            Some((h, _, 0, _, _)) if self.scene.material(h.material).brdf().is_lambertian() => {
                Some(*h)
            }
            _ => None,
        };
        self.il > 1 && on_one_plane(ends.iter().map(direct_lambertian), self.plane_tol)
    }

    /// One pixel's sums over the passes; adds its energy statistics to `st`. `ends` is
    /// scratch space.
    fn pixel(
        &self,
        row: usize,
        col: usize,
        ends: &mut Vec<CameraEnd>,
        st: &mut RowStats,
    ) -> PixelSums {
        let (scene, s, bound, eps, m) = (self.scene, self.s, self.bound, self.eps, self.passes);
        let pixel = (row * s.width + col) as u64;
        let mut out = PixelSums {
            light: DVec3::ZERO,
            extra: DVec3::ZERO,
            emitted: DVec3::ZERO,
            filter: FilterPixel::default(),
        };
        self.camera_ends(row, col, ends, &mut out.emitted);
        let one_subset = self.gathers_one_subset(ends);
        let mut progressive: Option<Progressive> = None;
        for (k, end) in ends.iter().enumerate() {
            let Some((hit, ray, bounces, count_emission, thr)) = *end else {
                continue;
            };
            let key = [s.seed, pixel, k as u64];
            // The VPL sum and the emission at a first hit are the other gatherer's share.
            let first_hit_elsewhere = self.terms == Terms::BeyondFirstHits && bounces == 0;
            let mat = scene.material(hit.material);
            if hit.front_face && count_emission && !first_hit_elsewhere {
                out.emitted += (thr * mat.emission).as_dvec3();
            }
            out.filter.albedo += mat.reflectance;
            let brdf = mat.brdf();
            if (brdf.diffuse == Vec3::ZERO && !brdf.is_glossy()) || brdf.is_specular() {
                continue;
            }
            let wo = -ray.dir.normalize();
            let (slice, owns) = if one_subset {
                let j = pixel_subset(row, col, k, self.il, self.subset_shift);
                let f = mat.reflectance / (PI * PI);
                let (all, own) = self.slices.unshadowed[k].sums(&hit, f, j, bound);
                out.filter.all += all;
                out.filter.own += own;
                (&self.slices.subsets[k][j], self.slices.subset_owns[k][j])
            } else {
                (&self.slices.slices[k], self.slices.owns_emission[k])
            };
            if !slice.is_empty() && !first_hit_elsewhere {
                let (acc, removed, n) = shade_point(scene, &hit, wo, &brdf, slice, bound, eps);
                st.shadow_rays += n;
                st.kept += f64::from(mean3(thr * acc));
                st.clamped += f64::from(mean3(thr * removed));
                out.light += (thr * acc).as_dvec3();
            }
            // The compensation also runs for an empty slice or subset whose emission term
            // this part owns (a compensation path may still reach the luminaire).
            if s.compensate && bound.is_finite() && (!slice.is_empty() || owns) {
                let (comp, n) =
                    compensate_brdf(scene, &hit, wo, brdf, slice, bound, eps, m, owns, key);
                st.shadow_rays += n;
                let comp = (thr * comp).as_dvec3();
                st.compensated += (comp.x + comp.y + comp.z) / 3.0;
                out.light += comp;
                out.filter.compensation += comp;
            }
            let images = &self.slices.images[k];
            if !images.is_empty() && !self.slices.slices[k].is_empty() {
                // Unclamped, as the photons that would carry this light otherwise:
                // the clamp's loss would need its own compensation through the mirror.
                let (acc, removed, n) = self.mirrors.point_lights(
                    scene,
                    hit.position,
                    hit.normal,
                    wo,
                    &brdf,
                    images,
                    f32::INFINITY,
                );
                st.shadow_rays += n;
                st.kept += f64::from(mean3(thr * acc));
                st.clamped += f64::from(mean3(thr * removed));
                out.extra += (thr * acc).as_dvec3();
            }
            if let Some(c) = self.caustics {
                let eye = self.frame.origin();
                let p = progressive.get_or_insert_with(|| {
                    Progressive::new(c.radius_at(eye.distance(hit.position)))
                });
                p.add(&c.grids, k, &hit, wo, &brdf, thr);
            }
        }
        if let Some(p) = progressive {
            out.extra += p.radiance();
        }
        if one_subset {
            out.filter.surface = ends[0].map(|(h, ..)| (h.position, h.normal));
        } else {
            out.filter.compensation = DVec3::ZERO;
        }
        out
    }
}

/// A camera ray's specular chain ([`camera_chain`]).
struct CameraChain {
    /// The non-specular end, the ray that reached it, the chain's bounces and whether the
    /// end's emission counts (not where the split below already counted it).
    end: Option<(SurfaceHit, Ray, u32, bool)>,
    /// The emission seen by reflection in the first glass surface, times its Fresnel
    /// reflectance and the reflected chain's throughput.
    reflected_emission: Vec3,
}

/// Follows the camera ray `ray` through mirrors and glass ([`follow_specular_counted`],
/// throughput in `thr`), splitting the emission at the first glass surface: the chain picks
/// reflection with the Fresnel probability `F` (and refraction otherwise), which leaves the
/// luminaire's reflection in a glass sphere — a small, very bright highlight — to a few
/// passes of each pixel; so the reflected chain is also traced every pass and its end's
/// emission added with the weight `F`, and where the chain itself took the reflection that
/// emission is not counted again. In expectation the two are the reflection's share
/// `F·Le` once.
fn camera_chain(scene: &Scene, ray: Ray, thr: &mut Vec3, key: u64) -> CameraChain {
    let radiance = Transport::Radiance;
    let straight = |end| CameraChain {
        end,
        reflected_emission: Vec3::ZERO,
    };
    let Some(first) = scene.intersect(&ray, f32::INFINITY) else {
        return straight(None);
    };
    let specular = &scene.material(first.material).specular;
    let eps = scene.ray_epsilon();
    let u = chain_unit(key, 0);
    let Some((dir, w)) = specular_bounce(specular, &first, ray.dir, u, radiance) else {
        return straight(Some((first, ray, 0, true)));
    };
    // The rest of the chain after the first bounce along `dir` (factor `w`), with the same
    // decisions from step 1 on whichever way it left.
    let onward = |dir: Vec3, w: Vec3, thr: &mut Vec3| {
        *thr *= w;
        let next = Ray::new(offset_origin(first.position, first.normal, dir, eps), dir);
        follow_specular_counted(scene, next, thr, radiance, key, 1)
    };
    let Specular::Dielectric { ior, .. } = *specular else {
        return straight(onward(dir, w, thr).map(|(h, r, n)| (h, r, n, true)));
    };
    let wo = -ray.dir.normalize();
    let eta = if first.front_face { ior } else { 1.0 / ior };
    let f = fresnel(first.normal.dot(wo), eta);
    let mirror_dir = reflect(wo, first.normal);
    // The reflected chain, as the chain itself continues when it reflects.
    let mut rthr = *thr;
    let reflected = onward(mirror_dir, Vec3::ONE, &mut rthr);
    let mut out = CameraChain {
        end: None,
        reflected_emission: Vec3::ZERO,
    };
    if let Some((y, _, _)) = &reflected
        && y.front_face
    {
        out.reflected_emission = f * rthr * scene.material(y.material).emission;
    }
    if dir == mirror_dir {
        *thr = rthr;
        out.end = reflected.map(|(h, r, n)| (h, r, n, false));
    } else {
        out.end = onward(dir, w, thr).map(|(h, r, n)| (h, r, n, true));
    }
    out
}
