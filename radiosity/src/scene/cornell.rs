//! The built-in Cornell box, built from the measured data embedded in the crate
//! (`data/cornell_box.json`), following its `conventions_for_comparison`:
//!
//! * the ceiling has an opening where the light is (`derived.ceiling_with_opening`), so the
//!   light quad and the ceiling do not overlap;
//! * every quad is split as `(v0,v1,v2)`, `(v0,v2,v3)`;
//! * reflectors are two-sided Lambertian; the light is a one-sided emitter (towards −y) that
//!   also reflects like the white paint;
//! * the camera looks along +z with +y up, so +x (the red wall) is on the left of the image.
//!
//! Together with the box pixel filter and row 0 at the top (see [`crate::pipeline`]) the images
//! compare pixel for pixel with other renderers' Cornell boxes made with the same RGB set.

use crate::error::{Error, Result};
use crate::scene::camera::Camera;
use crate::scene::{Material, MaterialId, Scene, SceneBuilder};
use glam::Vec3;
use serde::Deserialize;
use std::collections::HashMap;

/// The measured data, as shipped (geometry in mm, linear-sRGB reflectances and radiance).
pub const CORNELL_BOX_JSON: &str = include_str!("../../data/cornell_box.json");

#[derive(Deserialize)]
struct Data {
    camera: CameraData,
    materials: HashMap<String, MaterialData>,
    light: LightData,
    surfaces: Vec<Surface>,
    derived: Derived,
}

#[derive(Deserialize)]
struct CameraData {
    position_mm: [f32; 3],
    direction: [f32; 3],
    up: [f32; 3],
    fov_deg_derived: f32,
}

#[derive(Deserialize)]
struct MaterialData {
    reflectance_linear_srgb: [f32; 3],
}

#[derive(Deserialize)]
struct LightData {
    vertices_mm: [[f32; 3]; 4],
    radiance_linear_srgb: [f32; 3],
}

#[derive(Deserialize)]
struct Surface {
    name: String,
    material: String,
    vertices_mm: [[f32; 3]; 4],
}

#[derive(Deserialize)]
struct Derived {
    ceiling_with_opening: Vec<Surface>,
}

/// Builds the Cornell box scene.
///
/// ```
/// let scene = radiosity::cornell_box().unwrap();
/// // 5 walls (the ceiling as 4 quads around the opening), 2 blocks of 5 quads, the light.
/// assert_eq!(scene.triangle_count(), 2 * (4 + 4 + 10 + 1));
/// let p = scene.lights().power();
/// assert!((p.x - std::f32::consts::PI * 18.387 * 13650.0).abs() < 1.0);
/// ```
pub fn cornell_box() -> Result<Scene> {
    cornell_box_with(None)
}

/// Names of the built-in Cornell box variants accepted by [`cornell_variant`].
pub const CORNELL_VARIANTS: [&str; 6] = [
    "cornell",
    "cornell-glossy",
    "cornell-glossy-sharp",
    "cornell-mirror",
    "cornell-glass",
    "cornell-spheres",
];

/// Centre and radius (mm) of `cornell-glass`'s sphere: on the floor in front of the tall
/// block, clear of both blocks and the red wall.
pub const GLASS_SPHERE: (Vec3, f32) = (Vec3::new(400.0, 90.0, 140.0), 90.0);

/// Centre and radius (mm) of `cornell-spheres`'s mirror sphere (back left; 16 × 32 facets,
/// 960 triangles) and of its glass sphere (front right; 24 × 48 facets), as in Jensen's
/// photon-mapping box.
pub const SPHERES: [(Vec3, f32); 2] = [
    (Vec3::new(170.0, 100.0, 380.0), 100.0),
    (Vec3::new(390.0, 100.0, 180.0), 100.0),
];

/// Index of refraction of `cornell-glass`'s sphere (a crown glass).
pub const GLASS_IOR: f32 = 1.5;

/// A built-in variant of the Cornell box, by name:
///
/// * `cornell`: the measured box ([`cornell_box`]);
/// * `cornell-glossy`: the tall block glossy, `ρd = 0.25·white`, a grey Phong lobe
///   `ρs = 0.6` of roughness `β = 0.25` (exponent 30);
/// * `cornell-glossy-sharp`: the same with `β = 0.1` (exponent 198);
/// * `cornell-mirror`: the tall block an ideal mirror of reflectance 0.9;
/// * `cornell-glass`: the measured box with a clear glass sphere ([`GLASS_SPHERE`], index
///   [`GLASS_IOR`], 24 × 48 facets) on the floor in front of the tall block;
/// * `cornell-spheres`: the measured box without its blocks, with a tessellated mirror sphere
///   (reflectance 0.9) and a clear glass sphere ([`SPHERES`]).
///
/// ```
/// let s = radiosity::scene::cornell::cornell_variant("cornell-mirror").unwrap();
/// assert!(s.has_mirror() && !s.has_glossy());
/// let g = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
/// assert!(g.has_glass() && !g.has_mirror() && !g.has_glossy());
/// assert!(radiosity::scene::cornell::cornell_variant("cornell-chrome").is_err());
/// ```
pub fn cornell_variant(name: &str) -> Result<Scene> {
    let white = Vec3::new(0.885809, 0.698859, 0.666422);
    let tall = match name {
        "cornell" => return cornell_box(),
        "cornell-glossy" => {
            Material::glossy("tall_block_glossy", 0.25 * white, Vec3::splat(0.6), 0.25)?
        }
        "cornell-glossy-sharp" => {
            Material::glossy("tall_block_glossy", 0.25 * white, Vec3::splat(0.6), 0.1)?
        }
        "cornell-mirror" => Material::mirror("tall_block_mirror", Vec3::splat(0.9)),
        "cornell-glass" => return cornell_box_with_glass_sphere(),
        "cornell-spheres" => return cornell_box_with_spheres(),
        _ => {
            return Err(Error::InvalidSetting {
                name: "scene",
                reason: format!(
                    "unknown built-in scene '{name}' (expected one of: {})",
                    CORNELL_VARIANTS.join(", ")
                ),
            });
        }
    };
    cornell_box_with(Some(tall))
}

/// The box, with the tall block's five faces given `tall_block` if set.
fn cornell_box_with(tall_block: Option<Material>) -> Result<Scene> {
    cornell_builder(tall_block)?.build()
}

/// The measured box with [`GLASS_SPHERE`] of glass added.
fn cornell_box_with_glass_sphere() -> Result<Scene> {
    let mut b = cornell_builder(None)?;
    let glass = b.material(Material::glass("glass", GLASS_IOR));
    let (centre, radius) = GLASS_SPHERE;
    b.sphere("glass_sphere", centre, radius, 24, 48, glass);
    b.build()
}

/// The measured box without its blocks, with [`SPHERES`]: a mirror one and a glass one.
fn cornell_box_with_spheres() -> Result<Scene> {
    let mut b = cornell_builder_of(None, false)?;
    let mirror = b.material(Material::mirror("mirror", Vec3::splat(0.9)));
    let glass = b.material(Material::glass("glass", GLASS_IOR));
    let [(mc, mr), (gc, gr)] = SPHERES;
    b.sphere("mirror_sphere", mc, mr, 16, 32, mirror);
    b.sphere("glass_sphere", gc, gr, 24, 48, glass);
    b.build()
}

/// The box's builder, with the tall block's five faces given `tall_block` if set.
fn cornell_builder(tall_block: Option<Material>) -> Result<SceneBuilder> {
    cornell_builder_of(tall_block, true)
}

/// [`cornell_builder`], with or without the two blocks.
fn cornell_builder_of(tall_block: Option<Material>, blocks: bool) -> Result<SceneBuilder> {
    let bad = |e: String| Error::SceneFile {
        path: "cornell_box.json (built in)".into(),
        reason: e,
    };
    let data: Data = serde_json::from_str(CORNELL_BOX_JSON).map_err(|e| bad(e.to_string()))?;
    let v3 = |a: [f32; 3]| Vec3::from_array(a);
    let mut b = SceneBuilder::new();
    let mut ids: HashMap<String, MaterialId> = HashMap::new();
    let mut names: Vec<&String> = data.materials.keys().collect();
    names.sort(); // deterministic material order
    for name in names {
        let m = &data.materials[name];
        ids.insert(
            name.clone(),
            b.material(Material::diffuse(
                name.clone(),
                v3(m.reflectance_linear_srgb),
            )),
        );
    }
    let white = data
        .materials
        .get("white")
        .ok_or_else(|| bad("no 'white' material".into()))?;
    let light = b.material(Material::emissive(
        "light",
        v3(white.reflectance_linear_srgb),
        v3(data.light.radiance_linear_srgb),
    ));
    let surfaces = data
        .surfaces
        .iter()
        .filter(|s| s.name != "ceiling")
        .filter(|s| {
            blocks || !(s.name.starts_with("short_block") || s.name.starts_with("tall_block"))
        })
        .chain(data.derived.ceiling_with_opening.iter());
    for s in surfaces {
        let m = *ids.get(&s.material).ok_or_else(|| {
            bad(format!(
                "surface '{}' has unknown material '{}'",
                s.name, s.material
            ))
        })?;
        b.quad(s.name.clone(), s.vertices_mm.map(v3), m);
    }
    b.quad("light", data.light.vertices_mm.map(v3), light);
    if let Some(m) = tall_block {
        let id = b.material(m);
        b.set_material_of_meshes("tall_block", id);
    }
    let c = &data.camera;
    b.camera(Camera::new(
        v3(c.position_mm),
        v3(c.direction),
        v3(c.up),
        c.fov_deg_derived,
    )?);
    Ok(b)
}
