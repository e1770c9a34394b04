//! # radiosity — Instant Radiosity (Keller 1997) on the CPU, with an unbiased reference
//!
//! * [`Scene`]: triangle meshes with Lambertian materials, area lights chosen by power and a
//!   pinhole [`Camera`], validated into typed errors ([`Error`]) and packed with a binned-SAH
//!   [`trace::bvh::Bvh`]. The measured Cornell box and a two-room scene lit through a door are built
//!   in ([`scene::builtin`]); user scenes come from OBJ + MTL files and a small TOML/JSON scene file
//!   ([`scene::loader`]).
//! * Phase 1, [`vpl`]: Keller's quasi-random walk with fractional absorption, driven by any
//!   [`sampling::Sequence`].
//! * Phase 2, [`gather`]: gathering the virtual point lights behind one interface
//!   ([`gather::Gatherer`]: Lambertian and general CPU gatherers, a wgpu one), with a clamped
//!   geometry term, bias compensation, interleaving and jittered-Hammersley anti-aliasing
//!   passes; partial renders by VPL range merge exactly. [`pipeline::render`] runs both phases.
//! * [`reference`](mod@reference): an independent path tracer (next-event estimation, cosine sampling,
//!   Russian roulette) for ground truth, and [`reference::metrics`] to compare images.
//!
//! ```
//! use radiosity::{cornell_box, RenderConfig, pipeline::render};
//! let scene = cornell_box().unwrap();
//! let mut cfg = RenderConfig::default();
//! cfg.walk.paths = 16;
//! cfg.gather.width = 8;
//! cfg.gather.height = 8;
//! cfg.gather.passes = 4;
//! let (vpls, acc) = render(&scene, &cfg).unwrap();
//! let image = acc.image();
//! assert!(vpls.vpls.len() >= 16);
//! assert!(image.is_finite());
//! // Red wall on the left, green on the right (row 4 is mid-height).
//! let (l, r) = (image.get(0, 4), image.get(7, 4));
//! assert!(l.x > l.y && r.y > r.x);
//! ```
#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod convergence;
mod error;
pub mod gather;
pub mod gpu;
mod hash;
pub mod image;
pub mod lighttree;
pub mod output;
pub mod pipeline;
pub mod reference;
pub mod scene;
pub mod trace;
pub mod vpl;

pub use error::{Error, Result};
pub use gather::{Accumulation, AntiAliasing, GatherSettings};
pub use image::Image;
pub use scene::camera::Camera;
pub use scene::cornell::cornell_box;
pub use scene::{Material, MaterialId, Scene, SceneBuilder};
pub use vpl::{Vpl, VplSet, WalkPlan, WalkSettings};

/// The vector types of the API (so that dependants use the same glam version).
pub use glam;

use sampling::{SequenceKind, SequenceOptions, build_sequence};

/// Default number of light paths `N` (with the Cornell box's `ρ̄ ≈ 0.58`, about 7 900 VPLs;
/// measured in `docs/renderer.md`).
pub const DEFAULT_PATHS: u32 = 4096;
/// Default walk sequence: Sobol with random linear scrambling and a digital shift, the most
/// accurate of the sequences measured against the path-traced reference
/// (`docs/renderer.md`).
pub const DEFAULT_SEQUENCE: SequenceKind = SequenceKind::LmsSobol;

/// Everything an Instant Radiosity render needs besides the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderConfig {
    /// Phase 1 settings.
    pub walk: WalkSettings,
    /// The sequence driving the walk.
    pub sequence: SequenceKind,
    /// Seed of randomised sequences (the gather's jitter has its own, in `gather.seed`).
    pub seed: u64,
    /// Phase 2 settings.
    pub gather: GatherSettings,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            walk: WalkSettings {
                paths: DEFAULT_PATHS,
                ..WalkSettings::default()
            },
            sequence: DEFAULT_SEQUENCE,
            seed: 0,
            gather: GatherSettings::default(),
        }
    }
}

/// Builds the walk's sequence (with as many dimensions as the walk needs) and runs Phase 1.
pub fn walk(scene: &Scene, config: &RenderConfig) -> Result<VplSet> {
    walk_planned(scene, config, &WalkPlan::new(scene, &config.walk)?)
}

/// [`walk`] with the plan already worked out (it must be `WalkPlan::new(scene, &config.walk)`;
/// a caller that checked the plan, e.g. for memory, walks without planning again).
pub fn walk_planned(scene: &Scene, config: &RenderConfig, plan: &WalkPlan) -> Result<VplSet> {
    // Skip point 0: for the unscrambled sequences it is the origin, which starts path 0 exactly
    // on a luminaire vertex and sends it along the luminaire's edge lines, where it can slip
    // between faces that meet there (a measure-zero start that a sequence hits by design).
    let opts = SequenceOptions {
        seed: config.seed,
        skip: 1,
        count: Some(plan.paths() + 1),
    };
    let seq = build_sequence(config.sequence, plan.dims(), &opts)?;
    vpl::generate_vpls(scene, seq.as_ref(), plan)
}
