//! The many-light CPU gatherers: lightcuts (Walter et al. 2005) and stochastic lightcuts
//! (Yuksel 2019) over [`crate::lighttree`], behind the [`Gatherer`] interface.
//!
//! # Passes: one tree per pass slice
//! [`TreeGather::prepare`] builds one [`LightTree`] per pass over that pass's slice of the
//! VPLs ([`super::PassSlicing`]), restricted to the job's VPL range. Pass `k`'s camera ray is
//! then shaded with the cut of tree `k`, so the image estimates exactly the sum the brute-force
//! gather computes (`Σ_k Σ_{v∈slice k} c_v(x_k)`, edges and anti-aliasing included), and the
//! two can be compared pixel by pixel on the same VPLs. One tree over all VPLs, each pass
//! weighted `1/M`, would cost the same `M` cuts per pixel (a cut grows only slowly with the
//! tree) but estimate a different, per-pass blurred sum. The cost of a pixel is `M` cuts, so
//! the tree methods want few passes (4–16) and many VPLs per pass.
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

use super::accumulation::RowStats;
use super::compensation::compensate_with;
use super::offsets::SubPixel;
use super::{Accumulation, Capabilities, Gatherer, Job, Materials, Progress};
use crate::brdf::Brdf;
use crate::error::{Error, Result};
use crate::geometry::{mean3, offset_origin};
use crate::hash::hash3;
use crate::lighttree::{
    Contribution, CutResult, CutScratch, CutSettings, Light, LightTree, Receiver, sample_rng,
};
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::Instant;

/// Default number of samples (cut size) of a stochastic lightcut per shading point.
pub const DEFAULT_STOCHASTIC_SAMPLES: usize = 64;

/// VPLs of a pass per unit (of `1/D²`) of the tree gatherers' default clamp ([`tree_clamp`]).
pub const TREE_CLAMP_VPLS: f64 = 24.0;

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
/// than the cut has error. The constant is measured (the README's lightcuts section): at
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

/// What a tree gather cost: its cuts and its trees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TreeStats {
    /// Cuts taken (camera hits × passes; compensation cuts not counted).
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

/// One pass's tree and the lights it indexes.
struct PassTree {
    lights: Vec<Light>,
    tree: LightTree,
    /// Whether this part adds the pass's emission terms (see [`TreeGather::prepare`]).
    owns_emission: bool,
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
    trees: Vec<PassTree>,
    stats: TreeStats,
    /// Per pixel of the last gather: the sum of its cut sizes over the passes, divided by
    /// the passes (see [`TreeGather::pixel_cut_sizes`]).
    pixel_cuts: Option<Vec<f32>>,
}

impl TreeGather {
    /// A gatherer taking `method`'s cuts.
    pub fn new(method: TreeMethod) -> Self {
        Self {
            method,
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
    /// of the pixel's cuts over its passes divided by the passes, so a pass whose camera ray
    /// shades nothing (a miss, an emitter without a BRDF) counts 0. `None` before a gather.
    /// Where every pass shades, their mean over the pixels is [`TreeStats::mean_cut`]
    /// (Walter et al. 2005 show such false-colour cut-size images: the cut grows where many
    /// clusters matter, as in shadows, where occluded clusters' bounds stay large).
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
        if let TreeMethod::Stochastic { samples: 0 } = self.method {
            return Err(Error::InvalidSetting {
                name: "max-cut",
                reason: "a stochastic cut needs at least one sample".into(),
            });
        }
        let t0 = Instant::now();
        let (vpls, range) = (job.vpls, &job.range);
        let shaded = |v: &crate::vpl::Vpl| v.power != Vec3::ZERO || v.incident != Vec3::ZERO;
        let mut trees = Vec::with_capacity(job.slicing.passes());
        let mut bytes = 0;
        for (k, pass) in job.slicing.iter() {
            let owns_emission = match pass.iter().find(|&&i| shaded(&vpls.vpls[i as usize])) {
                Some(&first) => range.contains(&(first as usize)),
                None => range.start == 0,
            };
            let lights: Vec<Light> = pass
                .iter()
                .map(|&i| i as usize)
                .filter(|i| range.contains(i) && shaded(&vpls.vpls[*i]))
                .map(|i| Light::from_vpl(&vpls.vpls[i], job.scene, 1.0))
                .collect();
            let tree = LightTree::build(&lights, hash3(job.settings.seed, k as u64, 0x7472_6565))?;
            bytes += tree.bytes() + lights.capacity() * std::mem::size_of::<Light>();
            trees.push(PassTree {
                lights,
                tree,
                owns_emission,
            });
        }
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
        };
        let w = s.width;
        let mut vpl_sum = vec![DVec3::ZERO; w * s.height];
        let mut emitted_sum = vec![DVec3::ZERO; w * s.height];
        let mut pixel_cuts = vec![0.0f32; w * s.height];
        let passes = self.trees.len().max(1) as f64;
        let rows: Vec<(RowStats, CutTally)> = vpl_sum
            .par_chunks_mut(w)
            .zip(emitted_sum.par_chunks_mut(w))
            .zip(pixel_cuts.par_chunks_mut(w))
            .enumerate()
            .map(|(row, ((vrow, erow), crow))| {
                let mut st = (0.0f64, 0.0f64, 0.0f64, 0u64);
                let mut tally = CutTally::default();
                let mut scratch = CutScratch::new();
                for col in 0..w {
                    let before = tally.size_sum;
                    (vrow[col], erow[col]) = ctx.pixel(row, col, &mut scratch, &mut st, &mut tally);
                    crow[col] = ((tally.size_sum - before) as f64 / passes) as f32;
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

/// Cut sizes counted over a row.
#[derive(Clone, Copy, Debug, Default)]
struct CutTally {
    cuts: u64,
    size_sum: u64,
    max: u32,
}

/// What every pixel of one gather shares.
struct Shading<'a> {
    scene: &'a Scene,
    method: TreeMethod,
    trees: &'a [PassTree],
    frame: crate::camera::CameraFrame,
    jitter: SubPixel,
    bound: f32,
    eps: f32,
    compensate: bool,
    seed: u64,
    width: usize,
}

impl Shading<'_> {
    /// The cut of `pt` at `rx`, with shadow rays through the scene; `key` seeds a
    /// stochastic cut's samples.
    fn cut(&self, pt: &PassTree, rx: &Receiver, scratch: &mut CutScratch, key: u64) -> CutResult {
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
        match self.method {
            TreeMethod::Lightcut(cs) => pt.tree.lightcut(rx, bound, &cs, scratch, eval),
            TreeMethod::Stochastic { samples } => {
                let mut rng = sample_rng(key);
                pt.tree
                    .stochastic_cut(rx, bound, samples, scratch, &mut rng, eval)
            }
        }
    }

    /// One pixel's VPL and emitted radiance sums over the passes; adds its energy
    /// statistics to `st` and its cut sizes to `tally`.
    fn pixel(
        &self,
        row: usize,
        col: usize,
        scratch: &mut CutScratch,
        st: &mut RowStats,
        tally: &mut CutTally,
    ) -> (DVec3, DVec3) {
        let scene = self.scene;
        let m = self.trees.len();
        let pixel = (row * self.width + col) as u64;
        let shift = self.jitter.shift(pixel);
        let (mut vacc, mut eacc) = (DVec3::ZERO, DVec3::ZERO);
        for (k, pt) in self.trees.iter().enumerate() {
            let off = self.jitter.offset(pixel, shift, k);
            let ray = self.frame.ray(col as f32 + off.x, row as f32 + off.y);
            let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let mat = scene.material(hit.material);
            if hit.front_face {
                eacc += mat.emission.as_dvec3();
            }
            let brdf = mat.brdf();
            if (brdf.diffuse == Vec3::ZERO && !brdf.is_glossy()) || brdf.is_specular() {
                continue;
            }
            let wo = -ray.dir.normalize();
            let key = hash3(self.seed, pixel, k as u64);
            if !pt.lights.is_empty() {
                let rx = receiver(&hit, wo, brdf);
                let r = self.cut(pt, &rx, scratch, key);
                st.3 += u64::from(r.stats.shadow_rays);
                tally.cuts += 1;
                tally.size_sum += u64::from(r.stats.cut_size);
                tally.max = tally.max.max(r.stats.cut_size);
                st.0 += f64::from(mean3(r.estimate.value));
                st.1 += f64::from(mean3(r.estimate.removed));
                vacc += r.estimate.value.as_dvec3();
            }
            if self.compensate && (pt.owns_emission || !pt.lights.is_empty()) {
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
                    scene,
                    &hit,
                    wo,
                    brdf,
                    self.bound,
                    self.eps,
                    m,
                    pt.owns_emission,
                    [self.seed, pixel, k as u64],
                    radiance,
                );
                st.3 += n;
                st.2 += f64::from(mean3(comp));
                vacc += comp.as_dvec3();
            }
        }
        (vacc, eacc)
    }
}

/// The receiver of a hit seen from `wo`.
fn receiver(hit: &SurfaceHit, wo: Vec3, brdf: Brdf) -> Receiver {
    Receiver {
        position: hit.position,
        normal: hit.normal,
        wo,
        brdf,
    }
}
