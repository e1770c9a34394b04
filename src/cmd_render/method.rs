//! `--gather`: brute force over every VPL of a pass, or a many-light cut through a light tree
//! (lightcuts, stochastic lightcuts), as [`pipeline::GatherMethod`].

use anyhow::{Result, bail};
use radiosity::gather::{self, TreeMethod, TreeShading};
use radiosity::lighttree::{CutSettings, DEFAULT_ERROR, DEFAULT_MAX_CUT};
use radiosity::pipeline;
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
    #[arg(long, value_name = "F", allow_negative_numbers = true,
          value_parser = crate::limits::f32_in_range)]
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
    fn shading(&self) -> TreeShading {
        self.tree_shading
            .map_or(TreeShading::Surfaces, ShadingArg::shading)
    }

    /// The gather method these options ask for; one clear error for options that do not
    /// go together (the values themselves are checked by the pipeline).
    pub(super) fn method(&self) -> Result<pipeline::GatherMethod> {
        if self.gather == GatherMethod::Brute {
            if self.lightcut_error.is_some() || self.max_cut.is_some() {
                bail!("--lightcut-error and --max-cut need --gather lightcuts or stochastic");
            }
            if self.tree_shading.is_some() {
                bail!("--tree-shading needs --gather lightcuts or stochastic");
            }
            return Ok(pipeline::GatherMethod::Brute);
        }
        let method = match self.gather {
            GatherMethod::Stochastic => TreeMethod::Stochastic {
                samples: self.max_cut.unwrap_or(gather::DEFAULT_STOCHASTIC_SAMPLES),
            },
            _ => TreeMethod::Lightcut(CutSettings {
                error: self.lightcut_error.unwrap_or(DEFAULT_ERROR),
                max_cut: self.max_cut.unwrap_or(DEFAULT_MAX_CUT),
            }),
        };
        Ok(pipeline::GatherMethod::Tree {
            method,
            shading: self.shading(),
        })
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
}
