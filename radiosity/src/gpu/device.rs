//! The headless wgpu device of the GPU gather: the choice of adapter, the device and its
//! error sink.

use super::limits;
use crate::error::{Error, Result};
use std::fmt;
use std::sync::{Arc, Mutex};

/// The adapter a [`GpuDevice`](super::GpuDevice) runs on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterSummary {
    /// Adapter name (e.g. `llvmpipe (LLVM 15.0.6, 256 bits)` for lavapipe).
    pub name: String,
    /// Graphics API.
    pub backend: wgpu::Backend,
    /// Discrete, integrated, virtual or CPU (software) device.
    pub device_type: wgpu::DeviceType,
    /// Driver name and version.
    pub driver: String,
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({:?}, {:?}, driver {})",
            self.name, self.backend, self.device_type, self.driver
        )
    }
}

/// Rank of an adapter: lower is better. Adapters that can blend f32 first, then real GPUs
/// before software ones, then Vulkan before GL.
fn rank(info: &wgpu::AdapterInfo, features: wgpu::Features) -> (u8, u8, u8) {
    let blend = u8::from(!features.contains(wgpu::Features::FLOAT32_BLENDABLE));
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let api = u8::from(info.backend != wgpu::Backend::Vulkan);
    (blend, kind, api)
}

/// An open device with the adapter facts the gather needs.
pub(super) struct Context {
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    pub(super) info: AdapterSummary,
    /// The first uncaptured device error since the last [`Context::check`].
    error: Arc<Mutex<Option<String>>>,
    /// The device's `max_texture_dimension_2d`.
    pub(super) max_texture: u32,
    /// The device's limits (the adapter's, or lower where the device was opened with less).
    pub(super) limits: wgpu::Limits,
    /// Whether the adapter can blend `Rgba32Float` (else only the compute accumulation).
    pub(super) blendable: bool,
}

impl Context {
    /// Opens the best adapter of `backends` (see `rank`) and a device on it with all its
    /// limits, as changed by `adjust`, and, where it has it, `FLOAT32_BLENDABLE`.
    /// [`Error::GpuLimit`] when `adjust` asks for more than the adapter has, or the device's
    /// limits are below what the gather needs whatever the render ([`limits::needed`]).
    pub(super) async fn open(
        backends: wgpu::Backends,
        adjust: &dyn Fn(&mut wgpu::Limits),
    ) -> Result<Self> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = instance.enumerate_adapters(backends).await;
        let adapter = adapters
            .into_iter()
            .min_by_key(|a| rank(&a.get_info(), a.features()))
            .ok_or_else(|| {
                Error::GpuUnavailable(format!(
                    "no wgpu adapter for backends {backends:?} (for software Vulkan install \
                     Debian's mesa-vulkan-drivers and libvulkan1)"
                ))
            })?;
        let ai = adapter.get_info();
        let info = AdapterSummary {
            name: ai.name.clone(),
            backend: ai.backend,
            device_type: ai.device_type,
            driver: format!("{} {}", ai.driver, ai.driver_info)
                .trim()
                .to_string(),
        };
        // Without FLOAT32_BLENDABLE the accumulation runs in a compute shader instead.
        let blendable = adapter
            .features()
            .contains(wgpu::Features::FLOAT32_BLENDABLE);
        let features = if blendable {
            wgpu::Features::FLOAT32_BLENDABLE
        } else {
            wgpu::Features::empty()
        };
        let mut limits = adapter.limits();
        adjust(&mut limits);
        limits::check_limits(
            &limits,
            &adapter.limits(),
            &format!("the limits asked of a device on {info}"),
        )?;
        limits::check_limits(&limits::needed(), &limits, "the GPU gather")?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("ir gather"),
                required_features: features,
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| gpu_err(&format!("cannot open a device on {info}"), e))?;
        let error = Arc::new(Mutex::new(None::<String>));
        let sink = error.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }));
        Ok(Self {
            device,
            queue,
            info,
            error,
            max_texture: limits.max_texture_dimension_2d,
            limits,
            blendable,
        })
    }

    /// The first device error since the last check, as [`Error::Gpu`].
    pub(super) fn check(&self) -> Result<()> {
        let msg = self.error.lock().ok().and_then(|mut e| e.take());
        match msg {
            Some(m) => Err(Error::Gpu(format!("device error on {}: {m}", self.info))),
            None => Ok(()),
        }
    }
}

/// An [`Error::Gpu`] saying what failed.
pub(super) fn gpu_err(what: &str, e: impl fmt::Display) -> Error {
    Error::Gpu(format!("{what}: {e}"))
}
