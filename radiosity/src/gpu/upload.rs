//! What the shaders read, built on the CPU: the VPL records, the uniform block, the scene's
//! vertices and the per-pass camera projections (layouts as in `common.wgsl`).

use super::GpuSettings;
use super::plan::{Atlas, PassVpl};
use crate::gather::GatherSettings;
use crate::scene::Scene;
use crate::vpl::VplSet;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// One VPL as the shaders read it (80 bytes).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct GpuVpl {
    position: [f32; 4],
    normal: [f32; 4],
    tangent: [f32; 4],
    bitangent: [f32; 4],
    /// `w`: the interleaving subset.
    power: [f32; 4],
}

/// The uniform block shared by both shaders (64 bytes, WGSL layout; `common.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Params {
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

impl Params {
    pub(super) fn new(scene: &Scene, s: &GatherSettings, g: &GpuSettings, atlas: &Atlas) -> Self {
        let diag = scene.bounds().diagonal();
        let (atlas_w, atlas_h) = atlas.size();
        Self {
            camera_pos: scene.camera().position.extend(1.0).to_array(),
            atlas_inv: [1.0 / atlas_w as f32, 1.0 / atlas_h as f32],
            face_size: atlas.face as f32,
            atlas_cols: atlas.cols,
            bound: s.clamp.map_or(f32::MAX, |c| c / (diag * diag)),
            shadow_near: diag * 1e-5,
            normal_offset: g.normal_offset,
            depth_bias: g.depth_bias,
            interleave: s.interleave,
            width: s.width as u32,
            pad: [0; 2],
        }
    }
}

/// The VPL records of the pass slices, pass after pass, and the number each pass keeps.
///
/// Without interleaving (`interleave` 1) zero-power VPLs are dropped. With it each record
/// carries its subset (position within the pass slice mod n²) and zero-power VPLs are kept,
/// so that the subsets cycle regularly through a draw's range (the shader strides through
/// it). The buffer is never empty (bindings may not be), so it may hold one unused record.
pub(super) fn gpu_vpls(
    vpls: &VplSet,
    slices: &[Vec<PassVpl>],
    interleave: u32,
) -> (Vec<GpuVpl>, Vec<usize>) {
    let subsets = interleave * interleave;
    let mut out = Vec::with_capacity(slices.iter().map(Vec::len).sum::<usize>().max(1));
    let mut lens = Vec::with_capacity(slices.len());
    for slice in slices {
        let before = out.len();
        for pv in slice {
            let v = &vpls.vpls[pv.index];
            if interleave == 1 && v.power == Vec3::ZERO {
                continue;
            }
            let (t, b) = v.normal.any_orthonormal_pair();
            out.push(GpuVpl {
                position: v.position.extend(1.0).to_array(),
                normal: v.normal.extend(0.0).to_array(),
                tangent: t.extend(0.0).to_array(),
                bitangent: b.extend(0.0).to_array(),
                power: v.power.extend((pv.position % subsets) as f32).to_array(),
            });
        }
        lens.push(out.len() - before);
    }
    if out.is_empty() {
        out.push(bytemuck::Zeroable::zeroed());
    }
    (out, lens)
}

/// Scene triangles, unindexed (flat attributes per triangle): position, normal,
/// reflectance, emission.
pub(super) fn vertices(scene: &Scene) -> Vec<[f32; 12]> {
    let mut verts = Vec::with_capacity(3 * scene.triangle_count());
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
    verts
}

/// The camera's projection for each pass, translated by the pass's sub-pixel offset.
pub(super) fn cameras(scene: &Scene, offsets: &[Vec2], w: u32, h: u32) -> Vec<[[f32; 4]; 4]> {
    let near = scene.bounds().diagonal() * 1e-5;
    offsets
        .iter()
        .map(|o| camera_matrix(scene.camera(), w, h, *o, near).to_cols_array_2d())
        .collect()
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
    use crate::vpl::Vpl;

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

    #[test]
    fn zero_power_vpls_are_dropped_only_without_interleaving() {
        let v = |power: Vec3| Vpl {
            position: Vec3::ONE,
            normal: Vec3::Y,
            incoming: Vec3::ZERO,
            power,
            incident: Vec3::ZERO,
            material: 0,
            path: 0,
            depth: 0,
        };
        let set = VplSet {
            vpls: vec![v(Vec3::ONE), v(Vec3::ZERO), v(Vec3::X)],
            depth_counts: vec![3],
            absorption: 0.5,
        };
        let pv = |index, position| PassVpl { index, position };
        let slices = [vec![pv(0, 0), pv(1, 1)], vec![], vec![pv(2, 5)]];
        let (recs, lens) = gpu_vpls(&set, &slices, 1);
        assert_eq!(lens, [1, 0, 1]);
        assert_eq!(recs.len(), 2);
        let (recs, lens) = gpu_vpls(&set, &slices, 2);
        assert_eq!(lens, [2, 0, 1]);
        // Subsets: positions mod 4.
        let w: Vec<f32> = recs.iter().map(|r| r.power[3]).collect();
        assert_eq!(w, [0.0, 1.0, 1.0]);
        // The tangent frame is orthonormal to the normal.
        let n = Vec3::from_slice(&recs[0].normal[..3]);
        let t = Vec3::from_slice(&recs[0].tangent[..3]);
        let b = Vec3::from_slice(&recs[0].bitangent[..3]);
        assert!(n.dot(t).abs() < 1e-6 && n.dot(b).abs() < 1e-6 && t.dot(b).abs() < 1e-6);
        // Nothing to draw still binds one record.
        let (recs, lens) = gpu_vpls(&set, &[vec![pv(1, 0)]], 1);
        assert_eq!((recs.len(), lens), (1, vec![0]));
    }
}
