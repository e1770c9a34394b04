//! One pass over OBJ text for what tobj does not keep: the line and the object (`o`/`g`) of
//! each statement. The loader checks vertices, face indices and `usemtl` names here, before
//! tobj parses the file, so that an error names `file.obj:LINE (object "NAME")` rather than
//! an index into one of tobj's per-material meshes. Nothing is stored per line: the pass keeps
//! counters, the `usemtl` statements (few) and borrowed names.

/// Where a statement of the OBJ text is: its 1-based line and the object it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Place<'a> {
    /// 1-based line number.
    pub line: usize,
    /// Name of the enclosing `o`/`g` statement; `None` before any (or for an empty name).
    pub object: Option<&'a str>,
}

/// A `usemtl` statement that at least one face uses.
#[derive(Clone, Copy, Debug)]
pub(crate) struct UseMtl<'a> {
    /// The material name.
    pub name: &'a str,
    /// Where the statement is.
    pub at: Place<'a>,
}

/// What the pass found.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObjScan<'a> {
    /// Number of `f` and `l` statements (tobj reads both as faces).
    pub faces: usize,
    /// Number of statements (lines that are neither blank nor comments).
    pub statements: usize,
    /// The `usemtl` statements that faces follow, in file order.
    pub materials: Vec<UseMtl<'a>>,
    /// The first face that comes before any `usemtl`, if one does.
    pub unmaterialled: Option<Place<'a>>,
}

/// Why the OBJ text is refused, and where.
pub(crate) type ScanError<'a> = (Place<'a>, String);

/// The statements of `text` (lines as tobj reads them): 1-based line number, keyword, and
/// the rest of the line, trimmed.
fn statements(text: &str) -> impl Iterator<Item = (usize, &str, &str)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let line = line.trim_start();
        let key = line.split_whitespace().next()?;
        (!key.starts_with('#')).then(|| (i + 1, key, line[key.len()..].trim()))
    })
}

/// The name an `o`/`g`/`usemtl` statement gives (the rest of its line, as tobj takes it).
fn object_name(rest: &str) -> Option<&str> {
    (!rest.is_empty()).then_some(rest)
}

/// Scans `text`: refuses a vertex with fewer than three numbers or a non-finite (in `f32`)
/// coordinate, and a face with no vertex or an index that is not a number, is 0, or points
/// outside the vertices the file defines.
pub(crate) fn scan(text: &str) -> Result<ObjScan<'_>, ScanError<'_>> {
    let mut out = ObjScan::default();
    let mut object = None;
    let mut vertices = 0usize;
    let mut material: Option<UseMtl> = None;
    let mut material_used = false;
    // The largest positive index and where it is: checked against the vertex count at the
    // end, as tobj accepts a face before the vertices it names (inside one object).
    let mut largest: Option<(usize, Place)> = None;
    for (line, key, rest) in statements(text) {
        out.statements += 1;
        let mut words = rest.split_whitespace();
        let at = Place { line, object };
        match key {
            "v" => {
                vertices += 1;
                for axis in ["x", "y", "z"] {
                    let Some(word) = words.next() else {
                        return Err((at, format!("vertex {vertices} has no {axis} coordinate")));
                    };
                    match word.parse::<f32>() {
                        Ok(c) if c.is_finite() => {}
                        Ok(_) => {
                            return Err((
                                at,
                                format!(
                                    "vertex {vertices} has a non-finite coordinate {axis} = \
                                     {word} (coordinates must be finite and within ±{:e})",
                                    f32::MAX
                                ),
                            ));
                        }
                        Err(_) => {
                            return Err((
                                at,
                                format!(
                                    "vertex {vertices}: {axis} coordinate '{word}' is not a number"
                                ),
                            ));
                        }
                    }
                }
            }
            "f" | "l" => {
                out.faces += 1;
                if out.unmaterialled.is_none() && material.is_none() {
                    out.unmaterialled = Some(at);
                }
                if !material_used && let Some(m) = material {
                    out.materials.push(m);
                    material_used = true;
                }
                let mut n = 0usize;
                for word in words {
                    n += 1;
                    let first = word.split('/').next().unwrap_or("");
                    let index: i64 = first
                        .parse()
                        .map_err(|_| (at, format!("face vertex '{word}' is not a vertex index")))?;
                    if index == 0 {
                        return Err((at, "face vertex index 0 (OBJ indices start at 1)".into()));
                    }
                    if index < 0 && index.unsigned_abs() > vertices as u64 {
                        return Err((
                            at,
                            format!(
                                "face vertex index {index} reaches before the first vertex \
                                 ({vertices} defined so far)"
                            ),
                        ));
                    }
                    let i = usize::try_from(index).unwrap_or(0);
                    if largest.is_none_or(|(l, _)| i > l) {
                        largest = Some((i, at));
                    }
                }
                if n == 0 {
                    return Err((at, "face without vertices".into()));
                }
            }
            "o" | "g" => object = object_name(rest),
            "usemtl" => {
                let Some(name) = object_name(rest) else {
                    return Err((at, "usemtl without a material name".into()));
                };
                material = Some(UseMtl { name, at });
                material_used = false;
            }
            _ => {}
        }
    }
    if let Some((i, at)) = largest
        && i > vertices
    {
        return Err((
            at,
            format!("face refers to vertex {i}, but the file defines {vertices} vertices"),
        ));
    }
    Ok(out)
}

/// Triangles tobj makes of a face of `n` vertices when triangulating: a fan of `n − 2`, and
/// one (degenerate) triangle for a point or a line.
fn triangles_of(n: usize) -> usize {
    n.max(3) - 2
}

/// Where the face is that gave the `triangle`-th triangle (0-based, over the whole file in
/// file order: tobj emits its meshes in file order and each mesh's triangles in face order).
/// A second pass, run only to report an error.
pub(crate) fn face_of_triangle(text: &str, triangle: usize) -> Option<Place<'_>> {
    let mut object = None;
    let mut seen = 0usize;
    for (line, key, rest) in statements(text) {
        match key {
            "f" | "l" => {
                seen += triangles_of(rest.split_whitespace().count());
                if triangle < seen {
                    return Some(Place { line, object });
                }
            }
            "o" | "g" => object = object_name(rest),
            _ => {}
        }
    }
    None
}

/// Refuses a face without a material: one before any `usemtl`, or one after a `usemtl` that
/// names no material of the MTL files `mtl_files`.
pub(crate) fn check_usemtl<'a>(
    scan: &ObjScan<'a>,
    materials: &[tobj::Material],
    mtl_files: &[String],
) -> Result<(), ScanError<'a>> {
    if let Some(p) = scan.unmaterialled {
        return Err((p, "face has no material: no usemtl before it".into()));
    }
    let Some(u) = scan
        .materials
        .iter()
        .find(|u| !materials.iter().any(|m| m.name == u.name))
    else {
        return Ok(());
    };
    let reason = if mtl_files.is_empty() {
        format!(
            "material '{}' is used, but the OBJ names no MTL file (mtllib)",
            u.name
        )
    } else {
        let mut names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).take(8).collect();
        if materials.len() > names.len() {
            names.push("…");
        }
        format!(
            "material '{}' is not in the MTL file(s) {} (they define: {})",
            u.name,
            mtl_files.join(", "),
            if names.is_empty() {
                "nothing".into()
            } else {
                names.join(", ")
            }
        )
    };
    Err((u.at, reason))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_objects_are_named() {
        let text = "# box\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\no floor\nusemtl white\n\
                    f 1 2 3 4\n\ng tall Block\nf 1 2 3\n";
        let s = scan(text).unwrap();
        assert_eq!((s.faces, s.statements), (2, 9));
        assert_eq!(s.materials.len(), 1);
        assert_eq!(s.materials[0].name, "white");
        assert_eq!(s.materials[0].at.object, Some("floor"));
        assert_eq!(s.unmaterialled, None);
        // The quad gives triangles 0 and 1, the triangle of "tall Block" triangle 2.
        let at = |t| face_of_triangle(text, t);
        assert_eq!(at(1).map(|p| (p.line, p.object)), Some((8, Some("floor"))));
        assert_eq!(
            at(2).map(|p| (p.line, p.object)),
            Some((11, Some("tall Block")))
        );
        assert_eq!(at(3), None);
    }

    #[test]
    fn bad_vertices_and_indices_are_located() {
        fn err(text: &str) -> ScanError<'_> {
            scan(text).map(|_| ()).unwrap_err()
        }
        let (at, why) = err("v 0 0 0\no lid\nv 1e39 0 0\n");
        assert_eq!((at.line, at.object), (3, Some("lid")));
        assert!(why.contains("non-finite coordinate x = 1e39"), "{why}");
        assert!(err("v 0 inf 0\n").1.contains("y = inf"));
        assert!(err("v 0 0\n").1.contains("no z coordinate"));
        assert!(err("v 0 0 0\nf 1 0 1\n").1.contains("index 0"));
        assert!(
            err("v 0 0 0\nf -2 1 1\n")
                .1
                .contains("before the first vertex")
        );
        assert!(err("v 0 0 0\nf\n").1.contains("without vertices"));
        let (at, why) = err("v 0 0 0\nv 1 0 0\nf 1 2 9/1/1\nv 0 1 0\n");
        assert_eq!(at.line, 3);
        assert!(why.contains("vertex 9, but the file defines 3"), "{why}");
        assert_eq!(
            scan("v 0 0 0\nf 1 1 1\n")
                .unwrap()
                .unmaterialled
                .map(|p| p.line),
            Some(2)
        );
    }
}
