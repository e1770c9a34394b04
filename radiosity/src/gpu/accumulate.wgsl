// The compute fallback of the accumulation, for adapters that cannot blend Rgba32Float
// targets (no FLOAT32_BLENDABLE, e.g. wgpu's GL backend): each shading draw then writes its
// sum unblended into the two targets, and this pass adds them into storage buffers, one
// thread per pixel (no two threads share a pixel, so no atomics are needed).

struct Dims {
    width: u32,
    height: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var light_in: texture_2d<f32>;
@group(0) @binding(1) var extra_in: texture_2d<f32>;
// The light sums of every pixel, then the extra sums (emission, shadow tests).
@group(0) @binding(2) var<storage, read_write> sums: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> dims: Dims;

@compute @workgroup_size(8, 8)
fn cs_accumulate(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= dims.width || id.y >= dims.height {
        return;
    }
    let p = id.y * dims.width + id.x;
    sums[p] += textureLoad(light_in, vec2<i32>(id.xy), 0);
    sums[dims.width * dims.height + p] += textureLoad(extra_in, vec2<i32>(id.xy), 0);
}
