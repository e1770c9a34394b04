//! BRDFs: Lambertian, a normalised (energy-conserving) modified-Phong glossy lobe, ideal
//! mirrors and ideal dielectrics (glass), with importance sampling.
//!
//! A [`Brdf`] is a diffuse part `ρd/π` plus an optional [`Specular`] part:
//!
//! * [`Specular::Glossy`]: the modified Phong lobe of Lafortune & Willems (1994),
//!   `ρs·(n+2)/(2π)·cosⁿα`, where `α` is the angle between the outgoing direction and the mirror
//!   direction of the incoming one. Its albedo is exactly `ρs` at normal incidence and smaller
//!   elsewhere (the horizon cuts the lobe), so `ρd + ρs ≤ 1` makes the whole BRDF
//!   energy-conserving, and `cos α = 2(n·ωi)(n·ωo) − ωi·ωo` is symmetric, so it is reciprocal.
//!   A roughness `β` maps to the exponent by `n = 2/β² − 2` (the Blinn–Phong ↔ Beckmann
//!   correspondence of Walter et al. 2007): `β = 0.25` gives `n = 30`, `β = 0.1` gives `n = 198`.
//! * [`Specular::Mirror`]: an ideal mirror of reflectance `ρs` (a Dirac lobe; a mirror has no
//!   diffuse part). [`Brdf::eval`] is zero for it; only [`Brdf::sample`] returns its direction.
//! * [`Specular::Dielectric`]: an ideal dielectric interface (glass): Fresnel-weighted mirror
//!   reflection and Snell refraction, both Dirac lobes. [`Brdf::eval`] is zero for it and
//!   [`Brdf::sample`] returns `None`, because choosing between the lobes needs the side of the
//!   interface the ray is on; [`crate::scene::dielectric::sample`] does it (a glass has no diffuse part).
//!
//! Directions follow one convention everywhere: `wi` (towards the light) and `wo` (towards the
//! viewer) are unit vectors pointing *away* from the surface, and `n` is the unit normal of the
//! side they are on. Below that side every BRDF is zero (reflectors are two-sided: callers pass
//! the normal facing the incoming ray).

use crate::error::{Error, Result};
use crate::scene::geometry::Frame;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// The specular part of a material.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Specular {
    /// None: a Lambertian material.
    #[default]
    None,
    /// Normalised modified-Phong lobe `reflectance·(n+2)/(2π)·cosⁿα`.
    Glossy {
        /// `ρs` per channel: the lobe's albedo at normal incidence.
        reflectance: Vec3,
        /// Phong exponent `n ≥ 0` (see [`exponent_from_roughness`]).
        exponent: f32,
    },
    /// Ideal mirror.
    Mirror {
        /// Fraction of the light reflected, per channel.
        reflectance: Vec3,
    },
    /// Ideal dielectric interface (glass), see [`crate::scene::dielectric`].
    Dielectric {
        /// Index of refraction of the inside (the back side of the surface's triangles, the
        /// front face pointing out into a medium of index 1).
        ior: f32,
        /// Transmission tint per channel, applied at every refraction (white: clear glass).
        tint: Vec3,
    },
}

impl Specular {
    /// A glossy lobe of reflectance `ρs` and roughness `β ∈ (0, 1]` (see
    /// [`exponent_from_roughness`]).
    pub fn glossy_roughness(reflectance: Vec3, roughness: f32) -> Result<Self> {
        Ok(Specular::Glossy {
            reflectance,
            exponent: exponent_from_roughness(roughness)?,
        })
    }

    /// The specular reflectance `ρs` (zero for [`Specular::None`]). For a dielectric, the
    /// fraction reflected plus transmitted, `R + T·tint`, bounded by the tint (`R + T = 1`).
    pub fn reflectance(&self) -> Vec3 {
        match *self {
            Specular::None => Vec3::ZERO,
            Specular::Glossy { reflectance, .. } | Specular::Mirror { reflectance } => reflectance,
            Specular::Dielectric { tint, .. } => tint,
        }
    }
}

/// Phong exponent of roughness `β`: `n = 2/β² − 2` (Walter et al. 2007), so `β = 1` is the
/// flat lobe `n = 0` and smaller `β` sharpens it. Fails for `β` outside `(0, 1]` or NaN.
///
/// ```
/// use radiosity::scene::brdf::exponent_from_roughness;
/// assert_eq!(exponent_from_roughness(0.25).unwrap(), 30.0);
/// assert!((exponent_from_roughness(0.1).unwrap() - 198.0).abs() < 1e-3);
/// assert!(exponent_from_roughness(-0.1).is_err());
/// assert!(exponent_from_roughness(f32::NAN).is_err());
/// ```
pub fn exponent_from_roughness(roughness: f32) -> Result<f32> {
    if !(roughness > 0.0 && roughness <= 1.0) {
        return Err(Error::InvalidSetting {
            name: "roughness",
            reason: format!("{roughness} must lie in (0, 1] (0 would be a mirror: use one)"),
        });
    }
    Ok((2.0 / (roughness * roughness) - 2.0).max(0.0))
}

/// Mirror direction of `w` about the unit normal `n`.
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(w) * n - w
}

/// The glossy lobe alone, `ρs·(n+2)/(2π)·cosⁿα`, for `wi`, `wo` on the side of `n`
/// (zero otherwise, and for `cos α ≤ 0`).
#[inline]
pub fn phong_lobe(reflectance: Vec3, exponent: f32, n: Vec3, wi: Vec3, wo: Vec3) -> Vec3 {
    let (ci, co) = (n.dot(wi), n.dot(wo));
    if ci <= 0.0 || co <= 0.0 {
        return Vec3::ZERO;
    }
    // cos α = r(wi)·wo = 2(n·wi)(n·wo) − wi·wo: symmetric in wi and wo.
    let ca = (2.0 * ci * co - wi.dot(wo)).min(1.0);
    if ca <= 0.0 {
        return Vec3::ZERO;
    }
    reflectance * ((exponent + 2.0) / (2.0 * PI) * ca.powf(exponent))
}

/// A BRDF: diffuse reflectance plus a specular part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Brdf {
    /// `ρd` per channel (the Lambertian part is `ρd/π`).
    pub diffuse: Vec3,
    /// The specular part.
    pub specular: Specular,
}

/// A direction drawn by [`Brdf::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfSample {
    /// The sampled incoming direction (unit, away from the surface).
    pub dir: Vec3,
    /// `f·cosθ / pdf` (for a mirror: its reflectance), the factor a path's throughput picks up.
    pub weight: Vec3,
    /// The (mixture) density of `dir` per solid angle; infinite for a mirror.
    pub pdf: f32,
    /// Whether the mirror (Dirac) lobe was taken.
    pub specular: bool,
}

impl Brdf {
    /// A Lambertian BRDF `ρd/π`.
    pub fn lambertian(diffuse: Vec3) -> Self {
        Self {
            diffuse,
            specular: Specular::None,
        }
    }

    /// Checks that every parameter is finite and non-negative, the exponent is finite and
    /// `≥ 0`, `ρd + ρs < 1` in every channel (strictly, as for Lambertian materials: it keeps
    /// the light-transport series of a closed scene convergent), and a mirror has no diffuse part.
    /// Returns the reason when it fails.
    pub fn check(&self) -> std::result::Result<(), String> {
        let ok = |v: Vec3| v.is_finite() && v.min_element() >= 0.0;
        if !ok(self.diffuse) {
            return Err(format!(
                "diffuse reflectance {:?} must be finite and non-negative",
                self.diffuse
            ));
        }
        let s = self.specular.reflectance();
        if !ok(s) {
            return Err(format!(
                "specular reflectance {s:?} must be finite and non-negative"
            ));
        }
        if let Specular::Glossy { exponent, .. } = self.specular
            && !(exponent.is_finite() && exponent >= 0.0)
        {
            return Err(format!(
                "Phong exponent {exponent} must be finite and non-negative"
            ));
        }
        if matches!(self.specular, Specular::Mirror { .. }) && self.diffuse != Vec3::ZERO {
            return Err("an ideal mirror has no diffuse part (set its reflectance to 0)".into());
        }
        if let Specular::Dielectric { ior, tint } = self.specular {
            // R + T = 1 exactly: a clear glass loses no light, and the specular chains bound
            // how long a path may bounce inside it, so a white tint is allowed.
            return if !(ior.is_finite() && ior > 0.0) {
                Err(format!(
                    "index of refraction {ior} ('Ni' in MTL, 'glass' in a scene file) must be finite and positive"
                ))
            } else if self.diffuse != Vec3::ZERO {
                Err("a glass has no diffuse part (set its reflectance to 0)".into())
            } else if tint.max_element() > 1.0 {
                Err(format!(
                    "transmission tint {tint:?} must lie in [0, 1] in every channel"
                ))
            } else {
                Ok(())
            };
        }
        let total = self.diffuse + s;
        if total.max_element() >= 1.0 {
            return Err(format!(
                "reflectance {:?} + specular {s:?} must be below 1 in every channel (energy conservation)",
                self.diffuse
            ));
        }
        Ok(())
    }

    /// Whether the BRDF is purely Lambertian.
    pub fn is_lambertian(&self) -> bool {
        matches!(self.specular, Specular::None)
    }

    /// Whether the BRDF is an ideal mirror.
    pub fn is_mirror(&self) -> bool {
        matches!(self.specular, Specular::Mirror { .. })
    }

    /// Whether the BRDF is an ideal dielectric (glass).
    pub fn is_glass(&self) -> bool {
        matches!(self.specular, Specular::Dielectric { .. })
    }

    /// Whether the BRDF is purely specular (an ideal mirror or glass: Dirac lobes only). Such
    /// surfaces hold no VPL, take no next-event estimation and are followed in specular chains
    /// ([`crate::trace::specular_chain`]).
    pub fn is_specular(&self) -> bool {
        self.is_mirror() || self.is_glass()
    }

    /// Whether the BRDF has a glossy lobe.
    pub fn is_glossy(&self) -> bool {
        matches!(self.specular, Specular::Glossy { .. })
    }

    /// Albedo at normal incidence, `ρd + ρs` (the largest over all incidences).
    pub fn normal_albedo(&self) -> Vec3 {
        self.diffuse + self.specular.reflectance()
    }

    /// The BRDF value `f(wi, wo)` (the mirror's Dirac lobe excluded).
    #[inline]
    pub fn eval(&self, n: Vec3, wi: Vec3, wo: Vec3) -> Vec3 {
        if n.dot(wi) <= 0.0 || n.dot(wo) <= 0.0 {
            return Vec3::ZERO;
        }
        let d = self.diffuse * (1.0 / PI);
        match self.specular {
            Specular::Glossy {
                reflectance,
                exponent,
            } => d + phong_lobe(reflectance, exponent, n, wi, wo),
            _ => d,
        }
    }

    /// Probability of choosing the glossy lobe in [`Brdf::sample`] (0 for none).
    fn glossy_probability(&self) -> f32 {
        match self.specular {
            Specular::Glossy { reflectance, .. } => {
                let (d, s) = (
                    crate::scene::geometry::mean3(self.diffuse),
                    crate::scene::geometry::mean3(reflectance),
                );
                if d + s > 0.0 { s / (d + s) } else { 0.0 }
            }
            _ => 0.0,
        }
    }

    /// The solid-angle density with which [`Brdf::sample`] draws `wi` given `wo` (the mirror
    /// lobe excluded).
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        let ci = n.dot(wi);
        if ci <= 0.0 || n.dot(wo) <= 0.0 {
            return 0.0;
        }
        let ps = self.glossy_probability();
        let mut p = (1.0 - ps) * ci / PI;
        if let Specular::Glossy { exponent, .. } = self.specular {
            let ca = reflect(wo, n).dot(wi);
            if ca > 0.0 {
                p += ps * (exponent + 1.0) / (2.0 * PI) * ca.min(1.0).powf(exponent);
            }
        }
        p
    }

    /// Draws a direction `wi` for the given `wo` from the unit square point `u`: cosine
    /// weighted for the diffuse part, `cosⁿα` around the mirror direction for the glossy lobe
    /// (the lobe chosen by rescaling `u.x`, so one 2-D point suffices, as in the walk), the
    /// mirror direction for a mirror. `None` when nothing is reflected (a black BRDF, `wo`
    /// below the surface, or a lobe sample below the horizon, whose contribution is zero) and
    /// for glass, whose lobes [`crate::scene::dielectric::sample`] chooses.
    pub fn sample(&self, n: Vec3, wo: Vec3, u: Vec2) -> Option<BrdfSample> {
        if n.dot(wo) <= 0.0 || self.is_glass() {
            return None; // glass: `crate::scene::dielectric::sample`, which knows the side
        }
        if let Specular::Mirror { reflectance } = self.specular {
            if reflectance == Vec3::ZERO {
                return None;
            }
            return Some(BrdfSample {
                dir: reflect(wo, n),
                weight: reflectance,
                pdf: f32::INFINITY,
                specular: true,
            });
        }
        let ps = self.glossy_probability();
        if self.diffuse == Vec3::ZERO && ps == 0.0 {
            return None;
        }
        let dir = if u.x < ps {
            let Specular::Glossy { exponent, .. } = self.specular else {
                return None;
            };
            let ux = (u.x / ps).min(1.0 - f32::EPSILON / 2.0);
            let ca = ux.powf(1.0 / (exponent + 1.0));
            let sa = (1.0 - ca * ca).max(0.0).sqrt();
            let phi = 2.0 * PI * u.y;
            Frame::from_normal(reflect(wo, n)).to_world(Vec3::new(
                sa * phi.cos(),
                sa * phi.sin(),
                ca,
            ))
        } else {
            let ux = if ps > 0.0 {
                ((u.x - ps) / (1.0 - ps)).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
            } else {
                u.x
            };
            Frame::from_normal(n)
                .to_world(sampling::warp::cosine_hemisphere_f32(Vec2::new(ux, u.y)))
        };
        let ci = n.dot(dir);
        if ci <= 0.0 {
            return None;
        }
        let pdf = self.pdf(n, wo, dir);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BrdfSample {
            dir,
            weight: self.eval(n, dir, wo) * (ci / pdf),
            pdf,
            specular: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    const N: Vec3 = Vec3::Z;

    fn dir(theta: f32, phi: f32) -> Vec3 {
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        )
    }

    fn glossy(kd: f32, ks: f32, exponent: f32) -> Brdf {
        Brdf {
            diffuse: Vec3::splat(kd),
            specular: Specular::Glossy {
                reflectance: Vec3::splat(ks),
                exponent,
            },
        }
    }

    /// Directional albedo `∫ f(wi, wo) cosθi dωi` by the midpoint rule in (cos θ, φ), in f64;
    /// the grid is fine enough for lobes up to n ≈ 200 (its width ~ 1/√n ≫ the cell size).
    fn albedo_quadrature(b: &Brdf, wo: Vec3) -> f64 {
        let (nt, np) = (1200usize, 720usize);
        let mut sum = 0.0f64;
        for i in 0..nt {
            // Uniform in cos θ: dω = d(cosθ) dφ, so ∫ f cos dω = Σ f·cos·Δμ·Δφ.
            let mu = (i as f64 + 0.5) / nt as f64;
            let theta = mu.acos() as f32;
            for j in 0..np {
                let phi = ((j as f64 + 0.5) / np as f64 * std::f64::consts::TAU) as f32;
                let wi = dir(theta, phi);
                sum += f64::from(b.eval(N, wi, wo).x) * mu;
            }
        }
        sum * (1.0 / nt as f64) * (std::f64::consts::TAU / np as f64)
    }

    #[test]
    fn lambertian_furnace_albedo_is_rho_at_every_angle() {
        let b = Brdf::lambertian(Vec3::splat(0.7));
        for deg in [0.0f32, 30.0, 60.0, 85.0] {
            let a = albedo_quadrature(&b, dir(deg.to_radians(), 0.3));
            assert!((a - 0.7).abs() < 1e-3, "θ = {deg}°: albedo {a}");
        }
    }

    #[test]
    fn phong_furnace_albedo_at_most_one_and_exact_at_normal_incidence() {
        for exponent in [0.0f32, 1.0, 10.0, 30.0, 198.0] {
            // White furnace: ρd + ρs = 1 (the limit the scene validation keeps strictly below).
            let b = glossy(0.4, 0.6, exponent);
            let mut prev = f64::INFINITY;
            for deg in [0.0f32, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
                let a = albedo_quadrature(&b, dir(deg.to_radians(), 1.1));
                assert!(
                    a <= 1.0 + 2e-3,
                    "n = {exponent}, θ = {deg}°: albedo {a} > 1"
                );
                if deg == 0.0 {
                    // Closed form: ρd + ρs·(n+2)/(2π)·∫cosⁿ⁺¹θ dω = ρd + ρs.
                    assert!((a - 1.0).abs() < 2e-3, "n = {exponent}: normal albedo {a}");
                }
                // The horizon cuts more of the lobe as the incidence gets more grazing.
                assert!(a <= prev + 2e-3, "n = {exponent}: albedo rises at {deg}°");
                prev = a;
            }
            // Grazing incidence loses a real part of the lobe (the furnace shows it).
            if exponent >= 10.0 {
                assert!(prev < 0.9, "n = {exponent}: grazing albedo {prev}");
            }
        }
    }

    #[test]
    fn sampling_weights_average_to_the_albedo() {
        // E[weight] = ∫ f cos dω; compare with the quadrature within 5 standard errors.
        let mut rng = SmallRng::seed_from_u64(7);
        for (kd, ks, exponent) in [
            (0.5, 0.0, 0.0),
            (0.2, 0.7, 30.0),
            (0.0, 0.9, 198.0),
            (0.3, 0.3, 5.0),
        ] {
            let b = glossy(kd, ks, exponent);
            for deg in [0.0f32, 40.0, 80.0] {
                let wo = dir(deg.to_radians(), 0.0);
                let n = 200_000;
                let (mut s, mut s2) = (0.0f64, 0.0f64);
                for _ in 0..n {
                    let u = Vec2::new(rng.random(), rng.random());
                    if let Some(smp) = b.sample(N, wo, u) {
                        let w = f64::from(smp.weight.x);
                        // The density returned matches the one pdf() computes.
                        let p = b.pdf(N, wo, smp.dir);
                        assert!((p - smp.pdf).abs() <= 1e-4 * p.max(1.0));
                        s += w;
                        s2 += w * w;
                    }
                }
                let mean = s / n as f64;
                let se = ((s2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
                let a = albedo_quadrature(&b, wo);
                assert!(
                    (mean - a).abs() < 5.0 * se + 2e-3,
                    "kd {kd} ks {ks} n {exponent} θ {deg}: sampled {mean} ± {se}, quadrature {a}"
                );
            }
        }
    }

    #[test]
    fn pdf_integrates_to_at_most_one() {
        let b = glossy(0.3, 0.6, 30.0);
        for deg in [0.0f32, 60.0] {
            let wo = dir(deg.to_radians(), 0.0);
            let (nt, np) = (800usize, 400usize);
            let mut sum = 0.0f64;
            for i in 0..nt {
                let mu = (i as f64 + 0.5) / nt as f64;
                for j in 0..np {
                    let phi = ((j as f64 + 0.5) / np as f64 * std::f64::consts::TAU) as f32;
                    sum += f64::from(b.pdf(N, wo, dir(mu.acos() as f32, phi)));
                }
            }
            let total = sum / nt as f64 * (std::f64::consts::TAU / np as f64);
            assert!(total <= 1.0 + 2e-3, "θ {deg}: ∫pdf = {total}");
            if deg == 0.0 {
                assert!(
                    (total - 1.0).abs() < 2e-3,
                    "normal incidence: ∫pdf = {total}"
                );
            }
        }
    }

    #[test]
    fn reciprocity() {
        let mut rng = SmallRng::seed_from_u64(3);
        let b = glossy(0.25, 0.6, 30.0);
        for _ in 0..10_000 {
            let wi = dir(
                rng.random::<f32>() * 1.5,
                rng.random::<f32>() * std::f32::consts::TAU,
            );
            let wo = dir(
                rng.random::<f32>() * 1.5,
                rng.random::<f32>() * std::f32::consts::TAU,
            );
            let (a, c) = (b.eval(N, wi, wo), b.eval(N, wo, wi));
            assert!(
                (a - c).abs().max_element() <= 1e-5 * a.max_element().max(1e-3),
                "{a} vs {c}"
            );
        }
        // Below the surface it is zero both ways.
        assert_eq!(b.eval(N, -Vec3::Z, Vec3::Z), Vec3::ZERO);
        assert_eq!(b.eval(N, Vec3::Z, -Vec3::Z), Vec3::ZERO);
    }

    #[test]
    fn mirror_samples_the_reflection() {
        let b = Brdf {
            diffuse: Vec3::ZERO,
            specular: Specular::Mirror {
                reflectance: Vec3::new(0.9, 0.8, 0.7),
            },
        };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(N, wo, Vec2::new(0.3, 0.3)).unwrap();
        assert!(s.specular);
        assert!((s.dir - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
        assert_eq!(s.weight, Vec3::new(0.9, 0.8, 0.7));
        assert_eq!(b.eval(N, s.dir, wo), Vec3::ZERO);
        assert!(b.check().is_ok());
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        assert!(glossy(0.5, 0.5, 10.0).check().is_err()); // ρd + ρs = 1
        assert!(glossy(0.5, 0.4, -1.0).check().is_err());
        assert!(glossy(0.5, 0.4, f32::NAN).check().is_err());
        assert!(glossy(0.5, -0.1, 3.0).check().is_err());
        assert!(glossy(f32::NAN, 0.1, 3.0).check().is_err());
        assert!(glossy(0.3, 0.4, 30.0).check().is_ok());
        let m = Brdf {
            diffuse: Vec3::splat(0.1),
            specular: Specular::Mirror {
                reflectance: Vec3::splat(0.5),
            },
        };
        assert!(m.check().is_err());
        for r in [0.0, -0.5, 1.5, f32::NAN, f32::INFINITY] {
            assert!(exponent_from_roughness(r).is_err(), "roughness {r}");
        }
    }
}
