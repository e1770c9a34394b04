//! Published values, exactness, net properties and edge cases of the sequences.

use crate::common::{is_correctly_rounded, is_net_2d, t_value_2d};
use sampling::halton::radical_inverse::exact;
use sampling::{
    Error, Halton, Hammersley, JitteredHammersley, Random, Randomizer, Sequence, SequenceKind,
    SequenceOptions, Skip, Sobol, SobolScramble, VanDerCorput, build_sequence, radical_inverse,
    radical_inverse_f32, rqmc_estimate,
};

const EDGE_INDICES: [u64; 9] = [
    0,
    1,
    (1 << 32) - 1,
    1 << 32,
    (1 << 32) + 1,
    (1 << 53) - 1,
    1 << 53,
    u64::MAX - 1,
    u64::MAX,
];

#[test]
fn van_der_corput_base_2_published_table() {
    let v = VanDerCorput::new(2).unwrap();
    let got: Vec<f64> = (0..8).map(|i| v.sample(i, 0)).collect();
    assert_eq!(got, [0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875]);
}

#[test]
fn halton_matches_exact_rationals_and_is_correctly_rounded() {
    let h = Halton::new(40).unwrap();
    let mut indices: Vec<u64> = (0..2000).collect();
    indices.extend(EDGE_INDICES);
    // Indices whose base-3 expansion is long (den > 2^53: the slow exact path).
    indices.extend([
        3u64.pow(34),
        3u64.pow(40) - 1,
        3u64.pow(40),
        12_157_665_459_056_928_800,
    ]);
    for &i in &indices {
        for (d, &b) in h.bases().iter().enumerate() {
            let (num, den) = exact(i, b as u64);
            let x = h.sample(i, d);
            assert!(
                is_correctly_rounded(x, num, den, 53),
                "index {i} base {b}: {x} vs {num}/{den}"
            );
            let y = h.sample_f32(i, d) as f64;
            assert!(
                is_correctly_rounded(y, num, den, 24),
                "f32 index {i} base {b}: {y} vs {num}/{den}"
            );
        }
    }
}

#[test]
fn values_that_round_to_one_stay_below_one() {
    // 3^40 − 1 has all digits 2: Φ3 = 1 − 3^-40, which rounds to 1.0 in f64 and f32.
    let i = 3u64.pow(40) - 1;
    assert_eq!(radical_inverse(3, i).unwrap(), 1.0 - f64::EPSILON / 2.0);
    assert_eq!(radical_inverse_f32(3, i).unwrap(), 1.0 - f32::EPSILON / 2.0);
    assert_eq!(
        radical_inverse(2, u64::MAX).unwrap(),
        1.0 - f64::EPSILON / 2.0
    );
    assert!(Sobol::new(1).unwrap().sample(u64::MAX, 0) < 1.0);
    assert!(Sobol::new(1).unwrap().sample_f32(u64::MAX, 0) < 1.0);
}

#[test]
fn every_sequence_stays_strictly_inside_the_unit_cube_at_edge_indices() {
    for kind in SequenceKind::ALL {
        let dims = match kind {
            SequenceKind::Vdc => 1,
            SequenceKind::JitteredHammersley => 2,
            _ => 16,
        };
        let count = if kind == SequenceKind::JitteredHammersley {
            1 << 53
        } else {
            u64::MAX
        };
        let opts = SequenceOptions {
            seed: 7,
            skip: 0,
            count: Some(count),
        };
        let s = build_sequence(kind, dims, &opts).unwrap();
        for &i in &EDGE_INDICES {
            let i = if kind == SequenceKind::HaltonLeaped {
                i / 409
            } else {
                i
            };
            for d in 0..dims {
                let x = s.sample(i, d);
                let y = s.sample_f32(i, d);
                assert!((0.0..1.0).contains(&x), "{kind} index {i} dim {d}: {x}");
                assert!((0.0..1.0).contains(&y), "{kind} f32 index {i} dim {d}: {y}");
                assert!(
                    (x - y as f64).abs() <= 2f64.powi(-23),
                    "{kind} f32/f64 disagree: {x} {y}"
                );
            }
        }
    }
}

#[test]
fn f32_paths_are_never_one_even_for_values_just_below_one() {
    // The fraction 1 − 2^-30 rounds to 1.0f32: the contract clamps it.
    let s = Sobol::new(1).unwrap();
    let i = (1u64 << 30) - 1; // bit-reversed: 0.111…1 (30 ones)
    assert!(s.sample_f32(i, 0) < 1.0);
    let v = VanDerCorput::new(2).unwrap();
    assert!(v.sample_f32(u64::MAX >> 1, 0) < 1.0);
}

#[test]
fn first_sobol_points_of_the_joe_kuo_construction() {
    // Published first points (Joe & Kuo's own program and scipy agree), which are listed in
    // Gray-code order: position n is natural index n ^ (n >> 1).
    let expected = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.5],
        [0.75, 0.25, 0.25],
        [0.25, 0.75, 0.75],
        [0.375, 0.375, 0.625],
        [0.875, 0.875, 0.125],
        [0.625, 0.125, 0.875],
        [0.125, 0.625, 0.375],
    ];
    let s = Sobol::new(3).unwrap();
    for (n, e) in expected.iter().enumerate() {
        let mut p = [0.0; 3];
        let n = n as u64;
        s.point(n ^ (n >> 1), &mut p);
        assert_eq!(&p, e, "position {n}");
    }
    let gray: Vec<Vec<f64>> = s.gray_iter(0).take(8).collect();
    assert_eq!(gray, expected.map(|p| p.to_vec()));
}

#[test]
fn sobol_matches_scipy_on_many_dimensions() {
    // tests/data/scipy_sobol.csv: scipy.stats.qmc.Sobol(d=D, scramble=False), see the header;
    // scipy lists points in Gray-code order.
    let text = include_str!("../data/scipy_sobol.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let dims: Vec<usize> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let max = *dims.iter().max().unwrap() + 1;
    let s = Sobol::new(max).unwrap();
    let mut count = 0;
    for (n, line) in lines.enumerate() {
        let n = n as u64;
        for (x, &d) in line.split(',').zip(&dims) {
            let want: f64 = x.parse().unwrap();
            assert_eq!(s.sample(n ^ (n >> 1), d), want, "position {n} dim {d}");
            count += 1;
        }
    }
    assert!(count >= 256 * dims.len());
}

fn first_points_2d(s: &dyn Sequence, d0: usize, d1: usize, n: usize) -> Vec<(f64, f64)> {
    (0..n as u64)
        .map(|i| (s.sample(i, d0), s.sample(i, d1)))
        .collect()
}

#[test]
fn sobol_dimensions_1_and_2_form_0_m_2_nets() {
    let s = Sobol::new(2).unwrap();
    for m in 1..=12 {
        assert!(
            is_net_2d(&first_points_2d(&s, 0, 1, 1 << m), m, 0),
            "m = {m}"
        );
    }
    // Every block of 2^m consecutive points is a net too (a property of digital nets).
    let block: Vec<(f64, f64)> = (3 * 256..4 * 256)
        .map(|i| (s.sample(i, 0), s.sample(i, 1)))
        .collect();
    assert!(is_net_2d(&block, 8, 0));
}

#[test]
fn scramblings_keep_the_t_values_of_every_2d_projection() {
    let m = 10;
    let plain = Sobol::new(8).unwrap();
    let scrambled: Vec<Sobol> = [
        SobolScramble::Shift { seed: 1 },
        SobolScramble::Lms { seed: 2 },
        SobolScramble::Owen { seed: 3 },
        SobolScramble::Owen { seed: 4 },
    ]
    .into_iter()
    .map(|s| Sobol::scrambled(8, s).unwrap())
    .collect();
    let mut t_values = Vec::new();
    for a in 0..8 {
        for b in a + 1..8 {
            let t = t_value_2d(&first_points_2d(&plain, a, b, 1 << m), m);
            t_values.push(t);
            for s in &scrambled {
                let ts = t_value_2d(&first_points_2d(s, a, b, 1 << m), m);
                assert_eq!(ts, t, "{:?} dims ({a},{b})", s.scramble());
            }
        }
    }
    // Joe–Kuo's numbers were chosen for good 2-D projections: small t everywhere here.
    assert!(t_values.iter().all(|&t| t <= 4), "{t_values:?}");
    assert_eq!(t_values[0], 0);
}

#[test]
fn halton_stratifies_mixed_radix_grids() {
    let h = Halton::new(3).unwrap();
    for (d0, d1, k0, k1) in [
        (0usize, 1usize, 3u32, 2u32),
        (0, 2, 2, 2),
        (1, 2, 3, 1),
        (0, 1, 1, 4),
    ] {
        let (b0, b1) = (h.bases()[d0] as u64, h.bases()[d1] as u64);
        let (g0, g1) = (b0.pow(k0), b1.pow(k1));
        let n = g0 * g1;
        let mut counts = vec![0u32; n as usize];
        for i in 0..n {
            let x = (h.sample(i, d0) * g0 as f64) as u64;
            let y = (h.sample(i, d1) * g1 as f64) as u64;
            counts[(x * g1 + y) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| c == 1),
            "bases {b0},{b1} grid {g0}x{g1}"
        );
    }
    // Scrambled Halton keeps the stratification (digit permutations are bijections).
    for r in [
        Randomizer::Faure,
        Randomizer::Permutation { seed: 5 },
        Randomizer::Owen { seed: 6 },
    ] {
        let s = Halton::scrambled(2, r).unwrap();
        let mut counts = vec![0u32; 8 * 9];
        for i in 0..72 {
            let x = (s.sample(i, 0) * 8.0) as usize;
            let y = (s.sample(i, 1) * 9.0) as usize;
            counts[x * 9 + y] += 1;
        }
        assert!(counts.iter().all(|&c| c == 1), "{r:?}");
    }
}

#[test]
fn plain_halton_bases_17_and_19_start_on_a_line_and_scrambling_breaks_it() {
    let plain = Halton::with_bases(&[17, 19], Randomizer::None).unwrap();
    for i in 0..17u64 {
        assert_eq!(plain.sample(i, 0), i as f64 / 17.0);
        assert_eq!(plain.sample(i, 1), i as f64 / 19.0);
    }
    for r in [
        Randomizer::Permutation { seed: 1 },
        Randomizer::Owen { seed: 2 },
    ] {
        let s = Halton::with_bases(&[17, 19], r).unwrap();
        let pts = first_points_2d(&s, 0, 1, 16);
        // Sample correlation of x and y: near 1 for the line, far from it when scrambled.
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.0 / 16.0, a.1 + p.1 / 16.0));
        let cov: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let vx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let vy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
        let corr = cov / (vx * vy).sqrt();
        assert!(corr.abs() < 0.9, "{r:?}: correlation {corr}");
    }
}

#[test]
fn faure_halton_digits_use_the_faure_permutation() {
    let f = Halton::scrambled(3, Randomizer::Faure).unwrap();
    let sigma5 = sampling::scramble::faure_permutation(5);
    // Index 7 = 12 in base 5 → 0.σ(2)σ(1) in base 5.
    let want = (sigma5[2] as f64 * 5.0 + sigma5[1] as f64) / 25.0;
    assert_eq!(f.sample(7, 2), want);
    assert_eq!(f.sample(0, 2), 0.0);
}

#[test]
fn scrambled_tails_are_not_stuck_on_the_b_adic_grid() {
    for r in [
        Randomizer::Permutation { seed: 9 },
        Randomizer::Owen { seed: 9 },
    ] {
        let s = Halton::scrambled(3, r).unwrap();
        for d in 0..3 {
            let b = s.bases()[d] as f64;
            let x = s.sample(1, d) * b.powi(6);
            assert!(x.fract() != 0.0, "{r:?} dim {d}: on the grid");
        }
    }
    let o = Sobol::scrambled(2, SobolScramble::Owen { seed: 1 }).unwrap();
    assert!((o.sample(1, 0) * 2f64.powi(30)).fract() != 0.0);
}

#[test]
fn random_access_equals_sequential_generation() {
    let seqs: Vec<Box<dyn Sequence>> = vec![
        Box::new(Sobol::new(5).unwrap()),
        Box::new(Sobol::scrambled(5, SobolScramble::Owen { seed: 3 }).unwrap()),
        Box::new(Sobol::scrambled(5, SobolScramble::Lms { seed: 3 }).unwrap()),
        Box::new(Halton::new(5).unwrap()),
        Box::new(Halton::scrambled(5, Randomizer::Permutation { seed: 1 }).unwrap()),
        Box::new(Random::new(5, 2).unwrap()),
    ];
    for s in &seqs {
        for start in [0u64, 1, 1000, (1 << 32) - 3, u64::MAX - 300] {
            let mut buf = vec![0.0; 5 * 200];
            s.fill(start, &mut buf);
            for (k, row) in buf.chunks_exact(5).enumerate() {
                let i = start + k as u64;
                for (d, &x) in row.iter().enumerate() {
                    assert_eq!(x, s.sample(i, d), "start {start} point {k} dim {d}");
                }
                let mut p = [0.0; 5];
                s.point(i, &mut p);
                assert_eq!(p, row);
            }
        }
    }
    let s = Sobol::new(4).unwrap();
    let mut f = vec![0.0f32; 4 * 64];
    s.fill_f32(77, &mut f);
    for (k, row) in f.chunks_exact(4).enumerate() {
        for (d, &x) in row.iter().enumerate() {
            assert_eq!(x, s.sample_f32(77 + k as u64, d));
        }
    }
}

#[test]
fn gray_code_iteration_and_fast_forward() {
    let s = Sobol::scrambled(3, SobolScramble::Shift { seed: 4 }).unwrap();
    let mut it = s.gray_iter(0);
    for n in 0..300u64 {
        let p = it.next().unwrap();
        let g = n ^ (n >> 1);
        assert_eq!(p, vec![s.sample(g, 0), s.sample(g, 1), s.sample(g, 2)]);
    }
    let mut a = s.gray_iter(5);
    a.fast_forward(1000);
    let mut b = s.gray_iter(5);
    for _ in 0..1000 {
        b.next();
    }
    assert_eq!(a.next(), b.next());
    // Ends instead of wrapping.
    let mut end = s.gray_iter(u64::MAX);
    assert!(end.next().is_some());
    assert!(end.next().is_none());
    // The first 2^m Gray-code points are the first 2^m points as a set.
    let mut gray: Vec<u64> = s
        .gray_iter(0)
        .take(64)
        .map(|p| (p[1] * 2f64.powi(40)) as u64)
        .collect();
    let mut natural: Vec<u64> = (0..64)
        .map(|i| (s.sample(i, 1) * 2f64.powi(40)) as u64)
        .collect();
    gray.sort();
    natural.sort();
    assert_eq!(gray, natural);
}

#[test]
fn gray_code_fills_equal_random_access_at_every_scramble_and_edge_position() {
    let scrambles = [
        SobolScramble::None,
        SobolScramble::Shift { seed: 2 },
        SobolScramble::Lms { seed: 3 },
        SobolScramble::Owen { seed: 4 },
    ];
    // 1–4 take the fixed-size path, 5 and 70 the general one (70 past the byte tables).
    for dims in [1usize, 2, 3, 4, 5, 70] {
        for scramble in scrambles {
            let s = Sobol::scrambled(dims, scramble).unwrap();
            for start in [0u64, 7, (1 << 32) - 3, (1 << 53) - 2, u64::MAX - 5] {
                let rows = 9usize;
                let mut out = vec![f64::NAN; rows * dims];
                let mut out32 = vec![f32::NAN; rows * dims];
                s.fill_gray(start, &mut out);
                s.fill_gray_f32(start, &mut out32);
                for r in 0..rows {
                    let Some(p) = start.checked_add(r as u64) else {
                        // Past the last position the rows are left untouched.
                        assert!(out[r * dims].is_nan() && out32[r * dims].is_nan());
                        continue;
                    };
                    let g = p ^ (p >> 1);
                    for j in 0..dims {
                        assert_eq!(out[r * dims + j], s.sample(g, j), "{scramble:?} {dims} {p}");
                        assert_eq!(
                            out32[r * dims + j],
                            s.sample_f32(g, j),
                            "{scramble:?} {dims} {p}"
                        );
                    }
                }
            }
            // The same points as the Gray-code iterator.
            let mut it = s.gray_iter(11);
            let mut out = vec![0.0; 40 * dims];
            s.fill_gray(11, &mut out);
            for row in out.chunks_exact(dims) {
                assert_eq!(row, &it.next().unwrap()[..]);
            }
        }
    }
}

#[test]
fn skip_and_leap_are_index_maps() {
    let h = Halton::new(3).unwrap();
    let s = Skip::new(h.clone(), 100).unwrap();
    assert_eq!(s.sample(5, 2), h.sample(105, 2));
    let l = Halton::leaped(3, 409).unwrap();
    assert_eq!(l.sample(7, 1), h.sample(7 * 409, 1));
    assert_eq!(l.len(), Some(u64::MAX / 409 + 1));
    assert!(l.get(u64::MAX / 409, 0).is_ok());
    assert!(matches!(
        l.get(u64::MAX / 409 + 1, 0),
        Err(Error::IndexOutOfRange { .. })
    ));
    assert!(Halton::leaped(3, 5).is_err()); // a base
    let opts = SequenceOptions {
        skip: 3,
        ..Default::default()
    };
    let b = build_sequence(SequenceKind::Sobol, 2, &opts).unwrap();
    assert_eq!(b.sample(0, 0), 0.75);
    assert!(JitteredHammersley::new((1 << 53) + 1, 0).is_err());
}

#[test]
fn hammersley_and_jittered_hammersley() {
    let n = 1000u64;
    let h = Hammersley::new(3, n).unwrap();
    for i in 0..n {
        assert_eq!(h.sample(i, 0), i as f64 / n as f64);
        assert_eq!(h.sample(i, 1), radical_inverse(2, i).unwrap());
        assert_eq!(h.sample(i, 2), radical_inverse(3, i).unwrap());
    }
    for n in [1u64, 7, 256, 1000, 1 << 20] {
        let j = JitteredHammersley::new(n, 11).unwrap();
        let step = (n / 300).max(1);
        for i in (0..n).step_by(step as usize).chain([n - 1]) {
            let x = j.sample(i, 0);
            assert!(
                x * n as f64 >= i as f64 && x < (i + 1) as f64 / n as f64,
                "n {n} i {i} x {x}"
            );
            let xf = j.sample_f32(i, 0) as f64;
            assert!(xf >= (i as f64 / n as f64) as f32 as f64 - 1e-12 && xf < 1.0);
            assert_eq!(j.sample(i, 1), radical_inverse(2, i).unwrap());
        }
    }
    // Jitter is random: two seeds differ, one seed repeats.
    let a = JitteredHammersley::new(16, 1).unwrap();
    let b = JitteredHammersley::new(16, 2).unwrap();
    assert_ne!(a.sample(3, 0), b.sample(3, 0));
    assert_eq!(
        a.sample(3, 0),
        JitteredHammersley::new(16, 1).unwrap().sample(3, 0)
    );
}

#[test]
fn bad_input_gives_typed_errors() {
    assert_eq!(Halton::new(0).unwrap_err(), Error::ZeroDimensions);
    assert!(matches!(
        Halton::new(10_001),
        Err(Error::TooManyDimensions { max: 10_000, .. })
    ));
    assert!(Halton::new(10_000).is_ok());
    assert_eq!(Sobol::new(0).unwrap_err(), Error::ZeroDimensions);
    assert!(matches!(
        Sobol::new(21_202),
        Err(Error::TooManyDimensions { max: 21_201, .. })
    ));
    assert_eq!(VanDerCorput::new(1).unwrap_err(), Error::NotPrime(1));
    assert_eq!(VanDerCorput::new(21).unwrap_err(), Error::NotPrime(21));
    assert_eq!(radical_inverse(0, 3).unwrap_err(), Error::NotPrime(0));
    assert_eq!(Hammersley::new(2, 0).unwrap_err(), Error::ZeroPoints);
    assert_eq!(
        JitteredHammersley::new(0, 1).unwrap_err(),
        Error::ZeroPoints
    );
    assert!(matches!(
        "nope".parse::<SequenceKind>(),
        Err(Error::UnknownSequence(_))
    ));
    assert!(build_sequence(SequenceKind::Vdc, 2, &SequenceOptions::default()).is_err());
    assert!(
        build_sequence(
            SequenceKind::JitteredHammersley,
            3,
            &SequenceOptions {
                count: Some(4),
                ..Default::default()
            }
        )
        .is_err()
    );
    let h = Hammersley::new(2, 4).unwrap();
    assert!(matches!(
        h.get(4, 0),
        Err(Error::IndexOutOfRange { index: 4, len: 4 })
    ));
    assert!(matches!(
        h.get(0, 2),
        Err(Error::DimensionOutOfRange { dim: 2, dims: 2 })
    ));
    assert!(Skip::new(h, 4).is_err());
}

#[test]
fn sobol_supports_21201_dimensions() {
    let s = Sobol::new(21_201).unwrap();
    // Index 1 is (1/2, …, 1/2) in every dimension (every m_1 = 1).
    assert!((0..21_201).all(|d| s.sample(1, d) == 0.5));
    // The last dimension is a (t, m, 1)-net: 2^m points, one per interval of 2^-m.
    let mut seen = vec![false; 1024];
    for i in 0..1024 {
        let k = (s.sample(i, 21_200) * 1024.0) as usize;
        assert!(!seen[k]);
        seen[k] = true;
    }
}

#[test]
fn rqmc_means_are_unbiased_for_a_polynomial() {
    // ∫ (x^2 + x y z + 3 z^3) over [0,1]^3 = 1/3 + 1/8 + 3/4.
    let exact = 1.0 / 3.0 + 1.0 / 8.0 + 0.75;
    let f = |x: &[f64]| x[0] * x[0] + x[0] * x[1] * x[2] + 3.0 * x[2].powi(3);
    let kinds = [
        SequenceKind::OwenSobol,
        SequenceKind::LmsSobol,
        SequenceKind::ShiftSobol,
        SequenceKind::ScrambledHalton,
        SequenceKind::OwenHalton,
        SequenceKind::Random,
    ];
    for kind in kinds {
        for n in [64u64, 100] {
            let est = rqmc_estimate(
                |r| {
                    build_sequence(
                        kind,
                        3,
                        &SequenceOptions {
                            seed: 1000 + r,
                            ..Default::default()
                        },
                    )
                },
                n,
                64,
                0.999,
                f,
            )
            .unwrap();
            assert!(est.covers(exact), "{kind} N={n}: {est:?}");
        }
    }
}

#[test]
fn owen_scrambled_sobol_converges_faster_than_random() {
    // Variance of the RQMC mean for a smooth integrand: Owen's scrambled nets reach
    // O(N^-3/2) RMSE, random O(N^-1/2): at N = 4096 the gap is large.
    let f = |x: &[f64]| (x[0] + x[1]).exp();
    let owen = rqmc_estimate(
        |r| Sobol::scrambled(2, SobolScramble::Owen { seed: r }),
        4096,
        16,
        0.95,
        f,
    )
    .unwrap();
    let rand = rqmc_estimate(|r| Random::new(2, r), 4096, 16, 0.95, f).unwrap();
    assert!(
        owen.std_error * 100.0 < rand.std_error,
        "{owen:?} vs {rand:?}"
    );
}

/// Least-squares slope of `ln y` against `ln x` and its standard error.
fn loglog_slope(xs: &[f64], ys: &[f64]) -> (f64, f64) {
    let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
    let m = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / m, ly.iter().sum::<f64>() / m);
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let slope = sxy / sxx;
    let sse: f64 = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (y - my - slope * (x - mx)).powi(2))
        .sum();
    (slope, (sse / (m - 2.0) / sxx).sqrt())
}

/// RMSE of `R` independent randomisations of the first `N = 2^m` points (m = 6 … 14; fresh
/// seeds at every N, so the points of the fit are independent) for ∫∫ x·e^{xy} = e − 2.
fn rqmc_rmse_slope(make: impl Fn(u64) -> Sobol) -> (f64, f64) {
    const R: u64 = 32;
    let exact = std::f64::consts::E - 2.0;
    let (mut ns, mut rmse) = (Vec::new(), Vec::new());
    for m in 6..=14u32 {
        let n = 1u64 << m;
        let mut buf = vec![0.0; 2 * n as usize];
        let mut sq = 0.0;
        for r in 0..R {
            make(1000 * u64::from(m) + r).fill(0, &mut buf);
            let est = buf
                .chunks_exact(2)
                .map(|p| p[0] * (p[0] * p[1]).exp())
                .sum::<f64>()
                / n as f64;
            sq += (est - exact).powi(2);
        }
        ns.push(n as f64);
        rmse.push((sq / R as f64).sqrt());
    }
    loglog_slope(&ns, &rmse)
}

#[test]
fn owen_scrambled_sobol_converges_at_nearly_n_to_the_minus_three_halves() {
    // Owen (1997): a scrambled (0,m,2)-net has RMSE O(N^-3/2 (log N)^{1/2}) on smooth
    // integrands; a digitally shifted one keeps the O(N^-1) of the unscrambled net.
    let owen = rqmc_rmse_slope(|seed| Sobol::scrambled(2, SobolScramble::Owen { seed }).unwrap());
    let shift = rqmc_rmse_slope(|seed| Sobol::scrambled(2, SobolScramble::Shift { seed }).unwrap());
    eprintln!("RMSE slopes, N = 2^6 … 2^14, R = 32: Owen {owen:?}, shift {shift:?}");
    assert!(owen.1 < 0.05, "the slope is not resolved: {owen:?}");
    assert!(owen.0 + 3.0 * owen.1 < -1.25, "Owen-Sobol: {owen:?}");
    // The bound tells the two apart: a digital shift is well above it.
    assert!(shift.0 - 3.0 * shift.1 > -1.25, "shifted Sobol: {shift:?}");
}

#[test]
fn sobol_matches_scipy_on_two_to_the_16_points_in_64_dimensions() {
    // tests/data/scipy_sobol_64d.csv (scripts/make_scipy_sobol_fixture.py): checksums of the
    // exact integers k = x·2^16 of scipy's first 2^16 points (Gray-code positions n) in each
    // of the first 64 dimensions, sampled rows in full, and points past 2^32 as 64-bit
    // integers from scipy's 64-bit direction numbers.
    let text = include_str!("../data/scipy_sobol_64d.csv");
    let s = Sobol::new(64).unwrap();
    let ints = |rest: &str| -> Vec<u64> { rest.split(',').map(|x| x.parse().unwrap()).collect() };
    let (mut weighted, mut poly, mut rows, mut far) = (None, None, Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let (key, rest) = line.split_once(',').unwrap();
        if key == "weighted" {
            weighted = Some(ints(rest));
        } else if key == "poly1000003" {
            poly = Some(ints(rest));
        } else if let Some(n) = key.strip_prefix("row") {
            rows.push((n.parse::<u64>().unwrap(), ints(rest)));
        } else if let Some(i) = key.strip_prefix("index") {
            far.push((i.parse::<u64>().unwrap(), ints(rest)));
        } else {
            panic!("unknown line {key}");
        }
    }
    let (weighted, poly) = (weighted.unwrap(), poly.unwrap());
    assert_eq!((weighted.len(), poly.len()), (64, 64));
    assert!(rows.len() >= 100 && far.len() >= 20);
    const P: u64 = (1 << 61) - 1;
    const B: u64 = 1_000_003;
    let n_points = 1u64 << 16;
    let mut buf = vec![0u64; 64];
    let (mut w_sum, mut h_sum) = (vec![0u64; 64], vec![0u64; 64]);
    let mut pow = 1u64;
    let mut rows = rows.into_iter().peekable();
    for (n, x) in s.gray_iter(0).take(n_points as usize).enumerate() {
        let n = n as u64;
        for (d, b) in buf.iter_mut().enumerate() {
            let bits = s.sample_bits(n ^ (n >> 1), d);
            // The 16 leading bits hold the whole point; the iterator gives the same value.
            assert_eq!(bits << 16, 0, "position {n} dim {d}");
            assert_eq!(x[d], bits as f64 / 2f64.powi(64));
            *b = bits >> 48;
        }
        for d in 0..64 {
            w_sum[d] += n * buf[d];
            h_sum[d] = ((u128::from(h_sum[d]) + u128::from(buf[d]) * u128::from(pow))
                % u128::from(P)) as u64;
        }
        pow = ((u128::from(pow) * u128::from(B)) % u128::from(P)) as u64;
        if rows.peek().is_some_and(|(m, _)| *m == n) {
            let (_, want) = rows.next().unwrap();
            assert_eq!(buf, want, "position {n}");
        }
    }
    assert!(rows.next().is_none(), "a sampled row was not reached");
    assert_eq!(w_sum, weighted, "Σ n·k per dimension");
    assert_eq!(h_sum, poly, "polynomial checksum per dimension");
    for (i, want) in far {
        let got: Vec<u64> = (0..64).map(|d| s.sample_bits(i, d)).collect();
        assert_eq!(got, want, "index {i}");
    }
}

#[test]
fn sobol_points_past_two_to_the_32_are_new_points() {
    // A 32-bit Sobol generator repeats (or stops) at index 2^32; 64-bit direction vectors
    // keep going. Point 2^32 + i is point i XOR v_33 in every dimension (v_33 ≠ 0), so the
    // 2^16 points from 2^32 are distinct from each other and from the first 2^16, and still
    // stratify every coordinate (an aligned block of a (0,1)-sequence).
    let s = Sobol::new(70).unwrap();
    let n = 1usize << 16;
    let base = 1u64 << 32;
    let dims = [0usize, 1, 2, 7, 31, 63, 64, 69];
    let mut seen = std::collections::HashSet::with_capacity(2 * n);
    for start in [0, base] {
        let mut strata = vec![vec![false; n]; dims.len()];
        for i in 0..n as u64 {
            let p: Vec<u64> = dims.iter().map(|&d| s.sample_bits(start + i, d)).collect();
            for (k, &x) in p.iter().enumerate() {
                let c = (x >> 48) as usize;
                assert!(
                    !strata[k][c],
                    "start {start} dim {}: stratum {c} twice",
                    dims[k]
                );
                strata[k][c] = true;
                if start == base {
                    assert_ne!(x, s.sample_bits(i, dims[k]), "index 2^32 + {i}");
                }
            }
            assert!(seen.insert(p), "point {} repeats an earlier one", start + i);
        }
    }
    assert_eq!(seen.len(), 2 * n);
    // And the f64 coordinates differ too: v_33 reaches the leading 53 bits.
    for d in dims {
        assert_ne!(s.sample(base, d), s.sample(0, d), "dim {d}");
    }
}
