//! User scenes: a Wavefront OBJ + MTL mesh and a small scene file, TOML or JSON, naming the
//! mesh, the camera, optional material overrides and optional render settings.
//!
//! MTL: `Kd` is the diffuse reflectance, `Ke` the emission; `illum 2` with a non-zero `Ks`
//! adds a glossy (normalised Phong) lobe of reflectance `Ks` and exponent `Ns` (default 0);
//! `illum 3` or `5` ("ray-traced reflection") makes an ideal mirror of reflectance `Ks` (its
//! `Kd` is dropped: a mirror has no diffuse part). Other `illum` values (0, 1, …) are
//! Lambertian and ignore `Ks`, as the MTL specification says. `Kd + Ks` must stay below 1.
//! Glass (a transparency `illum` 4, 6, 7 or 9 with `Ni` ≠ 1, or `d` < 1) becomes an ideal
//! dielectric ([`Material::tinted_glass`]) of index `Ni` (1.5 where only `d` < 1 marks it) and
//! transmission tint `Tf` (white if absent); its `Kd` and `Ks` are dropped, an `Ni` that is not
//! finite and positive fails the load, and the scene's [`Scene::notes`] list the glass
//! materials. The mesh's faces must point out of the glass (entering and leaving are told
//! apart by the side a ray hits).
//!
//! ```toml
//! mesh = "room.obj"            # relative to the scene file
//! [camera]
//! position = [0.0, 1.0, -3.0]
//! look_at = [0.0, 1.0, 0.0]    # or: direction = [0.0, 0.0, 1.0]
//! up = [0.0, 1.0, 0.0]
//! fov_deg = 40.0               # full vertical angle
//! [materials.block]             # optional; overrides the MTL material 'block'
//! specular = [0.5, 0.5, 0.5]   # glossy lobe reflectance …
//! roughness = 0.25             # … and roughness β (or: exponent = 30.0)
//! # mirror = [0.9, 0.9, 0.9]   # or an ideal mirror of this reflectance
//! # glass = 1.5                # or glass of this index of refraction (faces pointing out)
//! # tint = [0.9, 0.95, 1.0]    # … and its transmission per refraction (replaces the MTL's Tf)
//! # reflectance = [0.2, 0.2, 0.2]  # diffuse part
//! [render]                     # optional; command-line flags override these
//! width = 256
//! height = 256
//! paths = 1024                 # light paths N (older name: vpls)
//! interleave = 1               # any field of RenderDefaults: sequence, clamp ("none"), aa,
//! absorption = 0.6             # passes, compensation, bounces, seed, spp
//! ```

use crate::error::{Error, Result};
pub use crate::pipeline::config::RenderDefaults;
use crate::scene::camera::Camera;
use crate::scene::obj_lines;
pub use crate::scene::scene_file::{CameraSpec, MaterialSpec, SceneFile, Tint, parse_scene_file};
use crate::scene::{Material, Scene, SceneBuilder};
use glam::Vec3;
use std::path::Path;

/// The material an MTL entry describes (see the module documentation for `illum` and glass).
pub fn mtl_material(m: &tobj::Material) -> Material {
    use crate::scene::brdf::Specular;
    let kd = m.diffuse.map(Vec3::from_array).unwrap_or(Vec3::ZERO);
    let ke = m.emissive.map(Vec3::from_array).unwrap_or(Vec3::ZERO);
    if is_glass(m) {
        let mut out = Material::tinted_glass(m.name.clone(), glass_index(m), transmission_tint(m));
        out.emission = ke; // a glowing glass fails validation, naming the material
        return out;
    }
    let ks = m.specular.map(Vec3::from_array).unwrap_or(Vec3::ZERO);
    let mut out = Material::emissive(m.name.clone(), kd, ke);
    if ks != Vec3::ZERO {
        match m.illumination_model {
            Some(2) => {
                out.specular = Specular::Glossy {
                    reflectance: ks,
                    exponent: m.shininess.unwrap_or(0.0),
                }
            }
            Some(3) | Some(5) => {
                out.reflectance = Vec3::ZERO;
                out.specular = Specular::Mirror { reflectance: ks };
            }
            _ => {}
        }
    }
    out
}

/// The largest reflectance `Kd + Ks` (any channel) an MTL material is scaled down to when it
/// asks for 1 or more (`Kd 1 1 1` lights, Blender's `Kd 0.8` with `Ks 0.5`): below 1 so that
/// light transport converges, and not so close to 1 that fractional absorption continues
/// nearly every path forever.
pub const MAX_REFLECTANCE: f32 = 0.95;

/// Scales `m`'s diffuse and specular reflectance by one factor so that their sum peaks at
/// [`MAX_REFLECTANCE`] if it reaches 1; returns the factor if it did.
fn conserve_energy(m: &mut Material) -> Option<f32> {
    use crate::scene::brdf::Specular;
    if m.brdf().is_glass() {
        return None; // R + T = 1: glass conserves energy by construction
    }
    let total = (m.reflectance + m.specular.reflectance()).max_element();
    if !(total >= 1.0 && total.is_finite()) {
        return None;
    }
    let f = MAX_REFLECTANCE / total;
    m.reflectance *= f;
    match &mut m.specular {
        Specular::Glossy { reflectance, .. } | Specular::Mirror { reflectance } => {
            *reflectance *= f
        }
        Specular::None | Specular::Dielectric { .. } => {}
    }
    Some(f)
}

/// Whether an MTL entry asks for a transparent dielectric: a transparency `illum` (4, 6, 7 or
/// 9) with an index of refraction `Ni` other than 1, or a dissolve `d` below 1. Exporters
/// write `illum 4` with `Ni 1` and `Tf 1` on every material of opaque scenes; those are opaque.
fn is_glass(m: &tobj::Material) -> bool {
    let transparent_model = matches!(m.illumination_model, Some(4 | 6 | 7 | 9));
    // NaN counts as "not 1": such a glass must fail the load rather than turn opaque.
    let refracts = m
        .optical_density
        .is_some_and(|n| n.is_nan() || (n - 1.0).abs() > 1e-6);
    let dissolves = m.dissolve.is_some_and(|d| d < 1.0);
    (transparent_model && refracts) || dissolves
}

/// The index of refraction of an MTL glass: `Ni` where it marks the glass (a value other than
/// 1), else 1.5, a typical crown glass, for a glass marked only by a dissolve `d` < 1. An `Ni`
/// of 0 or below, or NaN, is kept so that building the scene fails naming the material.
fn glass_index(m: &tobj::Material) -> f32 {
    match m.optical_density {
        Some(n) if (n - 1.0).abs() > 1e-6 || n.is_nan() => n,
        _ => 1.5,
    }
}

/// The transmission tint of an MTL glass: its `Tf` as an RGB triple (or one grey value),
/// white when absent or given in a form this reader does not take (`Tf xyz …`,
/// `Tf spectral …`).
fn transmission_tint(m: &tobj::Material) -> Vec3 {
    let Some(tf) = m.unknown_param.get("Tf") else {
        return Vec3::ONE;
    };
    let v: Option<Vec<f32>> = tf.split_whitespace().map(|t| t.parse().ok()).collect();
    match v.as_deref() {
        Some([g]) => Vec3::splat(*g),
        Some([r, g, b]) => Vec3::new(*r, *g, *b),
        _ => Vec3::ONE,
    }
}

/// One sentence on how the file's materials were read, where something was not as written
/// or where the reading needs saying: glass (rendered as an ideal dielectric with its `Ni`)
/// and transparency models read as opaque. `None` when every material is shown as written.
fn materials_note(materials: &[tobj::Material]) -> Option<String> {
    let glass: Vec<&str> = materials
        .iter()
        .filter(|m| is_glass(m))
        .map(|m| m.name.as_str())
        .collect();
    let opaque = materials
        .iter()
        .filter(|m| matches!(m.illumination_model, Some(4 | 6 | 7 | 9)) && !is_glass(m))
        .count();
    let mut parts = Vec::new();
    if !glass.is_empty() {
        parts.push(format!(
            "{} glass material(s) ({}) rendered as glass (ideal dielectric of index Ni, 1.5 \
             where only d < 1 marks it, tinted by Tf; Kd and Ks dropped)",
            glass.len(),
            glass.join(", ")
        ));
    }
    if opaque > 0 {
        parts.push(format!(
            "{opaque} material(s) with a transparency illum but Ni 1 and d 1 read as opaque"
        ));
    }
    (!parts.is_empty()).then(|| format!("of {} materials, {}", materials.len(), parts.join("; ")))
}

/// Reads one of a scene's files as text: from the file system, or from text built into the
/// binary (the built-in scenes are OBJ/MTL/TOML files too, and go through the same parser).
pub type ReadText<'a> = &'a dyn Fn(&Path) -> std::io::Result<String>;

/// The file system's [`ReadText`]: regular files of at most
/// [`crate::bounded_read::MAX_SCENE_FILE_BYTES`] only, so a directory, a device (`/dev/zero`) or a FIFO
/// named as a scene, mesh or MTL file is refused before anything is read.
fn read_file(path: &Path) -> std::io::Result<String> {
    crate::bounded_read::read_text_file(path, crate::bounded_read::MAX_SCENE_FILE_BYTES)
}

/// Loads a scene: a scene file (`.toml`/`.json`), or an `.obj` directly (then the camera is
/// the axis-aligned view of the mesh's bounding box that sees the most lit surface,
/// [`crate::scene::autocamera::auto_camera`]).
pub fn load_scene(path: &Path) -> Result<(Scene, RenderDefaults)> {
    load_scene_with(path, &read_file)
}

/// [`load_scene`] with the files read by `read` (paths are joined as on the file system).
///
/// ```
/// use std::path::Path;
/// let files = |p: &Path| -> std::io::Result<String> {
///     match p.file_name().and_then(|n| n.to_str()) {
///         Some("s.toml") => Ok("mesh = \"m.obj\"\n[camera]\nposition = [0.5, 0.5, -2]\n\
///                               look_at = [0.5, 0.3, 0.5]\nfov_deg = 40\n".into()),
///         Some("m.obj") => Ok("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 1 0\n\
///                              usemtl lamp\nf 1 2 4\nusemtl white\nf 1 3 2\n".into()),
///         Some("m.mtl") => Ok("newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKe 1 1 1\n".into()),
///         _ => Err(std::io::ErrorKind::NotFound.into()),
///     }
/// };
/// let (scene, _) = radiosity::scene::loader::load_scene_with(Path::new("in/s.toml"), &files)?;
/// assert_eq!(scene.triangle_count(), 2);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn load_scene_with(path: &Path, read: ReadText) -> Result<(Scene, RenderDefaults)> {
    let is_obj = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if is_obj {
        let mut b = SceneBuilder::new();
        let bounds = add_obj_with(&mut b, path, read)?;
        let c = (bounds.0 + bounds.1) * 0.5;
        let r = (bounds.1 - bounds.0).length().max(f32::MIN_POSITIVE);
        // A provisional camera (the builder needs one); the probed view replaces it.
        b.camera(Camera::look_at(c - Vec3::Z * (1.6 * r), c, Vec3::Y, 40.0)?);
        let mut scene = b.build()?;
        scene.set_camera(crate::scene::autocamera::auto_camera(&scene)?);
        return Ok((scene, RenderDefaults::default()));
    }
    let text = read(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let file = parse_scene_file(path, &text)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut b = SceneBuilder::new();
    add_obj_with(&mut b, &dir.join(&file.mesh), read)?;
    for (name, spec) in &file.materials {
        let m = b.material_by_name(name).ok_or_else(|| Error::SceneFile {
            path: path.to_path_buf(),
            reason: format!("[materials.{name}]: the mesh has no material '{name}'"),
        })?;
        if let Some(note) = spec.apply(m)? {
            b.note(note);
        }
    }
    b.camera(file.camera.camera()?);
    Ok((b.build()?, file.render))
}

/// The first MTL colour statement (`Ka`, `Kd`, `Ks`, `Ke`) with fewer than three numbers, which
/// tobj would panic on, or with a finite number past the largest `f32`, which tobj would round
/// to infinity (and validation then call infinite); `None` if there is none.
fn bad_mtl_colour(text: &str) -> Option<String> {
    text.lines().enumerate().find_map(|(i, line)| {
        let mut words = line.split_whitespace();
        let key = words.next()?;
        if !matches!(key, "Ka" | "Kd" | "Ks" | "Ke") {
            return None;
        }
        let numbers: Vec<&str> = words.collect();
        if numbers.len() < 3 {
            let n = numbers.len();
            return Some(format!(
                "line {}: {key} needs three numbers, got {n}",
                i + 1
            ));
        }
        let huge = numbers.iter().find(|w| {
            w.parse::<f64>()
                .is_ok_and(|x| x.is_finite() && x.abs() > f64::from(f32::MAX))
        })?;
        Some(format!(
            "line {}: {key} {huge} is out of range: it must lie within ±{:e} (the largest f32)",
            i + 1,
            f32::MAX
        ))
    })
}

/// Adds every model of an OBJ file (triangulated) with its MTL material; returns the bounds.
pub fn add_obj(b: &mut SceneBuilder, path: &Path) -> Result<(Vec3, Vec3)> {
    add_obj_with(b, path, &read_file)
}

/// [`add_obj`] with the OBJ and its MTL files read by `read`.
fn add_obj_with(b: &mut SceneBuilder, path: &Path, read: ReadText) -> Result<(Vec3, Vec3)> {
    let obj_text = read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let obj_err = |reason: String| Error::Obj {
        path: path.to_path_buf(),
        reason,
    };
    let at = |p: obj_lines::Place, reason: String| Error::ObjAt {
        path: path.to_path_buf(),
        line: p.line,
        object: p.object.map(str::to_owned),
        reason,
    };
    let scan = obj_lines::scan(&obj_text).map_err(|(p, reason)| at(p, reason))?;
    if scan.faces == 0 {
        return Err(obj_err(if scan.statements == 0 {
            "the OBJ is empty".into()
        } else {
            "the OBJ has no faces (no 'f' statement)".into()
        }));
    }
    // tobj 4.0.5 panics on an MTL colour with fewer than three numbers (`Kd 0.5`; found by
    // fuzz/obj_mtl). The MTL text is therefore read and checked here before tobj parses it,
    // which also lets the error name the line; the catch_unwind stays as a backstop.
    let mtl_problem = std::cell::RefCell::new(None::<String>);
    let mtl_files = std::cell::RefCell::new(Vec::<String>::new());
    let load_mtl = |mtl: &Path| -> tobj::MTLLoadResult {
        mtl_files.borrow_mut().push(mtl.display().to_string());
        let full = path
            .parent()
            .map_or_else(|| mtl.to_path_buf(), |d| d.join(mtl));
        let text = read(&full).map_err(|e| {
            *mtl_problem.borrow_mut() = Some(format!("cannot read '{}': {e}", full.display()));
            tobj::LoadError::OpenFileFailed
        })?;
        if let Some(reason) = bad_mtl_colour(&text) {
            *mtl_problem.borrow_mut() = Some(format!("'{}': {reason}", full.display()));
            return Err(tobj::LoadError::MaterialParseError);
        }
        tobj::load_mtl_buf(&mut text.as_bytes())
    };
    let mut reader = obj_text.as_bytes();
    let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &opts, load_mtl)
    }))
    .map_err(|_| obj_err("malformed MTL file".into()))?;
    let mtl_problem = mtl_problem.into_inner();
    let (models, materials) = loaded.map_err(|e| obj_err(e.to_string()))?;
    let materials = materials.map_err(|e| {
        obj_err(match &mtl_problem {
            Some(p) => format!("cannot load its MTL file {p}"),
            None => format!("cannot load its MTL file: {e}"),
        })
    })?;
    obj_lines::check_usemtl(&scan, &materials, &mtl_files.into_inner())
        .map_err(|(p, r)| at(p, r))?;
    if let Some(note) = materials_note(&materials) {
        b.note(format!("'{}': {note}", path.display()));
    }
    let mut scaled = Vec::new();
    let ids: Vec<_> = materials
        .iter()
        .map(|m| {
            let mut mat = mtl_material(m);
            if let Some(f) = conserve_energy(&mut mat) {
                scaled.push(format!("'{}' ×{f:.3}", mat.name));
            }
            b.material(mat)
        })
        .collect();
    if !scaled.is_empty() {
        b.note(format!(
            "'{}': reflectance Kd + Ks of 1 or more scaled so that it peaks at {MAX_REFLECTANCE} \
             (energy conservation): {}; a scene file's [materials.NAME] sets it instead",
            path.display(),
            scaled.join(", ")
        ));
    }
    let mut lo = Vec3::INFINITY;
    let mut hi = Vec3::NEG_INFINITY;
    let mut meshes = Vec::with_capacity(models.len());
    for model in models {
        let mesh = &model.mesh;
        let mat = mesh
            .material_id
            .and_then(|i| ids.get(i).copied())
            .ok_or_else(|| obj_err(format!("object '{}' has no material (usemtl)", model.name)))?;
        // tobj divides by a `w` coordinate after the scan: that can still overflow.
        if mesh.positions.iter().any(|c| !c.is_finite()) {
            return Err(obj_err(format!(
                "object '{}': a vertex divided by its w is not finite",
                model.name
            )));
        }
        let positions: Vec<Vec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        for p in &positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let indices: Vec<[u32; 3]> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        meshes.push((model.name, positions, indices, mat));
    }
    let diag = (hi - lo).length();
    add_meshes(b, meshes, diag, path, &obj_text)?;
    Ok((lo, hi))
}

/// A mesh as tobj gives it: name, positions, triangles, material.
type ObjMesh = (String, Vec<Vec3>, Vec<[u32; 3]>, crate::scene::MaterialId);

/// Adds the meshes of the OBJ file `path` (text `obj_text`, bounding-box diagonal `diag`),
/// skipping zero-area triangles and refusing one whose area overflows, by its face line.
fn add_meshes(
    builder: &mut SceneBuilder,
    meshes: Vec<ObjMesh>,
    diag: f32,
    path: &Path,
    obj_text: &str,
) -> Result<()> {
    // Exported meshes often hold a few zero-area triangles (collapsed edges); they carry no
    // light and have no normal, so they are skipped and counted rather than refused. The
    // threshold is the scene builder's. Triangles are numbered over the file (tobj's order),
    // so that one can be traced back to its face line.
    let mut skipped = 0usize;
    let mut first_skipped = None;
    let mut triangle = 0usize;
    for (name, positions, indices, mat) in meshes {
        let mut kept = Vec::with_capacity(indices.len());
        for t in indices {
            let here = triangle;
            triangle += 1;
            let [Some(a), Some(b), Some(c)] = t.map(|i| positions.get(i as usize).copied()) else {
                kept.push(t); // the builder reports the bad index
                continue;
            };
            let cross = (b - a).cross(c - a);
            if !cross.is_finite() {
                let reason = "the face's area overflows f32 (its coordinates are too large; \
                              scale the model down)";
                return Err(match obj_lines::face_of_triangle(obj_text, here) {
                    Some(p) => Error::ObjAt {
                        path: path.to_path_buf(),
                        line: p.line,
                        object: p.object.map(str::to_owned),
                        reason: reason.into(),
                    },
                    None => Error::Obj {
                        path: path.to_path_buf(),
                        reason: format!("object '{name}': {reason}"),
                    },
                });
            }
            if crate::scene::is_degenerate_area(0.5 * cross.length(), diag) {
                skipped += 1;
                first_skipped.get_or_insert(here);
            } else {
                kept.push(t);
            }
        }
        if !kept.is_empty() || positions.is_empty() {
            builder.mesh(name, positions, kept, mat);
        }
    }
    if let Some(t) = first_skipped {
        let first = match obj_lines::face_of_triangle(obj_text, t) {
            Some(obj_lines::Place {
                line,
                object: Some(o),
            }) => format!("line {line}, object '{o}'"),
            Some(p) => format!("line {}", p.line),
            None => "unknown line".into(),
        };
        builder.note(format!(
            "'{}': skipped {skipped} zero-area triangle(s) (the first at {first})",
            path.display()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mtl(name: &str, illum: Option<u8>, ni: Option<f32>, d: Option<f32>) -> tobj::Material {
        tobj::Material {
            name: name.into(),
            illumination_model: illum,
            optical_density: ni,
            dissolve: d,
            ..Default::default()
        }
    }

    #[test]
    fn reflectances_of_one_or_more_are_scaled_to_conserve_energy() {
        let mut white = Material::diffuse("white", Vec3::ONE);
        assert_eq!(conserve_energy(&mut white), Some(MAX_REFLECTANCE));
        assert_eq!(white.reflectance, Vec3::splat(MAX_REFLECTANCE));
        let mut blender = mtl_material(&tobj::Material {
            name: "b".into(),
            diffuse: Some([0.8, 0.8, 0.8]),
            specular: Some([0.5, 0.5, 0.5]),
            shininess: Some(50.0),
            illumination_model: Some(2),
            ..Default::default()
        });
        let f = conserve_energy(&mut blender).unwrap();
        assert!((f - MAX_REFLECTANCE / 1.3).abs() < 1e-6);
        let sum = blender.reflectance + blender.specular.reflectance();
        assert!((sum.max_element() - MAX_REFLECTANCE).abs() < 1e-6);
        assert!(blender.validate().is_ok());
        let mut grey = Material::diffuse("grey", Vec3::splat(0.5));
        assert_eq!(conserve_energy(&mut grey), None);
    }

    /// A real-world OBJ: a white `Kd 1 1 1` floor with one collapsed (zero-area) triangle
    /// loads, with the scaling and the skipped triangle each in a note.
    #[test]
    fn zero_area_triangles_are_skipped_and_full_white_is_scaled() {
        let files = |p: &Path| -> std::io::Result<String> {
            match p.file_name().and_then(|n| n.to_str()) {
                Some("m.obj") => Ok("mtllib m.mtl\no floor\nusemtl white\n\
                    v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 2 0 0\n\
                    f 1 2 3\nf 1 3 4\nf 1 2 5\n\
                    o lamp\nusemtl lamp\nv 0.4 1 0.4\nv 0.6 1 0.4\nv 0.6 1 0.6\nf 6 7 8\n"
                    .into()),
                Some("m.mtl") => {
                    Ok("newmtl white\nKd 1 1 1\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n".into())
                }
                _ => Err(std::io::ErrorKind::NotFound.into()),
            }
        };
        let (s, _) = load_scene_with(Path::new("m.obj"), &files).unwrap();
        assert_eq!(
            s.triangle_count(),
            3,
            "the collinear triangle 1 2 5 is skipped"
        );
        let notes = s.notes().join("\n");
        assert!(
            notes
                .contains("skipped 1 zero-area triangle(s) (the first at line 11, object 'floor')"),
            "{notes}"
        );
        assert!(notes.contains("'white' ×0.950"), "{notes}");
        assert_eq!(s.materials()[0].reflectance, Vec3::splat(MAX_REFLECTANCE));
    }

    #[test]
    fn glass_is_an_index_other_than_one_or_a_dissolve_below_one() {
        assert!(is_glass(&mtl("glass", Some(7), Some(2.5), None)));
        assert!(is_glass(&mtl("veil", Some(2), None, Some(0.5))));
        // What exporters write on every opaque material.
        assert!(!is_glass(&mtl("wall", Some(4), Some(1.0), Some(1.0))));
        assert!(!is_glass(&mtl("plain", Some(2), Some(1.5), None)));
        let all = [
            mtl("glass", Some(7), Some(2.5), None),
            mtl("wall", Some(4), Some(1.0), Some(1.0)),
            mtl("floor", Some(4), Some(1.0), None),
            mtl("lamp", None, None, None),
        ];
        let note = materials_note(&all).unwrap();
        assert!(note.contains("of 4 materials"), "{note}");
        assert!(note.contains("1 glass material(s) (glass)"), "{note}");
        assert!(
            note.contains("2 material(s) with a transparency illum"),
            "{note}"
        );
        assert_eq!(materials_note(&all[3..]), None);
    }

    /// A scene file's `tint` replaces an MTL glass's `Tf` (one grey value or three channels),
    /// `glass` alone keeps it, and each says so in a note; a tint needs a glass.
    #[test]
    fn a_scene_file_tint_overrides_the_mtl_transmission() {
        use crate::scene::brdf::Specular;
        let files = |toml: &'static str| {
            move |p: &Path| -> std::io::Result<String> {
                match p.file_name().and_then(|n| n.to_str()) {
                    Some("s.toml") => Ok(toml.into()),
                    Some("m.obj") => Ok("mtllib m.mtl\nusemtl dark\n\
                        v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n\
                        usemtl lamp\nv 0 1 0\nv 1 1 0\nv 1 1 1\nf 4 5 6\n"
                        .into()),
                    Some("m.mtl") => Ok("newmtl dark\nillum 7\nNi 1.5\nTf 0.1 0.1 0.1\n\
                        newmtl lamp\nKd 0 0 0\nKe 5 5 5\n"
                        .into()),
                    _ => Err(std::io::ErrorKind::NotFound.into()),
                }
            }
        };
        let head = "mesh = 'm.obj'\n[camera]\nposition = [0.5, 0.5, -2]\nlook_at = [0.5, 0.5, 0]\nfov_deg = 40.0\n";
        let tint_of = |s: &Scene| match s.materials()[0].specular {
            Specular::Dielectric { ior, tint } => (ior, tint),
            other => panic!("not glass: {other:?}"),
        };
        let load = |body: &'static str| {
            let text: &'static str = Box::leak(format!("{head}{body}").into_boxed_str());
            load_scene_with(Path::new("s.toml"), &files(text))
        };
        let (s, _) = load("[materials.dark]\nglass = 2.5\ntint = [1.0, 0.9, 0.8]\n").unwrap();
        assert_eq!(tint_of(&s), (2.5, Vec3::new(1.0, 0.9, 0.8)));
        let notes = s.notes().join("\n");
        assert!(
            notes.contains("tint Vec3(1.0, 0.9, 0.8) from the scene file")
                && notes.contains("Tf Vec3(0.1, 0.1, 0.1) is not used"),
            "{notes}"
        );
        let (s, _) = load("[materials.dark]\ntint = 0.5\n").unwrap();
        assert_eq!(
            tint_of(&s),
            (1.5, Vec3::splat(0.5)),
            "an MTL glass keeps its Ni"
        );
        let (s, _) = load("[materials.dark]\nglass = 2.5\n").unwrap();
        assert_eq!(tint_of(&s), (2.5, Vec3::splat(0.1)));
        assert!(
            s.notes().join("\n").contains("keeps the MTL's Tf"),
            "{:?}",
            s.notes()
        );
        for bad in [
            "[materials.lamp]\ntint = 0.5\n",
            "[materials.dark]\ntint = 1.5\n",
            "[materials.dark]\ntint = [0.5, 0.5]\n",
            "[materials.dark]\ntint = 0.5\nmirror = [1, 1, 1]\n",
        ] {
            assert!(load(bad).is_err(), "{bad}");
        }
    }
}
