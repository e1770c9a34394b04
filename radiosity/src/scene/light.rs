//! Area lights: every emissive triangle, chosen in proportion to its power.

use crate::scene::geometry::{TriInfo, mean3};
use crate::scene::material::Material;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// A point sampled on a luminaire.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// The point.
    pub position: Vec3,
    /// The emitting (front) unit normal.
    pub normal: Vec3,
    /// Emitted radiance there.
    pub emission: Vec3,
    /// Probability density with respect to area (triangle choice × uniform on the triangle).
    pub pdf_area: f32,
    /// Triangle index in the scene.
    pub triangle: u32,
}

/// Chooses an emissive triangle with probability proportional to its power
/// `π·mean(Le)·area`, then a uniform point on it.
#[derive(Clone, Debug)]
pub struct LightSampler {
    tris: Vec<u32>,
    verts: Vec<[Vec3; 3]>,
    normals: Vec<Vec3>,
    emission: Vec<Vec3>,
    areas: Vec<f32>,
    /// Cumulative selection probabilities; `cdf[k]` = P(choice ≤ k), last entry 1.
    cdf: Vec<f64>,
    probs: Vec<f32>,
    power: Vec3,
}

impl LightSampler {
    pub(crate) fn new(
        tris: &[[Vec3; 3]],
        info: &[TriInfo],
        materials: &[Material],
    ) -> Option<Self> {
        let mut s = LightSampler {
            tris: Vec::new(),
            verts: Vec::new(),
            normals: Vec::new(),
            emission: Vec::new(),
            areas: Vec::new(),
            cdf: Vec::new(),
            probs: Vec::new(),
            power: Vec3::ZERO,
        };
        let mut weights = Vec::new();
        for (i, t) in info.iter().enumerate() {
            let m = &materials[t.material as usize];
            if !m.is_emissive() {
                continue;
            }
            s.tris.push(i as u32);
            s.verts.push(tris[i]);
            s.normals.push(t.normal);
            s.emission.push(m.emission);
            s.areas.push(t.area);
            s.power += PI * m.emission * t.area;
            weights.push(f64::from(mean3(m.emission)) * f64::from(t.area));
        }
        let total: f64 = weights.iter().sum();
        if s.tris.is_empty() || total.is_nan() || total <= 0.0 {
            return None;
        }
        let mut acc = 0.0;
        for w in &weights {
            acc += w / total;
            s.cdf.push(acc);
            s.probs.push((w / total) as f32);
        }
        if let Some(last) = s.cdf.last_mut() {
            *last = 1.0;
        }
        Some(s)
    }

    /// Number of emissive triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether there is no light (never true for a built scene).
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Total emitted flux per channel, `Σ π·Le·A` (Lambertian emitters).
    pub fn power(&self) -> Vec3 {
        self.power
    }

    /// Total emitting area.
    pub fn area(&self) -> f32 {
        self.areas.iter().sum()
    }

    /// Maps a point of the unit square to a light sample: `u.x` chooses the triangle (and is
    /// then rescaled to `[0,1)` inside the chosen interval so no stratification is lost),
    /// `(u.x', u.y)` picks the point uniformly on it.
    pub fn sample(&self, u: Vec2) -> LightSample {
        let x = f64::from(u.x);
        let k = self
            .cdf
            .partition_point(|&c| c <= x)
            .min(self.tris.len() - 1);
        let lo = if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let p = self.cdf[k] - lo;
        let ux = if p > 0.0 {
            (((x - lo) / p) as f32).clamp(0.0, ONE_MINUS_EPS)
        } else {
            0.0
        };
        let b = sampling::warp::uniform_triangle_f32(Vec2::new(ux, u.y));
        // Keep the point 1e-5 (in barycentrics) off the edges: a sequence's exact values put
        // points *on* a luminaire's edge, where it meets a wall, and a ray leaving from the
        // junction of two faces can slip between them. The light shrinks by 1e-5 relative;
        // the emitted power (carried by the pdf, below) is unchanged.
        let b = (b + Vec3::splat(EDGE_INSET)) / (1.0 + 3.0 * EDGE_INSET);
        let v = &self.verts[k];
        LightSample {
            position: v[0] * b.x + v[1] * b.y + v[2] * b.z,
            normal: self.normals[k],
            emission: self.emission[k],
            pdf_area: self.probs[k] / self.areas[k],
            triangle: self.tris[k],
        }
    }

    /// The area density with which [`LightSampler::sample`] picks points of emissive triangle
    /// `triangle` (scene index), or 0 if it is not a light.
    pub fn pdf_area(&self, triangle: u32) -> f32 {
        match self.tris.binary_search(&triangle) {
            Ok(k) => self.probs[k] / self.areas[k],
            Err(_) => 0.0,
        }
    }
}

/// Barycentric inset of sampled light points (see [`LightSampler::sample`]).
const EDGE_INSET: f32 = 1e-5;

/// The largest f32 below one.
pub(crate) const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;
