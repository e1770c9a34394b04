//! Phase 2 on the GPU (wgpu): Keller's "hardware renders an image with shadows for each
//! particle used as point light source, composited in the accumulation buffer".
//!
//! [`GpuRenderer::gather`] produces the same [`Accumulation`] as [`crate::render::gather`] for
//! the same VPL set and settings: the same VPL slices per pass ([`crate::render::pass_of`]),
//! the same jittered-Hammersley sub-pixel offset per pass (applied as a translation of the
//! projection), the same clamped geometry term `min((cx/r²)(cy/r²), clamp/D²)` and Lambertian
//! BRDF, and the luminaire's emission where the camera sees its front face. Only the
//! visibility differs: a shadow map instead of a shadow ray.
//!
//! # Shadow maps: hemicubes in one atlas
//! A VPL lights only the hemisphere around its normal, so each VPL gets a *hemicube*: the
//! full face along the normal and the upper halves of the four side faces (three full faces
//! of texels). A hemisphere paraboloid would need one face only, but its projection is not
//! linear: the rasteriser draws straight triangle edges where the true images are curves, and
//! the Cornell box consists of a few large triangles (a wall is two), so a paraboloid map is
//! wrong exactly at the contact edges — the block bases — unless the scene is finely
//! tessellated, which costs more than the hemicube's extra faces (see `../shared/notes`:
//! triangles are what lavapipe pays for). The hemicube is exact (perspective projections)
//! and its five faces are five viewports of one depth atlas: a group of VPLs (default 64)
//! renders all its shadow maps in **one** render pass, one draw per face, and is then shaded
//! by a few draws that each loop over many VPLs — no render pass per VPL.
//!
//! Depth is reversed (`near/forward`, compare `greater`), which gives f32 depth an even
//! relative precision from the VPL to the far wall. Acne and leaks: the faces are rendered
//! with hardware slope-scaled bias ([`GpuSettings::slope_bias`]), the receiver is moved
//! along its normal by [`GpuSettings::normal_offset`] shadow texels before the lookup (the
//! offset scales with distance, i.e. with the world size of a texel), plus a relative
//! [`GpuSettings::depth_bias`] for rounding; lookups are 2×2 PCF (bilinear comparison)
//! clamped half a texel inside their face. No bias is large compared with the blocks'
//! thickness, so the shadows start at the block bases (a test checks the floor there).
//!
//! # Accumulation and precision
//! Two `Rgba32Float` targets are blended additively (`FLOAT32_BLENDABLE`): VPL radiance and
//! the clamped-away energy; emitted radiance and the number of shadow tests. A sum of 10⁵
//! f32 additions loses about 1 % (each addition is rounded at the running sum's precision), so
//! after at most [`GpuSettings::fold_every`] blended draws the targets are copied to a
//! mappable buffer and the next draw clears them; the host adds each copy into the f64 sums
//! of the [`Accumulation`] (two staging buffers, so the GPU rarely waits for the host).
//!
//! Where the adapter cannot blend `Rgba32Float` (no `FLOAT32_BLENDABLE`: wgpu's GL backend,
//! some mobile GPUs), or with [`GpuSettings::compute_accumulation`], every emission and
//! shading draw gets a render pass of its own that writes its sum unblended, and a compute
//! pass (`accumulate.wgsl`) adds the two targets into f32 storage buffers, which are folded
//! the same way. The additions are the same f32 additions in the same order, so the image is
//! bit-identical to the blended one (a test checks it); the cost is two passes per draw.
//!
//! # Interleaved sampling
//! With `GatherSettings::interleave` n > 1 every pixel of an n×n tile whose primary hits (over
//! all passes) lie on one plane gathers only its subset of each pass's VPLs, with n² times
//! their power, exactly as on the CPU: the same subsets (a VPL's position within its pass
//! slice, counted over the whole walk, mod n²; stored in `power.w`), the same one-plane test
//! (from the CPU's primary rays, uploaded as a per-pixel flag) and the same geometry-aware
//! filter on the read-back sums. The shader strides through a draw's VPLs by n² from its
//! subset's first one, so all pixels of a tile run the same number of iterations: on a SIMD
//! rasteriser such as lavapipe a branch per VPL would leave 8 of 9 lanes idle instead of
//! saving their work. Edge pixels gather every subset at full cost.
//!
//! # Not on the GPU
//! Kollig–Keller bias compensation (`GatherSettings::compensate`) and per-pixel stratified
//! anti-aliasing are CPU-only; asking for them is an [`Error::InvalidSetting`].
//!
//! ```no_run
//! use radiosity::gpu::{GpuRenderer, GpuSettings};
//! use radiosity::{cornell_box, RenderConfig};
//! let scene = cornell_box()?;
//! let mut cfg = RenderConfig::default();
//! cfg.gather.width = 128;
//! cfg.gather.height = 128;
//! cfg.gather.compensate = false; // CPU-only
//! let vpls = radiosity::walk(&scene, &cfg)?;
//! let mut gpu = GpuRenderer::new()?;
//! println!("adapter: {}", gpu.adapter());
//! let acc = gpu.gather(&scene, &vpls, &cfg.gather, &GpuSettings::default())?;
//! assert!(acc.image().is_finite());
//! # Ok::<(), radiosity::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::render::{Accumulation, AntiAliasing, GatherSettings, pass_of};
use crate::scene::Scene;
use crate::vpl::VplSet;
use glam::{DVec3, Mat4, Vec2, Vec3, Vec4};
use std::fmt;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

/// The wgpu version this module is built against (so that dependants name the same types).
pub use wgpu;

/// WGSL of the hemicube depth pass (`vs_shadow`).
pub const SHADOW_SHADER: &str = concat!(include_str!("common.wgsl"), include_str!("shadow.wgsl"));
/// WGSL of the camera passes (`vs_camera`, `fs_prepass`, `fs_emit`, `fs_shade`).
pub const SHADE_SHADER: &str = concat!(include_str!("common.wgsl"), include_str!("shade.wgsl"));
/// WGSL of the compute fallback of the accumulation (`cs_accumulate`).
pub const ACCUMULATE_SHADER: &str = include_str!("accumulate.wgsl");

const ACC_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Hemicube faces per VPL: front and four half side faces.
const FACES: u32 = 5;
/// Bytes per scene vertex: position, normal, reflectance, emission (4 × vec3<f32>).
const VERTEX_BYTES: u64 = 48;
/// Staging buffers for the folds in flight.
const RING: usize = 2;
/// Draws per command buffer (submitting every pass costs more than the pass on lavapipe).
const SUBMIT_DRAWS: u32 = 2048;

/// Settings of the GPU gather that the CPU gather does not have.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuSettings {
    /// Side of a hemicube face in texels (even; the side faces are `S × S/2`).
    pub shadow_size: u32,
    /// VPLs whose shadow maps share one atlas and one render pass.
    pub vpls_per_group: u32,
    /// VPLs summed by one shading draw (one blended addition per pixel).
    pub vpls_per_draw: u32,
    /// Most blended draws per pixel before the f32 targets are folded into the f64 sums.
    pub fold_every: u32,
    /// Normal offset of the receiver, in shadow texels at its distance.
    pub normal_offset: f32,
    /// Hardware slope-scaled depth bias, in depth slopes (per texel).
    pub slope_bias: f32,
    /// Relative depth bias of the receiver (for f32 rounding).
    pub depth_bias: f32,
    /// Accumulate with a compute shader (each draw written unblended, then added into
    /// storage buffers) even where the adapter can blend `Rgba32Float` targets. Where it
    /// cannot (no `FLOAT32_BLENDABLE`), the compute accumulation is used anyway.
    pub compute_accumulation: bool,
}

impl Default for GpuSettings {
    fn default() -> Self {
        Self {
            shadow_size: 128,
            vpls_per_group: 64,
            vpls_per_draw: 64,
            fold_every: 256,
            // Measured on the Cornell box at 64², 498 VPLs (tests/gpu.rs with IR_GPU_DEBUG=1):
            // relative RMSE vs the CPU 0.67 % and the floor at the block bases 1.004× the CPU's;
            // slope bias 2 gave 0.91 % and 1.048× (a leak), 4 gave 1.6 % and 1.136×.
            normal_offset: 0.5,
            slope_bias: 0.5,
            depth_bias: 1e-4,
            compute_accumulation: false,
        }
    }
}

impl GpuSettings {
    fn validate(&self, max_texture: u32) -> Result<()> {
        let bad = |name: &'static str, reason: String| Err(Error::InvalidSetting { name, reason });
        if self.shadow_size < 2 || !self.shadow_size.is_multiple_of(2) {
            return bad(
                "shadow-size",
                format!("{} must be even and at least 2", self.shadow_size),
            );
        }
        if 3 * u64::from(self.shadow_size) > u64::from(max_texture) {
            return bad(
                "shadow-size",
                format!(
                    "3 × {} exceeds the adapter's texture limit {max_texture}",
                    self.shadow_size
                ),
            );
        }
        for (name, v) in [
            ("vpls-per-group", self.vpls_per_group),
            ("vpls-per-draw", self.vpls_per_draw),
            ("fold-every", self.fold_every),
        ] {
            if v == 0 {
                return bad(name, "must be at least 1".into());
            }
        }
        for (name, v) in [
            ("normal-offset", self.normal_offset),
            ("slope-bias", self.slope_bias),
            ("depth-bias", self.depth_bias),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("{v} must be finite and non-negative"));
            }
        }
        Ok(())
    }
}

/// The adapter a [`GpuRenderer`] runs on.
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

/// One VPL as the shaders read it (80 bytes).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuVpl {
    position: [f32; 4],
    normal: [f32; 4],
    tangent: [f32; 4],
    bitangent: [f32; 4],
    power: [f32; 4],
}

/// The uniform block shared by both shaders (64 bytes, WGSL layout; `common.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    camera_pos: [f32; 4],
    atlas_inv: [f32; 2],
    face_size: f32,
    atlas_cols: u32,
    bound: f32,
    shadow_near: f32,
    normal_offset: f32,
    depth_bias: f32,
    interleave: u32,
    width: u32,
    pad: [u32; 2],
}

/// A group of VPLs of one pass: one shadow render pass, one camera render pass.
struct Group {
    /// Index of the first VPL (in pass order) and the number of VPLs.
    first: u32,
    count: u32,
    /// Draw-table entry for the prepass and the emission.
    head: u32,
    /// Draw-table entries of the shading draws.
    chunks: std::ops::Range<u32>,
    /// Whether this is the pass's first group (it adds the emission).
    emit: bool,
}

/// A staging buffer for one fold and the state of its mapping.
struct Staging {
    buffer: wgpu::Buffer,
    /// Submission that wrote it and the mapping's outcome (`None`: not yet known).
    pending: Option<(wgpu::SubmissionIndex, Arc<Mutex<Option<bool>>>)>,
}

/// A headless wgpu device with the pipelines of the GPU gather. Create it once and call
/// [`GpuRenderer::gather`] for every image: the pipelines are compiled once; each gather
/// allocates its buffers and targets once and nothing per pass.
pub struct GpuRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: AdapterSummary,
    error: Arc<Mutex<Option<String>>>,
    max_texture: u32,
    shadow_layout: wgpu::BindGroupLayout,
    shade_layout: wgpu::BindGroupLayout,
    shadow_module: wgpu::ShaderModule,
    shadow_pipeline_layout: wgpu::PipelineLayout,
    /// Shadow pipeline and the slope bias (bits) it was built with.
    shadow_pipeline: Option<(u32, wgpu::RenderPipeline)>,
    prepass_pipeline: wgpu::RenderPipeline,
    emit_pipeline: wgpu::RenderPipeline,
    shade_pipeline: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    /// Whether the adapter can blend `Rgba32Float` (else only the compute accumulation).
    blendable: bool,
    /// The compute fallback: unblended emission and shading pipelines and the adding pass.
    emit_overwrite: wgpu::RenderPipeline,
    shade_overwrite: wgpu::RenderPipeline,
    accumulate_layout: wgpu::BindGroupLayout,
    accumulate_pipeline: wgpu::ComputePipeline,
}

impl fmt::Debug for GpuRenderer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuRenderer")
            .field("adapter", &self.info)
            .finish_non_exhaustive()
    }
}

/// A compute-stage binding of an unfilterable float texture (an accumulation target).
fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn gpu_err(what: &str, e: impl fmt::Display) -> Error {
    Error::Gpu(format!("{what}: {e}"))
}

impl GpuRenderer {
    /// Opens the best headless adapter: a real GPU when present, else a software Vulkan
    /// driver (lavapipe), else wgpu's GL backend. `WGPU_BACKEND=vulkan|gl` restricts the
    /// choice (an adapter that can blend `Rgba32Float` targets first; one that cannot uses
    /// the compute accumulation). [`Error::GpuUnavailable`] when there is no adapter at all.
    pub fn new() -> Result<Self> {
        let backends =
            wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL);
        Self::with_backends(backends)
    }

    /// Like [`GpuRenderer::new`], restricted to `backends`.
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self> {
        pollster::block_on(Self::open(backends))
    }

    async fn open(backends: wgpu::Backends) -> Result<Self> {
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
        let limits = adapter.limits();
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
        Ok(Self::build(
            device,
            queue,
            info,
            error,
            limits.max_texture_dimension_2d,
            blendable,
        ))
    }

    fn build(
        device: wgpu::Device,
        queue: wgpu::Queue,
        info: AdapterSummary,
        error: Arc<Mutex<Option<String>>>,
        max_texture: u32,
        blendable: bool,
    ) -> Self {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: vf,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let uniform = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: vf,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ir shadow"),
            entries: &[uniform, storage(1)],
        });
        let shade_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ir shade"),
            entries: &[
                uniform,
                storage(1),
                storage(2),
                storage(3),
                storage(6),
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 5,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let shadow_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADOW_SHADER.into()),
        });
        let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shade.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADE_SHADER.into()),
        });
        let shadow_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("ir shadow"),
                bind_group_layouts: &[Some(&shadow_layout)],
                immediate_size: 0,
            });
        let shade_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("ir shade"),
                bind_group_layouts: &[Some(&shade_layout)],
                immediate_size: 0,
            });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3
        ];
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        // Without FLOAT32_BLENDABLE a blended Rgba32Float target is invalid: the prepass, which
        // writes no colour, is then built unblended too.
        let target = |mask: wgpu::ColorWrites, blend: bool| {
            Some(wgpu::ColorTargetState {
                format: ACC_FORMAT,
                blend: blend.then_some(additive),
                write_mask: mask,
            })
        };
        let camera_pipeline = |label: &str,
                               entry: &str,
                               masks: [wgpu::ColorWrites; 2],
                               write: bool,
                               compare: wgpu::CompareFunction,
                               blend: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&shade_pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shade_module,
                    entry_point: Some("vs_camera"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: VERTEX_BYTES,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shade_module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[target(masks[0], blend), target(masks[1], blend)],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let none = wgpu::ColorWrites::empty();
        let prepass_pipeline = camera_pipeline(
            "ir prepass",
            "fs_prepass",
            [none, none],
            true,
            wgpu::CompareFunction::Greater,
            blendable,
        );
        let emit_masks = [none, wgpu::ColorWrites::COLOR];
        let shade_masks = [wgpu::ColorWrites::ALL, wgpu::ColorWrites::ALPHA];
        let equal = wgpu::CompareFunction::Equal;
        // (Where blending is unavailable these are never used; the unblended ones are.)
        let (emit_pipeline, shade_pipeline) = (
            camera_pipeline(
                "ir emission",
                "fs_emit",
                emit_masks,
                false,
                equal,
                blendable,
            ),
            camera_pipeline("ir shade", "fs_shade", shade_masks, false, equal, blendable),
        );
        let emit_overwrite = camera_pipeline(
            "ir emission (unblended)",
            "fs_emit",
            emit_masks,
            false,
            equal,
            false,
        );
        let shade_overwrite = camera_pipeline(
            "ir shade (unblended)",
            "fs_shade",
            shade_masks,
            false,
            equal,
            false,
        );
        let accumulate_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ir accumulate"),
            entries: &[
                texture_entry(0),
                texture_entry(1),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: false },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let accumulate_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("accumulate.wgsl"),
            source: wgpu::ShaderSource::Wgsl(ACCUMULATE_SHADER.into()),
        });
        let accumulate_pipeline =
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("ir accumulate"),
                layout: Some(
                    &device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("ir accumulate"),
                        bind_group_layouts: &[Some(&accumulate_layout)],
                        immediate_size: 0,
                    }),
                ),
                module: &accumulate_module,
                entry_point: Some("cs_accumulate"),
                compilation_options: Default::default(),
                cache: None,
            });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("ir shadow compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::GreaterEqual),
            ..Default::default()
        });
        Self {
            device,
            queue,
            info,
            error,
            max_texture,
            shadow_layout,
            shade_layout,
            shadow_module,
            shadow_pipeline_layout,
            shadow_pipeline: None,
            prepass_pipeline,
            emit_pipeline,
            shade_pipeline,
            sampler,
            blendable,
            emit_overwrite,
            shade_overwrite,
            accumulate_layout,
            accumulate_pipeline,
        }
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.info
    }

    /// The first device error since the last check, as [`Error::Gpu`].
    fn check(&self) -> Result<()> {
        let msg = self.error.lock().ok().and_then(|mut e| e.take());
        match msg {
            Some(m) => Err(Error::Gpu(format!("device error on {}: {m}", self.info))),
            None => Ok(()),
        }
    }

    /// The hemicube depth pipeline for a slope bias (rebuilt only when the bias changes).
    fn shadow_pipeline(&mut self, slope_bias: f32) -> wgpu::RenderPipeline {
        if let Some((bits, p)) = &self.shadow_pipeline
            && *bits == slope_bias.to_bits()
        {
            return p.clone();
        }
        let p = self
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("ir hemicube"),
                layout: Some(&self.shadow_pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &self.shadow_module,
                    entry_point: Some("vs_shadow"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: VERTEX_BYTES,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: Default::default(),
                    // Reversed depth: a negative bias pushes occluders away from the VPL.
                    bias: wgpu::DepthBiasState {
                        constant: 0,
                        slope_scale: -slope_bias,
                        clamp: 0.0,
                    },
                }),
                multisample: Default::default(),
                fragment: None,
                multiview_mask: None,
                cache: None,
            });
        self.shadow_pipeline = Some((slope_bias.to_bits(), p.clone()));
        p
    }

    /// Gathers the VPLs into an [`Accumulation`], like [`crate::render::gather`] (which see
    /// for the settings), with shadow maps for visibility. `s.compensate` must be off,
    /// and `s.aa` not [`AntiAliasing::Stratified`].
    pub fn gather(
        &mut self,
        scene: &Scene,
        vpls: &VplSet,
        s: &GatherSettings,
        g: &GpuSettings,
    ) -> Result<Accumulation> {
        let range = crate::render::validate(s, vpls)?;
        g.validate(self.max_texture)?;
        if s.compensate {
            return Err(Error::InvalidSetting {
                name: "compensate",
                reason: "the GPU backend has no bias compensation (it is CPU-only); turn it off"
                    .into(),
            });
        }
        if scene.has_glossy() || scene.has_mirror() {
            return Err(Error::InvalidSetting {
                name: "backend",
                reason: "the GPU backend shades Lambertian surfaces only; this scene has glossy \
                         or mirror materials (use the CPU backend)"
                    .into(),
            });
        }
        if s.aa == AntiAliasing::Stratified {
            return Err(Error::InvalidSetting {
                name: "aa",
                reason: "the GPU backend shifts the whole image per pass: use hammersley or none"
                    .into(),
            });
        }
        let shadow_pipeline = self.shadow_pipeline(g.slope_bias);
        let (w, h) = (s.width as u32, s.height as u32);
        let m = s.passes as usize;

        // VPLs in pass order (stable: path order within a pass), as the CPU slices them. With
        // interleaving each carries its subset (position within the pass slice, counted over
        // the whole walk, mod n², as on the CPU), and zero-power VPLs are kept so that the
        // subsets cycle regularly through a draw's range (the shader strides through it).
        let il = s.interleave;
        let subsets = il * il;
        let mut slices: Vec<Vec<GpuVpl>> = vec![Vec::new(); m];
        let mut seen = vec![0u32; m];
        for (i, v) in vpls.vpls.iter().enumerate() {
            let count = vpls
                .depth_counts
                .get(v.depth as usize)
                .copied()
                .ok_or_else(|| Error::InvalidSetting {
                    name: "vpls",
                    reason: format!("a VPL has depth {} beyond the walk's depth counts", v.depth),
                })?;
            let k = (pass_of(v.path, count, s.passes) as usize).min(m - 1);
            let j = seen[k];
            seen[k] = seen[k].wrapping_add(1);
            if !range.contains(&i) || (il == 1 && v.power == Vec3::ZERO) {
                continue;
            }
            let (t, b) = v.normal.any_orthonormal_pair();
            slices[k].push(GpuVpl {
                position: v.position.extend(1.0).to_array(),
                normal: v.normal.extend(0.0).to_array(),
                tangent: t.extend(0.0).to_array(),
                bitangent: b.extend(0.0).to_array(),
                power: v.power.extend((j % subsets) as f32).to_array(),
            });
        }
        // The interleaving geometry comes from the CPU's primary rays (the same as the CPU
        // gather's), so that the GPU image is filtered exactly as the CPU image is.
        let geometry = if il > 1 {
            Some(crate::render::InterleaveGeometry::new(scene, s)?)
        } else {
            None
        };
        let one_plane: Vec<u32> = match &geometry {
            Some(g) => g.one_plane.iter().map(|&b| u32::from(b)).collect(),
            None => vec![0],
        };
        let largest = slices.iter().map(Vec::len).max().unwrap_or(0) as u32;
        let total: usize = slices.iter().map(Vec::len).sum();
        if total as u64 * u64::from(FACES) > u64::from(u32::MAX) {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!("{total} VPLs are more than one GPU gather can index"),
            });
        }

        // The plan: groups (one shadow pass + one camera pass each) and the draw table.
        // A fold can only happen between groups: a group has at most `fold_every − 1`
        // shading draws (plus the emission).
        let per_group = g.vpls_per_group.min(largest.max(1)).min(
            g.fold_every
                .saturating_sub(1)
                .max(1)
                .saturating_mul(g.vpls_per_draw),
        );
        let mut draws: Vec<[u32; 4]> = Vec::new();
        let mut groups: Vec<Group> = Vec::new();
        let mut gpu_vpls: Vec<GpuVpl> = Vec::with_capacity(total.max(1));
        for (k, slice) in slices.iter().enumerate() {
            let start = gpu_vpls.len() as u32;
            gpu_vpls.extend_from_slice(slice);
            let end = gpu_vpls.len() as u32;
            let mut g0 = start;
            loop {
                let g1 = (g0 + per_group).min(end);
                let head = draws.len() as u32;
                draws.push([k as u32, g0, 0, g0]);
                let c0 = draws.len() as u32;
                let mut c = g0;
                while c < g1 {
                    let c1 = (c + g.vpls_per_draw).min(g1);
                    draws.push([k as u32, c, c1 - c, g0]);
                    c = c1;
                }
                groups.push(Group {
                    first: g0,
                    count: g1 - g0,
                    head,
                    chunks: c0..draws.len() as u32,
                    emit: g0 == start,
                });
                g0 = g1;
                if g0 >= end {
                    break;
                }
            }
        }
        if gpu_vpls.is_empty() {
            gpu_vpls.push(bytemuck::Zeroable::zeroed()); // bindings may not be empty
        }

        // Projections: the camera, translated by each pass's sub-pixel offset.
        // (Stratified sampling was refused above: its offsets differ per pixel.)
        let offsets = crate::render::pass_offsets(s)?;
        let diag = scene.bounds().diagonal();
        let cam = scene.camera();
        let cameras: Vec<[[f32; 4]; 4]> = offsets
            .iter()
            .map(|o| camera_matrix(cam, w, h, *o, diag * 1e-5).to_cols_array_2d())
            .collect();

        // Scene triangles, unindexed (flat attributes per triangle).
        let mut verts: Vec<[f32; 12]> = Vec::with_capacity(3 * scene.triangle_count());
        for i in 0..scene.triangle_count() {
            let n = scene.triangle_normal(i);
            let mat = scene.material(scene.triangle_material(i));
            for p in scene.triangle(i) {
                let mut v = [0.0; 12];
                v[0..3].copy_from_slice(&p.to_array());
                v[3..6].copy_from_slice(&n.to_array());
                v[6..9].copy_from_slice(&mat.reflectance.to_array());
                v[9..12].copy_from_slice(&mat.emission.to_array());
                verts.push(v);
            }
        }
        let nv = verts.len() as u32;

        // The shadow atlas: `per_group` blocks of 3S × S texels.
        let face = g.shadow_size;
        let cols = per_group.min(self.max_texture / (3 * face)).max(1);
        let rows = per_group.div_ceil(cols);
        if u64::from(rows) * u64::from(face) > u64::from(self.max_texture) {
            return Err(Error::InvalidSetting {
                name: "vpls-per-group",
                reason: format!(
                    "{per_group} hemicubes of {face}² texels do not fit in a {0}×{0} atlas",
                    self.max_texture
                ),
            });
        }
        let (atlas_w, atlas_h) = (cols * 3 * face, rows * face);
        let bound = s.clamp.map_or(f32::MAX, |c| c / (diag * diag));
        let params = Params {
            camera_pos: cam.position.extend(1.0).to_array(),
            atlas_inv: [1.0 / atlas_w as f32, 1.0 / atlas_h as f32],
            face_size: face as f32,
            atlas_cols: cols,
            bound,
            shadow_near: diag * 1e-5,
            normal_offset: g.normal_offset,
            depth_bias: g.depth_bias,
            interleave: il,
            width: w,
            pad: [0; 2],
        };

        let d = &self.device;
        let buffer = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let sto = wgpu::BufferUsages::STORAGE;
        let params_buf = buffer(
            "ir params",
            bytemuck::bytes_of(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let vpl_buf = buffer("ir vpls", bytemuck::cast_slice(&gpu_vpls), sto);
        let draw_buf = buffer("ir draws", bytemuck::cast_slice(&draws), sto);
        let cam_buf = buffer("ir cameras", bytemuck::cast_slice(&cameras), sto);
        let plane_buf = buffer("ir one-plane pixels", bytemuck::cast_slice(&one_plane), sto);
        let vert_buf = buffer(
            "ir vertices",
            bytemuck::cast_slice(&verts),
            wgpu::BufferUsages::VERTEX,
        );
        let texture = |label, width, height, format, usage| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let light_tex = texture(
            "ir light sum",
            w,
            h,
            ACC_FORMAT,
            attach | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let extra_tex = texture(
            "ir emission sum",
            w,
            h,
            ACC_FORMAT,
            attach | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth_tex = texture("ir camera depth", w, h, DEPTH_FORMAT, attach);
        let atlas_tex = texture(
            "ir shadow atlas",
            atlas_w,
            atlas_h,
            DEPTH_FORMAT,
            attach | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (light_view, extra_view, depth_view, atlas_view) = (
            view(&light_tex),
            view(&extra_tex),
            view(&depth_tex),
            view(&atlas_tex),
        );
        let shadow_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir shadow"),
            layout: &self.shadow_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: vpl_buf.as_entire_binding(),
                },
            ],
        });
        let shade_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir shade"),
            layout: &self.shade_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: vpl_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: draw_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: cam_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&atlas_view),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: plane_buf.as_entire_binding(),
                },
            ],
        });
        // The compute fallback keeps its sums in a storage buffer, tightly packed; textures
        // are copied out with rows padded to the copy alignment.
        let compute = g.compute_accumulation || !self.blendable;
        let row_bytes = if compute {
            w * 16
        } else {
            (w * 16).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        };
        let plane = u64::from(row_bytes) * u64::from(h);
        let sums_buf = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ir compute sums"),
            size: if compute { 2 * plane } else { 16 },
            usage: sto | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let dims_buf = buffer(
            "ir compute dims",
            bytemuck::cast_slice(&[w, h, 0, 0]),
            wgpu::BufferUsages::UNIFORM,
        );
        let accumulate_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir accumulate"),
            layout: &self.accumulate_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&light_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&extra_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: sums_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: dims_buf.as_entire_binding(),
                },
            ],
        });
        // Copies the running f32 sums into a staging buffer (and, for the compute sums,
        // zeroes them: the textures are cleared by the next camera pass instead).
        let encode_fold =
            |enc: &mut wgpu::CommandEncoder, staging: &wgpu::Buffer, l: &FoldLayout| {
                if compute {
                    enc.copy_buffer_to_buffer(&sums_buf, 0, staging, 0, 2 * plane);
                    enc.clear_buffer(&sums_buf, 0, None);
                } else {
                    copy_targets(enc, &light_tex, &extra_tex, staging, l);
                }
            };
        // One unblended draw of the compute fallback: its own render pass (the depth of the
        // group's prepass loaded, the colour cleared), then the pass adding it to the sums.
        let overwrite_draw =
            |enc: &mut wgpu::CommandEncoder, pipeline: &wgpu::RenderPipeline, inst: u32| {
                {
                    let mut rp = camera_pass(
                        enc,
                        "ir camera draw",
                        [&light_view, &extra_view],
                        &depth_view,
                        wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    );
                    rp.set_bind_group(0, &shade_bg, &[]);
                    rp.set_vertex_buffer(0, vert_buf.slice(..));
                    rp.set_pipeline(pipeline);
                    rp.draw(0..nv, inst..inst + 1);
                }
                let mut cp = enc.begin_compute_pass(&Default::default());
                cp.set_pipeline(&self.accumulate_pipeline);
                cp.set_bind_group(0, &accumulate_bg, &[]);
                cp.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
            };
        let mut ring: Vec<Staging> = (0..RING)
            .map(|_| Staging {
                buffer: d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("ir fold"),
                    size: 2 * plane,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                pending: None,
            })
            .collect();
        self.check()?;

        let npix = s.width * s.height;
        let mut sums = Sums {
            light: vec![DVec3::ZERO; npix],
            emitted: vec![DVec3::ZERO; npix],
            clamped: 0.0,
            tests: 0.0,
        };
        let layout = FoldLayout {
            width: s.width,
            height: s.height,
            row_bytes: row_bytes as usize,
            plane: plane as usize,
        };
        let new_encoder = || d.create_command_encoder(&Default::default());
        let mut enc = new_encoder();
        let mut encoded = 0u32; // draws since the last submit
        let mut next = 0usize;
        let mut adds = 0u32; // blended draws per pixel since the last fold
        let mut clear = true;
        for grp in &groups {
            let n_adds = grp.chunks.len() as u32 + u32::from(grp.emit);
            if adds > 0 && adds.saturating_add(n_adds) > g.fold_every {
                self.wait_fold(&mut ring[next], &layout, &mut sums)?;
                encode_fold(&mut enc, &ring[next].buffer, &layout);
                let done = std::mem::replace(&mut enc, new_encoder());
                let idx = self.queue.submit([done.finish()]);
                start_map(&mut ring[next], idx);
                next = (next + 1) % RING;
                encoded = 0;
                clear = true;
                adds = 0;
                self.check()?;
            }
            if grp.count > 0 {
                let mut rp = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("ir hemicubes"),
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &atlas_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    ..Default::default()
                });
                rp.set_pipeline(&shadow_pipeline);
                rp.set_bind_group(0, &shadow_bg, &[]);
                rp.set_vertex_buffer(0, vert_buf.slice(..));
                for slot in 0..grp.count {
                    let vi = grp.first + slot;
                    for f in 0..FACES {
                        let r = face_rect(slot, f, face, cols);
                        rp.set_viewport(r.x, r.y, r.z, r.w, 0.0, 1.0);
                        let inst = vi * FACES + f;
                        rp.draw(0..nv, inst..inst + 1);
                    }
                }
            }
            {
                let load = if clear {
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
                } else {
                    wgpu::LoadOp::Load
                };
                let mut rp = camera_pass(
                    &mut enc,
                    "ir camera",
                    [&light_view, &extra_view],
                    &depth_view,
                    load,
                    wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        // The compute fallback's draws load it in passes of their own.
                        store: if compute {
                            wgpu::StoreOp::Store
                        } else {
                            wgpu::StoreOp::Discard
                        },
                    },
                );
                rp.set_bind_group(0, &shade_bg, &[]);
                rp.set_vertex_buffer(0, vert_buf.slice(..));
                rp.set_pipeline(&self.prepass_pipeline);
                rp.draw(0..nv, grp.head..grp.head + 1);
                if !compute {
                    if grp.emit {
                        rp.set_pipeline(&self.emit_pipeline);
                        rp.draw(0..nv, grp.head..grp.head + 1);
                    }
                    if grp.count > 0 {
                        rp.set_pipeline(&self.shade_pipeline);
                        for c in grp.chunks.clone() {
                            rp.draw(0..nv, c..c + 1);
                        }
                    }
                }
            }
            if compute {
                if grp.emit {
                    overwrite_draw(&mut enc, &self.emit_overwrite, grp.head);
                }
                if grp.count > 0 {
                    for c in grp.chunks.clone() {
                        overwrite_draw(&mut enc, &self.shade_overwrite, c);
                    }
                }
            }
            clear = false;
            adds += n_adds;
            encoded += grp.count * FACES + n_adds + 1;
            if encoded >= SUBMIT_DRAWS {
                let done = std::mem::replace(&mut enc, new_encoder());
                self.queue.submit([done.finish()]);
                let _ = d.poll(wgpu::PollType::Poll);
                encoded = 0;
                self.check()?;
            }
        }
        // The last fold, then wait for every fold in flight.
        self.wait_fold(&mut ring[next], &layout, &mut sums)?;
        encode_fold(&mut enc, &ring[next].buffer, &layout);
        let idx = self.queue.submit([enc.finish()]);
        start_map(&mut ring[next], idx);
        for st in &mut ring {
            self.wait_fold(st, &layout, &mut sums)?;
        }
        self.check()?;

        let kept_energy = sums.light.iter().map(|v| (v.x + v.y + v.z) / 3.0).sum();
        if let Some(g) = &geometry {
            sums.light = g.filter(&sums.light, s.width, il);
        }
        Ok(Accumulation {
            width: s.width,
            height: s.height,
            passes: s.passes,
            vpl_ranges: vec![range],
            total_vpls: vpls.vpls.len(),
            vpl_sum: sums.light,
            emitted_sum: sums.emitted,
            kept_energy,
            clamped_energy: sums.clamped,
            compensated_energy: 0.0,
            shadow_rays: sums.tests.round() as u64,
        })
    }

    /// Waits for the fold in flight on `st` (if any) and adds it into `sums`.
    fn wait_fold(&self, st: &mut Staging, layout: &FoldLayout, sums: &mut Sums) -> Result<()> {
        let Some((idx, state)) = st.pending.take() else {
            return Ok(());
        };
        let outcome = loop {
            if let Some(ok) = state.lock().ok().and_then(|s| *s) {
                break ok;
            }
            self.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(idx.clone()),
                    timeout: None,
                })
                .map_err(|e| gpu_err("waiting for the GPU", e))?;
            self.check()?;
        };
        if !outcome {
            return Err(Error::Gpu(format!(
                "mapping a readback buffer failed on {}",
                self.info
            )));
        }
        {
            let data = st
                .buffer
                .get_mapped_range(..)
                .map_err(|e| gpu_err("reading back the accumulation", e))?;
            layout.fold(&data, sums);
        }
        st.buffer.unmap();
        Ok(())
    }
}

/// The f64 sums the folds add into.
struct Sums {
    light: Vec<DVec3>,
    emitted: Vec<DVec3>,
    clamped: f64,
    tests: f64,
}

/// Where the two targets lie in a staging buffer.
struct FoldLayout {
    width: usize,
    height: usize,
    row_bytes: usize,
    plane: usize,
}

impl FoldLayout {
    /// Adds one copy of both targets (row-padded RGBA f32) into the f64 sums.
    fn fold(&self, data: &[u8], sums: &mut Sums) {
        let texel = |plane: usize, x: usize, y: usize| {
            let o = plane * self.plane + y * self.row_bytes + x * 16;
            let f = |i: usize| {
                let b = &data[o + 4 * i..o + 4 * i + 4];
                f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            };
            [f(0), f(1), f(2), f(3)]
        };
        for y in 0..self.height {
            for x in 0..self.width {
                let p = y * self.width + x;
                let l = texel(0, x, y);
                sums.light[p] += DVec3::new(l[0], l[1], l[2]);
                sums.clamped += l[3];
                let e = texel(1, x, y);
                sums.emitted[p] += DVec3::new(e[0], e[1], e[2]);
                sums.tests += e[3];
            }
        }
    }
}

/// A render pass over the two accumulation targets (`color_load` for both) and the camera
/// depth buffer.
fn camera_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    targets: [&wgpu::TextureView; 2],
    depth: &wgpu::TextureView,
    color_load: wgpu::LoadOp<wgpu::Color>,
    depth_ops: wgpu::Operations<f32>,
) -> wgpu::RenderPass<'e> {
    let color = |view| {
        Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: color_load,
                store: wgpu::StoreOp::Store,
            },
        })
    };
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[color(targets[0]), color(targets[1])],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(depth_ops),
            stencil_ops: None,
        }),
        ..Default::default()
    })
}

/// Encodes the copies of both targets into a staging buffer.
fn copy_targets(
    enc: &mut wgpu::CommandEncoder,
    light: &wgpu::Texture,
    extra: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    l: &FoldLayout,
) {
    for (i, t) in [light, extra].into_iter().enumerate() {
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: t,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: (i * l.plane) as u64,
                    bytes_per_row: Some(l.row_bytes as u32),
                    rows_per_image: Some(l.height as u32),
                },
            },
            wgpu::Extent3d {
                width: l.width as u32,
                height: l.height as u32,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// Requests the mapping of a staging buffer written by submission `idx`.
fn start_map(st: &mut Staging, idx: wgpu::SubmissionIndex) {
    let state = Arc::new(Mutex::new(None));
    let cb = state.clone();
    st.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        if let Ok(mut s) = cb.lock() {
            *s = Some(r.is_ok());
        }
    });
    st.pending = Some((idx, state));
}

/// Atlas rectangle `(x, y, width, height)` of hemicube face `f` of slot `slot` (as in
/// `shade.wgsl`'s `face_rect`).
fn face_rect(slot: u32, f: u32, s: u32, cols: u32) -> Vec4 {
    let s = s as f32;
    let bx = (slot % cols) as f32 * 3.0 * s;
    let by = (slot / cols) as f32 * s;
    match f {
        0 => Vec4::new(bx, by, s, s),
        1 => Vec4::new(bx + s, by, s, 0.5 * s),
        2 => Vec4::new(bx + s, by + 0.5 * s, s, 0.5 * s),
        3 => Vec4::new(bx + 2.0 * s, by, s, 0.5 * s),
        _ => Vec4::new(bx + 2.0 * s, by + 0.5 * s, s, 0.5 * s),
    }
}

/// World → clip for a `w × h` image whose pixel centres see the film points
/// `pixel + offset` of the CPU camera (`CameraFrame::ray`), with reversed depth `near/z`.
fn camera_matrix(cam: &crate::Camera, w: u32, h: u32, offset: Vec2, near: f32) -> Mat4 {
    let tan = (cam.fov_y_deg.to_radians() * 0.5).tan();
    let aspect = w as f32 / h as f32;
    let fwd = cam.direction;
    let right = fwd.cross(cam.up).normalize();
    let up = cam.up;
    // A pixel centre (i + ½) must show film point i + offset: shift NDC by (½ − offset)·2/size.
    let dx = (1.0 - 2.0 * offset.x) / w as f32;
    let dy = -(1.0 - 2.0 * offset.y) / h as f32;
    let rx = right / (tan * aspect) + fwd * dx;
    let ry = up / tan + fwd * dy;
    let e = cam.position;
    let rows = [
        rx.extend(-rx.dot(e)),
        ry.extend(-ry.dot(e)),
        Vec4::new(0.0, 0.0, 0.0, near),
        fwd.extend(-fwd.dot(e)),
    ];
    Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_matrix_matches_cpu_rays() {
        let scene = crate::cornell_box().unwrap();
        let cam = scene.camera();
        let (w, h) = (40, 30);
        let frame = cam.frame(w as usize, h as usize).unwrap();
        let off = Vec2::new(0.2, 0.7);
        let m = camera_matrix(cam, w, h, off, 1e-3);
        for (i, j) in [(0usize, 0usize), (13, 7), (39, 29)] {
            let ray = frame.ray(i as f32 + off.x, j as f32 + off.y);
            let p = ray.origin + ray.dir * 3.0;
            let c = m * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            // wgpu: framebuffer x = (ndc.x + 1)/2·w, y = (1 − ndc.y)/2·h.
            let fx = (ndc.x + 1.0) * 0.5 * w as f32;
            let fy = (1.0 - ndc.y) * 0.5 * h as f32;
            assert!((fx - (i as f32 + 0.5)).abs() < 1e-3, "{fx} vs {i}");
            assert!((fy - (j as f32 + 0.5)).abs() < 1e-3, "{fy} vs {j}");
        }
    }
}
