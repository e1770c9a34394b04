//! Materials: diffuse reflectance, an optional glossy lobe, ideal mirror or glass, and
//! emission.

use crate::error::{Error, Result};
use glam::Vec3;

/// The largest emitted radiance of a material in any channel, and the largest emitted flux
/// `π·Σ Le·A` of a scene: 2^50 ≈ 1.1e15. The light transport runs in `f32` (largest 2^128):
/// this bound leaves 2^78 to the factors a path multiplies in (BRDF peaks, inverse squared
/// distances, inverse densities), and keeps the squares a variance sums (2^100) in range. The
/// brightest physical sources (the sun, about 2e7 W/(sr·m²)) lie far below it.
pub const MAX_EMISSION: f32 = (1u64 << 50) as f32;

/// A material: diffuse reflectance, an optional glossy lobe, ideal mirror or glass
/// ([`crate::scene::brdf::Specular`]) and (for luminaires) emitted radiance.
///
/// Reflectors are two-sided; emission is one-sided, leaving the front face (the side of
/// `(v1 − v0) × (v2 − v0)`), as in the Cornell box data.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, for error messages.
    pub name: String,
    /// Diffuse reflectance per linear-sRGB channel, each in `[0, 1)`.
    pub reflectance: Vec3,
    /// Emitted radiance per channel (zero for reflectors).
    pub emission: Vec3,
    /// Specular part (none: Lambertian). `reflectance + specular` must stay below 1.
    pub specular: crate::scene::brdf::Specular,
}

impl Material {
    /// A pure reflector.
    pub fn diffuse(name: impl Into<String>, reflectance: Vec3) -> Self {
        Self {
            name: name.into(),
            reflectance,
            emission: Vec3::ZERO,
            specular: crate::scene::brdf::Specular::None,
        }
    }

    /// A glossy reflector: diffuse `reflectance` plus a normalised Phong lobe of reflectance
    /// `specular` and roughness `β ∈ (0, 1]` (exponent `2/β² − 2`). Fails for a bad roughness;
    /// the energy bound `ρd + ρs < 1` is checked when the scene is built.
    pub fn glossy(
        name: impl Into<String>,
        reflectance: Vec3,
        specular: Vec3,
        roughness: f32,
    ) -> Result<Self> {
        Ok(Self {
            specular: crate::scene::brdf::Specular::glossy_roughness(specular, roughness)?,
            ..Self::diffuse(name, reflectance)
        })
    }

    /// An ideal mirror reflecting the fraction `reflectance` (no diffuse part).
    pub fn mirror(name: impl Into<String>, reflectance: Vec3) -> Self {
        Self {
            specular: crate::scene::brdf::Specular::Mirror { reflectance },
            ..Self::diffuse(name, Vec3::ZERO)
        }
    }

    /// Clear glass of index of refraction `ior` (an ideal dielectric: Fresnel-weighted
    /// reflection and refraction, see [`crate::scene::dielectric`]; no diffuse part). The mesh's
    /// front faces must point out of the glass. `ior` is checked when the scene is built
    /// (finite and positive).
    ///
    /// ```
    /// let g = radiosity::Material::glass("glass", 1.5);
    /// assert!(g.brdf().is_glass() && g.brdf().check().is_ok());
    /// assert!(radiosity::Material::glass("bad", f32::NAN).brdf().check().is_err());
    /// ```
    pub fn glass(name: impl Into<String>, ior: f32) -> Self {
        Self::tinted_glass(name, ior, Vec3::ONE)
    }

    /// Glass of index `ior` whose refractions each pass the fraction `tint` (per channel, in
    /// `[0, 1]`; MTL's `Tf`), as [`Material::glass`].
    pub fn tinted_glass(name: impl Into<String>, ior: f32, tint: Vec3) -> Self {
        Self {
            specular: crate::scene::brdf::Specular::Dielectric { ior, tint },
            ..Self::diffuse(name, Vec3::ZERO)
        }
    }

    /// The material's BRDF.
    #[inline]
    pub fn brdf(&self) -> crate::scene::brdf::Brdf {
        crate::scene::brdf::Brdf {
            diffuse: self.reflectance,
            specular: self.specular,
        }
    }

    /// A luminaire that emits `emission` (radiance) and reflects `reflectance`.
    pub fn emissive(name: impl Into<String>, reflectance: Vec3, emission: Vec3) -> Self {
        Self {
            name: name.into(),
            reflectance,
            emission,
            specular: crate::scene::brdf::Specular::None,
        }
    }

    /// Whether the material emits in any channel.
    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let bad = |reason: String| {
            Err(Error::InvalidMaterial {
                name: self.name.clone(),
                reason,
            })
        };
        let r = self.reflectance;
        if !r.is_finite() || r.min_element() < 0.0 || r.max_element() >= 1.0 {
            // ρ = 1 would make the light-transport series diverge in a closed scene.
            return bad(format!(
                "reflectance {r:?} must lie in [0, 1) in every channel"
            ));
        }
        let e = self.emission;
        if !e.is_finite() || e.min_element() < 0.0 {
            return bad(format!("emission {e:?} must be finite and non-negative"));
        }
        if e.max_element() > MAX_EMISSION {
            return bad(format!(
                "emission [{:e}, {:e}, {:e}] exceeds {MAX_EMISSION:e}, past which the f32 light \
                 transport can overflow: scale the emissions down (the image scales with them)",
                e.x, e.y, e.z
            ));
        }
        if let Err(reason) = self.brdf().check() {
            return bad(reason);
        }
        if self.brdf().is_mirror() && self.is_emissive() {
            return bad("an ideal mirror cannot emit (give the luminaire its own material)".into());
        }
        if self.brdf().is_glass() && self.is_emissive() {
            return bad("a glass cannot emit (give the luminaire its own material)".into());
        }
        Ok(())
    }
}
