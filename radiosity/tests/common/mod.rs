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
    radiosity::builtin::scene(name)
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

/// The channel-mean radiance of `im` over all its pixels.
pub fn image_mean(im: &Image) -> f64 {
    masked_mean(im, &vec![true; im.pixels.len()])
}

/// Mean and standard error of `value(seed)` over the seeds `0..seeds`.
pub fn mean_over_seeds(seeds: u64, value: impl FnMut(u64) -> f64) -> (f64, f64) {
    let v: Vec<f64> = (0..seeds).map(value).collect();
    mean_se(&v)
}
