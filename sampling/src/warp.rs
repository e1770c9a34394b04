//! Warps from the unit square to the shapes a renderer samples, in `f64` (glam `DVec`)
//! and `f32` (glam `Vec`). Local frames have `z` as the normal.

use glam::{DVec2, DVec3, Vec2, Vec3};
use std::f64::consts::PI;

/// Cosine-weighted direction on the upper hemisphere (pdf `cos θ / π`), by Malley's
/// method: a concentric-disk point lifted to the hemisphere.
///
/// ```
/// use sampling::warp::cosine_hemisphere;
/// let d = cosine_hemisphere(glam::DVec2::new(0.3, 0.8));
/// assert!((d.length() - 1.0).abs() < 1e-12 && d.z > 0.0);
/// ```
#[inline]
pub fn cosine_hemisphere(u: DVec2) -> DVec3 {
    let p = concentric_disk(u);
    // The disk radius is max(|2u−1|) exactly; 1 − r² as (1 − r)(1 + r) keeps z accurate at
    // grazing angles, where 1 − |p|² would cancel.
    let o = (2.0 * u - DVec2::ONE).abs();
    let r = o.x.max(o.y);
    let z = ((1.0 - r) * (1.0 + r)).max(0.0).sqrt();
    DVec3::new(p.x, p.y, z)
}

/// Uniform direction on the upper hemisphere (pdf `1 / 2π`).
///
/// ```
/// let d = sampling::warp::uniform_hemisphere(glam::DVec2::new(0.5, 0.5));
/// assert!((d.length() - 1.0).abs() < 1e-12 && d.z >= 0.0);
/// ```
#[inline]
pub fn uniform_hemisphere(u: DVec2) -> DVec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform direction on the unit sphere (pdf `1 / 4π`).
///
/// ```
/// let d = sampling::warp::uniform_sphere(glam::DVec2::new(0.1, 0.9));
/// assert!((d.length() - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn uniform_sphere(u: DVec2) -> DVec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Shirley–Chiu concentric map from the square to the unit disk (area-preserving,
/// low distortion, so stratification survives).
///
/// ```
/// let p = sampling::warp::concentric_disk(glam::DVec2::new(1.0, 0.5));
/// assert!((p - glam::DVec2::new(1.0, 0.0)).length() < 1e-12);
/// ```
#[inline]
pub fn concentric_disk(u: DVec2) -> DVec2 {
    let o = 2.0 * u - DVec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return DVec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, PI / 4.0 * (o.y / o.x))
    } else {
        (o.y, PI / 2.0 - PI / 4.0 * (o.x / o.y))
    };
    DVec2::new(r * theta.cos(), r * theta.sin())
}

/// Uniform point on a triangle as barycentric coordinates `(b0, b1, b2)`, by the
/// square-root-free low-distortion map of Heitz (2019): no fold, so it keeps
/// the stratification of the input points.
///
/// ```
/// let b = sampling::warp::uniform_triangle(glam::DVec2::new(0.2, 0.7));
/// assert!((b.x + b.y + b.z - 1.0).abs() < 1e-12 && b.min_element() >= 0.0);
/// ```
#[inline]
pub fn uniform_triangle(u: DVec2) -> DVec3 {
    let (b0, b1) = if u.x < u.y {
        let b0 = u.x / 2.0;
        (b0, u.y - b0)
    } else {
        let b1 = u.y / 2.0;
        (u.x - b1, b1)
    };
    DVec3::new(b0, b1, 1.0 - b0 - b1)
}

/// `f32` form of [`cosine_hemisphere`].
///
/// ```
/// let d = sampling::warp::cosine_hemisphere_f32(glam::Vec2::new(0.3, 0.8));
/// assert!((d.length() - 1.0).abs() < 1e-6);
/// ```
#[inline]
pub fn cosine_hemisphere_f32(u: Vec2) -> Vec3 {
    // Evaluated in f64 and rounded once: the f32 result is within an ulp or two per component.
    cosine_hemisphere(u.as_dvec2()).as_vec3()
}

/// `f32` form of [`uniform_hemisphere`].
///
/// ```
/// assert!(sampling::warp::uniform_hemisphere_f32(glam::Vec2::new(0.5, 0.5)).z >= 0.0);
/// ```
#[inline]
pub fn uniform_hemisphere_f32(u: Vec2) -> Vec3 {
    uniform_hemisphere(u.as_dvec2()).as_vec3()
}

/// `f32` form of [`uniform_sphere`].
///
/// ```
/// assert!((sampling::warp::uniform_sphere_f32(glam::Vec2::new(0.2, 0.2)).length() - 1.0).abs() < 1e-6);
/// ```
#[inline]
pub fn uniform_sphere_f32(u: Vec2) -> Vec3 {
    uniform_sphere(u.as_dvec2()).as_vec3()
}

/// `f32` form of [`concentric_disk`].
///
/// ```
/// assert!(sampling::warp::concentric_disk_f32(glam::Vec2::new(0.5, 0.5)).length() == 0.0);
/// ```
#[inline]
pub fn concentric_disk_f32(u: Vec2) -> Vec2 {
    concentric_disk(u.as_dvec2()).as_vec2()
}

/// `f32` form of [`uniform_triangle`].
///
/// ```
/// let b = sampling::warp::uniform_triangle_f32(glam::Vec2::new(0.9, 0.1));
/// assert!((b.x + b.y + b.z - 1.0).abs() < 1e-6);
/// ```
#[inline]
pub fn uniform_triangle_f32(u: Vec2) -> Vec3 {
    uniform_triangle(u.as_dvec2()).as_vec3()
}
