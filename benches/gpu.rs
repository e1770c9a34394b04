//! VPL passes per second of the GPU gather (wgpu; lavapipe on machines without a GPU) against
//! the CPU gather, on the Cornell box at 256×256 and 512×512 and on the glossy box at 256×256,
//! in the same run.
//!
//! Run with `cargo bench --bench gpu`. Throughput is per VPL (one shadow map and one shaded
//! contribution per pixel each, or per n² pixels with interleaving). Both backends render the same VPL set with compensation off.
//! Without any GPU adapter the GPU half is skipped with a message.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use radiosity::gather::LambertianGather;
use radiosity::gather::gpu::GpuGather;
use radiosity::gpu::GpuSettings;
use radiosity::{GatherSettings, RenderConfig, cornell_box, gather};

fn bench(c: &mut Criterion) {
    let scene = cornell_box().expect("built-in scene");
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 1024;
    let vpls = radiosity::walk(&scene, &cfg).expect("walk");
    let n = vpls.vpls.len() as u64;
    let mut gpu = match GpuGather::new(GpuSettings::default()) {
        Ok(g) => {
            eprintln!("gpu bench adapter: {}", g.gpu().adapter());
            Some(g)
        }
        Err(e) => {
            eprintln!("gpu bench SKIPPED: {e}");
            None
        }
    };
    for size in [256usize, 512] {
        let mut g = c.benchmark_group(format!("vpl_passes_{size}"));
        g.sample_size(10);
        g.throughput(Throughput::Elements(n));
        // Interleaving off (every pixel gathers every VPL) and 3×3 (the default).
        for il in [1u32, 3] {
            let s = GatherSettings {
                width: size,
                height: size,
                passes: 16,
                compensate: false,
                interleave: il,
                ..GatherSettings::default()
            };
            if let Some(gpu) = gpu.as_mut() {
                g.bench_function(BenchmarkId::new(format!("gpu_interleave{il}"), n), |b| {
                    b.iter(|| gather::run(gpu, &scene, &vpls, &s, &|_| {}).expect("gpu gather"))
                });
                // The compute fallback of adapters without FLOAT32_BLENDABLE, forced.
                if il == 3 && size == 256 {
                    gpu.settings.compute_accumulation = true;
                    g.bench_function(BenchmarkId::new("gpu_compute_interleave3", n), |b| {
                        b.iter(|| gather::run(gpu, &scene, &vpls, &s, &|_| {}).expect("gpu gather"))
                    });
                    gpu.settings.compute_accumulation = false;
                }
            }
            g.bench_function(BenchmarkId::new(format!("cpu_interleave{il}"), n), |b| {
                b.iter(|| {
                    gather::run(&mut LambertianGather, &scene, &vpls, &s, &|_| {})
                        .expect("cpu gather")
                })
            });
        }
        g.finish();
    }
    glossy(c, gpu.as_mut());
}

/// The glossy box at 256² (no interleaving: its filter is for diffuse light), the GPU's
/// general shading loop against the CPU's general gatherer, the same VPLs.
fn glossy(c: &mut Criterion, gpu: Option<&mut GpuGather>) {
    let scene =
        radiosity::scene::cornell::cornell_variant("cornell-glossy").expect("built-in scene");
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = 1024;
    let vpls = radiosity::walk(&scene, &cfg).expect("walk");
    let mut g = c.benchmark_group("vpl_passes_glossy_256");
    g.sample_size(10);
    g.throughput(Throughput::Elements(vpls.vpls.len() as u64));
    let s = GatherSettings {
        width: 256,
        height: 256,
        passes: 16,
        compensate: false,
        interleave: 1,
        ..GatherSettings::default()
    };
    if let Some(gpu) = gpu {
        g.bench_function("gpu", |b| {
            b.iter(|| gather::run(gpu, &scene, &vpls, &s, &|_| {}).expect("gpu gather"))
        });
    }
    g.bench_function("cpu", |b| {
        b.iter(|| gather::cpu(&scene, &vpls, &s, &|_| {}).expect("cpu gather"))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
