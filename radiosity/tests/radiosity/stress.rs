//! Numerical stress of the renderer: a million VPLs, VPLs on top of the shaded point, scenes
//! from nanometres to kilometres, grazing angles, tiny triangles, a blinding light, 1×1 and
//! 8192×8192 images. Run with `--nocapture` to see the measured figures
//! (docs/robustness.md lists them).

use radiosity::gather;
use radiosity::glam::Vec3;
use radiosity::vpl::{Vpl, VplSet};
use radiosity::{
    Accumulation, AntiAliasing, Camera, Error, GatherSettings, Image, Material, MaterialId,
    RenderConfig, Scene, SceneBuilder, cornell_box,
};

/// The scene rebuilt triangle by triangle with its positions (and camera) scaled by `scale`
/// and its materials passed through `material`.
fn rebuilt(scene: &Scene, scale: f32, material: impl Fn(&Material) -> Material) -> Scene {
    let mut b = SceneBuilder::new();
    for m in scene.materials() {
        b.material(material(m));
    }
    for i in 0..scene.triangle_count() {
        let t = scene.triangle(i).map(|p| p * scale);
        b.mesh(
            scene.triangle_mesh_name(i),
            t.to_vec(),
            vec![[0, 1, 2]],
            MaterialId(scene.triangle_material(i)),
        );
    }
    let c = *scene.camera();
    b.camera(Camera::new(c.position * scale, c.direction, c.up, c.fov_y_deg).unwrap());
    b.build().unwrap()
}

fn settings(width: usize, height: usize, passes: u32) -> GatherSettings {
    GatherSettings {
        width,
        height,
        passes,
        aa: AntiAliasing::None,
        clamp: None,
        seed: 1,
        vpl_range: None,
        compensate: false,
        interleave: 1,
    }
}

fn render(scene: &Scene, paths: u32, size: usize, passes: u32) -> Image {
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = paths;
    cfg.gather.width = size;
    cfg.gather.height = size;
    cfg.gather.passes = passes;
    radiosity::pipeline::walk_and_gather(scene, &cfg)
        .unwrap()
        .1
        .image()
}

/// Largest per-pixel difference relative to the image's mean (a scale-free error).
fn max_rel_diff(a: &Image, b: &Image) -> f32 {
    let mean = a.mean().max_element().max(f32::MIN_POSITIVE);
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| (*x - *y).abs().max_element() / mean)
        .fold(0.0, f32::max)
}

fn vpl(position: Vec3, normal: Vec3, power: Vec3, path: u32) -> Vpl {
    Vpl {
        position,
        normal,
        incoming: Vec3::ZERO,
        power,
        incident: Vec3::ZERO,
        material: 0,
        path,
        depth: 0,
    }
}

#[test]
fn a_million_vpls_accumulate_without_drift() {
    // 10^6 VPLs on a grid just below the ceiling, all in one pass: each pixel sums 10^6
    // same-sign terms. Reference: the same VPLs gathered in 1000 ranges of 1000 and merged
    // (the merge adds in f64), so only the per-pixel accumulation differs.
    let scene = cornell_box().unwrap();
    let n = 1000usize;
    let vpls: Vec<Vpl> = (0..n * n)
        .map(|i| {
            let (a, c) = ((i % n) as f32, (i / n) as f32);
            let p = Vec3::new(20.0 + 0.5 * a, 540.0, 20.0 + 0.5 * c);
            vpl(p, -Vec3::Y, Vec3::splat(1.0 + (i % 7) as f32), i as u32)
        })
        .collect();
    let set = VplSet {
        vpls,
        depth_counts: vec![(n * n) as u64],
        absorption: 0.5,
    };
    let s = settings(4, 4, 1);
    let t = std::time::Instant::now();
    let one = gather::cpu(&scene, &set, &s, &|_| {}).unwrap().image();
    let parts: Vec<Accumulation> = (0..n)
        .map(|k| {
            let s = GatherSettings {
                vpl_range: Some(k * n..(k + 1) * n),
                ..s.clone()
            };
            gather::cpu(&scene, &set, &s, &|_| {}).unwrap()
        })
        .collect();
    let merged = Accumulation::merge(&parts).unwrap().image();
    let drift = max_rel_diff(&merged, &one);
    // The same per-pixel sum in plain f32, for scale: how far a float accumulator drifts.
    let terms: Vec<f32> = set.vpls.iter().map(|v| v.power.x * 1e-6).collect();
    let f32_sum: f32 = terms.iter().sum();
    let f64_sum: f64 = terms.iter().map(|&x| f64::from(x)).sum();
    let f32_drift = ((f64::from(f32_sum) - f64_sum) / f64_sum).abs();
    println!(
        "10^6 VPLs at 4×4 in one pass vs 1000 merged ranges: max relative difference {drift:.2e} \
         (a plain f32 sum of 10^6 such terms drifts {f32_drift:.2e}); {:.1} s",
        t.elapsed().as_secs_f64()
    );
    assert!(one.is_finite() && one.mean().min_element() > 0.0);
    assert!(drift < 1e-5, "the one-pass sum drifted by {drift}");
}

#[test]
fn vpls_on_top_of_the_shaded_point_stay_finite_and_bounded() {
    let scene = cornell_box().unwrap();
    let (w, h) = (4, 4);
    let frame = scene.camera().frame(w, h).unwrap();
    let mut vpls = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let t = hit.normal.any_orthonormal_vector();
            for (k, (off, nrm)) in [
                (Vec3::ZERO, -hit.normal),
                (t * 1e-6, -hit.normal),
                (t * 1e-6 + hit.normal * 1e-6, (t - hit.normal).normalize()),
                (hit.normal * 1e-6, -hit.normal),
                (t * 1e-3, hit.normal),
            ]
            .into_iter()
            .enumerate()
            {
                let path = vpls.len() as u32 + k as u32;
                vpls.push(vpl(hit.position + off, nrm, Vec3::splat(1e3), path));
            }
        }
    }
    let power: f32 = vpls.iter().map(|v| v.power.x).sum();
    let set = VplSet {
        depth_counts: vec![vpls.len() as u64],
        vpls,
        absorption: 0.5,
    };
    let unclamped = gather::cpu(&scene, &set, &settings(w, h, 1), &|_| {})
        .unwrap()
        .image();
    assert!(unclamped.is_finite());
    let clamp = 10.0;
    let s = GatherSettings {
        clamp: Some(clamp),
        ..settings(w, h, 1)
    };
    let clamped = gather::cpu(&scene, &set, &s, &|_| {}).unwrap().image();
    assert!(clamped.is_finite());
    // Each VPL adds at most ρ/π² · power · bound (bound = clamp / D²); the emission seen directly
    // adds at most the largest radiance.
    let d = scene.bounds().diagonal();
    let rho = scene
        .materials()
        .iter()
        .map(|m| m.reflectance.max_element())
        .fold(0.0, f32::max);
    let le = scene
        .materials()
        .iter()
        .map(|m| m.emission.max_element())
        .fold(0.0, f32::max);
    let limit = rho / (std::f32::consts::PI.powi(2)) * power * clamp / (d * d) + le;
    let worst = clamped
        .pixels
        .iter()
        .map(|p| p.max_element())
        .fold(0.0, f32::max);
    println!(
        "VPLs within 1e-6 of the shaded points: finite; clamped maximum {worst:.3e} ≤ {limit:.3e}"
    );
    assert!(worst <= limit * (1.0 + 1e-5), "{worst} > {limit}");
}

#[test]
fn the_cornell_box_looks_the_same_from_nanometres_to_kilometres() {
    // Radiance is scale-free: scaling the geometry by s scales VPL powers by s² and the
    // geometry term by 1/s², the clamp is in units of 1/D² and the ray epsilon scales with the
    // scene. At s = 2e-9 the triangles have areas of about 1e-12.
    let base = rebuilt(&cornell_box().unwrap(), 1.0, Material::clone);
    let reference = render(&base, 256, 12, 4);
    assert!(reference.is_finite());
    for scale in [2e-9f32, 1e-4, 1e4] {
        let scaled = rebuilt(&base, scale, Material::clone);
        let eps_ratio = scaled.ray_epsilon() / base.ray_epsilon() / scale;
        assert!(
            (eps_ratio - 1.0).abs() < 0.1,
            "ray epsilon does not scale: {eps_ratio}"
        );
        let smallest = (0..scaled.triangle_count())
            .map(|i| scaled.triangle_area(i))
            .fold(f32::INFINITY, f32::min);
        let image = render(&scaled, 256, 12, 4);
        let diff = max_rel_diff(&reference, &image);
        let mean_diff = ((image.mean() - reference.mean()) / reference.mean())
            .abs()
            .max_element();
        println!(
            "Cornell box ×{scale:e} (smallest triangle area {smallest:.1e}): mean differs by \
             {mean_diff:.1e}, worst pixel by {diff:.1e} of the mean"
        );
        assert!(image.is_finite());
        assert!(mean_diff < 1e-5, "×{scale}: mean off by {mean_diff}");
        assert!(diff < 1e-4, "×{scale}: a pixel off by {diff} of the mean");
    }
}

#[test]
fn a_tiny_triangle_in_a_normal_scene_is_a_typed_error() {
    // 1e-12 m² beside a box whose diagonal is about a metre: degenerate relative to the
    // scene (its normal is noise), refused with the mesh named; at its own scale (above)
    // the same area is fine.
    let base = cornell_box().unwrap();
    let mut b = SceneBuilder::new();
    let white = b.material(Material::diffuse("white", Vec3::splat(0.5)));
    let light = b.material(Material::emissive("light", Vec3::ZERO, Vec3::splat(10.0)));
    b.quad(
        "floor",
        [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
        ],
        white,
    );
    b.quad(
        "lamp",
        [
            Vec3::new(0.4, 1.0, 0.4),
            Vec3::new(0.6, 1.0, 0.4),
            Vec3::new(0.6, 1.0, 0.6),
            Vec3::new(0.4, 1.0, 0.6),
        ],
        light,
    );
    let e = 1.414e-6f32; // legs of 1.414e-6: area 1e-12
    b.mesh(
        "speck",
        vec![
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(0.5 + e, 0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.5 + e),
        ],
        vec![[0, 1, 2]],
        white,
    );
    b.camera(*base.camera());
    match b.build() {
        Err(Error::DegenerateTriangle { mesh, .. }) => assert_eq!(mesh, "speck"),
        other => panic!("expected a degenerate-triangle error, got {other:?}"),
    }
}

#[test]
fn a_light_of_a_million_radiance_scales_the_image_linearly() {
    let base = cornell_box().unwrap();
    let le = base
        .materials()
        .iter()
        .map(|m| m.emission.max_element())
        .fold(0.0, f32::max);
    let k = 1e6 / le;
    let bright = rebuilt(&base, 1.0, |m| {
        let mut m = m.clone();
        m.emission *= k;
        m
    });
    let a = render(&base, 128, 8, 2);
    let b = render(&bright, 128, 8, 2);
    assert!(b.is_finite());
    let scaled = Image {
        pixels: a.pixels.iter().map(|p| *p * k).collect(),
        ..a.clone()
    };
    let diff = max_rel_diff(&scaled, &b);
    println!(
        "light radiance 1e6 (×{k:.0}): image mean {:.3e}, differs from the scaled image by {diff:.1e}",
        b.mean().max_element()
    );
    assert!(diff < 1e-4, "{diff}");
}

#[test]
fn grazing_camera_rays_and_grazing_vpls_give_no_acne() {
    // A camera 1 mm above a 1 km floor looking along it (rays meet the floor at ~1e-6 rad),
    // lit by one VPL high above and by VPLs lying 1e-3 above the floor, grazing it.
    let mut b = SceneBuilder::new();
    let white = b.material(Material::diffuse("white", Vec3::splat(0.5)));
    let light = b.material(Material::emissive("light", Vec3::ZERO, Vec3::splat(10.0)));
    let s = 500.0;
    b.quad(
        "floor",
        [
            Vec3::new(-s, 0.0, -s),
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ],
        white,
    );
    b.quad(
        "lamp",
        [
            Vec3::new(-1.0, 300.0, -1.0),
            Vec3::new(1.0, 300.0, -1.0),
            Vec3::new(1.0, 300.0, 1.0),
            Vec3::new(-1.0, 300.0, 1.0),
        ],
        light,
    );
    b.camera(
        Camera::look_at(
            Vec3::new(0.0, 1e-3, -480.0),
            Vec3::new(0.0, 0.0, 480.0),
            Vec3::Y,
            2.0,
        )
        .unwrap(),
    );
    let scene = b.build().unwrap();
    let mut vpls = vec![vpl(
        Vec3::new(0.0, 200.0, 0.0),
        -Vec3::Y,
        Vec3::splat(1e3),
        0,
    )];
    for k in 0..8 {
        let p = Vec3::new(-40.0 + 10.0 * k as f32, 1e-3, 100.0 * k as f32 - 400.0);
        vpls.push(vpl(
            p,
            Vec3::new(0.0, 1e-4, 1.0).normalize(),
            Vec3::splat(1e3),
            k + 1,
        ));
    }
    let set = VplSet {
        depth_counts: vec![vpls.len() as u64],
        vpls,
        absorption: 0.5,
    };
    let (w, h) = (16, 16);
    let image = gather::cpu(&scene, &set, &settings(w, h, 1), &|_| {})
        .unwrap()
        .image();
    assert!(image.is_finite());
    let frame = scene.camera().frame(w, h).unwrap();
    let (mut floor, mut dark) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            if scene.intersect(&ray, f32::INFINITY).is_some() {
                floor += 1;
                // The high VPL sees the whole floor: a dark floor pixel is self-shadowing.
                if image.get(x, y).min_element() <= 0.0 {
                    dark += 1;
                }
            }
        }
    }
    println!("grazing floor: {floor} floor pixels, {dark} unlit (acne)");
    assert!(
        floor >= w * h / 3,
        "the camera should see the floor: {floor}"
    );
    assert_eq!(dark, 0, "{dark} of {floor} floor pixels are self-shadowed");
}

#[test]
fn one_pixel_images_render_and_see_the_centre_ray() {
    // Pixel (0, 0) of a 1×1 image and pixel (1, 1) of a 3×3 image take the same centre ray.
    let scene = cornell_box().unwrap();
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 64;
    cfg.gather = settings(1, 1, 4);
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let one = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})
        .unwrap()
        .image();
    let nine = gather::cpu(&scene, &vpls, &settings(3, 3, 4), &|_| {})
        .unwrap()
        .image();
    assert!(one.is_finite() && one.get(0, 0).min_element() > 0.0);
    assert_eq!(one.get(0, 0), nine.get(1, 1));
    let r = radiosity::reference::path_trace(
        &scene,
        &radiosity::reference::ReferenceSettings {
            width: 1,
            height: 1,
            spp: 16,
            seed: 3,
            max_bounces: None,
            mirror_nee: true,
        },
        &|_| {},
    )
    .unwrap();
    assert!(r.mean.is_finite() && r.variance.is_finite());
}

#[test]
fn an_8192_square_image_is_checked_against_memory() {
    use radiosity::pipeline::memory::{check_limits, gather_bytes, reference_bytes};
    radiosity::scene::camera::check_resolution(8192, 8192).unwrap();
    let need = gather_bytes(8192, 8192, 5000);
    // 2^26 pixels of two f64 RGB sums, the f32 image and its encodings.
    assert!(need >= (1u64 << 26) * 60, "{need}");
    assert!(reference_bytes(8192, 8192) >= (1u64 << 26) * 24);
    let limit = |bytes: u64| [(bytes, "a limit".to_string())];
    let err = check_limits(need, "an 8192×8192 render", limit(4 << 30)).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("8192×8192") && msg.contains("GiB"), "{msg}");
    check_limits(need, "an 8192×8192 render", limit(64 << 30)).unwrap();
    // Absurd sizes are refused before any estimate; the estimate itself never overflows.
    assert!(radiosity::scene::camera::check_resolution(100_000, 100_000).is_err());
    assert_eq!(gather_bytes(usize::MAX, usize::MAX, u64::MAX), u64::MAX);
    if cfg!(target_os = "linux") {
        assert!(radiosity::pipeline::memory::machine_available().is_some_and(|(b, _)| b > 0));
    }
    println!(
        "8192×8192: estimated {:.1} GiB for a render, {:.1} GiB for a reference",
        need as f64 / (1u64 << 30) as f64,
        reference_bytes(8192, 8192) as f64 / (1u64 << 30) as f64
    );
}
