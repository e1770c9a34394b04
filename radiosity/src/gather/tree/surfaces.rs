//! A tree gather's pixel shaded once per surface it covers ([`super::TreeShading::Surfaces`]).
//!
//! With one cut per pass, a tree gather's cost is `M` cuts per pixel, yet at few passes its
//! error is the camera's, not the cut's: a pixel's `M` rays resolve its edges coarsely, while
//! inside a surface they add little, because the radiance varies smoothly across a pixel.
//! Multisample anti-aliasing answers the same trade in rasterisers: coverage is sampled
//! finely, shading once per primitive and pixel. Here all `M` camera rays are traced (they are
//! cheap next to a cut); those landing on the same plane of the same material form a group,
//! and each group takes one cut, over one tree of every VPL, at the centroid of its hits,
//! weighted by its share `m_g/M` of the rays:
//!
//! `L(pixel) ≈ Σ_g (m_g/M) · Σ_v c_v(x̄_g)`.
//!
//! Inside a surface this is the midpoint rule over the pixel's footprint, exact for linear
//! radiance and second order in the pixel size; at an edge each side is weighted by its
//! coverage, as with `M` cuts. Where the eye does not see the centroid (hits around an
//! occluder standing on the plane) the group is shaded at its first hit instead. A pixel on one plane costs one cut whatever `M`, so the passes
//! can be as many as the brute-force default's. The trade: the image is no longer the
//! brute-force gather's sum pass by pass (it sums all VPLs at one point per group, not each
//! pass slice at its own ray), and a shadow edge inside one plane is shaded at one point,
//! not `M`. A mesh whose triangles are all at angles (a tessellated sphere) forms a group per
//! ray and costs what one cut per pass costs.
//!
//! A stochastic cut takes its samples per ray, `m_g` times `--max-cut` for the group, in one
//! cut (unbiased for the group's sum as any stochastic cut is); a lightcut's size follows its
//! error threshold alone.
//!
//! Emission is summed over every ray. The Kollig–Keller compensation starts from every ray's
//! own hit, weighted `1/M`, with the radiance at its hits cut from the same tree: it costs a
//! cut only where the clamp acts, which, with the tree gatherers' weak clamp, is rare.

use super::shading::{CutTally, Shading, TreeMethod, receiver};
use crate::gather::accumulation::RowStats;
use crate::hash::hash3;
use crate::lighttree::CutScratch;
use crate::scene::brdf::Brdf;
use crate::scene::geometry::Ray;
use crate::scene::{Scene, SurfaceHit};
use glam::{DVec3, Vec3};

/// Largest `1 − cos` between the normals of two hits of one group (about 0.8°): the walls of
/// a measured model are not exactly planar, and the two triangles of one of its quads should
/// still share a cut.
const NORMAL_TOLERANCE: f32 = 1e-4;

/// Largest distance of a hit from a group's plane, in units of the scene's diagonal.
const PLANE_TOLERANCE: f32 = 1e-5;

/// The camera rays of one pixel that share a cut.
#[derive(Clone, Copy, Debug)]
pub(super) struct Group {
    first: SurfaceHit,
    /// `ω_o` of the first ray (the centroid's is towards the eye, which every ray leaves).
    wo: Vec3,
    brdf: Brdf,
    position_sum: DVec3,
    rays: u32,
}

impl Group {
    /// Whether `hit` lies on this group's plane and material, within `tolerance` of its plane.
    fn holds(&self, hit: &SurfaceHit, tolerance: f32) -> bool {
        let f = &self.first;
        hit.material == f.material
            && hit.front_face == f.front_face
            && hit.normal.dot(f.normal) >= 1.0 - NORMAL_TOLERANCE
            && f.normal.dot(hit.position - f.position).abs() <= tolerance
    }
}

/// Where group `g` is shaded: the centroid of its hits if the eye sees the group's plane
/// there, else its first hit. The hits of one plane can surround an occluder standing on it
/// (the floor on two sides of a block's corner), and their centroid then lies beneath it,
/// where every shadow ray would be blocked.
fn shading_point(scene: &Scene, eye: Vec3, g: &Group, tolerance: f32) -> Vec3 {
    if g.rays == 1 {
        return g.first.position;
    }
    let centroid = (g.position_sum / f64::from(g.rays)).as_vec3();
    match scene.intersect(&Ray::new(eye, centroid - eye), f32::INFINITY) {
        Some(h) if g.holds(&h, tolerance) => centroid,
        _ => g.first.position,
    }
}

/// One pixel's VPL and emitted radiance sums (each weighted as over `M` passes) and its
/// coverage-weighted mean cut size; adds its statistics to `st` and its cuts to `tally`.
/// `groups` is the caller's scratch.
pub(super) fn pixel(
    ctx: &Shading,
    (row, col): (usize, usize),
    groups: &mut Vec<Group>,
    scratch: &mut CutScratch,
    st: &mut RowStats,
    tally: &mut CutTally,
) -> (DVec3, DVec3, f32) {
    let scene = ctx.scene;
    let (m, pt) = (ctx.passes.max(1), &ctx.trees[0]);
    let weight = 1.0 / m as f64;
    let tolerance = PLANE_TOLERANCE * ctx.diagonal;
    let pixel = (row * ctx.width + col) as u64;
    let shift = ctx.jitter.shift(pixel);
    let (mut vacc, mut eacc) = (DVec3::ZERO, DVec3::ZERO);
    groups.clear();
    for k in 0..m {
        let Some((hit, wo, brdf)) = ctx.camera_hit((row, col), pixel, shift, k, &mut eacc) else {
            continue;
        };
        let key = hash3(ctx.seed, pixel, k as u64);
        let comp = ctx.compensation(pt, (&hit, wo, brdf), 1, key, [pixel, k as u64], scratch, st);
        vacc += comp.as_dvec3() * weight;
        match groups.iter_mut().find(|g| g.holds(&hit, tolerance)) {
            Some(g) => {
                g.position_sum += hit.position.as_dvec3();
                g.rays += 1;
            }
            None => groups.push(Group {
                first: hit,
                wo,
                brdf,
                position_sum: hit.position.as_dvec3(),
                rays: 1,
            }),
        }
    }
    let mut size = 0.0f64;
    if pt.lights.is_empty() {
        return (vacc, eacc, 0.0);
    }
    for (gi, g) in groups.iter().enumerate() {
        let share = f64::from(g.rays) * weight;
        // The centroid of hits on one plane lies on it: a receiver with the group's normal.
        let mut hit = g.first;
        let eye = ctx.frame.origin();
        hit.position = shading_point(scene, eye, g, tolerance);
        let wo = (eye - hit.position).normalize_or(g.wo);
        let key = hash3(ctx.seed, pixel, 0x5346_0000 + gi as u64);
        // A stochastic cut keeps its samples per ray: one cut of `m_g` times the samples,
        // spread over more clusters than `m_g` cuts of them would be.
        let method = match ctx.method {
            TreeMethod::Stochastic { samples } => TreeMethod::Stochastic {
                samples: samples.saturating_mul(g.rays as usize),
            },
            lightcut => lightcut,
        };
        let r = ctx.cut_with(method, pt, &receiver(&hit, wo, g.brdf), scratch, key);
        tally.add(&r, st, share);
        size += share * f64::from(r.stats.cut_size);
        vacc += r.estimate.value.as_dvec3() * share;
    }
    (vacc, eacc, size as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneBuilder;
    use crate::scene::brdf::Brdf;
    use crate::scene::camera::Camera;
    use crate::scene::material::Material;

    /// A floor with a unit block standing on it at the origin, and a luminaire above.
    fn floor_and_block() -> Scene {
        let mut b = SceneBuilder::new();
        let grey = b.material(Material::diffuse("grey", Vec3::splat(0.5)));
        let light = b.material(Material::emissive("light", Vec3::ZERO, Vec3::ONE));
        let p = Vec3::new;
        b.quad(
            "floor",
            [
                p(-4., 0., -4.),
                p(-4., 0., 4.),
                p(4., 0., 4.),
                p(4., 0., -4.),
            ],
            grey,
        );
        let (lo, hi) = (0.0, 1.0);
        let faces = [
            [p(lo, hi, lo), p(lo, hi, hi), p(hi, hi, hi), p(hi, hi, lo)],
            [p(lo, lo, lo), p(lo, hi, lo), p(hi, hi, lo), p(hi, lo, lo)],
            [p(lo, lo, hi), p(hi, lo, hi), p(hi, hi, hi), p(lo, hi, hi)],
            [p(lo, lo, lo), p(lo, lo, hi), p(lo, hi, hi), p(lo, hi, lo)],
            [p(hi, lo, lo), p(hi, hi, lo), p(hi, hi, hi), p(hi, lo, hi)],
        ];
        for (i, f) in faces.into_iter().enumerate() {
            b.quad(format!("block{i}"), f, grey);
        }
        b.quad(
            "light",
            [
                p(-1., 6., -1.),
                p(1., 6., -1.),
                p(1., 6., 1.),
                p(-1., 6., 1.),
            ],
            light,
        );
        b.camera(Camera::new(p(-3., 5., -2.), p(3., -5., 2.), Vec3::Y, 60.0).unwrap());
        b.build().unwrap()
    }

    /// A group of floor hits at `xz`, each found by a ray straight down.
    fn floor_group(scene: &Scene, xz: &[(f32, f32)]) -> Group {
        let hits: Vec<SurfaceHit> = xz
            .iter()
            .map(|&(x, z)| {
                let down = Ray::new(Vec3::new(x, 3.0, z), -Vec3::Y);
                let h = scene.intersect(&down, f32::INFINITY).unwrap();
                assert!(h.position.y.abs() < 1e-5, "({x}, {z}) is not on the floor");
                h
            })
            .collect();
        Group {
            first: hits[0],
            wo: Vec3::Y,
            brdf: Brdf::lambertian(Vec3::splat(0.5)),
            position_sum: hits.iter().map(|h| h.position.as_dvec3()).sum(),
            rays: hits.len() as u32,
        }
    }

    #[test]
    fn a_centroid_beneath_an_occluder_falls_back_to_a_hit() {
        let scene = floor_and_block();
        let eye = Vec3::new(-3.0, 5.0, -2.0);
        let tol = PLANE_TOLERANCE * scene.bounds().diagonal();
        // Floor on two sides of the block's corner: the centroid (0.3, 0, 0.3) is under it.
        let around = floor_group(&scene, &[(-0.3, 0.9), (0.9, -0.3)]);
        assert!(around.holds(&around.first, tol));
        assert_eq!(
            shading_point(&scene, eye, &around, tol),
            around.first.position
        );
        // Floor in the open: the centroid is seen, and shaded.
        let open = floor_group(&scene, &[(-1.0, -1.5), (-1.5, -1.0)]);
        let c = shading_point(&scene, eye, &open, tol);
        assert!((c - Vec3::new(-1.25, 0.0, -1.25)).length() < 1e-5, "{c}");
    }
}
