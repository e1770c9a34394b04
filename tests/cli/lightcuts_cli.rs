//! `ir render --gather`: bad tree-method options get one clear `ir: error:` line and a
//! non-zero exit, and a tree render's JSON record carries its cut and tree statistics.

use std::process::Command;

fn ir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn bad_tree_options_are_one_clear_line() {
    let dir = std::env::temp_dir().join(format!("ir-lightcuts-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("bad.exr");
    let out = out.to_str().unwrap();
    let base = [
        "render", "--width", "4", "--height", "4", "--paths", "8", "-q", "-o", out,
    ];
    let cases: &[(&[&str], &str)] = &[
        (
            &["--gather", "lightcuts", "--lightcut-error", "0"],
            "lightcut-error",
        ),
        (
            &["--gather", "lightcuts", "--lightcut-error", "-0.5"],
            "lightcut-error",
        ),
        (
            &["--gather", "lightcuts", "--lightcut-error", "1"],
            "lightcut-error",
        ),
        (
            &["--gather", "lightcuts", "--lightcut-error", "NaN"],
            "lightcut-error",
        ),
        (&["--gather", "stochastic", "--max-cut", "0"], "max-cut"),
        (&["--gather", "lightcuts", "--max-cut", "0"], "max-cut"),
        (&["--gather", "lightcuts", "--backend", "gpu"], "CPU only"),
        (&["--gather", "stochastic", "--backend", "gpu"], "CPU only"),
        (&["--lightcut-error", "0.01"], "--gather lightcuts"),
        (&["--tree-shading", "surfaces"], "--gather lightcuts"),
        (
            &["--gather", "lightcuts", "--scene", "cornell-mirror"],
            "mirror",
        ),
    ];
    for (extra, want) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        let o = ir(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(!err.contains("panicked"), "{extra:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_tree_render_records_its_cuts() {
    let dir = std::env::temp_dir().join(format!("ir-lightcuts-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (method, shading) in [
        ("lightcuts", "surfaces"),
        ("stochastic", "surfaces"),
        ("lightcuts", "passes"),
    ] {
        let out = dir.join(format!("{method}-{shading}.exr"));
        let o = ir(&[
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--paths",
            "4000",
            "--passes",
            "2",
            "--gather",
            method,
            "--tree-shading",
            shading,
            "-q",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rec: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.with_extension("json")).unwrap()).unwrap();
        assert_eq!(rec["settings"]["gather_method"], method);
        assert_eq!(rec["settings"]["interleave"], 1);
        // `--clamp auto` starts a tree gather from its own bound, which follows the VPLs
        // per pass, or all of them shading surfaces (the pilot may only raise it).
        let clamp = rec["settings"]["clamp"].as_f64().unwrap();
        let planned = radiosity::WalkPlan::new(
            &radiosity::cornell_box().unwrap(),
            &radiosity::WalkSettings {
                paths: 4000,
                ..radiosity::RenderConfig::default().walk
            },
        )
        .unwrap()
        .max_vpls();
        // Both rules lie well above the brute-force bound of 10 here: about `planned/48`
        // per pass of two, `planned/96` over all.
        let (start, above) = match shading {
            "passes" => (radiosity::gather::tree_clamp(planned, 2), 100.0),
            _ => (
                radiosity::gather::TreeShading::Surfaces.clamp(planned, 2),
                50.0,
            ),
        };
        let start = f64::from(start);
        assert!(
            start > above && clamp >= start,
            "{method}: clamp {clamp}, {start}"
        );
        let t = &rec["lightcuts"];
        assert_eq!(t["method"], method);
        assert_eq!(t["shading"], shading);
        assert!(t["mean_cut_size"].as_f64().unwrap() >= 1.0, "{t}");
        assert!(t["largest_cut_size"].as_u64().unwrap() >= 1, "{t}");
        assert!(t["tree_bytes"].as_u64().unwrap() > 0, "{t}");
        let rays = rec["shadow_rays"].as_f64().unwrap();
        assert!((t["shadow_rays_per_pixel"].as_f64().unwrap() - rays / 64.0).abs() < 1e-9);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The light trees' memory is planned before anything is built: under a memory limit that
/// holds a brute-force render of these VPLs but not their trees, the tree render is refused
/// with one line naming the trees, and the brute-force one runs.
#[test]
fn tree_memory_is_checked_before_the_build() {
    let scene = radiosity::cornell_box().unwrap();
    let walk = radiosity::WalkSettings {
        paths: 20_000,
        ..radiosity::RenderConfig::default().walk
    };
    let n = radiosity::WalkPlan::new(&scene, &walk).unwrap().max_vpls();
    let brute = radiosity::pipeline::memory::gather_bytes(8, 8, n);
    let trees = radiosity::lighttree::LightTree::planned_bytes(n as usize);
    let limit = (brute + trees / 2).to_string();
    let dir = std::env::temp_dir().join(format!("ir-lightcuts-mem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("m.exr");
    let run = |gather: &str| {
        Command::new(env!("CARGO_BIN_EXE_ir"))
            .args([
                "render", "--width", "8", "--height", "8", "--paths", "20000",
            ])
            .args(["--passes", "1", "--gather", gather, "-q", "-o"])
            .arg(&out)
            .env("IR_MEMORY_LIMIT", &limit)
            .output()
            .unwrap()
    };
    let r = run("lightcuts");
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success(),
        "the tree render ran under {limit} bytes"
    );
    assert!(
        err.lines().count() == 1 && err.contains("light trees"),
        "{err}"
    );
    let r = run("brute");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

/// `--cut-map` writes a PNG of the render's size and the values beside it, the record states
/// the scale, and the options that cannot go together are one clear line each; `--compare`
/// records the fraction of pixels over the lightcut error.
#[test]
fn a_cut_map_is_written_and_its_scale_recorded() {
    let dir = std::env::temp_dir().join(format!("ir-lightcuts-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let (out, map, brute) = (path("l.exr"), path("map.png"), path("b.exr"));
    let base = [
        "render", "--width", "12", "--height", "8", "--paths", "200", "--passes", "2", "-q",
    ];
    let run = |extra: &[&str]| ir(&[&base[..], extra].concat());
    let o = run(&["--interleave", "1", "-o", &brute]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&[
        "--gather",
        "lightcuts",
        "--lightcut-error",
        "0.05",
        "--cut-map",
        &map,
        "--compare",
        &brute,
        "-o",
        &out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, h) = image_size(&std::fs::read(&map).unwrap());
    assert_eq!((w, h), (12, 8));
    assert!(dir.join("map.exr").is_file());
    let rec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("l.json")).unwrap()).unwrap();
    let m = &rec["lightcuts"]["cut_map"];
    assert_eq!(m["scale"], "log", "{m}");
    assert_eq!(m["min"], 1.0, "{m}");
    let max = m["max"].as_f64().unwrap();
    assert!(max >= 1.0 && max <= rec["lightcuts"]["largest_cut_size"].as_f64().unwrap());
    assert_eq!(m["file"], map.as_str());
    let over = &rec["compare"]["pixels_over_threshold"];
    assert_eq!(over["threshold"], 0.05, "{over}");
    let f = over["fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&f), "{over}");
    let refused: &[(&[&str], &str)] = &[
        (&["--cut-map", &map], "--gather lightcuts or stochastic"),
        (
            &["--gather", "lightcuts", "--cut-map", &path("map.jpg")],
            ".png",
        ),
        (
            &["--gather", "lightcuts", "--cut-map", &map, "--shard", "1/2"],
            "whole render",
        ),
        (
            &["--gather", "stochastic", "--cut-map", &path("l.png")],
            "overwrite",
        ),
        (&["--compare-threshold", "0.1"], "--compare"),
        (
            &["--compare", &brute, "--compare-threshold", "-1"],
            "positive",
        ),
    ];
    let part = path("l.irpart");
    for (extra, want) in refused {
        let dest = if extra.contains(&"--shard") {
            &part
        } else {
            &out
        };
        let o = run(&[&["-o", dest][..], extra].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Width and height from a PNG's IHDR chunk (bytes 16..24, big-endian).
fn image_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}
