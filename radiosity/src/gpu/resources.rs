//! The GPU objects of one gather (buffers, targets, the shadow atlas, bind groups), created
//! once per gather, and the render and compute passes encoded with them.

use super::pipelines::Pipelines;
use super::plan::{Atlas, FACES, Group};
use super::readback::{FoldLayout, Source};
use super::upload::{GpuVpl, Params};
use super::{ACC_FORMAT, DEPTH_FORMAT};
use wgpu::util::DeviceExt;

/// What one gather uploads.
pub(super) struct Inputs<'a> {
    pub(super) params: &'a Params,
    pub(super) vpls: &'a [GpuVpl],
    pub(super) draws: &'a [[u32; 4]],
    pub(super) cameras: &'a [[[f32; 4]; 4]],
    /// Per pixel: 1 where interleaving applies (a single `0` without interleaving).
    pub(super) one_plane: &'a [u32],
    pub(super) vertices: &'a [[f32; 16]],
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) atlas: &'a Atlas,
    /// The layout of the compute fallback's sums (when `compute`).
    pub(super) fold: FoldLayout,
    /// Whether the draws are accumulated by the compute fallback.
    pub(super) compute: bool,
}

/// The accumulation targets, the camera depth and the shadow atlas.
struct Targets {
    light: wgpu::Texture,
    extra: wgpu::Texture,
    light_view: wgpu::TextureView,
    extra_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    atlas_view: wgpu::TextureView,
}

impl Targets {
    fn new(d: &wgpu::Device, w: u32, h: u32, atlas: &Atlas) -> Self {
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
        let sum = attach | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING;
        let light = texture("ir light sum", w, h, ACC_FORMAT, sum);
        let extra = texture("ir emission sum", w, h, ACC_FORMAT, sum);
        let depth = texture("ir camera depth", w, h, DEPTH_FORMAT, attach);
        let (aw, ah) = atlas.size();
        let atlas_usage = attach | wgpu::TextureUsages::TEXTURE_BINDING;
        let atlas = texture("ir shadow atlas", aw, ah, DEPTH_FORMAT, atlas_usage);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        Self {
            light_view: view(&light),
            extra_view: view(&extra),
            depth_view: view(&depth),
            atlas_view: view(&atlas),
            light,
            extra,
        }
    }
}

/// One gather's GPU objects.
pub(super) struct Resources {
    targets: Targets,
    vertices: wgpu::Buffer,
    /// Vertices per draw (the whole scene).
    nv: u32,
    shadow_bg: wgpu::BindGroup,
    shade_bg: wgpu::BindGroup,
    accumulate_bg: wgpu::BindGroup,
    /// The compute fallback's sums (a placeholder without it).
    sums: wgpu::Buffer,
    width: u32,
    height: u32,
    compute: bool,
    /// The uploads the bind groups read, held for the gather's lifetime.
    _uploads: [wgpu::Buffer; 6],
}

/// Bind-group entries binding `resources` at 0, 1, 2, ….
fn entries<'a, const N: usize>(
    resources: [wgpu::BindingResource<'a>; N],
) -> [wgpu::BindGroupEntry<'a>; N] {
    let mut binding = 0;
    resources.map(|resource| {
        binding += 1;
        wgpu::BindGroupEntry {
            binding: binding - 1,
            resource,
        }
    })
}

impl Resources {
    pub(super) fn new(d: &wgpu::Device, pipes: &Pipelines, inp: &Inputs) -> Self {
        let buffer = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let sto = wgpu::BufferUsages::STORAGE;
        let uniform = wgpu::BufferUsages::UNIFORM;
        let params = buffer("ir params", bytemuck::bytes_of(inp.params), uniform);
        let vpls = buffer("ir vpls", bytemuck::cast_slice(inp.vpls), sto);
        let draws = buffer("ir draws", bytemuck::cast_slice(inp.draws), sto);
        let cameras = buffer("ir cameras", bytemuck::cast_slice(inp.cameras), sto);
        let planes = buffer(
            "ir one-plane pixels",
            bytemuck::cast_slice(inp.one_plane),
            sto,
        );
        let vertices = buffer(
            "ir vertices",
            bytemuck::cast_slice(inp.vertices),
            wgpu::BufferUsages::VERTEX,
        );
        let targets = Targets::new(d, inp.width, inp.height, inp.atlas);
        let shadow_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir shadow"),
            layout: &pipes.shadow_layout,
            entries: &entries([params.as_entire_binding(), vpls.as_entire_binding()]),
        });
        let shade_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir shade"),
            layout: &pipes.shade_layout,
            entries: &entries([
                params.as_entire_binding(),
                vpls.as_entire_binding(),
                draws.as_entire_binding(),
                cameras.as_entire_binding(),
                wgpu::BindingResource::TextureView(&targets.atlas_view),
                wgpu::BindingResource::Sampler(&pipes.sampler),
                planes.as_entire_binding(),
            ]),
        });
        // The compute fallback keeps its sums in a storage buffer, tightly packed.
        let sums = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ir compute sums"),
            size: if inp.compute { inp.fold.bytes() } else { 16 },
            usage: sto | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (w, h) = (inp.width, inp.height);
        let dims = buffer(
            "ir compute dims",
            bytemuck::cast_slice(&[w, h, 0, 0]),
            uniform,
        );
        let accumulate_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ir accumulate"),
            layout: &pipes.accumulate_layout,
            entries: &entries([
                wgpu::BindingResource::TextureView(&targets.light_view),
                wgpu::BindingResource::TextureView(&targets.extra_view),
                sums.as_entire_binding(),
                dims.as_entire_binding(),
            ]),
        });
        Self {
            targets,
            vertices,
            nv: inp.vertices.len() as u32,
            shadow_bg,
            shade_bg,
            accumulate_bg,
            sums,
            width: w,
            height: h,
            compute: inp.compute,
            _uploads: [params, vpls, draws, cameras, planes, dims],
        }
    }

    /// Where the running f32 sums are to be read back from.
    pub(super) fn fold_source(&self) -> Source<'_> {
        if self.compute {
            Source::Packed(&self.sums)
        } else {
            Source::Targets(&self.targets.light, &self.targets.extra)
        }
    }

    /// The group's hemicubes: one render pass over the atlas, one draw per face.
    pub(super) fn encode_shadows(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        grp: &Group,
        atlas: &Atlas,
    ) {
        let mut rp = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("ir hemicubes"),
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.atlas_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        rp.set_pipeline(pipeline);
        rp.set_bind_group(0, &self.shadow_bg, &[]);
        rp.set_vertex_buffer(0, self.vertices.slice(..));
        for slot in 0..grp.count {
            let vi = grp.first + slot;
            for f in 0..FACES {
                let r = atlas.face_rect(slot, f);
                rp.set_viewport(r.x, r.y, r.z, r.w, 0.0, 1.0);
                let inst = vi * FACES + f;
                rp.draw(0..self.nv, inst..inst + 1);
            }
        }
    }

    /// The group's camera pass: the depth prepass and, when blending, the emission and the
    /// shading draws. `clear`: whether the targets start from zero (after a fold).
    pub(super) fn encode_camera(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipes: &Pipelines,
        grp: &Group,
        clear: bool,
    ) {
        let load = if clear {
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
        } else {
            wgpu::LoadOp::Load
        };
        let depth = wgpu::Operations {
            load: wgpu::LoadOp::Clear(0.0),
            // The compute fallback's draws load it in passes of their own.
            store: if self.compute {
                wgpu::StoreOp::Store
            } else {
                wgpu::StoreOp::Discard
            },
        };
        let mut rp = self.camera_pass(enc, "ir camera", load, depth);
        rp.set_pipeline(&pipes.prepass);
        rp.draw(0..self.nv, grp.head..grp.head + 1);
        if !self.compute {
            if grp.emit {
                rp.set_pipeline(&pipes.emit);
                rp.draw(0..self.nv, grp.head..grp.head + 1);
            }
            if grp.count > 0 {
                rp.set_pipeline(&pipes.shade);
                for c in grp.chunks.clone() {
                    rp.draw(0..self.nv, c..c + 1);
                }
            }
        }
    }

    /// The compute fallback's draws of a group (after [`Resources::encode_camera`]): each
    /// emission and shading draw unblended in a render pass of its own, then added to the
    /// sums by a compute pass. Nothing when blending.
    pub(super) fn encode_overwrites(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipes: &Pipelines,
        grp: &Group,
    ) {
        if !self.compute {
            return;
        }
        if grp.emit {
            self.encode_overwrite(enc, pipes, &pipes.emit_overwrite, grp.head);
        }
        if grp.count > 0 {
            for c in grp.chunks.clone() {
                self.encode_overwrite(enc, pipes, &pipes.shade_overwrite, c);
            }
        }
    }

    /// One unblended draw (the depth of the group's prepass loaded, the colour cleared)
    /// and the pass adding it to the sums.
    fn encode_overwrite(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipes: &Pipelines,
        pipeline: &wgpu::RenderPipeline,
        inst: u32,
    ) {
        {
            let mut rp = self.camera_pass(
                enc,
                "ir camera draw",
                wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            );
            rp.set_pipeline(pipeline);
            rp.draw(0..self.nv, inst..inst + 1);
        }
        let mut cp = enc.begin_compute_pass(&Default::default());
        cp.set_pipeline(&pipes.accumulate);
        cp.set_bind_group(0, &self.accumulate_bg, &[]);
        cp.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
    }

    /// A render pass over the two accumulation targets (`color_load` for both) and the
    /// camera depth buffer, with the camera bindings and the vertices set.
    fn camera_pass<'e>(
        &self,
        enc: &'e mut wgpu::CommandEncoder,
        label: &str,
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
        let t = &self.targets;
        let mut rp = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[color(&t.light_view), color(&t.extra_view)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth_view,
                depth_ops: Some(depth_ops),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        rp.set_bind_group(0, &self.shade_bg, &[]);
        rp.set_vertex_buffer(0, self.vertices.slice(..));
        rp
    }
}
