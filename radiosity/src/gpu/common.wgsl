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
    // 1: some surface or VPL has a glossy lobe (the general shading path).
    glossy: u32,
    // The per-render rotation of the interleaving subsets, mod n²: pass k's pixel (x, y)
    // gathers subset ((y mod n)·n + x mod n + k + subset_shift) mod n², as on the CPU.
    subset_shift: u32,
}

// `power.w`: the VPL's interleaving subset (its position within its pass slice, counted over
// the whole walk, modulo n²), as on the CPU. `lobe`: incident flux × the lobe's reflectance ρs
// (zero: no glossy lobe) and, in w, its Phong exponent; `incoming`: where that flux came from.
struct Vpl {
    position: vec4<f32>,
    normal: vec4<f32>,
    lobe: vec4<f32>,
    incoming: vec4<f32>,
    power: vec4<f32>,
}

// The hemicube's tangent and bitangent for the unit normal `n` (Duff et al. 2017, "Building
// an orthonormal basis, revisited"). Both the depth pass and the lookup derive the frame
// here, so they agree to the bit.
fn vpl_frame(n: vec3<f32>) -> array<vec3<f32>, 2> {
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    return array<vec3<f32>, 2>(
        vec3<f32>(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        vec3<f32>(b, s + n.y * n.y * a, -n.y),
    );
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> vpls: array<Vpl>;
