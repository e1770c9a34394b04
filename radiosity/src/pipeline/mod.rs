//! The whole render, as `ir render` runs it: one entry, [`render`], from a scene and typed
//! [`RenderSettings`] to the accumulated image and the [`RenderRecord`] of what ran.
//!
//! The stages, each a module of its own elsewhere in the crate:
//!
//! 1. the VPLs ([`crate::vpl`]): Keller's walk, or a Metropolis chain, then the optional
//!    bidirectional selection and reverse VPLs ([`VplSampling`], [`RenderSettings::reverse`]);
//! 2. the clamp: the gather method's bound, raised by a pilot where it would remove too much
//!    light ([`RenderSettings::auto_clamp`], [`crate::gather::clamp_pilot`]);
//! 3. culling ([`Cull`], [`crate::vpl::cull`]) and the part of the VPL list to gather (a range
//!    or a [`crate::shard::Shard`]);
//! 4. the gather ([`crate::gather`]): the gatherer of the [`GatherMethod`] and [`Backend`],
//!    with the settings [`crate::gather::fit`] to it;
//! 5. with an error target, independent batches until the estimated error meets it
//!    ([`target`]).
//!
//! [`RenderJob`] splits the call in two — checked and planned, then run — for a caller that
//! checks the memory a render needs against its own limits first. [`config`] layers settings
//! (a scene file's `[render]` table under the command line's).
//!
//! ```
//! use radiosity::pipeline::{GatherMethod, RenderSettings, VplSampling, render};
//! let scene = radiosity::cornell_box()?;
//! let mut s = RenderSettings::default();
//! (s.config.gather.width, s.config.gather.height, s.config.gather.passes) = (16, 16, 4);
//! s.config.walk.paths = 64;
//! s.sampling = VplSampling::Bidirectional(Default::default());
//! s.gather = GatherMethod::lightcuts();
//! let out = render(&scene, &s, &())?;
//! let image = out.accumulation.image();
//! assert!(image.is_finite() && out.record.vpl_count > 0);
//! assert_eq!(out.record.settings.gather_method, "lightcuts");
//! # Ok::<(), radiosity::Error>(())
//! ```

mod batch;
pub mod config;
mod job;
pub mod memory;
pub mod record;
mod settings;
pub mod target;

pub use batch::OPEN_END;
pub use job::{CLAMP_WARN_SHARE, Render, RenderJob, RenderProgress};
pub use record::RenderRecord;
pub use settings::{Backend, Cull, GatherMethod, RenderSettings, VplSampling};

use crate::RenderConfig;
use crate::error::Result;
use crate::gather::Accumulation;
use crate::scene::Scene;
use crate::vpl::VplSet;

/// Renders `scene` with `settings`: checks and plans ([`RenderJob::new`]), refuses a render
/// that needs more memory than the machine and the process's limits allow, and runs it in the current rayon
/// thread pool.
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    progress: &dyn RenderProgress,
) -> Result<Render> {
    let job = RenderJob::new(scene, settings)?;
    memory::check_limits(
        job.memory_bytes(),
        &job.memory_description(),
        memory::limits(),
    )?;
    job.run(progress)
}

impl RenderSettings {
    /// The walk and the CPU gather with `config` exactly as given: Keller's walk, brute
    /// force, the clamp of `config.gather` without a pilot, no culling, no target.
    ///
    /// ```
    /// use radiosity::pipeline::{RenderSettings, render};
    /// use radiosity::{RenderConfig, cornell_box};
    /// let mut cfg = RenderConfig::default();
    /// (cfg.walk.paths, cfg.gather.width, cfg.gather.height, cfg.gather.passes) = (16, 4, 4, 2);
    /// let out = render(&cornell_box()?, &RenderSettings::plain(cfg), &())?;
    /// assert!(out.accumulation.is_complete() && out.record.clamp_pilot.is_none());
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn plain(config: RenderConfig) -> Self {
        Self {
            config,
            auto_clamp: false,
            ..Self::default()
        }
    }
}

/// [`render`] with [`RenderSettings::plain`]: the VPLs and the accumulation (for tests,
/// benches and the studies that fix every setting).
///
/// ```
/// use radiosity::{RenderConfig, cornell_box, pipeline::walk_and_gather};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig::default();
/// cfg.walk.paths = 16;
/// cfg.gather.width = 4;
/// cfg.gather.height = 4;
/// cfg.gather.passes = 2;
/// let (vpls, acc) = walk_and_gather(&scene, &cfg)?;
/// assert!(acc.is_complete() && acc.total_vpls == vpls.vpls.len());
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn walk_and_gather(scene: &Scene, config: &RenderConfig) -> Result<(VplSet, Accumulation)> {
    let settings = RenderSettings {
        keep_vpls: true,
        ..RenderSettings::plain(config.clone())
    };
    let out = render(scene, &settings, &())?;
    Ok((out.vpls.unwrap_or_default(), out.accumulation))
}
