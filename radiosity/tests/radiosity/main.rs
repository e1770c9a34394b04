//! The integration tests of `radiosity`, linked into one binary (one module per concern).

mod common;
mod convergence;
mod energy;
mod furnace;
mod glass;
mod gpu;
mod gpu_compensation;
mod gpu_face;
mod gpu_limits;
mod gpu_materials;
mod huge_emission;
mod lightcuts_cornell;
mod lightcuts_gather;
mod lightcuts_surfaces;
mod lighttree;
mod materials;
mod metropolis;
mod mirror_nee;
mod pipeline;
mod reverse;
mod robustness;
mod selection;
mod stress;
mod target;
mod vpl_sampling_reference;
