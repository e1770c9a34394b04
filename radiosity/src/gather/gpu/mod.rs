//! The GPU gatherer: [`crate::gpu::GpuDevice`] (shadow-mapped hemicubes, additive passes)
//! behind the [`Gatherer`] interface. Lambertian and glossy scenes (the glossy lobes of the
//! receiver and of each VPL evaluated in the shading pass), whole-image sub-pixel offsets,
//! interleaving (of diffuse scenes); no bias compensation (see [`crate::gather::gpu::compensated`] for it).
//!
//! The device code itself ([`crate::gpu`]) builds on `gather`'s settings, accumulation and
//! pass slicing; this module is the one place where `gather` meets it.

pub mod compensated;

use crate::error::Result;
use crate::gather::{Accumulation, Capabilities, Gatherer, Job, Materials, Progress};
use crate::gather::{GatherSettings, PassSlicing};
use crate::gpu::{GpuDevice, GpuSettings};
use crate::scene::Scene;
use crate::vpl::VplSet;

/// One of [`GpuDevice`]'s sliced gathers.
type DeviceGather = fn(
    &mut GpuDevice,
    &Scene,
    &VplSet,
    &GatherSettings,
    &GpuSettings,
    &PassSlicing,
) -> Result<Accumulation>;

/// The GPU gatherer: a wgpu device and the GPU-only settings.
///
/// ```no_run
/// use radiosity::gather;
/// use radiosity::gather::gpu::GpuGather;
/// use radiosity::{RenderConfig, cornell_box, walk};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig::default();
/// cfg.gather.compensate = false; // not on the GPU
/// let vpls = walk(&scene, &cfg)?;
/// let mut gpu = GpuGather::new(Default::default())?;
/// let acc = gather::run(&mut gpu, &scene, &vpls, &cfg.gather, &|_| {})?;
/// assert!(acc.image().is_finite());
/// # Ok::<(), radiosity::Error>(())
/// ```
pub struct GpuGather {
    device: GpuDevice,
    /// The settings only the GPU gather has (shadow maps, draw sizes, folding).
    pub settings: GpuSettings,
}

impl GpuGather {
    /// Opens the GPU (a real one, else lavapipe, else GL).
    pub fn new(settings: GpuSettings) -> Result<Self> {
        Ok(Self {
            device: GpuDevice::new()?,
            settings,
        })
    }

    /// The device (for its adapter and its own checks).
    pub fn gpu(&self) -> &GpuDevice {
        &self.device
    }

    /// The gather of the camera's first hits alone ([`GpuDevice::gather_first_hits`]): the
    /// whole gather of a scene without mirrors or glass, the GPU's share of one with them.
    pub(crate) fn gather_first_hits(
        &mut self,
        job: &Job,
        progress: Progress,
    ) -> Result<Accumulation> {
        self.gather_with(GpuDevice::gather_first_hits, job, progress)
    }

    /// Runs one of the device's gathers on `job`.
    fn gather_with(
        &mut self,
        gather: DeviceGather,
        job: &Job,
        progress: Progress,
    ) -> Result<Accumulation> {
        let acc = gather(
            &mut self.device,
            job.scene,
            job.vpls,
            job.settings,
            &self.settings,
            job.slicing,
        )?;
        progress(job.settings.height as u64);
        Ok(acc)
    }
}

impl Gatherer for GpuGather {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            materials: Materials::Glossy,
            compensation: false,
            interleave: true,
            interleave_specular: false,
            stratified: false,
        }
    }

    fn device(&self) -> Option<String> {
        Some(self.device.adapter().to_string())
    }

    fn choices(&self) -> Vec<(&'static str, serde_json::Value)> {
        let Some(c) = self.device.last_face() else {
            return Vec::new();
        };
        vec![
            ("shadow_face", c.face.into()),
            (
                "shadow_face_from",
                if c.pilot_rmse.is_some() {
                    "pilot"
                } else {
                    "setting"
                }
                .into(),
            ),
            ("shadow_pilot_rmse", c.pilot_rmse.into()),
            ("vpls_per_atlas", c.vpls_per_group.into()),
        ]
    }

    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation> {
        self.gather_with(GpuDevice::gather_sliced, job, progress)
    }
}
