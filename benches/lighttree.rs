//! The light tree: build time over 10⁵, 10⁶ and 10⁷ VPLs (Cornell-box-like layout: lights
//! on the five walls of a box), its bytes, and the cost of one lightcut and one stochastic cut
//! against the brute-force sum at 10⁵ VPLs (no shadow rays: the kernels' own overhead).
//!
//! Run with `cargo bench --bench lighttree` (set `LIGHTTREE_MAX=1000000` to skip 10⁷).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use radiosity::glam::Vec3;
use radiosity::lighttree::{CutScratch, CutSettings, Light, LightTree, Receiver};
use radiosity::scene::brdf::Brdf;
use std::hint::black_box;

/// A splitmix64 stream of uniforms in [0, 1) (the bench needs no statistical quality).
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(1);
        (sampling::scramble::splitmix64(self.0) >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn box_lights(n: usize, seed: u64) -> Vec<Light> {
    let mut rng = Uniform(seed << 40);
    (0..n)
        .map(|_| {
            let (a, b) = (rng.next(), rng.next());
            let (position, normal) = match (rng.next() * 5.0) as u32 {
                0 => (Vec3::new(a, 0.0, b), Vec3::Y),
                1 => (Vec3::new(a, 1.0, b), -Vec3::Y),
                2 => (Vec3::new(0.0, a, b), Vec3::X),
                3 => (Vec3::new(1.0, a, b), -Vec3::X),
                _ => (Vec3::new(a, b, 1.0), -Vec3::Z),
            };
            Light {
                position,
                normal,
                power: Vec3::new(rng.next(), rng.next(), rng.next()) / n as f32,
                incident: Vec3::ZERO,
                incoming: Vec3::ZERO,
                lobe: None,
            }
        })
        .collect()
}

/// Peak resident memory of the process (Linux `VmHWM`), in MiB.
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(l.split_whitespace().nth(1)?.parse::<f64>().ok()? / 1024.0)
}

/// CPU seconds (user + system) this process has used so far (Linux `/proc/self/stat`, at the
/// usual 100 ticks per second), to tell the build's work from the machine's load.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = s.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn bench_build(c: &mut Criterion) {
    let max: usize = std::env::var("LIGHTTREE_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000_000);
    let mut g = c.benchmark_group("lighttree_build");
    g.sample_size(10);
    for n in [100_000usize, 1_000_000, 10_000_000] {
        if n > max {
            continue;
        }
        let lights = box_lights(n, 1);
        let (t0, c0) = (std::time::Instant::now(), cpu_seconds());
        let tree = LightTree::build(&lights, 0).expect("build");
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds());
        eprintln!(
            "{n} lights: one build {wall:.3} s wall, {:.2} s CPU on {} threads",
            cpu.zip(c0).map_or(f64::NAN, |(a, b)| a - b),
            rayon::current_num_threads()
        );
        eprintln!(
            "{n} lights: tree {:.1} MiB, build peak besides the input {:.1} MiB, input {:.1} MiB, process peak RSS {:.0} MiB",
            tree.bytes() as f64 / (1 << 20) as f64,
            LightTree::build_peak_bytes(n) as f64 / (1 << 20) as f64,
            (n * std::mem::size_of::<Light>()) as f64 / (1 << 20) as f64,
            peak_rss_mib().unwrap_or(f64::NAN)
        );
        drop(tree);
        g.bench_with_input(BenchmarkId::from_parameter(n), &lights, |b, l| {
            b.iter(|| LightTree::build(black_box(l), 0).expect("build"))
        });
    }
    g.finish();
}

fn bench_cuts(c: &mut Criterion) {
    let n = 100_000;
    let lights = box_lights(n, 2);
    let tree = LightTree::build(&lights, 0).expect("build");
    let mut rng = Uniform(5 << 40);
    let receivers: Vec<Receiver> = (0..64)
        .map(|_| Receiver {
            position: Vec3::new(rng.next(), 0.0, rng.next()),
            normal: Vec3::Y,
            wo: Vec3::new(0.3, 0.9, 0.3).normalize(),
            brdf: Brdf::lambertian(Vec3::splat(0.5)),
        })
        .collect();
    let clamp = 10.0 / 3.0; // 10/D² for the unit box (D² = 3)
    let s = CutSettings::default();
    let mut g = c.benchmark_group("lighttree_cut_100k");
    g.sample_size(10);
    g.bench_function("brute_force_64_points", |b| {
        b.iter(|| {
            let mut acc = Vec3::ZERO;
            for rx in &receivers {
                for l in &lights {
                    acc += l.contribution(rx, clamp).value;
                }
            }
            acc
        })
    });
    g.bench_function("lightcut_64_points", |b| {
        let mut scratch = CutScratch::new();
        b.iter(|| {
            let mut acc = Vec3::ZERO;
            for rx in &receivers {
                let r = tree.lightcut(rx, clamp, &s, &mut scratch, |i| {
                    lights[i as usize].contribution(rx, clamp)
                });
                acc += r.estimate.value;
            }
            acc
        })
    });
    g.bench_function("stochastic_32_samples_64_points", |b| {
        let mut scratch = CutScratch::new();
        let mut srng = radiosity::lighttree::sample_rng(1);
        b.iter(|| {
            let mut acc = Vec3::ZERO;
            for rx in &receivers {
                let r = tree.stochastic_cut(rx, clamp, 32, &mut scratch, &mut srng, |i| {
                    lights[i as usize].contribution(rx, clamp)
                });
                acc += r.estimate.value;
            }
            acc
        })
    });
    g.finish();
}

criterion_group!(benches, bench_build, bench_cuts);
criterion_main!(benches);
