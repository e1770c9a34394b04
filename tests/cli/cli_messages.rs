//! `ir` given hostile but plausible input: each error is one `ir: error:` line that names the
//! real cause (the OBJ line, the material, the range a number must lie in, the setting that
//! differs), and files as users write them (a CSV with a byte order mark) are read.

use crate::common::{ir, s, scratch};
use std::path::Path;

/// The one error line of a run that must fail.
fn error_of(args: &[&str]) -> String {
    let out = ir(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
    assert!(lines[0].starts_with("ir: error: "), "{args:?}: {err}");
    lines[0].to_string()
}

const MTL: &str = "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKe 1 1 1\n";
const HEAD: &str = "mtllib box.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";

fn render_obj(dir: &Path, obj: &str) -> String {
    std::fs::write(dir.join("box.mtl"), MTL).unwrap();
    let path = dir.join("box.obj");
    std::fs::write(&path, obj).unwrap();
    let out = dir.join("out.exr");
    error_of(&["render", "--scene", s(&path), "-q", "-o", s(&out)])
}

#[test]
fn obj_errors_name_the_line_the_object_and_the_cause() {
    let dir = scratch("msg-obj");
    let cases = [
        (
            format!("{HEAD}o tallBlock\nv 1e39 0 0\nusemtl lamp\nf 1 2 3\n"),
            "box.obj:6 (object \"tallBlock\"): vertex 4 has a non-finite coordinate x = 1e39",
        ),
        (
            format!("{HEAD}v 0 inf 0\n"),
            "box.obj:5: vertex 4 has a non-finite",
        ),
        (HEAD.to_string(), "the OBJ has no faces"),
        (String::new(), "the OBJ is empty"),
        (
            format!("{HEAD}o lid\nusemtl nosuch\nf 1 2 3\n"),
            "box.obj:6 (object \"lid\"): material 'nosuch' is not in the MTL file(s) box.mtl",
        ),
        (
            format!("{HEAD}g shortBlock\nusemtl lamp\nf 3 2 1\nf 1 2 -4\n"),
            "box.obj:8 (object \"shortBlock\"): face vertex index -4 reaches before the first",
        ),
    ];
    for (obj, want) in cases {
        let e = render_obj(&dir, &obj);
        assert!(e.contains(want), "{obj:?}:\n  got  {e}\n  want {want}");
        assert!(
            !e.contains("camera") && !e.contains("has no material"),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A FIFO as `--scene` is named as not a regular file (and is not opened: that would block).
#[cfg(unix)]
#[test]
fn a_fifo_scene_is_not_a_regular_file() {
    let dir = scratch("msg-fifo");
    let fifo = dir.join("pipe.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("no mkfifo here: skipped");
        return;
    }
    let e = error_of(&[
        "render",
        "--scene",
        s(&fifo),
        "-q",
        "-o",
        s(&dir.join("x.exr")),
    ]);
    assert!(e.contains("not a regular file"), "{e}");
    assert!(!e.contains("does not exist"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A finite number too large for the f32 a flag holds is named with the range, not called
/// infinite.
#[test]
fn numbers_beyond_f32_name_the_range() {
    let e = error_of(&["render", "--exposure", "1e300", "-o", "x.exr"]);
    assert!(e.contains("--exposure"), "{e}");
    assert!(e.contains("greater than 0 and at most 3.4028235e38"), "{e}");
    assert!(!e.contains("finite number"), "{e}");
    let e = error_of(&["render", "--camera-position", "0,1e39,0", "-o", "x.exr"]);
    assert!(e.contains("'1e39' is out of range"), "{e}");
    for flag in ["--absorption", "--fov", "--lightcut-error"] {
        for v in ["1e300", "1e39"] {
            let e = error_of(&["render", flag, v, "-o", "x.exr"]);
            assert!(
                e.contains(&format!("'{v}' for '{flag}")) && e.contains("within ±3.4028235e38"),
                "{e}"
            );
            assert!(!e.contains("inf"), "{e}");
        }
    }
}

/// Numbers past 1e16 or below 1e-4 are shown in exponent form, not as hundreds of digits.
#[test]
fn huge_and_tiny_numbers_in_messages_are_in_exponent_form() {
    let dir = scratch("msg-exponent");
    let o = dir.join("x.exr");
    let small = ["render", "--width", "4", "--height", "4", "-q", "-o", s(&o)];
    for (flag, v, want) in [
        (
            "--target-rmse",
            "1e300",
            "--target-rmse: the target relative RMSE must lie in (0, 1) (got 1e300)",
        ),
        ("--target-rmse", "-1e300", "(got -1e300)"),
        (
            "--cull-threshold",
            "-1e300",
            "--cull-threshold: -1e300 must be a finite non-negative",
        ),
    ] {
        let e = error_of(&[&small[..], &[flag, v]].concat());
        assert!(e.contains(want), "{flag} {v}: {e}");
        assert!(!e.contains("0000000000"), "{flag} {v}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Excel and Windows editors start a CSV with a UTF-8 byte order mark.
#[test]
fn a_csv_with_a_byte_order_mark_is_read() {
    let dir = scratch("msg-bom");
    let csv = dir.join("bom.csv");
    std::fs::write(&csv, b"\xef\xbb\xbfx,y\r\n0.25,0.5\r\n0.75,0.25\r\n").unwrap();
    let out = ir(&["discrepancy", "-m", "star", s(&csv)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let d: f64 = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(d > 0.0 && d < 1.0, "{d}");
    std::fs::remove_dir_all(&dir).ok();
}

const SMALL: [&str; 9] = [
    "--width", "4", "--height", "4", "--vpls", "8", "--passes", "1", "-q",
];

/// One flipped byte of a partial render's pixels is found by its checksum.
#[test]
fn a_corrupt_partial_render_is_refused() {
    let dir = scratch("msg-part");
    let part = dir.join("p.irpart");
    let r = ir(&[
        &["render"][..],
        &SMALL,
        &["--vpl-range", "0..2", "-o", s(&part)],
    ]
    .concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let merged = dir.join("m.exr");
    let merge = ["merge", s(&part), "--allow-incomplete", "-o", s(&merged)];
    let ok = ir(&merge);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    std::fs::remove_file(&merged).unwrap();
    let mut bytes = std::fs::read(&part).unwrap();
    let at = bytes.len() - 100;
    bytes[at] ^= 0x10;
    std::fs::write(&part, &bytes).unwrap();
    let e = error_of(&merge);
    assert!(e.contains("p.irpart") && e.contains("corrupt"), "{e}");
    assert!(!merged.exists(), "a corrupt part was merged");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--compare` needs linear radiance: the tone-mapped PNG beside a render is refused, and
/// its EXR is accepted.
#[test]
fn compare_refuses_a_tone_mapped_png() {
    let dir = scratch("msg-compare");
    let reference = dir.join("ref.exr");
    let r = ir(&[&["render"][..], &SMALL, &["-o", s(&reference)]].concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let out = dir.join("x.exr");
    let png = dir.join("ref.png");
    let e = error_of(
        &[
            &["render"][..],
            &SMALL,
            &["--compare", s(&png), "-o", s(&out)],
        ]
        .concat(),
    );
    assert!(
        e.contains("ref.png") && e.contains("8-bit tone-mapped display values"),
        "{e}"
    );
    assert!(e.contains(".exr"), "{e}");
    let ok = ir(&[
        &["render"][..],
        &SMALL,
        &["--compare", s(&reference), "-o", s(&out)],
    ]
    .concat());
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A scene file's finite number past the largest `f32` is named with the range, in the
/// camera, the materials and the render table alike; a number of the wrong type is shown in
/// exponent form, not as 301 digits.
#[test]
fn scene_file_numbers_beyond_f32_name_the_range() {
    let dir = scratch("msg-scene-numbers");
    std::fs::write(dir.join("box.mtl"), MTL).unwrap();
    std::fs::write(
        dir.join("box.obj"),
        format!("{HEAD}usemtl lamp\nf 1 2 3\nusemtl white\nf 3 2 1\n"),
    )
    .unwrap();
    let camera = "[camera]\nposition = [0.2, 0.2, -2]\nlook_at = [0.2, 0.2, 0]\n";
    let cases = [
        format!("{camera}fov_deg = 1e300\n"),
        format!("{camera}fov_deg = 40\nup = [0, -1e39, 0]\n"),
        format!("{camera}fov_deg = 40\n[materials.lamp]\nemission = [1e300, 1, 1]\n"),
        format!("{camera}fov_deg = 40\n[render]\nabsorption = 1e300\n"),
    ];
    let out = dir.join("out.exr");
    for (i, case) in cases.iter().enumerate() {
        let toml = dir.join(format!("s{i}.toml"));
        std::fs::write(&toml, format!("mesh = \"box.obj\"\n{case}")).unwrap();
        let e = error_of(&["render", "--scene", s(&toml), "-q", "-o", s(&out)]);
        assert!(
            e.contains("is out of range: it must lie within ±3.4028235e38 (the largest f32)")
                && !e.contains("inf"),
            "{case}: {e}"
        );
    }
    // An MTL colour past the largest f32, named with its line.
    std::fs::write(dir.join("big.mtl"), "newmtl lamp\nKe 1 1e39 1\n").unwrap();
    let obj = dir.join("big.obj");
    std::fs::write(
        &obj,
        "mtllib big.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n",
    )
    .unwrap();
    let e = error_of(&["render", "--scene", s(&obj), "-q", "-o", s(&out)]);
    assert!(
        e.contains("line 2: Ke 1e39 is out of range: it must lie within ±3.4028235e38"),
        "{e}"
    );
    let toml = dir.join("width.toml");
    let render = "[render]\nwidth = 1e300\n";
    std::fs::write(
        &toml,
        format!("mesh = \"box.obj\"\n{camera}fov_deg = 40\n{render}"),
    )
    .unwrap();
    let e = error_of(&["render", "--scene", s(&toml), "-q", "-o", s(&out)]);
    assert!(e.contains("floating point `1e300`, expected u32"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
