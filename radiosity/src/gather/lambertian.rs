//! The CPU gatherer of Lambertian scenes (the fast path): every camera ray's first hit gathers
//! the light of its pass's VPL slice (shadow ray, Lambertian BRDF, clamped geometry term), and
//! the luminaire is seen directly. It interleaves ([`super::interleave`]) and compensates the
//! clamp ([`super::compensation`]).

use super::accumulation::RowStats;
use super::compensation::compensate_diffuse;
use super::interleave::{
    FilterPixel, filter_pixels, on_one_plane, pixel_subset, subset_owners, subset_shift,
    subset_slices,
};
use super::offsets::SubPixel;
use super::unshadowed::{UnshadowedPass, unshadowed_passes};
use super::vpl_sum::{GatherVpl, gather_point};
use super::{Accumulation, Capabilities, GatherSettings, Gatherer, Job, Materials, Progress};
use crate::error::Result;
use crate::scene::camera::CameraFrame;
use crate::scene::geometry::mean3;
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;

/// The CPU gatherer of Lambertian scenes.
///
/// ```
/// use radiosity::gather::{self, LambertianGather};
/// use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig { walk: WalkSettings { paths: 32, ..Default::default() }, ..Default::default() };
/// cfg.gather.width = 8;
/// cfg.gather.height = 8;
/// cfg.gather.passes = 4;
/// let vpls = walk(&scene, &cfg)?;
/// let acc = gather::run(&mut LambertianGather, &scene, &vpls, &cfg.gather, &|_| {})?;
/// assert!(acc.is_complete() && acc.image().is_finite());
/// # Ok::<(), radiosity::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LambertianGather;

impl Gatherer for LambertianGather {
    fn name(&self) -> &'static str {
        "cpu-lambertian"
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            materials: Materials::Lambertian,
            compensation: true,
            interleave: true,
            interleave_specular: false,
            stratified: true,
        }
    }

    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation> {
        gather(job, progress, Terms::All)
    }
}

/// What a Lambertian gather adds up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Terms {
    /// The VPL sums, the emission seen directly and the compensation.
    All,
    /// Only the Kollig–Keller compensation, for a gatherer that sums the VPLs elsewhere (the
    /// GPU): the same camera rays, subsets and filter as [`Terms::All`], so that the two
    /// parts add up to the whole.
    Compensation,
}

/// The Kollig–Keller compensation of the clamp alone, as [`LambertianGather`] computes it
/// (same camera rays, interleaving subsets and filter): the accumulation holds the
/// compensation in `vpl_sum`, no emission and no kept or clamped energy, so that it adds to
/// an uncompensated gather of the same VPLs and settings. Shadow rays are those of the
/// compensation paths.
pub(crate) fn gather_compensation(job: &Job, progress: Progress) -> Result<Accumulation> {
    gather(job, progress, Terms::Compensation)
}

/// Per pass and interleaving subset: the VPLs of the range, and whether this part of a
/// VPL-range split owns the subset's emission term.
struct Subsets {
    slices: Vec<Vec<Vec<GatherVpl>>>,
    /// The compensation's emission term (a compensation path that lands on the luminaire) is
    /// not a sum over VPLs: exactly one part of a VPL-range split must add it for each subset,
    /// or merged parts would count it once per part. The part holding the subset's first VPL
    /// (in walk order) owns it; a subset without VPLs belongs to the part at 0.
    owns_emission: Vec<Vec<bool>>,
    /// Every pass's VPLs for the filter's control variate (empty without interleaving or
    /// when only the compensation is gathered).
    unshadowed: Vec<UnshadowedPass>,
}

impl Subsets {
    /// Every pass's slice split into `n²` subsets ([`subset_slices`]).
    fn new(job: &Job, terms: Terms) -> Self {
        let il = job.settings.interleave as usize;
        let range = &job.range;
        let owns_emission = subset_owners(job.slicing, range, il);
        let slices = subset_slices(job.vpls, job.slicing, range, il);
        let unshadowed = if il > 1 && terms == Terms::All {
            unshadowed_passes(&slices)
        } else {
            Vec::new()
        };
        Self {
            slices,
            owns_emission,
            unshadowed,
        }
    }
}

/// What every pixel of one gather shares.
struct Shading<'a> {
    scene: &'a Scene,
    s: &'a GatherSettings,
    frame: CameraFrame,
    jitter: SubPixel,
    subsets: Subsets,
    bound: f32,
    eps: f32,
    plane_tol: f32,
    passes: usize,
    terms: Terms,
    subset_shift: u32,
}

/// Gathers the VPLs into an image. Deterministic: every pixel is computed independently in a
/// fixed order, so the result does not depend on the thread count.
fn gather(job: &Job, progress: Progress, terms: Terms) -> Result<Accumulation> {
    let (scene, s) = (job.scene, job.settings);
    let diag = scene.bounds().diagonal();
    let ctx = Shading {
        scene,
        s,
        frame: scene.camera().frame(s.width, s.height)?,
        jitter: SubPixel::new(s)?,
        subsets: Subsets::new(job, terms),
        bound: s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag)),
        eps: scene.ray_epsilon(),
        plane_tol: 1e-3 * diag,
        passes: s.passes as usize,
        terms,
        subset_shift: subset_shift(s.seed),
    };
    let il = s.interleave as usize;
    let w = s.width;
    let mut vpl_sum = vec![DVec3::ZERO; w * s.height];
    let mut emitted_sum = vec![DVec3::ZERO; w * s.height];
    let rows: Vec<(RowStats, Vec<FilterPixel>)> = vpl_sum
        .par_chunks_mut(w)
        .zip(emitted_sum.par_chunks_mut(w))
        .enumerate()
        .map(|(row, (vrow, erow))| {
            let mut geometry = Vec::with_capacity(if il > 1 { w } else { 0 });
            let mut hits = Vec::with_capacity(ctx.passes);
            let mut st = RowStats::default();
            for col in 0..w {
                let (v, e, g) = ctx.pixel(row, col, &mut hits, &mut st);
                (vrow[col], erow[col]) = (v, e);
                if il > 1 {
                    geometry.push(g);
                }
            }
            progress(1);
            (st, geometry)
        })
        .collect();
    let (stats, geometry): (Vec<_>, Vec<Vec<FilterPixel>>) = rows.into_iter().unzip();
    if il > 1 {
        let pixels: Vec<FilterPixel> = geometry.into_iter().flatten().collect();
        // The compensation-only gather (zero unshadowed sums) is filtered as the GPU's sum
        // of the same Lambertian scene is, so that the two add up to the CPU's whole filter.
        vpl_sum = filter_pixels(&vpl_sum, &pixels, w, il / 2, ctx.plane_tol);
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

impl Shading<'_> {
    /// The primary hits of every pass of pixel `(row, col)`, into `hits`: the pass's
    /// sub-pixel offset ([`SubPixel`]) applied to the pixel.
    fn primary_hits(&self, row: usize, col: usize, hits: &mut Vec<Option<SurfaceHit>>) {
        let pixel = (row * self.s.width + col) as u64;
        let shift = self.jitter.shift(pixel);
        hits.clear();
        for k in 0..self.passes {
            let off = self.jitter.offset(pixel, shift, k);
            let ray = self.frame.ray(col as f32 + off.x, row as f32 + off.y);
            hits.push(self.scene.intersect(&ray, f32::INFINITY));
        }
    }

    /// One pixel: its VPL and emitted radiance sums over the passes and what the interleaving
    /// filter needs of it; adds its energy statistics to `st`. `hits` is scratch space.
    fn pixel(
        &self,
        row: usize,
        col: usize,
        hits: &mut Vec<Option<SurfaceHit>>,
        st: &mut RowStats,
    ) -> (DVec3, DVec3, FilterPixel) {
        let (scene, s, m) = (self.scene, self.s, self.passes);
        let il = s.interleave as usize;
        let subsets = il * il;
        let pixel = (row * s.width + col) as u64;
        let mut vacc = DVec3::ZERO;
        let mut eacc = DVec3::ZERO;
        // Primary hits of every pass first: interleaving only applies to a pixel whose
        // samples all land on one plane. A pixel crossed by an edge gathers every subset
        // instead (at full cost; few pixels are), since the filter must not mix the light of
        // two surfaces.
        self.primary_hits(row, col, hits);
        let first = hits.first().copied().flatten();
        let uniform = il > 1 && on_one_plane(hits.iter(), self.plane_tol);
        let scale = if il == 1 || uniform {
            1.0
        } else {
            1.0 / subsets as f64
        };
        let compensating = s.compensate && self.bound.is_finite();
        // The filter's control variate: only a pixel that gathers one subset needs it.
        let control = uniform && self.terms == Terms::All;
        let (mut u_all, mut u_own, mut cacc) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        let mut asum = Vec3::ZERO;
        for (k, (pass, hit)) in self.subsets.slices.iter().zip(hits.iter()).enumerate() {
            let Some(hit) = hit else { continue };
            let mat = scene.material(hit.material);
            if hit.front_face && self.terms == Terms::All {
                eacc += mat.emission.as_dvec3();
            }
            asum += mat.reflectance;
            if mat.reflectance == Vec3::ZERO {
                continue;
            }
            let f = mat.reflectance / (PI * PI);
            let subset = pixel_subset(row, col, k, il, self.subset_shift);
            let own = if il == 1 || uniform {
                subset..subset + 1
            } else {
                0..subsets
            };
            if control {
                let (all, own) = self.subsets.unshadowed[k].sums(hit, f, subset, self.bound);
                u_all += all;
                u_own += own;
            }
            let owners = &self.subsets.owns_emission[k][own.clone()];
            for (slice, &owns) in pass[own.clone()].iter().zip(owners) {
                if slice.is_empty() && !(compensating && owns) {
                    continue;
                }
                let (acc, removed, nrays) = match self.terms {
                    Terms::All => {
                        gather_point(scene, hit.position, hit.normal, slice, self.bound, self.eps)
                    }
                    Terms::Compensation => (Vec3::ZERO, Vec3::ZERO, 0),
                };
                st.shadow_rays += nrays;
                // Lambertian BRDF ρ/π at x, VPL radiant intensity power·cos/π.
                let mut c = (acc * f).as_dvec3() * scale;
                st.kept += (c.x + c.y + c.z) / 3.0;
                st.clamped += f64::from(mean3(removed * f)) * scale;
                if compensating {
                    let (comp, nrays) = compensate_diffuse(
                        scene,
                        hit,
                        slice,
                        self.bound,
                        self.eps,
                        m,
                        owns,
                        [s.seed, pixel, k as u64],
                    );
                    st.shadow_rays += nrays;
                    let comp = comp.as_dvec3() * scale;
                    st.compensated += (comp.x + comp.y + comp.z) / 3.0;
                    c += comp;
                    cacc += comp;
                }
                vacc += c;
            }
        }
        let surface = first.filter(|_| uniform).map(|f| (f.position, f.normal));
        let geometry = FilterPixel {
            albedo: asum,
            surface,
            all: u_all,
            own: u_own,
            compensation: cacc,
        };
        (vacc, eacc, geometry)
    }
}
