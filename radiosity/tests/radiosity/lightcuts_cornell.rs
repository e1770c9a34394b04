//! Lightcuts against brute force on real walks (the Cornell box and the glossy box): camera
//! hits outside the luminaire, shadow rays through the scene, the default clamp.

use radiosity::glam::Vec3;
use radiosity::lighttree::{Contribution, CutScratch, CutSettings, Light, LightTree, Receiver};

/// Lightcuts against brute force on a real walk (Cornell box or the glossy box): the share of
/// camera-ray hits outside the luminaire whose relative error (channel mean) exceeds the
/// threshold, the RMS relative error, and the shadow rays per point.
fn scene_lightcut_errors(name: &str, paths: u32, grid: usize, error: f32) -> SceneErrors {
    use radiosity::scene::geometry::offset_origin;
    let scene = radiosity::scene::cornell::cornell_variant(name).unwrap();
    let mut cfg = radiosity::RenderConfig::default();
    cfg.walk.paths = paths;
    let set = radiosity::walk(&scene, &cfg).unwrap();
    let lights: Vec<Light> = set
        .vpls
        .iter()
        .map(|v| Light::from_vpl(v, &scene, 1.0))
        .collect();
    let tree = LightTree::build(&lights, 1).unwrap();
    let diag = scene.bounds().diagonal();
    let clamp = radiosity::gather::DEFAULT_CLAMP / (diag * diag);
    let eps = scene.ray_epsilon();
    let frame = scene.camera().frame(grid, grid).unwrap();
    let s = CutSettings::new(error, 100_000).unwrap();
    let mut scratch = CutScratch::new();
    let (mut over, mut sq, mut rays, mut count) = (0usize, 0.0f64, 0u64, 0usize);
    let mut outside_bound = 0usize;
    for p in 0..grid * grid {
        let ray = frame.ray((p % grid) as f32 + 0.5, (p / grid) as f32 + 0.5);
        let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
            continue;
        };
        let mat = scene.material(hit.material);
        if mat.emission != Vec3::ZERO || mat.brdf().is_mirror() {
            continue;
        }
        let rx = Receiver {
            position: hit.position,
            normal: hit.normal,
            wo: -ray.dir.normalize(),
            brdf: mat.brdf(),
        };
        let origin = offset_origin(rx.position, rx.normal, rx.normal, eps);
        let eval = |i: u32| {
            let l = &lights[i as usize];
            let c = l.contribution(&rx, clamp);
            if c.value == Vec3::ZERO || scene.segment_occluded(origin, l.position + l.normal * eps)
            {
                Contribution::ZERO
            } else {
                c
            }
        };
        let exact: f64 = (0..lights.len() as u32)
            .map(|i| {
                let v = eval(i).value;
                f64::from(v.x + v.y + v.z) / 3.0
            })
            .sum();
        if exact <= 0.0 {
            continue;
        }
        let r = tree.lightcut(&rx, clamp, &s, &mut scratch, eval);
        let v = r.estimate.value;
        let got = f64::from(v.x + v.y + v.z) / 3.0;
        // The hard guarantee: the estimate is within the cut's summed bounds.
        if (got - exact).abs() > f64::from(r.error_bound) * 1.001 + 1e-6 * exact {
            outside_bound += 1;
        }
        let rel = (got - exact) / exact;
        count += 1;
        sq += rel * rel;
        rays += u64::from(r.stats.shadow_rays);
        if rel.abs() > 0.02 {
            over += 1;
        }
    }
    let c = count as f64;
    SceneErrors {
        over: over as f64 / c,
        rms: (sq / c).sqrt(),
        rays: rays as f64 / c,
        vpls: lights.len(),
        outside_bound,
    }
}

struct SceneErrors {
    /// Fraction of the points whose relative error exceeds 2 %.
    over: f64,
    rms: f64,
    rays: f64,
    vpls: usize,
    /// Points whose error exceeds the cut's summed bound (must be none).
    outside_bound: usize,
}

#[test]
fn lightcut_error_on_the_cornell_boxes() {
    // Walter et al.'s criterion bounds each cluster's error by ε of the estimate, not the
    // total, so at ε = 2 % a sizeable share of the points is off by more than 2 % (the
    // cluster errors add up); the error falls with ε, and never leaves the summed bounds.
    for name in ["cornell", "cornell-glossy"] {
        let mut last_rms = f64::INFINITY;
        for error in [0.02f32, 0.005, 0.001] {
            let e = scene_lightcut_errors(name, 10_000, 20, error);
            eprintln!(
                "{name}, ε = {error}: {} VPLs; {:.1} % of points above 2 %, RMS relative error \
                 {:.2} %, {:.0} shadow rays per point ({:.1} % of brute force)",
                e.vpls,
                100.0 * e.over,
                100.0 * e.rms,
                e.rays,
                100.0 * e.rays / e.vpls as f64
            );
            assert_eq!(e.outside_bound, 0, "{name}: estimates outside their bounds");
            assert!(
                e.rms < 2.5 * f64::from(error),
                "{name}, ε = {error}: RMS {}",
                e.rms
            );
            assert!(e.rms < last_rms);
            last_rms = e.rms;
            if error <= 0.001 {
                assert!(
                    e.over < 0.02,
                    "{name}: {} of the points above 2 % at ε = {error}",
                    e.over
                );
            }
        }
    }
}
