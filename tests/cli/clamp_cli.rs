//! The default clamp follows the scene's local scale: in a long tunnel (diagonal 30 times its
//! cross-section) the classic bound `10/D²` removes nearly all of the VPL light and leaves it
//! to the noisy compensation paths; the default raises the bound where a pilot estimates the
//! removed share above 10 % (to an estimated 7 %), which keeps the image's mean and cuts its
//! noise.

use crate::common::{ir, s, scratch};
use radiosity::output::read_image;
use serde_json::Value;
use std::path::Path;

/// A closed 2 × 2 × 60 tunnel with six small ceiling lamps, and a scene file whose camera
/// looks down it.
fn write_tunnel(dir: &Path) -> std::path::PathBuf {
    let len = 60.0f32;
    let mut v: Vec<[f32; 3]> = Vec::new();
    let mut faces: Vec<(&str, [usize; 4])> = Vec::new();
    let mut quad = |p: [[f32; 3]; 4], m: &'static str| {
        let i = v.len() + 1;
        v.extend(p);
        faces.push((m, [i, i + 1, i + 2, i + 3]));
    };
    let (a, b) = (-1.0, 1.0);
    quad(
        [[a, 0., 0.], [b, 0., 0.], [b, 0., len], [a, 0., len]],
        "floor",
    );
    quad(
        [[a, 2., 0.], [a, 2., len], [b, 2., len], [b, 2., 0.]],
        "wall",
    );
    quad(
        [[a, 0., 0.], [a, 0., len], [a, 2., len], [a, 2., 0.]],
        "red",
    );
    quad(
        [[b, 0., 0.], [b, 2., 0.], [b, 2., len], [b, 0., len]],
        "wall",
    );
    quad([[a, 0., 0.], [a, 2., 0.], [b, 2., 0.], [b, 0., 0.]], "wall");
    quad(
        [[a, 0., len], [b, 0., len], [b, 2., len], [a, 2., len]],
        "wall",
    );
    for k in 0..6 {
        let (z, y) = (5.0 + 10.0 * k as f32, 1.99);
        let (l, h) = (z - 0.3, z + 0.3);
        quad(
            [[-0.3, y, l], [0.3, y, l], [0.3, y, h], [-0.3, y, h]],
            "lamp",
        );
    }
    let mut obj = String::from("mtllib tunnel.mtl\n");
    for p in &v {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for (m, f) in &faces {
        obj += &format!("usemtl {m}\nf {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    std::fs::write(dir.join("tunnel.obj"), obj).unwrap();
    std::fs::write(
        dir.join("tunnel.mtl"),
        "newmtl floor\nKd 0.6 0.6 0.6\nnewmtl wall\nKd 0.7 0.7 0.7\nnewmtl red\nKd 0.6 0.1 0.1\n\
         newmtl lamp\nKd 0 0 0\nKe 20 20 20\n",
    )
    .unwrap();
    let scene = dir.join("tunnel.toml");
    std::fs::write(
        &scene,
        "mesh = \"tunnel.obj\"\n[camera]\nposition = [0.0, 1.0, 0.5]\nlook_at = [0.0, 1.0, 10.0]\n\
         up = [0.0, 1.0, 0.0]\nfov_deg = 60.0\n",
    )
    .unwrap();
    scene
}

/// Renders the tunnel at 48² with `clamp` (`None`: the default) and `seed`; the image's
/// channel means per pixel, the record and stderr.
fn render(dir: &Path, scene: &Path, clamp: Option<&str>, seed: u32) -> (Vec<f64>, Value, String) {
    let out = dir.join(format!("t-{}-{seed}.exr", clamp.unwrap_or("default")));
    let seed = seed.to_string();
    let mut args = vec![
        "render",
        "--scene",
        s(scene),
        "--width",
        "48",
        "--height",
        "48",
        "--passes",
        "16",
        "--paths",
        "1024",
        "--seed",
        &seed,
        "-o",
        s(&out),
    ];
    if let Some(c) = clamp {
        args.extend(["--clamp", c]);
    }
    let r = ir(&args);
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(r.status.success(), "{err}");
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    let im = read_image(&out).unwrap();
    let px = (0..im.height)
        .flat_map(|y| (0..im.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = im.get(x, y);
            f64::from(p.x + p.y + p.z) / 3.0
        })
        .collect();
    (px, record, err)
}

/// Relative RMS difference of two images, `√(Σ(a−b)²/Σ((a+b)/2)²)`, and the ratio of their
/// means.
fn compare(a: &[f64], b: &[f64]) -> (f64, f64) {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let m: f64 = a.iter().zip(b).map(|(x, y)| (0.5 * (x + y)).powi(2)).sum();
    let (sa, sb): (f64, f64) = (a.iter().sum(), b.iter().sum());
    ((d / m).sqrt(), sa / sb)
}

#[test]
fn the_default_clamp_follows_a_tunnels_local_scale() {
    let dir = scratch("clamp-tunnel");
    let scene = write_tunnel(&dir);
    let (fixed0, rec, err) = render(&dir, &scene, Some("10"), 0);
    let fixed_share = rec["clamped_energy_fraction"].as_f64().unwrap();
    // The classic bound: nearly every pair in a 2-unit tunnel is closer than D/√10 ≈ 19.
    assert!(fixed_share > 0.9, "{fixed_share}");
    assert!(err.contains("warning: the clamp removed"), "{err}");
    assert!(
        rec.get("clamp_pilot").is_none(),
        "an explicit bound is used as given"
    );

    let (auto0, rec, err) = render(&dir, &scene, None, 0);
    let share = rec["clamped_energy_fraction"].as_f64().unwrap();
    let pilot = &rec["clamp_pilot"];
    let chosen = pilot["chosen"].as_f64().unwrap();
    assert!(chosen > 10.0, "{pilot}");
    assert_eq!(rec["settings"]["clamp"].as_f64().unwrap(), chosen);
    // The pilot saw the fixed bound's share, and the gather's share is near the limit.
    let seen = pilot["requested_share_estimate"].as_f64().unwrap();
    assert!((seen - fixed_share).abs() < 0.05, "{seen} vs {fixed_share}");
    assert!(share < 0.15, "{share}: {pilot}");
    assert!(!err.contains("warning: the clamp"), "{err}");

    // Seed to seed, the default's image varies far less than the fixed bound's (whose light
    // comes almost all from the compensation's few paths per pixel).
    let (fixed1, ..) = render(&dir, &scene, Some("10"), 1);
    let (auto1, ..) = render(&dir, &scene, None, 1);
    let (noise_fixed, _) = compare(&fixed0, &fixed1);
    let (noise_auto, _) = compare(&auto0, &auto1);
    assert!(
        noise_auto < 0.5 * noise_fixed,
        "{noise_auto} vs {noise_fixed}"
    );
    // The unclamped render is unbiased: the default keeps its mean (the compensation restores
    // what it clamps) and, as a clamp should, has less noise than it.
    let (none0, ..) = render(&dir, &scene, Some("none"), 0);
    let (none1, ..) = render(&dir, &scene, Some("none"), 1);
    let sum = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x + y).collect() };
    let (_, ratio) = compare(&sum(&auto0, &auto1), &sum(&none0, &none1));
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "mean ratio to the unclamped render {ratio}"
    );
    let (noise_none, _) = compare(&none0, &none1);
    assert!(noise_auto < noise_none, "{noise_auto} vs {noise_none}");
}

#[test]
fn the_default_keeps_the_classic_bound_in_the_cornell_box() {
    // In a room the classic bound already removes under the limit, so the default is it.
    let dir = scratch("clamp-cornell");
    let out = dir.join("c.exr");
    let r = ir(&[
        "render",
        "--width",
        "16",
        "--height",
        "16",
        "--passes",
        "4",
        "--paths",
        "512",
        "-q",
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rec: Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    let pilot = &rec["clamp_pilot"];
    assert_eq!(pilot["chosen"].as_f64(), Some(10.0), "{pilot}");
    assert!(
        pilot["requested_share_estimate"].as_f64().unwrap() <= 0.1,
        "{pilot}"
    );
    let r = ir(&["render", "--clamp", "automatic", "-o", s(&out)]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("'auto'") && err.lines().count() == 1, "{err}");
}
