// Camera passes of the GPU gather. Per group of VPLs, one render pass over the scene with the
// pass's jittered projection: a depth prepass, then (first group of a pass only) the emission
// the camera sees, then shading draws that each sum a chunk of the group's VPLs, every draw
// blended additively into the Rgba32Float targets. With depth compare `equal` after the
// prepass, every pixel is shaded once per draw, exactly at its front-most surface.
//
// Targets: 0 = (Σ VPL radiance, Σ radiance the clamp removed (channel mean));
//          1 = (Σ emitted radiance seen directly, Σ shadow tests).

// One draw: camera pass, first VPL, VPL count, first VPL of the group (atlas slot 0).
struct Draw {
    camera: u32,
    first: u32,
    count: u32,
    group_first: u32,
}

@group(0) @binding(2) var<storage, read> draws: array<Draw>;
@group(0) @binding(3) var<storage, read> cameras: array<mat4x4<f32>>;
@group(0) @binding(4) var atlas: texture_depth_2d;
@group(0) @binding(5) var atlas_sampler: sampler_comparison;
// Per pixel, with interleaving: 1 where every pass's primary hit lies on one plane (the pixel
// gathers its own subset; the host filters afterwards), 0 at edges (it gathers every subset).
@group(0) @binding(6) var<storage, read> one_plane: array<u32>;

const INV_PI2: f32 = 0.10132118364233778;
const INV_PI: f32 = 0.3183098861837907;
const INV_2PI: f32 = 0.15915494309189535;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) reflectance: vec3<f32>,
    @location(3) emission: vec3<f32>,
    // The glossy lobe: ρs and the Phong exponent (zero: none).
    @location(4) lobe: vec4<f32>,
}

struct VsOut {
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) normal: vec3<f32>,
    @location(2) @interpolate(flat) reflectance: vec3<f32>,
    @location(3) @interpolate(flat) emission: vec3<f32>,
    @location(4) @interpolate(flat) draw: u32,
    @location(5) @interpolate(flat) lobe: vec4<f32>,
}

struct FsOut {
    @location(0) light: vec4<f32>,
    @location(1) extra: vec4<f32>,
}

@vertex
fn vs_camera(in: VertexIn, @builtin(instance_index) inst: u32) -> VsOut {
    var out: VsOut;
    out.clip = cameras[draws[inst].camera] * vec4<f32>(in.position, 1.0);
    out.world = in.position;
    out.normal = in.normal;
    out.reflectance = in.reflectance;
    out.emission = in.emission;
    out.lobe = in.lobe;
    out.draw = inst;
    return out;
}

@fragment
fn fs_prepass(in: VsOut) -> FsOut {
    return FsOut(vec4<f32>(0.0), vec4<f32>(0.0));
}

// Whether the camera sees the front face (the side emission leaves from), as on the CPU.
fn front_face(in: VsOut) -> bool {
    return dot(in.normal, in.world - params.camera_pos.xyz) < 0.0;
}

@fragment
fn fs_emit(in: VsOut) -> FsOut {
    var e = vec3<f32>(0.0);
    if front_face(in) {
        e = in.emission;
    }
    return FsOut(vec4<f32>(0.0), vec4<f32>(e, 0.0));
}

// Atlas rectangle (x, y, width, height in texels) of hemicube face `face` of atlas slot `slot`:
// a 3S × S block per VPL, the front face first, then two columns of two half faces.
fn face_rect(slot: u32, face: u32) -> vec4<f32> {
    let s = params.face_size;
    let bx = f32(slot % params.atlas_cols) * 3.0 * s;
    let by = f32(slot / params.atlas_cols) * s;
    switch face {
        case 0u: {
            return vec4<f32>(bx, by, s, s);
        }
        case 1u: {
            return vec4<f32>(bx + s, by, s, 0.5 * s);
        }
        case 2u: {
            return vec4<f32>(bx + s, by + 0.5 * s, s, 0.5 * s);
        }
        case 3u: {
            return vec4<f32>(bx + 2.0 * s, by, s, 0.5 * s);
        }
        default: {
            return vec4<f32>(bx + 2.0 * s, by + 0.5 * s, s, 0.5 * s);
        }
    }
}

// Fraction of the PCF footprint (2×2, bilinear) around the receiver `x` (unit normal `n`
// towards the VPL, distance `r`) that the VPL in atlas slot `slot` sees. The receiver is moved
// along its normal by `normal_offset` shadow texels (scaled by distance); the hemicube faces
// were rendered with slope-scaled bias, and `depth_bias` absorbs the remaining f32 rounding.
fn visibility(v: Vpl, slot: u32, x: vec3<f32>, n: vec3<f32>, r: f32) -> f32 {
    let texel = 2.0 / params.face_size;
    let xs = x + n * (params.normal_offset * texel * r);
    let d = xs - v.position.xyz;
    let tb = vpl_frame(v.normal.xyz);
    let l = vec3<f32>(dot(d, tb[0]), dot(d, tb[1]), dot(d, v.normal.xyz));
    let at = abs(l.x);
    let ab = abs(l.y);
    var face = 0u;
    var fwd = l.z;
    var ndc = vec2<f32>(0.0);
    if l.z >= max(at, ab) {
        ndc = vec2<f32>(l.x / fwd, l.y / fwd);
    } else if at >= ab {
        if l.x >= 0.0 {
            face = 1u;
            fwd = l.x;
        } else {
            face = 2u;
            fwd = -l.x;
        }
        ndc = vec2<f32>(l.y / fwd, 2.0 * l.z / fwd - 1.0);
    } else {
        if l.y >= 0.0 {
            face = 3u;
            fwd = l.y;
        } else {
            face = 4u;
            fwd = -l.y;
        }
        ndc = vec2<f32>(l.x / fwd, 2.0 * l.z / fwd - 1.0);
    }
    if fwd <= params.shadow_near {
        return 1.0;
    }
    let rect = face_rect(slot, face);
    var p = rect.xy + vec2<f32>((ndc.x + 1.0) * 0.5 * rect.z, (1.0 - ndc.y) * 0.5 * rect.w);
    p = clamp(p, rect.xy + vec2<f32>(0.5), rect.xy + rect.zw - vec2<f32>(0.5));
    let depth = params.shadow_near / fwd * (1.0 + params.depth_bias);
    return textureSampleCompareLevel(atlas, atlas_sampler, p * params.atlas_inv, depth);
}

// The unclamped geometry term (cx/r²)(cy/r²) between the VPL `v` and the receiver at
// `v.position − dv` with unit normal `n`, as on the CPU; 0 where either faces away from the
// other, and for coincident points (infinite or NaN G), which carry no light.
fn geometry_term(v: Vpl, dv: vec3<f32>, n: vec3<f32>) -> f32 {
    let cx = dot(n, dv);
    let cy = -dot(v.normal.xyz, dv);
    if cx <= 0.0 || cy <= 0.0 {
        return 0.0;
    }
    let r2 = dot(dv, dv);
    let g = (cx / r2) * (cy / r2);
    if !(g <= 3.0e38) {
        return 0.0;
    }
    return g;
}

@fragment
fn fs_shade(in: VsOut) -> FsOut {
    let dr = draws[in.draw];
    if dr.count == 0u || (all(in.reflectance == vec3<f32>(0.0)) && in.lobe.x + in.lobe.y + in.lobe.z == 0.0) {
        return FsOut(vec4<f32>(0.0), vec4<f32>(0.0));
    }
    let x = in.world;
    var n = in.normal;
    if !front_face(in) {
        n = -n;
    }
    // Interleaving: a pixel on one plane visits only its subset of the draw's VPLs, every
    // n²-th from the first of its subset, with n² times their power. The loop's trip count
    // is then the same for every pixel of the tile, so neighbouring pixels (one SIMD group on
    // a software rasteriser) stay in step while each gathers a different subset.
    var start = 0u;
    var step = 1u;
    var scale = 1.0;
    let il = params.interleave;
    if il > 1u {
        let px = u32(in.clip.x);
        let py = u32(in.clip.y);
        if one_plane[py * params.width + px] != 0u {
            let subsets = il * il;
            let own = ((py % il) * il + px % il + dr.camera % subsets + params.subset_shift) % subsets;
            let first = u32(vpls[dr.first].power.w);
            start = (own + subsets - first) % subsets;
            step = subsets;
            scale = f32(subsets);
        }
    }
    if params.glossy != 0u {
        return shade_glossy(in, x, n, dr, start, step, scale);
    }
    var acc = vec3<f32>(0.0);
    var removed = vec3<f32>(0.0);
    var tests = 0.0;
    for (var i = start; i < dr.count; i += step) {
        let vi = dr.first + i;
        let v = vpls[vi];
        let dv = v.position.xyz - x;
        let g = geometry_term(v, dv, n);
        if g == 0.0 {
            continue;
        }
        let r2 = dot(dv, dv);
        let gc = min(g, params.bound);
        tests += 1.0;
        let vis = visibility(v, vi - dr.group_first, x, n, sqrt(r2));
        acc += v.power.xyz * (gc * vis);
        removed += v.power.xyz * ((g - gc) * vis);
    }
    let f = in.reflectance * (INV_PI2 * scale);
    let rm = removed * f;
    return FsOut(vec4<f32>(acc * f, (rm.x + rm.y + rm.z) / 3.0), vec4<f32>(0.0, 0.0, 0.0, tests));
}

// The normalised modified-Phong lobe ρs·(e+2)/(2π)·cosᵉα for unit `wi`, `wo` on the side of `n`,
// cos α = 2(n·wi)(n·wo) − wi·wo (as `brdf::phong_lobe` on the CPU).
fn phong(rs: vec3<f32>, e: f32, n: vec3<f32>, wi: vec3<f32>, wo: vec3<f32>) -> vec3<f32> {
    let ci = dot(n, wi);
    let co = dot(n, wo);
    if ci <= 0.0 || co <= 0.0 {
        return vec3<f32>(0.0);
    }
    let ca = min(2.0 * ci * co - dot(wi, wo), 1.0);
    if ca <= 0.0 {
        return vec3<f32>(0.0);
    }
    return rs * ((e + 2.0) * INV_2PI * pow(ca, e));
}

// The general shading loop, for scenes with a glossy lobe: the receiver's BRDF towards the
// camera, ρd/π + its lobe, times each VPL's intensity, power/π + its own lobe evaluated
// towards the receiver ("delayed last BRDF evaluation", as `gather::point::shade_point`).
fn shade_glossy(in: VsOut, x: vec3<f32>, n: vec3<f32>, dr: Draw, start: u32, step: u32, scale: f32) -> FsOut {
    let wo = normalize(params.camera_pos.xyz - x);
    var diffuse = in.reflectance * INV_PI;
    if dot(n, wo) <= 0.0 {
        diffuse = vec3<f32>(0.0);
    }
    var acc = vec3<f32>(0.0);
    var removed = vec3<f32>(0.0);
    var tests = 0.0;
    for (var i = start; i < dr.count; i += step) {
        let vi = dr.first + i;
        let v = vpls[vi];
        let dv = v.position.xyz - x;
        let g = geometry_term(v, dv, n);
        if g == 0.0 {
            continue;
        }
        let r = length(dv);
        let wi = dv / r;
        var intensity = v.power.xyz * INV_PI;
        if v.lobe.x + v.lobe.y + v.lobe.z > 0.0 {
            intensity += phong(v.lobe.xyz, v.lobe.w, v.normal.xyz, v.incoming.xyz, -wi);
        }
        let e = (diffuse + phong(in.lobe.xyz, in.lobe.w, n, wi, wo)) * intensity;
        if all(e == vec3<f32>(0.0)) {
            continue;
        }
        let gc = min(g, params.bound);
        tests += 1.0;
        let vis = visibility(v, vi - dr.group_first, x, n, r);
        acc += e * (gc * vis);
        removed += e * ((g - gc) * vis);
    }
    let rm = removed * scale;
    return FsOut(vec4<f32>(acc * scale, (rm.x + rm.y + rm.z) / 3.0), vec4<f32>(0.0, 0.0, 0.0, tests));
}
