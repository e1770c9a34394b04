//! A binned-SAH bounding volume hierarchy over triangles, with closest-hit and any-hit
//! (shadow) queries.
//!
//! Intersection uses the watertight ray/triangle test of Woop, Benthin and Wald (JCGT 2013):
//! the edge functions are evaluated in a ray-aligned sheared space where neighbouring
//! triangles compute *the same* value for a shared edge, so a ray through a shared edge or
//! vertex hits at least one of them. That is what keeps light from leaking through the seams
//! of a closed box (the ceiling around the luminaire, the block bases).

use crate::scene::geometry::{Aabb, Ray};
use glam::{Vec3, Vec3A};

/// Number of SAH bins per axis; 16 is the usual quality/speed point for binned builds.
const BINS: usize = 16;
/// Largest leaf the builder makes without being forced to.
const MAX_LEAF: usize = 4;
/// Traversal stack depth. The builder bounds the tree depth below this (see `build_node`).
const STACK: usize = 64;
/// Relative cost of a node visit against one triangle test in the SAH.
const TRAVERSAL_COST: f32 = 1.0;

/// One flattened node: a box and either two children (`count == 0`, left child at
/// `first`, right child at `first + 1`) or a leaf of `count` triangles starting at `first`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds_min: Vec3A,
    bounds_max: Vec3A,
    first: u32,
    count: u32,
}

/// A triangle as the traversal stores it: vertices and its plane `n·p = d` (for the cheap
/// segment-crosses-plane rejection that culls most triangles before the exact test).
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// x, y and z coordinates of the three vertices, transposed so the watertight test
    /// transforms all three vertices with one SIMD operation per coordinate.
    xs: Vec3A,
    ys: Vec3A,
    zs: Vec3A,
    /// Unit normal in xyz.
    n: Vec3A,
    d: f32,
    /// Largest vertex coordinate magnitude, which scales the rounding error of `n·p − d`.
    scale: f32,
}

impl Tri {
    fn new(t: &[Vec3; 3]) -> Self {
        let v0 = Vec3A::from(t[0]);
        let v1 = Vec3A::from(t[1]);
        let v2 = Vec3A::from(t[2]);
        let n = (v1 - v0).cross(v2 - v0).normalize_or_zero();
        let scale = v0.abs().max(v1.abs()).max(v2.abs()).max_element();
        Self {
            xs: Vec3A::new(v0.x, v1.x, v2.x),
            ys: Vec3A::new(v0.y, v1.y, v2.y),
            zs: Vec3A::new(v0.z, v1.z, v2.z),
            n,
            d: n.dot(v0),
            scale,
        }
    }
}

/// A closest-hit result: parameter `t` along the ray, the triangle's index in the
/// order the BVH was built from, and the barycentric coordinates of vertices 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the triangle in the slice given to [`Bvh::build`].
    pub triangle: u32,
    /// Barycentric coordinate of vertex 1.
    pub b1: f32,
    /// Barycentric coordinate of vertex 2.
    pub b2: f32,
}

/// Per-ray constants of the watertight test and of the slab test, computed once per query.
struct RayPre {
    origin: Vec3A,
    dir: Vec3A,
    inv_dir: Vec3A,
    /// Rows of the watertight test's permute-and-shear transform: `a·px = a[kx] − Sx·a[kz]`,
    /// `a·py = a[ky] − Sy·a[kz]`, `a·pz = Sz·a[kz]`. The zero and unit entries make each dot
    /// product round exactly like the scalar formula, so shared vertices still transform to
    /// identical values (the watertightness argument) while the work is SIMD.
    px: Vec3A,
    py: Vec3A,
    pz: Vec3A,
    /// Magnitude of the origin and of the far end, for the plane-test rounding bound.
    origin_scale: f32,
}

impl RayPre {
    fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let a = d.abs();
        // kz: the dominant axis; kx, ky the other two (cyclic), swapped when d[kz] < 0 so
        // that the winding (the sign convention of the edge functions) is preserved. The
        // rows are built per case rather than by indexing, which would cost more than the
        // whole rest of the ray set-up.
        let (dz, dx, dy, row) = if a.x >= a.y && a.x >= a.z {
            (d.x, d.y, d.z, 0)
        } else if a.y >= a.z {
            (d.y, d.z, d.x, 1)
        } else {
            (d.z, d.x, d.y, 2)
        };
        let (dx, dy, swap) = if dz < 0.0 {
            (dy, dx, true)
        } else {
            (dx, dy, false)
        };
        let (sx, sy, sz) = (dx / dz, dy / dz, 1.0 / dz);
        // Unit rows e_kx, e_ky and the kz row, in world coordinates.
        let (ex, ey, ez) = match (row, swap) {
            (0, false) => (Vec3A::Y, Vec3A::Z, Vec3A::X),
            (0, true) => (Vec3A::Z, Vec3A::Y, Vec3A::X),
            (1, false) => (Vec3A::Z, Vec3A::X, Vec3A::Y),
            (1, true) => (Vec3A::X, Vec3A::Z, Vec3A::Y),
            (_, false) => (Vec3A::X, Vec3A::Y, Vec3A::Z),
            (_, true) => (Vec3A::Y, Vec3A::X, Vec3A::Z),
        };
        // Zero direction components become tiny ones for the slab test only: then
        // (plane − o)/d is never 0·∞ = NaN, and a parallel ray's slab is ±huge, the right limit.
        let tiny = |c: f32| if c == 0.0 { 1e-30 } else { c };
        let slab_dir = Vec3A::new(tiny(d.x), tiny(d.y), tiny(d.z));
        Self {
            origin: ray.origin.into(),
            dir: d.into(),
            inv_dir: slab_dir.recip(),
            px: ex - ez * sx,
            py: ey - ez * sy,
            pz: ez * sz,
            origin_scale: ray.origin.abs().max_element(),
        }
    }

    /// Entry distance into the box if the ray meets it within `(0, tmax)`, else `None`.
    #[inline(always)]
    fn slab(&self, min: Vec3A, max: Vec3A, tmax: f32) -> Option<f32> {
        let t0 = (min - self.origin) * self.inv_dir;
        let t1 = (max - self.origin) * self.inv_dir;
        // No NaN can arise (see `new`), so plain SIMD min/max are correct.
        // (Comparisons, not f32::max/min, whose NaN handling costs more than the test.)
        let tn = t0.min(t1).max_element();
        let tn = if tn > 0.0 { tn } else { 0.0 };
        let tf = t0.max(t1).min_element();
        let tf = if tf < tmax { tf } else { tmax };
        // Slab distances carry rounding error; widen the far end by 2γ₃ (Ize 2013) so a box
        // that the ray grazes is not culled while its triangle would be hit.
        if tn <= tf * (1.0 + 2.0 * GAMMA3) {
            Some(tn)
        } else {
            None
        }
    }

    /// Intersection with triangle `tri`; the hit `(t, b1, b2)` if `0 < t < tmax`.
    #[inline(always)]
    fn triangle(&self, tri: &Tri, tmax: f32) -> Option<(f32, f32, f32)> {
        // Cheap rejection: the segment (o, o + tmax·d) must reach the triangle's plane. Both
        // signed distances are compared against a bound on their rounding error, so a
        // triangle is only culled when the exact test would certainly miss it.
        let s0 = tri.n.dot(self.origin) - tri.d;
        let sd = tri.n.dot(self.dir);
        let margin = 16.0 * f32::EPSILON * (tri.scale + self.origin_scale);
        if s0 > margin {
            if sd >= 0.0
                || (tmax.is_finite()
                    && s0 + sd * tmax > margin * 2.0 + 4.0 * f32::EPSILON * (sd * tmax).abs())
            {
                return None;
            }
        } else if s0 < -margin
            && (sd <= 0.0
                || (tmax.is_finite()
                    && s0 + sd * tmax < -(margin * 2.0 + 4.0 * f32::EPSILON * (sd * tmax).abs())))
        {
            return None;
        }
        self.watertight(tri, tmax)
    }

    /// The watertight test of Woop, Benthin and Wald, on the three vertices at once.
    #[inline(always)]
    fn watertight(&self, tri: &Tri, tmax: f32) -> Option<(f32, f32, f32)> {
        let o = self.origin;
        let x = tri.xs - Vec3A::splat(o.x);
        let y = tri.ys - Vec3A::splat(o.y);
        let z = tri.zs - Vec3A::splat(o.z);
        // Lane i = vertex i. With the unit and zero entries of px/py/pz each lane rounds
        // exactly like the scalar `a[kx] − Sx·a[kz]`.
        let shear = |p: Vec3A| x * p.x + y * p.y + z * p.z;
        let sx = shear(self.px); // (ax, bx, cx)
        let sy = shear(self.py); // (ay, by, cy)
        // Edge functions (w, u, v) = (bx·ay − by·ax, cx·by − cy·bx, ax·cy − ay·cx), with the
        // same products and subtraction order as the scalar formulas.
        let sx1 = Vec3A::new(sx.y, sx.z, sx.x);
        let sy1 = Vec3A::new(sy.y, sy.z, sy.x);
        let mut e = sy * sx1 - sx * sy1;
        // An edge function that rounds to exactly zero is re-evaluated in f64, where the
        // products are exact, so the sign decision on a shared edge is consistent.
        if e.cmpeq(Vec3A::ZERO).any() {
            let f = |p: f32, q: f32, r: f32, s: f32| {
                (f64::from(p) * f64::from(q) - f64::from(r) * f64::from(s)) as f32
            };
            e = Vec3A::new(
                f(sy.x, sx.y, sx.x, sy.y),
                f(sy.y, sx.z, sx.y, sy.z),
                f(sy.z, sx.x, sx.z, sy.x),
            );
        }
        let (w, u, vv) = (e.x, e.y, e.z);
        if e.cmplt(Vec3A::ZERO).any() && e.cmpgt(Vec3A::ZERO).any() {
            return None;
        }
        let det = u + vv + w;
        if det == 0.0 {
            return None;
        }
        let sz = shear(self.pz); // (az, bz, cz)
        let t_scaled = u * sz.x + vv * sz.y + w * sz.z;
        // Compare t against (0, tmax) without dividing, with the sign of det folded in.
        if det < 0.0 {
            if t_scaled >= 0.0 || t_scaled < tmax * det {
                return None;
            }
        } else if t_scaled <= 0.0 || t_scaled > tmax * det {
            return None;
        }
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t > 0.0 && t < tmax) {
            return None;
        }
        Some((t, vv * inv, w * inv))
    }
}

/// γ₃ = 3ε/(1−3ε) with the f32 unit round-off ε = 2⁻²⁴ (Pharr, Jakob & Humphreys, PBRT §3.9).
const GAMMA3: f32 = 3.0 * (f32::EPSILON * 0.5) / (1.0 - 3.0 * (f32::EPSILON * 0.5));

/// A bounding volume hierarchy over a triangle soup.
///
/// ```
/// use glam::Vec3;
/// use radiosity::trace::bvh::Bvh;
/// use radiosity::scene::geometry::Ray;
/// let tri = [Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, -1.0, 2.0), Vec3::new(0.0, 1.0, 2.0)];
/// let bvh = Bvh::build(&[tri]);
/// let hit = bvh.closest_hit(&Ray::new(Vec3::ZERO, Vec3::Z), f32::INFINITY).unwrap();
/// assert_eq!(hit.triangle, 0);
/// assert!((hit.t - 2.0).abs() < 1e-6);
/// assert!(bvh.occluded(&Ray::new(Vec3::ZERO, 3.0 * Vec3::Z), 1.0));
/// assert!(!bvh.occluded(&Ray::new(Vec3::ZERO, 1.0 * Vec3::Z), 1.0));
/// ```
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangles in leaf order, so that a leaf's triangles are contiguous in memory.
    tris: Vec<Tri>,
    /// `ids[i]`: index in the caller's slice of `tris[i]`.
    ids: Vec<u32>,
}

struct BuildPrim {
    bounds: Aabb,
    centroid: Vec3,
    id: u32,
}

impl Bvh {
    /// Builds the hierarchy (binned SAH, 16 bins on each axis).
    ///
    /// An empty slice gives an empty BVH that nothing hits.
    pub fn build(triangles: &[[Vec3; 3]]) -> Self {
        let mut prims: Vec<BuildPrim> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut b = Aabb::EMPTY;
                for &p in t {
                    b.grow(p);
                }
                BuildPrim {
                    bounds: b,
                    centroid: (t[0] + t[1] + t[2]) / 3.0,
                    id: i as u32,
                }
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * prims.len().max(1));
        nodes.push(Node {
            bounds_min: Vec3A::INFINITY,
            bounds_max: Vec3A::NEG_INFINITY,
            first: 0,
            count: 0,
        });
        if !prims.is_empty() {
            let n = prims.len();
            build_node(&mut nodes, &mut prims, 0, 0, n, 0);
        }
        let ids: Vec<u32> = prims.iter().map(|p| p.id).collect();
        let tris = ids
            .iter()
            .map(|&i| Tri::new(&triangles[i as usize]))
            .collect();
        Self { nodes, tris, ids }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether the BVH holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Number of nodes (for statistics and tests).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nearest hit with `0 < t < tmax`, if any.
    pub fn closest_hit(&self, ray: &Ray, tmax: f32) -> Option<Hit> {
        let pre = RayPre::new(ray);
        let mut best: Option<(f32, u32, f32, f32)> = None;
        self.traverse(&pre, tmax, |i, tbest| {
            match pre.triangle(&self.tris[i], tbest) {
                Some((t, b1, b2)) => {
                    best = Some((t, i as u32, b1, b2));
                    Some(t)
                }
                None => Some(tbest),
            }
        });
        best.map(|(t, i, b1, b2)| Hit {
            t,
            triangle: self.ids[i as usize],
            b1,
            b2,
        })
    }

    /// Whether any triangle is hit with `0 < t < tmax` (stops at the first one found).
    pub fn occluded(&self, ray: &Ray, tmax: f32) -> bool {
        let pre = RayPre::new(ray);
        let mut hit = false;
        self.traverse(&pre, tmax, |i, t| {
            if pre.triangle(&self.tris[i], t).is_some() {
                hit = true;
                None
            } else {
                Some(t)
            }
        });
        hit
    }

    /// The one traversal loop: depth first, nearer child first, culling boxes beyond the
    /// current bound. `leaf(i, tmax)` tests the triangle in slot `i` against the bound and
    /// returns the new bound (smaller after a hit, for the closest hit), or `None` to stop.
    #[inline(always)]
    fn traverse(
        &self,
        pre: &RayPre,
        mut tmax: f32,
        mut leaf: impl FnMut(usize, f32) -> Option<f32>,
    ) {
        if self.tris.is_empty() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut node = 0u32;
        loop {
            let nd = &self.nodes[node as usize];
            if nd.count > 0 {
                let first = nd.first as usize;
                for i in first..first + nd.count as usize {
                    match leaf(i, tmax) {
                        Some(t) => tmax = t,
                        None => return,
                    }
                }
            } else {
                let l = nd.first;
                let ln = &self.nodes[l as usize];
                let rn = &self.nodes[l as usize + 1];
                let tl = pre.slab(ln.bounds_min, ln.bounds_max, tmax);
                let tr = pre.slab(rn.bounds_min, rn.bounds_max, tmax);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        // Nearer child first: its hits shrink tmax and cull the other.
                        let (near, far) = if a <= b { (l, l + 1) } else { (l + 1, l) };
                        stack[sp] = far;
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = l + 1;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            node = stack[sp];
        }
    }
}

/// Builds node `index` over `prims[start..end]`, recursively; `depth` bounds the recursion so
/// the traversal stack (`STACK` entries, one pushed per level) can never overflow.
fn build_node(
    nodes: &mut Vec<Node>,
    prims: &mut [BuildPrim],
    index: usize,
    start: usize,
    end: usize,
    depth: usize,
) {
    let mut bounds = Aabb::EMPTY;
    let mut cbounds = Aabb::EMPTY;
    for p in &prims[start..end] {
        bounds = bounds.union(&p.bounds);
        cbounds.grow(p.centroid);
    }
    nodes[index].bounds_min = bounds.min.into();
    nodes[index].bounds_max = bounds.max.into();
    let n = end - start;
    let make_leaf = |nodes: &mut Vec<Node>| {
        nodes[index].first = start as u32;
        nodes[index].count = n as u32;
    };
    if n <= 1 {
        make_leaf(nodes);
        return;
    }
    // Best binned-SAH split over all three axes.
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, split bin)
    let ext = cbounds.extent();
    for axis in 0..3 {
        if ext[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / ext[axis];
        let mut bin_bounds = [Aabb::EMPTY; BINS];
        let mut bin_count = [0usize; BINS];
        for p in &prims[start..end] {
            let b = bin_of(p.centroid[axis], cbounds.min[axis], scale);
            bin_bounds[b] = bin_bounds[b].union(&p.bounds);
            bin_count[b] += 1;
        }
        // Sweep from the right to get the right-hand areas, then from the left.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for b in (1..BINS).rev() {
            acc = acc.union(&bin_bounds[b]);
            cnt += bin_count[b];
            right_area[b] = acc.half_area();
            right_count[b] = cnt;
        }
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for b in 0..BINS - 1 {
            acc = acc.union(&bin_bounds[b]);
            cnt += bin_count[b];
            if cnt == 0 || right_count[b + 1] == 0 {
                continue;
            }
            let cost = acc.half_area() * cnt as f32 + right_area[b + 1] * right_count[b + 1] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b + 1));
            }
        }
    }
    let parent_area = bounds.half_area().max(f32::MIN_POSITIVE);
    let leaf_cost = n as f32;
    let split = match best {
        Some((cost, axis, bin)) => {
            let split_cost = TRAVERSAL_COST + cost / parent_area;
            // Forced split when the leaf would be large, or when deep recursion risks the stack.
            if split_cost < leaf_cost || (n > MAX_LEAF && depth < STACK - 2) {
                Some((axis, bin))
            } else {
                None
            }
        }
        None => None,
    };
    let mid = match split {
        Some((axis, bin)) if depth < STACK - 2 => {
            let scale = BINS as f32 / ext[axis];
            let min = cbounds.min[axis];
            let slice = &mut prims[start..end];
            let mut i = 0;
            for j in 0..slice.len() {
                if bin_of(slice[j].centroid[axis], min, scale) < bin {
                    slice.swap(i, j);
                    i += 1;
                }
            }
            start + i
        }
        _ if n > MAX_LEAF && depth < STACK - 2 => start + n / 2, // all centroids coincide: split by count
        _ => {
            make_leaf(nodes);
            return;
        }
    };
    let left = nodes.len();
    let empty = Node {
        bounds_min: Vec3A::INFINITY,
        bounds_max: Vec3A::NEG_INFINITY,
        first: 0,
        count: 0,
    };
    nodes.push(empty);
    nodes.push(empty);
    nodes[index].first = left as u32;
    nodes[index].count = 0;
    build_node(nodes, prims, left, start, mid, depth + 1);
    build_node(nodes, prims, left + 1, mid, end, depth + 1);
}

#[inline]
fn bin_of(c: f32, min: f32, scale: f32) -> usize {
    (((c - min) * scale) as usize).min(BINS - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    fn brute(tris: &[[Vec3; 3]], ray: &Ray, tmax: f32) -> Option<(f32, u32)> {
        let pre = RayPre::new(ray);
        let mut best = None;
        let mut tb = tmax;
        for (i, t) in tris.iter().enumerate() {
            if let Some((t, _, _)) = pre.watertight(&Tri::new(t), tb) {
                tb = t;
                best = Some((t, i as u32));
            }
        }
        best
    }

    fn random_soup(rng: &mut SmallRng, n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0;
                let mut v = || c + Vec3::new(rng.random(), rng.random(), rng.random()) - 0.5;
                [v(), v(), v()]
            })
            .collect()
    }

    #[test]
    fn bvh_agrees_with_brute_force() {
        let mut rng = SmallRng::seed_from_u64(7);
        let tris = random_soup(&mut rng, 500);
        let bvh = Bvh::build(&tris);
        for _ in 0..2000 {
            let o = Vec3::new(rng.random(), rng.random(), rng.random()) * 12.0 - 1.0;
            let d = Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - 1.0;
            let ray = Ray::new(o, d);
            let expect = brute(&tris, &ray, f32::INFINITY);
            let got = bvh
                .closest_hit(&ray, f32::INFINITY)
                .map(|h| (h.t, h.triangle));
            assert_eq!(expect.map(|e| e.0), got.map(|g| g.0));
            assert_eq!(expect.is_some(), bvh.occluded(&ray, f32::INFINITY));
            if let Some((t, _)) = expect {
                // A segment ending just before the hit is unoccluded only if no other hit is closer.
                assert!(!bvh.occluded(&ray, t * 0.999) || brute(&tris, &ray, t * 0.999).is_some());
            }
        }
    }

    #[test]
    fn rays_through_a_shared_edge_never_slip_through() {
        // A unit quad split along its diagonal; rays aimed exactly at points of the shared
        // diagonal must hit one of the two triangles. (The diagonal's end points are corners
        // of the quad's outer boundary, where watertightness promises nothing.)
        let q = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let tris = [[q[0], q[1], q[2]], [q[0], q[2], q[3]]];
        let bvh = Bvh::build(&tris);
        let mut rng = SmallRng::seed_from_u64(3);
        for i in 1..4096 {
            let s = i as f32 / 4096.0;
            let target = Vec3::new(s, s, 0.0);
            let o = Vec3::new(
                rng.random::<f32>() * 4.0 - 2.0,
                rng.random::<f32>() * 4.0 - 2.0,
                1.0 + rng.random::<f32>(),
            );
            let ray = Ray::new(o, target - o);
            assert!(
                bvh.closest_hit(&ray, 2.0).is_some(),
                "ray through diagonal point {s} slipped through"
            );
            assert!(bvh.occluded(&ray, 2.0));
        }
    }

    #[test]
    fn empty_and_degenerate_inputs() {
        let bvh = Bvh::build(&[]);
        assert!(
            bvh.closest_hit(&Ray::new(Vec3::ZERO, Vec3::X), f32::INFINITY)
                .is_none()
        );
        // Many triangles with the same centroid: the builder must still terminate.
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let bvh = Bvh::build(&vec![t; 100]);
        assert_eq!(bvh.len(), 100);
        assert!(bvh.occluded(&Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z), 2.0));
    }
}
