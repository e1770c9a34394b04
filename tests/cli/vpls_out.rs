//! `ir render --vpls-out`: the exported VPLs are the ones the record counts, with the power it
//! states, and the standard walk's luminaire VPLs carry the luminaire's flux.

use crate::common::{ir, s, scratch};

/// The VPL file's rows as numbers (after its header) and the render's record.
fn render_with_vpls(name: &str, extra: &[&str]) -> (Vec<Vec<f64>>, serde_json::Value) {
    let dir = scratch(name);
    let (out, csv) = (dir.join("v.exr"), dir.join("vpls.csv"));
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
        "256",
        "-q",
        "-o",
        s(&out),
        "--vpls-out",
        s(&csv),
    ];
    args.extend(extra.iter().copied());
    let r = ir(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("x,y,z,nx,ny,nz,power_r,power_g,power_b,depth,path")
    );
    let rows = lines
        // Read as f32, the type written, so the sums are of the very values the record added.
        .map(|l| {
            l.split(',')
                .map(|x| f64::from(x.parse::<f32>().unwrap()))
                .collect::<Vec<f64>>()
        })
        .collect::<Vec<_>>();
    let rec = serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
        .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (rows, rec)
}

fn column_sum(rows: &[Vec<f64>], c: usize, keep: impl Fn(&[f64]) -> bool) -> f64 {
    rows.iter().filter(|r| keep(r)).map(|r| r[c]).sum()
}

#[test]
fn exported_vpls_match_the_records_count_and_power() {
    for method in ["standard", "bidirectional", "metropolis"] {
        let (rows, rec) = render_with_vpls(method, &["--vpl-sampling", method]);
        assert_eq!(
            rows.len() as u64,
            rec["vpl_count"].as_u64().unwrap(),
            "{method}"
        );
        assert!(rows.iter().all(|r| r.len() == 11), "{method}");
        for c in 0..3 {
            let file = column_sum(&rows, 6 + c, |_| true);
            let record = rec["vpl_power"][c].as_f64().unwrap();
            assert!(
                (file - record).abs() <= 1e-9 * record,
                "{method} channel {c}: file {file}, record {record}"
            );
        }
        // Normals are unit vectors and every depth is one the record counts paths for.
        let depths = rec["depth_counts"].as_array().unwrap().len() as f64;
        for r in &rows {
            let n2 = r[3] * r[3] + r[4] * r[4] + r[5] * r[5];
            assert!((n2 - 1.0).abs() < 1e-4 && r[9] < depths, "{method}: {r:?}");
        }
    }
}

#[test]
fn standard_walk_luminaire_vpls_carry_the_panels_flux() {
    // The 1 m² ceiling panel of radiance (40, 36, 30) emits π·A·Le, all on its depth-0 VPLs.
    let (rows, _) = render_with_vpls("flux", &[]);
    let depth0 = |r: &[f64]| r[9] == 0.0;
    assert_eq!(rows.iter().filter(|r| depth0(r)).count(), 256);
    for (c, le) in [40.0, 36.0, 30.0].into_iter().enumerate() {
        let flux = column_sum(&rows, 6 + c, depth0);
        let expect = std::f64::consts::PI * le;
        assert!(
            (flux - expect).abs() < 1e-4 * expect,
            "channel {c}: {flux} against {expect}"
        );
    }
    // Depth-0 VPLs lie on the panel and face down into room B.
    for r in rows.iter().filter(|r| depth0(r)) {
        assert!(
            (6.5..=7.5).contains(&r[0]) && (0.5..=1.5).contains(&r[2]),
            "{r:?}"
        );
        assert!((r[1] - 3.0).abs() < 1e-4 && r[4] < -0.999, "{r:?}");
    }
}

/// Renders 8×8 with `extra` and asserts the command fails with an error line naming
/// `needle` (no panic) and writes no image.
fn assert_refused(tag: &str, extra: &[&str], needle: &str) {
    let dir = scratch(tag);
    let out = dir.join("v.exr");
    let mut args = vec![
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "-q",
        "-o",
        s(&out),
    ];
    args.extend(extra.iter().copied());
    let r = ir(&args);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "{extra:?} was accepted");
    assert!(
        !err.contains("panicked") && err.contains(needle),
        "{extra:?}: {err}"
    );
    assert!(!out.exists(), "{extra:?} rendered");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn vpls_out_refuses_a_target_rmse_and_an_unwritable_path() {
    for extra in [
        &["--target-rmse", "0.1", "--vpls-out", "x.csv"][..],
        &["--vpls-out", "/nonexistent-dir/vpls.csv"],
    ] {
        assert_refused("vpls-bad", extra, "vpls");
    }
}

#[test]
fn reverse_vpls_are_exported_and_recorded() {
    let (rows, rec) = render_with_vpls(
        "reverse",
        &["--vpl-sampling", "bidirectional", "--reverse-vpls", "256"],
    );
    let r = &rec["reverse_vpls"];
    let added = r["reverse_vpls"].as_u64().unwrap();
    assert!(
        added > 0 && added <= 256 + r["camera_points"].as_u64().unwrap(),
        "{r}"
    );
    assert_eq!(rows.len() as u64, rec["vpl_count"].as_u64().unwrap());
    // Reverse VPLs are reflections (depth 1), and their power share is a share.
    let share = r["power_share"].as_f64().unwrap();
    assert!(share > 0.0 && share < r["reflected_power_share"].as_f64().unwrap() + 1e-12);
    assert!(rows.iter().filter(|v| v[9] == 1.0).count() as u64 >= added);
}

#[test]
fn reverse_vpls_refuse_metropolis_bad_counts_and_a_stray_connection_count() {
    for extra in [
        &["--vpl-sampling", "metropolis", "--reverse-vpls", "64"][..],
        &["--reverse-vpls", "0"],
        &["--reverse-connections", "8"],
        &["--reverse-vpls", "64", "--reverse-connections", "0"],
    ] {
        assert_refused("reverse-bad", extra, "reverse");
    }
}

/// No output of a render may be another: `--vpls-out` and `--cut-map` (with the values EXR
/// beside it) against `-o`'s EXR, PNG and JSON and each other, however the path is spelt
/// (`./`, a symbolic link, a hard link). Refused before any work, writing nothing.
#[test]
fn no_output_of_a_render_is_another_of_its_outputs() {
    let dir = scratch("vpls-same-file");
    let at = |n: &str| dir.join(n).display().to_string();
    std::fs::write(dir.join("target.csv"), "old").unwrap();
    std::os::unix::fs::symlink(dir.join("o.png"), dir.join("link.csv")).unwrap();
    std::fs::write(dir.join("o.json"), "old record").unwrap();
    std::fs::hard_link(dir.join("o.json"), dir.join("hard.csv")).unwrap();
    let dot = format!("{}/./o.exr", dir.display());
    let lightcuts = ["--gather", "lightcuts"];
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--vpls-out".into(), at("o.exr")], "--vpls-out"),
        (vec!["--vpls-out".into(), dot], "the EXR of -o"),
        (vec!["--vpls-out".into(), at("link.csv")], "the PNG of -o"),
        (
            vec!["--vpls-out".into(), at("hard.csv")],
            "the JSON record of -o",
        ),
        (
            vec![
                "--cut-map".into(),
                at("c.png"),
                "--vpls-out".into(),
                at("c.exr"),
            ],
            "the values EXR of --cut-map",
        ),
        (
            vec![
                "--cut-map".into(),
                at("c.png"),
                "--vpls-out".into(),
                at("c.png"),
            ],
            "is the same file as --cut-map",
        ),
    ];
    let before = crate::common::names(&dir);
    for (extra, needle) in &cases {
        let mut args = vec![
            "render", "--width", "8", "--height", "8", "--paths", "16", "--passes", "2", "-q", "-o",
        ];
        let o = at("o.exr");
        args.push(&o);
        if extra.iter().any(|e| e == "--cut-map") {
            args.extend(lightcuts);
        }
        args.extend(extra.iter().map(String::as_str));
        let r = ir(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{extra:?} was accepted");
        assert_eq!(err.lines().count(), 1, "{extra:?}: {err}");
        assert!(
            err.starts_with("ir: error: ") && err.contains(needle) && err.contains("same file"),
            "{extra:?}: {err}"
        );
        assert_eq!(crate::common::names(&dir), before, "{extra:?} wrote");
    }
    assert_eq!(std::fs::read(dir.join("o.json")).unwrap(), b"old record");
    std::fs::remove_dir_all(&dir).ok();
}

/// An output of a render may not be the reference `--compare` reads (or the variance image
/// beside it): the render would replace it. Refused before any work, the reference intact.
#[test]
fn no_output_of_a_render_is_the_reference_it_compares_with() {
    let dir = scratch("vpls-compare-input");
    let at = |n: &str| dir.join(n).display().to_string();
    let small = [
        "render", "--width", "8", "--height", "8", "--paths", "16", "--passes", "2", "-q",
    ];
    let r = ir(&[&small[..], &["-o", &at("ref.exr")]].concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    std::fs::copy(dir.join("ref.exr"), dir.join("ref.var.exr")).unwrap();
    let reference = std::fs::read(dir.join("ref.exr")).unwrap();
    let before = crate::common::names(&dir);
    for (extra, needle) in [
        (["-o", &at("ref.exr")], "the EXR of -o"),
        (
            ["--vpls-out", &at("ref.var.exr")],
            "the variance image of --compare",
        ),
    ] {
        let (o, reference) = (at("o.exr"), at("ref.exr"));
        let mut args = [&small[..], &["--compare", &reference]].concat();
        if extra[0] != "-o" {
            args.extend(["-o", o.as_str()]);
        }
        args.extend(extra);
        let r = ir(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{extra:?} was accepted");
        assert_eq!(err.lines().count(), 1, "{extra:?}: {err}");
        assert!(
            err.contains(needle) && err.contains("which the command reads"),
            "{extra:?}: {err}"
        );
        assert_eq!(crate::common::names(&dir), before, "{extra:?} wrote");
    }
    assert_eq!(std::fs::read(dir.join("ref.exr")).unwrap(), reference);
    std::fs::remove_dir_all(&dir).ok();
}
