//! `ir render --shard K/N`: the K-th of N equal ranges of the walk's VPLs, merged by `ir merge`.

use crate::common::{ir, s, scratch};

#[test]
fn four_shards_merged_are_the_whole_render() {
    let dir = scratch("shard-four");
    let full = dir.join("full.exr");
    let common = ["--width", "16", "--height", "16", "--vpls", "90", "--quiet"];
    let r = ir(&[&["render"][..], &common, &["-o", s(&full)]].concat());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("full.json")).unwrap()).unwrap();
    let n = record["vpl_count"].as_u64().unwrap();
    let mut parts = Vec::new();
    for k in 1..=4 {
        let p = dir.join(format!("p{k}.irpart"));
        let r = ir(&[
            &["render"][..],
            &common,
            &["--shard", &format!("{k}/4"), "-o", s(&p)],
        ]
        .concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let rec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.with_extension("json")).unwrap())
                .unwrap();
        // The k-th of 4 equal contiguous ranges of the walk's list.
        let (a, b) = ((k - 1) * n / 4, k * n / 4);
        assert_eq!(rec["vpl_range"], serde_json::json!([a, b]), "{rec}");
        parts.push(p);
    }
    // Three of four parts are refused as incomplete; all four merge into the whole render.
    let m = dir.join("m.exr");
    let r = ir(&[
        "merge",
        s(&parts[0]),
        s(&parts[1]),
        s(&parts[3]),
        "-o",
        s(&m),
    ]);
    assert!(!r.status.success());
    let r = ir(&[
        "merge",
        s(&parts[2]),
        s(&parts[0]),
        s(&parts[3]),
        s(&parts[1]),
        "-o",
        s(&m),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (x, y) = (
        radiosity::output::read_image(&full).unwrap(),
        radiosity::output::read_image(&m).unwrap(),
    );
    let err = radiosity::reference::metrics::relative_rmse(&y, &x, None).unwrap();
    assert!(err < 1e-6, "merged differs from full: {err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_render_shards_are_refused() {
    let dir = scratch("shard-bad");
    let p = dir.join("p.irpart");
    for bad in [
        vec!["render", "--shard", "5/4", "-o", s(&p)],
        vec!["render", "--shard", "0/4", "-o", s(&p)],
        vec!["render", "--shard", "x", "-o", s(&p)],
        vec![
            "render",
            "--shard",
            "1/2",
            "--vpl-range",
            "0..4",
            "-o",
            s(&p),
        ],
        vec!["render", "--shard", "1/2", "-o", s(&dir.join("p.exr"))],
    ] {
        let r = ir(&bad);
        assert!(!r.status.success(), "{bad:?}");
        let err = String::from_utf8(r.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{bad:?}: {err}");
        assert!(err.starts_with("ir: error: "), "{err}");
    }
    assert!(!p.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn empty_parts_merge_in_any_order() {
    // More shards than VPLs: some parts hold an empty range (k/6 of a 2-VPL walk). An
    // empty range overlaps nothing, so every order of the parts merges to the same image.
    let dir = scratch("shard-empty");
    let common = ["--width", "8", "--height", "8", "--vpls", "2", "--quiet"];
    let mut parts = Vec::new();
    for k in 1..=6 {
        let p = dir.join(format!("p{k}.irpart"));
        let r = ir(&[
            &["render"][..],
            &common,
            &["--shard", &format!("{k}/6"), "-o", s(&p)],
        ]
        .concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        parts.push(p);
    }
    let forward: Vec<&str> = parts.iter().map(|p| s(p)).collect();
    let backward: Vec<&str> = forward.iter().rev().copied().collect();
    let mut images = Vec::new();
    for (name, order) in [("f.exr", forward), ("b.exr", backward)] {
        let m = dir.join(name);
        let r = ir(&[&["merge"][..], &order, &["-o", s(&m)]].concat());
        assert!(
            r.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        images.push(radiosity::output::read_image(&m).unwrap());
    }
    let err = radiosity::reference::metrics::relative_rmse(&images[1], &images[0], None).unwrap();
    assert!(err < 1e-12, "orders differ: {err}");
    std::fs::remove_dir_all(&dir).ok();
}
