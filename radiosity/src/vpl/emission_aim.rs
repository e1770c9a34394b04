//! Where the caustic photon walk ([`crate::vpl::photons`]) sends its first segments: partly
//! towards the scene's mirror and glass objects, weighted so the flux stays unbiased.

use crate::scene::Scene;
use glam::Vec3;

/// Share of the photon paths whose first segment is aimed at the specular surfaces.
const AIMED: f32 = 0.5;

/// Most bounding spheres aimed at; a scene with more specular meshes gets one sphere
/// around all of them.
const MAX_TARGETS: usize = 16;

/// Where the photon walk's first segments go: half are cosine-distributed as a luminaire
/// emits, half uniform in the cone of one bounding sphere of the specular meshes (chosen
/// uniformly), weighted by the mixture's density (one-sample multiple importance sampling,
/// Veach 1997), so the flux stays unbiased. Light that leaves a luminaire towards a glass or
/// mirror object is what makes the direct caustics; aiming there (Jensen's projection maps)
/// multiplies their photons by the inverse of the objects' share of the emitted light.
#[derive(Clone, Debug, PartialEq)]
pub struct EmissionAim {
    /// Bounding spheres `(centre, radius)` of the specular meshes.
    targets: Vec<(Vec3, f32)>,
}

impl EmissionAim {
    /// The bounding spheres of `scene`'s mirror and glass meshes (`None` without any).
    ///
    /// ```
    /// use radiosity::glam::{Vec2, Vec3};
    /// use radiosity::vpl::emission_aim::EmissionAim;
    /// let glass = radiosity::scene::cornell::cornell_variant("cornell-glass")?;
    /// let aim = EmissionAim::new(&glass).unwrap();
    /// let (x, n) = (Vec3::new(278.0, 548.7, 279.5), -Vec3::Y); // on the luminaire
    /// let (dir, factor) = aim.sample(x, n, Vec2::new(0.25, 0.5)).unwrap();
    /// // Leaving the luminaire's face; the cosine half of the mixture bounds the weight by 2.
    /// assert!(dir.dot(n) > 0.0 && factor > 0.0 && factor <= 2.0);
    /// assert!(EmissionAim::new(&radiosity::cornell_box()?).is_none());
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn new(scene: &Scene) -> Option<Self> {
        let mut boxes: Vec<(String, Vec3, Vec3)> = Vec::new();
        for t in 0..scene.triangle_count() {
            if !scene
                .material(scene.triangle_material(t))
                .brdf()
                .is_specular()
            {
                continue;
            }
            let name = scene.triangle_mesh_name(t);
            let [a, b, c] = scene.triangle(t);
            let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
            match boxes.iter_mut().find(|(n, _, _)| n == name) {
                Some((_, l, h)) => (*l, *h) = (l.min(lo), h.max(hi)),
                None => boxes.push((name.to_string(), lo, hi)),
            }
        }
        if boxes.len() > MAX_TARGETS {
            let lo = boxes.iter().fold(Vec3::INFINITY, |m, (_, l, _)| m.min(*l));
            let hi = boxes
                .iter()
                .fold(Vec3::NEG_INFINITY, |m, (_, _, h)| m.max(*h));
            boxes = vec![(String::new(), lo, hi)];
        }
        let targets: Vec<(Vec3, f32)> = boxes
            .iter()
            .map(|(_, l, h)| ((*l + *h) * 0.5, (*h - *l).length() * 0.5))
            .filter(|(c, r)| c.is_finite() && r.is_finite() && *r > 0.0)
            .collect();
        (!targets.is_empty()).then_some(Self { targets })
    }

    /// The cone of target `i` seen from `x`: its unit axis and `1 − cos θ_max` (`None` if
    /// `x` lies inside the sphere, which then takes no part).
    fn cone(&self, i: usize, x: Vec3) -> Option<(Vec3, f32)> {
        let (c, r) = self.targets[i];
        let d = c - x;
        let d2 = d.length_squared();
        let r2 = r * r;
        if d2 <= r2 * 1.000_001 {
            return None;
        }
        let sin2 = r2 / d2;
        let cos_max = (1.0 - sin2).sqrt();
        // 1 − cos θ_max without the cancellation of small cones.
        Some((d / d2.sqrt(), sin2 / (1.0 + cos_max)))
    }

    /// The mixture's density (solid angle) of direction `w` leaving `x` (normal `n`).
    fn pdf(&self, x: Vec3, n: Vec3, w: Vec3) -> f32 {
        let k = self.targets.len() as f32;
        let mut aimed = 0.0;
        for i in 0..self.targets.len() {
            aimed += match self.cone(i, x) {
                Some((axis, one_minus)) if w.dot(axis) >= 1.0 - one_minus => {
                    1.0 / (2.0 * std::f32::consts::PI * one_minus)
                }
                Some(_) => 0.0,
                None => n.dot(w).max(0.0) / std::f32::consts::PI,
            };
        }
        (1.0 - AIMED) * n.dot(w).max(0.0) / std::f32::consts::PI + AIMED * aimed / k
    }

    /// A direction leaving the luminaire point `x` (emitting normal `n`) from `u`, and the
    /// factor `(cos θ/π) / pdf` the path's flux (`π·Le/pdf_area`) takes; `None` below the
    /// luminaire's face.
    pub fn sample(&self, x: Vec3, n: Vec3, u: glam::Vec2) -> Option<(Vec3, f32)> {
        let cosine = |u: glam::Vec2| {
            crate::scene::geometry::Frame::from_normal(n)
                .to_world(sampling::warp::cosine_hemisphere_f32(u))
        };
        let w = if u.x < AIMED {
            let k = self.targets.len();
            let v = u.x / AIMED * k as f32;
            let i = (v as usize).min(k - 1);
            let ux = (v - i as f32).clamp(0.0, 1.0 - f32::EPSILON);
            match self.cone(i, x) {
                Some((axis, one_minus)) => {
                    let cos_t = 1.0 - ux * one_minus;
                    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                    let phi = 2.0 * std::f32::consts::PI * u.y;
                    let local = Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
                    crate::scene::geometry::Frame::from_normal(axis).to_world(local)
                }
                None => cosine(glam::Vec2::new(ux, u.y)),
            }
        } else {
            cosine(glam::Vec2::new(
                ((u.x - AIMED) / (1.0 - AIMED)).min(1.0 - f32::EPSILON),
                u.y,
            ))
        };
        let cos = n.dot(w);
        if cos <= 0.0 {
            return None;
        }
        let pdf = self.pdf(x, n, w);
        (pdf > 0.0).then(|| (w, cos / std::f32::consts::PI / pdf))
    }
}
