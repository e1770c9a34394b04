//! `ir render --backend gpu` end to end: the hemicube face in the record, and a render the
//! device cannot hold as one error line, a failing exit and no output file.
//!
//! Where no GPU adapter exists at all (outside CI) the tests skip, saying so on stderr.

use crate::common::{ir, s, scratch};
use std::path::Path;

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

/// Whether `stderr` says there is no adapter at all (and the test may skip).
fn no_adapter(stderr: &str) -> bool {
    let none = stderr.contains("ir: error: no GPU:");
    assert!(!(none && in_ci()), "CI=true but no GPU adapter: {stderr}");
    if none {
        eprintln!("SKIPPED: no GPU adapter at all");
    }
    none
}

/// `ir render --backend gpu` of a tiny Cornell box into `out`, with `extra` flags.
fn render(out: &Path, extra: &[&str]) -> (bool, String) {
    let mut args = vec![
        "render",
        "--backend",
        "gpu",
        "--width",
        "16",
        "--height",
        "16",
        "--paths",
        "32",
        "--passes",
        "2",
        "--quiet",
        "-o",
        s(out),
    ];
    args.extend_from_slice(extra);
    let r = ir(&args);
    (
        r.status.success(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// Without a display server (no `XDG_RUNTIME_DIR`) standard error holds only `ir`'s own
/// lines, not the Vulkan driver's messages about the Wayland compositor it looked for; an
/// adapter that cannot render, and no adapter at all, are one error line and no file.
#[test]
fn without_a_display_only_ir_speaks_and_no_usable_adapter_is_one_error() {
    let dir = scratch("gpu-no-display");
    let out = dir.join("box.exr");
    let run = |env: &[(&str, &str)]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_ir"));
        c.args([
            "render",
            "--backend",
            "gpu",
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
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT");
        for (k, v) in env {
            c.env(k, v);
        }
        let r = c.output().unwrap();
        (r.status, String::from_utf8_lossy(&r.stderr).into_owned())
    };
    let (status, stderr) = run(&[]);
    if no_adapter(&stderr) {
        return;
    }
    assert!(status.success(), "{stderr}");
    assert!(stderr.lines().all(|l| l.starts_with("ir: ")), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    // No adapter of the backend asked for (no DX12 outside Windows).
    if cfg!(not(windows)) {
        let (status, stderr) = run(&[("WGPU_BACKEND", "dx12")]);
        assert_eq!(status.code(), Some(1), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("ir: error: no GPU: "), "{stderr}");
        assert!(files_in(&dir).is_empty(), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_face_over_the_texture_limit_is_one_error_and_no_file() {
    let dir = scratch("gpu-limit");
    // Three faces of 12000 texels: wider than any device's 2D texture limit (16384 on
    // lavapipe, 32768 at most on current GPUs).
    for out in ["box.exr", "part.irpart"] {
        let out = dir.join(out);
        let range: &[&str] = if out.extension().is_some_and(|e| e == "irpart") {
            &["--vpl-range", "0..20"]
        } else {
            &[]
        };
        let mut extra = vec!["--shadow-face", "12000"];
        extra.extend_from_slice(range);
        let (ok, stderr) = render(&out, &extra);
        if no_adapter(&stderr) {
            return;
        }
        assert!(!ok, "{stderr}");
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|l| l.starts_with("ir: error:"))
            .collect();
        assert_eq!(errors.len(), 1, "{stderr}");
        assert!(
            errors[0].contains("max_texture_dimension_2d") && errors[0].contains("36000"),
            "{stderr}"
        );
        // Besides the error only the adapter note (and whatever the driver itself prints).
        let ours: Vec<&str> = stderr.lines().filter(|l| l.starts_with("ir:")).collect();
        assert!(
            ours.len() == 2 && ours[0].starts_with("ir: GPU adapter:"),
            "{stderr}"
        );
        assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_record_states_the_face_and_how_it_was_chosen() {
    let dir = scratch("gpu-face");
    let out = dir.join("box.exr");
    let (ok, stderr) = render(&out, &[]);
    if no_adapter(&stderr) {
        return;
    }
    assert!(ok, "{stderr}");
    let record = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("box.json")).unwrap()).unwrap()
    };
    let c = &record(&dir)["gatherer_choices"];
    assert_eq!(c["shadow_face_from"], "pilot", "{c}");
    let face = c["shadow_face"].as_u64().unwrap();
    assert!((128..=1024).contains(&face) && face % 32 == 0, "{c}");
    assert!(c["shadow_pilot_rmse"].as_f64().unwrap() >= 0.0, "{c}");
    // An explicit face is the one that runs.
    let (ok, stderr) = render(&out, &["--shadow-face", "192"]);
    assert!(ok, "{stderr}");
    let c = &record(&dir)["gatherer_choices"];
    assert_eq!(
        (c["shadow_face"].as_u64(), &c["shadow_face_from"]),
        (Some(192), &"setting".into())
    );
    assert!(c["shadow_pilot_rmse"].is_null(), "{c}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_faces_are_one_error_line() {
    let dir = scratch("gpu-face-bad");
    let out = dir.join("box.exr");
    for (extra, says) in [
        (&["--shadow-face", "7"][..], "even"),
        (&["--shadow-face", "0"][..], "even"),
    ] {
        let (ok, stderr) = render(&out, extra);
        if no_adapter(&stderr) {
            return;
        }
        assert!(
            !ok && stderr.contains("ir: error:") && stderr.contains(says),
            "{stderr}"
        );
    }
    // Not on the CPU backend.
    let r = ir(&["render", "--shadow-face", "256", "--quiet", "-o", s(&out)]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && stderr.contains("--backend gpu"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(files_in(&dir).is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn glossy_and_mirror_boxes_render_on_the_gpu_without_interleaving() {
    for scene in ["cornell-glossy", "cornell-mirror"] {
        let dir = scratch(&format!("gpu-{scene}"));
        let out = dir.join("box.exr");
        let (ok, stderr) = render(&out, &["--scene", scene]);
        if no_adapter(&stderr) {
            return;
        }
        assert!(ok, "{stderr}");
        // Interleaving (on by default) is turned off for such a scene, as the record says.
        let record: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("box.json")).unwrap()).unwrap();
        let s = &record["settings"];
        assert_eq!(
            (&s["backend"], &s["interleave"], &s["compensation"]),
            (&"gpu".into(), &1.into(), &true.into()),
            "{s}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
