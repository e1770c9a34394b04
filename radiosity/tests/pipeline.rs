//! The default pipeline — interleaved sampling (3×3) with its geometry-aware filter, the
//! geometry-term clamp at 10/D², Kollig–Keller bias compensation, 64 passes, the default
//! randomised Sobol walk — against the independent path tracer, surface by surface: the
//! walls, the floor, the ceiling and each face of the two blocks. Error bars from independent
//! seeds (IR) and from the per-pixel variance (path tracer).

mod common;

use common::{masked_mean, mean_se, reference_mean_se};
use radiosity::gather;
use radiosity::metrics::luminaire_mask;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::{RenderConfig, Scene, cornell_box};

const SIZE: usize = 32;
const SEEDS: u64 = 8;

/// Pixels (row-major) whose centre ray first hits a mesh named `prefix*`, outside the
/// luminaire and its border.
fn region(scene: &Scene, prefix: &str, keep: &[bool]) -> Vec<bool> {
    let frame = scene.camera().frame(SIZE, SIZE).unwrap();
    (0..SIZE * SIZE)
        .map(|i| {
            let r = frame.ray((i % SIZE) as f32 + 0.5, (i / SIZE) as f32 + 0.5);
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
        let (_, acc) = radiosity::render::render(&scene, &cfg).unwrap();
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

/// The known bias of interleaving at this size (default walk, 32²): per surface, measured
/// (8 seeds) between −0.8 % (tall block front) and +0.65 % ± 0.07 % (right wall), and
/// +0.23 % ± 0.04 % over the image. Not yet explained: a symmetric filter support and a
/// subset phase rotating with the pass each move it without removing it. The bounds are
/// the measured ones with margin, so that a larger bias still fails.
const KNOWN_SURFACE_BIAS: f64 = 0.011;
/// See [`KNOWN_SURFACE_BIAS`]: over the whole image.
const KNOWN_IMAGE_BIAS: f64 = 0.004;

/// Interleaving's filter against gathering every VPL at every pixel, on the same VPLs and
/// sub-pixel offsets: the paired difference has none of the walk's noise, so a bias of the
/// subsets or of the filter's blur shows at a fraction of a per cent.
#[test]
fn interleaving_bias_stays_within_its_measured_bound_on_every_surface() {
    let scene = cornell_box().unwrap();
    let keep = luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
    let masks: Vec<(String, Vec<bool>)> = surfaces()
        .into_iter()
        .map(|n| {
            let m = region(&scene, &n, &keep);
            (n, m)
        })
        .filter(|(_, m)| m.iter().filter(|&&b| b).count() >= 3)
        .collect();
    let mut diffs = vec![Vec::new(); masks.len()];
    for seed in 0..SEEDS {
        let mut cfg = RenderConfig {
            seed: 2000 + seed,
            ..RenderConfig::default()
        };
        cfg.gather.seed = 2000 + seed;
        cfg.gather.width = SIZE;
        cfg.gather.height = SIZE;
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
        if n < 50 {
            continue; // a few pixels, mostly crease pixels that gather every subset
        }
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
