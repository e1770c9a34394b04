//! Sequence throughput in ns per coordinate, against peer crates in the same groups.
//!
//! `cargo bench --bench sequences` — criterion reports time per iteration and, with
//! `Throughput::Elements` set to the coordinates produced, elements (coordinates) per second.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sampling::{Halton, Randomizer, Sequence, Sobol, SobolScramble};
use std::hint::black_box;

const POINTS: u64 = 4096;

fn sobol_sequential(c: &mut Criterion) {
    let mut g = c.benchmark_group("sobol_sequential");
    for dims in [2usize, 32] {
        g.throughput(Throughput::Elements(POINTS * dims as u64));
        let ours = Sobol::new(dims).unwrap();
        let mut buf = vec![0.0f64; POINTS as usize * dims];
        g.bench_with_input(
            BenchmarkId::new("sampling_fill_f64", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    ours.fill(black_box(1), &mut buf);
                    black_box(&buf);
                })
            },
        );
        let mut buf32 = vec![0.0f32; POINTS as usize * dims];
        g.bench_with_input(
            BenchmarkId::new("sampling_fill_f32", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    ours.fill_f32(black_box(1), &mut buf32);
                    black_box(&buf32);
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("sampling_gray_iter", dims),
            &dims,
            |b, _| {
                let mut p = vec![0.0; dims];
                b.iter(|| {
                    let mut it = ours.gray_iter(0);
                    for _ in 0..POINTS {
                        it.next_into(&mut p);
                        black_box(&p);
                    }
                })
            },
        );
        let params = sobol::params::JoeKuoD6::minimal();
        g.bench_with_input(
            BenchmarkId::new("sobol_crate_iter", dims),
            &dims,
            |b, &d| {
                b.iter(|| {
                    let seq = sobol::Sobol::<f64>::new(d, &params);
                    for p in seq.take(POINTS as usize) {
                        black_box(p);
                    }
                })
            },
        );
    }
    g.finish();
}

fn owen_sobol_random_access(c: &mut Criterion) {
    let mut g = c.benchmark_group("owen_sobol_random_access_f32");
    for dims in [4usize, 32] {
        g.throughput(Throughput::Elements(POINTS * dims as u64));
        let ours = Sobol::scrambled(dims, SobolScramble::Owen { seed: 7 }).unwrap();
        // Scattered indices: random access, not a disguised sequential walk.
        let idx: Vec<u64> = (0..POINTS)
            .map(|i| (i.wrapping_mul(0x9e37_79b9) >> 7) & 0xffff)
            .collect();
        g.bench_with_input(
            BenchmarkId::new("sampling_sample_f32", dims),
            &dims,
            |b, &d| {
                b.iter(|| {
                    for &i in &idx {
                        for j in 0..d {
                            black_box(ours.sample_f32(i, j));
                        }
                    }
                })
            },
        );
        let mut p = vec![0.0f32; dims];
        g.bench_with_input(
            BenchmarkId::new("sampling_point_f32", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    for &i in &idx {
                        ours.point_f32(i, &mut p);
                        black_box(&p);
                    }
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("sobol_burley_sample", dims),
            &dims,
            |b, &d| {
                b.iter(|| {
                    for &i in &idx {
                        for j in 0..d as u32 {
                            black_box(sobol_burley::sample(i as u32, j, 7));
                        }
                    }
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("sobol_burley_sample_4d", dims),
            &dims,
            |b, &d| {
                b.iter(|| {
                    for &i in &idx {
                        for set in 0..(d / 4) as u32 {
                            black_box(sobol_burley::sample_4d(i as u32, set, 7));
                        }
                    }
                })
            },
        );
    }
    g.finish();
}

fn halton_random_access(c: &mut Criterion) {
    let mut g = c.benchmark_group("halton_random_access_f64");
    let idx: Vec<u64> = (0..POINTS)
        .map(|i| (i.wrapping_mul(0x9e37_79b9) >> 3) & 0xf_ffff)
        .collect();
    for dims in [2usize, 32] {
        g.throughput(Throughput::Elements(POINTS * dims as u64));
        let variants = [
            ("sampling_plain", Randomizer::None),
            ("sampling_faure", Randomizer::Faure),
            ("sampling_permuted", Randomizer::Permutation { seed: 3 }),
            ("sampling_owen", Randomizer::Owen { seed: 3 }),
        ];
        for (name, r) in variants {
            let h = Halton::scrambled(dims, r).unwrap();
            let mut p = vec![0.0; dims];
            g.bench_with_input(BenchmarkId::new(name, dims), &dims, |b, _| {
                b.iter(|| {
                    for &i in &idx {
                        h.point(i, &mut p);
                        black_box(&p);
                    }
                })
            });
        }
        let plain = Halton::new(dims).unwrap();
        let mut buf = vec![0.0; POINTS as usize * dims];
        g.bench_with_input(
            BenchmarkId::new("sampling_plain_fill_sequential", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    plain.fill(black_box(1000), &mut buf);
                    black_box(&buf);
                })
            },
        );
        let permuted = Halton::scrambled(dims, Randomizer::Permutation { seed: 3 }).unwrap();
        g.bench_with_input(
            BenchmarkId::new("sampling_permuted_fill_sequential", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    permuted.fill(black_box(1000), &mut buf);
                    black_box(&buf);
                })
            },
        );
        let bases: Vec<u8> = sampling::halton::primes::PRIMES[..dims]
            .iter()
            .map(|&p| p as u8)
            .collect();
        g.bench_with_input(
            BenchmarkId::new("halton_crate_number", dims),
            &dims,
            |b, _| {
                b.iter(|| {
                    for &i in &idx {
                        for &base in &bases {
                            black_box(halton::number(base, i as usize));
                        }
                    }
                })
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: headless machines have no fonts for criterion's plotters backend.
    config = Criterion::default().without_plots();
    targets = sobol_sequential, owen_sobol_random_access, halton_random_access
}
criterion_main!(benches);
