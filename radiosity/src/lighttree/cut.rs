//! Lightcuts (Walter et al. 2005): per receiver, a cut through the light tree — a set of
//! clusters that together hold every light once — each cluster's light estimated by its
//! representative's exact contribution scaled to the cluster's intensity. Starting at the
//! root, the cluster with the largest error bound is replaced by its children until every
//! bound is below the relative threshold of the running estimate (Weber's law: 2 % is below
//! what the eye notices) or the cut reaches its largest size.
//!
//! One child of a refined cluster has the parent's representative (representatives are chosen
//! bottom-up), so its estimate reuses the parent's evaluation: a refinement costs one new
//! evaluation (one shadow ray), not two.

use crate::error::{Error, Result};
use crate::lighttree::bounds::{ReceiverBounds, cluster_bound};
use crate::lighttree::build::{LightTree, NodeRef, NodeView};
use crate::lighttree::light::{Contribution, Receiver};
use glam::{DVec3, Vec3};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Default relative error threshold of a lightcut (Walter et al.: 2 %).
pub const DEFAULT_ERROR: f32 = 0.02;
/// Default largest cut (Walter et al. use 1000).
pub const DEFAULT_MAX_CUT: usize = 1000;

/// Settings of a lightcut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutSettings {
    /// Relative error threshold `ε ∈ (0, 1)`: a cluster is refined while its bound (channel
    /// mean) exceeds `ε` times the estimate's channel mean.
    pub error: f32,
    /// Largest cut size (≥ 1).
    pub max_cut: usize,
}

impl Default for CutSettings {
    fn default() -> Self {
        Self {
            error: DEFAULT_ERROR,
            max_cut: DEFAULT_MAX_CUT,
        }
    }
}

impl CutSettings {
    /// Checked settings: `error` strictly inside (0, 1) and `max_cut ≥ 1`.
    ///
    /// ```
    /// use radiosity::lighttree::CutSettings;
    /// assert!(CutSettings::new(0.02, 1000).is_ok());
    /// assert!(CutSettings::new(0.0, 1000).is_err());
    /// assert!(CutSettings::new(f32::NAN, 1000).is_err());
    /// assert!(CutSettings::new(0.02, 0).is_err());
    /// ```
    pub fn new(error: f32, max_cut: usize) -> Result<Self> {
        if !(error > 0.0 && error < 1.0) {
            return Err(Error::InvalidSetting {
                name: "lightcut-error",
                reason: format!("{error} must lie strictly between 0 and 1"),
            });
        }
        if max_cut == 0 {
            return Err(Error::InvalidSetting {
                name: "max-cut",
                reason: "the cut must hold at least one cluster".into(),
            });
        }
        Ok(Self { error, max_cut })
    }
}

/// What a cut cost and how large it was.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CutStats {
    /// Clusters in the final cut (samples, for a stochastic cut).
    pub cut_size: u32,
    /// Calls of the evaluator (each at most one shadow ray).
    pub shadow_rays: u32,
}

/// The estimate at one receiver and its statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CutResult {
    /// Estimated light (and the clamp's removed part) of all the tree's lights.
    pub estimate: Contribution,
    /// Channel mean of the summed error bounds of the final cut's clusters: the lightcut's
    /// estimate is within this of the exact sum (zero for a stochastic cut, which bounds
    /// nothing).
    pub error_bound: f32,
    /// Cut size and evaluations.
    pub stats: CutStats,
}

/// A cluster of the cut.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    /// Channel mean of the error bound (the heap's key).
    pub key: f32,
    pub node: NodeRef,
    /// The representative's leaf, its intensity bound and its unscaled contribution.
    pub rep: u32,
    pub rep_intensity: Vec3,
    pub rep_value: Contribution,
    /// The cluster's estimate.
    pub estimate: Contribution,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.key.total_cmp(&o.key) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        self.key.total_cmp(&o.key)
    }
}

/// Reusable per-thread storage of the cut kernels (no allocation per receiver once warm).
#[derive(Clone, Debug, Default)]
pub struct CutScratch {
    pub(crate) heap: BinaryHeap<Entry>,
}

impl CutScratch {
    /// Empty scratch.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The representative's contribution scaled to the cluster: per channel by
/// `intensity / representative_intensity` (Walter et al.'s `M_j G_j V_j Σ I_i`); a channel the
/// representative lacks estimates 0 (its error stays within the bound).
#[inline]
pub(crate) fn scaled(i: Vec3, r: Vec3, rep_value: Contribution) -> Contribution {
    let ratio = |i: f32, r: f32| if r > 0.0 { i / r } else { 0.0 };
    rep_value * Vec3::new(ratio(i.x, r.x), ratio(i.y, r.y), ratio(i.z, r.z))
}

#[inline]
pub(crate) fn mean3(v: Vec3) -> f32 {
    (v.x + v.y + v.z) * (1.0 / 3.0)
}

fn add(acc: &mut (DVec3, DVec3), c: Contribution, sign: f64) {
    acc.0 += c.value.as_dvec3() * sign;
    acc.1 += c.removed.as_dvec3() * sign;
}

impl LightTree {
    /// The error bound of node `r` at `rx` (per channel): no light below it, and not their
    /// sum, contributes more ([`cluster_bound`]; zero for a leaf, which is evaluated exactly).
    pub fn node_bound(&self, r: NodeRef, rx: &Receiver, clamp: f32) -> Vec3 {
        match r {
            NodeRef::Leaf(_) => Vec3::ZERO,
            NodeRef::Node(_) => {
                let v = self.view(r);
                cluster_bound(rx, &v.bounds, &v.cone, v.intensity, clamp)
            }
        }
    }

    /// The lightcut estimate at `rx`. `eval(i)` returns the exact, *visible* contribution of
    /// light `i` (its index in the build's slice) — shadow ray and clamp included — and must
    /// not exceed [`crate::lighttree::Light::contribution`] of that light with `clamp`, the
    /// absolute bound on the geometry term (`f32::INFINITY`: none), on which the bounds rely.
    ///
    /// ```
    /// use radiosity::lighttree::{CutScratch, CutSettings, Light, LightTree, Receiver};
    /// use radiosity::scene::brdf::Brdf;
    /// use glam::Vec3;
    /// let lights: Vec<Light> = (0..1000)
    ///     .map(|i| Light { position: Vec3::new((i % 40) as f32 * 0.1, 3.0, (i / 40) as f32 * 0.1),
    ///         normal: -Vec3::Y, power: Vec3::ONE, incident: Vec3::ZERO, incoming: Vec3::ZERO,
    ///         lobe: None })
    ///     .collect();
    /// let tree = LightTree::build(&lights, 1).unwrap();
    /// let rx = Receiver { position: Vec3::ZERO, normal: Vec3::Y, wo: Vec3::Y,
    ///     brdf: Brdf::lambertian(Vec3::splat(0.5)) };
    /// let exact: Vec3 = lights.iter().map(|l| l.contribution(&rx, f32::INFINITY).value).sum();
    /// let r = tree.lightcut(&rx, f32::INFINITY, &CutSettings::default(), &mut CutScratch::new(),
    ///     |i| lights[i as usize].contribution(&rx, f32::INFINITY));
    /// assert!(((r.estimate.value - exact) / exact).abs().max_element() < 0.02);
    /// assert!(r.stats.shadow_rays < 200);
    /// ```
    pub fn lightcut<F>(
        &self,
        rx: &Receiver,
        clamp: f32,
        s: &CutSettings,
        scratch: &mut CutScratch,
        mut eval: F,
    ) -> CutResult
    where
        F: FnMut(u32) -> Contribution,
    {
        let heap = &mut scratch.heap;
        heap.clear();
        let Some(root) = self.root() else {
            return CutResult::default();
        };
        let rb = ReceiverBounds::new(rx);
        let mut rays = 0u32;
        // Sums of the finished part of the cut (leaves and clusters bounded by zero) and of
        // the running estimate, in f64.
        let mut done = (DVec3::ZERO, DVec3::ZERO);
        let mut total = (DVec3::ZERO, DVec3::ZERO);
        let mut finished = 0usize;
        let mut visit = |node: NodeRef,
                         parent: Option<(u32, Vec3, Contribution)>,
                         heap: &mut BinaryHeap<Entry>,
                         total: &mut (DVec3, DVec3),
                         done: &mut (DVec3, DVec3),
                         finished: &mut usize| {
            // A leaf is evaluated exactly: it needs no bound, so neither its cone nor its box.
            let (leaf, bound, intensity, rep_leaf) = match node {
                NodeRef::Leaf(i) => (true, Vec3::ZERO, self.leaf_intensity(i), i),
                NodeRef::Node(_) => {
                    let v: NodeView = self.view(node);
                    let b = rb.cluster_bound(&v.bounds, &v.cone, v.intensity, clamp);
                    (false, b, v.intensity, v.rep_leaf)
                }
            };
            if intensity == Vec3::ZERO || (bound == Vec3::ZERO && !leaf) {
                return; // nothing below can contribute: no evaluation, not counted in the cut
            }
            let (rep_intensity, rep_value) = match parent {
                Some((rep, ri, value)) if rep == rep_leaf => (ri, value),
                _ => {
                    let (light, ri) = self.leaf_representative(rep_leaf);
                    rays += 1;
                    (ri, eval(light))
                }
            };
            let estimate = if leaf {
                rep_value
            } else {
                scaled(intensity, rep_intensity, rep_value)
            };
            add(total, estimate, 1.0);
            if leaf {
                add(done, estimate, 1.0);
                *finished += 1;
            } else {
                heap.push(Entry {
                    key: mean3(bound),
                    node,
                    rep: rep_leaf,
                    rep_intensity,
                    rep_value,
                    estimate,
                });
            }
        };
        visit(root, None, heap, &mut total, &mut done, &mut finished);
        while let Some(top) = heap.peek() {
            let threshold = f64::from(s.error) * (total.0.x + total.0.y + total.0.z) / 3.0;
            if f64::from(top.key) <= threshold || heap.len() + finished >= s.max_cut {
                break;
            }
            let Some(top) = heap.pop() else { break };
            add(&mut total, top.estimate, -1.0);
            if let Some((a, b)) = self.children(top.node) {
                let parent = Some((top.rep, top.rep_intensity, top.rep_value));
                visit(a, parent, heap, &mut total, &mut done, &mut finished);
                visit(b, parent, heap, &mut total, &mut done, &mut finished);
            }
        }
        let cut_size = (heap.len() + finished) as u32;
        let mut error_bound = 0.0f64;
        for e in heap.iter() {
            add(&mut done, e.estimate, 1.0);
            error_bound += f64::from(e.key);
        }
        CutResult {
            estimate: Contribution {
                value: done.0.as_vec3(),
                removed: done.1.as_vec3(),
            },
            error_bound: error_bound as f32,
            stats: CutStats {
                cut_size,
                shadow_rays: rays,
            },
        }
    }
}
