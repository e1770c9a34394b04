//! Ideal dielectric interfaces (glass): the exact Fresnel reflectance of unpolarised light,
//! Snell refraction with total internal reflection, and the choice between the reflected and
//! the refracted Dirac lobe that a specular chain makes (Pharr, Jakob & Humphreys, *Physically
//! Based Rendering*, 4th ed., §9.3 for the Fresnel equations and Snell's law, §9.5 for the
//! dielectric BSDF and its radiance scaling).
//!
//! Sides: a glass surface's triangles face *out* (their front face, the side of
//! `(v1 − v0) × (v2 − v0)`, looks into the surrounding medium of index 1), so a ray hitting a
//! front face enters the glass and one hitting a back face leaves it. The relative index of a
//! crossing is `η = η_t / η_i`, transmitted over incident side: `ior` entering, `1/ior`
//! leaving.
//!
//! Radiance and flux. Refraction squeezes a beam's solid angle by `(η_i/η_t)²`, so radiance
//! crossing into the denser medium grows by `(η_t/η_i)²` while the flux it carries is only
//! multiplied by the Fresnel transmittance (PBR §9.5.2). Camera paths carry radiance (their
//! throughput is the factor between the radiance found at the path's end and the radiance
//! arriving at the camera), so on them a refraction scales the throughput by
//! `(η_camera side / η_far side)² = 1/η²` ([`Transport::Radiance`]); the light walk carries
//! flux (the power its VPLs store), which refraction does not rescale ([`Transport::Flux`]).
//! Treating the two kinds of path this way is what makes the VPL render and the path tracer
//! agree; for a closed glass object seen and lit from outside, every camera chain enters and
//! leaves it, and the factors cancel.

use crate::scene::brdf::reflect;
use glam::Vec3;

/// What a path carries, which decides whether refraction rescales it (see the module).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// Radiance, along camera paths (the gather's camera chains, the probes,
    /// the path tracer): a refraction multiplies the throughput by `1/η²`.
    Radiance,
    /// Flux, along light paths (the VPL walk): a refraction does not rescale it.
    Flux,
}

/// The Fresnel reflectance of unpolarised light at a smooth dielectric interface (PBR 4th
/// ed., §9.3.5): the mean of the parallel and perpendicular amplitude ratios squared, for an
/// incident cosine `cos_i ∈ [0, 1]` (clamped) and relative index `eta = η_t/η_i`. It is 1
/// (total internal reflection) when Snell's law has no transmitted direction.
///
/// ```
/// use radiosity::scene::dielectric::fresnel;
/// // Normal incidence: ((η − 1)/(η + 1))², 4 % for glass of index 1.5.
/// assert!((fresnel(1.0, 1.5) - 0.04).abs() < 1e-6);
/// // Leaving glass beyond the critical angle asin(1/1.5) ≈ 41.8°: total reflection.
/// assert_eq!(fresnel(45f32.to_radians().cos(), 1.0 / 1.5), 1.0);
/// ```
pub fn fresnel(cos_i: f32, eta: f32) -> f32 {
    let ci = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - ci * ci) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - sin2_t).sqrt();
    let parallel = (eta * ci - ct) / (eta * ci + ct);
    let perpendicular = (ci - eta * ct) / (ci + eta * ct);
    (0.5 * (parallel * parallel + perpendicular * perpendicular)).clamp(0.0, 1.0)
}

/// The direction Snell's law refracts `w` into, for `w` a unit vector pointing away from the
/// surface on the side of the unit normal `n` and the relative index `eta = η_t/η_i` (PBR 4th
/// ed., §9.3.2): `−w/η + (cosθi/η − cosθt)·n`, a unit vector on the other side. `None` for
/// total internal reflection.
///
/// ```
/// use radiosity::scene::dielectric::refract;
/// use glam::Vec3;
/// let n = Vec3::Z;
/// let w = Vec3::new(0.6, 0.0, 0.8); // sin θi = 0.6
/// let t = refract(w, n, 1.5).unwrap();
/// assert!((t.x + 0.4).abs() < 1e-6 && t.z < 0.0); // sin θt = 0.6/1.5, on the far side
/// assert!(refract(w, n, 0.5).is_none()); // sin θt would be 1.2
/// ```
pub fn refract(w: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let ci = n.dot(w).clamp(0.0, 1.0);
    let sin2_t = (1.0 - ci * ci) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let ct = (1.0 - sin2_t).sqrt();
    Some((-w / eta + (ci / eta - ct) * n).normalize())
}

/// One step of a specular chain through a glass surface, drawn by [`sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricSample {
    /// The new direction (unit): the mirror direction or the refracted one.
    pub dir: Vec3,
    /// The factor the path's throughput picks up.
    pub weight: Vec3,
    /// Whether the refracted lobe was taken.
    pub refracted: bool,
}

/// Chooses between the reflected and the refracted lobe of the glass interface `(ior, tint)`
/// for a path arriving from `wo` (unit, pointing away from the surface on the side of the unit
/// normal `n`), `entering` when that side is the front (outside) one, from `u ∈ [0, 1)`.
///
/// Reflection is taken with probability `F`, the Fresnel reflectance, refraction with `1 − F`
/// (Russian roulette between the lobes rather than splitting, which would double the rays at
/// every interface of a chain). The probabilities equal the lobes' weights, so the reflected
/// path keeps its throughput exactly and the refracted one picks up only `tint` — and `1/η²`
/// for [`Transport::Radiance`] (see the module) — and no path is ever reweighted by a small
/// probability.
///
/// ```
/// use radiosity::scene::dielectric::{Transport, fresnel, sample};
/// use glam::Vec3;
/// let wo = Vec3::Z; // normal incidence from outside
/// let r = sample(1.5, Vec3::ONE, Vec3::Z, wo, true, 0.01, Transport::Flux);
/// assert!(!r.refracted && r.dir == Vec3::Z && r.weight == Vec3::ONE);
/// let t = sample(1.5, Vec3::ONE, Vec3::Z, wo, true, 0.5, Transport::Radiance);
/// assert!(t.refracted && (t.dir + Vec3::Z).length() < 1e-6);
/// assert!((t.weight.x - 1.0 / 2.25).abs() < 1e-6); // radiance scaled by 1/η²
/// ```
pub fn sample(
    ior: f32,
    tint: Vec3,
    n: Vec3,
    wo: Vec3,
    entering: bool,
    u: f32,
    transport: Transport,
) -> DielectricSample {
    let eta = if entering { ior } else { 1.0 / ior };
    let reflected = DielectricSample {
        dir: reflect(wo, n),
        weight: Vec3::ONE,
        refracted: false,
    };
    if u < fresnel(n.dot(wo), eta) {
        return reflected;
    }
    let Some(dir) = refract(wo, n, eta) else {
        return reflected; // rounding at the critical angle
    };
    let scale = match transport {
        Transport::Radiance => 1.0 / (eta * eta),
        Transport::Flux => 1.0,
    };
    DielectricSample {
        dir,
        weight: tint * scale,
        refracted: true,
    }
}
