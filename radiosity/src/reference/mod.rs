//! The ground truth: an independent path tracer, and the metrics that compare images with it.

pub mod bias;
pub mod metrics;
pub mod outliers;
mod path_tracer;

pub use path_tracer::*;
