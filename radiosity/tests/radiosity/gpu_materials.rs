//! Glossy, mirror and glass scenes on the GPU. The shading pass evaluates the receiver's
//! modified-Phong lobe towards the camera and each VPL's own lobe towards the receiver
//! (delayed last BRDF evaluation), so the GPU image of a glossy box is the CPU's image of the
//! same VPLs up to the shadow maps' error; with the CPU's BRDF-sampled compensation added, it
//! is the CPU's compensated render. With mirrors or glass the rasteriser shades the first
//! hits and the CPU adds the light past the specular chains: the sum is again the CPU's
//! render. The GPU gatherer alone (no CPU share) refuses mirrors and glass.
//!
//! Like `gpu.rs`, these tests need an adapter: under CI (`CI=true`) a missing one is a
//! failure, elsewhere they skip, saying so.

use crate::common::gpu::{settings, unless_no_adapter, walk};
use radiosity::gather::gpu::GpuGather;
use radiosity::gather::gpu::compensated::GpuCompensatedGather;
use radiosity::gather::{self, Gatherer, GeneralGather, ShadeOptions};
use radiosity::reference::metrics;
use radiosity::scene::cornell::cornell_variant;
use radiosity::{Error, GatherSettings, Image, Scene, VplSet};

/// The bar for a GPU image against the CPU image of the same VPLs, outside the luminaire.
const RMSE_BAR: f64 = 0.03;

fn gpu() -> Option<GpuGather> {
    unless_no_adapter(GpuGather::new(Default::default()))
}

fn rmse(scene: &Scene, a: &Image, b: &Image) -> f64 {
    let mask = metrics::luminaire_mask(scene, a.width, a.height, 1).unwrap();
    metrics::relative_rmse(a, b, Some(&mask)).unwrap()
}

fn mean(im: &Image) -> f64 {
    im.pixels
        .iter()
        .map(|p| f64::from(p.x + p.y + p.z))
        .sum::<f64>()
}

/// The same VPLs without their glossy lobes (only their diffuse power).
fn without_vpl_lobes(vpls: &VplSet) -> VplSet {
    let mut v = vpls.clone();
    for p in &mut v.vpls {
        p.incident = glam::Vec3::ZERO;
    }
    v
}

#[test]
fn the_glossy_boxes_on_the_gpu_are_the_cpus_images_of_the_same_vpls() {
    let Some(mut g) = gpu() else { return };
    for name in ["cornell-glossy", "cornell-glossy-sharp"] {
        let scene = cornell_variant(name).unwrap();
        let vpls = walk(&scene, 1024);
        assert!(vpls.vpls.iter().any(|v| v.incident != glam::Vec3::ZERO));
        let s = settings(48, 48, 8);
        let fitted = gather::fit(&g, &scene, &s).unwrap();
        assert!(fitted.notes.is_empty(), "{:?}", fitted.notes);
        let gi = gather::run(&mut g, &scene, &vpls, &s, &|_| {})
            .unwrap()
            .image();
        let ci = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap().image();
        let e = rmse(&scene, &gi, &ci);
        // What the lobes carry, for scale: the CPU image without the VPLs' lobes (the
        // receiver's lobe is in both) differs from the whole image by this much.
        let flat = gather::cpu(&scene, &without_vpl_lobes(&vpls), &s, &|_| {})
            .unwrap()
            .image();
        let lobes = rmse(&scene, &flat, &ci);
        eprintln!(
            "{name}: GPU vs CPU {:.3} % (mean {:.4}); the VPL lobes' share {:.2} %",
            100.0 * e,
            mean(&gi) / mean(&ci),
            100.0 * lobes
        );
        assert!(e < RMSE_BAR, "{name}: {e}");
        assert!((mean(&gi) / mean(&ci) - 1.0).abs() < 0.01, "{name}");
        // The agreement is not the lobes' absence: they matter several times the GPU's error.
        assert!(lobes > 3.0 * e, "{name}: lobes {lobes} vs error {e}");
    }
}

#[test]
fn the_glossy_gpu_with_the_cpus_compensation_is_the_cpus_compensated_render() {
    let Some(gpu) = gpu() else { return };
    let mut g = GpuCompensatedGather::new(gpu);
    let scene = cornell_variant("cornell-glossy").unwrap();
    let vpls = walk(&scene, 1024);
    let asked = GatherSettings {
        width: 48,
        height: 48,
        passes: 8,
        ..GatherSettings::default()
    };
    assert!(asked.compensate && asked.clamp.is_some() && asked.interleave == 3);
    // Interleaving is turned off for a glossy scene, by the one rule every gatherer shares.
    let fitted = gather::fit(&g, &scene, &asked).unwrap();
    assert_eq!(fitted.settings.interleave, 1);
    assert!(fitted.notes.iter().any(|n| n.contains("glossy")));
    let s = fitted.settings;
    assert!(s.compensate);
    let gpu = gather::run(&mut g, &scene, &vpls, &s, &|_| {}).unwrap();
    let cpu = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap();
    // The compensation ran on the CPU with the general gatherer's rays and keys: the energy it
    // added back is the CPU's, to rounding.
    let rel = (gpu.compensated_energy / cpu.compensated_energy - 1.0).abs();
    assert!(cpu.compensated_energy > 0.0 && rel < 1e-9, "{rel}");
    assert_eq!(g.part_times().len(), 3);
    let (gi, ci) = (gpu.image(), cpu.image());
    let e = rmse(&scene, &gi, &ci);
    eprintln!(
        "compensated glossy GPU vs CPU: {:.3} %, mean {:.4}",
        100.0 * e,
        mean(&gi) / mean(&ci)
    );
    assert!(e < RMSE_BAR, "{e}");
    assert!((mean(&gi) / mean(&ci) - 1.0).abs() < 0.01);
}

#[test]
fn the_mirror_and_glass_boxes_on_the_gpu_with_the_cpus_chains_are_the_cpus_renders() {
    let Some(gpu) = gpu() else { return };
    let mut g = GpuCompensatedGather::new(gpu);
    for name in ["cornell-mirror", "cornell-glass"] {
        let scene = cornell_variant(name).unwrap();
        let vpls = walk(&scene, 512);
        for compensate in [false, true] {
            let s = GatherSettings {
                compensate,
                ..settings(48, 48, 8)
            };
            let fitted = gather::fit(&g, &scene, &s).unwrap();
            assert!(fitted.notes.is_empty(), "{:?}", fitted.notes);
            let gpu = gather::run(&mut g, &scene, &vpls, &s, &|_| {}).unwrap();
            let cpu = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap();
            let (gi, ci) = (gpu.image(), cpu.image());
            // What the chains carry, for scale: the first hits alone (the CPU without
            // specular chains) miss what the mirror or glass shows.
            let mut first_hits = GeneralGather {
                options: ShadeOptions {
                    specular_chains: false,
                    interleave: false,
                },
            };
            let fi = gather::run(&mut first_hits, &scene, &vpls, &s, &|_| {})
                .unwrap()
                .image();
            let chains = rmse(&scene, &fi, &ci);
            let e = rmse(&scene, &gi, &ci);
            assert!(chains > 3.0 * e, "{name}: chains {chains} vs error {e}");
            eprintln!(
                "{name}, compensation {compensate}: GPU + CPU chains vs CPU {:.3} %, mean {:.4} \
                 (chains' share {:.1} %); parts {:?}",
                100.0 * e,
                mean(&gi) / mean(&ci),
                100.0 * chains,
                g.part_times()
            );
            assert!(e < RMSE_BAR, "{name} {compensate}: {e}");
            assert!(
                (mean(&gi) / mean(&ci) - 1.0).abs() < 0.01,
                "{name} {compensate}"
            );
            let kept = (gpu.kept_energy / cpu.kept_energy - 1.0).abs();
            assert!(kept < 0.02, "{name}: kept energy off by {kept}");
        }
    }
}

#[test]
fn the_gpu_gatherer_alone_refuses_mirrors_and_glass() {
    let Some(g) = gpu() else { return };
    for name in ["cornell-mirror", "cornell-glass"] {
        let scene = cornell_variant(name).unwrap();
        let e = gather::fit(&g, &scene, &settings(8, 8, 1)).unwrap_err();
        assert!(
            matches!(
                e,
                Error::Unsupported {
                    gatherer: "gpu",
                    ..
                }
            ) && e.to_string().contains("mirror or glass"),
            "{name}: {e}"
        );
    }
}
