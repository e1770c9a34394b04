//! Rank-1 lattices: identity with QMCPy 2.4, the lattice structure of every prefix,
//! exact values at edge indices, randomisations, CBC against brute force, bad input.

use sampling::lattice::{
    GeneratingVector, LatticeOrder, Weights, cbc, cbc_brute_force, worst_case_error,
};
use sampling::scramble::splitmix64;
use sampling::{Error, Lattice, Sequence, SequenceKind, SequenceOptions, build_sequence};

const N20: u64 = 1 << 20;

/// (order tag, per-dimension checksums, (index, numerators) samples)
type Order = (String, Vec<u64>, Vec<(u64, Vec<u64>)>);

struct Fixture {
    dims: Vec<usize>,
    orders: Vec<Order>,
}

fn fixture() -> Fixture {
    let text = include_str!("../data/qmcpy_lattice.txt");
    let mut dims = Vec::new();
    let mut orders: Vec<Order> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut f = line.split_whitespace();
        match f.next().unwrap() {
            "dims" => dims = f.map(|x| x.parse().unwrap()).collect(),
            "order" => orders.push((f.next().unwrap().to_string(), Vec::new(), Vec::new())),
            "checksum" => orders.last_mut().unwrap().1 = f.map(|x| x.parse().unwrap()).collect(),
            i => {
                let row = f.map(|x| x.parse().unwrap()).collect();
                orders.last_mut().unwrap().2.push((i.parse().unwrap(), row));
            }
        }
    }
    Fixture { dims, orders }
}

fn lattice_for(fx: &Fixture, tag: &str) -> Lattice {
    let kuo = GeneratingVector::kuo();
    let z: Vec<u64> = fx.dims.iter().map(|&j| kuo.components()[j]).collect();
    let v = GeneratingVector::new(z, N20).unwrap();
    let order = match tag {
        "radical-inverse" => LatticeOrder::RadicalInverse,
        "gray" => LatticeOrder::Gray,
        "linear" => LatticeOrder::Natural { points: N20 },
        _ => panic!("order {tag}"),
    };
    Lattice::from_vector(&v, fx.dims.len(), order).unwrap()
}

/// The exact numerator `x · 2^20` of a coordinate that must be a multiple of 2^-20.
fn numerator(x: f64) -> u64 {
    let k = x * N20 as f64;
    assert_eq!(k.fract(), 0.0, "{x} is not a multiple of 2^-20");
    k as u64
}

#[test]
fn identical_to_qmcpy_at_every_index_below_2_pow_20_in_all_three_orders() {
    let fx = fixture();
    assert_eq!(fx.orders.len(), 3);
    for (tag, sums, samples) in &fx.orders {
        let l = lattice_for(&fx, tag);
        let d = l.dims();
        // Random access at the sampled indices.
        for (i, row) in samples {
            for (j, &want) in row.iter().enumerate().take(d) {
                assert_eq!(numerator(l.sample(*i, j)), want, "{tag} index {i} dim {j}");
            }
        }
        // Sequential generation over all 2^20 indices, against the checksums.
        let mut ours = vec![0u64; d];
        let block = 1 << 14;
        let mut buf = vec![0.0; block * d];
        for start in (0..N20).step_by(block) {
            l.fill(start, &mut buf);
            for (k, row) in buf.chunks_exact(d).enumerate() {
                let h = splitmix64(start + k as u64);
                for j in 0..d {
                    ours[j] = ours[j].wrapping_add(splitmix64(numerator(row[j]) ^ h));
                }
            }
        }
        assert_eq!(&ours, sums, "{tag} checksums");
    }
}

#[test]
fn every_power_of_two_prefix_is_the_full_lattice_in_both_extensible_orders() {
    let l = Lattice::new(5).unwrap();
    let g = Lattice::from_vector(&GeneratingVector::kuo(), 5, LatticeOrder::Gray).unwrap();
    let z = GeneratingVector::kuo().components()[..5].to_vec();
    for m in 0..=12u32 {
        let n = 1u64 << m;
        let mut expect: Vec<Vec<u64>> = (0..n)
            .map(|k| z.iter().map(|&c| (k * c) % n).collect())
            .collect();
        expect.sort();
        for (name, s) in [("radical inverse", &l), ("gray", &g)] {
            let mut got: Vec<Vec<u64>> = s
                .points(0, n as usize)
                .iter()
                .map(|p| p.iter().map(|&x| (x * n as f64) as u64).collect())
                .collect();
            got.sort();
            assert_eq!(got, expect, "{name} m = {m}");
        }
    }
}

/// `frac(φ₂(i) z)` as a numerator over 2^64, computed digit by digit in 128-bit
/// arithmetic (independently of the crate's bit reversal and wrapping product).
fn exact_radical_inverse_point(i: u64, z: u64) -> u128 {
    let mut phi: u128 = 0; // φ₂(i) · 2^64
    for b in 0..64 {
        if (i >> b) & 1 == 1 {
            phi += 1u128 << (63 - b);
        }
    }
    (phi * z as u128) % (1u128 << 64)
}

#[test]
fn edge_indices_give_the_exact_point_rounded_once() {
    let l = Lattice::new(40).unwrap();
    let z = GeneratingVector::kuo().components()[..40].to_vec();
    let edges = [
        0,
        1,
        N20 - 1,
        N20,
        (1 << 32) - 1,
        1 << 32,
        (1 << 53) - 1,
        1 << 53,
        (1 << 53) + 1,
        u64::MAX - 1,
        u64::MAX,
    ];
    for &i in &edges {
        for j in [0, 1, 2, 17, 39] {
            let num = exact_radical_inverse_point(i, z[j]);
            let x = l.sample(i, j);
            let y = l.sample_f32(i, j);
            assert!(
                crate::common::is_correctly_rounded(x, num, 1 << 64, 53),
                "index {i} dim {j}: {x}"
            );
            assert!(
                crate::common::is_correctly_rounded(y as f64, num, 1 << 64, 24),
                "f32 index {i} dim {j}: {y}"
            );
        }
    }
}

#[test]
fn fill_equals_random_access_in_every_order_and_randomisation() {
    let kuo = GeneratingVector::kuo();
    let fib = GeneratingVector::new(vec![1, 55, 34], 89).unwrap();
    let lattices = [
        Lattice::new(7).unwrap(),
        Lattice::new(7).unwrap().shifted(3).with_tent(),
        Lattice::from_vector(&kuo, 7, LatticeOrder::Gray)
            .unwrap()
            .shifted(9),
        Lattice::from_vector(&kuo, 7, LatticeOrder::Natural { points: 1 << 10 }).unwrap(),
        Lattice::from_vector(&fib, 3, LatticeOrder::Natural { points: 89 })
            .unwrap()
            .shifted(1)
            .with_tent(),
    ];
    for l in &lattices {
        let d = l.dims();
        for start in [0u64, 5, 1 << 19, (1 << 40) + 3, u64::MAX - 20] {
            let mut buf = vec![0.0; d * 32];
            let mut buf32 = vec![0.0f32; d * 32];
            l.fill(start, &mut buf);
            l.fill_f32(start, &mut buf32);
            let rows = (u64::MAX - start).min(31) as usize + 1;
            for k in 0..rows {
                for j in 0..d {
                    let i = start + k as u64;
                    assert_eq!(buf[k * d + j], l.sample(i, j), "{:?} {i} {j}", l.order());
                    assert_eq!(buf32[k * d + j], l.sample_f32(i, j));
                }
            }
        }
    }
}

#[test]
fn natural_order_with_any_n_is_the_correctly_rounded_fraction() {
    // The Fibonacci lattice (1, 55) with N = 89, and a larger prime N.
    for (z, n) in [(vec![1u64, 55], 89u64), (vec![1, 76_545, 2_211], 1_000_003)] {
        let v = GeneratingVector::new(z.clone(), n).unwrap();
        let l = Lattice::from_vector(&v, z.len(), LatticeOrder::Natural { points: n }).unwrap();
        assert_eq!(l.len(), Some(n));
        for i in (0..n)
            .step_by((n / 89).max(1) as usize)
            .chain([n - 1, n, n + 5, u64::MAX])
        {
            for (j, &c) in z.iter().enumerate() {
                let k = ((i % n) as u128 * c as u128 % n as u128) as u64;
                // IEEE division of exact integers is correctly rounded.
                assert_eq!(l.sample(i, j), k as f64 / n as f64, "i {i} j {j}");
                assert_eq!(l.sample_f32(i, j), (k as f64 / n as f64) as f32);
            }
        }
    }
}

#[test]
fn a_random_shift_is_a_translation_modulo_one_and_the_tent_folds_it() {
    let plain = Lattice::new(4).unwrap();
    for seed in [0u64, 1, 99] {
        let s = plain.clone().shifted(seed);
        let t = plain.clone().with_tent();
        let mut shifts = Vec::new();
        for j in 0..4 {
            shifts.push(s.sample(0, j));
        }
        assert!(shifts.iter().any(|&x| x != 0.0));
        for i in [1u64, 2, 3, 77, 1000, N20 - 1] {
            for (j, &shift) in shifts.iter().enumerate() {
                let x = plain.sample(i, j);
                let y = s.sample(i, j);
                let back = (y - shift).rem_euclid(1.0);
                let diff = (back - x).abs().min(1.0 - (back - x).abs());
                assert!(
                    diff <= 2f64.powi(-52),
                    "seed {seed} i {i} j {j}: {x} vs {back}"
                );
                let folded = 1.0 - (2.0 * x - 1.0).abs();
                assert_eq!(
                    t.sample(i, j),
                    folded.min(sampling::float::ONE_MINUS_EPSILON)
                );
            }
        }
        // Different seeds, different shifts; the same seed, the same one.
        assert_eq!(plain.clone().shifted(seed).sample(5, 2), s.sample(5, 2));
    }
    assert_ne!(
        plain.clone().shifted(1).sample(0, 0),
        plain.clone().shifted(2).sample(0, 0)
    );
    // The tent's image of 1/2 stays below one.
    assert!(plain.clone().with_tent().sample(1, 0) < 1.0);
}

#[test]
fn the_sequence_kinds_build_the_kuo_lattice() {
    let opts = SequenceOptions {
        seed: 4,
        skip: 0,
        count: None,
    };
    let a = build_sequence(SequenceKind::Lattice, 3, &opts).unwrap();
    let b = build_sequence(SequenceKind::ShiftedLattice, 3, &opts).unwrap();
    let l = Lattice::new(3).unwrap();
    let ls = Lattice::new(3).unwrap().shifted(4);
    for i in [0u64, 1, 12345] {
        for j in 0..3 {
            assert_eq!(a.sample(i, j), l.sample(i, j));
            assert_eq!(b.sample(i, j), ls.sample(i, j));
        }
    }
    assert!(SequenceKind::ShiftedLattice.is_randomized());
    assert!(!SequenceKind::Lattice.is_randomized());
}

#[test]
fn bad_vectors_and_counts_are_typed_errors() {
    let kuo = GeneratingVector::kuo();
    assert!(matches!(
        Lattice::from_vector(&kuo, 9126, LatticeOrder::RadicalInverse),
        Err(Error::TooManyDimensions { max: 9125, .. })
    ));
    assert!(matches!(Lattice::new(0), Err(Error::ZeroDimensions)));
    assert!(matches!(
        Lattice::from_vector(&kuo, 2, LatticeOrder::Natural { points: 1 << 21 }),
        Err(Error::TooManyPoints { .. })
    ));
    let l = Lattice::new(2).unwrap();
    assert!(l.check_points(0, N20).is_ok());
    assert!(
        matches!(l.check_points(0, N20 + 1), Err(Error::TooManyPoints { requested, max }) if requested == N20 + 1 && max == N20)
    );
    assert!(l.check_points(u64::MAX, 2).is_err());
    for (text, what) in [
        ("1\n3.5\n", "not a positive integer"),
        ("1\nabc\n", "not a positive integer"),
        ("1\n-3\n", "not a positive integer"),
        ("1\n0\n", "is zero"),
        ("1\n6\n", "must be odd"),
        ("", "one dimension"),
        ("# max_points = x\n1\n", "max_points"),
    ] {
        let e = GeneratingVector::parse(text, Some(64))
            .unwrap_err()
            .to_string();
        assert!(e.contains(what), "{text:?}: {e}");
    }
    // A vector for a non-power-of-two N serves natural order only.
    let fib = GeneratingVector::new(vec![1, 55], 89).unwrap();
    assert!(Lattice::from_vector(&fib, 2, LatticeOrder::RadicalInverse).is_err());
    assert!(GeneratingVector::new(vec![1, 89], 89).is_err());
    let v = GeneratingVector::parse("# max_points = 16\n1\n\n# a comment\n5\n", None).unwrap();
    assert_eq!((v.components(), v.max_points()), (&[1u64, 5][..], 16));
}

#[test]
fn fast_cbc_equals_brute_force_cbc() {
    for &(n, alpha) in &[(31u64, 2u32), (61, 2), (127, 4), (251, 2), (257, 6)] {
        let w = Weights((1..=6).map(|j| 0.9f64.powi(j)).collect());
        let fast = cbc(6, n, &w, alpha).unwrap();
        let slow = cbc_brute_force(6, n, &w, alpha).unwrap();
        assert_eq!(fast.z, slow.z, "N = {n}, alpha = {alpha}");
        for (a, b) in fast.errors.iter().zip(&slow.errors) {
            // Both end in −1 + (a mean of terms near one): absolute rounding ~1e-16.
            assert!((a - b).abs() <= 1e-13, "{a} vs {b}");
        }
        // The error grows with the dimension (every component adds a positive term).
        assert!(fast.errors.windows(2).all(|e| e[1] > e[0]));
    }
}

#[test]
fn worst_case_error_equals_its_dual_lattice_sum() {
    // P_α = Σ over the dual lattice {h : h·z ≡ 0 mod N}, h ≠ 0, of Π_j r(h_j) with
    // r(0) = 1 and r(h) = γ_j / |h|^α: an independent formula, truncated at |h_j| ≤ H.
    let (n, z, alpha) = (101u64, [1u64, 40], 4u32);
    let w = Weights(vec![1.0, 0.5]);
    let direct = worst_case_error(&z, n, &w, alpha).unwrap();
    let h_max = 20_000i64;
    let r = |h: i64, g: f64| {
        if h == 0 {
            1.0
        } else {
            g / (h.abs() as f64).powi(alpha as i32)
        }
    };
    let mut dual = 0.0;
    for h1 in -h_max..=h_max {
        // h2 with h1 + 40 h2 ≡ 0 (mod 101): h2 ≡ −h1 · 40⁻¹.
        let inv40 = (1..101).find(|k| (40 * k) % 101 == 1).unwrap();
        let base = ((-h1).rem_euclid(101) * inv40) % 101;
        let mut h2 = base - 101 * ((h_max + base) / 101);
        while h2 <= h_max {
            if h1 != 0 || h2 != 0 {
                dual += r(h1, 1.0) * r(h2, 0.5);
            }
            h2 += 101;
        }
    }
    assert!((dual - direct).abs() <= 1e-9 * direct, "{dual} vs {direct}");
    // CBC's reported error is the direct formula of its vector.
    let rule = cbc(5, 1009, &Weights::inverse_square(5), 2).unwrap();
    let check = worst_case_error(&rule.z, 1009, &Weights::inverse_square(5), 2).unwrap();
    assert!((rule.errors[4] - check).abs() <= 1e-12 * check);
    // The CBC bound (Sloan, Kuo and Joe 2002, λ = 1): each component's minimum is at
    // most the mean over the candidates, so P_α(z_1 … z_s) ≤ Π_j (1 + 2ζ(α) γ_j) / (N − 1).
    let zeta2 = std::f64::consts::PI.powi(2) / 6.0;
    let mut bound = 1.0;
    for s in 0..5 {
        bound *= 1.0 + 2.0 * zeta2 / ((s + 1) * (s + 1)) as f64;
        assert!(
            rule.errors[s] <= bound / 1008.0,
            "s = {s}: {} > {}",
            rule.errors[s],
            bound / 1008.0
        );
    }
}

#[test]
fn cbc_refuses_bad_input() {
    let w = Weights::inverse_square(3);
    assert!(cbc(3, 1024, &w, 2).is_err()); // not prime
    assert!(cbc(3, 101, &w, 3).is_err()); // odd alpha
    assert!(cbc(0, 101, &w, 2).is_err());
    assert!(cbc(4, 101, &w, 2).is_err()); // 3 weights for 4 dims
    assert!(cbc(2, 101, &Weights(vec![1.0, f64::NAN]), 2).is_err());
    assert!(cbc(2, 101, &Weights(vec![1.0, 0.0]), 2).is_err());
}
