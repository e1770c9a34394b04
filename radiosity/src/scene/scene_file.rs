//! The scene file: a TOML or JSON file naming an OBJ mesh, the camera, material overrides by
//! MTL name and render settings (see [`crate::scene::loader`] for the format).

use crate::error::{Error, Result};
pub use crate::pipeline::config::RenderDefaults;
use crate::scene::Material;
pub use crate::scene::file_numbers::CameraSpec;
use crate::scene::file_numbers::{opt_f32, opt_f32x3};
use glam::Vec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Path of the OBJ file, relative to the scene file.
    pub mesh: PathBuf,
    /// The camera.
    pub camera: CameraSpec,
    /// Material overrides by MTL material name (all optional).
    #[serde(default)]
    pub materials: std::collections::BTreeMap<String, MaterialSpec>,
    /// Render settings (all optional).
    #[serde(default)]
    pub render: RenderDefaults,
}

/// A scene file's override of an MTL material: any field given replaces the MTL value.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Diffuse reflectance (replaces `Kd`).
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub reflectance: Option<[f32; 3]>,
    /// Emitted radiance (replaces `Ke`).
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub emission: Option<[f32; 3]>,
    /// Glossy lobe reflectance (with `roughness` or `exponent`).
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub specular: Option<[f32; 3]>,
    /// Roughness `β ∈ (0, 1]` of the glossy lobe (exponent `2/β² − 2`).
    #[serde(default, deserialize_with = "opt_f32")]
    pub roughness: Option<f32>,
    /// Phong exponent of the glossy lobe (instead of `roughness`).
    #[serde(default, deserialize_with = "opt_f32")]
    pub exponent: Option<f32>,
    /// Make the material an ideal mirror of this reflectance (no diffuse part).
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub mirror: Option<[f32; 3]>,
    /// Make the material glass (an ideal dielectric) of this index of refraction (no diffuse
    /// part; an MTL glass keeps its `Tf` tint unless `tint` is given, anything else is clear).
    #[serde(default, deserialize_with = "opt_f32")]
    pub glass: Option<f32>,
    /// The glass's transmission per refraction, `[r, g, b]` or one grey value in `[0, 1]`
    /// (replaces the MTL's `Tf`); for a glass only.
    pub tint: Option<Tint>,
}

/// A glass tint as a scene file writes it: three channels or one grey value.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Tint {
    /// Per channel.
    Rgb([f32; 3]),
    /// The same in every channel.
    Grey(f32),
}

impl Tint {
    /// The tint per channel.
    pub fn rgb(self) -> Vec3 {
        match self {
            Tint::Rgb(c) => Vec3::from_array(c),
            Tint::Grey(g) => Vec3::splat(g),
        }
    }
}

impl MaterialSpec {
    /// Applies the override to `m`; a note says which tint a glass it sets or tints uses.
    pub fn apply(&self, m: &mut Material) -> Result<Option<String>> {
        use crate::scene::brdf::Specular;
        let name = m.name.clone();
        let bad = |reason: String| Error::InvalidMaterial {
            name: name.clone(),
            reason,
        };
        if let Some(r) = self.reflectance {
            m.reflectance = Vec3::from_array(r);
        }
        if let Some(e) = self.emission {
            m.emission = Vec3::from_array(e);
        }
        let lobe = self.specular.is_some() || self.roughness.is_some() || self.exponent.is_some();
        if self.mirror.is_some() && lobe {
            return Err(bad(
                "give either 'mirror' or a glossy lobe ('specular' with 'roughness'/'exponent'), not both".into(),
            ));
        }
        let glassy = self.glass.is_some() || self.tint.is_some();
        if glassy && (lobe || self.mirror.is_some() || self.reflectance.is_some()) {
            return Err(bad(
                "'glass' and 'tint' have no diffuse part, mirror or glossy lobe: give them alone (with 'emission' at most)".into(),
            ));
        }
        let mtl_tint = match m.specular {
            Specular::Dielectric { tint, .. } => Some(tint),
            _ => None,
        };
        let mut note = None;
        if let Some(t) = self.tint {
            let tint = t.rgb();
            if !(tint.is_finite() && tint.min_element() >= 0.0 && tint.max_element() <= 1.0) {
                return Err(bad(format!(
                    "'tint' {tint:?} must lie in [0, 1] in every channel"
                )));
            }
            let Some(ior) = self.glass.or(match m.specular {
                Specular::Dielectric { ior, .. } => Some(ior),
                _ => None,
            }) else {
                return Err(bad(
                    "'tint' is a glass's transmission: give 'glass' too (or tint an MTL glass)"
                        .into(),
                ));
            };
            note = Some(match mtl_tint {
                Some(old) => format!(
                    "material '{name}': glass tint {tint:?} from the scene file (the MTL's Tf {old:?} is not used)"
                ),
                None => format!("material '{name}': glass tint {tint:?} from the scene file"),
            });
            m.reflectance = Vec3::ZERO;
            m.specular = Specular::Dielectric { ior, tint };
        } else if let Some(ior) = self.glass {
            let tint = mtl_tint.unwrap_or(Vec3::ONE);
            if let Some(old) = mtl_tint {
                note = Some(format!(
                    "material '{name}': glass of index {ior} keeps the MTL's Tf {old:?} as its tint (set 'tint' to change it)"
                ));
            }
            m.reflectance = Vec3::ZERO;
            m.specular = Specular::Dielectric { ior, tint };
        }
        if let Some(r) = self.mirror {
            m.reflectance = Vec3::ZERO;
            m.specular = Specular::Mirror {
                reflectance: Vec3::from_array(r),
            };
        }
        if lobe {
            let reflectance = match (self.specular, m.specular) {
                (Some(s), _) => Vec3::from_array(s),
                (None, Specular::Glossy { reflectance, .. }) => reflectance,
                _ => {
                    return Err(bad(
                        "a glossy lobe needs 'specular' (its reflectance)".into()
                    ));
                }
            };
            let exponent = match (self.roughness, self.exponent, m.specular) {
                (Some(_), Some(_), _) => {
                    return Err(bad("give 'roughness' or 'exponent', not both".into()));
                }
                (Some(r), None, _) => crate::scene::brdf::exponent_from_roughness(r)?,
                (None, Some(e), _) => e,
                (None, None, Specular::Glossy { exponent, .. }) => exponent,
                (None, None, _) => {
                    return Err(bad("a glossy lobe needs 'roughness' or 'exponent'".into()));
                }
            };
            m.specular = Specular::Glossy {
                reflectance,
                exponent,
            };
        }
        Ok(note)
    }
}

/// Parses a scene file (`.toml` or `.json`, by extension).
pub fn parse_scene_file(path: &Path, text: &str) -> Result<SceneFile> {
    let bad = |reason: String| Error::SceneFile {
        path: path.to_path_buf(),
        reason,
    };
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("toml") => toml::from_str(text).map_err(|e| bad(e.to_string())),
        Some("json") => serde_json::from_str(text).map_err(|e| bad(e.to_string())),
        _ => Err(bad(
            "a scene file must end in .toml or .json (or give an .obj directly)".into(),
        )),
    }
}
