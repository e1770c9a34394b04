//! Phase 1 of Instant Radiosity: the virtual point lights and the ways they are made —
//! Keller's quasi-random walk ([`walk`](mod@walk)), the bidirectional selection of walk candidates where
//! the camera looks ([`bidirectional`]), light paths sampled by a Metropolis chain
//! ([`metropolis`]), reverse VPLs at the second vertices of camera paths ([`reverse`]), and
//! culling before the gather ([`cull`]).

pub mod bidirectional;
pub mod cull;
pub mod emission_aim;
pub mod metropolis;
pub mod photons;
pub mod reverse;
pub mod walk;

pub use walk::{
    WalkPlan, WalkSettings, depth_counts, generate_vpls, resolve_absorption, walk, walk_dims,
    walk_planned,
};

use crate::scene::Scene;
use glam::Vec3;

/// A virtual point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vpl {
    /// Position on the surface.
    pub position: Vec3,
    /// Unit normal of the side the VPL lights (the emitting face of a luminaire, or the side
    /// the incoming light arrived on for a reflection).
    pub normal: Vec3,
    /// Unit direction pointing back to where the light came from (the previous path vertex);
    /// zero for a VPL on a luminaire, which emits rather than reflects.
    pub incoming: Vec3,
    /// Flux it re-emits (per channel), so that it lights a point at distance `r` with radiant
    /// intensity `power·cosθ/π`. The powers of all depth-0 VPLs sum to the luminaires' flux.
    /// On a glossy surface this is the diffuse part only (see [`Vpl::incident`]).
    pub power: Vec3,
    /// On a glossy surface, the flux that arrived (from [`Vpl::incoming`], divided by `N_j`
    /// like `power`): the gather adds the lobe's intensity `incident·f_s(incoming, ω)·cosθ`
    /// towards each shaded point ("delaying the last BRDF evaluation"). Zero on Lambertian
    /// surfaces and luminaires.
    pub incident: Vec3,
    /// Material index of the surface (for a depth-0 VPL: the luminaire's).
    pub material: u32,
    /// Index of the light path.
    pub path: u32,
    /// Number of reflections before this vertex (0: on a luminaire).
    pub depth: u32,
}

impl Vpl {
    /// The glossy lobe whose evaluation the VPL delays to the gather: its material's Phong
    /// reflectance `ρs` and exponent, if that material is glossy and flux arrived
    /// ([`Vpl::incident`] ≠ 0); `None` on a diffuse surface, a luminaire, or an unknown
    /// material index.
    ///
    /// ```
    /// let scene = radiosity::scene::cornell::cornell_variant("cornell-glossy")?;
    /// let set = radiosity::walk(&scene, &radiosity::RenderConfig::default())?;
    /// for v in &set.vpls {
    ///     assert_eq!(v.delayed_lobe(&scene).is_some(), v.incident != glam::Vec3::ZERO);
    /// }
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn delayed_lobe(&self, scene: &Scene) -> Option<(Vec3, f32)> {
        match scene.materials().get(self.material as usize)?.specular {
            crate::scene::brdf::Specular::Glossy {
                reflectance,
                exponent,
            } if self.incident != Vec3::ZERO => Some((reflectance, exponent)),
            _ => None,
        }
    }
}

/// The VPLs of a walk, in path order (path 0's vertices first), with the walk's bookkeeping.
#[derive(Clone, Debug, Default)]
pub struct VplSet {
    /// The VPLs.
    pub vpls: Vec<Vpl>,
    /// `N_j`: how many paths were continued to depth `j` (index 0: all `N` paths). Escaped
    /// paths still count: their missing VPLs are the estimate's zeros.
    pub depth_counts: Vec<u64>,
    /// The `ρ̄` used.
    pub absorption: f32,
}

impl VplSet {
    /// Number of light paths `N`.
    pub fn paths(&self) -> u64 {
        self.depth_counts.first().copied().unwrap_or(0)
    }

    /// Deepest bounce any path was continued to.
    pub fn max_depth(&self) -> usize {
        self.depth_counts.len().saturating_sub(1)
    }

    /// Total power per channel (W), summed in `f64` in the order of the list.
    ///
    /// ```
    /// use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
    /// let cfg = RenderConfig { walk: WalkSettings { paths: 16, ..Default::default() }, ..Default::default() };
    /// let set = walk(&cornell_box()?, &cfg)?;
    /// let p = set.power();
    /// let by_depth: f32 = set.power_by_depth().iter().map(|v| v.x).sum();
    /// assert!((p[0] - f64::from(by_depth)).abs() < 1e-3 * p[0]);
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn power(&self) -> [f64; 3] {
        self.vpls.iter().fold([0.0; 3], |s, v| {
            [
                s[0] + f64::from(v.power.x),
                s[1] + f64::from(v.power.y),
                s[2] + f64::from(v.power.z),
            ]
        })
    }

    /// Total power of the VPLs at each depth.
    pub fn power_by_depth(&self) -> Vec<Vec3> {
        let mut out = vec![Vec3::ZERO; self.depth_counts.len()];
        for v in &self.vpls {
            // A depth without a count (only in a hand-built set) has no slot to add to.
            if let Some(o) = out.get_mut(v.depth as usize) {
                *o += v.power;
            }
        }
        out
    }
}
