//! # radiosity — Keller's Instant Radiosity (SIGGRAPH 1997), with an independent reference
//!
//! A render is Keller's two phases and what supports them, one folder each:
//!
//! * [`scene`]: triangle meshes, materials (Lambertian, glossy, mirror, glass) and their BRDFs,
//!   area lights chosen by power, the pinhole [`Camera`]; the measured Cornell box and a
//!   two-room scene built in ([`scene::builtin`]), user scenes from OBJ + MTL and a small
//!   TOML/JSON scene file ([`scene::loader`]).
//! * [`trace`]: the BVH and the shadow-ray occluders, specular chains through mirrors and
//!   glass, and the luminaires' virtual images in planar mirrors.
//! * Phase 1, [`vpl`]: the virtual point lights — Keller's quasi-random walk driven by any
//!   [`sampling::Sequence`], the bidirectional selection, Metropolis sampling, reverse VPLs,
//!   culling.
//! * Phase 2, [`gather`]: one [`gather::Gatherer`] interface — brute force on the CPU
//!   (Lambertian and general materials), light trees ([`lighttree`]: lightcuts and
//!   stochastic lightcuts) and the GPU ([`gpu`], wgpu) — with a clamped geometry term, the
//!   clamp's pilot and bias compensation, interleaving and anti-aliasing passes; partial
//!   renders by VPL range merge exactly.
//! * [`pipeline`]: the whole render as `ir render` runs it, from typed settings to the
//!   accumulation and the record of what ran.
//! * [`reference`](mod@reference): an independent path tracer for ground truth, and the metrics that compare
//!   images; [`output`]: EXR, PNG and partial-render files; [`convergence`]: the studies.
//!
//! ```
//! use radiosity::pipeline::{RenderSettings, render};
//! let scene = radiosity::cornell_box()?;
//! let mut s = RenderSettings::default();
//! (s.config.gather.width, s.config.gather.height, s.config.gather.passes) = (8, 8, 4);
//! s.config.walk.paths = 16;
//! let out = render(&scene, &s, &())?;
//! let image = out.accumulation.image();
//! assert!(out.record.vpl_count >= 16 && image.is_finite());
//! // Red wall on the left, green on the right (row 4 is mid-height).
//! let (l, r) = (image.get(0, 4), image.get(7, 4));
//! assert!(l.x > l.y && r.y > r.x);
//! # Ok::<(), radiosity::Error>(())
//! ```
#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod bounded_read;
pub mod convergence;
mod error;
pub mod gather;
pub mod gpu;
mod hash;
pub mod image;
pub mod lighttree;
pub mod limits;
pub mod output;
pub mod pipeline;
pub mod reference;
pub mod scene;
pub mod shard;
pub mod trace;
pub mod vpl;

pub use error::{Error, Result};
pub use gather::{Accumulation, AntiAliasing, GatherSettings};
pub use image::Image;
pub use pipeline::config::{DEFAULT_PATHS, DEFAULT_SEQUENCE, RenderConfig};
pub use scene::camera::Camera;
pub use scene::cornell::cornell_box;
pub use scene::{Material, MaterialId, Scene, SceneBuilder};
pub use vpl::{Vpl, VplSet, WalkPlan, WalkSettings, walk, walk_planned};

/// The vector types of the API (so that dependants use the same glam version).
pub use glam;
