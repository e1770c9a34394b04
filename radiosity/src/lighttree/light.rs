//! One VPL as the light tree sees it, the shading point it lights, and its exact (unshadowed)
//! contribution — the formula of the CPU gathers, restated so that the cluster bounds can be
//! checked against it.
//!
//! A VPL at `y` (unit normal `n_y`) lights a point `x` (unit normal `n_x`, viewed from `ω_o`)
//! with
//!
//! `c = f_x(ω_i, ω_o) ⊙ I_y(−ω_i) · min(G, clamp)`,  `G = cosθ_x cosθ_y / r²`,
//!
//! where `ω_i = (y − x)/r` and `I_y(ω) = power/π + incident ⊙ f_s,y(incoming, ω)`: the VPL's
//! diffuse flux plus its glossy lobe evaluated towards `x` ("delaying the last BRDF
//! evaluation", as the general gather does). For a Lambertian receiver `f_x = ρ/π`, which is
//! the fast path's `ρ/π² · power · min(G, clamp)`. The shadow ray is the caller's: the cut
//! kernels ask a closure for the visible contribution.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::brdf::{Brdf, phong_lobe};
use crate::vpl::Vpl;
use glam::Vec3;
use std::f32::consts::PI;
use std::ops::{Add, AddAssign, Mul};

/// A normalised modified-Phong lobe `ρs·(n+2)/(2π)·cosⁿα` (see [`crate::scene::brdf`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhongLobe {
    /// `ρs` per channel.
    pub reflectance: Vec3,
    /// The exponent `n ≥ 0`.
    pub exponent: f32,
}

impl PhongLobe {
    /// The lobe's largest value, `ρs·(n+2)/(2π)` (at `cos α = 1`).
    #[inline]
    pub fn peak(&self) -> Vec3 {
        self.reflectance * ((self.exponent + 2.0) / (2.0 * PI))
    }
}

/// A VPL with what shading it needs (its lobe resolved from the scene's materials).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position.
    pub position: Vec3,
    /// Unit normal of the lit side.
    pub normal: Vec3,
    /// Diffuse flux (radiant intensity `power·cosθ/π`).
    pub power: Vec3,
    /// Flux that arrived, weighting the glossy lobe (zero without one).
    pub incident: Vec3,
    /// Unit direction back to where the light came from.
    pub incoming: Vec3,
    /// The VPL's glossy lobe (`None`: Lambertian or a luminaire).
    pub lobe: Option<PhongLobe>,
}

impl Light {
    /// The light of `vpl`, its lobe taken from its material in `scene` exactly as the general
    /// gather does (a glossy material and a non-zero incident flux). Every power is scaled by
    /// `scale` (interleaved sampling gives each subset `n²` times the power).
    ///
    /// ```
    /// use radiosity::lighttree::Light;
    /// let scene = radiosity::cornell_box().unwrap();
    /// let cfg = radiosity::RenderConfig::default();
    /// let set = radiosity::walk(&scene, &cfg).unwrap();
    /// let l = Light::from_vpl(&set.vpls[0], &scene, 1.0);
    /// assert!(l.lobe.is_none() && l.power == set.vpls[0].power);
    /// ```
    pub fn from_vpl(vpl: &Vpl, scene: &Scene, scale: f32) -> Self {
        let lobe = vpl
            .delayed_lobe(scene)
            .map(|(reflectance, exponent)| PhongLobe {
                reflectance,
                exponent,
            });
        Self {
            position: vpl.position,
            normal: vpl.normal,
            power: vpl.power * scale,
            incident: vpl.incident * scale,
            incoming: vpl.incoming,
            lobe,
        }
    }

    /// The largest radiant intensity per unit cosine over all directions:
    /// `power/π + incident ⊙ ρs·(n+2)/(2π)`. The light tree sums it into cluster powers, and
    /// [`Light::contribution`] never exceeds `f_x ⊙ intensity_bound · min(G, clamp)`.
    #[inline]
    pub fn intensity_bound(&self) -> Vec3 {
        let diffuse = self.power * (1.0 / PI);
        match self.lobe {
            Some(l) => diffuse + self.incident * l.peak(),
            None => diffuse,
        }
    }

    /// Checks that every field is finite, the powers non-negative and the normal of unit
    /// length; the tree build refuses anything else.
    pub fn check(&self) -> Result<()> {
        let finite = self.position.is_finite()
            && self.normal.is_finite()
            && self.incoming.is_finite()
            && self.power.is_finite()
            && self.incident.is_finite();
        let lobe_ok = self.lobe.is_none_or(|l| {
            l.reflectance.is_finite()
                && l.reflectance.min_element() >= 0.0
                && l.exponent.is_finite()
                && l.exponent >= 0.0
        });
        if !finite
            || !lobe_ok
            || self.power.min_element() < 0.0
            || self.incident.min_element() < 0.0
            || (self.normal.length() - 1.0).abs() > 1e-3
        {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!(
                    "a VPL at {:?} has a non-finite or negative power or a non-unit normal",
                    self.position
                ),
            });
        }
        Ok(())
    }

    /// The exact contribution to `rx` without visibility: the formula of the module docs, the
    /// clamp `clamp` an absolute bound on `G` (`f32::INFINITY`: none). `removed` is what the
    /// clamp took away (for the energy accounting and compensation).
    ///
    /// ```
    /// use radiosity::lighttree::{Light, Receiver};
    /// use radiosity::scene::brdf::Brdf;
    /// use glam::Vec3;
    /// let l = Light { position: Vec3::new(0.0, 2.0, 0.0), normal: -Vec3::Y, power: Vec3::ONE,
    ///     incident: Vec3::ZERO, incoming: Vec3::ZERO, lobe: None };
    /// let rx = Receiver { position: Vec3::ZERO, normal: Vec3::Y, wo: Vec3::Y,
    ///     brdf: Brdf::lambertian(Vec3::splat(0.5)) };
    /// let c = l.contribution(&rx, f32::INFINITY);
    /// // ρ/π · power/π · 1/r²
    /// let expect = 0.5 / std::f32::consts::PI.powi(2) / 4.0;
    /// assert!((c.value.x - expect).abs() < 1e-7 && c.removed == Vec3::ZERO);
    /// ```
    #[inline]
    pub fn contribution(&self, rx: &Receiver, clamp: f32) -> Contribution {
        let d = self.position - rx.position;
        let cx = rx.normal.dot(d);
        let cy = -self.normal.dot(d);
        if cx <= 0.0 || cy <= 0.0 {
            return Contribution::ZERO;
        }
        let r2 = d.length_squared();
        // (cx/r²)(cy/r²) as the gathers compute it (r⁴ underflows sooner).
        let g = (cx / r2) * (cy / r2);
        if !g.is_finite() {
            return Contribution::ZERO;
        }
        let wi = d / r2.sqrt();
        let mut intensity = self.power * (1.0 / PI);
        if let Some(l) = self.lobe {
            intensity += self.incident
                * phong_lobe(l.reflectance, l.exponent, self.normal, self.incoming, -wi);
        }
        let e = rx.brdf.eval(rx.normal, wi, rx.wo) * intensity;
        let gc = g.min(clamp);
        Contribution {
            value: e * gc,
            removed: e * (g - gc),
        }
    }
}

/// A shading point: position, unit normal of the side seen, unit direction to the viewer, and
/// its BRDF (Lambertian or with a modified-Phong lobe; a mirror receives no VPL light).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Receiver {
    /// Position.
    pub position: Vec3,
    /// Unit normal facing the viewer.
    pub normal: Vec3,
    /// Unit direction towards the viewer.
    pub wo: Vec3,
    /// The BRDF.
    pub brdf: Brdf,
}

/// The light one VPL (or a cluster's estimate) sends to a receiver: the clamped value and the
/// part the clamp removed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contribution {
    /// Radiance with the clamped geometry term.
    pub value: Vec3,
    /// Radiance the clamp removed (zero where it did not act).
    pub removed: Vec3,
}

impl Contribution {
    /// Nothing.
    pub const ZERO: Self = Self {
        value: Vec3::ZERO,
        removed: Vec3::ZERO,
    };

    /// A contribution the clamp did not touch.
    pub fn new(value: Vec3) -> Self {
        Self {
            value,
            removed: Vec3::ZERO,
        }
    }
}

impl Add for Contribution {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            value: self.value + o.value,
            removed: self.removed + o.removed,
        }
    }
}

impl AddAssign for Contribution {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// Per-channel scaling (a representative's light scaled to its cluster's power).
impl Mul<Vec3> for Contribution {
    type Output = Self;
    fn mul(self, s: Vec3) -> Self {
        Self {
            value: self.value * s,
            removed: self.removed * s,
        }
    }
}
