//! Next-event estimation through one planar mirror: the luminaires' *virtual images*.
//!
//! A planar ideal mirror shows every luminaire as a virtual luminaire behind it, the
//! luminaire reflected across the mirror's plane and seen only through the mirror's outline
//! (the method of images of geometric optics; in rendering, e.g. the "virtual light sources"
//! of Wallace, Cohen & Greenberg 1987 for specular radiosity). Light that reaches a diffuse
//! point `x` from a luminaire via one mirror reflection is a caustic path L-S-D: a
//! cosine-sampled ray finds it only when it happens to hit the small reflection of the
//! luminaire, which is the speckle noise of mirror scenes. Sampling the image directly turns
//! it into ordinary next-event estimation: a light point `y` is sampled by area as usual, its
//! image `y'` is `y` reflected across the plane, and the connection `x → y'` is valid if it
//! crosses the plane inside the mirror triangle (at the reflection point `p`), `x` and `y` lie
//! on the same side of the plane (mirrors are two-sided here, as every reflector), and both
//! legs `x → p`, `p → y` are unoccluded. Reflection preserves lengths and angles, so the
//! unfolded geometry term is that of `x` and `y'`: `G = cosθ_x cosθ_y' / |x − y'|²`, and the
//! estimate is `f_x · ρ_mirror · Le · G / pdf_area(y)`.
//!
//! Each mirror triangle is its own virtual-image window; their windows partition the mirror,
//! so summing one sample per triangle estimates the whole one-bounce mirror light.
//!
//! The same paths are also found by the cosine-sampled continuation that reflects off the
//! mirror into the luminaire. The two are combined by multiple importance sampling with the
//! balance heuristic (Veach 1997, ch. 9): both strategies' densities are expressed in solid
//! angle at `x`; the image's is `pdf_area(y) · r² / cosθ_y` with `r` the unfolded distance
//! `|x − p| + |p − y|` — exactly a direct light's conversion — and the continuation's is
//! `cosθ_x / π`.

use crate::scene::Scene;
use crate::scene::brdf::Specular;
use glam::{Vec2, Vec3};
use rand::Rng;
use rand::rngs::SmallRng;
use std::f32::consts::PI;

/// The least mirror area of a plane, as a fraction of the squared scene diagonal, that
/// [`MirrorImages::worth_it`] keeps as windows (in the Cornell box, about 67 × 67 mm).
pub const MIN_WINDOW_AREA: f32 = 0.005;

/// One planar ideal-mirror triangle.
#[derive(Clone, Copy, Debug)]
struct PlanarMirror {
    verts: [Vec3; 3],
    /// Unit plane normal (the triangle's geometric normal; its sign carries no meaning, the
    /// mirror reflects on both sides).
    normal: Vec3,
    /// Plane offset: `normal · v` for every point `v` of the plane.
    offset: f32,
    reflectance: Vec3,
}

/// The scene's planar ideal-mirror triangles, for next-event estimation through their
/// virtual images of the luminaires (see the module).
#[derive(Clone, Debug, Default)]
pub struct MirrorImages {
    mirrors: Vec<PlanarMirror>,
    /// The scene triangle of each window, ascending.
    triangles: Vec<u32>,
}

impl MirrorImages {
    /// Collects every triangle of `scene` with an ideal-mirror material (glass is not a
    /// mirror: its Fresnel split is left to the continuation rays). Degenerate triangles are
    /// skipped.
    pub fn new(scene: &Scene) -> Self {
        let mut mirrors = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..scene.triangle_count() {
            let mat = scene.material(scene.triangle_material(i));
            let Specular::Mirror { reflectance } = mat.specular else {
                continue;
            };
            let normal = scene.triangle_normal(i);
            if reflectance == Vec3::ZERO || !normal.is_finite() || normal == Vec3::ZERO {
                continue;
            }
            let verts = scene.triangle(i);
            mirrors.push(PlanarMirror {
                verts,
                normal,
                offset: normal.dot(verts[0]),
                reflectance,
            });
            triangles.push(i as u32);
        }
        Self { mirrors, triangles }
    }

    /// The windows that pay for themselves in the gather: the mirror triangles of planes
    /// whose mirror area (summed over the coplanar triangles) is at least
    /// [`MIN_WINDOW_AREA`] of the squared scene diagonal. Every window costs a connection
    /// test per luminaire VPL at every shaded point and pass, and carries light in proportion
    /// to the solid angle it spans; the facets of a tessellated curved mirror span little
    /// each, and their light is left to the caustic photons ([`crate::vpl::photons`]).
    ///
    /// ```
    /// use radiosity::trace::mirror_images::MirrorImages;
    /// use radiosity::scene::cornell::cornell_variant;
    /// let block = cornell_variant("cornell-mirror")?;
    /// assert_eq!(MirrorImages::worth_it(&block).len(), MirrorImages::new(&block).len());
    /// let spheres = cornell_variant("cornell-spheres")?;
    /// assert!(MirrorImages::new(&spheres).len() > 900 && MirrorImages::worth_it(&spheres).is_empty());
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn worth_it(scene: &Scene) -> Self {
        let all = Self::new(scene);
        let diag = scene.bounds().diagonal();
        let min_area = MIN_WINDOW_AREA * diag * diag;
        // Coplanar triangles share a key: the plane's normal (sign fixed) and offset, rounded.
        let key = |m: &PlanarMirror| {
            let flip = if m.normal.max_element().abs() >= m.normal.min_element().abs() {
                1.0
            } else {
                -1.0
            };
            let n = m.normal * flip;
            let q = |x: f32| (x * 1e4).round() as i64;
            (q(n.x), q(n.y), q(n.z), q(m.offset * flip / diag))
        };
        let mut area: std::collections::HashMap<(i64, i64, i64, i64), f32> = Default::default();
        for (i, m) in all.mirrors.iter().enumerate() {
            *area.entry(key(m)).or_default() += scene.triangle_area(all.triangles[i] as usize);
        }
        let mut out = Self::default();
        for (m, t) in all.mirrors.iter().zip(&all.triangles) {
            if area[&key(m)] >= min_area {
                out.mirrors.push(*m);
                out.triangles.push(*t);
            }
        }
        out
    }

    /// Whether scene triangle `t` is a virtual-image window (then the luminaires' light it
    /// reflects once is carried by the images, not by caustic photons).
    pub fn has_window(&self, t: u32) -> bool {
        self.triangles.binary_search(&t).is_ok()
    }

    /// Whether the scene has no planar mirror (then nothing is sampled and no random number
    /// is drawn).
    pub fn is_empty(&self) -> bool {
        self.mirrors.is_empty()
    }

    /// Number of mirror triangles.
    pub fn len(&self) -> usize {
        self.mirrors.len()
    }

    /// Next-event estimation through every mirror triangle at the Lambertian point `x` (unit
    /// normal `n`): the sum over mirrors of `ρ_mirror · Le · G / pdf_area · w`, `w` the
    /// balance-heuristic weight against cosine sampling (`mis`) or 1 (`!mis`, the image
    /// alone, for a continuation that does not count mirror-reflected emission). The caller
    /// multiplies by its throughput and the BRDF `ρ/π`. Two random numbers per mirror.
    pub fn sample(&self, scene: &Scene, x: Vec3, n: Vec3, mis: bool, rng: &mut SmallRng) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for m in &self.mirrors {
            let ls = scene.lights().sample(Vec2::new(rng.random(), rng.random()));
            let Some(c) = m.connect(scene, x, n, ls.position, ls.normal) else {
                continue;
            };
            let w = if mis {
                let pdf_light = ls.pdf_area * c.r2 / c.cos_light;
                let pdf_bsdf = c.cos_x / PI;
                pdf_light / (pdf_light + pdf_bsdf)
            } else {
                1.0
            };
            sum += m.reflectance * ls.emission * (c.g / ls.pdf_area) * w;
        }
        sum
    }

    /// The light of point lights on the luminaires (the Instant Radiosity walk's depth-0
    /// VPLs: `(position, normal, power)`, radiant intensity `power/π · cosθ`) reaching `x`
    /// (unit normal `n`, BRDF `brdf` towards `wo`) via one mirror: each light's image in each
    /// mirror is a virtual VPL, `f_x · ρ_mirror · power/π · min(G, bound)` with the unfolded
    /// `G` and visibility through the reflection point. Returns the clamped sum, the light
    /// the clamp removed and the shadow rays of the connections that passed the geometric tests
    /// and were found unoccluded (two each).
    #[allow(clippy::too_many_arguments)]
    pub fn point_lights(
        &self,
        scene: &Scene,
        x: Vec3,
        n: Vec3,
        wo: Vec3,
        brdf: &crate::scene::brdf::Brdf,
        lights: &[(Vec3, Vec3, Vec3)],
        bound: f32,
    ) -> (Vec3, Vec3, u64) {
        let (mut acc, mut removed, mut rays) = (Vec3::ZERO, Vec3::ZERO, 0u64);
        for m in &self.mirrors {
            for &(y, ny, power) in lights {
                let Some(c) = m.connect(scene, x, n, y, ny) else {
                    continue;
                };
                rays += 2;
                let e = brdf.eval(n, c.dir, wo) * m.reflectance * power * (1.0 / PI);
                let gc = c.g.min(bound);
                acc += e * gc;
                removed += e * (c.g - gc);
            }
        }
        (acc, removed, rays)
    }

    /// The balance-heuristic weight of a cosine-sampled continuation from a Lambertian point
    /// that reflected once off a planar mirror and hit the front of luminaire triangle
    /// `light`: `pdf_bsdf / (pdf_bsdf + pdf_image)`, with `cos_x` the cosine at the point,
    /// `cos_light` the cosine at the luminaire and `unfolded` the path length `|x−p| + |p−y|`.
    pub fn continuation_weight(
        scene: &Scene,
        light: u32,
        cos_x: f32,
        cos_light: f32,
        unfolded: f32,
    ) -> f32 {
        let pdf_bsdf = cos_x / PI;
        let pdf_area = scene.lights().pdf_area(light);
        if cos_light <= 0.0 || pdf_area <= 0.0 {
            return 1.0;
        }
        let pdf_light = pdf_area * unfolded * unfolded / cos_light;
        if pdf_bsdf + pdf_light > 0.0 {
            pdf_bsdf / (pdf_bsdf + pdf_light)
        } else {
            0.0
        }
    }
}

/// A valid connection `x → p → y` through one mirror (unfolded quantities).
struct Connection {
    /// Unit direction from `x` towards the reflection point.
    dir: Vec3,
    /// `G = cosθ_x cosθ_y / r²`.
    g: f32,
    /// Squared unfolded distance.
    r2: f32,
    cos_x: f32,
    cos_light: f32,
}

impl PlanarMirror {
    /// Connects `x` (normal `n`) to the light point `y` (emitting normal `ny`) via this
    /// mirror, or `None` if the reflection point falls outside the triangle, either end faces
    /// away, `x` and `y` are on different sides of the plane or a leg is occluded.
    fn connect(&self, scene: &Scene, x: Vec3, n: Vec3, y: Vec3, ny: Vec3) -> Option<Connection> {
        let sx = self.normal.dot(x) - self.offset;
        let sy = self.normal.dot(y) - self.offset;
        if sx * sy <= 0.0 {
            return None;
        }
        let image = y - 2.0 * sy * self.normal;
        let image_n = ny - 2.0 * ny.dot(self.normal) * self.normal;
        let d = image - x;
        let r2 = d.length_squared();
        if r2 <= 0.0 || !r2.is_finite() {
            return None;
        }
        let r = r2.sqrt();
        let cos_x = n.dot(d) / r;
        let cos_light = -image_n.dot(d) / r;
        if cos_x <= 0.0 || cos_light <= 0.0 {
            return None;
        }
        // The plane is crossed at the fraction sx / (sx + sy) of the way to the image.
        let p = x + d * (sx / (sx + sy));
        if !self.contains(p) {
            return None;
        }
        let np = self.normal * sx.signum();
        if !scene.visible(x, n, p, np) || !scene.visible(p, np, y, ny) {
            return None;
        }
        Some(Connection {
            dir: d / r,
            g: cos_x * cos_light / r2,
            r2,
            cos_x,
            cos_light,
        })
    }

    /// Whether the plane point `p` lies inside the triangle (edge tests against the winding
    /// normal, whatever the sign of the stored one).
    fn contains(&self, p: Vec3) -> bool {
        let [a, b, c] = self.verts;
        let n = (b - a).cross(c - a);
        n.dot((b - a).cross(p - a)) >= 0.0
            && n.dot((c - b).cross(p - b)) >= 0.0
            && n.dot((a - c).cross(p - c)) >= 0.0
    }
}
