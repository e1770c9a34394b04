//! A command's output files are committed together: when one of them fails (the output
//! code's test hook fails it as a full disk would), none of the new files is left and every
//! old one is as it was, with no temporary file behind.

use crate::common::{names, s, scratch};
use std::path::Path;
use std::process::{Command, Output};

fn ir_failing(args: &[&str], fail: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ir"));
    c.args(args);
    if let Some(name) = fail {
        c.env("IR_TEST_FAIL_OUTPUT", name);
    }
    c.output().expect("run ir")
}

fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect()
}

/// Runs `args` with each of `files` failed in turn: one error line naming it, and `dir`
/// exactly as before; then without a failure, which must change every file.
fn all_or_nothing(dir: &Path, args: &[&str], files: &[&str]) {
    let before = contents(dir);
    for f in files {
        let o = ir_failing(args, Some(f));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "failing {f} succeeded: {e}");
        assert!(
            e.lines()
                .any(|l| l.starts_with("ir: error: ") && l.contains(&format!("{f}'"))),
            "{f}: {e}"
        );
        assert_eq!(contents(dir), before, "failing {f} changed the set");
    }
    let o = ir_failing(args, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let after = contents(dir);
    assert_eq!(
        names(dir),
        before.iter().map(|b| b.0.clone()).collect::<Vec<_>>()
    );
    for ((name, old), (_, new)) in before.iter().zip(&after) {
        assert_ne!(old, new, "{name} was not rewritten");
    }
}

#[test]
fn a_reference_is_four_new_files_or_four_old_ones() {
    let dir = scratch("sets-reference");
    let out = dir.join("r.exr");
    let args = |seed: &'static str| {
        vec![
            "reference".to_string(),
            "--width".into(),
            "8".into(),
            "--height".into(),
            "8".into(),
            "--spp".into(),
            "4".into(),
            "--seed".into(),
            seed.into(),
            "-q".into(),
            "-o".into(),
            s(&out).into(),
        ]
    };
    let first = args("1");
    let first: Vec<&str> = first.iter().map(String::as_str).collect();
    let o = ir_failing(&first, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&dir), ["r.exr", "r.json", "r.png", "r.var.exr"]);
    let second = args("2");
    let second: Vec<&str> = second.iter().map(String::as_str).collect();
    all_or_nothing(&dir, &second, &["r.exr", "r.png", "r.json", "r.var.exr"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_converge_study_is_committed_whole() {
    let dir = scratch("sets-converge");
    let run = |reps: &str, fail: Option<&str>| {
        ir_failing(
            &[
                "converge",
                "--quick",
                "--study",
                "pixels",
                "--reps",
                reps,
                "-o",
                s(&dir),
            ],
            fail,
        )
    };
    let o = run("4", None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = names(&dir);
    assert!(files.contains(&"pixels.csv".to_string()) && files.contains(&"pixels.svg".to_string()));
    // Another --reps changes every file of the study.
    let second = [
        "converge",
        "--quick",
        "--study",
        "pixels",
        "--reps",
        "8",
        "-o",
        s(&dir),
    ];
    let listed: Vec<&str> = files.iter().map(String::as_str).collect();
    all_or_nothing(&dir, &second, &listed);
    std::fs::remove_dir_all(&dir).ok();
}

/// A render's EXR, PNG and JSON, its cut map (PNG and values EXR) and its VPL file are one
/// set: a failure in any of them leaves all six as they were.
#[test]
fn a_render_with_its_cut_map_and_vpls_is_six_new_files_or_six_old_ones() {
    let dir = scratch("sets-render");
    let at = |n: &str| dir.join(n).display().to_string();
    let (out, map, vpls) = (at("r.exr"), at("m.png"), at("v.csv"));
    let args = |seed: &'static str| -> Vec<String> {
        [
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--paths",
            "64",
            "--passes",
            "2",
            "--gather",
            "lightcuts",
            "--seed",
            seed,
            "-q",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain(
            ["-o", &out, "--cut-map", &map, "--vpls-out", &vpls]
                .iter()
                .map(|a| a.to_string()),
        )
        .collect()
    };
    let first = args("1");
    let first: Vec<&str> = first.iter().map(String::as_str).collect();
    let o = ir_failing(&first, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = ["m.exr", "m.png", "r.exr", "r.json", "r.png", "v.csv"];
    assert_eq!(names(&dir), files);
    let second = args("2");
    let second: Vec<&str> = second.iter().map(String::as_str).collect();
    all_or_nothing(&dir, &second, &files);
    std::fs::remove_dir_all(&dir).ok();
}
