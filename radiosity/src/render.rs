//! Phase 2 of Instant Radiosity: every camera ray's first hit gathers the light of the VPLs
//! (shadow ray, Lambertian BRDF, clamped geometry term), and the luminaire is seen directly.
//! This is the Lambertian fast path; a scene with a glossy or mirror material is handed to
//! [`crate::shade::gather_general`] (same settings, passes and accounting).
//!
//! # Passes: anti-aliasing and VPLs integrated together
//! The image is rendered in `M` passes. Pass `k` shoots one camera ray per pixel, through the
//! sub-pixel offset `k` (with [`AntiAliasing::Hammersley`], point `k` of a jittered Hammersley
//! set of `M` points, the same for the whole image: Keller's accumulation-buffer jitter), and
//! shades it with *slice* `k` of the VPLs only. Slice `k` holds, for every depth `j`, the VPLs of
//! the paths `i` with `⌊i·M/N_j⌋ = k`: a contiguous block of each depth's paths, which for a
//! low-discrepancy sequence is itself well distributed over the light and the directions.
//! The slices partition the VPL set, so the pixel value is `Σ_k Σ_{v∈slice k} c_v(x_k)`:
//! inside a surface (where `x_k` barely moves) exactly the full VPL sum, at edges the box-filtered
//! mix of the surfaces — anti-aliasing for the price of one camera ray per VPL slice, and every
//! VPL is used once per pixel.
//!
//! # Clamping
//! The geometry term `cosθx cosθy / r²` is clamped to `clamp / D²`, where `D` is the diagonal of
//! the scene's bounding box, so the bound is independent of the scene's units. The clamp removes
//! the bright splotches VPLs make on nearby surfaces (their 1/r² singularity) at the price of
//! darkening concave corners slightly; the energy it removes is counted and reported.
//!
//! # Partial renders
//! A render can be restricted to a range of VPL indices (in [`VplSet::vpls`] order). Partial
//! [`Accumulation`]s hold f64 sums, so [`Accumulation::merge`] of the parts of a VPL range
//! partition reproduces the full render (up to f64 rounding).

use crate::camera::check_resolution;
use crate::error::{Error, Result};
use crate::geometry::offset_origin;
use crate::image::Image;
use crate::scene::{Scene, SurfaceHit, mean3};
use crate::vpl::VplSet;
use glam::{DVec3, Vec2, Vec3};
use rayon::prelude::*;
use sampling::Sequence;
use std::f32::consts::PI;
use std::ops::Range;
use std::str::FromStr;

/// Default geometry-term clamp, in units of `1/D²` (`D`: scene diagonal): `G ≤ 10/D²`, i.e.
/// the clamp acts only where two facing points are closer than `D/√10 ≈ 0.32·D` (300 mm in the
/// Cornell box). With the bias compensation on (the default) the light it removes is added back
/// by short cosine-sampled paths, so a strong clamp removes the VPL splotches without darkening
/// corners. Chosen by measurement against the path-traced reference (128×128 Cornell box,
/// 2048 paths, 512-spp reference, noise-corrected relative RMSE, 64 passes): 10 gave 4.0 %,
/// 30 gave 4.9 %; stronger clamps are worse (3: 14 %, 1: 46 %), the compensation's depth
/// limit (four levels) then presumably cutting off light it should restore (not investigated).
pub const DEFAULT_CLAMP: f32 = 10.0;
/// Default number of passes (sub-pixel samples, and compensation rays per pixel). More passes
/// cost little (one camera ray and one compensation ray per pixel and pass; the VPLs are
/// split between the passes) and reduce the compensation's grain: at 2048 paths, clamp 30,
/// 16 → 64 passes took the error from 5.7 % to 4.9 % at the same gather time.
///
/// With both defaults the default 512×512 render (2048 paths) is 4.1 % from a 512-spp
/// path-traced reference (noise-corrected; 16 passes and clamp 30 gave 5.6 %): the 3 %
/// needs more light paths (at 128×128, 16 passes, clamp 30: 5.7 % at 2048 paths, 4.0 % at
/// 4096), which the gather's cost does not yet allow in a minute.
pub const DEFAULT_PASSES: u32 = 64;

/// Default interleaving tile side (see [`GatherSettings::interleave`]).
pub const DEFAULT_INTERLEAVE: u32 = 3;
/// Largest interleaving tile side.
pub const MAX_INTERLEAVE: u32 = 8;

/// How the sub-pixel positions of the passes are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AntiAliasing {
    /// Pass `k` shifts the whole image by point `k` of a jittered Hammersley set (Keller).
    #[default]
    Hammersley,
    /// Per-pixel supersampling: each pixel has its own jittered (stratified) sub-pixel grid,
    /// decorrelated from its neighbours'.
    Stratified,
    /// Every pass through the pixel centre (aliased; for comparisons).
    None,
}

impl AntiAliasing {
    /// Names accepted by [`FromStr`].
    pub const NAMES: [&'static str; 3] = ["hammersley", "stratified", "none"];

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            AntiAliasing::Hammersley => "hammersley",
            AntiAliasing::Stratified => "stratified",
            AntiAliasing::None => "none",
        }
    }
}

impl FromStr for AntiAliasing {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hammersley" => Ok(AntiAliasing::Hammersley),
            "stratified" => Ok(AntiAliasing::Stratified),
            "none" => Ok(AntiAliasing::None),
            _ => Err(Error::InvalidSetting {
                name: "aa",
                reason: format!(
                    "unknown anti-aliasing '{s}' (expected one of: {})",
                    Self::NAMES.join(", ")
                ),
            }),
        }
    }
}

/// Settings of the gathering phase.
#[derive(Clone, Debug, PartialEq)]
pub struct GatherSettings {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Number of passes `M` (sub-pixel samples, and VPL slices).
    pub passes: u32,
    /// Sub-pixel pattern.
    pub aa: AntiAliasing,
    /// Geometry-term bound in units of `1/D²`; `None` disables clamping.
    pub clamp: Option<f32>,
    /// Seed of the sub-pixel jitter.
    pub seed: u64,
    /// Render only these VPL indices (`None`: all).
    pub vpl_range: Option<Range<usize>>,
    /// Add back the light the clamp removed with Kollig & Keller's bias compensation
    /// (one cosine-sampled ray per camera hit and pass, recursing only where the clamp acts).
    pub compensate: bool,
    /// Interleaved sampling (Keller & Heidrich 2001) with a geometry-aware filter (Wald et
    /// al. 2002): with tile side `n > 1`, pixel `(x, y)` gathers only the VPL subset
    /// `(y mod n)·n + (x mod n)` of each pass (its power scaled by `n²`), and the irradiance
    /// is then averaged over the `(2⌊n/2⌋+1)²` neighbours on the same surface, whose subsets
    /// together cover every VPL. Each pixel costs `1/n²` of the shadow rays, and the light
    /// of all VPLs and `n²` times the compensation rays are averaged into it. The filter
    /// weights depend only on camera geometry, so partial renders still merge exactly.
    /// `1` turns it off. Lambertian scenes only (the general shading path ignores it).
    pub interleave: u32,
}

impl Default for GatherSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            passes: DEFAULT_PASSES,
            aa: AntiAliasing::Hammersley,
            clamp: Some(DEFAULT_CLAMP),
            seed: 0,
            vpl_range: None,
            compensate: true,
            interleave: DEFAULT_INTERLEAVE,
        }
    }
}

/// The f64 sums of a (possibly partial) render; [`Accumulation::image`] turns them into radiance.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulation {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Number of passes.
    pub passes: u32,
    /// VPL index ranges covered (sorted, disjoint).
    pub vpl_ranges: Vec<Range<usize>>,
    /// Size of the full VPL set.
    pub total_vpls: usize,
    /// Per pixel: `Σ_k Σ_{v ∈ slice k ∩ range}` VPL radiance (not divided by the passes).
    pub vpl_sum: Vec<DVec3>,
    /// Per pixel: `Σ_k` emitted radiance seen directly (divide by `passes`).
    pub emitted_sum: Vec<DVec3>,
    /// Channel-mean VPL radiance summed over pixels, after clamping.
    pub kept_energy: f64,
    /// Channel-mean VPL radiance the clamp removed, summed over pixels.
    pub clamped_energy: f64,
    /// Channel-mean radiance the bias compensation added back, summed over pixels.
    pub compensated_energy: f64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
}

impl Accumulation {
    /// The radiance image: `emitted_sum / passes + vpl_sum`.
    pub fn image(&self) -> Image {
        let inv = 1.0 / f64::from(self.passes);
        let pixels = self
            .vpl_sum
            .iter()
            .zip(&self.emitted_sum)
            .map(|(v, e)| (*v + *e * inv).as_vec3())
            .collect();
        Image {
            width: self.width,
            height: self.height,
            pixels,
        }
    }

    /// Fraction of the VPL light the clamp removed, `clamped / (kept + clamped)`.
    pub fn clamped_fraction(&self) -> f64 {
        let t = self.kept_energy + self.clamped_energy;
        if t > 0.0 {
            self.clamped_energy / t
        } else {
            0.0
        }
    }

    /// Fraction of the clamped-away light the compensation restored (≈ 1 when it works;
    /// it is a Monte Carlo estimate, so it fluctuates).
    pub fn compensated_fraction(&self) -> f64 {
        if self.clamped_energy > 0.0 {
            self.compensated_energy / self.clamped_energy
        } else {
            0.0
        }
    }

    /// Whether the VPL ranges cover the whole set `0..total_vpls`.
    pub fn is_complete(&self) -> bool {
        let mut next = 0;
        for r in &self.vpl_ranges {
            if r.start != next {
                return false;
            }
            next = r.end;
        }
        next == self.total_vpls
    }

    /// Adds partial renders of the same scene and settings with disjoint VPL ranges. The
    /// directly seen emission, which every part computes identically, is taken once.
    pub fn merge(parts: &[Accumulation]) -> Result<Accumulation> {
        let first = parts
            .first()
            .ok_or_else(|| Error::Partial("nothing to merge".into()))?;
        let mut out = first.clone();
        for p in &parts[1..] {
            if (p.width, p.height, p.passes, p.total_vpls)
                != (first.width, first.height, first.passes, first.total_vpls)
            {
                return Err(Error::Partial(format!(
                    "parts differ: {}×{}, {} passes, {} VPLs vs {}×{}, {} passes, {} VPLs",
                    p.width,
                    p.height,
                    p.passes,
                    p.total_vpls,
                    first.width,
                    first.height,
                    first.passes,
                    first.total_vpls
                )));
            }
            if p.emitted_sum != first.emitted_sum {
                return Err(Error::Partial(
                    "parts were rendered with different cameras or sub-pixel offsets".into(),
                ));
            }
            for (a, b) in out.vpl_sum.iter_mut().zip(&p.vpl_sum) {
                *a += *b;
            }
            out.kept_energy += p.kept_energy;
            out.clamped_energy += p.clamped_energy;
            out.compensated_energy += p.compensated_energy;
            out.shadow_rays += p.shadow_rays;
            out.vpl_ranges.extend(p.vpl_ranges.iter().cloned());
        }
        out.vpl_ranges.sort_by_key(|r| r.start);
        for w in out.vpl_ranges.windows(2) {
            if w[1].start < w[0].end {
                return Err(Error::Partial(format!(
                    "VPL ranges {:?} and {:?} overlap",
                    w[0], w[1]
                )));
            }
        }
        Ok(out)
    }
}

/// Per-row energy statistics of a gather: kept, clamped and compensated light, shadow rays.
pub(crate) type RowStats = (f64, f64, f64, u64);

impl Accumulation {
    /// The accumulation of a gather over `range` from its pixel sums and per-row statistics
    /// (shared by the Lambertian and the general CPU loops).
    pub(crate) fn from_rows(
        s: &GatherSettings,
        range: Range<usize>,
        total_vpls: usize,
        vpl_sum: Vec<DVec3>,
        emitted_sum: Vec<DVec3>,
        stats: &[RowStats],
    ) -> Self {
        let (kept_energy, clamped_energy, compensated_energy, shadow_rays) =
            stats.iter().fold((0.0, 0.0, 0.0, 0), |a, b| {
                (a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3 + b.3)
            });
        Self {
            width: s.width,
            height: s.height,
            passes: s.passes,
            vpl_ranges: vec![range],
            total_vpls,
            vpl_sum,
            emitted_sum,
            kept_energy,
            clamped_energy,
            compensated_energy,
            shadow_rays,
        }
    }
}

/// A VPL as the gather loop wants it: 36 bytes, nothing it does not read.
#[derive(Clone, Copy, Debug)]
struct GatherVpl {
    position: Vec3,
    normal: Vec3,
    power: Vec3,
}

/// The slice (pass) VPL `path` at depth `depth` belongs to: `⌊path·M / N_depth⌋`.
pub fn pass_of(path: u32, depth_count: u64, passes: u32) -> u32 {
    ((u64::from(path) * u64::from(passes)) / depth_count.max(1)) as u32
}

/// Checks gather settings; returns the VPL range to render.
pub(crate) fn validate(s: &GatherSettings, vpls: &VplSet) -> Result<Range<usize>> {
    check_resolution(s.width, s.height)?;
    if s.passes == 0 || s.passes > 1 << 16 {
        return Err(Error::InvalidSetting {
            name: "passes",
            reason: format!("{} is outside 1..=65536", s.passes),
        });
    }
    if s.interleave == 0 || s.interleave > MAX_INTERLEAVE {
        return Err(Error::InvalidSetting {
            name: "interleave",
            reason: format!("{} is outside 1..={MAX_INTERLEAVE}", s.interleave),
        });
    }
    if let Some(c) = s.clamp.filter(|c| c.is_nan() || *c <= 0.0) {
        return Err(Error::InvalidSetting {
            name: "clamp",
            reason: format!("the bound {c} must be positive (or none)"),
        });
    }
    let n = vpls.vpls.len();
    let r = s.vpl_range.clone().unwrap_or(0..n);
    if r.start > r.end || r.end > n {
        return Err(Error::InvalidSetting {
            name: "vpl-range",
            reason: format!(
                "{}..{} is not inside the {n} VPLs of this walk (0..{n})",
                r.start, r.end
            ),
        });
    }
    Ok(r)
}

/// Gathers the VPLs into an image (Phase 2). Deterministic: every pixel is computed
/// independently in a fixed order, so the result does not depend on the thread count.
///
/// `progress` is called with the number of rows finished since its last call.
pub fn gather(
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Accumulation> {
    if scene.has_glossy() || scene.has_mirror() {
        // Glossy BRDFs and mirror chains: the general shading loop (a Lambertian scene never
        // pays for it).
        let opts = crate::shade::ShadeOptions::for_scene(scene);
        return crate::shade::gather_general(scene, vpls, s, &opts, progress);
    }
    let range = validate(s, vpls)?;
    let frame = scene.camera().frame(s.width, s.height)?;
    let m = s.passes as usize;
    // Sort the VPLs of the range into their passes (stable: path order within a pass), and
    // for interleaving each pass's slice into n² subsets: every n²-th VPL of the slice in path
    // order, so each subset is itself a stratified sample, its power scaled by n². The
    // position within the slice is counted over the whole walk, not the range, so that a
    // `--vpl-range` partial puts every VPL into the same subset as the full render does.
    let il = s.interleave as usize;
    let subsets = il * il;
    let mut slices: Vec<Vec<Vec<GatherVpl>>> = vec![vec![Vec::new(); subsets]; m];
    let mut seen = vec![0usize; m];
    // The compensation's emission term (a compensation path that lands on the luminaire) is
    // not a sum over VPLs: exactly one part of a `--vpl-range` split must add it for each
    // subset, or merged parts would count it once per part. The part holding the subset's
    // first VPL (in walk order) owns it; a subset without VPLs belongs to the part at 0.
    let mut owns_emission = vec![vec![range.start == 0; subsets]; m];
    for (i, v) in vpls.vpls.iter().enumerate() {
        let Some(&count) = vpls.depth_counts.get(v.depth as usize) else {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!(
                    "VPL {i} has depth {} but the walk records only {} depths",
                    v.depth,
                    vpls.depth_counts.len()
                ),
            });
        };
        let k = (pass_of(v.path, count, s.passes) as usize).min(m - 1);
        let j = seen[k];
        seen[k] += 1;
        if j < subsets {
            owns_emission[k][j] = range.contains(&i);
        }
        if !range.contains(&i) || v.power == Vec3::ZERO {
            continue;
        }
        slices[k][j % subsets].push(GatherVpl {
            position: v.position,
            normal: v.normal,
            power: v.power * subsets as f32,
        });
    }
    let offsets = pass_offsets(s)?; // empty for stratified: per pixel, below
    let grid = strata_grid(m);
    let diag = scene.bounds().diagonal();
    let bound = s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag));
    let eps = scene.ray_epsilon();
    let w = s.width;
    let mut vpl_sum = vec![DVec3::ZERO; w * s.height];
    let mut emitted_sum = vec![DVec3::ZERO; w * s.height];
    // For the interleaving filter: Σ_k ρ_k per pixel, and the surface (point, normal) of the
    // pixel's first-pass hit.
    let plane_tol = 1e-3 * diag;
    type RowGeometry = (Vec<Vec3>, Vec<Option<(Vec3, Vec3)>>);
    let rows: Vec<(RowStats, RowGeometry)> = vpl_sum
        .par_chunks_mut(w)
        .zip(emitted_sum.par_chunks_mut(w))
        .enumerate()
        .map(|(row, (vrow, erow))| {
            let cap = if il > 1 { w } else { 0 };
            let (mut arow, mut srow) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
            let mut hits = Vec::with_capacity(m);
            let mut kept = 0.0f64;
            let mut clamped = 0.0f64;
            let mut compensated = 0.0f64;
            let mut rays = 0u64;
            for col in 0..w {
                let pixel = (row * w + col) as u64;
                let mut vacc = DVec3::ZERO;
                let mut eacc = DVec3::ZERO;
                let shift = (hash3(s.seed, pixel, u64::MAX) % m as u64) as usize;
                let subset = (row % il) * il + col % il;
                // Primary hits of every pass first: interleaving only applies to a pixel whose
                // samples all land on one plane. A pixel crossed by an edge gathers every
                // subset instead (at full cost; few pixels are), since the filter must not
                // mix the light of two surfaces.
                hits.clear();
                // An index loop: `offsets` is empty for stratified sampling.
                #[allow(clippy::needless_range_loop)]
                for k in 0..m {
                    let off = match s.aa {
                        AntiAliasing::Stratified => {
                            stratified_offset(grid, (k + shift) % m, s.seed, pixel, k as u64)
                        }
                        _ => offsets[k],
                    };
                    let ray = frame.ray(col as f32 + off.x, row as f32 + off.y);
                    hits.push(scene.intersect(&ray, f32::INFINITY));
                }
                let first = hits.first().copied().flatten();
                let uniform = il > 1 && on_one_plane(&hits, plane_tol);
                let (own, scale) = if il == 1 || uniform {
                    (subset..subset + 1, 1.0)
                } else {
                    (0..subsets, 1.0 / subsets as f64)
                };
                let mut asum = Vec3::ZERO;
                for (k, (pass, hit)) in slices.iter().zip(&hits).enumerate() {
                    let Some(hit) = hit else { continue };
                    let mat = scene.material(hit.material);
                    if hit.front_face {
                        eacc += mat.emission.as_dvec3();
                    }
                    asum += mat.reflectance;
                    if mat.reflectance == Vec3::ZERO {
                        continue;
                    }
                    let f = mat.reflectance / (PI * PI);
                    let compensating = s.compensate && bound.is_finite();
                    for (slice, &owns) in
                        pass[own.clone()].iter().zip(&owns_emission[k][own.clone()])
                    {
                        if slice.is_empty() && !(compensating && owns) {
                            continue;
                        }
                        let (acc, removed, nrays) =
                            gather_point(scene, hit.position, hit.normal, slice, bound, eps);
                        rays += nrays;
                        // Lambertian BRDF ρ/π at x, VPL radiant intensity power·cos/π.
                        let mut c = (acc * f).as_dvec3() * scale;
                        kept += (c.x + c.y + c.z) / 3.0;
                        clamped += f64::from(mean3(removed * f)) * scale;
                        if compensating {
                            let (comp, nrays) = compensate(
                                scene,
                                hit,
                                slice,
                                bound,
                                eps,
                                m,
                                owns,
                                [s.seed, pixel, k as u64],
                            );
                            rays += nrays;
                            let comp = comp.as_dvec3() * scale;
                            compensated += (comp.x + comp.y + comp.z) / 3.0;
                            c += comp;
                        }
                        vacc += c;
                    }
                }
                vrow[col] = vacc;
                erow[col] = eacc;
                if il > 1 {
                    arow.push(asum);
                    srow.push(first.filter(|_| uniform).map(|f| (f.position, f.normal)));
                }
            }
            progress(1);
            ((kept, clamped, compensated, rays), (arow, srow))
        })
        .collect();
    let (stats, geometry): (Vec<_>, Vec<RowGeometry>) = rows.into_iter().unzip();
    if il > 1 {
        let (albedo, surface): (Vec<Vec<Vec3>>, Vec<Vec<_>>) = geometry.into_iter().unzip();
        let (albedo, surface) = (albedo.concat(), surface.concat());
        vpl_sum = interleave_filter(&vpl_sum, &albedo, &surface, w, il / 2, plane_tol);
    }
    Ok(Accumulation::from_rows(
        s,
        range,
        vpls.vpls.len(),
        vpl_sum,
        emitted_sum,
        &stats,
    ))
}

/// Whether every primary hit of a pixel lies on the first one's plane (normals within ~8°,
/// plane distance at most `tol`): only such a pixel may gather a single interleaving subset.
fn on_one_plane(hits: &[Option<SurfaceHit>], tol: f32) -> bool {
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
/// that plane. From the same rays as [`gather`] (the whole-image offsets of `s`), so a GPU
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
        let offsets = pass_offsets(s)?;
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
fn interleave_filter(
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

/// `Σ_v power_v · min(G, bound) · V` over the VPLs of `slice` at the surface point `x` with
/// unit normal `n` (facing the viewer), the energy the clamp removed from the visible ones,
/// and the number of shadow rays traced.
#[inline]
fn gather_point(
    scene: &Scene,
    x: Vec3,
    n: Vec3,
    slice: &[GatherVpl],
    bound: f32,
    eps: f32,
) -> (Vec3, Vec3, u64) {
    let origin = offset_origin(x, n, n, eps);
    // f64 sums: a pass may hold 10^6 VPLs, and an f32 running sum of that many same-sign
    // terms drifts by ~1e-3 (tests/stress.rs).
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

/// Largest number of compensation bounces; each needs the clamp to have acted again, so
/// deeper levels are rare and their share of the light is far below the noise.
const MAX_COMPENSATION_DEPTH: u32 = 4;

/// Bias compensation for the clamp (Kollig & Keller 2004): the light the clamp removed at `x`
/// is `∫ ρ/π · L(y) · (G − bound)₊ dA_y = ∫ ρ/π · L(y) · (1 − bound/G)₊ cosθ dω`. One
/// cosine-sampled ray estimates it as `ρ · (1 − bound/G)₊ · L(y)`, where `L(y)` is the IR
/// radiance at the hit (this pass's VPL slice, plus `Le/M` on a luminaire's front face) plus,
/// recursively, its own compensation. Only rays that land where the clamp acts (`G > bound`,
/// near geometry) contribute, so the extra cost is small away from corners.
#[allow(clippy::too_many_arguments)]
fn compensate(
    scene: &Scene,
    hit: &crate::scene::SurfaceHit,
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
        let h = hash3(
            key[0] ^ 0x636f_6d70_656e_7361,
            key[1],
            key[2] * 8 + u64::from(level),
        );
        let u = Vec2::new(
            (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32),
            ((h >> 16) & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32),
        );
        let dir = crate::geometry::Frame::from_normal(n)
            .to_world(sampling::warp::cosine_hemisphere_f32(u));
        let ray = crate::geometry::Ray::new(offset_origin(x, n, dir, eps), dir);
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

/// The whole-image sub-pixel offset of each pass: jittered-Hammersley point k for pass k, the
/// pixel centre without anti-aliasing, and nothing for stratified sampling (which draws its
/// offsets per pixel). Shared by every accumulator so their images agree pass by pass.
pub(crate) fn pass_offsets(s: &GatherSettings) -> Result<Vec<Vec2>> {
    let m = s.passes as usize;
    Ok(match s.aa {
        AntiAliasing::Hammersley => {
            let jh = sampling::JitteredHammersley::new(m as u64, s.seed)?;
            (0..m as u64)
                .map(|k| Vec2::new(jh.sample_f32(k, 0), jh.sample_f32(k, 1)))
                .collect()
        }
        AntiAliasing::None => vec![Vec2::splat(0.5); m],
        AntiAliasing::Stratified => Vec::new(),
    })
}

/// The most square `a × b = m` grid (`a ≤ b`).
pub(crate) fn strata_grid(m: usize) -> (usize, usize) {
    let mut a = (m as f64).sqrt() as usize;
    while a > 1 && !m.is_multiple_of(a) {
        a -= 1;
    }
    let a = a.max(1);
    (a, m / a)
}

/// A jittered point in stratum `s` of the `a × b` grid.
pub(crate) fn stratified_offset(
    (a, b): (usize, usize),
    s: usize,
    seed: u64,
    pixel: u64,
    k: u64,
) -> Vec2 {
    let h = hash3(seed, pixel, k);
    let j1 = (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32);
    let j2 = ((h >> 16) & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32);
    Vec2::new(
        ((s % a) as f32 + j1) / a as f32,
        ((s / a) as f32 + j2) / b as f32,
    )
}

/// A well-mixed 64-bit hash of three words (splitmix64 finaliser chained).
pub(crate) fn hash3(a: u64, b: u64, c: u64) -> u64 {
    sampling::scramble::splitmix64(
        sampling::scramble::splitmix64(sampling::scramble::splitmix64(a) ^ b) ^ c,
    )
}

/// Convenience for tests and benches: builds the walk's sequence, runs Phase 1 and Phase 2.
pub fn render(scene: &Scene, config: &crate::RenderConfig) -> Result<(VplSet, Accumulation)> {
    let vpls = crate::walk(scene, config)?;
    let acc = gather(scene, &vpls, &config.gather, &|_| {})?;
    Ok((vpls, acc))
}
