// Depth pass of the GPU gather: one hemicube per VPL, rendered into a tile of the shadow atlas.
//
// A VPL lights only the hemisphere around its normal, so five faces suffice: the full front
// face (along the normal) and the upper halves of the four side faces. Draw `instance_index`
// = 5·vpl + face; the host sets the viewport to that face's rectangle of the atlas. Depth is
// reversed (near/forward, 1 at the near plane, 0 at infinity): f32 then resolves relative
// distances evenly from the VPL out to the far wall.


// Clip position of local point `l` (tangent, bitangent, normal coordinates relative to the VPL)
// on hemicube face `face`: 0 front (+n), 1 +t, 2 −t, 3 +b, 4 −b. Side faces keep only the half
// above the VPL's horizon, so their normalised y = 2·(n-component / forward) − 1.
fn face_clip(l: vec3<f32>, face: u32, near: f32) -> vec4<f32> {
    switch face {
        case 0u: {
            return vec4<f32>(l.x, l.y, near, l.z);
        }
        case 1u: {
            return vec4<f32>(l.y, 2.0 * l.z - l.x, near, l.x);
        }
        case 2u: {
            return vec4<f32>(l.y, 2.0 * l.z + l.x, near, -l.x);
        }
        case 3u: {
            return vec4<f32>(l.x, 2.0 * l.z - l.y, near, l.y);
        }
        default: {
            return vec4<f32>(l.x, 2.0 * l.z + l.y, near, -l.y);
        }
    }
}

@vertex
fn vs_shadow(@location(0) pos: vec3<f32>, @builtin(instance_index) inst: u32) -> @builtin(position) vec4<f32> {
    let v = vpls[inst / 5u];
    let d = pos - v.position.xyz;
    let tb = vpl_frame(v.normal.xyz);
    let l = vec3<f32>(dot(d, tb[0]), dot(d, tb[1]), dot(d, v.normal.xyz));
    return face_clip(l, inst % 5u, params.shadow_near);
}
