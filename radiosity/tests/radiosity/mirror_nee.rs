//! Next-event estimation through planar mirrors (`radiosity::trace::mirror_images`) in the path tracer:
//! the same expectation as leaving the mirror-reflected luminaire to the continuation rays,
//! with far less variance where the luminaire's reflection lights the room; and the general
//! IR gather's virtual images of the luminaire VPLs against the path tracer.

use crate::common::{masked_mean, mean_se, reference_mean_se};
use glam::Vec3;
use radiosity::image::Image;
use radiosity::reference::{ReferenceImage, ReferenceSettings, path_trace};
use radiosity::scene::Scene;
use radiosity::trace::mirror_images::MirrorImages;
use rand::SeedableRng;
use rand::rngs::SmallRng;

fn mean3(v: Vec3) -> f64 {
    f64::from(v.x + v.y + v.z) / 3.0
}

/// The pixels whose camera ray first hits a Lambertian point that some luminaire point lights
/// via a mirror (64 image samples through the mirror images at the pixel centre) and that
/// cover no part of a luminaire.
fn reflection_mask(scene: &Scene, size: usize) -> Vec<bool> {
    let frame = scene.camera().frame(size, size).unwrap();
    let images = MirrorImages::new(scene);
    let mut rng = SmallRng::seed_from_u64(5);
    let mut mask = vec![false; size * size];
    for row in 0..size {
        for col in 0..size {
            // Pixels that cover part of the luminaire itself are left out: their box-filter
            // variance (lit or not) is the same for both estimators and would swamp the rest.
            let sees_light = (0..=4).any(|i| {
                (0..=4).any(|j| {
                    let ray = frame.ray(col as f32 + i as f32 / 4.0, row as f32 + j as f32 / 4.0);
                    scene
                        .intersect(&ray, f32::INFINITY)
                        .is_some_and(|h| scene.material(h.material).is_emissive())
                })
            });
            let ray = frame.ray(col as f32 + 0.5, row as f32 + 0.5);
            let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let mat = scene.material(hit.material);
            if sees_light || !mat.brdf().is_lambertian() {
                continue;
            }
            mask[row * size + col] = (0..64).any(|_| {
                images.sample(scene, hit.position, hit.normal, false, &mut rng) != Vec3::ZERO
            });
        }
    }
    mask
}

/// Mean over `mask` of the image and the standard error of that mean.
fn masked(r: &ReferenceImage, mask: &[bool]) -> (f64, f64, f64) {
    let pick = |im: &Image| -> Vec<f64> {
        im.pixels
            .iter()
            .zip(mask)
            .filter(|&(_, &m)| m)
            .map(|(p, _)| mean3(*p))
            .collect()
    };
    let m = pick(&r.mean);
    let v = pick(&r.variance);
    let n = m.len() as f64;
    let mean = m.iter().sum::<f64>() / n;
    // Channel means of independent pixels: var(mean3) ≤ mean of the channel variances.
    let se = (v.iter().sum::<f64>() / (n * n)).sqrt();
    // Mean per-pixel variance of one sample (variance of the mean × spp).
    let per_sample = v.iter().sum::<f64>() / n * f64::from(r.spp);
    (mean, se, per_sample)
}

#[test]
fn mirror_images_agree_with_continuation_rays_and_cut_variance() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-mirror").unwrap();
    let size = 32;
    let run = |mirror_nee: bool, spp: u32| {
        path_trace(
            &scene,
            &ReferenceSettings {
                width: size,
                height: size,
                spp,
                seed: 11,
                max_bounces: None,
                mirror_nee,
            },
            &|_| {},
        )
        .unwrap()
    };
    let old = run(false, 2048);
    let new = run(true, 512);
    let mask = reflection_mask(&scene, size);
    let all = vec![true; size * size];
    let rest: Vec<bool> = mask.iter().map(|&m| !m).collect();
    let lit = mask.iter().filter(|&&m| m).count();
    assert!(lit >= 10, "only {lit} pixels see the reflection");
    for (name, m) in [("image", &all), ("reflection", &mask), ("elsewhere", &rest)] {
        let (mo, so, vo) = masked(&old, m);
        let (mn, sn, vn) = masked(&new, m);
        let se = (so * so + sn * sn).sqrt();
        eprintln!(
            "{name} ({} px): continuation only {mo:.4} ± {so:.4}, with mirror images {mn:.4} ± {sn:.4} \
             (diff {:+.2}σ); per-sample variance {vo:.4} → {vn:.4}: {:.1}× lower",
            m.iter().filter(|&&b| b).count(),
            (mn - mo) / se,
            vo / vn
        );
        assert!((mn - mo).abs() < 4.0 * se, "{name}: {mn} vs {mo} ± {se}");
        if name == "reflection" {
            assert!(vo > 4.0 * vn, "variance {vo} → {vn}: not a large drop");
        }
    }
}

#[test]
fn scenes_without_mirrors_are_unchanged() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-glossy").unwrap();
    assert!(MirrorImages::new(&scene).is_empty());
    let run = |mirror_nee: bool| {
        path_trace(
            &scene,
            &ReferenceSettings {
                width: 6,
                height: 6,
                spp: 8,
                seed: 3,
                max_bounces: None,
                mirror_nee,
            },
            &|_| {},
        )
        .unwrap()
    };
    assert_eq!(run(true).mean.pixels, run(false).mean.pixels);
}

#[test]
fn the_mirror_box_has_mirror_triangles() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-mirror").unwrap();
    let images = MirrorImages::new(&scene);
    assert!(images.len() >= 10, "{} mirror triangles", images.len());
}

/// The IR render (general gather, luminaire VPLs' mirror images) of the mirror box.
fn ir_config(seed: u64, size: usize) -> radiosity::RenderConfig {
    radiosity::RenderConfig {
        walk: radiosity::WalkSettings {
            paths: 1024,
            max_bounces: None,
            absorption: None,
        },
        // i.i.d. paths: independent seeds give honest error bars.
        sequence: sampling::SequenceKind::Random,
        seed,
        gather: radiosity::GatherSettings {
            width: size,
            height: size,
            passes: 8,
            aa: radiosity::AntiAliasing::Hammersley,
            clamp: Some(radiosity::gather::DEFAULT_CLAMP),
            seed,
            vpl_range: None,
            compensate: true,
            interleave: 1,
        },
    }
}

#[test]
fn ir_mirror_images_match_the_path_tracer() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-mirror").unwrap();
    let size = 24;
    let k = 12;
    let mask = reflection_mask(&scene, size);
    let mut vals = Vec::new();
    let mut irs = Vec::new();
    for seed in 0..k {
        let (_, acc) =
            radiosity::pipeline::walk_and_gather(&scene, &ir_config(200 + seed, size)).unwrap();
        let im = acc.image();
        vals.push(masked_mean(&im, &mask));
        irs.push(im);
    }
    let r = path_trace(
        &scene,
        &ReferenceSettings {
            width: size,
            height: size,
            spp: 2048,
            seed: 21,
            max_bounces: None,
            mirror_nee: true,
        },
        &|_| {},
    )
    .unwrap();
    let (ir, se_ir) = mean_se(&vals);
    let (pt, se_pt) = reference_mean_se(&r, &mask);
    let se = (se_ir * se_ir + se_pt * se_pt).sqrt();
    // Per-pixel relative RMSE of one walk over the reflection pixels (speckle shows here).
    let (mut e2, mut p2) = (0.0f64, 0.0f64);
    for im in &irs {
        for ((a, b), &m) in im.pixels.iter().zip(&r.mean.pixels).zip(&mask) {
            if m {
                e2 += (mean3(*a) - mean3(*b)).powi(2);
                p2 += mean3(*b).powi(2);
            }
        }
    }
    let rmse = (e2 / p2).sqrt();
    eprintln!(
        "reflection pixels: IR {ir:.4} ± {se_ir:.4}, PT {pt:.4} ± {se_pt:.4} ({:+.2}σ); \
         one walk's relative RMSE {:.1}%",
        (ir - pt) / se,
        100.0 * rmse
    );
    // IR is darker here than the path tracer: −5.6 % ± 0.8 % when the light that needs two
    // mirror detours (luminaire → mirror → floor → mirror → x) was missing, −3.8 % ± 0.7 %
    // since the caustic photons carry it; what is left is not traced (the photon density
    // estimate's blur next to the block), so the bias is bounded, not tested to zero.
    let rel = (ir - pt) / pt;
    assert!(se / pt < 0.03, "test too weak: relative se {}", se / pt);
    assert!(
        rel > -0.09 && rel < 4.0 * se / pt,
        "IR {ir} vs PT {pt} ± {se}: {rel:+.4}"
    );
    // Without the images one walk's error here is ~150 % (speckles).
    assert!(rmse < 0.2, "relative RMSE {rmse}");
}
