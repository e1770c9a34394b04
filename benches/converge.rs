//! The inner loops of `ir converge`: evaluating the test integrands, one repetition of study 1
//! (all N = 2^4…2^12 of one sequence on one integrand), one edge of study 2, and the fit.
//!
//! `cargo bench --bench converge`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use radiosity::convergence::fit::fit_loglog;
use radiosity::convergence::integrals::{IntegralStudy, PixelSampler, PixelStudy};
use sampling::SequenceKind;
use sampling::cubature::integrands::{GenzFamily, Integrand};
use std::hint::black_box;

fn integrands(c: &mut Criterion) {
    let mut g = c.benchmark_group("integrand_eval");
    let x: Vec<f64> = (0..32).map(|i| (i as f64 * 0.618_034) % 1.0).collect();
    for d in [2usize, 32] {
        for family in GenzFamily::ALL {
            let f = Integrand::genz(family, d, 1).unwrap();
            g.bench_with_input(BenchmarkId::new(family.name(), d), &d, |b, _| {
                b.iter(|| black_box(f.eval(black_box(&x))))
            });
        }
    }
    let disc = Integrand::disc([0.5, 0.5], 0.3).unwrap();
    g.bench_function("disc", |b| b.iter(|| black_box(disc.eval(black_box(&x)))));
    g.finish();
}

fn study1_repetition(c: &mut Criterion) {
    let mut g = c.benchmark_group("study1_repetition");
    g.sample_size(20);
    for kind in [
        SequenceKind::Random,
        SequenceKind::Sobol,
        SequenceKind::OwenSobol,
        SequenceKind::ScrambledHalton,
    ] {
        for d in [2usize, 8] {
            let study = IntegralStudy {
                families: vec![GenzFamily::Gaussian],
                dims: vec![d],
                indicators: false,
                sequences: vec![kind],
                log2_min: 4,
                log2_max: 12,
                reps: 2,
                seed: 1,
                higher_order: Vec::new(),
                higher_order_dims: Vec::new(),
            };
            // Two repetitions of a prefix pass to 2^12 points.
            g.throughput(Throughput::Elements(2 * 4096));
            g.bench_with_input(BenchmarkId::new(kind.name(), d), &d, |b, _| {
                b.iter(|| black_box(study.run().unwrap()))
            });
        }
    }
    g.finish();
}

fn study2_edges(c: &mut Criterion) {
    let mut g = c.benchmark_group("study2_two_edges");
    g.sample_size(20);
    for sampler in PixelSampler::ALL {
        let study = PixelStudy {
            edges: 2,
            samplers: vec![sampler],
            log2_min: 2,
            log2_max: 10,
            seed: 1,
        };
        g.bench_function(sampler.name(), |b| {
            b.iter(|| black_box(study.run().unwrap()))
        });
    }
    g.finish();
}

fn fit(c: &mut Criterion) {
    let xs: Vec<f64> = (4..=16).map(|k| f64::from(1u32 << k)).collect();
    let ys: Vec<f64> = xs
        .iter()
        .map(|x| x.powf(-0.75) * (1.0 + 0.1 * (x.ln()).sin()))
        .collect();
    c.bench_function("fit_loglog_13_points", |b| {
        b.iter(|| black_box(fit_loglog(black_box(&xs), black_box(&ys)).unwrap()))
    });
}

criterion_group!(benches, integrands, study1_repetition, study2_edges, fit);
criterion_main!(benches);
