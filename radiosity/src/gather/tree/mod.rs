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
//! and glass scenes (camera chains, caustic photons) are refused by [`TreeGather::prepare`]: use the
//! brute-force gatherer.

mod shading;
mod surfaces;

use shading::{CutTally, PassTree, Shading};
pub use shading::{
    DEFAULT_STOCHASTIC_SAMPLES, SURFACE_CLAMP_VPLS, TREE_CLAMP_VPLS, TreeMethod, TreeShading,
    tree_clamp,
};

use super::accumulation::RowStats;
use super::offsets::SubPixel;
use super::{Accumulation, Capabilities, Gatherer, Job, Materials, Progress};
use crate::error::{Error, Result};
use crate::hash::hash3;
use crate::lighttree::{CutScratch, Light, LightTree};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::Instant;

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
            interleave_specular: false,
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
                let mut st = RowStats::default();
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
