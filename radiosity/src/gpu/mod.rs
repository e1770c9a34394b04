//! Phase 2 on the GPU (wgpu): Keller's "hardware renders an image with shadows for each
//! particle used as point light source, composited in the accumulation buffer".
//!
//! [`GpuDevice::gather`] produces the same [`Accumulation`](crate::Accumulation) as [`crate::gather::cpu`] for
//! the same VPL set and settings: the same VPL slices per pass ([`crate::gather::PassSlicing`]),
//! the same jittered-Hammersley sub-pixel offset per pass (applied as a translation of the
//! projection), the same clamped geometry term `min((cx/r²)(cy/r²), clamp/D²)` and the same BRDFs (Lambertian,
//! or with a glossy scene the receiver's modified-Phong lobe towards the camera and each VPL's
//! own lobe towards the receiver), and the luminaire's emission where the camera sees its front
//! face. Only the
//! visibility differs: a shadow map instead of a shadow ray.
//!
//! # Shadow maps: hemicubes in one atlas
//! A VPL lights only the hemisphere around its normal, so each VPL gets a *hemicube*: the
//! full face along the normal and the upper halves of the four side faces (three full faces
//! of texels). A hemisphere paraboloid would need one face only, but its projection is not
//! linear: the rasteriser draws straight triangle edges where the true images are curves, and
//! the Cornell box consists of a few large triangles (a wall is two), so a paraboloid map is
//! wrong exactly at the contact edges — the block bases — unless the scene is finely
//! tessellated, which costs more than the hemicube's extra faces (a software rasteriser such
//! as lavapipe pays per triangle). The hemicube is exact (perspective projections)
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
//! of the [`Accumulation`](crate::Accumulation) (two staging buffers, so the GPU rarely waits for the host).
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
//! slice, counted over the whole walk, mod n²; stored in `power.w`) and the same rotation of a
//! pixel's subset per pass (`Params::subset_shift`), the same one-plane test (from the CPU's
//! primary rays, uploaded as a per-pixel flag) and the same geometry-aware filter on the
//! read-back sums, with the CPU's unshadowed sums of the same subsets as its control variate
//! in a scene without glossy lobes. The shader strides through a draw's VPLs by n² from its
//! subset's first one, so all pixels of a tile run the same number of iterations: on a SIMD
//! rasteriser such as lavapipe a branch per VPL would leave 8 of 9 lanes idle instead of
//! saving their work. Edge pixels gather every subset at full cost.
//!
//! # Not on the GPU
//! Kollig–Keller bias compensation (`GatherSettings::compensate`) and per-pixel stratified
//! anti-aliasing are CPU-only; asking for them is an [`Error::InvalidSetting`]. The rasteriser
//! sees the camera's first hits only, so the light past mirrors and glass is the CPU's too:
//! [`crate::gather::gpu::compensated::GpuCompensatedGather`] runs both CPU parts beside the GPU gather.
//!
//! # Layout
//! The draw plan (which VPLs each pass draws, their grouping into shadow-atlas render passes
//! and shading draws, the atlas's size) is pure CPU code in `plan`; the choice of the
//! hemicube face by a pilot against ray-traced visibility in [`face`]; what the gather needs
//! of a device, and the check of a render's buffers and textures against its limits, in
//! `limits`; the data the shaders read in `upload`; the device in `device`; shader modules,
//! layouts and pipelines in `pipelines`; one gather's buffers, targets, bind groups and render passes in `resources`; the read-back
//! ring and the folding of the f32 targets into f64 sums in `readback`; and the gather, which
//! ties them together, in `passes`.
//!
//! ```no_run
//! use radiosity::gpu::{GpuDevice, GpuSettings};
//! use radiosity::{cornell_box, RenderConfig};
//! let scene = cornell_box()?;
//! let mut cfg = RenderConfig::default();
//! cfg.gather.width = 128;
//! cfg.gather.height = 128;
//! cfg.gather.compensate = false; // CPU-only
//! let vpls = radiosity::walk(&scene, &cfg)?;
//! let mut gpu = GpuDevice::new()?;
//! println!("adapter: {}", gpu.adapter());
//! let acc = gpu.gather(&scene, &vpls, &cfg.gather, &GpuSettings::default())?;
//! assert!(acc.image().is_finite());
//! # Ok::<(), radiosity::Error>(())
//! ```

mod device;
pub mod face;
mod limits;
mod passes;
mod pipelines;
mod plan;
mod readback;
mod resources;
mod upload;

use crate::error::{Error, Result};

pub use device::AdapterSummary;
pub use passes::GpuDevice;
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
/// Bytes per scene vertex: position, normal, reflectance, emission (4 × vec3<f32>) and the
/// glossy lobe (vec4<f32>).
const VERTEX_BYTES: u64 = 64;

/// Settings of the GPU gather that the CPU gather does not have.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuSettings {
    /// Side of a hemicube face in texels (even; the side faces are `S × S/2`), or `None`:
    /// chosen per gather by a pilot against ray-traced visibility ([`face`]).
    pub shadow_size: Option<u32>,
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
    /// Most bytes of device memory one gather may allocate (its uploads, targets, shadow
    /// atlas and read-back buffers), or no bound but the device's own limits. A render over
    /// it is an [`Error::GpuOutOfMemory`] before anything is allocated: for a device that
    /// shares its memory, or reports limits larger than the memory it has.
    pub memory_budget: Option<u64>,
}

impl Default for GpuSettings {
    fn default() -> Self {
        Self {
            // Chosen per scene: the error of a fixed face differs fourfold between the
            // Cornell box and the two-room scene's single-sheet wall (see `face`).
            shadow_size: None,
            vpls_per_group: 64,
            vpls_per_draw: 64,
            fold_every: 256,
            // Receiver-side normal offset only. A hardware slope-scaled bias on the casters
            // pushes a sheet seen at a grazing angle back past receivers just behind it: in
            // the two-room scene a slope bias of 0.5 made room A's side of the shared wall
            // 1.49× the ray-traced light. The normal offset's bias grows as 1/cos of the
            // receiver's own angle, which is what its self-shadowing needs.
            normal_offset: 1.0,
            slope_bias: 0.0,
            depth_bias: 1e-4,
            compute_accumulation: false,
            memory_budget: None,
        }
    }
}

impl GpuSettings {
    fn validate(&self, max_texture: u32) -> Result<()> {
        let bad = |name: &'static str, reason: String| Err(Error::InvalidSetting { name, reason });
        if let Some(face) = self.shadow_size {
            if face < 2 || !face.is_multiple_of(2) {
                return bad("shadow-face", format!("{face} must be even and at least 2"));
            }
            if 3 * u64::from(face) > u64::from(max_texture) {
                return Err(Error::GpuLimit {
                    limit: "max_texture_dimension_2d",
                    what: format!("a hemicube of {face}² faces (3 × {face} texels wide)"),
                    needed: 3 * u64::from(face),
                    available: u64::from(max_texture),
                });
            }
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
