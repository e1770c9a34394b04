//! Many-light gathering: a light tree over the VPLs, lightcuts (Walter et al., SIGGRAPH 2005)
//! and stochastic lightcuts (Yuksel, HPG 2019).
//!
//! * [`Light`]: a VPL with its glossy lobe resolved, its exact unshadowed
//!   [`Light::contribution`] to a [`Receiver`] (the CPU gathers' formula: receiver BRDF ×
//!   the VPL's intensity with its lobe evaluated towards the receiver × the clamped geometry
//!   term), and [`Light::intensity_bound`], the most it can send per unit geometry term.
//! * [`LightTree`]: a binary tree in flat arrays, built top-down over Morton codes (see
//!   [`build`] for why), whose nodes hold the summed intensity bound, a representative drawn in
//!   proportion to it, the box of the positions and the cone of the normals.
//! * [`bounds`]: the cluster error bound (material × clamped geometry term from the box's
//!   distance and the cones × intensity) and Yuksel's importance.
//! * [`LightTree::lightcut`]: the refined cut with its relative error threshold and largest
//!   size; [`LightTree::stochastic_cut`]: `k` clusters, one importance-sampled light each,
//!   unbiased for the sum over all lights.
//!
//! Both kernels take a closure returning one light's exact *visible* contribution, so the
//! caller supplies shadow rays, the clamp and its accounting; the kernels count the calls.

pub mod bounds;
pub mod build;
pub mod cut;
pub mod light;
pub mod stochastic;

pub use bounds::Cone;
pub use build::{Cluster, LightTree, NodeRef};
pub use cut::{CutResult, CutScratch, CutSettings, CutStats, DEFAULT_ERROR, DEFAULT_MAX_CUT};
pub use light::{Contribution, Light, PhongLobe, Receiver};
pub use stochastic::{SampleRng, sample_rng};
