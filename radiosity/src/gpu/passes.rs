//! [`GpuDevice`]: the GPU gather, from the VPL set to the [`Accumulation`].

use super::GpuSettings;
use super::device::{AdapterSummary, Context};
use super::face::{self, FaceChoice};
use super::limits::{Footprint, scope_error};
use super::pipelines::Pipelines;
use super::plan::{Atlas, DrawPlan, FACES, pass_slices};
use super::readback::{FoldLayout, Readback, Sums};
use super::resources::{Inputs, Resources};
use super::upload::{self, Params};
use crate::error::{Error, Result};
use crate::gather::{
    Accumulation, AntiAliasing, GatherSettings, InterleaveGeometry, PassSlicing, pass_offsets,
    subset_slices, unshadowed_passes, validate,
};
use crate::scene::Scene;
use crate::vpl::VplSet;
use std::fmt;

/// Draws per command buffer (submitting every pass costs more than the pass on lavapipe).
const SUBMIT_DRAWS: u32 = 2048;

/// A headless wgpu device with the pipelines of the GPU gather. Create it once and call
/// [`GpuDevice::gather`] for every image: the pipelines are compiled once; each gather
/// allocates its buffers and targets once and nothing per pass.
pub struct GpuDevice {
    ctx: Context,
    pipes: Pipelines,
    /// The face of the last gather and how it was chosen.
    last_face: Option<FaceChoice>,
}

impl fmt::Debug for GpuDevice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuDevice")
            .field("adapter", &self.ctx.info)
            .finish_non_exhaustive()
    }
}

/// Refuses what the GPU gather does not do: bias compensation, per-pixel stratified
/// anti-aliasing, interleaving a glossy scene.
fn check_supported(scene: &Scene, s: &GatherSettings) -> Result<()> {
    if s.compensate {
        return Err(Error::InvalidSetting {
            name: "compensate",
            reason: "the GPU backend has no bias compensation (it is CPU-only); turn it off".into(),
        });
    }
    if !scene.is_lambertian() && s.interleave > 1 {
        return Err(Error::InvalidSetting {
            name: "interleave",
            reason: "the interleaving filter assumes diffuse receivers; a glossy, mirror or \
                     glass scene needs interleave 1"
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
    Ok(())
}

impl GpuDevice {
    /// Opens the best headless adapter: a real GPU when present, else a software Vulkan
    /// driver (lavapipe), else wgpu's GL backend. `WGPU_BACKEND=vulkan|gl` restricts the
    /// choice (an adapter that can blend `Rgba32Float` targets first; one that cannot uses
    /// the compute accumulation). [`Error::GpuUnavailable`] when there is no adapter at all.
    pub fn new() -> Result<Self> {
        let backends =
            wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL);
        Self::with_backends(backends)
    }

    /// Like [`GpuDevice::new`], restricted to `backends`.
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self> {
        Self::with_limits(backends, |_| {})
    }

    /// Like [`GpuDevice::with_backends`], with the device opened with the adapter's limits
    /// as changed by `adjust`: lower limits make the device enforce less than the adapter
    /// has (to keep a render within what a smaller device allows, or to check how a render
    /// that does not fit fails). [`Error::GpuLimit`] when `adjust` raises a limit above the
    /// adapter's, or lowers one below what the gather needs whatever the render.
    ///
    /// ```no_run
    /// use radiosity::gpu::{GpuDevice, wgpu};
    /// use radiosity::Error;
    /// let small = GpuDevice::with_limits(wgpu::Backends::all(), |l| {
    ///     l.max_storage_buffer_binding_size = 1 << 20;
    /// })?;
    /// assert_eq!(small.limits().max_storage_buffer_binding_size, 1 << 20);
    /// // Two storage buffers per stage are too few for the gather's bind groups.
    /// let e = GpuDevice::with_limits(wgpu::Backends::all(), |l| {
    ///     l.max_storage_buffers_per_shader_stage = 2;
    /// });
    /// assert!(matches!(e, Err(Error::GpuLimit { .. })));
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn with_limits(
        backends: wgpu::Backends,
        adjust: impl Fn(&mut wgpu::Limits),
    ) -> Result<Self> {
        let ctx = pollster::block_on(Context::open(backends, &adjust))?;
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipes = Pipelines::new(&ctx.device, ctx.blendable);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(scope_error(
                "compiling the pipelines",
                &ctx.info.to_string(),
                &e,
            ));
        }
        Ok(Self {
            ctx,
            pipes,
            last_face: None,
        })
    }

    /// The limits of the device in use.
    ///
    /// ```no_run
    /// let gpu = radiosity::gpu::GpuDevice::new()?;
    /// println!("2D textures up to {}", gpu.limits().max_texture_dimension_2d);
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn limits(&self) -> &wgpu::Limits {
        &self.ctx.limits
    }

    /// The hemicube face of the last gather and how it was chosen (by the pilot of
    /// [`super::face`] where [`GpuSettings::shadow_size`] is `None`); see [`FaceChoice`] for
    /// an example.
    pub fn last_face(&self) -> Option<FaceChoice> {
        self.last_face
    }

    /// The device's `max_texture_dimension_2d`.
    pub(super) fn max_texture(&self) -> u32 {
        self.ctx.max_texture
    }

    /// Whether the device is a software rasteriser (lavapipe, llvmpipe).
    pub(super) fn is_software(&self) -> bool {
        self.ctx.info.device_type == wgpu::DeviceType::Cpu
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.ctx.info
    }

    /// Gathers the VPLs into an [`Accumulation`], like [`crate::gather::cpu`] (which see
    /// for the settings), with shadow maps for visibility. `s.compensate` must be off,
    /// and `s.aa` not [`AntiAliasing::Stratified`].
    pub fn gather(
        &mut self,
        scene: &Scene,
        vpls: &VplSet,
        s: &GatherSettings,
        g: &GpuSettings,
    ) -> Result<Accumulation> {
        let slicing = PassSlicing::new(vpls, s.passes)?;
        self.gather_sliced(scene, vpls, s, g, &slicing)
    }

    /// [`GpuDevice::gather`] with the VPLs already sliced into passes (`slicing` must be
    /// `PassSlicing::new(vpls, s.passes)`, as [`crate::gather::run`] makes it). A scene with
    /// mirrors or glass is refused: the rasteriser sees only the camera's first hits
    /// ([`GpuDevice::gather_first_hits`]).
    pub fn gather_sliced(
        &mut self,
        scene: &Scene,
        vpls: &VplSet,
        s: &GatherSettings,
        g: &GpuSettings,
        slicing: &PassSlicing,
    ) -> Result<Accumulation> {
        if scene.has_specular() {
            return Err(Error::InvalidSetting {
                name: "backend",
                reason: "the GPU rasteriser shades the camera's first hits only, and this \
                         scene has mirror or glass materials: the CPU must follow their \
                         chains (GpuCompensatedGather does)"
                    .into(),
            });
        }
        self.gather_first_hits(scene, vpls, s, g, slicing)
    }

    /// The VPL sums and emission at the camera's first hits: with mirrors or glass in the
    /// scene, a specular first hit adds nothing and the light past it is left to the CPU
    /// ([`crate::gather::gpu::compensated::GpuCompensatedGather`] adds it); otherwise the whole gather,
    /// as [`GpuDevice::gather_sliced`].
    pub fn gather_first_hits(
        &mut self,
        scene: &Scene,
        vpls: &VplSet,
        s: &GatherSettings,
        g: &GpuSettings,
        slicing: &PassSlicing,
    ) -> Result<Accumulation> {
        let range = validate(s, vpls)?;
        if slicing.passes() != s.passes as usize {
            return Err(Error::InvalidSetting {
                name: "passes",
                reason: format!(
                    "the pass slicing has {} passes, the settings {}",
                    slicing.passes(),
                    s.passes
                ),
            });
        }
        g.validate(self.ctx.max_texture)?;
        check_supported(scene, s)?;
        let choice = face::choose(self, scene, vpls, s, g)?;
        let g = &GpuSettings {
            shadow_size: Some(choice.face),
            vpls_per_group: choice.vpls_per_group,
            ..g.clone()
        };
        g.validate(self.ctx.max_texture)?;
        let shadow = self.pipes.shadow(&self.ctx.device, g.slope_bias);
        let (w, h) = (s.width as u32, s.height as u32);
        let il = s.interleave;

        let slices = pass_slices(slicing, range.clone());
        let (gpu_vpls, lens) = upload::gpu_vpls(scene, vpls, &slices, il);
        // The interleaving geometry comes from the CPU's primary rays (the same as the CPU
        // gather's), so that the GPU image is filtered exactly as the CPU image is.
        // The filter's control variate needs Lambertian receivers; with glossy lobes the
        // whole irradiance is averaged.
        let geometry = if il > 1 {
            let control = (!scene.has_glossy())
                .then(|| unshadowed_passes(&subset_slices(vpls, slicing, &range, il as usize)));
            Some(InterleaveGeometry::new(scene, s, control.as_deref())?)
        } else {
            None
        };
        let one_plane: Vec<u32> = match &geometry {
            Some(g) => g.one_plane.iter().map(|&b| u32::from(b)).collect(),
            None => vec![0],
        };
        // A group's hemicubes share one atlas: no more of them than the texture limit holds.
        let face = choice.face;
        let fits = Atlas::capacity(face, self.ctx.max_texture);
        let plan = DrawPlan::new(
            &lens,
            &GpuSettings {
                vpls_per_group: g.vpls_per_group.min(fits.max(1)),
                ..g.clone()
            },
        )?;
        // (Stratified sampling was refused above: its offsets differ per pixel.)
        let cameras = upload::cameras(scene, &pass_offsets(s)?, w, h);
        let vertices = upload::vertices(scene);
        let atlas = Atlas::new(plan.per_group, face, self.ctx.max_texture)?;
        let params = Params::new(scene, s, g, &atlas);
        let compute = g.compute_accumulation || !self.ctx.blendable;
        let fold = FoldLayout::new(s.width, s.height, compute);
        let inputs = Inputs {
            params: &params,
            vpls: &gpu_vpls,
            draws: &plan.draws,
            cameras: &cameras,
            one_plane: &one_plane,
            vertices: &vertices,
            width: w,
            height: h,
            atlas: &atlas,
            fold,
            compute,
        };
        Footprint {
            width: w,
            height: h,
            vpls: gpu_vpls.len() as u64,
            draws: plan.draws.len() as u64,
            cameras: cameras.len() as u64,
            one_plane: one_plane.len() as u64,
            vertices: vertices.len() as u64,
            atlas: atlas.size(),
            fold_bytes: fold.bytes(),
            compute,
        }
        .check(&self.ctx.limits, g)?;
        // Allocation failures and anything the checks above missed, as typed errors.
        let d = &self.ctx.device;
        let oom = d.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let res = Resources::new(d, &self.pipes, &inputs);
        let ring = Readback::new(d, fold);
        let device = self.ctx.info.to_string();
        for scope in [invalid, oom] {
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(scope_error(
                    "allocating the gather's buffers and textures",
                    &device,
                    &e,
                ));
            }
        }
        self.ctx.check()?;

        let mut sums = self.run(&plan, &atlas, &res, &shadow, ring, g.fold_every)?;
        self.last_face = Some(choice);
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
            settings: Some(crate::gather::PartSettings::of(s)),
        })
    }

    /// Encodes and submits the plan's groups, folding the f32 targets into the f64 sums
    /// after at most `fold_every` blended draws per pixel, and returns the sums.
    fn run(
        &self,
        plan: &DrawPlan,
        atlas: &Atlas,
        res: &Resources,
        shadow: &wgpu::RenderPipeline,
        mut ring: Readback,
        fold_every: u32,
    ) -> Result<Sums> {
        let d = &self.ctx.device;
        let new_encoder = || d.create_command_encoder(&Default::default());
        let mut enc = new_encoder();
        let mut encoded = 0u32; // draws since the last submit
        let mut adds = 0u32; // blended draws per pixel since the last fold
        let mut clear = true;
        for grp in &plan.groups {
            let n_adds = grp.chunks.len() as u32 + u32::from(grp.emit);
            if adds > 0 && adds.saturating_add(n_adds) > fold_every {
                let done = std::mem::replace(&mut enc, new_encoder());
                ring.fold(&self.ctx, done, &res.fold_source())?;
                encoded = 0;
                clear = true;
                adds = 0;
                self.ctx.check()?;
            }
            if grp.count > 0 {
                res.encode_shadows(&mut enc, shadow, grp, atlas);
            }
            res.encode_camera(&mut enc, &self.pipes, grp, clear);
            res.encode_overwrites(&mut enc, &self.pipes, grp);
            clear = false;
            adds += n_adds;
            encoded += grp.count * FACES + n_adds + 1;
            if encoded >= SUBMIT_DRAWS {
                let done = std::mem::replace(&mut enc, new_encoder());
                self.ctx.queue.submit([done.finish()]);
                let _ = d.poll(wgpu::PollType::Poll);
                encoded = 0;
                self.ctx.check()?;
            }
        }
        // The last fold, then wait for every fold in flight.
        ring.fold(&self.ctx, enc, &res.fold_source())?;
        let sums = ring.finish(&self.ctx)?;
        self.ctx.check()?;
        Ok(sums)
    }
}
