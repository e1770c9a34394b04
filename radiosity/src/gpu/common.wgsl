// Declarations shared by shadow.wgsl and shade.wgsl (prepended to each by the host, so the
// uniform block and the VPL record have one definition; they mirror `Params` and `GpuVpl`).

struct Params {
    camera_pos: vec4<f32>,
    atlas_inv: vec2<f32>,
    face_size: f32,
    atlas_cols: u32,
    bound: f32,
    shadow_near: f32,
    normal_offset: f32,
    depth_bias: f32,
    // Interleaved sampling: tile side n (1: off) and the image width.
    interleave: u32,
    width: u32,
    pad0: u32,
    pad1: u32,
}

// `power.w`: the VPL's interleaving subset (its position within its pass slice, counted over
// the whole walk, modulo n²), as on the CPU.
struct Vpl {
    position: vec4<f32>,
    normal: vec4<f32>,
    tangent: vec4<f32>,
    bitangent: vec4<f32>,
    power: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> vpls: array<Vpl>;
