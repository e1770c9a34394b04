//! The GPU gather with the CPU's bias compensation: the sum of the two parts is the
//! compensated render of the CPU, up to the shadow maps' error, and the light the clamp
//! removes is added back (without it the GPU image is the clamp's bias too dark).
//!
//! Like `gpu.rs`, these tests need an adapter: under CI (`CI=true`) a missing one is a
//! failure, elsewhere they skip, saying so.

use radiosity::gather::gpu::GpuGather;
use radiosity::gather::gpu::compensated::GpuCompensatedGather;
use radiosity::gather::{self, Gatherer};
use radiosity::reference::metrics;
use radiosity::{GatherSettings, RenderConfig, cornell_box};

fn gatherer() -> Option<GpuCompensatedGather> {
    crate::common::gpu::unless_no_adapter(GpuGather::new(Default::default()))
        .map(GpuCompensatedGather::new)
}

/// Measured on lavapipe: 0.66 % relative RMSE from the CPU's compensated image of the same
/// VPLs outside the luminaire (64², 16 passes, 3×3 interleaving, 4096 paths; `ir render
/// --backend gpu` against `ir render`), the shadow maps' error.
const RMSE_MEASURED: f64 = 0.0066;

#[test]
fn gpu_with_cpu_compensation_is_the_cpus_compensated_render() {
    let Some(mut g) = gatherer() else { return };
    let scene = cornell_box().unwrap();
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 1024;
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let s = GatherSettings {
        width: 48,
        height: 48,
        passes: 16,
        ..GatherSettings::default()
    };
    assert!(s.compensate && s.clamp.is_some() && s.interleave == 3);
    let fitted = gather::fit(&g, &scene, &s).unwrap();
    assert!(fitted.notes.is_empty(), "{:?}", fitted.notes);
    let gpu = gather::run(&mut g, &scene, &vpls, &s, &|_| {}).unwrap();
    let cpu = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap();
    let plain = {
        let uncompensated = GatherSettings {
            compensate: false,
            ..s.clone()
        };
        gather::run(&mut g.gpu, &scene, &vpls, &uncompensated, &|_| {}).unwrap()
    };
    let times = g.part_times();
    assert_eq!(times.len(), 3, "{times:?}");

    // The compensation ran on the same pixels with the same rays: the energy it added back
    // is the CPU's, to rounding, and restores nearly all the clamp removed.
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(gpu.compensated_energy, cpu.compensated_energy) < 1e-9);
    assert!(
        gpu.compensated_fraction() > 0.9,
        "{}",
        gpu.compensated_fraction()
    );
    assert!(gpu.settings.unwrap().compensate);

    let mask = metrics::luminaire_mask(&scene, 48, 48, 1).unwrap();
    let (gi, ci, pi) = (gpu.image(), cpu.image(), plain.image());
    let rmse = metrics::relative_rmse(&gi, &ci, Some(&mask)).unwrap();
    let rmse_plain = metrics::relative_rmse(&pi, &ci, Some(&mask)).unwrap();
    let mean = |im: &radiosity::Image| -> f64 {
        (0..mask.len())
            .filter(|&i| mask[i])
            .map(|i| f64::from(im.pixels[i].x + im.pixels[i].y + im.pixels[i].z))
            .sum()
    };
    let (mg, mc, mp) = (mean(&gi), mean(&ci), mean(&pi));
    eprintln!(
        "GPU + compensation vs CPU: RMSE {:.3} %, mean {:.4}; uncompensated GPU: RMSE {:.3} %, \
         mean {:.4}; parts {times:?}",
        100.0 * rmse,
        mg / mc,
        100.0 * rmse_plain,
        mp / mc
    );
    // The shadow maps' error, with a margin for another rasteriser; without the compensation
    // the image is darker by the share the clamp removed.
    assert!(rmse < 2.0 * RMSE_MEASURED, "{rmse}");
    assert!(rel(mg, mc) < 0.01, "mean ratio {}", mg / mc);
    assert!(
        mp / mc < 0.97 && rmse_plain > 3.0 * rmse,
        "{} {rmse_plain}",
        mp / mc
    );
}

#[test]
fn the_time_studys_gpu_series_is_the_compensated_cpu_series() {
    // `ir converge --study time --gpu` times the GPU backend's defaults: with the CPU's
    // compensation beside it, its image is the CPU series' to the shadow maps' error, so
    // their means agree within 2.5 % (measured at 24²: 0.990), where the uncompensated GPU
    // image is the clamp's ~9 % darker (`gpu_with_cpu_compensation_is_…` above).
    if crate::common::gpu::unless_no_adapter(GpuGather::new(Default::default())).is_none() {
        return;
    }
    use radiosity::convergence::images::TimeStudy;
    let study = TimeStudy {
        width: 24,
        height: 24,
        paths: vec![1024],
        spp: vec![1],
        reference_spp: 64,
        gpu_paths: vec![1024],
        ..TimeStudy::quick()
    };
    let rows = study.run(None).unwrap();
    let estimate = |series: &str| {
        let r: Vec<_> = rows
            .iter()
            .filter(|r| r.sequence == series && r.case == "all")
            .collect();
        assert_eq!(r.len(), 1, "{series}");
        r[0].estimate
    };
    let (gpu, cpu) = (estimate("ir-gpu"), estimate("ir-cpu"));
    eprintln!(
        "time study at 24²: ir-gpu mean / ir-cpu mean = {:.4}",
        gpu / cpu
    );
    assert!((gpu / cpu - 1.0).abs() < 0.025, "{gpu} against {cpu}");
}
