//! Ray tracing: the BVH, the shadow-ray occluders, specular chains through mirrors and glass,
//! and next-event estimation through planar mirrors (the luminaires' virtual images).

pub mod bvh;
pub mod mirror_images;
pub(crate) mod occluders;
pub mod specular_chain;
