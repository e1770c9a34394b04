//! Shader modules, bind-group layouts and pipelines of the GPU gather, built once per device
//! (the hemicube pipeline once per slope bias).

use super::{
    ACC_FORMAT, ACCUMULATE_SHADER, DEPTH_FORMAT, SHADE_SHADER, SHADOW_SHADER, VERTEX_BYTES,
};

/// The compiled state of the GPU gather.
pub(super) struct Pipelines {
    /// Bindings of the hemicube pass: params (0), VPLs (1).
    pub(super) shadow_layout: wgpu::BindGroupLayout,
    /// Bindings of the camera passes: params (0), VPLs (1), draws (2), cameras (3), atlas (4),
    /// comparison sampler (5), one-plane pixels (6).
    pub(super) shade_layout: wgpu::BindGroupLayout,
    shadow_module: wgpu::ShaderModule,
    shadow_pipeline_layout: wgpu::PipelineLayout,
    /// Hemicube pipeline and the slope bias (bits) it was built with.
    shadow_pipeline: Option<(u32, wgpu::RenderPipeline)>,
    /// Camera depth prepass (writes no colour).
    pub(super) prepass: wgpu::RenderPipeline,
    /// Blended emission and shading draws.
    pub(super) emit: wgpu::RenderPipeline,
    pub(super) shade: wgpu::RenderPipeline,
    /// The compute fallback: unblended emission and shading draws and the adding pass
    /// (bindings: the two targets (0, 1), the sums (2), the image size (3)).
    pub(super) emit_overwrite: wgpu::RenderPipeline,
    pub(super) shade_overwrite: wgpu::RenderPipeline,
    pub(super) accumulate_layout: wgpu::BindGroupLayout,
    pub(super) accumulate: wgpu::ComputePipeline,
    /// Bilinear depth comparison (2×2 PCF).
    pub(super) sampler: wgpu::Sampler,
}

/// A buffer binding of the vertex and fragment stages.
fn buffer_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A read-only storage buffer of the vertex and fragment stages.
fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    buffer_entry(
        binding,
        wgpu::BufferBindingType::Storage { read_only: true },
    )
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

/// Layouts of the hemicube and the camera passes.
fn render_layouts(device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::BindGroupLayout) {
    let uniform = buffer_entry(0, wgpu::BufferBindingType::Uniform);
    let shadow = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("ir shadow"),
        entries: &[uniform, storage_entry(1)],
    });
    let shade = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("ir shade"),
        entries: &[
            uniform,
            storage_entry(1),
            storage_entry(2),
            storage_entry(3),
            storage_entry(6),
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
    (shadow, shade)
}

/// A pipeline layout of one bind group.
fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    group: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(group)],
        immediate_size: 0,
    })
}

fn shader_module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// What distinguishes the camera pipelines: fragment entry point, colour writes per
/// target, depth write and test, additive blending.
struct CameraPipeline<'a> {
    label: &'a str,
    entry: &'a str,
    masks: [wgpu::ColorWrites; 2],
    depth_write: bool,
    compare: wgpu::CompareFunction,
    blend: bool,
}

const ADDITIVE: wgpu::BlendState = wgpu::BlendState {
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

/// A camera pipeline of `shade.wgsl` over the two accumulation targets.
fn camera_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    p: &CameraPipeline,
) -> wgpu::RenderPipeline {
    let attributes = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3, 4 => Float32x4
    ];
    // Without FLOAT32_BLENDABLE a blended Rgba32Float target is invalid: the prepass, which
    // writes no colour, is then built unblended too.
    let target = |mask: wgpu::ColorWrites| {
        Some(wgpu::ColorTargetState {
            format: ACC_FORMAT,
            blend: p.blend.then_some(ADDITIVE),
            write_mask: mask,
        })
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(p.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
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
            depth_write_enabled: Some(p.depth_write),
            depth_compare: Some(p.compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(p.entry),
            compilation_options: Default::default(),
            targets: &[target(p.masks[0]), target(p.masks[1])],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The compute fallback's layout and adding pipeline (`accumulate.wgsl`).
fn accumulate_pipeline(device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::ComputePipeline) {
    let compute_buffer = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("ir accumulate"),
        entries: &[
            texture_entry(0),
            texture_entry(1),
            compute_buffer(2, wgpu::BufferBindingType::Storage { read_only: false }),
            compute_buffer(3, wgpu::BufferBindingType::Uniform),
        ],
    });
    let module = shader_module(device, "accumulate.wgsl", ACCUMULATE_SHADER);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("ir accumulate"),
        layout: Some(&pipeline_layout(device, "ir accumulate", &layout)),
        module: &module,
        entry_point: Some("cs_accumulate"),
        compilation_options: Default::default(),
        cache: None,
    });
    (layout, pipeline)
}

impl Pipelines {
    /// Compiles the shaders and builds the pipelines; `blendable`: whether the adapter can
    /// blend `Rgba32Float` targets (else the blended pipelines are built unblended and never
    /// used).
    pub(super) fn new(device: &wgpu::Device, blendable: bool) -> Self {
        let (shadow_layout, shade_layout) = render_layouts(device);
        let shadow_module = shader_module(device, "shadow.wgsl", SHADOW_SHADER);
        let shade_module = shader_module(device, "shade.wgsl", SHADE_SHADER);
        let shadow_pipeline_layout = pipeline_layout(device, "ir shadow", &shadow_layout);
        let shade_pipeline_layout = pipeline_layout(device, "ir shade", &shade_layout);
        let camera = |label, entry, masks, depth_write, compare, blend| {
            let p = CameraPipeline {
                label,
                entry,
                masks,
                depth_write,
                compare,
                blend,
            };
            camera_pipeline(device, &shade_pipeline_layout, &shade_module, &p)
        };
        let none = wgpu::ColorWrites::empty();
        let emit_masks = [none, wgpu::ColorWrites::COLOR];
        let shade_masks = [wgpu::ColorWrites::ALL, wgpu::ColorWrites::ALPHA];
        let (greater, equal) = (wgpu::CompareFunction::Greater, wgpu::CompareFunction::Equal);
        let prepass = camera(
            "ir prepass",
            "fs_prepass",
            [none, none],
            true,
            greater,
            blendable,
        );
        let emit = camera(
            "ir emission",
            "fs_emit",
            emit_masks,
            false,
            equal,
            blendable,
        );
        let shade = camera("ir shade", "fs_shade", shade_masks, false, equal, blendable);
        let emit_overwrite = camera(
            "ir emission (unblended)",
            "fs_emit",
            emit_masks,
            false,
            equal,
            false,
        );
        let shade_overwrite = camera(
            "ir shade (unblended)",
            "fs_shade",
            shade_masks,
            false,
            equal,
            false,
        );
        let (accumulate_layout, accumulate) = accumulate_pipeline(device);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("ir shadow compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::GreaterEqual),
            ..Default::default()
        });
        Self {
            shadow_layout,
            shade_layout,
            shadow_module,
            shadow_pipeline_layout,
            shadow_pipeline: None,
            prepass,
            emit,
            shade,
            emit_overwrite,
            shade_overwrite,
            accumulate_layout,
            accumulate,
            sampler,
        }
    }

    /// The hemicube depth pipeline for a slope bias (rebuilt only when the bias changes).
    pub(super) fn shadow(
        &mut self,
        device: &wgpu::Device,
        slope_bias: f32,
    ) -> wgpu::RenderPipeline {
        if let Some((bits, p)) = &self.shadow_pipeline
            && *bits == slope_bias.to_bits()
        {
            return p.clone();
        }
        let p = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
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
}
