//! What the shaders read, built on the CPU: the VPL records, the uniform block, the scene's
//! vertices and the per-pass camera projections (layouts as in `common.wgsl`).

use super::GpuSettings;
use super::plan::{Atlas, PassVpl};
use crate::gather::{GatherSettings, subset_shift};
use crate::scene::Scene;
use crate::scene::brdf::Specular;
use crate::vpl::VplSet;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// One VPL as the shaders read it (80 bytes). The hemicube's tangent frame is not stored:
/// both shaders derive it from the normal with one function (`vpl_frame` in `common.wgsl`),
/// which leaves room for the glossy lobe at the same size.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct GpuVpl {
    position: [f32; 4],
    normal: [f32; 4],
    /// The delayed glossy lobe: `incident · ρs` of the VPL's material (zero: none) and, in
    /// `w`, its Phong exponent.
    lobe: [f32; 4],
    /// The direction the VPL's light arrived from (for the lobe).
    incoming: [f32; 4],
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
    /// 1 if some surface or VPL has a glossy lobe (the shader's general path), else 0.
    glossy: u32,
    /// The per-render rotation of the interleaving subsets, mod n² (as on the CPU).
    subset_shift: u32,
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
            glossy: u32::from(scene.has_glossy()),
            subset_shift: subset_shift(s.seed) % (s.interleave * s.interleave),
        }
    }
}

/// The VPL records of the pass slices, pass after pass, and the number each pass keeps.
///
/// Without interleaving (`interleave` 1) VPLs that carry no light (zero power and no glossy
/// lobe) are dropped. With it each record
/// carries its subset (position within the pass slice mod n²) and zero-power VPLs are kept,
/// so that the subsets cycle regularly through a draw's range (the shader strides through
/// it). The buffer is never empty (bindings may not be), so it may hold one unused record.
pub(super) fn gpu_vpls(
    scene: &Scene,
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
            let lobe = lobe(scene, v);
            if interleave == 1 && v.power == Vec3::ZERO && lobe == Vec4::ZERO {
                continue;
            }
            out.push(GpuVpl {
                position: v.position.extend(1.0).to_array(),
                normal: v.normal.extend(0.0).to_array(),
                lobe: lobe.to_array(),
                incoming: v.incoming.extend(0.0).to_array(),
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

/// The glossy lobe a VPL carries to the gather: `incident · ρs` and the exponent of its
/// material's lobe, or zero (a diffuse surface, a luminaire, no incident flux).
fn lobe(scene: &Scene, v: &crate::vpl::Vpl) -> Vec4 {
    v.delayed_lobe(scene)
        .map_or(Vec4::ZERO, |(reflectance, exponent)| {
            (v.incident * reflectance).extend(exponent)
        })
}

/// Scene triangles, unindexed (flat attributes per triangle): position, normal,
/// reflectance, emission, and the glossy lobe (`ρs`, exponent; zero for none).
pub(super) fn vertices(scene: &Scene) -> Vec<[f32; 16]> {
    let mut verts = Vec::with_capacity(3 * scene.triangle_count());
    for i in 0..scene.triangle_count() {
        let n = scene.triangle_normal(i);
        let mat = scene.material(scene.triangle_material(i));
        let lobe = match mat.specular {
            Specular::Glossy {
                reflectance,
                exponent,
            } => reflectance.extend(exponent),
            _ => Vec4::ZERO,
        };
        for p in scene.triangle(i) {
            let mut v = [0.0; 16];
            v[0..3].copy_from_slice(&p.to_array());
            v[3..6].copy_from_slice(&n.to_array());
            v[6..9].copy_from_slice(&mat.reflectance.to_array());
            v[9..12].copy_from_slice(&mat.emission.to_array());
            v[12..16].copy_from_slice(&lobe.to_array());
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
        let scene = crate::cornell_box().unwrap();
        let (recs, lens) = gpu_vpls(&scene, &set, &slices, 1);
        assert_eq!(lens, [1, 0, 1]);
        assert_eq!(recs.len(), 2);
        let (recs, lens) = gpu_vpls(&scene, &set, &slices, 2);
        assert_eq!(lens, [2, 0, 1]);
        // Subsets: positions mod 4.
        let w: Vec<f32> = recs.iter().map(|r| r.power[3]).collect();
        assert_eq!(w, [0.0, 1.0, 1.0]);
        // Nothing to draw still binds one record.
        let (recs, lens) = gpu_vpls(&scene, &set, &[vec![pv(1, 0)]], 1);
        assert_eq!((recs.len(), lens), (1, vec![0]));
    }

    #[test]
    fn a_glossy_vpl_of_no_diffuse_power_is_kept_with_its_lobe() {
        let scene = crate::scene::cornell::cornell_variant("cornell-glossy").unwrap();
        let (glossy, (reflectance, exponent)) = scene
            .materials()
            .iter()
            .enumerate()
            .find_map(|(i, m)| match m.specular {
                Specular::Glossy {
                    reflectance,
                    exponent,
                } => Some((i as u32, (reflectance, exponent))),
                _ => None,
            })
            .unwrap();
        let v = |material, incident: Vec3| Vpl {
            position: Vec3::ONE,
            normal: Vec3::Y,
            incoming: Vec3::X,
            power: Vec3::ZERO,
            incident,
            material,
            path: 0,
            depth: 1,
        };
        let set = VplSet {
            // On the glossy material with incident flux; the same flux on a diffuse one
            // carries nothing.
            vpls: vec![v(glossy, Vec3::splat(2.0)), v(0, Vec3::splat(2.0))],
            depth_counts: vec![1, 2],
            absorption: 0.5,
        };
        let pv = |index, position| PassVpl { index, position };
        let (recs, lens) = gpu_vpls(&scene, &set, &[vec![pv(0, 0), pv(1, 1)]], 1);
        assert_eq!(lens, [1]);
        assert_eq!(
            recs[0].lobe,
            (2.0 * reflectance).extend(exponent).to_array()
        );
        assert_eq!(recs[0].incoming, [1.0, 0.0, 0.0, 0.0]);
    }
}
