//! How a tree gather shades: the cut it takes ([`TreeMethod`]), how a pixel's camera rays
//! share cuts ([`TreeShading`]) and the clamps that go with them, and the shading of one
//! camera hit with a cut through a pass's tree ([`Shading`]).

use crate::error::{Error, Result};
use crate::gather::DEFAULT_CLAMP;
use crate::gather::accumulation::RowStats;
use crate::gather::compensation::compensate_with;
use crate::gather::offsets::SubPixel;
use crate::hash::hash3;
use crate::lighttree::{
    Contribution, CutResult, CutScratch, CutSettings, Light, LightTree, Receiver, sample_rng,
};
use crate::scene::brdf::Brdf;
use crate::scene::geometry::{mean3, offset_origin};
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};

/// Default number of samples (cut size) of a stochastic lightcut per shading point.
pub const DEFAULT_STOCHASTIC_SAMPLES: usize = 64;

/// VPLs of a pass per unit (of `1/D²`) of the tree gatherers' default clamp ([`tree_clamp`]).
pub const TREE_CLAMP_VPLS: f64 = 24.0;

/// VPLs per unit (of `1/D²`) of the default clamp of a tree gather shading surfaces
/// ([`TreeShading::clamp`]).
pub const SURFACE_CLAMP_VPLS: f64 = 96.0;

/// The tree gatherers' default geometry-term clamp, in units of `1/D²`, for `vpls` VPLs over
/// `passes` passes: one unit per [`TREE_CLAMP_VPLS`] VPLs of a pass, and never below the
/// brute-force [`DEFAULT_CLAMP`].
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
    (per_pass / TREE_CLAMP_VPLS).max(f64::from(DEFAULT_CLAMP)) as f32
}

/// Which cut a [`TreeGather`](super::TreeGather) takes.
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

/// How a [`TreeGather`](super::TreeGather) spends a pixel's camera rays (one per pass).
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
    /// [`DEFAULT_CLAMP`]).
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
                (vpls as f64 / SURFACE_CLAMP_VPLS).max(f64::from(DEFAULT_CLAMP)) as f32
            }
        }
    }
}

/// One pass's tree (or, shading surfaces, the one tree) and the lights it indexes.
pub(super) struct PassTree {
    pub(super) lights: Vec<Light>,
    pub(super) tree: LightTree,
    /// Whether this part adds the pass's emission terms (see `pass_trees`).
    pub(super) owns_emission: bool,
}

/// Cut sizes counted over a row.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CutTally {
    pub(super) cuts: u64,
    pub(super) size_sum: u64,
    pub(super) max: u32,
}

impl CutTally {
    /// Counts cut `r` and adds its shadow rays and its energies, weighted by `w`, to `st`.
    pub(super) fn add(&mut self, r: &CutResult, st: &mut RowStats, w: f64) {
        st.shadow_rays += u64::from(r.stats.shadow_rays);
        self.cuts += 1;
        self.size_sum += u64::from(r.stats.cut_size);
        self.max = self.max.max(r.stats.cut_size);
        st.kept += w * f64::from(mean3(r.estimate.value));
        st.clamped += w * f64::from(mean3(r.estimate.removed));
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
    pub(super) fn pixel(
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
        st.shadow_rays += n;
        st.compensated += f64::from(mean3(comp));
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
