//! `ir render` and `ir reference` on inputs at the edges of what they take: emission far past
//! any light, scenes that reflect nothing, a single pass, clamp bounds beyond `f32`, camera
//! vectors that are zero or overflow, and an error target that is not met. Each is one clear
//! error line before any work, or a finite image.

use crate::common::{ir, names, s, scratch};
use radiosity::output::read_image;
use std::path::Path;

/// The one `ir: error:` line of a run that must fail (and leave nothing behind in `dir`).
fn one_error(args: &[&str], dir: &Path) -> String {
    let before = names(dir);
    let out = ir(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeded: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
    assert!(lines[0].starts_with("ir: error: "), "{args:?}: {err}");
    assert_eq!(names(dir), before, "{args:?} left files");
    lines[0].to_string()
}

/// The standard error of a run that must succeed.
fn ok(args: &[&str]) -> String {
    let out = ir(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {err}");
    err
}

/// A floor and a light quad above it facing down, seen from below the light, with the MTL
/// colours `floor_kd` and `light_ke`; returns the scene file.
fn lamp_scene(dir: &Path, floor_kd: &str, light_ke: &str) -> std::path::PathBuf {
    std::fs::write(
        dir.join("lamp.mtl"),
        format!("newmtl floor\nKd {floor_kd}\nnewmtl lamp\nKd 0 0 0\nKe {light_ke}\n"),
    )
    .unwrap();
    std::fs::write(
        dir.join("lamp.obj"),
        "mtllib lamp.mtl\nusemtl floor\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 4 3 2\n\
         usemtl lamp\nv -0.3 1 -0.3\nv 0.3 1 -0.3\nv 0.3 1 0.3\nv -0.3 1 0.3\nf 5 6 7 8\n",
    )
    .unwrap();
    let toml = dir.join("lamp.toml");
    std::fs::write(
        &toml,
        "mesh = \"lamp.obj\"\n[camera]\nposition = [0.0, 0.3, -1.5]\nlook_at = [0.0, 0.6, 0.0]\n\
         fov_deg = 60\n",
    )
    .unwrap();
    toml
}

/// `ir render` small and quiet (the last element, `-q`).
const SMALL: [&str; 10] = [
    "render", "--width", "8", "--height", "8", "--paths", "64", "--passes", "2", "-q",
];

/// A scene whose surfaces reflect nothing (or that is only a light) renders its direct light,
/// with a note; `--bounces 0` does too, and an absorption out of range has its own message.
#[test]
fn black_scenes_render_their_direct_light() {
    let dir = scratch("inputs-black");
    let scene = lamp_scene(&dir, "0 0 0", "5 5 5");
    let o = dir.join("black.exr");
    let mut args = vec!["render", "--scene", s(&scene), "-o", s(&o)];
    args.extend(&SMALL[1..9]);
    let err = ok(&args);
    assert!(
        err.contains("ir: the scene reflects no light (mean reflectance 0)"),
        "{err}"
    );
    let image = read_image(&o).unwrap();
    assert!(image.is_finite());
    let lit = image
        .pixels
        .iter()
        .filter(|p| p.min_element() > 0.0)
        .count();
    assert!(lit > 0, "the light is in view");
    // Direct light only: the black floor shows nothing, the luminaire its radiance (pixels
    // on its edge the covered share of it).
    let brightest = image
        .pixels
        .iter()
        .map(|p| p.max_element())
        .fold(0.0, f32::max);
    assert!((brightest - 5.0).abs() < 1e-3, "{brightest}");
    let quiet = ok(&[&args[..], &["-q", "--bounces", "0"]].concat());
    assert!(quiet.is_empty(), "{quiet}");
    // A file holding only the luminaire.
    let only = dir.join("only.obj");
    std::fs::write(
        &only,
        "mtllib lamp.mtl\nusemtl lamp\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    ok(&[
        "render",
        "--scene",
        s(&only),
        "-o",
        s(&dir.join("only.exr")),
        "--width",
        "8",
        "--height",
        "8",
        "-q",
    ]);
    for bad in ["2", "1", "nan"] {
        let e = one_error(&[&args[..], &["--absorption", bad]].concat(), &dir);
        assert!(
            e.contains("--absorption: ρ̄ = ") && e.contains("is out of range"),
            "{bad}: {e}"
        );
        assert!(
            !e.contains("black scene") && !e.contains("--bounces 0"),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// With one pass the default pattern samples the whole pixel: a 1×1 Cornell box is lit, and
/// the top row of an 8×8 one is lit whatever the seed (the pattern's one point sat on the
/// pixels' top edge).
#[test]
fn a_single_pass_samples_inside_the_pixel() {
    let dir = scratch("inputs-one-pass");
    let one = dir.join("one.exr");
    let err = ok(&[
        "render",
        "--width",
        "1",
        "--height",
        "1",
        "--passes",
        "1",
        "--paths",
        "64",
        "-q",
        "-o",
        s(&one),
    ]);
    assert!(!err.contains("black"), "{err}");
    assert!(read_image(&one).unwrap().pixels[0].min_element() > 0.0);
    for seed in ["0", "1", "2"] {
        let o = dir.join(format!("eight-{seed}.exr"));
        ok(&[
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--passes",
            "1",
            "--paths",
            "64",
            "--seed",
            seed,
            "-q",
            "-o",
            s(&o),
        ]);
        let image = read_image(&o).unwrap();
        let top_lit = (0..8)
            .filter(|&x| image.get(x, 0).max_element() > 0.0)
            .count();
        assert!(top_lit >= 4, "seed {seed}: {top_lit} of the top row lit");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A bound beyond the largest `f32` is no clamp, as `inf` and `none` are; one that rounds to
/// zero is refused with its own reason.
#[test]
fn clamp_bounds_beyond_f32_are_no_clamp() {
    let dir = scratch("inputs-clamp");
    let mut images = Vec::new();
    for bound in ["none", "inf", "1e300", "1e39"] {
        let o = dir.join(format!("c-{bound}.exr"));
        ok(&[&SMALL[..], &["--clamp", bound, "-o", s(&o)]].concat());
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(o.with_extension("json")).unwrap()).unwrap();
        assert!(record["settings"]["clamp"].is_null(), "{bound}: {record}");
        images.push(std::fs::read(&o).unwrap());
    }
    assert!(images.windows(2).all(|w| w[0] == w[1]));
    let x = dir.join("x.exr");
    let e = one_error(
        &[&SMALL[..], &["--clamp", "1e-50", "-o", s(&x)]].concat(),
        &dir,
    );
    assert!(
        e.contains("--clamp '1e-50': 1e-50 is below the smallest positive f32"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn camera_flags_name_a_zero_up_vector_and_an_overflowing_direction() {
    let dir = scratch("inputs-camera");
    let o = dir.join("c.exr");
    let e = one_error(
        &[&SMALL[..], &["--up", "0,0,0", "-o", s(&o)]].concat(),
        &dir,
    );
    assert!(e.contains("the up vector is the zero vector"), "{e}");
    let far = [
        "--camera-position",
        "-3e38,0,0",
        "--look-at",
        "3e38,0,0",
        "-o",
        s(&o),
    ];
    let e = one_error(&[&SMALL[..], &far].concat(), &dir);
    assert!(e.contains("overflows f32"), "{e}");
    // An up vector whose length overflows f32 still gives the camera its orientation.
    ok(&[&SMALL[..], &["--up", "0,3e38,0", "-o", s(&o)]].concat());
    std::fs::remove_dir_all(&dir).ok();
}

/// An error target that is not met within the batches fails the command after the images
/// are written (as an exhausted budget fails `ir integrate` after its result), quiet or not.
#[test]
fn an_unmet_error_target_warns_with_and_without_quiet() {
    let dir = scratch("inputs-target");
    for quiet in [true, false] {
        let o = dir.join(format!("t-{quiet}.exr"));
        let mut args = vec![
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--paths",
            "16",
            "--passes",
            "2",
            "--target-rmse",
            "1e-9",
            "--max-batches",
            "2",
            "-o",
            s(&o),
        ];
        if quiet {
            args.push("-q");
        }
        let out = ir(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "quiet {quiet}: {err}");
        let unmet = err
            .lines()
            .filter(|l| {
                l.starts_with(
                    "ir: error: the target relative RMSE 1e-9 was not met after 2 batches",
                ) && l.ends_with("their record says met: false (raise --max-batches or --paths)")
            })
            .count();
        assert_eq!(unmet, 1, "quiet {quiet}: {err}");
        assert!(!err.contains("warning: the target"), "quiet {quiet}: {err}");
        assert!(read_image(&o).unwrap().is_finite());
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(o.with_extension("json")).unwrap()).unwrap();
        assert_eq!(record["target"]["met"], false);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// An emission past what the `f32` transport carries is refused by `render` and `reference`
/// alike, naming the material and the value, before any work; one just inside renders finite.
#[test]
fn a_huge_finite_emission_is_refused_before_any_work() {
    let dir = scratch("inputs-huge-emission");
    let scene = lamp_scene(&dir, "0.5 0.5 0.5", "3e38 3e38 3e38");
    let o = dir.join("huge.exr");
    for command in ["render", "reference"] {
        let started = std::time::Instant::now();
        let e = one_error(
            &[
                command,
                "--scene",
                s(&scene),
                "--width",
                "8",
                "--height",
                "8",
                "-q",
                "-o",
                s(&o),
            ],
            &dir,
        );
        assert!(
            e.contains("material 'lamp': emission [3e38, 3e38, 3e38] exceeds 1.1258999e15"),
            "{command}: {e}"
        );
        assert!(started.elapsed().as_secs() < 5, "{command}: refused late");
    }
    let scene = lamp_scene(&dir, "0.5 0.5 0.5", "1e14 1e14 1e14");
    ok(&[
        &SMALL[..],
        &["--scene", s(&scene), "--clamp", "none", "-o", s(&o)],
    ]
    .concat());
    ok(&[
        "reference",
        "--scene",
        s(&scene),
        "--width",
        "8",
        "--height",
        "8",
        "--spp",
        "4",
        "-q",
        "-o",
        s(&dir.join("ref.exr")),
    ]);
    for image in [o, dir.join("ref.exr")] {
        let im = read_image(&image).unwrap();
        assert!(im.is_finite(), "{}", image.display());
        assert!(
            im.pixels.iter().any(|p| p.max_element() > 1e12),
            "{}",
            image.display()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
