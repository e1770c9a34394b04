//! The many-light CPU gatherers: lightcuts (Walter et al. 2005) and stochastic lightcuts
//! (Yuksel 2019) over [`crate::lighttree`], behind the [`Gatherer`] interface.
//!
//! # Passes: one tree per pass slice, or one for all
//! With [`TreeShading::Passes`], [`TreeGather::prepare`] builds one [`LightTree`] per pass over
//! that pass's slice of the VPLs ([`super::PassSlicing`]), restricted to the job's VPL range.
//! Pass `k`'s camera ray is then shaded with the cut of tree `k`, so the image estimates
//! exactly the sum the brute-force gather computes (`Σ_k Σ_{v∈slice k} c_v(x_k)`, edges and
//! anti-aliasing included), and the two can be compared pixel by pixel on the same VPLs. The
//! cost of a pixel is `M` cuts, so this mode wants few passes (4–16) and many VPLs per pass.
//!
//! With [`TreeShading::Surfaces`] it builds one tree over all the VPLs of the range, and a
//! pixel's rays that land on one plane share one cut at their centroid, weighted by their share
//! (the `surfaces` module): about one cut per pixel whatever the passes, so the passes resolve
//! the edges as the brute-force default's do, at the price of no longer matching its sum pass
//! by pass.
//!
//! # VPL-range parts
//! A part's trees hold only the part's VPLs. The stochastic estimate is unbiased for each
//! part's brute-force sum, so merged stochastic parts are an unbiased estimate of the full
//! render. A lightcut of a part is within its error threshold of that part's sum, but the
//! merge of lightcut parts is not the lightcut of the whole (the cuts differ), only an
//! approximation of the full brute-force image with the same per-part relative error.
//!
//! # Clamp and compensation
//! Every VPL's contribution is [`Light::contribution`] with the clamped geometry term, traced
//! through [`Scene::segment_occluded`] as the brute-force gathers do; the part the clamp
//! removed is estimated by the same cut and reported as clamped energy. The Kollig–Keller
//! compensation is the shared one, with the VPL radiance at its hits estimated by a cut of the
//! same pass tree (a brute-force sum there would undo the savings).
//!
//! # What it does not do
//! Interleaved sampling splits every pass into `n²` subsets to divide the VPLs per pixel; with
//! a tree the cost is already sublinear in the VPLs, and `n²` subset trees would cost `n²`
//! cuts, so its [`Capabilities`] say no and [`super::fit`] renders with interleave 1. Mirror
//! and glass scenes (camera chains, via-mirror rays) are refused by [`TreeGather::prepare`]: use the
//! brute-force gatherer.

mod surfaces;

use super::accumulation::RowStats;
use super::compensation::compensate_with;
use super::offsets::SubPixel;
use super::{Accumulation, Capabilities, Gatherer, Job, Materials, Progress};
use crate::error::{Error, Result};
use crate::hash::hash3;
use crate::lighttree::{
    Contribution, CutResult, CutScratch, CutSettings, Light, LightTree, Receiver, sample_rng,
};
use crate::scene::brdf::Brdf;
use crate::scene::geometry::{mean3, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::Instant;

/// Default number of samples (cut size) of a stochastic lightcut per shading point.
pub const DEFAULT_STOCHASTIC_SAMPLES: usize = 64;

/// VPLs of a pass per unit (of `1/D²`) of the tree gatherers' default clamp ([`tree_clamp`]).
pub const TREE_CLAMP_VPLS: f64 = 24.0;

/// VPLs per unit (of `1/D²`) of the default clamp of a tree gather shading surfaces
/// ([`TreeShading::clamp`]).
pub const SURFACE_CLAMP_VPLS: f64 = 96.0;

/// The tree gatherers' default geometry-term clamp, in units of `1/D²`, for `vpls` VPLs over
/// `passes` passes: one unit per [`TREE_CLAMP_VPLS`] VPLs of a pass, and never below the
/// brute-force [`super::DEFAULT_CLAMP`].
///
/// Each VPL of a pass carries about `1/n` of the pass's light (`n` VPLs per pass), so the
/// brightest splotch one VPL can leave under a clamp `c` scales as `c/n`: holding `c/n` fixed
/// keeps the splotches as faint while the clamp, and the compensation that adds back what it
/// removes, shrink as the VPLs grow. That matters for a tree gather, which is for 10⁵–10⁶ VPLs
/// and few passes: the brute-force default, chosen for about 10⁴ VPLs and 64 passes, removes
/// about 9 % of the light, and 4 compensation rays per pixel carry it back with more noise
/// than the cut has error. The constant is measured (`docs/lightcuts.md`, the tree clamp): at
/// 2,400, 24,000 and 240,000 VPLs per pass it is within the best of the bounds tried.
///
/// ```
/// use radiosity::gather::{DEFAULT_CLAMP, tree_clamp};
/// assert_eq!(tree_clamp(96_000, 4), 1000.0);
/// assert_eq!(tree_clamp(500, 64), DEFAULT_CLAMP);
/// assert_eq!(tree_clamp(1_000, 0), DEFAULT_CLAMP.max(1_000.0 / 24.0));
/// ```
pub fn tree_clamp(vpls: u64, passes: u32) -> f32 {
    let per_pass = vpls as f64 / f64::from(passes.max(1));
    (per_pass / TREE_CLAMP_VPLS).max(f64::from(super::DEFAULT_CLAMP)) as f32
}

/// Which cut a [`TreeGather`] takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TreeMethod {
    /// Lightcuts: refined until every cluster's bound is below the relative error.
    Lightcut(CutSettings),
    /// Stochastic lightcuts with this many samples per shading point (≥ 1).
    Stochastic {
        /// Cut size: clusters, one importance-sampled VPL each.
        samples: usize,
    },
}

impl TreeMethod {
    /// Checks the cut: a lightcut's error strictly inside (0, 1) and size ≥ 1
    /// ([`CutSettings::new`]), a stochastic cut of at least one sample.
    ///
    /// ```
    /// use radiosity::gather::TreeMethod;
    /// assert!(TreeMethod::Stochastic { samples: 0 }.check().is_err());
    /// assert!(TreeMethod::Stochastic { samples: 8 }.check().is_ok());
    /// ```
    pub fn check(&self) -> Result<()> {
        match self {
            TreeMethod::Lightcut(c) => CutSettings::new(c.error, c.max_cut).map(|_| ()),
            TreeMethod::Stochastic { samples: 0 } => Err(Error::InvalidSetting {
                name: "max-cut",
                reason: "a stochastic cut needs at least one sample".into(),
            }),
            TreeMethod::Stochastic { .. } => Ok(()),
        }
    }
}

/// How a [`TreeGather`] spends a pixel's camera rays (one per pass).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TreeShading {
    /// One tree per pass slice; pass `k`'s camera ray is shaded with the cut of tree `k`, so
    /// the image estimates exactly the brute-force gather's sum (a cut per pass and pixel).
    Passes,
    /// One tree over all the VPLs; the camera rays of a pixel that land on the same plane of
    /// the same material share one cut at their centroid, weighted by their share of the
    /// pixel (as multisample anti-aliasing shades once per primitive and pixel). A pixel
    /// inside a surface costs one cut whatever the passes; the image estimates the same pixel
    /// integrals as the brute-force gather, not its sum pass by pass.
    Surfaces,
}

impl TreeShading {
    /// The record's name: `passes` or `surfaces`.
    pub fn name(self) -> &'static str {
        match self {
            TreeShading::Passes => "passes",
            TreeShading::Surfaces => "surfaces",
        }
    }

    /// The default geometry-term clamp of a tree gather shading this way, in units of `1/D²`,
    /// for `vpls` VPLs over `passes` passes: [`tree_clamp`] of the VPLs per pass, or, shading
    /// surfaces, one unit per [`SURFACE_CLAMP_VPLS`] of all the VPLs (never below
    /// [`super::DEFAULT_CLAMP`]).
    ///
    /// A surface's cut sums every VPL at one point, so its splotches do not average over
    /// slices as a pass's do, and the bound follows all the VPLs; the compensation still
    /// starts from every camera ray, and a clamp `M` times tighter would make it cut `M` times
    /// as often. The constant is measured (`docs/lightcuts.md`, shading surfaces): at 10⁵ and 10⁶
    /// VPLs it is within the best of the bounds tried and far cheaper than the tightest.
    ///
    /// ```
    /// use radiosity::gather::{TreeShading, tree_clamp};
    /// assert_eq!(TreeShading::Surfaces.clamp(96_000, 64), 1000.0);
    /// assert_eq!(TreeShading::Passes.clamp(96_000, 4), tree_clamp(96_000, 4));
    /// ```
    pub fn clamp(self, vpls: u64, passes: u32) -> f32 {
        match self {
            TreeShading::Passes => tree_clamp(vpls, passes),
            TreeShading::Surfaces => {
                (vpls as f64 / SURFACE_CLAMP_VPLS).max(f64::from(super::DEFAULT_CLAMP)) as f32
            }
        }
    }
}

/// What a tree gather cost: its cuts and its trees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TreeStats {
    /// Cuts taken: one per camera hit and pass, or, shading surfaces, one per surface a
    /// pixel's rays land on (compensation cuts not counted).
    pub cuts: u64,
    /// Mean size of those cuts.
    pub mean_cut: f64,
    /// Largest of them.
    pub max_cut: u32,
    /// Seconds spent building the trees.
    pub build_seconds: f64,
    /// Heap bytes of the trees and their lights.
    pub bytes: usize,
}

/// One pass's tree (or, shading surfaces, the one tree) and the lights it indexes.
pub(super) struct PassTree {
    pub(super) lights: Vec<Light>,
    pub(super) tree: LightTree,
    /// Whether this part adds the pass's emission terms (see [`pass_trees`]).
    pub(super) owns_emission: bool,
}

/// The lightcut and stochastic-lightcut gatherer (see the module).
///
/// ```
/// use radiosity::gather::{self, TreeGather, TreeMethod};
/// use radiosity::lighttree::CutSettings;
/// use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig { walk: WalkSettings { paths: 64, ..Default::default() }, ..Default::default() };
/// cfg.gather.width = 8;
/// cfg.gather.height = 8;
/// cfg.gather.passes = 2;
/// let vpls = walk(&scene, &cfg)?;
/// let mut g = TreeGather::new(TreeMethod::Lightcut(CutSettings::default()));
/// let fitted = gather::fit(&g, &scene, &cfg.gather)?; // no interleaving
/// let acc = gather::run(&mut g, &scene, &vpls, &fitted.settings, &|_| {})?;
/// assert!(acc.image().is_finite() && g.stats().max_cut >= 1);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub struct TreeGather {
    method: TreeMethod,
    shading: TreeShading,
    trees: Vec<PassTree>,
    stats: TreeStats,
    /// Per pixel of the last gather: the sum of its cut sizes over the passes, divided by
    /// the passes (see [`TreeGather::pixel_cut_sizes`]).
    pixel_cuts: Option<Vec<f32>>,
}

impl TreeGather {
    /// A gatherer taking `method`'s cuts, one per pass ([`TreeShading::Passes`]).
    pub fn new(method: TreeMethod) -> Self {
        Self::with_shading(method, TreeShading::Passes)
    }

    /// A gatherer taking `method`'s cuts where `shading` says.
    ///
    /// ```
    /// use radiosity::gather::{self, TreeGather, TreeMethod, TreeShading};
    /// use radiosity::lighttree::CutSettings;
    /// use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
    /// let scene = cornell_box()?;
    /// let mut cfg = RenderConfig { walk: WalkSettings { paths: 64, ..Default::default() }, ..Default::default() };
    /// (cfg.gather.width, cfg.gather.height, cfg.gather.passes) = (8, 8, 16);
    /// let vpls = walk(&scene, &cfg)?;
    /// let method = TreeMethod::Lightcut(CutSettings::default());
    /// let mut g = TreeGather::with_shading(method, TreeShading::Surfaces);
    /// let fitted = gather::fit(&g, &scene, &cfg.gather)?;
    /// let acc = gather::run(&mut g, &scene, &vpls, &fitted.settings, &|_| {})?;
    /// // 16 rays per pixel, but a cut only per surface they land on.
    /// assert!(acc.image().is_finite() && g.stats().cuts < 8 * 8 * 4);
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn with_shading(method: TreeMethod, shading: TreeShading) -> Self {
        Self {
            method,
            shading,
            trees: Vec::new(),
            stats: TreeStats::default(),
            pixel_cuts: None,
        }
    }

    /// The statistics of the last prepare and gather.
    pub fn stats(&self) -> TreeStats {
        self.stats
    }

    /// The mean cut size of every pixel of the last gather, row-major: the sum of the sizes
    /// of the pixel's cuts over its passes divided by the passes (shading surfaces, each ray
    /// counts its surface's cut), so a pass whose camera ray shades nothing (a miss, an
    /// emitter without a BRDF) counts 0. `None` before a gather. With a cut per pass, where
    /// every pass shades, their mean over the pixels is [`TreeStats::mean_cut`] (Walter et al.
    /// 2005 show such false-colour cut-size images: the cut grows where many clusters matter,
    /// as in shadows, where occluded clusters' bounds stay large).
    pub fn pixel_cut_sizes(&self) -> Option<&[f32]> {
        self.pixel_cuts.as_deref()
    }
}

impl Gatherer for TreeGather {
    fn name(&self) -> &'static str {
        match self.method {
            TreeMethod::Lightcut(_) => "cpu-lightcuts",
            TreeMethod::Stochastic { .. } => "cpu-stochastic-lightcuts",
        }
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            materials: Materials::All,
            compensation: true,
            interleave: false,
            stratified: true,
        }
    }

    fn tree_stats(&self) -> Option<TreeStats> {
        Some(self.stats)
    }

    fn pixel_cut_sizes(&self) -> Option<&[f32]> {
        TreeGather::pixel_cut_sizes(self)
    }

    /// Builds one tree per pass over the pass's VPLs in the job's range. The emission terms of
    /// compensation are not sums over VPLs: the part holding a pass's first shaded VPL adds
    /// them (the part at 0 for a pass without any), as the brute-force gathers decide.
    fn prepare(&mut self, job: &Job) -> Result<()> {
        if job.scene.has_specular() {
            return Err(Error::Unsupported {
                gatherer: self.name(),
                reason: "it has no specular chains and this scene has a mirror or glass; use \
                         --gather brute"
                    .into(),
            });
        }
        self.method.check()?;
        let t0 = Instant::now();
        let trees = match self.shading {
            TreeShading::Passes => pass_trees(job)?,
            TreeShading::Surfaces => vec![whole_tree(job)?],
        };
        let bytes = trees
            .iter()
            .map(|t| t.tree.bytes() + t.lights.capacity() * std::mem::size_of::<Light>())
            .sum();
        self.trees = trees;
        self.pixel_cuts = None;
        self.stats = TreeStats {
            build_seconds: t0.elapsed().as_secs_f64(),
            bytes,
            ..TreeStats::default()
        };
        Ok(())
    }

    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation> {
        let s = job.settings;
        let scene = job.scene;
        let diag = scene.bounds().diagonal();
        let ctx = Shading {
            scene,
            method: self.method,
            trees: &self.trees,
            frame: scene.camera().frame(s.width, s.height)?,
            jitter: SubPixel::new(s)?,
            bound: s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag)),
            eps: scene.ray_epsilon(),
            compensate: s.compensate && s.clamp.is_some(),
            seed: s.seed,
            width: s.width,
            passes: s.passes as usize,
            diagonal: diag,
        };
        let w = s.width;
        let mut vpl_sum = vec![DVec3::ZERO; w * s.height];
        let mut emitted_sum = vec![DVec3::ZERO; w * s.height];
        let mut pixel_cuts = vec![0.0f32; w * s.height];
        let shading = self.shading;
        let rows: Vec<(RowStats, CutTally)> = vpl_sum
            .par_chunks_mut(w)
            .zip(emitted_sum.par_chunks_mut(w))
            .zip(pixel_cuts.par_chunks_mut(w))
            .enumerate()
            .map(|(row, ((vrow, erow), crow))| {
                let mut st = (0.0f64, 0.0f64, 0.0f64, 0u64);
                let mut tally = CutTally::default();
                let mut scratch = CutScratch::new();
                let mut groups = Vec::new();
                for col in 0..w {
                    let at = (row, col);
                    (vrow[col], erow[col], crow[col]) = match shading {
                        TreeShading::Passes => ctx.pixel(at, &mut scratch, &mut st, &mut tally),
                        TreeShading::Surfaces => surfaces::pixel(
                            &ctx,
                            at,
                            &mut groups,
                            &mut scratch,
                            &mut st,
                            &mut tally,
                        ),
                    };
                }
                progress(1);
                (st, tally)
            })
            .collect();
        let (stats, tallies): (Vec<RowStats>, Vec<CutTally>) = rows.into_iter().unzip();
        let total = tallies.iter().fold(CutTally::default(), |a, b| CutTally {
            cuts: a.cuts + b.cuts,
            size_sum: a.size_sum + b.size_sum,
            max: a.max.max(b.max),
        });
        self.stats.cuts = total.cuts;
        self.stats.max_cut = total.max;
        self.stats.mean_cut = if total.cuts > 0 {
            total.size_sum as f64 / total.cuts as f64
        } else {
            0.0
        };
        self.pixel_cuts = Some(pixel_cuts);
        Ok(Accumulation::from_rows(
            s,
            job.range.clone(),
            job.vpls.vpls.len(),
            vpl_sum,
            emitted_sum,
            &stats,
        ))
    }
}

/// Whether a VPL sends any light (the trees hold only those).
fn shaded(v: &crate::vpl::Vpl) -> bool {
    v.power != Vec3::ZERO || v.incident != Vec3::ZERO
}

/// One tree per pass slice over its VPLs in the job's range ([`TreeShading::Passes`]).
fn pass_trees(job: &Job) -> Result<Vec<PassTree>> {
    job.slicing
        .iter()
        .map(|(k, pass)| part_tree(job, pass.iter().map(|&i| i as usize), k as u64))
        .collect()
}

/// One tree over every VPL in the job's range ([`TreeShading::Surfaces`]).
fn whole_tree(job: &Job) -> Result<PassTree> {
    part_tree(job, 0..job.vpls.vpls.len(), u64::MAX)
}

/// The tree over the shaded VPLs of `indices` (in order) that lie in the job's range, built
/// with the seed salted by `salt`. The part holding the first shaded VPL of `indices` owns
/// their emission terms (the part at 0 when none is shaded), as the brute-force gathers
/// decide.
fn part_tree(
    job: &Job,
    indices: impl Iterator<Item = usize> + Clone,
    salt: u64,
) -> Result<PassTree> {
    let (vpls, range) = (&job.vpls.vpls, &job.range);
    let owns_emission = match indices.clone().find(|&i| shaded(&vpls[i])) {
        Some(first) => range.contains(&first),
        None => range.start == 0,
    };
    let lights: Vec<Light> = indices
        .filter(|i| range.contains(i) && shaded(&vpls[*i]))
        .map(|i| Light::from_vpl(&vpls[i], job.scene, 1.0))
        .collect();
    let tree = LightTree::build(&lights, hash3(job.settings.seed, salt, 0x7472_6565))?;
    Ok(PassTree {
        lights,
        tree,
        owns_emission,
    })
}

/// Cut sizes counted over a row.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CutTally {
    cuts: u64,
    pub(super) size_sum: u64,
    max: u32,
}

impl CutTally {
    /// Counts cut `r` and adds its shadow rays and its energies, weighted by `w`, to `st`.
    pub(super) fn add(&mut self, r: &CutResult, st: &mut RowStats, w: f64) {
        st.3 += u64::from(r.stats.shadow_rays);
        self.cuts += 1;
        self.size_sum += u64::from(r.stats.cut_size);
        self.max = self.max.max(r.stats.cut_size);
        st.0 += w * f64::from(mean3(r.estimate.value));
        st.1 += w * f64::from(mean3(r.estimate.removed));
    }
}

/// What every pixel of one gather shares.
pub(super) struct Shading<'a> {
    pub(super) scene: &'a Scene,
    pub(super) method: TreeMethod,
    pub(super) trees: &'a [PassTree],
    pub(super) frame: crate::scene::camera::CameraFrame,
    pub(super) jitter: SubPixel,
    pub(super) bound: f32,
    pub(super) eps: f32,
    pub(super) compensate: bool,
    pub(super) seed: u64,
    pub(super) width: usize,
    /// Camera rays per pixel: the passes.
    pub(super) passes: usize,
    /// The scene's diagonal (the unit of the clamp and of the surfaces' plane tolerance).
    pub(super) diagonal: f32,
}

impl Shading<'_> {
    /// The cut of `pt` at `rx`, with shadow rays through the scene; `key` seeds a
    /// stochastic cut's samples.
    pub(super) fn cut(
        &self,
        pt: &PassTree,
        rx: &Receiver,
        scratch: &mut CutScratch,
        key: u64,
    ) -> CutResult {
        self.cut_with(self.method, pt, rx, scratch, key)
    }

    /// [`Shading::cut`] with `method` in place of the gather's.
    pub(super) fn cut_with(
        &self,
        method: TreeMethod,
        pt: &PassTree,
        rx: &Receiver,
        scratch: &mut CutScratch,
        key: u64,
    ) -> CutResult {
        let (scene, eps, bound) = (self.scene, self.eps, self.bound);
        let origin = offset_origin(rx.position, rx.normal, rx.normal, eps);
        let eval = |i: u32| {
            let l = &pt.lights[i as usize];
            let c = l.contribution(rx, bound);
            if c.value == Vec3::ZERO && c.removed == Vec3::ZERO {
                return Contribution::ZERO;
            }
            if scene.segment_occluded(origin, l.position + l.normal * eps) {
                Contribution::ZERO
            } else {
                c
            }
        };
        match method {
            TreeMethod::Lightcut(cs) => pt.tree.lightcut(rx, bound, &cs, scratch, eval),
            TreeMethod::Stochastic { samples } => {
                let mut rng = sample_rng(key);
                pt.tree
                    .stochastic_cut(rx, bound, samples, scratch, &mut rng, eval)
            }
        }
    }

    /// Pass `k`'s camera ray through pixel `(row, col)` (index `pixel`, jitter `shift`): adds
    /// the emission it sees to `emitted`, and returns the hit, `ω_o` and the BRDF where there
    /// is something to shade (not a miss, a black emitter or a specular surface).
    pub(super) fn camera_hit(
        &self,
        (row, col): (usize, usize),
        pixel: u64,
        shift: usize,
        k: usize,
        emitted: &mut DVec3,
    ) -> Option<(SurfaceHit, Vec3, Brdf)> {
        let off = self.jitter.offset(pixel, shift, k);
        let ray = self.frame.ray(col as f32 + off.x, row as f32 + off.y);
        let hit = self.scene.intersect(&ray, f32::INFINITY)?;
        let mat = self.scene.material(hit.material);
        if hit.front_face {
            *emitted += mat.emission.as_dvec3();
        }
        let brdf = mat.brdf();
        if (brdf.diffuse == Vec3::ZERO && !brdf.is_glossy()) || brdf.is_specular() {
            return None;
        }
        Some((hit, -ray.dir.normalize(), brdf))
    }

    /// One pixel's VPL and emitted radiance sums over the passes and its mean cut size; adds
    /// its energy statistics to `st` and its cut sizes to `tally`.
    fn pixel(
        &self,
        (row, col): (usize, usize),
        scratch: &mut CutScratch,
        st: &mut RowStats,
        tally: &mut CutTally,
    ) -> (DVec3, DVec3, f32) {
        let m = self.trees.len();
        let pixel = (row * self.width + col) as u64;
        let shift = self.jitter.shift(pixel);
        let (mut vacc, mut eacc) = (DVec3::ZERO, DVec3::ZERO);
        let before = tally.size_sum;
        for (k, pt) in self.trees.iter().enumerate() {
            let Some((hit, wo, brdf)) = self.camera_hit((row, col), pixel, shift, k, &mut eacc)
            else {
                continue;
            };
            let key = hash3(self.seed, pixel, k as u64);
            if !pt.lights.is_empty() {
                let rx = receiver(&hit, wo, brdf);
                let r = self.cut(pt, &rx, scratch, key);
                tally.add(&r, st, 1.0);
                vacc += r.estimate.value.as_dvec3();
            }
            let comp =
                self.compensation(pt, (&hit, wo, brdf), m, key, [pixel, k as u64], scratch, st);
            vacc += comp.as_dvec3();
        }
        let size = ((tally.size_sum - before) as f64 / m.max(1) as f64) as f32;
        (vacc, eacc, size)
    }

    /// The Kollig–Keller compensation at a camera hit `(hit, ω_o, f)` with the VPL radiance
    /// at its hits cut from `pt`, for `passes` passes (the emission's share); adds its
    /// statistics to `st`. Zero without compensation, or where `pt` has neither lights nor
    /// the emission terms.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn compensation(
        &self,
        pt: &PassTree,
        (hit, wo, brdf): (&SurfaceHit, Vec3, Brdf),
        passes: usize,
        key: u64,
        [pixel, k]: [u64; 2],
        scratch: &mut CutScratch,
        st: &mut RowStats,
    ) -> Vec3 {
        if !self.compensate || (!pt.owns_emission && pt.lights.is_empty()) {
            return Vec3::ZERO;
        }
        let mut level = 0u64;
        let radiance = |y: &SurfaceHit, wo_y: Vec3, brdf_y: &Brdf| {
            if pt.lights.is_empty() {
                return (Vec3::ZERO, 0);
            }
            level += 1;
            let r = self.cut(
                pt,
                &receiver(y, wo_y, *brdf_y),
                scratch,
                hash3(key, level, 1),
            );
            (r.estimate.value, u64::from(r.stats.shadow_rays))
        };
        let (comp, n) = compensate_with(
            self.scene,
            hit,
            wo,
            brdf,
            self.bound,
            self.eps,
            passes,
            pt.owns_emission,
            [self.seed, pixel, k],
            radiance,
        );
        st.3 += n;
        st.2 += f64::from(mean3(comp));
        comp
    }
}

/// The receiver of a hit seen from `wo`.
pub(super) fn receiver(hit: &SurfaceHit, wo: Vec3, brdf: Brdf) -> Receiver {
    Receiver {
        position: hit.position,
        normal: hit.normal,
        wo,
        brdf,
    }
}
