//! `--gather`: brute force over every VPL of a pass, or a many-light cut through a light tree
//! (lightcuts, stochastic lightcuts), and what the record says of the trees.

use super::Backend;
use anyhow::{Result, bail};
use radiosity::gather::{self, Gatherer, TreeGather, TreeMethod, TreeShading, TreeStats};
use radiosity::lighttree::{CutSettings, DEFAULT_ERROR, DEFAULT_MAX_CUT};
use radiosity::{Accumulation, Scene};
use serde::Serialize;
use std::path::Path;

/// The `--compare-threshold` of a render that is not a lightcut: lightcuts' default ε.
const DEFAULT_COMPARE_THRESHOLD: f64 = 0.02;

/// How the VPLs are gathered at a shading point.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GatherMethod {
    /// Every VPL of the pass slice, one shadow ray each.
    Brute,
    /// Lightcuts (Walter et al. 2005): a cut through a light tree, refined until every
    /// cluster's error bound is below --lightcut-error of the estimate.
    Lightcuts,
    /// Stochastic lightcuts (Yuksel 2019): --max-cut clusters, one importance-sampled VPL
    /// each; unbiased for the brute-force sum.
    Stochastic,
}

impl GatherMethod {
    pub(super) fn name(self) -> &'static str {
        match self {
            GatherMethod::Brute => "brute",
            GatherMethod::Lightcuts => "lightcuts",
            GatherMethod::Stochastic => "stochastic",
        }
    }
}

/// The gather-method options of `ir render`.
#[derive(clap::Args, Debug, Clone)]
pub struct MethodArgs {
    /// Gather method: brute (every VPL), lightcuts or stochastic (light tree, CPU only; no
    /// interleaving, no mirror scenes). The tree methods shade a pixel's rays on one surface
    /// with one cut (see --tree-shading; --passes 16 resolves the edges), and their `--clamp
    /// auto` starts from one unit per 96 VPLs (per 24 VPLs of a pass with --tree-shading
    /// passes; at least 10).
    #[arg(long, value_enum, default_value = "brute")]
    pub gather: GatherMethod,
    /// Lightcuts: relative error threshold of a cluster, strictly between 0 and 1 [default: 0.02].
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub lightcut_error: Option<f32>,
    /// Largest cut (lightcuts) [default: 1000], or samples per shading point and pass
    /// (stochastic) [default: 64].
    #[arg(long, value_name = "K")]
    pub max_cut: Option<usize>,
    /// Lightcuts and stochastic: also write FILE.png, each pixel's mean cut size over its
    /// passes in viridis on a log scale from 1 to the largest (stated in the record), and the
    /// values themselves in FILE.exr.
    #[arg(long, value_name = "FILE.png")]
    pub cut_map: Option<std::path::PathBuf>,
    /// With --compare: the per-pixel relative error above which a pixel counts in
    /// `compare.pixels_over_threshold` [default: the --lightcut-error with --gather
    /// lightcuts, else 0.02].
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub compare_threshold: Option<f64>,
    /// Lightcuts and stochastic: how a pixel's camera rays (one per pass) are shaded
    /// [default: surfaces].
    #[arg(long, value_enum)]
    pub tree_shading: Option<ShadingArg>,
}

/// `--tree-shading`: [`TreeShading`] on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadingArg {
    /// A tree per pass slice and a cut per pass and pixel: the brute-force sum, exactly.
    Passes,
    /// One tree over all VPLs; the rays of a pixel on one plane share a cut at their
    /// centroid, weighted by their share (multisample anti-aliasing), so many passes cost
    /// about one cut per pixel.
    Surfaces,
}

impl ShadingArg {
    fn shading(self) -> TreeShading {
        match self {
            ShadingArg::Passes => TreeShading::Passes,
            ShadingArg::Surfaces => TreeShading::Surfaces,
        }
    }
}

impl MethodArgs {
    /// How the tree gatherers shade a pixel's rays (`--tree-shading`).
    pub(super) fn shading(&self) -> TreeShading {
        self.tree_shading
            .map_or(TreeShading::Surfaces, ShadingArg::shading)
    }

    /// The memory pre-check of a `width × height` render of at most `total_vpls` VPLs with
    /// this gather method (the tree methods add their light trees).
    pub(super) fn check_memory(&self, width: usize, height: usize, total_vpls: u64) -> Result<()> {
        let trees = match self.gather {
            GatherMethod::Brute => 0,
            _ => radiosity::lighttree::LightTree::planned_bytes(total_vpls as usize),
        };
        crate::limits::check_memory(
            radiosity::pipeline::memory::gather_bytes(width, height, total_vpls)
                .saturating_add(trees),
            &format!(
                "a {width}×{height} render of {total_vpls} VPLs{}",
                if trees > 0 {
                    " with its light trees"
                } else {
                    ""
                }
            ),
        )
    }

    /// Refuses the output options that do not fit the render: `--cut-map` without a whole
    /// tree render or over the render's own images (`output`), `--compare-threshold` without
    /// `--compare` or not positive.
    pub(super) fn check_outputs(&self, output: &Path, partial: bool, compare: bool) -> Result<()> {
        let tree = self.gather != GatherMethod::Brute;
        super::cutmap::check(self.cut_map.as_deref(), output, tree, partial)?;
        if let Some(t) = self.compare_threshold {
            if !compare {
                bail!("--compare-threshold needs --compare REF.exr");
            }
            if !(t > 0.0 && t.is_finite()) {
                bail!("--compare-threshold {t}: must be a positive number");
            }
        }
        Ok(())
    }

    /// The bound `--clamp auto` starts from, before the pilot raises it, for a render of
    /// `vpls` planned VPLs over `passes`: the brute-force default, or the tree gatherers'
    /// weaker one ([`TreeShading::clamp`]). It reads only the plan, so every part of a
    /// split render starts from the same bound.
    pub(super) fn auto_clamp(&self, vpls: u64, passes: u32) -> f32 {
        match self.gather {
            GatherMethod::Brute => gather::DEFAULT_CLAMP,
            GatherMethod::Lightcuts | GatherMethod::Stochastic => {
                self.shading().clamp(vpls, passes)
            }
        }
    }

    /// The relative error of `compare.pixels_over_threshold`: `--compare-threshold`, else
    /// the lightcut error ε (the bound each cluster was refined to), else 0.02.
    pub(super) fn compare_threshold(&self) -> f64 {
        match (self.compare_threshold, self.gather) {
            (Some(t), _) => t,
            // ε is an f32: its shortest decimal, so that 0.02 is 0.02 and not 0.0199999995….
            (None, GatherMethod::Lightcuts) => {
                let e = self.lightcut_error.unwrap_or(DEFAULT_ERROR);
                e.to_string().parse().unwrap_or(f64::from(e))
            }
            _ => DEFAULT_COMPARE_THRESHOLD,
        }
    }

    /// The gatherer for `backend`, `scene` and these options; one clear error for options
    /// that do not go together.
    pub(super) fn gatherer(
        &self,
        backend: Backend,
        scene: &Scene,
        shadow_face: Option<u32>,
    ) -> Result<Box<dyn Gatherer + Send>> {
        if shadow_face.is_some() && backend != Backend::Gpu {
            bail!("--shadow-face sets the GPU's shadow maps; it needs --backend gpu");
        }
        let error = self.lightcut_error.unwrap_or(DEFAULT_ERROR);
        if !(error > 0.0 && error < 1.0) {
            bail!("--lightcut-error {error}: must lie strictly between 0 and 1");
        }
        if self.max_cut == Some(0) {
            bail!("--max-cut 0: a cut must hold at least one cluster");
        }
        if self.gather == GatherMethod::Brute {
            if self.lightcut_error.is_some() || self.max_cut.is_some() {
                bail!("--lightcut-error and --max-cut need --gather lightcuts or stochastic");
            }
            if self.tree_shading.is_some() {
                bail!("--tree-shading needs --gather lightcuts or stochastic");
            }
            return backend.gatherer(scene, shadow_face);
        }
        if backend == Backend::Gpu {
            bail!(
                "--gather {} runs on the CPU only; use --backend cpu or --gather brute",
                self.gather.name()
            );
        }
        let method = match self.gather {
            GatherMethod::Stochastic => TreeMethod::Stochastic {
                samples: self.max_cut.unwrap_or(gather::DEFAULT_STOCHASTIC_SAMPLES),
            },
            _ => TreeMethod::Lightcut(CutSettings::new(
                error,
                self.max_cut.unwrap_or(DEFAULT_MAX_CUT),
            )?),
        };
        Ok(Box::new(TreeGather::with_shading(method, self.shading())))
    }
}

/// The `lightcuts` part of the record: the cut and tree statistics of a tree gather.
#[derive(Serialize)]
pub(super) struct TreeRecord {
    pub(super) method: &'static str,
    /// `passes` or `surfaces` (`--tree-shading`).
    pub(super) shading: &'static str,
    pub(super) lightcut_error: Option<f32>,
    pub(super) max_cut: usize,
    pub(super) cuts: u64,
    pub(super) mean_cut_size: f64,
    pub(super) largest_cut_size: u32,
    pub(super) shadow_rays_per_pixel: f64,
    pub(super) tree_build_s: f64,
    pub(super) tree_bytes: usize,
    /// The `--cut-map` written (after the record is built, so filled in then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) cut_map: Option<super::cutmap::CutMapRecord>,
}

impl TreeRecord {
    /// The record of `g`'s last gather, `acc`, if `g` is a tree gatherer.
    pub(super) fn of(a: &MethodArgs, g: &dyn Gatherer, acc: &Accumulation) -> Option<Self> {
        let stats = g.tree_stats()?;
        Some(Self::new(a, stats, acc.shadow_rays, acc.width * acc.height))
    }

    fn new(a: &MethodArgs, stats: TreeStats, shadow_rays: u64, pixels: usize) -> Self {
        let stochastic = a.gather == GatherMethod::Stochastic;
        Self {
            method: a.gather.name(),
            shading: a.shading().name(),
            lightcut_error: (!stochastic).then(|| a.lightcut_error.unwrap_or(DEFAULT_ERROR)),
            max_cut: a.max_cut.unwrap_or(if stochastic {
                gather::DEFAULT_STOCHASTIC_SAMPLES
            } else {
                DEFAULT_MAX_CUT
            }),
            cuts: stats.cuts,
            mean_cut_size: stats.mean_cut,
            largest_cut_size: stats.max_cut,
            shadow_rays_per_pixel: shadow_rays as f64 / pixels.max(1) as f64,
            tree_build_s: stats.build_seconds,
            tree_bytes: stats.bytes,
            cut_map: None,
        }
    }
}
