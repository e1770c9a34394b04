//! The shadow-ray structure: only the triangles that can block a segment between two
//! surface points, with convex parts bounded by their own face planes.
//!
//! Two observations make shadow rays in closed rooms cheap:
//!
//! 1. **Enclosures never occlude.** A segment whose endpoints lie in one closed half-space of
//!    a plane meets the plane only at an endpoint, or by lying in it. Every surface point is a
//!    convex combination of vertices, so a triangle whose plane has every scene vertex on one
//!    side (a wall, floor or ceiling of a convex room) never blocks a shadow ray between
//!    surface points. In the Cornell box that leaves the two blocks.
//! 2. **Convex parts are bounded by their planes.** The remaining triangles are grouped into
//!    connected parts (shared vertex positions). A part whose vertices all lie on one side of
//!    each of its triangles' planes is convex; the intersection of those half-spaces (and of
//!    its box) contains it, and is far tighter than the box of a rotated block. A segment is
//!    clipped against the planes first (Cyrus–Beck); only one that survives is tested against
//!    the part's triangles.
//!
//! Non-convex parts, and every part when there are many, go into one ordinary BVH. Every
//! shortcut is conservative: planes are widened by a bound on their rounding error, so the
//! answers are those of the full BVH except within that error of a surface.

use crate::scene::geometry::Ray;
use crate::trace::bvh::Bvh;
use glam::{DVec3, Vec3, Vec3A};
use std::collections::HashMap;

/// Most vertex-plane tests spent finding the triangles that cannot occlude; past it, the rest
/// are kept (always correct, only slower), so a huge mesh costs no build time.
const ENCLOSURE_TEST_BUDGET: u64 = 1 << 26;
/// Most convex parts tested one by one; with more, a BVH over everything is faster.
const MAX_HULLS: usize = 16;
/// Most planes per part (a part with more is put into the BVH).
const MAX_PLANES: usize = 24;

/// A convex part: bounding planes `n·x ≤ h` and a BVH over its triangles.
#[derive(Clone, Debug)]
struct Hull {
    normals: Vec<Vec3A>,
    offsets: Vec<f32>,
    tris: Bvh,
}

impl Hull {
    /// Whether the segment `o + t·d`, `t ∈ [0, 1]`, can meet the hull.
    #[inline]
    fn meets(&self, o: Vec3A, d: Vec3A) -> bool {
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for (n, &h) in self.normals.iter().zip(&self.offsets) {
            let s0 = n.dot(o) - h; // > 0: the origin is outside this plane
            let sd = n.dot(d);
            if sd > 0.0 {
                // Leaving the half-space at t = −s0/sd.
                t1 = t1.min(-s0 / sd);
            } else if sd < 0.0 {
                t0 = t0.max(-s0 / sd);
            } else if s0 > 0.0 {
                return false; // parallel and outside
            }
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

/// The triangles shadow rays must test, organised for segment queries.
#[derive(Clone, Debug)]
pub(crate) struct Occluders {
    hulls: Vec<Hull>,
    rest: Bvh,
    count: usize,
}

impl Occluders {
    /// Builds the structure for the scene triangles `tris`; `scale` is the largest coordinate
    /// magnitude (it sets the rounding tolerance).
    pub(crate) fn build(tris: &[[Vec3; 3]], scale: f32) -> Self {
        let tol = 8.0 * f64::from(f32::EPSILON) * f64::from(scale);
        let keep = potential_occluders(tris, tol);
        let parts = connected_parts(tris, &keep);
        let mut hulls = Vec::new();
        let mut rest = Vec::new();
        for part in &parts {
            match (parts.len() <= MAX_HULLS).then(|| hull_of(tris, part, tol)) {
                Some(Some(h)) => hulls.push(h),
                _ => rest.extend(part.iter().map(|&i| tris[i])),
            }
        }
        Self {
            hulls,
            rest: Bvh::build(&rest),
            count: keep.len(),
        }
    }

    /// Number of triangles that shadow rays test.
    pub(crate) fn len(&self) -> usize {
        self.count
    }

    /// Whether anything blocks the segment from `origin` to `end` (both on, or within the ray
    /// epsilon of, the scene's surfaces).
    #[inline]
    pub(crate) fn segment_occluded(&self, origin: Vec3, end: Vec3) -> bool {
        let ray = Ray::new(origin, end - origin);
        let (o, d) = (Vec3A::from(origin), Vec3A::from(ray.dir));
        for h in &self.hulls {
            if h.meets(o, d) && h.tris.occluded(&ray, 1.0) {
                return true;
            }
        }
        !self.rest.is_empty() && self.rest.occluded(&ray, 1.0)
    }
}

/// Indices of the triangles that can block a segment between two points of the scene (see
/// the module documentation): those with scene vertices strictly on both sides of their plane.
fn potential_occluders(tris: &[[Vec3; 3]], tol: f64) -> Vec<usize> {
    let verts: Vec<DVec3> = tris.iter().flatten().map(|v| v.as_dvec3()).collect();
    let n = verts.len();
    // Visit vertices in a scattered order (a stride coprime to n): neighbouring vertices
    // usually share a side, and an occluder is recognised as soon as both sides are seen.
    let stride = (n / 2..n + n / 2)
        .map(|s| s % n.max(1))
        .find(|&s| s > 0 && gcd(s, n) == 1)
        .unwrap_or(1);
    let mut budget = ENCLOSURE_TEST_BUDGET;
    let mut out = Vec::new();
    for (i, t) in tris.iter().enumerate() {
        let p0 = t[0].as_dvec3();
        let normal = (t[1].as_dvec3() - p0)
            .cross(t[2].as_dvec3() - p0)
            .normalize_or_zero();
        let (mut pos, mut neg) = (false, false);
        let mut j = 0usize;
        let tests = (n as u64).min(budget);
        for _ in 0..tests {
            let d = normal.dot(verts[j] - p0);
            pos |= d > tol;
            neg |= d < -tol;
            if pos && neg {
                break;
            }
            j = (j + stride) % n;
        }
        budget = budget.saturating_sub(tests);
        // Out of budget before every vertex was seen: keep it (conservative).
        if (pos && neg) || tests < n as u64 || normal == DVec3::ZERO {
            out.push(i);
        }
    }
    out
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Groups the triangles `keep` into parts connected through bitwise-equal vertex positions.
fn connected_parts(tris: &[[Vec3; 3]], keep: &[usize]) -> Vec<Vec<usize>> {
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut parent: Vec<usize> = (0..keep.len()).collect();
    let mut owner: HashMap<[u32; 3], usize> = HashMap::new();
    for (k, &i) in keep.iter().enumerate() {
        for v in &tris[i] {
            let key = v.to_array().map(f32::to_bits);
            let other = *owner.entry(key).or_insert(k);
            let (a, b) = (find(&mut parent, k), find(&mut parent, other));
            parent[a] = b;
        }
    }
    let mut by_root: HashMap<usize, Vec<usize>> = HashMap::new();
    for (k, &i) in keep.iter().enumerate() {
        let r = find(&mut parent, k);
        by_root.entry(r).or_default().push(i);
    }
    let mut parts: Vec<Vec<usize>> = by_root.into_values().collect();
    parts.sort_unstable(); // deterministic order (each part's indices are ascending)
    parts
}

/// The bounding planes of a part if it is convex: each triangle's plane, oriented to have the
/// part on its inner side, and the part's box; deduplicated, widened by `tol`.
fn hull_of(tris: &[[Vec3; 3]], part: &[usize], tol: f64) -> Option<Hull> {
    let verts: Vec<DVec3> = part
        .iter()
        .flat_map(|&i| tris[i].iter().map(|v| v.as_dvec3()))
        .collect();
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    let add = |n: DVec3, h: f64, planes: &mut Vec<(DVec3, f64)>| {
        let dup = planes
            .iter()
            .any(|(m, g)| m.dot(n) > 1.0 - 1e-12 && (g - h).abs() <= tol);
        if !dup {
            planes.push((n, h));
        }
    };
    for &i in part {
        let t = &tris[i];
        let p0 = t[0].as_dvec3();
        let n = (t[1].as_dvec3() - p0)
            .cross(t[2].as_dvec3() - p0)
            .normalize_or_zero();
        if n == DVec3::ZERO {
            return None;
        }
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for v in &verts {
            let d = n.dot(*v - p0);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if lo < -tol && hi > tol {
            return None; // vertices on both sides: not convex
        }
        // Orient the normal outwards: the part lies on the side n·(x − p0) ≤ 0.
        let n = if hi > tol { -n } else { n };
        add(n, n.dot(p0), &mut planes);
    }
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for v in &verts {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        add(axis, axis.dot(hi), &mut planes);
        add(-axis, -axis.dot(lo), &mut planes);
    }
    if planes.len() > MAX_PLANES {
        return None;
    }
    // Widen each plane by its rounding bound (f32 dot products of coordinates up to `scale`),
    // so the clip never rejects a segment the triangles would stop.
    let widen = 4.0 * tol;
    let tri_list: Vec<[Vec3; 3]> = part.iter().map(|&i| tris[i]).collect();
    Some(Hull {
        normals: planes
            .iter()
            .map(|(n, _)| Vec3A::from(n.as_vec3()))
            .collect(),
        offsets: planes.iter().map(|(_, h)| (h + widen) as f32).collect(),
        tris: Bvh::build(&tri_list),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    /// Random points on the Cornell box's surfaces, offset like the gather offsets them.
    fn surface_points(scene: &crate::Scene, n: usize, rng: &mut SmallRng) -> Vec<(Vec3, Vec3)> {
        (0..n)
            .map(|_| {
                let i = rng.random_range(0..scene.triangle_count());
                let t = scene.triangle(i);
                let (mut a, mut b): (f32, f32) = (rng.random(), rng.random());
                if a + b > 1.0 {
                    (a, b) = (1.0 - a, 1.0 - b);
                }
                let p = t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b;
                (p, scene.triangle_normal(i))
            })
            .collect()
    }

    #[test]
    fn segment_queries_agree_with_the_full_bvh_in_the_cornell_box() {
        let scene = crate::cornell_box().unwrap();
        let occ = Occluders::build(
            &(0..scene.triangle_count())
                .map(|i| scene.triangle(i))
                .collect::<Vec<_>>(),
            scene.bounds().max_abs().max(scene.bounds().diagonal()),
        );
        // The walls, ceiling and light cannot occlude; the two blocks (5 quads each) can,
        // and each is one convex part.
        assert_eq!(occ.len(), 20);
        assert_eq!(occ.hulls.len(), 2);
        assert!(occ.rest.is_empty());
        let eps = scene.ray_epsilon();
        let mut rng = SmallRng::seed_from_u64(7);
        let pts = surface_points(&scene, 700, &mut rng);
        let (mut blocked, mut total) = (0, 0);
        for (x, nx) in &pts {
            for (y, ny) in pts.iter().step_by(7) {
                let d = *y - *x;
                // The gather only traces segments that leave both surfaces at an angle
                // (cos > 0 at each end); grazing pairs on one plane are not asked about,
                // and their answer is decided by rounding either way.
                let len = d.length();
                if nx.dot(d).abs() < 1e-3 * len || ny.dot(d).abs() < 1e-3 * len {
                    continue;
                }
                let o = crate::scene::geometry::offset_origin(*x, *nx, d, eps);
                let e = crate::scene::geometry::offset_origin(*y, *ny, -d, eps);
                if (e - o).length() < 1e-3 {
                    continue;
                }
                let full = scene.occluded(&Ray::new(o, e - o), 1.0);
                assert_eq!(
                    occ.segment_occluded(o, e),
                    full,
                    "segment {o:?} -> {e:?} (full BVH: {full})"
                );
                blocked += usize::from(full);
                total += 1;
            }
        }
        // The sample must exercise both answers.
        assert!(
            blocked > total / 20 && blocked < total / 2,
            "{blocked}/{total}"
        );
    }

    #[test]
    fn non_convex_parts_fall_back_to_the_bvh() {
        // An L-shaped fold of two quads (convex? no: a reflex fold is not) inside a big box.
        let q = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| [[a, b, c], [a, c, d]];
        let mut tris = Vec::new();
        let s = 10.0;
        // Enclosure: a cube of side 2s around the origin.
        for (n, u, v) in [
            (Vec3::X, Vec3::Y, Vec3::Z),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (Vec3::Z, Vec3::X, Vec3::Y),
        ] {
            for sign in [-1.0, 1.0] {
                let c = n * s * sign;
                tris.extend(q(
                    c - u * s - v * s,
                    c + u * s - v * s,
                    c + u * s + v * s,
                    c - u * s + v * s,
                ));
            }
        }
        // A "V" of two quads sharing an edge along z: non-convex as a pair? Two planes
        // meeting at an edge are always convex; add a third quad making a zig-zag.
        let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        tris.extend(q(
            p(-4., 0., -3.),
            p(-2., 3., -3.),
            p(-2., 3., 3.),
            p(-4., 0., 3.),
        ));
        tris.extend(q(
            p(-2., 3., -3.),
            p(0., 0., -3.),
            p(0., 0., 3.),
            p(-2., 3., 3.),
        ));
        tris.extend(q(
            p(0., 0., -3.),
            p(2., 3., -3.),
            p(2., 3., 3.),
            p(0., 0., 3.),
        ));
        let occ = Occluders::build(&tris, s);
        assert_eq!(occ.len(), 6);
        assert!(occ.hulls.is_empty());
        assert_eq!(occ.rest.len(), 6);
        // Down through the zig-zag's middle quad, and beside it.
        assert!(occ.segment_occluded(p(-1.0, 9.0, 0.0), p(-1.0, -9.0, 0.0)));
        assert!(!occ.segment_occluded(p(-1.0, 9.0, 5.0), p(-1.0, -9.0, 5.0)));
    }
}
