//! `ir render`, `ir reference` and `ir merge` end to end on tiny images, and their bad input.

use crate::common::{ir, s, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn render_writes_exr_png_and_a_json_record() {
    let dir = scratch("ok");
    let out = dir.join("box.exr");
    let r = ir(&[
        "render",
        "--width",
        "24",
        "--height",
        "24",
        "--vpls",
        "64",
        "--quiet",
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out.exists() && dir.join("box.png").exists() && dir.join("box.json").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("box.json")).unwrap()).unwrap();
    // The record names the VPL count and the seed.
    let text = json.to_string();
    assert!(text.contains("seed") && text.contains("vpl"), "{text}");
    // No temporary files are left beside the outputs.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn partial_renders_merge_into_the_full_render() {
    let dir = scratch("merge");
    let full = dir.join("full.exr");
    let common = ["--width", "16", "--height", "16", "--vpls", "80", "--quiet"];
    let r = ir(&[&["render"][..], &common, &["-o", s(&full)]].concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("full.json")).unwrap()).unwrap();
    let n = record["vpl_count"]
        .as_u64()
        .expect("vpl_count in the record");
    let (a, b, m) = (
        dir.join("a.irpart"),
        dir.join("b.irpart"),
        dir.join("m.exr"),
    );
    let (r1, r2) = (format!("0..{}", n / 3), format!("{}..{n}", n / 3));
    for (range, out) in [(&r1, &a), (&r2, &b)] {
        let r = ir(&[
            &["render"][..],
            &common,
            &["--vpl-range", range, "-o", s(out)],
        ]
        .concat());
        assert!(
            r.status.success(),
            "{range}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    let r = ir(&["merge", s(&b), s(&a), "-o", s(&m)]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // The merge of the parts is the full render (sums are exact per VPL range and merged in
    // f64; the EXR stores f32, so compare to f32 precision).
    let (x, y) = (
        radiosity::output::read_image(&full).unwrap(),
        radiosity::output::read_image(&m).unwrap(),
    );
    let err = radiosity::reference::metrics::relative_rmse(&y, &x, None).unwrap();
    assert!(err < 1e-6, "merged differs from full: {err}");
    // Overlapping parts are refused.
    let r = ir(&["merge", s(&a), s(&a), "-o", s(&dir.join("bad.exr"))]);
    assert!(!r.status.success());
    // A second part rendered with another seed, clamp, interleave or sub-pixel pattern is
    // refused with one line naming the other settings, and writes nothing.
    for other in [
        ["--seed", "9"],
        ["--clamp", "5"],
        ["--interleave", "1"],
        ["--aa", "stratified"],
    ] {
        // (Another seed is another walk, with its own VPL count: a short range stays inside it.)
        let c = dir.join("c.irpart");
        let r3 = format!("{}..{}", n / 3, n / 3 + 1);
        let r = ir(&[
            &["render"][..],
            &common,
            &other,
            &["--vpl-range", &r3, "-o", s(&c)],
        ]
        .concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let bad = dir.join("bad.exr");
        let r = ir(&["merge", s(&a), s(&c), "-o", s(&bad)]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{other:?}: merged");
        assert!(
            err.contains("rendered with other settings"),
            "{other:?}: {err}"
        );
        // The differing field is named with both values, not the whole settings record.
        let field = other[0].trim_start_matches("--");
        assert!(err.contains(&format!("{field} ")), "{other:?}: {err}");
        assert!(err.len() < 300, "{other:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{other:?}: {err}");
        assert!(!bad.exists(), "{other:?}: wrote an image");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `ir merge` of exact parts also for the other sub-pixel patterns and without interleaving.
#[test]
fn partial_renders_merge_exactly_for_other_patterns_and_no_interleaving() {
    let dir = scratch("merge-variants");
    for extra in [
        ["--aa", "none"],
        ["--aa", "stratified"],
        ["--interleave", "1"],
    ] {
        let common = [
            &["--width", "12", "--height", "12", "--vpls", "60", "--quiet"][..],
            &extra,
        ]
        .concat();
        let full = dir.join("full.exr");
        let r = ir(&[&["render"][..], &common, &["-o", s(&full)]].concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let record: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("full.json")).unwrap()).unwrap();
        let n = record["vpl_count"].as_u64().unwrap();
        let (a, b, m) = (
            dir.join("a.irpart"),
            dir.join("b.irpart"),
            dir.join("m.exr"),
        );
        for (range, out) in [
            (format!("0..{}", n / 2), &a),
            (format!("{}..{n}", n / 2), &b),
        ] {
            let r = ir(&[
                &["render"][..],
                &common,
                &["--vpl-range", &range, "-o", s(out)],
            ]
            .concat());
            assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        }
        let r = ir(&["merge", s(&a), s(&b), "-o", s(&m)]);
        assert!(
            r.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let (x, y) = (
            radiosity::output::read_image(&full).unwrap(),
            radiosity::output::read_image(&m).unwrap(),
        );
        let err = radiosity::reference::metrics::relative_rmse(&y, &x, None).unwrap();
        assert!(err < 1e-6, "{extra:?}: merged differs from full: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_render_input_is_one_clear_line() {
    let dir = scratch("bad");
    let o = dir.join("x.exr");
    let missing = dir.join("missing.toml");
    let part = dir.join("p.irpart");
    let cases: Vec<Vec<&str>> = vec![
        vec!["render", "--width", "0", "-o", s(&o)],
        vec![
            "render",
            "--width",
            "1000000",
            "--height",
            "1000000",
            "-o",
            s(&o),
        ],
        vec!["render", "--sequence", "sobolev", "-o", s(&o)],
        vec!["render", "--scene", s(&missing), "-o", s(&o)],
        vec!["render", "--vpls", "0", "-o", s(&o)],
        vec!["render", "--vpl-range", "9..3", "-o", s(&part)],
        vec!["render", "-o", "/nonexistent-dir/x.exr"],
        vec!["render", "-o", "/tmp"],
        vec!["reference", "--spp", "0", "-o", s(&o)],
        vec!["merge", s(&missing), "-o", s(&o)],
    ];
    for args in &cases {
        let r = ir(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} should fail");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            err.trim_end()
                .lines()
                .filter(|l| l.starts_with("ir: error"))
                .count(),
            1,
            "{args:?}: {err}"
        );
    }
    assert!(!o.exists(), "a failed command left an output file");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn glossy_and_mirror_variants_render_and_cull_reports() {
    let dir = scratch("variants");
    for scene in ["cornell-glossy", "cornell-mirror", "two-rooms"] {
        let out = dir.join(format!("{scene}.exr"));
        let r = ir(&[
            "render",
            "--scene",
            scene,
            "--width",
            "12",
            "--height",
            "12",
            "--vpls",
            "32",
            "--passes",
            "4",
            "--cull",
            "--cull-threshold",
            "0.1",
            "--quiet",
            "-o",
            s(&out),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
                .unwrap();
        assert_eq!(json["settings"]["scene"], scene);
        assert!(json["cull"]["input_vpls"].as_u64().unwrap() > 0, "{json}");
    }
    // An unknown variant and a bad threshold are one clear error each.
    let r = ir(&[
        "render",
        "--scene",
        "cornell-chrome",
        "--quiet",
        "-o",
        s(&dir.join("x.exr")),
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("not a built-in scene") && err.contains("two-rooms"),
        "{err}"
    );
    let r = ir(&[
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "--vpls",
        "8",
        "--cull-threshold",
        "-1",
        "--quiet",
        "-o",
        s(&dir.join("y.exr")),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("cull-threshold"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Starts `ir args…` with the output code's test hook (`IR_TEST_PAUSE_AFTER_TMP`): the first
/// output's temporary file is created, its path announced in a marker file, and the process
/// pauses. Then the test checks that the temporary file exists, sends SIGINT (what Ctrl-C
/// sends), and returns the exit status, stderr and the temporary file's path. No timer decides
/// when the signal comes: it always lands while a temporary file is in flight, after the
/// handler is installed.
fn interrupt(args: &[&str], name: &str) -> (Option<i32>, String, PathBuf) {
    let hook = scratch(&format!("hook-{name}"));
    let marker = hook.join("tmp-path");
    let child = Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .env("IR_TEST_PAUSE_AFTER_TMP", &marker)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start ir");
    let waited = std::time::Instant::now();
    while !marker.exists() {
        assert!(
            waited.elapsed() < std::time::Duration::from_secs(300),
            "the hook never announced a temporary file"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let tmp = PathBuf::from(std::fs::read_to_string(&marker).unwrap());
    assert!(
        tmp.is_file(),
        "the temporary file {} does not exist",
        tmp.display()
    );
    assert!(tmp.file_name().unwrap().to_string_lossy().contains(".tmp"));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    std::fs::remove_dir_all(&hook).ok();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        tmp,
    )
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Ctrl-C while an output is being written: exit status 130, one line, the temporary file
/// that existed is gone and nothing is in the output directory (no partial file, no
/// temporary file). An interrupted `--vpl-range` part is rendered again and the parts still
/// merge into the full render.
#[test]
fn an_interrupted_render_leaves_nothing_and_parts_still_merge() {
    let dir = scratch("interrupt");
    let small = [
        "--width", "32", "--height", "32", "--vpls", "256", "--quiet",
    ];
    let (code, err, tmp) = interrupt(
        &[&["render"][..], &small, &["-o", s(&dir.join("big.exr"))]].concat(),
        "render",
    );
    assert_eq!(code, Some(130), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(tmp.parent(), Some(dir.as_path()));
    assert!(!tmp.exists(), "the temporary file survived the interrupt");
    assert_eq!(entries(&dir), Vec::<String>::new());

    // Parts: the first completes, the second is interrupted, rendered again, and merged.
    let common = [
        "--width", "96", "--height", "96", "--vpls", "4096", "--quiet",
    ];
    let full = dir.join("full.exr");
    let r = ir(&[&["render"][..], &common, &["-o", s(&full)]].concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("full.json")).unwrap()).unwrap();
    let n = record["vpl_count"].as_u64().unwrap();
    let (r1, r2) = (format!("0..{}", n / 2), format!("{}..{n}", n / 2));
    let (a, b) = (dir.join("a.irpart"), dir.join("b.irpart"));
    fn part<'a>(common: &[&'a str], range: &'a str, out: &'a Path) -> Vec<&'a str> {
        [
            &["render"][..],
            common,
            &["--vpl-range", range, "-o", s(out)],
        ]
        .concat()
    }
    let r = ir(&part(&common, &r1, &a));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let before = entries(&dir);
    let (code, err, tmp) = interrupt(&part(&common, &r2, &b), "part");
    assert_eq!(code, Some(130), "{err}");
    assert!(!tmp.exists(), "the temporary file survived the interrupt");
    assert_eq!(entries(&dir), before, "the interrupted part left files");
    let m = dir.join("m.exr");
    let r = ir(&["merge", s(&a), "-o", s(&m)]);
    assert!(
        !r.status.success(),
        "a lone part must not merge without --allow-incomplete"
    );
    let r = ir(&part(&common, &r2, &b));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = ir(&["merge", s(&a), s(&b), "-o", s(&m)]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (x, y) = (
        radiosity::output::read_image(&full).unwrap(),
        radiosity::output::read_image(&m).unwrap(),
    );
    assert!(radiosity::reference::metrics::relative_rmse(&y, &x, None).unwrap() < 1e-6);
    std::fs::remove_dir_all(&dir).ok();
}

/// The camera flags replace the scene's camera (the record states the camera used), bad
/// values are one clear line, and a camera that sees nothing lit gets a warning.
#[test]
fn camera_flags_override_the_scene_camera_and_a_black_image_warns() {
    let dir = scratch("camera");
    let out = dir.join("c.exr");
    let base = [
        "render", "--width", "8", "--height", "8", "--paths", "16", "--passes", "2", "-q",
    ];
    let record = |extra: &[&str]| {
        let r = ir(&[&base[..], extra, &["-o", s(&out)]].concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
                .unwrap();
        (
            json["settings"]["camera"].clone(),
            String::from_utf8_lossy(&r.stderr).into_owned(),
        )
    };
    let (scene_cam, err) = record(&[]);
    assert!(!err.contains("black"), "{err}");
    let (cam, _) = record(&["--camera-position", "-100,300,-500", "--fov", "50"]);
    assert_eq!(cam["position"], serde_json::json!([-100.0, 300.0, -500.0]));
    assert_eq!(cam["fov_y_deg"], 50.0);
    assert_eq!(
        cam["direction"], scene_cam["direction"],
        "the direction stays the scene's"
    );
    let (cam, _) = record(&["--look-at", "278,273,279.6", "--up", "0,1,0"]);
    let d: Vec<f64> = cam["direction"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let p: Vec<f64> = scene_cam["position"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let to = [278.0 - p[0], 273.0 - p[1], 279.6 - p[2]];
    let n = (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt();
    for k in 0..3 {
        assert!((d[k] - to[k] / n).abs() < 1e-5, "{d:?} against {to:?}");
    }
    // Looking out of the open box: nothing lit is seen.
    let (_, err) = record(&["--look-at", "278,273,-5000"]);
    assert!(err.contains("warning: the image is black"), "{err}");
    for (flag, value, says) in [
        ("--camera-position", "1,2", "three numbers"),
        ("--look-at", "1,NaN,3", "finite"),
        ("--fov", "0", "field of view"),
        ("--fov", "180", "field of view"),
        ("--up", "0,0,1", "camera"),
    ] {
        let r = ir(&[&base[..], &[flag, value, "-o", s(&out)]].concat());
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{flag} {value} was accepted");
        assert_eq!(err.lines().count(), 1, "{flag} {value}: {err}");
        assert!(err.contains(says), "{flag} {value}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A bare OBJ gets the automatic camera: a box that opens towards +z (as the common Cornell box
/// OBJs do) is seen through its opening, along −z, and renders without the black-image warning;
/// its MTL's glass and exporter-style `illum 4` are reported in one warning.
#[test]
fn a_bare_obj_box_opening_towards_plus_z_is_seen_through_its_opening() {
    let dir = scratch("autocam");
    std::fs::write(
        dir.join("box.mtl"),
        "newmtl white\nKd 0.7 0.7 0.7\nillum 4\nNi 1\nnewmtl lamp\nKd 0 0 0\nKe 10 10 10\n\
         newmtl glass\nKd 0 0 0\nillum 7\nNi 2.5\n",
    )
    .unwrap();
    // Floor, ceiling, back (z = 0), left and right walls of a unit box; no wall at z = 1.
    let obj = "mtllib box.mtl\nusemtl white\n\
        v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4\n\
        v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nf 5 6 7 8\n\
        f 1 2 6 5\nf 1 4 8 5\nf 2 3 7 6\n\
        usemtl lamp\nv 0.4 0.99 0.4\nv 0.6 0.99 0.4\nv 0.6 0.99 0.6\nv 0.4 0.99 0.6\nf 9 10 11 12\n";
    std::fs::write(dir.join("box.obj"), obj).unwrap();
    let out = dir.join("b.exr");
    let r = ir(&[
        "render",
        "--scene",
        s(&dir.join("box.obj")),
        "--width",
        "8",
        "--height",
        "8",
        "--paths",
        "16",
        "--passes",
        "2",
        "-q",
        "-o",
        s(&out),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(!err.contains("black"), "{err}");
    // How the materials were read, in one warning: the glass and the opaque `illum 4`.
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("1 glass material(s) (glass)")
            && err.contains("1 material(s) with a transparency illum"),
        "{err}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    let dz = json["settings"]["camera"]["direction"][2].as_f64().unwrap();
    assert!(
        dz < -0.99,
        "the camera looks along {}",
        json["settings"]["camera"]["direction"]
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A 16² render of the two rooms with 64 paths and `extra` flags: its record, or its stderr
/// (asserting that the failure is short and no panic) if `ok` is false.
fn two_rooms_vpl_sampling(name: &str, extra: &[&str], ok: bool) -> serde_json::Value {
    let dir = scratch(name);
    let out = dir.join("v.exr");
    let mut args = vec![
        "render",
        "--scene",
        "two-rooms",
        "--width",
        "16",
        "--height",
        "16",
        "--passes",
        "4",
        "--paths",
        "64",
        "-q",
        "-o",
        s(&out),
    ];
    args.extend(extra.iter().copied());
    let r = ir(&args);
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    if !ok {
        assert!(!r.status.success(), "{extra:?} was accepted");
        assert!(!err.contains("panicked"), "{extra:?}: {err}");
        assert!(err.trim().lines().count() <= 2, "{extra:?}: {err}");
        return serde_json::Value::String(err);
    }
    assert!(r.status.success(), "{err}");
    let rec = serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
        .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    rec
}

#[test]
fn metropolis_vpl_sampling_records_its_chain_and_refuses_bad_parameters() {
    let rec = two_rooms_vpl_sampling(
        "metropolis",
        &["--vpl-sampling", "metropolis", "--camera-grid", "8"],
        true,
    );
    let v = &rec["vpl_sampling"];
    assert_eq!(v["method"], "metropolis", "{v}");
    assert_eq!(v["chain_length"], 64, "{v}");
    assert_eq!(v["camera_grid"], 8, "{v}");
    assert_eq!(rec["vpl_count"], v["vpls"], "{v}");
    let acc = v["acceptance_rate"].as_f64().unwrap();
    assert!(acc > 0.0 && acc <= 1.0, "{v}");
    assert!(v["normalisation"].as_f64().unwrap() > 0.0, "{v}");
    for bad in [
        &["--vpl-sampling", "metropolis", "--chain-length", "0"][..],
        &["--vpl-sampling", "metropolis", "--large-step", "0"],
        &["--vpl-sampling", "metropolis", "--large-step", "1.5"],
        &["--vpl-sampling", "metropolis", "--mutation-size", "0"],
        &["--vpl-sampling", "metropolis", "--mutation-size", "nan"],
        &["--chain-length", "64"],
        &["--vpl-sampling", "bidirectional", "--large-step", "0.5"],
    ] {
        two_rooms_vpl_sampling("metropolis-bad", bad, false);
    }
}

#[test]
fn bidirectional_vpl_sampling_records_its_selection_and_refuses_bad_parameters() {
    let rec = two_rooms_vpl_sampling(
        "bidirectional",
        &["--vpl-sampling", "bidirectional", "--candidates", "4"],
        true,
    );
    let v = &rec["vpl_sampling"];
    assert_eq!(v["method"], "bidirectional");
    assert_eq!(v["candidates_per_vpl"], 4);
    let (candidates, draws) = (
        v["candidates"].as_u64().unwrap(),
        v["draws"].as_u64().unwrap(),
    );
    assert_eq!(draws, candidates / 4, "{v}");
    assert_eq!(rec["vpl_count"], v["kept"], "{v}");
    // The defaults `--help` states: 16 candidates per VPL on an 8 × 8 grid, a uniform share of
    // 0.2 (Metropolis keeps its own 16 × 16 grid).
    let rec = two_rooms_vpl_sampling(
        "bidirectional-defaults",
        &["--vpl-sampling", "bidirectional"],
        true,
    );
    let v = &rec["vpl_sampling"];
    assert_eq!(v["candidates_per_vpl"], 16, "{v}");
    assert_eq!(v["camera_grid"], 8, "{v}");
    assert_eq!(v["uniform_share"], 0.2, "{v}");
    let (candidates, draws) = (
        v["candidates"].as_u64().unwrap(),
        v["draws"].as_u64().unwrap(),
    );
    assert_eq!(draws, candidates / 16, "{v}");
    let rec = two_rooms_vpl_sampling(
        "metropolis-defaults",
        &["--vpl-sampling", "metropolis"],
        true,
    );
    assert_eq!(rec["vpl_sampling"]["camera_grid"], 16, "{rec}");
    for bad in [
        &["--vpl-sampling", "bidirectional", "--candidates", "0"][..],
        &["--vpl-sampling", "bidirectional", "--uniform-share", "0"],
        &["--vpl-sampling", "bidirectional", "--camera-grid", "1000"],
        &["--candidates", "4"],
        &["--vpl-sampling", "metropolis", "--candidates", "4"],
    ] {
        two_rooms_vpl_sampling("bidirectional-bad", bad, false);
    }
}
