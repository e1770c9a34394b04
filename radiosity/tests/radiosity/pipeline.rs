//! The default pipeline — interleaved sampling (3×3) with its geometry-aware filter, the
//! geometry-term clamp at 10/D², Kollig–Keller bias compensation, 64 passes, the default
//! randomised Sobol walk — against the independent path tracer, surface by surface: the
//! walls, the floor, the ceiling and each face of the two blocks. Error bars from independent
//! seeds (IR) and from the per-pixel variance (path tracer).

use crate::common::{masked_mean, mean_se, reference_mean_se};
use radiosity::gather;
use radiosity::reference::metrics::luminaire_mask;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::{RenderConfig, Scene, cornell_box};

const SIZE: usize = 32;
const SEEDS: u64 = 8;

/// Pixels (row-major) whose centre ray first hits a mesh named `prefix*`, outside the
/// luminaire and its border.
fn region(scene: &Scene, prefix: &str, keep: &[bool]) -> Vec<bool> {
    region_at(scene, prefix, keep, SIZE)
}

/// [`region`] at `size`².
fn region_at(scene: &Scene, prefix: &str, keep: &[bool], size: usize) -> Vec<bool> {
    let frame = scene.camera().frame(size, size).unwrap();
    (0..size * size)
        .map(|i| {
            let r = frame.ray((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
            keep[i]
                && scene.intersect(&r, f32::INFINITY).is_some_and(|h| {
                    scene
                        .triangle_mesh_name(h.triangle as usize)
                        .starts_with(prefix)
                })
        })
        .collect()
}

#[test]
fn default_pipeline_agrees_with_the_path_tracer_on_every_surface() {
    let scene = cornell_box().unwrap();
    let mut irs = Vec::new();
    let mut compensated = Vec::new();
    for seed in 0..SEEDS {
        let mut cfg = RenderConfig {
            seed: 1000 + seed,
            ..RenderConfig::default()
        };
        cfg.gather.seed = 1000 + seed;
        cfg.gather.width = SIZE;
        cfg.gather.height = SIZE;
        let (_, acc) = radiosity::pipeline::walk_and_gather(&scene, &cfg).unwrap();
        assert!(acc.clamped_energy > 0.0 && acc.compensated_energy > 0.0);
        compensated.push(acc.compensated_fraction());
        irs.push(acc.image());
    }
    let d = radiosity::gather::GatherSettings::default();
    assert_eq!(
        (d.interleave, d.clamp, d.compensate, d.passes),
        (3, Some(10.0), true, 64),
        "the defaults this test is about"
    );
    let r = path_trace(
        &scene,
        &ReferenceSettings {
            width: SIZE,
            height: SIZE,
            spp: 2048,
            seed: 4242,
            max_bounces: None,
            mirror_nee: true,
        },
        &|_| {},
    )
    .unwrap();
    let keep = luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
    let surfaces = surfaces();
    let mut worst = 0.0f64;
    for name in &surfaces {
        let mask = region(&scene, name, &keep);
        let n = mask.iter().filter(|&&b| b).count();
        if n == 0 {
            eprintln!("{name}: not visible at {SIZE}²");
            continue;
        }
        let vals: Vec<f64> = irs.iter().map(|im| masked_mean(im, &mask)).collect();
        let (ir, se_ir) = mean_se(&vals);
        let (pt, se_pt) = reference_mean_se(&r, &mask);
        let se = (se_ir * se_ir + se_pt * se_pt).sqrt();
        let z = (ir - pt) / se;
        worst = worst.max(z.abs());
        let label = if name.is_empty() { "image" } else { name };
        eprintln!(
            "{label:>18} ({n:>3} px): IR {ir:.5} ± {se_ir:.5}, PT {pt:.5} ± {se_pt:.5}: \
             {:+.2} % ({z:+.2}σ)",
            100.0 * (ir - pt) / pt
        );
        assert!(
            z.abs() < 3.0,
            "{label}: IR {ir} vs PT {pt}, {z:+.2}σ (σ = {se})"
        );
    }
    let (cm, cse) = mean_se(&compensated);
    eprintln!("worst |z| = {worst:.2}; compensated / clamped energy {cm:.4} ± {cse:.4}");
    // The compensation restores the clamped light: its Monte Carlo estimate of it, over the
    // clamped energy the render reports, is 1 in expectation.
    assert!(
        (cm - 1.0).abs() < 3.0 * cse,
        "compensated / clamped energy {cm} ± {cse}"
    );
}

/// The surfaces of the box, and the whole image (empty prefix).
fn surfaces() -> Vec<String> {
    let mut s: Vec<String> = ["floor", "ceiling", "back_wall", "left_wall", "right_wall"]
        .map(String::from)
        .to_vec();
    for block in ["short_block", "tall_block"] {
        s.push(format!("{block}_top"));
        for k in 1..=4 {
            s.push(format!("{block}_side_{k}"));
        }
    }
    s.push(String::new());
    s
}

/// Pixels in `keep` whose 3×3 neighbourhood (centre hits) lies wholly on one mesh's plane.
fn interior_pixels(scene: &Scene, keep: &[bool], size: usize) -> Vec<bool> {
    let frame = scene.camera().frame(size, size).unwrap();
    let hits: Vec<_> = (0..size * size)
        .map(|i| {
            let r = frame.ray((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
            scene.intersect(&r, f32::INFINITY)
        })
        .collect();
    (0..size * size)
        .map(|i| {
            let (x, y) = (i % size, i / size);
            let Some(h) = hits[i] else { return false };
            if !keep[i] || x == 0 || y == 0 || x + 1 == size || y + 1 == size {
                return false;
            }
            let mesh = scene.triangle_mesh_name(h.triangle as usize);
            (y - 1..=y + 1).all(|r| {
                (x - 1..=x + 1).all(|c| {
                    hits[r * size + c].is_some_and(|g| {
                        keep[r * size + c]
                            && scene.triangle_mesh_name(g.triangle as usize) == mesh
                            && g.normal.dot(h.normal) > 0.99
                    })
                })
            })
        })
        .collect()
}

/// The known bias of interleaving at 32² (default walk, 8 seeds), per surface: at most
/// +0.48 % ± 0.08 % (left wall); over the image +0.18 % ± 0.03 %, over the pixels whose 3×3
/// neighbourhood lies on one plane +0.27 % ± 0.013 %. It is what is left of the filter's
/// averaging once only the shadowed part of the VPL light is averaged, and that to second
/// order (`gather::interleave`): mostly the compensation's, which the box alone averages (it
/// is noisy, and at 32² it changes fast across a 3×3 support; without it the interior is at
/// −0.000 % ± 0.018 %, and the blur shrinks as the support's square, 64× at 256²). Averaging
/// the whole irradiance left −1.1 % ± 0.04 % over those interior pixels (a concave irradiance,
/// brightest mid-wall, averaged down) and +0.65 % on the right wall. The bounds are the
/// measured ones with margin, so that a larger bias still fails.
const KNOWN_SURFACE_BIAS: f64 = 0.007;
/// See [`KNOWN_SURFACE_BIAS`]: over the whole image.
const KNOWN_IMAGE_BIAS: f64 = 0.003;
/// See [`KNOWN_SURFACE_BIAS`]: over the pixels whose neighbourhood lies on one plane.
const KNOWN_INTERIOR_BIAS: f64 = 0.004;

/// Interleaving's filter against gathering every VPL at every pixel, on the same VPLs and
/// sub-pixel offsets: the paired difference has none of the walk's noise, so a bias of the
/// subsets or of the filter's blur shows at a fraction of a per cent: within its measured
/// bounds on every surface, next to edges, over the image, and where the whole support lies
/// on one plane (where averaging the whole irradiance left a bias of nearly three times the
/// bound).
#[test]
fn interleaving_bias_stays_within_its_measured_bound_on_every_surface() {
    let size: usize = std::env::var("IR_INTERLEAVE_BIAS_SIZE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(SIZE);
    let seeds = if size == SIZE { SEEDS } else { 4 };
    let scene = cornell_box().unwrap();
    let keep = luminaire_mask(&scene, size, size, 1).unwrap();
    let mut masks: Vec<(String, Vec<bool>)> = surfaces()
        .into_iter()
        .map(|n| {
            let m = region_at(&scene, &n, &keep, size);
            (n, m)
        })
        .filter(|(_, m)| m.iter().filter(|&&b| b).count() >= 3)
        .collect();
    let interior = interior_pixels(&scene, &keep, size);
    let edge: Vec<bool> = interior.iter().zip(&keep).map(|(i, k)| *k && !*i).collect();
    masks.push(("interior".into(), interior));
    masks.push(("edge".into(), edge));
    let mut diffs = vec![Vec::new(); masks.len()];
    for seed in 0..seeds {
        let mut cfg = crate::common::seeded_config(2000 + seed, size);
        let vpls = radiosity::walk(&scene, &cfg).unwrap();
        let il3 = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})
            .unwrap()
            .image();
        cfg.gather.interleave = 1;
        let il1 = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})
            .unwrap()
            .image();
        for (i, (_, m)) in masks.iter().enumerate() {
            let b = masked_mean(&il1, m);
            diffs[i].push((masked_mean(&il3, m) - b) / b);
        }
    }
    for (i, (name, m)) in masks.iter().enumerate() {
        let (d, se) = mean_se(&diffs[i]);
        let label = if name.is_empty() { "image" } else { name };
        eprintln!(
            "{label:>18} ({:>3} px): interleave 3 vs 1 {:+.3} % ± {:.3} % ({:+.2}σ)",
            m.iter().filter(|&&b| b).count(),
            100.0 * d,
            100.0 * se,
            d / se
        );
        let n = m.iter().filter(|&&b| b).count();
        if size != SIZE || n < 50 {
            continue; // other sizes only report; a few pixels are mostly crease pixels
        }
        match name.as_str() {
            "interior" => assert!(
                d.abs() < KNOWN_INTERIOR_BIAS + 3.0 * se,
                "interior pixels: interleave 3 differs from 1 by {d:+.4} ± {se:.4}"
            ),
            _ => {
                let known = if name.is_empty() {
                    KNOWN_IMAGE_BIAS
                } else {
                    KNOWN_SURFACE_BIAS
                };
                assert!(se < 0.003, "{label}: too noisy to see a bias ({se})");
                assert!(
                    d.abs() < known + 3.0 * se,
                    "{label}: interleave 3 differs from 1 by {d:+.4} ± {se:.4} (known bias ≤ {known})"
                );
            }
        }
    }
}
