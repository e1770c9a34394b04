//! Instant Radiosity benchmarks: BVH shadow-ray throughput, VPL generation (Phase 1) and a full
//! 256×256 Cornell box render (Phase 2) at 64, 256 and 1024 light paths.
//!
//! Run with `cargo bench --bench render`. Throughputs are reported per ray / per VPL·pixel.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use radiosity::scene::geometry::Ray;
use radiosity::{RenderConfig, cornell_box, gather};
use sampling::scramble::splitmix64;
use std::hint::black_box;

/// Random pairs of points on the Cornell box's surfaces (offset off them), as shadow rays:
/// the same population of rays the gather phase traces.
fn shadow_rays(n: usize) -> Vec<Ray> {
    let scene = cornell_box().expect("built-in scene");
    let mut state = 1u64;
    // A counter-based uniform stream (the root package has no rand dependency).
    let mut uniform = move || {
        state += 1;
        (splitmix64(state) >> 40) as f32 / (1u64 << 24) as f32
    };
    let cam = scene.camera().frame(256, 256).expect("frame");
    let mut pts = Vec::new();
    while pts.len() < 2 * n {
        let r = cam.ray(uniform() * 256.0, uniform() * 256.0);
        if let Some(h) = scene.intersect(&r, f32::INFINITY) {
            pts.push(h.position + h.normal * scene.ray_epsilon());
        }
    }
    pts.chunks_exact(2)
        .map(|p| Ray::new(p[0], p[1] - p[0]))
        .collect()
}

fn bench_bvh(c: &mut Criterion) {
    let scene = cornell_box().expect("built-in scene");
    let rays = shadow_rays(4096);
    let mut g = c.benchmark_group("bvh");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function("shadow_rays_cornell", |b| {
        b.iter(|| {
            rays.iter()
                .filter(|r| scene.occluded(black_box(r), 1.0))
                .count()
        })
    });
    g.bench_function("closest_hit_cornell", |b| {
        b.iter(|| {
            rays.iter()
                .filter_map(|r| {
                    scene.intersect(
                        black_box(&Ray::new(r.origin, r.dir.normalize())),
                        f32::INFINITY,
                    )
                })
                .count()
        })
    });
    g.finish();
}

fn bench_walk(c: &mut Criterion) {
    let scene = cornell_box().expect("built-in scene");
    let mut g = c.benchmark_group("vpl_generation");
    for paths in [1024u32, 4096] {
        let mut cfg = RenderConfig::default();
        cfg.walk.paths = paths;
        g.throughput(Throughput::Elements(u64::from(paths)));
        g.bench_with_input(BenchmarkId::new("cornell_paths", paths), &cfg, |b, cfg| {
            b.iter(|| radiosity::walk(&scene, cfg).expect("walk").vpls.len())
        });
    }
    g.finish();
}

fn bench_render(c: &mut Criterion) {
    let scene = cornell_box().expect("built-in scene");
    let mut g = c.benchmark_group("render_256");
    g.sample_size(10);
    for paths in [64u32, 256, 1024] {
        let mut cfg = RenderConfig::default();
        cfg.walk.paths = paths;
        cfg.gather.width = 256;
        cfg.gather.height = 256;
        let vpls = radiosity::walk(&scene, &cfg).expect("walk");
        // Throughput in VPL·pixels, so the report reads as the cost per VPL·pixel.
        g.throughput(Throughput::Elements(vpls.vpls.len() as u64 * 256 * 256));
        g.bench_with_input(BenchmarkId::new("cornell_paths", paths), &cfg, |b, cfg| {
            b.iter(|| {
                gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})
                    .expect("gather")
                    .shadow_rays
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's HTML plots need fonts this machine lacks.
    config = Criterion::default().without_plots();
    targets = bench_bvh, bench_walk, bench_render
}
criterion_main!(benches);
