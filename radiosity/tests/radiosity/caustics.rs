//! The caustic photons: light through a glass slab onto a floor against its closed form
//! (Fresnel transmission with every internal reflection, each ray displaced by the slab), the
//! aimed emission of the photon walk against plain cosine emission, and the glass box's
//! default render against its stored path-traced reference.

use crate::common::{default_settings, mean_se, stored_reference};
use radiosity::glam::{Vec2, Vec3};
use radiosity::pipeline::render;
use radiosity::reference::metrics::{luminaire_mask, relative_rmse_debiased};
use radiosity::scene::dielectric::fresnel;
use radiosity::scene::geometry::Ray;
use radiosity::vpl::emission_aim::EmissionAim;
use radiosity::{Camera, Material, Scene, SceneBuilder};
use std::f64::consts::PI;

/// Height of the luminaire (a 1 × 1 square centred over the origin, facing down), the slab's
/// lower face and its thickness; the floor and the slab are 6 × 6.
const LIGHT_Y: f64 = 1.0;
const SLAB_Y: f64 = 0.4;
const SLAB_T: f64 = 0.1;
const IOR: f32 = 1.5;
const FLOOR_RHO: f32 = 0.5;

/// A quad of the four corners at height `y` (x, z in ±`half`), facing up or down.
fn square(y: f64, half: f64, up: bool) -> [Vec3; 4] {
    let (y, h) = (y as f32, half as f32);
    let q = [
        Vec3::new(-h, y, -h),
        Vec3::new(-h, y, h),
        Vec3::new(h, y, h),
        Vec3::new(h, y, -h),
    ];
    // (q1 − q0) × (q2 − q0) points +y for this order.
    if up { q } else { [q[3], q[2], q[1], q[0]] }
}

fn slab_scene() -> Scene {
    let mut b = SceneBuilder::new();
    let floor = b.material(Material::diffuse("floor", Vec3::splat(FLOOR_RHO)));
    let light = b.material(Material::emissive("light", Vec3::ZERO, Vec3::ONE));
    let glass = b.material(Material::glass("glass", IOR));
    b.quad("floor", square(0.0, 3.0, true), floor);
    b.quad("light", square(LIGHT_Y, 0.5, false), light);
    // Faces point out of the glass: down below, up on top.
    b.quad("slab_bottom", square(SLAB_Y, 3.0, false), glass);
    b.quad("slab_top", square(SLAB_Y + SLAB_T, 3.0, true), glass);
    b.camera(Camera::new(Vec3::new(0.0, 0.3, 0.0), -Vec3::Y, Vec3::Z, 30.0).unwrap());
    b.build().unwrap()
}

/// The angle (of 2π) of the circle of radius `r` around `(cx, cz)` that lies inside the
/// square |x|, |z| ≤ 0.5: 2π less the union of the arcs beyond each edge.
fn angle_inside(cx: f64, cz: f64, r: f64) -> f64 {
    let mut arcs: Vec<(f64, f64)> = Vec::new();
    // Edge at distance d from the centre, in direction `towards`: the arc |φ − towards| < acos(d/r).
    for (d, towards) in [
        (0.5 - cx, 0.0),
        (0.5 + cx, PI),
        (0.5 - cz, PI / 2.0),
        (0.5 + cz, -PI / 2.0),
    ] {
        if d < r {
            let w = (d / r).acos();
            // The arc in pieces within [0, 2π).
            let a = (towards - w).rem_euclid(2.0 * PI);
            let b = a + 2.0 * w;
            if b <= 2.0 * PI {
                arcs.push((a, b));
            } else {
                arcs.push((a, 2.0 * PI));
                arcs.push((0.0, b - 2.0 * PI));
            }
        }
    }
    arcs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut outside, mut end) = (0.0, f64::NEG_INFINITY);
    for (a, b) in arcs {
        if a > end {
            outside += b - a;
            end = b;
        } else if b > end {
            outside += b - end;
            end = b;
        }
    }
    2.0 * PI - outside
}

/// The floor's radiance at `(x, z)`: `ρ/π · E`, `E` the irradiance through the slab, the sum
/// over the rays that cross the slab `2k + 1` times, `(1 − R)² R^{2k}` of the light each
/// (unpolarised Fresnel, as the renderer's dielectric), displaced sideways by `t·tan θ'` per
/// crossing; a direction at angle θ from the vertical reaches the luminaire if the displaced
/// ray meets the square. Midpoint rule in θ; exact in the azimuth.
fn floor_radiance(x: f64, z: f64) -> f64 {
    let n = 20_000;
    let dt = (PI / 2.0) / n as f64;
    let mut e = 0.0;
    for i in 0..n {
        let theta = (i as f64 + 0.5) * dt;
        let (s, c) = theta.sin_cos();
        let r = f64::from(fresnel(c as f32, IOR));
        let sin_in = s / f64::from(IOR);
        let tan_in = sin_in / (1.0 - sin_in * sin_in).sqrt();
        let mut t_k = (1.0 - r) * (1.0 - r);
        for k in 0..8 {
            let offset = (LIGHT_Y - SLAB_T) * theta.tan() + (2 * k + 1) as f64 * SLAB_T * tan_in;
            e += t_k * c * s * dt * angle_inside(x, z, offset);
            t_k *= r * r;
        }
    }
    f64::from(FLOOR_RHO) / PI * e
}

#[test]
fn the_quadrature_of_the_slab_reduces_to_the_form_factor_without_glass() {
    // With R = 0 and no displacement the same azimuth integral gives the irradiance of the
    // unit-radiance square seen from height h below its centre: four corner rectangles of
    // ½ × ½, E = 2·Σ X/√(1+X²)·atan(X/√(1+X²)) over the two sides, X = ½/h (the rectangle
    // form factor, e.g. Howell's catalogue, times π).
    for h in [0.3, 1.0, 2.5] {
        let x: f64 = 0.5 / h;
        let q = (1.0 + x * x).sqrt();
        let exact = 2.0 * 2.0 * x / q * (x / q).atan();
        let m = 40_000;
        let dt = (PI / 2.0) / m as f64;
        let mut e = 0.0;
        for i in 0..m {
            let theta = (i as f64 + 0.5) * dt;
            e += theta.cos() * theta.sin() * dt * angle_inside(0.0, 0.0, h * theta.tan());
        }
        assert!((e - exact).abs() < 1e-4 * exact, "h {h}: {e} vs {exact}");
    }
}

#[test]
fn light_through_a_glass_slab_matches_its_closed_form() {
    let scene = slab_scene();
    let size = 16;
    // Where each pixel centre's ray meets the floor.
    let frame = scene.camera().frame(size, size).unwrap();
    let mut exact = 0.0;
    for row in 0..size {
        for col in 0..size {
            let ray: Ray = frame.ray(col as f32 + 0.5, row as f32 + 0.5);
            let t = -ray.origin.y / ray.dir.y;
            let p = ray.origin + ray.dir * t;
            exact += floor_radiance(f64::from(p.x), f64::from(p.z));
        }
    }
    exact /= (size * size) as f64;
    let means: Vec<f64> = (0..6)
        .map(|seed| {
            let mut settings = default_settings(size, seed);
            // The slab's direct light only: the floor's light reflected back by the slab
            // would be a second bounce.
            settings.config.walk.max_bounces = Some(0);
            let im = render(&scene, &settings, &()).unwrap().accumulation.image();
            im.pixels.iter().map(|p| f64::from(p.x)).sum::<f64>() / im.pixels.len() as f64
        })
        .collect();
    let (m, se) = mean_se(&means);
    eprintln!(
        "glass slab: IR {m:.5} ± {se:.5}, closed form {exact:.5} ({:+.3} %)",
        100.0 * (m / exact - 1.0)
    );
    assert!(se < 0.005 * exact, "too weak: se {se}");
    // Measured −0.64 % ± 0.29 %; 0.5 % is allowed for the density estimate's blur.
    assert!(
        (m - exact).abs() < 4.0 * se + 0.005 * exact,
        "{m} ± {se} vs {exact}"
    );
}

#[test]
fn aimed_photon_emission_keeps_the_light_that_leaves_towards_the_sphere() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
    let aim = EmissionAim::new(&scene).unwrap();
    let (x, n) = (Vec3::new(278.0, 548.7, 279.5), -Vec3::Y);
    let hits_sphere = |d: Vec3| {
        scene
            .intersect(&Ray::new(x + n * 0.01, d), f32::INFINITY)
            .is_some_and(|h| scene.triangle_mesh_name(h.triangle as usize) == "glass_sphere")
    };
    let k = 1u32 << 18;
    let seq = sampling::build_sequence(
        sampling::SequenceKind::OwenSobol,
        2,
        &sampling::SequenceOptions {
            seed: 3,
            skip: 0,
            count: Some(u64::from(k)),
        },
    )
    .unwrap();
    let (mut aimed, mut aimed2, mut total, mut plain, mut plain2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let frame = radiosity::scene::geometry::Frame::from_normal(n);
    for i in 0..u64::from(k) {
        let u = Vec2::new(seq.sample_f32(i, 0), seq.sample_f32(i, 1));
        if let Some((d, factor)) = aim.sample(x, n, u) {
            let f = f64::from(factor);
            total += f;
            if hits_sphere(d) {
                aimed += f;
                aimed2 += f * f;
            }
        }
        let d = frame.to_world(sampling::warp::cosine_hemisphere_f32(u));
        if hits_sphere(d) {
            plain += 1.0;
            plain2 += 1.0;
        }
    }
    let kf = f64::from(k);
    let se = |s: f64, s2: f64| ((s2 / kf - (s / kf).powi(2)) / kf).sqrt();
    let (a, p) = (aimed / kf, plain / kf);
    let (sa, sp) = (se(aimed, aimed2), se(plain, plain2));
    eprintln!("light towards the sphere: aimed {a:.5} ± {sa:.5}, cosine {p:.5} ± {sp:.5}");
    // The aimed walk sends many more paths there, each carrying less (measured: a standard
    // error 2.6 times smaller).
    assert!(sa < 0.5 * sp, "{sa} vs {sp}");
    assert!(
        (a - p).abs() < 4.0 * (sa * sa + sp * sp).sqrt(),
        "{a} vs {p}"
    );
    // The weights keep the whole emitted flux: E[(cos/π)/pdf] = 1.
    assert!((total / kf - 1.0).abs() < 0.01, "{}", total / kf);
}

#[test]
fn the_glass_box_default_render_is_within_its_bound_of_the_path_tracer() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
    let (reference, variance) = stored_reference("scenes64/cornell-glass");
    let keep = luminaire_mask(&scene, 64, 64, 1).unwrap();
    let errors: Vec<f64> = (1..=2)
        .map(|seed| {
            let im = render(&scene, &default_settings(64, seed), &())
                .unwrap()
                .accumulation
                .image();
            relative_rmse_debiased(&im, &reference, &variance, Some(&keep))
                .unwrap()
                .0
        })
        .collect();
    eprintln!("cornell-glass at 64², default settings: errors {errors:?}");
    for e in errors {
        assert!(e < GLASS_BOX_BOUND, "{e}");
    }
}

/// The glass box's bound at 64² with the default settings (seeds 1–4 measured 5.4, 5.1, 6.7
/// and 4.7 % against an 8,192-spp reference; 21.7 % before the caustic photons): what is
/// left is the 64 camera samples per pixel on the sphere's edge, the caustic's edge and the
/// luminaire's images in the sphere.
const GLASS_BOX_BOUND: f64 = 0.075;
