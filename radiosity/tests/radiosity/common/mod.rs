//! Shared scenes for the integration tests.
#![allow(dead_code)]

pub mod gpu;

use radiosity::glam::Vec3;
use radiosity::reference::ReferenceImage;
use radiosity::{Camera, Image, Material, Scene, SceneBuilder};

/// A closed unit cube whose six faces all reflect `rho` and emit `le` towards the inside
/// (quads wound so the front faces point inwards), seen from its centre.
pub fn furnace(rho: f32, le: f32) -> Scene {
    let s = furnace_builder(rho, le).build().expect("furnace scene");
    // Sanity: every face emits inwards (the centre is on the front side of every triangle).
    for i in 0..s.triangle_count() {
        let t = s.triangle(i);
        assert!(
            s.triangle_normal(i).dot(Vec3::splat(0.5) - t[0]) > 0.0,
            "face {i} faces outwards"
        );
    }
    s
}

/// [`furnace`]'s cube and camera, not yet built (for a furnace with something inside).
pub fn furnace_builder(rho: f32, le: f32) -> SceneBuilder {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::emissive(
        "furnace",
        Vec3::splat(rho),
        Vec3::splat(le),
    ));
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    // The six faces; each is re-wound below if needed so its front face points inwards.
    let faces = [
        [p(0., 0., 0.), p(1., 0., 0.), p(1., 0., 1.), p(0., 0., 1.)], // floor y=0, normal +y
        [p(0., 1., 0.), p(0., 1., 1.), p(1., 1., 1.), p(1., 1., 0.)], // ceiling, −y
        [p(0., 0., 0.), p(0., 0., 1.), p(0., 1., 1.), p(0., 1., 0.)], // x=0, +x
        [p(1., 0., 0.), p(1., 1., 0.), p(1., 1., 1.), p(1., 0., 1.)], // x=1, −x
        [p(0., 0., 0.), p(0., 1., 0.), p(1., 1., 0.), p(1., 0., 0.)], // z=0, +z
        [p(0., 0., 1.), p(1., 0., 1.), p(1., 1., 1.), p(0., 1., 1.)], // z=1, −z
    ];
    for (i, mut f) in faces.into_iter().enumerate() {
        if (f[1] - f[0])
            .cross(f[2] - f[0])
            .dot(Vec3::splat(0.5) - f[0])
            < 0.0
        {
            f.reverse();
        }
        b.quad(format!("face{i}"), f, m);
    }
    b.camera(Camera::new(Vec3::splat(0.5), Vec3::Z, Vec3::Y, 60.0).expect("camera"));
    b
}

/// The channel-mean radiance of `im` over `mask`.
pub fn masked_mean(im: &Image, mask: &[bool]) -> f64 {
    let (mut s, mut n) = (0.0f64, 0usize);
    for (p, &m) in im.pixels.iter().zip(mask) {
        if m {
            s += f64::from(p.x + p.y + p.z) / 3.0;
            n += 1;
        }
    }
    s / n.max(1) as f64
}

/// Mean and standard error of the mean of independent values.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// The path-traced reference's channel-mean radiance over `mask` and its standard error (from
/// the per-pixel variance of the mean, pixels independent).
pub fn reference_mean_se(r: &ReferenceImage, mask: &[bool]) -> (f64, f64) {
    let n = mask.iter().filter(|&&b| b).count() as f64;
    let var: f64 = r
        .variance
        .pixels
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(v, _)| f64::from(v.x + v.y + v.z) / 9.0)
        .sum::<f64>()
        / (n * n);
    (masked_mean(&r.mean, mask), var.sqrt())
}

/// A built-in scene by name.
pub fn builtin_scene(name: &str) -> Scene {
    radiosity::scene::builtin::scene(name)
        .unwrap()
        .expect("built in")
        .0
}

/// A render configuration driven by pseudo-random walks (independent between seeds):
/// `paths` paths, `size`², 4 passes, `seed` for the walk and the jitter.
pub fn random_config(paths: u32, seed: u64, size: usize) -> radiosity::RenderConfig {
    let mut cfg = radiosity::RenderConfig {
        sequence: sampling::SequenceKind::Random,
        seed,
        ..Default::default()
    };
    cfg.walk.paths = paths;
    cfg.gather.width = size;
    cfg.gather.height = size;
    cfg.gather.passes = 4;
    cfg.gather.seed = seed;
    cfg
}

/// The settings of a default render (`ir render`'s defaults) at `size`², `seed` for the walk
/// and the jitter.
pub fn default_settings(size: usize, seed: u64) -> radiosity::pipeline::RenderSettings {
    let mut s = radiosity::pipeline::RenderSettings::default();
    s.config.gather.width = size;
    s.config.gather.height = size;
    s.config.seed = seed;
    s.config.gather.seed = seed;
    s
}

/// A path-traced reference stored in `radiosity/tests/data/` (`NAME.exr`, from `ir reference`)
/// and the per-pixel variance of its mean beside it (`NAME.var.exr`).
pub fn stored_reference(name: &str) -> (Image, Image) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let read = |ext: &str| {
        radiosity::output::read_linear_image(&dir.join(format!("{name}{ext}"))).unwrap()
    };
    (read(".exr"), read(".var.exr"))
}

/// The channel-mean radiance of `im` over all its pixels.
pub fn image_mean(im: &Image) -> f64 {
    masked_mean(im, &vec![true; im.pixels.len()])
}

/// Mean and standard error of `value(seed)` over the seeds `0..seeds`.
pub fn mean_over_seeds(seeds: u64, value: impl FnMut(u64) -> f64) -> (f64, f64) {
    let v: Vec<f64> = (0..seeds).map(value).collect();
    mean_se(&v)
}

/// How the mean of `seeds` renders agrees with an image they are unbiased for: per pixel
/// (channel mean), `render(seed)` is accumulated and the mean's squared z-score against
/// `exact` taken with the standard error of the seeds; a pixel without spread (evaluated
/// exactly) must equal `exact`. Returns the noisy pixels, their mean z² (Student t with
/// `seeds − 1` degrees of freedom: about `(s − 1)/(s − 3)`) and the z of the image's sum.
fn seed_agreement(
    exact: &Image,
    seeds: u64,
    mut render: impl FnMut(u64) -> Image,
) -> (usize, f64, f64) {
    let n = exact.pixels.len();
    let (mut sum, mut sq) = (vec![0.0f64; n], vec![0.0f64; n]);
    for seed in 0..seeds {
        for (i, p) in render(seed).pixels.iter().enumerate() {
            let v = f64::from(p.x + p.y + p.z) / 3.0;
            sum[i] += v;
            sq[i] += v * v;
        }
    }
    let k = seeds as f64;
    let (mut z2, mut count, mut dev, mut var) = (0.0, 0usize, 0.0, 0.0);
    for i in 0..n {
        let b = exact.pixels[i];
        let b = f64::from(b.x + b.y + b.z) / 3.0;
        let mean = sum[i] / k;
        let se2 = ((sq[i] / k - mean * mean).max(0.0) * k / (k - 1.0)) / k;
        if se2 <= 1e-14 * b.abs().max(1e-30) {
            // A pixel the cut evaluates exactly (every light a leaf of the cut, or none).
            assert!(
                (mean - b).abs() <= 1e-4 * b.abs() + 1e-9,
                "pixel {i}: {mean} vs {b}"
            );
            continue;
        }
        z2 += (mean - b) * (mean - b) / se2;
        dev += mean - b;
        var += se2;
        count += 1;
    }
    (count, z2 / count as f64, dev / var.sqrt())
}

/// Asserts that `render(seed)` over 24 seeds averages to `exact` ([`seed_agreement`]): over
/// half the pixels noisy, their mean z² below 1.5 (t₂₃: 23/21 ≈ 1.1) and the image-sum z
/// within ±4.
pub fn assert_unbiased(exact: &Image, render: impl FnMut(u64) -> Image) {
    let (count, mean_z2, total_z) = seed_agreement(exact, 24, render);
    let n = exact.pixels.len();
    eprintln!("{count} noisy pixels: mean z² {mean_z2:.3}, image-sum z {total_z:.2}");
    assert!(count > n / 2, "only {count} of {n} pixels are noisy");
    assert!(mean_z2 < 1.5, "mean z² {mean_z2}");
    assert!(total_z.abs() < 4.0, "image-sum z {total_z}");
}

/// A built-in Cornell variant, its walk of `paths` light paths (default settings) and
/// square gather settings without interleaving: what the tree gatherers are compared on.
pub fn tree_setup(
    name: &str,
    paths: u32,
    size: usize,
    passes: u32,
) -> (Scene, radiosity::VplSet, radiosity::gather::GatherSettings) {
    let scene = radiosity::scene::cornell::cornell_variant(name).unwrap();
    let cfg = radiosity::RenderConfig {
        walk: radiosity::WalkSettings {
            paths,
            ..Default::default()
        },
        ..Default::default()
    };
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let s = radiosity::gather::GatherSettings {
        width: size,
        height: size,
        passes,
        interleave: 1,
        ..Default::default()
    };
    (scene, vpls, s)
}

/// The default render configuration with walk and gather seed `seed`, at `size`².
pub fn seeded_config(seed: u64, size: usize) -> radiosity::RenderConfig {
    let mut cfg = radiosity::RenderConfig {
        seed,
        ..radiosity::RenderConfig::default()
    };
    cfg.gather.seed = seed;
    cfg.gather.width = size;
    cfg.gather.height = size;
    cfg
}
