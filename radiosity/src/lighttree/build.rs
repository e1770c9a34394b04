//! The light tree: a binary tree over the lights, in flat arrays, built top-down over Morton
//! codes (a linear BVH, Lauterbach et al. 2009; the split at the highest differing code bit is
//! Karras's 2012 radix tree).
//!
//! **Why this build.** Walter et al. (2005) build the tree agglomeratively, merging the pair
//! with the smallest cluster metric (box diagonal² + orientation term) first; even with a
//! k-d tree for the nearest neighbours (Walter et al. 2008) that is `O(n log n)` with a large,
//! hard to parallelise constant. Sorting 63-bit Morton codes (three 21-bit axes) with rayon's
//! parallel sort and splitting each sorted range at its highest differing bit is `O(n log n)`
//! with a tiny constant and parallel at every level, which is what 10⁶–10⁷ VPLs on two cores
//! need; the orientation cones are still exact unions of the children's, so every bound stays
//! conservative — only tightness is traded, in the few clusters that straddle two surfaces.
//!
//! **Layout.** `n` lights give `n` leaves and `n − 1` internal nodes, in pre-order: an
//! internal node's left child follows it, and its right child follows the left subtree. A
//! child reference is a `u32` whose top bit marks a leaf. An internal node is 56 bytes (box,
//! octahedral cone axis, half-angle, summed intensity bound, representative, two children), a
//! leaf 32 bytes (position, octahedral normal, intensity bound, index of the light).
//!
//! **Representatives.** Bottom-up, each node keeps the representative of one child, the left
//! with probability `I_left / (I_left + I_right)` (`I`: the channel sum of the intensity
//! bounds), from a hash of the seed and the node index: deterministic given the seed and
//! independent of the thread count; the representative of a cluster is therefore drawn with
//! probability proportional to its intensity among all the cluster's lights (Walter et al.).

use crate::error::{Error, Result};
use crate::lighttree::bounds::{Cone, angle_between};
use crate::lighttree::light::Light;
use crate::scene::geometry::Aabb;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Marks a leaf in a child reference.
const LEAF: u32 = 1 << 31;
/// Most lights a tree holds (the leaf bit limits the indices).
pub const MAX_LIGHTS: usize = (LEAF - 1) as usize;
/// Ranges larger than this are built in parallel.
const PARALLEL_RANGE: usize = 4096;
/// Widening of every merged cone, in radians, against the rounding of the union.
const CONE_SLACK: f32 = 1e-6;

/// A node of the tree: an internal node (index into the internal nodes) or a leaf (index into
/// the leaves, in tree order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeRef {
    /// Internal node.
    Node(u32),
    /// Leaf.
    Leaf(u32),
}

impl NodeRef {
    fn decode(r: u32) -> Self {
        if r & LEAF != 0 {
            NodeRef::Leaf(r & !LEAF)
        } else {
            NodeRef::Node(r)
        }
    }

    fn encode(self) -> u32 {
        match self {
            NodeRef::Node(i) => i,
            NodeRef::Leaf(i) => i | LEAF,
        }
    }
}

/// What the cut kernels read of a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cluster {
    /// Box of the lights' positions.
    pub bounds: Aabb,
    /// Cone of the lights' normals.
    pub cone: Cone,
    /// Sum of the lights' [`Light::intensity_bound`].
    pub intensity: Vec3,
    /// The representative: index of the light in the build's slice.
    pub representative: u32,
    /// The representative's own intensity bound.
    pub representative_intensity: Vec3,
}

/// A node as the cut kernels bound it ([`LightTree::view`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct NodeView {
    pub bounds: Aabb,
    pub cone: Cone,
    pub intensity: Vec3,
    /// The representative's leaf (tree order), not its light index.
    pub rep_leaf: u32,
}

#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
struct Node {
    min: Vec3,
    max: Vec3,
    axis: u32,
    angle: f32,
    intensity: Vec3,
    rep: u32,
    left: u32,
    right: u32,
}

#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
struct Leaf {
    position: Vec3,
    normal: u32,
    intensity: Vec3,
    id: u32,
}

/// A light tree over a set of [`Light`]s.
#[derive(Clone, Debug)]
pub struct LightTree {
    nodes: Vec<Node>,
    leaves: Vec<Leaf>,
    /// Largest angle between a leaf's normal and its octahedral code (the leaf cones' angle).
    leaf_angle: f32,
}

/// A node's summary as the recursion returns it to its parent.
#[derive(Clone, Copy)]
struct Summary {
    bounds: Aabb,
    cone: Cone,
    intensity: Vec3,
    rep: u32,
}

impl LightTree {
    /// Builds the tree over `lights` (a leaf's light index is its position in the slice);
    /// `seed` drives the choice of representatives. Fails for more than [`MAX_LIGHTS`] lights
    /// or a light that fails [`Light::check`]. An empty slice gives an empty tree.
    ///
    /// ```
    /// use radiosity::lighttree::{Light, LightTree};
    /// use glam::Vec3;
    /// let lights: Vec<Light> = (0..100)
    ///     .map(|i| Light { position: Vec3::new(i as f32, 0.0, 0.0), normal: Vec3::Y,
    ///         power: Vec3::ONE, incident: Vec3::ZERO, incoming: Vec3::ZERO, lobe: None })
    ///     .collect();
    /// let tree = LightTree::build(&lights, 7).unwrap();
    /// let root = tree.cluster(tree.root().unwrap());
    /// assert!((root.intensity.x - 100.0 / std::f32::consts::PI).abs() < 1e-3);
    /// assert_eq!(root.bounds.max.x, 99.0);
    /// ```
    pub fn build(lights: &[Light], seed: u64) -> Result<Self> {
        if lights.len() > MAX_LIGHTS {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!(
                    "{} VPLs are more than a light tree holds ({MAX_LIGHTS})",
                    lights.len()
                ),
            });
        }
        lights.par_iter().try_for_each(Light::check)?;
        if lights.is_empty() {
            return Ok(Self {
                nodes: Vec::new(),
                leaves: Vec::new(),
                leaf_angle: 0.0,
            });
        }
        let scene = lights
            .par_iter()
            .map(|l| Aabb::point(l.position))
            .reduce_with(|a, b| a.union(&b))
            .unwrap_or(Aabb::point(Vec3::ZERO));
        let extent = (scene.max - scene.min).max(Vec3::splat(f32::MIN_POSITIVE));
        let scale = Vec3::splat(((1u32 << 21) - 1) as f32) / extent;
        let mut keys: Vec<(u64, u32)> = lights
            .par_iter()
            .enumerate()
            .map(|(i, l)| {
                let q = ((l.position - scene.min) * scale).round();
                (morton3(q.x as u32, q.y as u32, q.z as u32), i as u32)
            })
            .collect();
        keys.par_sort_unstable();
        let leaves: Vec<Leaf> = keys
            .par_iter()
            .map(|&(_, i)| {
                let l = &lights[i as usize];
                Leaf {
                    position: l.position,
                    normal: oct_encode(l.normal),
                    intensity: l.intensity_bound(),
                    id: i,
                }
            })
            .collect();
        let codes: Vec<u64> = keys.par_iter().map(|k| k.0).collect();
        drop(keys);
        let leaf_angle = lights
            .par_iter()
            .map(|l| angle_between(l.normal.normalize(), oct_decode(oct_encode(l.normal))))
            .reduce(|| 0.0, f32::max)
            + CONE_SLACK;
        let mut nodes = vec![Node::default(); lights.len() - 1];
        let ctx = BuildContext {
            leaves: &leaves,
            leaf_angle,
            codes: &codes,
            seed,
        };
        if !nodes.is_empty() {
            ctx.build(0, lights.len(), &mut nodes, 0);
        }
        Ok(Self {
            nodes,
            leaves,
            leaf_angle,
        })
    }

    /// Number of lights (leaves).
    pub fn len(&self) -> usize {
        self.leaves.len()
    }

    /// Whether the tree holds no light.
    pub fn is_empty(&self) -> bool {
        self.leaves.is_empty()
    }

    /// The root (`None` for an empty tree; a leaf for a single light).
    pub fn root(&self) -> Option<NodeRef> {
        match (self.nodes.is_empty(), self.leaves.is_empty()) {
            (_, true) => None,
            (true, false) => Some(NodeRef::Leaf(0)),
            (false, false) => Some(NodeRef::Node(0)),
        }
    }

    /// The two children of an internal node (`None` for a leaf).
    #[inline]
    pub fn children(&self, r: NodeRef) -> Option<(NodeRef, NodeRef)> {
        match r {
            NodeRef::Node(i) => {
                let n = &self.nodes[i as usize];
                Some((NodeRef::decode(n.left), NodeRef::decode(n.right)))
            }
            NodeRef::Leaf(_) => None,
        }
    }

    /// The light index (into the build's slice) of a leaf.
    #[inline]
    pub fn leaf_light(&self, leaf: u32) -> u32 {
        self.leaves[leaf as usize].id
    }

    /// What a cut reads of node `r` to bound it: the box, cone and intensity, and the leaf
    /// of its representative, which is read only when the representative is evaluated (a
    /// random access into the leaves that a child sharing its parent's representative
    /// never needs).
    #[inline]
    pub(crate) fn view(&self, r: NodeRef) -> NodeView {
        match r {
            NodeRef::Node(i) => {
                let n = &self.nodes[i as usize];
                NodeView {
                    bounds: Aabb {
                        min: n.min,
                        max: n.max,
                    },
                    cone: Cone {
                        axis: oct_decode(n.axis),
                        angle: n.angle,
                    },
                    intensity: n.intensity,
                    rep_leaf: n.rep,
                }
            }
            NodeRef::Leaf(i) => {
                let l = &self.leaves[i as usize];
                NodeView {
                    bounds: Aabb::point(l.position),
                    cone: Cone {
                        axis: oct_decode(l.normal),
                        angle: self.leaf_angle,
                    },
                    intensity: l.intensity,
                    rep_leaf: i,
                }
            }
        }
    }

    /// The intensity bound of leaf `leaf`.
    #[inline]
    pub(crate) fn leaf_intensity(&self, leaf: u32) -> Vec3 {
        self.leaves[leaf as usize].intensity
    }

    /// The light index and intensity bound of leaf `leaf`.
    #[inline]
    pub(crate) fn leaf_representative(&self, leaf: u32) -> (u32, Vec3) {
        let l = &self.leaves[leaf as usize];
        (l.id, l.intensity)
    }

    /// The cluster data of a node; for a leaf: its point, a cone of the leaf normal's
    /// quantisation angle, and its own light as representative.
    #[inline]
    pub fn cluster(&self, r: NodeRef) -> Cluster {
        let v = self.view(r);
        let (representative, representative_intensity) = self.leaf_representative(v.rep_leaf);
        Cluster {
            bounds: v.bounds,
            cone: v.cone,
            intensity: v.intensity,
            representative,
            representative_intensity,
        }
    }

    /// Heap bytes the tree holds.
    pub fn bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.leaves.capacity() * std::mem::size_of::<Leaf>()
    }

    /// Heap bytes that trees over `n` lights in all will hold, with the lights themselves
    /// (one per VPL), plus the peak of building the largest of them (at most all `n`): what a
    /// tree gather over `n` VPLs needs, known before any is built.
    ///
    /// ```
    /// use radiosity::lighttree::LightTree;
    /// let (a, b) = (LightTree::planned_bytes(1_000), LightTree::planned_bytes(2_000));
    /// assert!(b > a && b <= 2 * a + 1024);
    /// // 10^7 VPLs need on the order of a gigabyte.
    /// assert!(LightTree::planned_bytes(10_000_000) > 500 << 20);
    /// ```
    pub fn planned_bytes(n: usize) -> u64 {
        let held = n * std::mem::size_of::<Light>()
            + n.saturating_sub(1) * std::mem::size_of::<Node>()
            + n * std::mem::size_of::<Leaf>();
        (held as u64).saturating_add(Self::build_peak_bytes(n) as u64)
    }

    /// Peak heap bytes of building a tree over `n` lights besides the input: the sorted
    /// (code, index) pairs with the leaves and codes, or the leaves, codes and nodes.
    pub fn build_peak_bytes(n: usize) -> usize {
        let pairs = n * std::mem::size_of::<(u64, u32)>();
        let leaves = n * std::mem::size_of::<Leaf>();
        let codes = n * std::mem::size_of::<u64>();
        let nodes = n.saturating_sub(1) * std::mem::size_of::<Node>();
        (pairs + leaves + codes).max(leaves + codes + nodes)
    }
}

/// The read-only state of a build.
struct BuildContext<'a> {
    leaves: &'a [Leaf],
    leaf_angle: f32,
    codes: &'a [u64],
    seed: u64,
}

impl BuildContext<'_> {
    fn leaf_summary(&self, i: usize) -> Summary {
        let leaf = &self.leaves[i];
        // The decoded normal widened by the largest quantisation error holds the true normal,
        // and reading it here avoids a random access into the unsorted lights.
        Summary {
            bounds: Aabb::point(leaf.position),
            cone: Cone {
                axis: oct_decode(leaf.normal),
                angle: self.leaf_angle,
            },
            intensity: leaf.intensity,
            rep: i as u32,
        }
    }

    /// Builds the internal node of leaves `lo..hi` (at least two) into `nodes[0]` (whose index
    /// is `index`) and its subtrees into the rest of `nodes` (`hi − lo − 1` slots).
    fn build(&self, lo: usize, hi: usize, nodes: &mut [Node], index: u32) -> Summary {
        let n = hi - lo;
        let mid = lo + split(&self.codes[lo..hi]);
        let Some((this, rest)) = nodes.split_first_mut() else {
            return self.leaf_summary(lo); // unreachable: a range of two leaves has a node
        };
        let (lnodes, rnodes) = rest.split_at_mut(mid - lo - 1);
        let left_ref = if mid - lo == 1 {
            NodeRef::Leaf(lo as u32)
        } else {
            NodeRef::Node(index + 1)
        };
        let right_ref = if hi - mid == 1 {
            NodeRef::Leaf(mid as u32)
        } else {
            NodeRef::Node(index + (mid - lo) as u32)
        };
        let mut left = move || match left_ref {
            NodeRef::Leaf(i) => self.leaf_summary(i as usize),
            NodeRef::Node(i) => self.build(lo, mid, lnodes, i),
        };
        let mut right = move || match right_ref {
            NodeRef::Leaf(i) => self.leaf_summary(i as usize),
            NodeRef::Node(i) => self.build(mid, hi, rnodes, i),
        };
        let (a, b) = if n > PARALLEL_RANGE {
            rayon::join(left, right)
        } else {
            (left(), right())
        };
        let s = self.merge(&a, &b, index);
        let axis = oct_encode(s.cone.axis);
        // The stored axis is quantised: widen the angle by how far it moved.
        let angle = if s.cone.angle >= PI {
            PI
        } else {
            (s.cone.angle + angle_between(s.cone.axis, oct_decode(axis)) + CONE_SLACK).min(PI)
        };
        *this = Node {
            min: s.bounds.min,
            max: s.bounds.max,
            axis,
            angle,
            intensity: s.intensity,
            rep: s.rep,
            left: left_ref.encode(),
            right: right_ref.encode(),
        };
        s
    }

    fn merge(&self, a: &Summary, b: &Summary, index: u32) -> Summary {
        let wa = f64::from(a.intensity.x) + f64::from(a.intensity.y) + f64::from(a.intensity.z);
        let wb = f64::from(b.intensity.x) + f64::from(b.intensity.y) + f64::from(b.intensity.z);
        let u = (sampling::scramble::splitmix64(
            self.seed ^ u64::from(index).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        ) >> 11) as f64
            * (1.0 / (1u64 << 53) as f64);
        let rep = if wa + wb <= 0.0 || u * (wa + wb) < wa {
            a.rep
        } else {
            b.rep
        };
        Summary {
            bounds: a.bounds.union(&b.bounds),
            cone: a.cone.union(&b.cone, CONE_SLACK),
            intensity: a.intensity + b.intensity,
            rep,
        }
    }
}

/// Where to split a sorted code range (length ≥ 2): at the first code with the highest
/// differing bit set, or in the middle when all codes are equal.
fn split(codes: &[u64]) -> usize {
    let (first, last) = (codes[0], codes[codes.len() - 1]);
    if first == last {
        return codes.len() / 2;
    }
    let bit = 63 - (first ^ last).leading_zeros();
    codes.partition_point(|&c| (c >> bit) & 1 == 0)
}

/// Spreads the low 21 bits of `v` to every third bit.
fn spread3(v: u32) -> u64 {
    let mut x = u64::from(v) & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The 63-bit Morton code of three 21-bit coordinates.
fn morton3(x: u32, y: u32, z: u32) -> u64 {
    spread3(x) | spread3(y) << 1 | spread3(z) << 2
}

/// Octahedral encoding of a unit vector in 2 × 16 bits (Cigolle et al. 2014).
fn oct_encode(n: Vec3) -> u32 {
    let n = n / (n.x.abs() + n.y.abs() + n.z.abs());
    let mut p = Vec2::new(n.x, n.y);
    if n.z < 0.0 {
        p = (Vec2::ONE - Vec2::new(p.y.abs(), p.x.abs())) * Vec2::new(sign(p.x), sign(p.y));
    }
    let q = ((p * 0.5 + 0.5).clamp(Vec2::ZERO, Vec2::ONE) * 65535.0).round();
    (q.x as u32) | (q.y as u32) << 16
}

fn oct_decode(c: u32) -> Vec3 {
    let p = Vec2::new((c & 0xffff) as f32, (c >> 16) as f32) / 65535.0 * 2.0 - 1.0;
    let z = 1.0 - p.x.abs() - p.y.abs();
    let t = (-z).max(0.0);
    let v = Vec3::new(p.x - t * sign(p.x), p.y - t * sign(p.y), z);
    v.normalize()
}

fn sign(x: f32) -> f32 {
    if x >= 0.0 { 1.0 } else { -1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton3(1, 0, 0), 1);
        assert_eq!(morton3(0, 1, 0), 2);
        assert_eq!(morton3(0, 0, 1), 4);
        assert_eq!(morton3(3, 0, 0), 0b1001);
        let all = (1 << 21) - 1;
        assert_eq!(morton3(all, all, all), (1u64 << 63) - 1);
    }

    #[test]
    fn octahedral_round_trip_is_close() {
        let mut worst = 0.0f32;
        for i in 0..20_000u32 {
            let u = (i as f32 + 0.5) / 20_000.0;
            let z = 1.0 - 2.0 * u;
            let phi = i as f32 * 2.399_963;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let n = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            worst = worst.max(angle_between(n, oct_decode(oct_encode(n))));
        }
        for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            worst = worst.max(angle_between(n, oct_decode(oct_encode(n))));
        }
        assert!(worst < 1e-4, "worst octahedral error {worst} rad");
    }

    #[test]
    fn split_finds_the_highest_differing_bit() {
        assert_eq!(split(&[0b000, 0b001, 0b100, 0b101]), 2);
        assert_eq!(split(&[5, 5, 5, 5, 5]), 2);
        assert_eq!(split(&[0, 1]), 1);
    }

    #[test]
    fn node_sizes_are_compact() {
        assert_eq!(std::mem::size_of::<Node>(), 56);
        assert_eq!(std::mem::size_of::<Leaf>(), 32);
    }
}
