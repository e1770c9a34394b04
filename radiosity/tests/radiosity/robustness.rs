//! No NaN or infinity ever, even with VPLs on edges; bad scenes and settings are typed errors.

use radiosity::gather;
use radiosity::glam::Vec3;
use radiosity::vpl::{Vpl, VplSet};
use radiosity::{
    AntiAliasing, Camera, Error, GatherSettings, Material, RenderConfig, SceneBuilder,
    WalkSettings, cornell_box,
};

#[test]
fn vpls_on_edges_and_corners_give_finite_pixels() {
    let scene = cornell_box().unwrap();
    // VPLs exactly on the floor/back-wall edge, on a block's base edge, on a vertex and on
    // the light's rim, all unclamped.
    let spots = [
        (Vec3::new(300.0, 0.0, 559.2), Vec3::Y),
        (Vec3::new(290.0, 0.0, 114.0), Vec3::Y),
        (Vec3::new(0.0, 0.0, 0.0), Vec3::X),
        (Vec3::new(213.0, 548.8, 227.0), -Vec3::Y),
        (Vec3::new(130.0, 165.0, 65.0), Vec3::Y),
    ];
    let vpls: Vec<Vpl> = spots
        .iter()
        .enumerate()
        .map(|(i, &(p, n))| Vpl {
            position: p,
            normal: n,
            incoming: Vec3::ZERO,
            power: Vec3::splat(1e4),
            incident: Vec3::ZERO,
            material: 0,
            path: i as u32,
            depth: 0,
        })
        .collect();
    let set = VplSet {
        vpls,
        depth_counts: vec![spots.len() as u64],
        absorption: 0.5,
    };
    for aa in [
        AntiAliasing::Hammersley,
        AntiAliasing::Stratified,
        AntiAliasing::None,
    ] {
        let s = GatherSettings {
            width: 48,
            height: 48,
            passes: 4,
            aa,
            clamp: None,
            seed: 1,
            vpl_range: None,
            compensate: false,
            interleave: 1,
        };
        let im = gather::cpu(&scene, &set, &s, &|_| {}).unwrap().image();
        assert!(im.is_finite(), "{aa:?}");
        let s = GatherSettings {
            clamp: Some(30.0),
            compensate: true,
            ..s
        };
        assert!(
            gather::cpu(&scene, &set, &s, &|_| {})
                .unwrap()
                .image()
                .is_finite()
        );
    }
}

#[test]
fn renders_are_deterministic_and_partial_renders_merge_exactly() {
    // The Lambertian fast path and the general one (glossy, mirror chains), each with bias
    // compensation on: its emission term is not a sum over VPLs and must be added by one part
    // only (it was once added by every part).
    for name in ["cornell", "cornell-glossy", "cornell-mirror"] {
        let scene = radiosity::scene::cornell::cornell_variant(name).unwrap();
        let mut cfg = RenderConfig {
            walk: WalkSettings {
                paths: 1024,
                ..Default::default()
            },
            ..Default::default()
        };
        cfg.gather.width = 32;
        cfg.gather.height = 32;
        cfg.gather.passes = 4;
        assert!(cfg.gather.compensate);
        // The walk and the gather in explicit pools of 1 and 3 threads (rayon's default is
        // the machine's core count, which is 1 on a small CI runner: no comparison at all).
        let pool = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        };
        let run = |t: usize| {
            pool(t).install(|| {
                let vpls = radiosity::walk(&scene, &cfg).unwrap();
                let acc = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {}).unwrap();
                (vpls, acc)
            })
        };
        let (vpls, full) = run(3);
        assert!(
            full.compensated_energy > 0.0,
            "{name}: compensation never ran"
        );
        let (vpls1, again) = run(1);
        assert_eq!(
            vpls.vpls, vpls1.vpls,
            "{name}: thread count changed the walk"
        );
        // Bit for bit: the image and every statistic.
        assert_eq!(full, again, "{name}: thread count changed the accumulation");
        let n = vpls.vpls.len();
        let parts: Vec<_> = [0..n / 3, n / 3..n / 2, n / 2..n]
            .into_iter()
            .map(|r| {
                let mut g = cfg.gather.clone();
                g.vpl_range = Some(r);
                gather::cpu(&scene, &vpls, &g, &|_| {}).unwrap()
            })
            .collect();
        let merged = radiosity::Accumulation::merge(&parts).unwrap();
        assert!(merged.is_complete());
        for (a, b) in merged.image().pixels.iter().zip(&full.image().pixels) {
            assert!(
                (*a - *b).abs().max_element() <= 1e-5 * b.max_element().max(1e-6),
                "{name}: {a} vs {b}"
            );
        }
        if name != "cornell" {
            continue;
        }
        // Overlapping parts are refused.
        assert!(radiosity::Accumulation::merge(&[parts[0].clone(), parts[0].clone()]).is_err());
    }
}

fn builder_with_light() -> SceneBuilder {
    let mut b = SceneBuilder::new();
    let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, Vec3::ONE));
    b.quad(
        "lamp",
        [
            Vec3::new(0., 1., 0.),
            Vec3::new(1., 1., 0.),
            Vec3::new(1., 1., 1.),
            Vec3::new(0., 1., 1.),
        ],
        lamp,
    );
    b.camera(Camera::new(Vec3::new(0.5, 0.5, -2.), Vec3::Z, Vec3::Y, 40.).unwrap());
    b
}

#[test]
fn scene_errors_are_typed_and_name_the_culprit() {
    // No light.
    let mut b = SceneBuilder::new();
    let w = b.material(Material::diffuse("white", Vec3::splat(0.5)));
    b.quad(
        "floor",
        [Vec3::ZERO, Vec3::X, Vec3::new(1., 0., 1.), Vec3::Z],
        w,
    );
    b.camera(Camera::new(Vec3::new(0.5, 0.5, -2.), Vec3::Z, Vec3::Y, 40.).unwrap());
    assert!(matches!(b.build(), Err(Error::NoLight)));
    // NaN and infinite coordinates.
    for bad in [f32::NAN, f32::INFINITY] {
        let mut b = builder_with_light();
        let w = b.material(Material::diffuse("white", Vec3::splat(0.5)));
        b.mesh(
            "broken",
            vec![Vec3::ZERO, Vec3::new(bad, 0., 0.), Vec3::Z],
            vec![[0, 1, 2]],
            w,
        );
        match b.build() {
            Err(Error::NonFiniteVertex {
                mesh, vertex: 1, ..
            }) => assert_eq!(mesh, "broken"),
            other => panic!("expected NonFiniteVertex, got {other:?}"),
        }
    }
    // Degenerate triangle.
    let mut b = builder_with_light();
    let w = b.material(Material::diffuse("white", Vec3::splat(0.5)));
    b.mesh(
        "sliver",
        vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        vec![[0, 1, 2]],
        w,
    );
    let e = b.build().unwrap_err();
    assert!(matches!(&e, Error::DegenerateTriangle { mesh, triangle: 0 } if mesh == "sliver"));
    assert!(e.to_string().contains("sliver"));
    // Index out of range; reflectance ≥ 1.
    let mut b = builder_with_light();
    let w = b.material(Material::diffuse("white", Vec3::splat(0.5)));
    b.mesh("holey", vec![Vec3::ZERO, Vec3::X], vec![[0, 1, 5]], w);
    assert!(matches!(b.build(), Err(Error::BadIndex { index: 5, .. })));
    let mut b = builder_with_light();
    b.material(Material::diffuse("mirrorish", Vec3::splat(1.0)));
    assert!(matches!(b.build(), Err(Error::InvalidMaterial { .. })));
}

#[test]
fn missing_and_malformed_files_are_errors() {
    let dir = std::env::temp_dir().join(format!("radiosity-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = radiosity::scene::loader::load_scene(&dir.join("nope.toml")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        "mesh = \"missing.obj\"\n[camera]\nposition = [0,0,-1]\nlook_at = [0,0,0]\nfov_deg = 40\n",
    )
    .unwrap();
    let e = radiosity::scene::loader::load_scene(&scene).unwrap_err();
    assert!(
        matches!(&e, Error::Io { path, .. } if path.ends_with("missing.obj")),
        "{e}"
    );
    std::fs::write(&scene, "mesh = 3\n").unwrap();
    assert!(matches!(
        radiosity::scene::loader::load_scene(&scene),
        Err(Error::SceneFile { .. })
    ));
    // A valid OBJ + MTL scene with Kd and Ke loads and renders.
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\no floor\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl white\nf 1 4 3 2\n\
         o lamp\nv 0.4 1 0.4\nv 0.6 1 0.4\nv 0.6 1 0.6\nv 0.4 1 0.6\nusemtl lamp\nf 5 6 7 8\n",
    )
    .unwrap();
    std::fs::write(&scene, "mesh = \"m.obj\"\n[camera]\nposition = [0.5,0.5,-2]\nlook_at = [0.5,0.3,0.5]\nfov_deg = 40\n[render]\nwidth = 8\n").unwrap();
    let (s, d) = radiosity::scene::loader::load_scene(&scene).unwrap();
    assert_eq!(d.width, Some(8));
    assert_eq!(s.triangle_count(), 4);
    assert!(s.lights().power().x > 0.0);
    // The lamp quad is wound upwards in the file: its emission faces +y, away from the floor,
    // which the renderer must respect (one-sided emitters).
    let n = s.triangle_normal(2);
    assert!(n.y.abs() > 0.99);
    std::fs::remove_dir_all(&dir).ok();
}

/// The default reader of the loader takes regular files only: a device or FIFO named as a
/// scene, mesh or MTL file (whose reading might never end) is refused before it is read.
#[test]
fn scene_files_that_are_not_regular_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("radiosity-test-dev-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let not_regular = |e: &Error| e.to_string().contains("not a regular file");
    let e = radiosity::scene::loader::load_scene(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(not_regular(&e), "{e}");
    let obj = dir.join("zero.obj");
    std::fs::write(
        &obj,
        "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let e = radiosity::scene::loader::load_scene(&obj).unwrap_err();
    assert!(not_regular(&e), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn absurd_settings_are_refused() {
    let scene = cornell_box().unwrap();
    let cfg = RenderConfig::default();
    let vpls = radiosity::walk(
        &scene,
        &RenderConfig {
            walk: WalkSettings {
                paths: 4,
                ..Default::default()
            },
            ..cfg.clone()
        },
    )
    .unwrap();
    for (w, h) in [(0, 16), (16, 0), (1_000_000, 1_000_000)] {
        let s = GatherSettings {
            width: w,
            height: h,
            ..GatherSettings::default()
        };
        assert!(
            matches!(
                gather::cpu(&scene, &vpls, &s, &|_| {}),
                Err(Error::InvalidSetting { .. })
            ),
            "{w}×{h}"
        );
    }
    let s = GatherSettings {
        width: 4,
        height: 4,
        vpl_range: Some(0..1000),
        ..GatherSettings::default()
    };
    assert!(gather::cpu(&scene, &vpls, &s, &|_| {}).is_err());
    let s = GatherSettings {
        width: 4,
        height: 4,
        passes: 0,
        ..GatherSettings::default()
    };
    assert!(gather::cpu(&scene, &vpls, &s, &|_| {}).is_err());
    assert!(
        radiosity::walk(
            &scene,
            &RenderConfig {
                walk: WalkSettings {
                    paths: 0,
                    ..Default::default()
                },
                ..cfg
            }
        )
        .is_err()
    );
}

#[test]
fn a_hand_built_vpl_set_with_an_unrecorded_depth_is_a_typed_error_for_every_gatherer() {
    // Depth 2, but the set records counts for depths 0 and 1 only: no gatherer may index
    // past the counts (the general gatherer once did, and panicked).
    let vpl = |depth: u32| Vpl {
        position: Vec3::new(278.0, 300.0, 279.0),
        normal: -Vec3::Y,
        incoming: Vec3::Y,
        power: Vec3::splat(1e3),
        incident: Vec3::splat(1e3),
        material: 0,
        path: 0,
        depth,
    };
    let set = VplSet {
        vpls: vec![vpl(0), vpl(1), vpl(2)],
        depth_counts: vec![1, 1],
        absorption: 0.5,
    };
    let s = GatherSettings {
        width: 4,
        height: 4,
        passes: 2,
        interleave: 1,
        ..GatherSettings::default()
    };
    for name in ["cornell", "cornell-glossy", "cornell-mirror"] {
        let scene = radiosity::scene::cornell::cornell_variant(name).unwrap();
        let e = gather::cpu(&scene, &set, &s, &|_| {}).unwrap_err();
        assert!(
            matches!(e, Error::InvalidSetting { name: "vpls", .. })
                && e.to_string().contains("depth 2"),
            "{name}: {e}"
        );
    }
    assert_eq!(set.power_by_depth().len(), 2);
}

/// A change to the gather settings.
type Tweak = fn(&mut GatherSettings);

/// The parts of a 16×16 render of the Cornell box over three VPL ranges, with `tweak` applied
/// to the settings.
fn parts_with(
    scene: &radiosity::Scene,
    vpls: &radiosity::VplSet,
    tweak: impl Fn(&mut GatherSettings),
) -> (radiosity::Accumulation, Vec<radiosity::Accumulation>) {
    let mut g = GatherSettings {
        width: 16,
        height: 16,
        passes: 4,
        ..Default::default()
    };
    tweak(&mut g);
    let full = gather::cpu(scene, vpls, &g, &|_| {}).unwrap();
    let n = vpls.vpls.len();
    let parts = [0..n / 3, n / 3..n / 2, n / 2..n]
        .into_iter()
        .map(|r| {
            let mut p = g.clone();
            p.vpl_range = Some(r);
            gather::cpu(scene, vpls, &p, &|_| {}).unwrap()
        })
        .collect();
    (full, parts)
}

#[test]
fn merges_are_exact_for_every_sub_pixel_pattern_and_without_interleaving() {
    let scene = radiosity::cornell_box().unwrap();
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 256;
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let cases: [(&str, Tweak); 3] = [
        ("aa none", |g| g.aa = radiosity::AntiAliasing::None),
        ("aa stratified", |g| {
            g.aa = radiosity::AntiAliasing::Stratified
        }),
        ("interleave 1", |g| g.interleave = 1),
    ];
    for (name, tweak) in cases {
        let (full, parts) = parts_with(&scene, &vpls, tweak);
        let merged = radiosity::Accumulation::merge(&parts).unwrap();
        assert!(merged.is_complete(), "{name}");
        let mut worst = 0.0f32;
        for (a, b) in merged.image().pixels.iter().zip(&full.image().pixels) {
            worst = worst.max((*a - *b).abs().max_element() / b.max_element().max(1e-6));
        }
        eprintln!("{name}: merged vs full, max relative difference {worst:.2e}");
        assert!(worst <= 1e-5, "{name}: merged differs from full by {worst}");
        assert_eq!(merged.settings, full.settings, "{name}");
    }
}

#[test]
fn parts_with_other_settings_are_refused_naming_the_setting() {
    let scene = radiosity::cornell_box().unwrap();
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 64;
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let (_, base) = parts_with(&scene, &vpls, |_| {});
    let cases: [(&str, Tweak); 8] = [
        ("seed", |g| g.seed = 7),
        ("clamp", |g| g.clamp = Some(5.0)),
        ("clamp", |g| g.clamp = None),
        ("interleave", |g| g.interleave = 1),
        ("aa", |g| g.aa = radiosity::AntiAliasing::Stratified),
        ("compensate", |g| g.compensate = false),
        ("passes", |g| g.passes = 8),
        ("size", |g| g.width = 17),
    ];
    for (field, tweak) in cases {
        let (_, other) = parts_with(&scene, &vpls, tweak);
        // Two parts that together cover the VPLs exactly once: only the setting is wrong.
        let r =
            radiosity::Accumulation::merge(&[base[0].clone(), base[1].clone(), other[2].clone()]);
        match r {
            Err(e @ radiosity::Error::PartsDiffer { field: f, .. }) => {
                assert_eq!(f, field, "{e}");
                assert!(e.to_string().contains("other settings"), "{e}");
            }
            other => panic!("{field}: expected a refusal, got {other:?}"),
        }
    }
    // The recorded settings survive the partial-render file; a file without them (as written
    // before they were recorded) still reads, and merges only with parts like it.
    let mut buf = Vec::new();
    radiosity::output::write_partial(&base[2], &serde_json::Value::Null, &mut buf).unwrap();
    let (back, _) = radiosity::output::read_partial(&mut buf.as_slice()).unwrap();
    assert_eq!(back, base[2]);
    // A checksum covers header and pixels: one flipped bit of either is refused as corrupt.
    for at in [30, buf.len() / 2, buf.len() - 9] {
        let mut bad = buf.clone();
        bad[at] ^= 0x04;
        match radiosity::output::read_partial(&mut bad.as_slice()) {
            Err(e @ radiosity::Error::Partial(_)) => {
                assert!(e.to_string().contains("corrupt"), "byte {at}: {e}")
            }
            other => panic!("byte {at}: expected a refusal, got {other:?}"),
        }
    }
    // The first format (no checksum) still reads.
    let mut v1 = buf[..buf.len() - 8].to_vec();
    v1[..8].copy_from_slice(b"IRPART01");
    assert_eq!(
        radiosity::output::read_partial(&mut v1.as_slice())
            .unwrap()
            .0,
        base[2]
    );
    let mut old = base[2].clone();
    old.settings = None;
    let mut buf = Vec::new();
    radiosity::output::write_partial(&old, &serde_json::Value::Null, &mut buf).unwrap();
    assert!(!String::from_utf8_lossy(&buf).contains("\"gather\""));
    let (back, _) = radiosity::output::read_partial(&mut buf.as_slice()).unwrap();
    assert_eq!(back.settings, None);
    let mut old0 = base[0].clone();
    old0.settings = None;
    assert!(radiosity::Accumulation::merge(&[old0.clone(), back.clone()]).is_ok());
    assert!(matches!(
        radiosity::Accumulation::merge(&[base[0].clone(), back]),
        Err(radiosity::Error::PartsDiffer {
            field: "settings",
            ..
        })
    ));
}

#[test]
fn the_path_tracer_does_not_depend_on_the_thread_count() {
    use radiosity::reference::{ReferenceSettings, path_trace};
    let scene = cornell_box().unwrap();
    let s = ReferenceSettings {
        width: 12,
        height: 12,
        spp: 8,
        seed: 5,
        max_bounces: None,
        mirror_nee: true,
    };
    let run = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| path_trace(&scene, &s, &|_| {}).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert!(a.mean.mean().x > 0.0);
    assert_eq!(a.mean, b.mean, "thread count changed the mean");
    assert_eq!(a.variance, b.variance, "thread count changed the variance");
}

/// Loads `obj` (as `box.obj`, with `m.mtl` = `mtl`) and returns the error's message.
fn obj_error(obj: &str, mtl: &str) -> String {
    let files = |p: &std::path::Path| -> std::io::Result<String> {
        match p.file_name().and_then(|n| n.to_str()) {
            Some("box.obj") => Ok(obj.into()),
            Some("m.mtl") => Ok(mtl.into()),
            _ => Err(std::io::ErrorKind::NotFound.into()),
        }
    };
    match radiosity::scene::loader::load_scene_with(std::path::Path::new("box.obj"), &files) {
        Ok(_) => panic!("{obj} loaded"),
        Err(e) => e.to_string(),
    }
}

/// OBJ errors name the file, the OBJ line and the object (`o`/`g`), and the real cause: not
/// the automatic camera that would fail on the bad bounds later, nor a tobj mesh index.
#[test]
fn obj_errors_name_the_line_the_object_and_the_cause() {
    const MTL: &str = "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKe 1 1 1\n";
    let head = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: &[(String, &str)] = &[
        (
            format!("{head}o tallBlock\nv 1e39 0 0\nusemtl lamp\nf 1 2 3\n"),
            "box.obj:6 (object \"tallBlock\"): vertex 4 has a non-finite coordinate x = 1e39",
        ),
        (
            format!("{head}v inf 0 0\n"),
            "box.obj:5: vertex 4 has a non-finite",
        ),
        (
            format!("{head}o lid\nusemtl nosuch\nf 1 2 3\n"),
            "box.obj:6 (object \"lid\"): material 'nosuch' is not in the MTL file(s) m.mtl \
             (they define: white, lamp)",
        ),
        (
            format!("{head}g shortBlock\nusemtl lamp\nf 1 2 3\nf 1 2 7\n"),
            "box.obj:8 (object \"shortBlock\"): face refers to vertex 7, but the file defines 3",
        ),
        (
            format!("{head}f 1 2 3\n"),
            "box.obj:5: face has no material",
        ),
        (
            "mtllib m.mtl\nv 0 0 0\nv 1e20 0 0\nv 0 1e20 0\no big\nusemtl lamp\nf 1 2 3\n".into(),
            "box.obj:7 (object \"big\"): the face's area overflows f32",
        ),
        (
            head.into(),
            "box.obj: cannot load the OBJ/MTL mesh: the OBJ has no faces",
        ),
        ("# nothing\n\n".into(), "the OBJ is empty"),
    ];
    for (obj, want) in cases {
        let e = obj_error(obj, MTL);
        assert!(e.contains(want), "{obj:?}:\n  got  {e}\n  want {want}");
        assert!(
            !e.contains("camera") && !e.contains("unnamed_object"),
            "{e}"
        );
    }
}
