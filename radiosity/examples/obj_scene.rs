//! A scene of one's own: an OBJ mesh with its MTL materials and a TOML scene file (camera,
//! a glossy override, render settings), loaded and rendered through the pipeline:
//! `cargo run --release -p radiosity --example obj_scene -- DIR` writes the three files and
//! `room.png` into DIR (default: a temporary directory).
use radiosity::pipeline::{RenderSettings, render};
use radiosity::scene::loader::load_scene;

/// A box open towards the camera, 2 units on a side: a grey floor, ceiling and back wall, a
/// red and a green side wall, a light panel under the ceiling and a cube on the floor.
const OBJ: &str = "\
mtllib room.mtl
v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv -1 2 -1\nv 1 2 -1\nv 1 2 1\nv -1 2 1
v -0.3 1.99 -0.3\nv 0.3 1.99 -0.3\nv 0.3 1.99 0.3\nv -0.3 1.99 0.3
v -0.5 0 0\nv 0 0 0\nv 0 0 0.5\nv -0.5 0 0.5\nv -0.5 0.5 0\nv 0 0.5 0\nv 0 0.5 0.5\nv -0.5 0.5 0.5
usemtl grey
f 1 2 3\nf 1 3 4\nf 5 8 7\nf 5 7 6\nf 4 3 7\nf 4 7 8
usemtl red
f 1 4 8\nf 1 8 5
usemtl green
f 2 6 7\nf 2 7 3
usemtl light
f 9 10 11\nf 9 11 12
usemtl block
f 17 18 19\nf 17 19 20\nf 13 14 18\nf 13 18 17\nf 14 15 19\nf 14 19 18
f 15 16 20\nf 15 20 19\nf 16 13 17\nf 16 17 20
";
const MTL: &str = "\
newmtl grey\nKd 0.7 0.7 0.7
newmtl red\nKd 0.6 0.05 0.05
newmtl green\nKd 0.1 0.5 0.1
newmtl light\nKd 0.8 0.8 0.8\nKe 20 20 20
newmtl block\nKd 0.6 0.6 0.6
";
const TOML: &str = r#"mesh = "room.obj"
[camera]
position = [0.0, 1.0, -3.2]
look_at = [0.0, 1.0, 0.0]
fov_deg = 45.0
[materials.block]
specular = [0.3, 0.3, 0.3]
roughness = 0.3
[render]
width = 96
height = 96
paths = 2048
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("radiosity-obj-scene"));
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("room.obj"), OBJ)?;
    std::fs::write(dir.join("room.mtl"), MTL)?;
    std::fs::write(dir.join("room.toml"), TOML)?;
    // The scene and its `[render]` table, which fills the settings it names.
    let (scene, file_settings) = load_scene(&dir.join("room.toml"))?;
    let settings = RenderSettings {
        config: file_settings.config(),
        ..RenderSettings::default()
    };
    let out = render(&scene, &settings, &())?;
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }
    let r = &out.record;
    println!(
        "{} triangles, {} VPLs with the {} gatherer ({}×{}, interleave {})",
        r.triangles,
        r.vpl_count,
        r.settings.gatherer,
        r.settings.width,
        r.settings.height,
        r.settings.interleave
    );
    let png = dir.join("room.png");
    radiosity::output::write_png(
        &out.accumulation.image(),
        1.0,
        &mut std::fs::File::create(&png)?,
    )?;
    println!("wrote {}", png.display());
    Ok(())
}
