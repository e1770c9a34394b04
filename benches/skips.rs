//! What each skip of the renderer saves: the gather with and without it, 96×96, 512 light paths.
//!
//! * `lambertian_fast_path`: the Cornell box through [`radiosity::gather::LambertianGather`]
//!   (fast path) against [`radiosity::gather::GeneralGather`] (the glossy/mirror loop) — same
//!   image.
//! * `specular_chains`: the glossy box (no mirror) with mirror-chain tracing off (what the
//!   renderer does) and forced on — same image.
//! * `cull_facing`: a close-up of the floor, all VPLs against those left by the facing test.
//! * `cull_threshold`: the Cornell box, all VPLs against a 20 % relative threshold (the image
//!   loses the share of the light printed at the start).
//!
//! Run with `cargo bench --bench skips`.

use criterion::{Criterion, criterion_group, criterion_main};
use radiosity::gather;
use radiosity::gather::{GeneralGather, ShadeOptions};
use radiosity::glam::Vec3;
use radiosity::vpl::cull::{CullSettings, cull};
use radiosity::{Camera, RenderConfig, cornell_box};
use radiosity::{GatherSettings, Scene, VplSet};
use std::hint::black_box;

fn cfg() -> RenderConfig {
    let mut c = RenderConfig::default();
    c.walk.paths = 512;
    c.gather.width = 96;
    c.gather.height = 96;
    c.gather.passes = 16;
    // The general loop has no interleaving: compare like with like (the same image).
    c.gather.interleave = 1;
    c
}

/// The general gatherer with `options`.
fn gather_general(
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    options: &ShadeOptions,
) -> radiosity::Result<radiosity::Accumulation> {
    let mut g = GeneralGather { options: *options };
    gather::run(&mut g, scene, vpls, s, &|_| {})
}

fn bench_skips(c: &mut Criterion) {
    let cfg = cfg();
    let mut g = c.benchmark_group("skips_96");
    g.sample_size(10);

    let scene = cornell_box().expect("built-in scene");
    let vpls = radiosity::walk(&scene, &cfg).expect("walk");
    let off = ShadeOptions {
        specular_chains: false,
        interleave: false,
    };
    let on = ShadeOptions {
        specular_chains: true,
        interleave: false,
    };
    g.bench_function("lambertian_fast_path/on", |b| {
        b.iter(|| gather::cpu(&scene, black_box(&vpls), &cfg.gather, &|_| {}).expect("gather"))
    });
    g.bench_function("lambertian_fast_path/off", |b| {
        b.iter(|| gather_general(&scene, black_box(&vpls), &cfg.gather, &off).expect("gather"))
    });

    let glossy = radiosity::scene::cornell::cornell_variant("cornell-glossy").expect("variant");
    let gv = radiosity::walk(&glossy, &cfg).expect("walk");
    g.bench_function("specular_chains_skipped/on", |b| {
        b.iter(|| gather_general(&glossy, black_box(&gv), &cfg.gather, &off).expect("g"))
    });
    g.bench_function("specular_chains_skipped/off", |b| {
        b.iter(|| gather_general(&glossy, black_box(&gv), &cfg.gather, &on).expect("g"))
    });

    let mut close = cornell_box().expect("built-in scene");
    close.set_camera(
        Camera::new(
            Vec3::new(278.0, 150.0, 280.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::Z,
            40.0,
        )
        .expect("camera"),
    );
    let cv = radiosity::walk(&close, &cfg).expect("walk");
    let (culled, r) = cull(&close, &cv, &CullSettings::default()).expect("cull");
    eprintln!(
        "cull_facing: {} of {} VPLs face away ({} receivers)",
        r.facing_away, r.input, r.receivers
    );
    g.bench_function("cull_facing/on", |b| {
        b.iter(|| {
            let (c, _) = cull(&close, &cv, &CullSettings::default()).expect("cull");
            gather::cpu(&close, black_box(&c), &cfg.gather, &|_| {}).expect("gather")
        })
    });
    g.bench_function("cull_facing/off", |b| {
        b.iter(|| gather::cpu(&close, black_box(&cv), &cfg.gather, &|_| {}).expect("gather"))
    });
    let _ = culled;

    let ts = CullSettings {
        facing: false,
        threshold: Some(0.2),
        ..Default::default()
    };
    let (tc, tr) = cull(&scene, &vpls, &ts).expect("cull");
    eprintln!(
        "cull_threshold 0.2: {} of {} VPLs dropped, estimated {:.2}% of the light",
        tr.below_threshold,
        tr.input,
        100.0 * tr.threshold_energy_fraction
    );
    let _ = tc;
    g.bench_function("cull_threshold/on", |b| {
        b.iter(|| {
            let (c, _) = cull(&scene, &vpls, &ts).expect("cull");
            gather::cpu(&scene, black_box(&c), &cfg.gather, &|_| {}).expect("gather")
        })
    });
    g.bench_function("cull_threshold/off", |b| {
        b.iter(|| gather::cpu(&scene, black_box(&vpls), &cfg.gather, &|_| {}).expect("gather"))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_skips
}
criterion_main!(benches);
