//! Discrepancy kernels: the figures quoted against scipy.stats.qmc.discrepancy.
//!
//! `cargo bench --bench discrepancy` — the inputs are the first N points of the
//! unscrambled Sobol sequence (index 0 included), the same points
//! `scripts/scipy_discrepancy.py` hands to scipy, which cannot run inside criterion; run
//! it on the same machine right after and compare the medians.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use sampling::discrepancy::{
    L2Accumulator, L2Method, PointSet, StarOptions, l2_squared, star_bounds, star_exact,
};
use sampling::{Sequence, Sobol};
use std::hint::black_box;
use std::time::Duration;

fn sobol(n: usize, d: usize) -> Vec<f64> {
    let s = Sobol::new(d).expect("dims");
    let mut out = vec![0.0; n * d];
    s.fill(0, &mut out);
    out
}

/// The O(N²·d) kernels at scipy's reference size, N = 10,000, d = 10.
fn l2_large(c: &mut Criterion) {
    let mut g = c.benchmark_group("l2_n10000_d10");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let data = sobol(10_000, 10);
    let p = PointSet::new(&data, 10).expect("valid");
    for m in L2Method::ALL {
        g.bench_with_input(BenchmarkId::from_parameter(m.name()), &m, |b, &m| {
            b.iter(|| black_box(l2_squared(&p, m)))
        });
    }
    g.finish();
}

/// Smaller sets, where the constant factors show.
fn l2_small(c: &mut Criterion) {
    let mut g = c.benchmark_group("l2_centered");
    for (n, d) in [(1_000usize, 2usize), (1_000, 10), (4_096, 5)] {
        let data = sobol(n, d);
        let p = PointSet::new(&data, d).expect("valid");
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("n{n}_d{d}")),
            &p,
            |b, p| b.iter(|| black_box(l2_squared(p, L2Method::Centered))),
        );
    }
    g.finish();
    // L2-star in 2-D: the O(N log N) sweep, at sizes the O(N²) sum would not reach
    let mut g = c.benchmark_group("l2_star_2d");
    for n in [4_096usize, 100_000] {
        let data = sobol(n, 2);
        let p = PointSet::new(&data, 2).expect("valid");
        g.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| black_box(l2_squared(p, L2Method::L2Star)))
        });
    }
    g.finish();
}

/// Adding 100 points to a 10,000-point set (d = 10) instead of recomputing.
fn l2_update(c: &mut Criterion) {
    let mut g = c.benchmark_group("l2_update_d10");
    g.sample_size(10);
    let data = sobol(10_100, 10);
    let mut base = L2Accumulator::new(L2Method::Centered, 10).expect("dims");
    base.extend(&PointSet::new(&data[..100_000], 10).expect("valid"))
        .expect("dims");
    let extra = PointSet::new(&data[100_000..], 10).expect("valid");
    g.bench_function("add_100_to_10000", |b| {
        b.iter_batched(
            || base.clone(),
            |mut acc| {
                acc.extend(&extra).expect("dims");
                black_box(acc.squared().expect("non-empty"))
            },
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn star(c: &mut Criterion) {
    let mut g = c.benchmark_group("star_exact");
    g.sample_size(10);
    for (n, d) in [(4_096usize, 2usize), (16_384, 2), (256, 3), (64, 4)] {
        let data = sobol(n, d);
        let p = PointSet::new(&data, d).expect("valid");
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("n{n}_d{d}")),
            &p,
            |b, p| b.iter(|| black_box(star_exact(p))),
        );
    }
    g.finish();
    let mut g = c.benchmark_group("star_bounds");
    g.sample_size(10);
    let data = sobol(1_000, 5);
    let p = PointSet::new(&data, 5).expect("valid");
    let o = StarOptions {
        max_cells: 100_000,
        ..StarOptions::default()
    };
    g.bench_function("n1000_d5_100k_cells", |b| {
        b.iter(|| black_box(star_bounds(&p, &o)))
    });
    g.finish();
}

criterion_group!(benches, l2_large, l2_small, l2_update, star);
criterion_main!(benches);
