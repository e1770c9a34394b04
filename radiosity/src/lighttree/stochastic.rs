//! Stochastic lightcuts (Yuksel 2019): a cut of `k` clusters is chosen by the error bounds
//! alone (no evaluation), then each cluster's light is estimated by *one* of its lights,
//! drawn by descending the tree and taking each child with probability proportional to its
//! importance, and weighted by `1 / p`. Every light that can contribute has a positive
//! probability (an importance is zero only where the conservative bound is), so the estimate
//! is unbiased for the sum over all lights; its variance falls as the cut grows, and the cut
//! size is the number of samples (shadow rays) per receiver.

use crate::lighttree::bounds::ReceiverBounds;
use crate::lighttree::build::{LightTree, NodeRef};
use crate::lighttree::cut::{CutResult, CutScratch, CutStats, Entry, mean3};
use crate::lighttree::light::{Contribution, Receiver};
use glam::{DVec3, Vec3};
use rand::{Rng, SeedableRng};

/// The random number generator the stochastic cut is meant to be driven with: small and fast,
/// seeded per receiver (e.g. from a hash of the render seed, pixel and pass) so that images do
/// not depend on the thread count.
pub type SampleRng = rand::rngs::SmallRng;

/// A [`SampleRng`] seeded with `key`.
pub fn sample_rng(key: u64) -> SampleRng {
    SampleRng::seed_from_u64(key)
}

impl LightTree {
    /// Importance of node `r` at `rx` for the descent ([`crate::lighttree::bounds::importance`]).
    pub fn node_importance(&self, r: NodeRef, rx: &Receiver, clamp: f32) -> f64 {
        self.view_importance(r, &ReceiverBounds::new(rx), clamp)
    }

    #[inline]
    fn view_importance(&self, r: NodeRef, rb: &ReceiverBounds, clamp: f32) -> f64 {
        let v = self.view(r);
        rb.importance(&v.bounds, &v.cone, v.intensity, clamp)
    }

    /// Draws one light below `r` by importance: its light index and probability, or `None`
    /// when nothing below can contribute at `rx`.
    pub fn sample_light<R: Rng + ?Sized>(
        &self,
        r: NodeRef,
        rx: &Receiver,
        clamp: f32,
        rng: &mut R,
    ) -> Option<(u32, f64)> {
        self.sample_with(r, &ReceiverBounds::new(rx), clamp, rng)
    }

    fn sample_with<R: Rng + ?Sized>(
        &self,
        r: NodeRef,
        rb: &ReceiverBounds,
        clamp: f32,
        rng: &mut R,
    ) -> Option<(u32, f64)> {
        let mut node = r;
        let mut p = 1.0f64;
        while let Some((a, b)) = self.children(node) {
            let ia = self.view_importance(a, rb, clamp);
            let ib = self.view_importance(b, rb, clamp);
            let sum = ia + ib;
            if sum.is_nan() || sum <= 0.0 {
                return None;
            }
            let pa = ia / sum;
            if rng.random::<f64>() < pa {
                node = a;
                p *= pa;
            } else {
                node = b;
                p *= 1.0 - pa;
            }
        }
        match node {
            NodeRef::Leaf(i) => Some((self.leaf_light(i), p)),
            NodeRef::Node(_) => None,
        }
    }

    /// The stochastic-lightcut estimate at `rx` with `samples` clusters (at least 1): unbiased
    /// for `Σ_i eval(i)` over all lights, where `eval` is as for [`LightTree::lightcut`]. The
    /// cut is refined largest bound first; leaves in it are evaluated exactly.
    ///
    /// ```
    /// use radiosity::lighttree::{CutScratch, Light, LightTree, Receiver};
    /// use radiosity::scene::brdf::Brdf;
    /// use glam::Vec3;
    /// use rand::SeedableRng;
    /// let lights: Vec<Light> = (0..500)
    ///     .map(|i| Light { position: Vec3::new((i % 25) as f32 * 0.1, 2.0, (i / 25) as f32 * 0.1),
    ///         normal: -Vec3::Y, power: Vec3::ONE, incident: Vec3::ZERO, incoming: Vec3::ZERO,
    ///         lobe: None })
    ///     .collect();
    /// let tree = LightTree::build(&lights, 1).unwrap();
    /// let rx = Receiver { position: Vec3::ZERO, normal: Vec3::Y, wo: Vec3::Y,
    ///     brdf: Brdf::lambertian(Vec3::splat(0.5)) };
    /// let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    /// let r = tree.stochastic_cut(&rx, f32::INFINITY, 16, &mut CutScratch::new(), &mut rng,
    ///     |i| lights[i as usize].contribution(&rx, f32::INFINITY));
    /// assert_eq!(r.stats.cut_size, 16);
    /// assert!(r.stats.shadow_rays <= 16 && r.estimate.value.x > 0.0);
    /// ```
    pub fn stochastic_cut<R, F>(
        &self,
        rx: &Receiver,
        clamp: f32,
        samples: usize,
        scratch: &mut CutScratch,
        rng: &mut R,
        mut eval: F,
    ) -> CutResult
    where
        R: Rng + ?Sized,
        F: FnMut(u32) -> Contribution,
    {
        let heap = &mut scratch.heap;
        heap.clear();
        let Some(root) = self.root() else {
            return CutResult::default();
        };
        let samples = samples.max(1);
        let rb = ReceiverBounds::new(rx);
        // Leaves are evaluated exactly as they enter the cut; clusters bounded by zero are
        // dropped (nothing below them contributes, and they need no sample).
        let mut acc = (DVec3::ZERO, DVec3::ZERO);
        let mut rays = 0u32;
        let mut leaves = 0usize;
        let mut pending = [Some(root), None];
        loop {
            for node in pending.iter_mut().filter_map(Option::take) {
                match self.entering(node, &rb, clamp) {
                    Entering::Zero => {}
                    Entering::Leaf(light) => {
                        rays += 1;
                        let c = eval(light);
                        acc.0 += c.value.as_dvec3();
                        acc.1 += c.removed.as_dvec3();
                        leaves += 1;
                    }
                    Entering::Cluster(e) => heap.push(e),
                }
            }
            // Largest bound first, while a refinement (one cluster out, two in) still fits.
            if heap.len() + leaves >= samples {
                break;
            }
            let Some(top) = heap.pop() else { break };
            let Some((a, b)) = self.children(top.node) else {
                break; // unreachable: only internal nodes enter the heap
            };
            pending = [Some(a), Some(b)];
        }
        let cut_size = (heap.len() + leaves) as u32;
        for e in heap.drain() {
            if let Some((light, p)) = self.sample_with(e.node, &rb, clamp, rng) {
                rays += 1;
                let c = eval(light);
                acc.0 += c.value.as_dvec3() / p;
                acc.1 += c.removed.as_dvec3() / p;
            }
        }
        CutResult {
            estimate: Contribution {
                value: acc.0.as_vec3(),
                removed: acc.1.as_vec3(),
            },
            error_bound: 0.0,
            stats: CutStats {
                cut_size,
                shadow_rays: rays,
            },
        }
    }

    /// How a node enters a stochastic cut.
    fn entering(&self, node: NodeRef, rb: &ReceiverBounds, clamp: f32) -> Entering {
        match node {
            NodeRef::Leaf(i) if self.leaf_intensity(i) == Vec3::ZERO => Entering::Zero,
            NodeRef::Leaf(i) => Entering::Leaf(self.leaf_light(i)),
            NodeRef::Node(_) => {
                let v = self.view(node);
                if v.intensity == Vec3::ZERO {
                    return Entering::Zero;
                }
                let bound = rb.cluster_bound(&v.bounds, &v.cone, v.intensity, clamp);
                if bound == Vec3::ZERO {
                    Entering::Zero
                } else {
                    Entering::Cluster(Entry {
                        key: mean3(bound),
                        node,
                        rep: v.rep_leaf,
                        rep_intensity: Vec3::ZERO,
                        rep_value: Contribution::ZERO,
                        estimate: Contribution::ZERO,
                    })
                }
            }
        }
    }
}

/// A node entering a stochastic cut.
enum Entering {
    /// Nothing below it contributes.
    Zero,
    /// A leaf: its light, evaluated exactly.
    Leaf(u32),
    /// A cluster to refine or sample.
    Cluster(Entry),
}
