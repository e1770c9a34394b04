//! The whole Instant Radiosity pipeline in one call: the walk ([`crate::walk`]), then the
//! gather on the CPU ([`crate::gather::cpu`]). The gather's main names are re-exported here
//! for code that thinks of the pipeline rather than of its phases.

pub mod config;
pub mod memory;
pub mod target;

use crate::error::Result;
use crate::scene::Scene;
use crate::vpl::VplSet;

pub use crate::gather::{Accumulation, AntiAliasing, GatherSettings, cpu as gather, pass_of};

/// Builds the walk's sequence, runs Phase 1 and gathers on the CPU (for tests, benches and
/// the studies).
///
/// ```
/// use radiosity::{RenderConfig, cornell_box, pipeline::render};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig::default();
/// cfg.walk.paths = 16;
/// cfg.gather.width = 4;
/// cfg.gather.height = 4;
/// cfg.gather.passes = 2;
/// let (vpls, acc) = render(&scene, &cfg)?;
/// assert!(acc.is_complete() && acc.total_vpls == vpls.vpls.len());
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn render(scene: &Scene, config: &crate::RenderConfig) -> Result<(VplSet, Accumulation)> {
    let vpls = crate::walk(scene, config)?;
    let acc = crate::gather::cpu(scene, &vpls, &config.gather, &|_| {})?;
    Ok((vpls, acc))
}
