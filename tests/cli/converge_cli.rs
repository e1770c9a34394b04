//! `ir converge` end to end: the files it writes, their contents, and its errors.

use std::process::{Command, Output};

fn ir(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .expect("ir runs")
}

#[test]
fn quick_pixel_study_writes_csv_json_and_plots() {
    let dir = std::env::temp_dir().join(format!("ir-converge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = ir(&[
        "converge",
        "--quick",
        "--study",
        "pixels",
        "--reps",
        "64",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "ir failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(
        table.contains("jittered-hammersley") && table.contains("stratified"),
        "{table}"
    );

    let csv = std::fs::read_to_string(dir.join("pixels.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("study,case,dims,sequence,n,rep,seed,estimate,exact,error,wall_s")
    );
    // 4 samplers × 64 edges × N = 2^2…2^12.
    assert_eq!(lines.count(), 4 * 64 * 11);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("pixels.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 4 * 64 * 11);
    let series = json["series"].as_array().unwrap();
    let slope = |name: &str| {
        series.iter().find(|s| s["sequence"] == name).unwrap()["fit"]["slope"]
            .as_f64()
            .unwrap()
    };
    assert!(
        (-0.6..=-0.4).contains(&slope("random")),
        "{}",
        slope("random")
    );
    assert!(
        slope("jittered-hammersley") < -0.65,
        "{}",
        slope("jittered-hammersley")
    );

    for f in [
        "pixels.png",
        "pixels.svg",
        "pixels_time.png",
        "pixels_time.svg",
    ] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert!(bytes.len() > 1000, "{f} is {} bytes", bytes.len());
    }
    assert!(
        std::fs::read(dir.join("pixels.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    let svg = std::fs::read_to_string(dir.join("pixels.svg")).unwrap();
    // The SVG carries the legend's text (fitted slopes) as text, not as shapes.
    assert!(
        svg.contains("<svg") && svg.contains("random: -0."),
        "svg without legend"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_settings_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("ir-converge-bad-{}", std::process::id()));
    let o = ir(&[
        "converge",
        "--quick",
        "--study",
        "integrals",
        "--reps",
        "1",
        "--no-plots",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("at least 2 repetitions"), "{err}");
    let o = ir(&["converge", "--study", "teapots"]);
    assert!(!o.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The one non-empty line of `ir converge ARGS`' stderr, which must fail.
fn one_error_line(args: &[&str]) -> String {
    let o = ir(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
    lines[0].to_string()
}

#[test]
fn the_time_study_refuses_an_unknown_scene_and_an_empty_sampled_series() {
    // Both are refused before the output directory is made or anything runs.
    let dir = std::env::temp_dir().join(format!("ir-converge-scene-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let line = one_error_line(&["converge", "--study", "time", "--scene", "attic", "-o", out]);
    assert!(
        line.starts_with("ir: error:") && line.contains("attic") && line.contains("two-rooms"),
        "{line}"
    );
    for paths in ["0", "1024,0"] {
        let args = [
            "converge",
            "--quick",
            "--study",
            "time",
            "--scene",
            "two-rooms",
            "--sampling-paths",
            paths,
            "-o",
            out,
        ];
        let line = one_error_line(&args);
        assert!(
            line.starts_with("ir: error:")
                && line.contains("sampling-paths")
                && line.contains("positive"),
            "{line}"
        );
    }
    let line = one_error_line(&["converge", "--study", "time", "--size", "0", "-o", out]);
    assert!(line.contains("empty"), "{line}");
    assert!(!dir.exists(), "the refused runs made {}", dir.display());
}
