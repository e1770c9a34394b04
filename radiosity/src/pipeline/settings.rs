//! The settings of a whole render: the walk and gather settings ([`RenderConfig`]) and the
//! choices around them — how the VPLs are made, how they are gathered and on which device,
//! the clamp rule, culling, the part of the VPL list, and an error target.

use crate::RenderConfig;
use crate::error::{Error, Result};
use crate::gather::{DEFAULT_CLAMP, DEFAULT_STOCHASTIC_SAMPLES, TreeMethod, TreeShading};
use crate::lighttree::CutSettings;
use crate::pipeline::target::TargetSettings;
use crate::scene::Scene;
use crate::shard::Shard;
use crate::vpl::bidirectional::SelectionSettings;
use crate::vpl::cull::CullSettings;
use crate::vpl::metropolis::MetropolisSettings;
use crate::vpl::reverse::ReverseSettings;
use crate::vpl::{WalkPlan, WalkSettings};

/// How the VPLs are made.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum VplSampling {
    /// Keller's quasi-random walk from the luminaires.
    #[default]
    Standard,
    /// `K` times the paths as walk candidates, then as many VPLs as the standard walk makes,
    /// drawn in proportion to their light on camera-visible points (Segovia et al. 2006);
    /// unbiased. The selection's seed is the render's.
    Bidirectional(SelectionSettings),
    /// Light paths sampled by a Metropolis–Hastings chain in proportion to their light on
    /// camera-visible points (Segovia et al. 2007). The chain's seed is the render's.
    Metropolis(MetropolisSettings),
}

impl VplSampling {
    /// `standard`, `bidirectional` or `metropolis`.
    pub fn name(&self) -> &'static str {
        match self {
            VplSampling::Standard => "standard",
            VplSampling::Bidirectional(_) => "bidirectional",
            VplSampling::Metropolis(_) => "metropolis",
        }
    }

    /// The walk that makes the VPLs: `walk` itself, or for the selection its candidate walk of
    /// `K` times the paths.
    ///
    /// ```
    /// use radiosity::pipeline::VplSampling;
    /// use radiosity::vpl::bidirectional::SelectionSettings;
    /// use radiosity::WalkSettings;
    /// let walk = WalkSettings { paths: 100, ..Default::default() };
    /// let s = VplSampling::Bidirectional(SelectionSettings::default());
    /// assert_eq!(s.candidate_walk(&walk)?.paths, 1600);
    /// let huge = WalkSettings { paths: u32::MAX, ..Default::default() };
    /// assert!(s.candidate_walk(&huge).is_err());
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn candidate_walk(&self, walk: &WalkSettings) -> Result<WalkSettings> {
        let VplSampling::Bidirectional(s) = self else {
            return Ok(*walk);
        };
        let paths = walk
            .paths
            .checked_mul(s.candidates)
            .ok_or_else(|| Error::InvalidSetting {
                name: "paths",
                reason: format!(
                    "{} paths × {} candidates is more paths than a walk can make",
                    walk.paths, s.candidates
                ),
            })?;
        Ok(WalkSettings { paths, ..*walk })
    }

    /// The most VPLs the sampling can make, for memory estimates: the walk's `plan`, or for
    /// the chain about as many per stored path as per walk path (Russian roulette by `ρ̄`).
    pub fn planned_vpls(&self, scene: &Scene, walk: &WalkSettings, plan: &WalkPlan) -> Result<u64> {
        Ok(match self {
            VplSampling::Metropolis(m) => {
                let chain = WalkSettings {
                    paths: m.chain_length.saturating_add(1),
                    ..*walk
                };
                WalkPlan::new(scene, &chain)?.max_vpls()
            }
            _ => plan.max_vpls(),
        })
    }

    /// Candidates per kept VPL: the selection's `K`, 1 for the others.
    pub fn candidates(&self) -> u32 {
        match self {
            VplSampling::Bidirectional(s) => s.candidates,
            _ => 1,
        }
    }

    fn check(&self) -> Result<()> {
        match self {
            VplSampling::Standard => Ok(()),
            VplSampling::Bidirectional(s) => s.check(),
            VplSampling::Metropolis(m) => m.check(),
        }
    }
}

/// How the VPLs are gathered at a shading point.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum GatherMethod {
    /// Every VPL of the pass slice, one shadow ray each.
    #[default]
    Brute,
    /// A cut through a light tree of the VPLs (lightcuts or stochastic lightcuts), with the
    /// camera rays of a pixel shaded as `shading` says. CPU only.
    Tree {
        /// Which cut.
        method: TreeMethod,
        /// A cut per pass, or one per surface a pixel covers.
        shading: TreeShading,
    },
}

impl GatherMethod {
    /// Lightcuts with the default error and cut size, shading surfaces.
    pub fn lightcuts() -> Self {
        GatherMethod::Tree {
            method: TreeMethod::Lightcut(CutSettings::default()),
            shading: TreeShading::Surfaces,
        }
    }

    /// Stochastic lightcuts with the default sample count, shading surfaces.
    pub fn stochastic() -> Self {
        GatherMethod::Tree {
            method: TreeMethod::Stochastic {
                samples: DEFAULT_STOCHASTIC_SAMPLES,
            },
            shading: TreeShading::Surfaces,
        }
    }

    /// `brute`, `lightcuts` or `stochastic`.
    pub fn name(&self) -> &'static str {
        match self {
            GatherMethod::Brute => "brute",
            GatherMethod::Tree {
                method: TreeMethod::Lightcut(_),
                ..
            } => "lightcuts",
            GatherMethod::Tree {
                method: TreeMethod::Stochastic { .. },
                ..
            } => "stochastic",
        }
    }

    /// The bound the automatic clamp starts from for `vpls` planned VPLs over `passes`: the
    /// brute-force default, or the tree gatherers' weaker one ([`TreeShading::clamp`]). It
    /// reads only the plan, so every part of a split render starts from the same bound.
    pub fn auto_clamp(&self, vpls: u64, passes: u32) -> f32 {
        match self {
            GatherMethod::Brute => DEFAULT_CLAMP,
            GatherMethod::Tree { shading, .. } => shading.clamp(vpls, passes),
        }
    }

    fn check(&self) -> Result<()> {
        match self {
            GatherMethod::Brute => Ok(()),
            GatherMethod::Tree { method, .. } => method.check(),
        }
    }
}

/// Where the gather runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// Multi-threaded CPU gatherers (rayon, in the calling thread pool).
    #[default]
    Cpu,
    /// wgpu: shadow-mapped hemicubes per VPL group, accumulated in f32 and folded into f64;
    /// the CPU meanwhile adds the bias compensation and the light past mirrors and glass.
    Gpu {
        /// Side of a hemicube face in texels (even), or `None`: chosen by a pilot.
        shadow_face: Option<u32>,
    },
}

impl Backend {
    /// `cpu` or `gpu`.
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu { .. } => "gpu",
        }
    }
}

/// VPL culling before the gather (zero-power VPLs are always skipped by the gatherers).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Cull {
    /// Drop VPLs that face away from every surface a coarse grid of camera rays sees.
    pub facing: bool,
    /// Also drop VPLs whose estimated contribution is below this fraction of the average VPL's.
    pub threshold: Option<f64>,
}

impl Cull {
    /// The culling settings of a gather with `clamp`; `secondary` where the gather also
    /// evaluates VPLs at points the camera does not see (the compensation, specular chains).
    pub(crate) fn settings(&self, secondary: bool, clamp: Option<f32>) -> CullSettings {
        CullSettings {
            facing: self.facing,
            threshold: self.threshold,
            secondary,
            clamp,
            ..CullSettings::default()
        }
    }
}

/// Everything a render does besides the scene: what [`crate::pipeline::render`] runs and
/// `ir render` parses its flags into.
///
/// ```
/// use radiosity::pipeline::{GatherMethod, RenderSettings, VplSampling};
/// let mut s = RenderSettings::default();
/// s.config.walk.paths = 1024;
/// s.gather = GatherMethod::lightcuts();
/// s.sampling = VplSampling::Bidirectional(Default::default());
/// assert!(s.auto_clamp && s.target.is_none());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// The walk, its sequence and seed, and the gather settings. With [`Self::auto_clamp`]
    /// the gather's clamp is chosen by the render (`config.gather.clamp` is not read); an
    /// open VPL range (`config.gather.vpl_range` ending at `usize::MAX`) ends at the walk's
    /// last VPL.
    pub config: RenderConfig,
    /// The automatic clamp: the gather method's bound ([`GatherMethod::auto_clamp`]), raised
    /// by a pilot where it would remove more than [`crate::gather::clamp_pilot::DEFAULT_CLAMP_SHARE`]
    /// of the VPL light. `false`: `config.gather.clamp` as given (`None`: unclamped).
    pub auto_clamp: bool,
    /// How the VPLs are made.
    pub sampling: VplSampling,
    /// Reverse VPLs added to the walk's or the selection's (not with Metropolis); their
    /// `candidates` and `seed` are the render's.
    pub reverse: Option<ReverseSettings>,
    /// How they are gathered.
    pub gather: GatherMethod,
    /// Where.
    pub backend: Backend,
    /// Culling before the gather (`None`: none).
    pub cull: Option<Cull>,
    /// Gather only this part of the walk's VPL list (instead of `config.gather.vpl_range`).
    pub shard: Option<Shard>,
    /// Add independent batches until the estimated relative RMSE meets a target.
    pub target: Option<TargetSettings>,
    /// Keep the gathered VPL set in the result ([`crate::pipeline::Render::vpls`]).
    pub keep_vpls: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            config: RenderConfig::default(),
            auto_clamp: true,
            sampling: VplSampling::Standard,
            reverse: None,
            gather: GatherMethod::Brute,
            backend: Backend::Cpu,
            cull: None,
            shard: None,
            target: None,
            keep_vpls: false,
        }
    }
}

impl RenderSettings {
    /// Checks every choice and the ways they combine, before anything runs.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, reason: &str| {
            Err(Error::InvalidSetting {
                name,
                reason: reason.to_string(),
            })
        };
        self.sampling.check()?;
        self.gather.check()?;
        if let Some(r) = &self.reverse {
            if matches!(self.sampling, VplSampling::Metropolis(_)) {
                return bad(
                    "reverse-vpls",
                    "reverse VPLs need the standard or the bidirectional VPL sampling",
                );
            }
            ReverseSettings {
                candidates: self.sampling.candidates(),
                ..*r
            }
            .check()?;
        }
        if let (GatherMethod::Tree { .. }, Backend::Gpu { .. }) = (self.gather, self.backend) {
            return Err(Error::InvalidSetting {
                name: "gather",
                reason: format!(
                    "{} runs on the CPU only; use the CPU backend or the brute-force gather",
                    self.gather.name()
                ),
            });
        }
        if self.shard.is_some() && self.config.gather.vpl_range.is_some() {
            return bad("shard", "a shard and a VPL range cannot be combined");
        }
        if let Some(t) = &self.target {
            if self.shard.is_some() || self.config.gather.vpl_range.is_some() {
                return bad(
                    "target-rmse",
                    "an error target renders whole images: it cannot be combined with a VPL range or a shard",
                );
            }
            if !self.config.sequence.is_randomized() {
                return Err(Error::InvalidSetting {
                    name: "target-rmse",
                    reason: format!(
                        "an error target needs a randomised sequence ('{}' gives the same VPLs for every batch): use lms-sobol, owen-sobol, scrambled-halton or random",
                        self.config.sequence.name()
                    ),
                });
            }
            if self.keep_vpls {
                return bad(
                    "vpls-out",
                    "the VPLs of an error target's batches are not kept: render without a target",
                );
            }
            t.check()?;
        }
        if let Some(c) = &self.cull {
            c.settings(true, None).check()?;
        }
        crate::scene::camera::check_resolution(self.config.gather.width, self.config.gather.height)
    }
}
