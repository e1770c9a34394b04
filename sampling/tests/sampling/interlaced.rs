//! Interlaced (higher-order) Sobol nets: identity with QMCPy 2.4, the interlacing
//! definition against plain Sobol points, t-values against box counting, the
//! randomisations' structure, the higher-order rate, and bad input.

use sampling::scramble::splitmix64;
use sampling::sobol::direction_vectors;
use sampling::sobol::interlaced::interlace;
use sampling::sobol::netquality::t_value;
use sampling::{
    Error, InterlacedScramble, InterlacedSobol, Sequence, SequenceKind, SequenceOptions, Sobol,
    build_sequence,
};

const N20: u64 = 1 << 20;

/// (alpha, checksums, (index, 63-bit integers, f64 bit patterns))
type Alpha = (u32, Vec<u64>, Vec<(u64, Vec<u64>, Vec<u64>)>);

fn fixture() -> Vec<Alpha> {
    let mut out: Vec<Alpha> = Vec::new();
    for line in include_str!("../data/qmcpy_interlaced.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
    {
        let mut f = line.split_whitespace();
        match f.next().unwrap() {
            "alpha" => out.push((f.next().unwrap().parse().unwrap(), Vec::new(), Vec::new())),
            "checksum" => out.last_mut().unwrap().1 = f.map(|x| x.parse().unwrap()).collect(),
            i => {
                let rest: Vec<&str> = f.collect();
                let bar = rest.iter().position(|&x| x == "|").unwrap();
                let ints = rest[..bar].iter().map(|x| x.parse().unwrap()).collect();
                let bits = rest[bar + 1..]
                    .iter()
                    .map(|x| u64::from_str_radix(x, 16).unwrap())
                    .collect();
                out.last_mut()
                    .unwrap()
                    .2
                    .push((i.parse().unwrap(), ints, bits));
            }
        }
    }
    out
}

#[test]
fn identical_to_qmcpy_digital_net_b2_with_alpha_2_and_3_below_2_pow_20() {
    let fx = fixture();
    assert_eq!(fx.len(), 2);
    for (alpha, sums, samples) in &fx {
        let d = sums.len();
        let net = InterlacedSobol::new(d, *alpha).unwrap();
        for (i, ints, bits) in samples {
            for j in 0..d {
                // Our coordinates are 64-bit fractions with a zero last bit: QMCPy's / 2^63.
                assert_eq!(
                    net.sample_bits(*i, j) >> 1,
                    ints[j],
                    "alpha {alpha} i {i} j {j}"
                );
                assert_eq!(
                    net.sample(*i, j).to_bits(),
                    bits[j],
                    "f64 alpha {alpha} i {i} j {j}"
                );
            }
        }
        let mut ours = vec![0u64; d];
        for i in 0..N20 {
            let h = splitmix64(i);
            for (j, o) in ours.iter_mut().enumerate() {
                *o = o.wrapping_add(splitmix64((net.sample_bits(i, j) >> 1) ^ h));
            }
        }
        assert_eq!(&ours, sums, "alpha {alpha}");
    }
}

#[test]
fn each_coordinate_interlaces_the_digits_of_alpha_sobol_coordinates() {
    for alpha in 1..=4u32 {
        let d = 5;
        let net = InterlacedSobol::new(d, alpha).unwrap();
        let sobol = Sobol::new(d * alpha as usize).unwrap();
        for i in [
            0u64,
            1,
            2,
            3,
            1000,
            (1 << 32) - 1,
            1 << 32,
            1 << 53,
            u64::MAX,
        ] {
            for j in 0..d {
                let parts: Vec<u64> = (0..alpha as usize)
                    .map(|c| sobol.sample_bits(i, j * alpha as usize + c))
                    .collect();
                // Digit by digit, without the crate's interlace().
                let mut want = 0u64;
                for t in 0..63u32 {
                    let bit = (parts[(t % alpha) as usize] >> (63 - t / alpha)) & 1;
                    want |= bit << (63 - t);
                }
                assert_eq!(net.sample_bits(i, j), want, "alpha {alpha} i {i} j {j}");
                assert_eq!(interlace(&parts), want);
                let x = net.sample(i, j);
                assert!((0.0..1.0).contains(&x));
                assert_eq!(
                    x,
                    ((want as f64) / 2f64.powi(64)).min(sampling::float::ONE_MINUS_EPSILON)
                );
            }
        }
    }
}

/// The t-value by counting: the smallest t for which every elementary box of volume
/// 2^{t−m} holds exactly 2^t of the first 2^m points.
fn t_by_counting(pts: &[Vec<u64>], m: u32) -> u32 {
    let d = pts[0].len();
    'next_t: for t in 0..=m {
        let k = m - t;
        // Every composition of k into d parts.
        let mut comp = vec![0u32; d];
        loop {
            if comp.iter().sum::<u32>() == k {
                let mut counts = std::collections::HashMap::new();
                for p in pts {
                    let key: Vec<u64> = p
                        .iter()
                        .zip(&comp)
                        .map(|(&x, &c)| if c == 0 { 0 } else { x >> (64 - c) })
                        .collect();
                    *counts.entry(key).or_insert(0u64) += 1;
                }
                if counts.len() as u64 != 1 << k || counts.values().any(|&c| c != 1 << t) {
                    continue 'next_t;
                }
            }
            // Next tuple in 0..=k per coordinate.
            let mut j = 0;
            while j < d && comp[j] == k {
                comp[j] = 0;
                j += 1;
            }
            if j == d {
                return t;
            }
            comp[j] += 1;
        }
    }
    m
}

#[test]
fn t_values_from_the_matrices_equal_box_counting() {
    let sobol_mats = direction_vectors(4);
    for m in [4u32, 6, 8] {
        let sobol = Sobol::new(4).unwrap();
        let pts: Vec<Vec<u64>> = (0..1u64 << m)
            .map(|i| (0..4).map(|j| sobol.sample_bits(i, j)).collect())
            .collect();
        for d in 2..=4 {
            let sub: Vec<Vec<u64>> = pts.iter().map(|p| p[..d].to_vec()).collect();
            assert_eq!(
                t_value(&sobol_mats[..d], m).unwrap(),
                t_by_counting(&sub, m),
                "Sobol d {d} m {m}"
            );
        }
        for alpha in [2u32, 3] {
            let net = InterlacedSobol::new(2, alpha).unwrap();
            let pts: Vec<Vec<u64>> = (0..1u64 << m)
                .map(|i| (0..2).map(|j| net.sample_bits(i, j)).collect())
                .collect();
            assert_eq!(
                t_value(net.matrices(), m).unwrap(),
                t_by_counting(&pts, m),
                "interlaced alpha {alpha} m {m}"
            );
        }
    }
    // The first two Sobol dimensions form a (0, m, 2)-net for every m.
    assert_eq!(t_value(&sobol_mats[..2], 20).unwrap(), 0);
}

#[test]
fn randomisations_keep_the_net_structure() {
    let plain = InterlacedSobol::new(3, 2).unwrap();
    for seed in [1u64, 2, 77] {
        // A digital shift: XOR differences between points are unchanged.
        let ds = InterlacedSobol::scrambled(3, 2, InterlacedScramble::Shift { seed }).unwrap();
        for i in [1u64, 5, 1000, 1 << 40] {
            for j in 0..3 {
                assert_eq!(
                    ds.sample_bits(i, j) ^ ds.sample_bits(0, j),
                    plain.sample_bits(i, j)
                );
                assert_eq!(ds.sample_bits(i, j) & 1, 0, "63 digits");
            }
        }
        // Linear scrambling before interlacing keeps the span of every leading block
        // of rows, hence the t-value of the interlaced net.
        let lms = InterlacedSobol::scrambled(3, 2, InterlacedScramble::Lms { seed }).unwrap();
        assert_ne!(lms.matrices(), plain.matrices());
        for m in [6u32, 10] {
            assert_eq!(
                t_value(lms.matrices(), m).unwrap(),
                t_value(plain.matrices(), m).unwrap()
            );
        }
        let mut a = vec![0.0; 3 * 40];
        lms.fill(7, &mut a);
        for (k, row) in a.chunks_exact(3).enumerate() {
            for (j, &x) in row.iter().enumerate() {
                assert_eq!(x, lms.sample(7 + k as u64, j));
                assert!((0.0..1.0).contains(&x));
            }
        }
    }
    let opts = SequenceOptions {
        seed: 3,
        skip: 0,
        count: None,
    };
    let k = build_sequence(SequenceKind::LmsInterlacedSobol, 2, &opts).unwrap();
    let direct = InterlacedSobol::scrambled(2, 2, InterlacedScramble::Lms { seed: 3 }).unwrap();
    assert_eq!(k.sample(9, 1), direct.sample(9, 1));
}

/// A smooth non-periodic integrand with known integral: f(x) = Π_j (1 + (x_j − 1/2)^3 + x_j^2 − 1/3), ∫ f = 1.
fn smooth(x: &[f64]) -> f64 {
    x.iter()
        .map(|&t| 1.0 + (t - 0.5).powi(3) + t * t - 1.0 / 3.0)
        .product()
}

#[test]
fn order_two_nets_beat_plain_sobol_on_a_smooth_integrand() {
    // Mean absolute error over digital shifts at N = 2^14: the order-2 net's error is
    // O(N^-2 log^2d N) against plain Sobol's O(N^-1 …) (Dick 2008); at this N the
    // interlaced error must be far below Sobol's.
    let (d, n) = (2usize, 1usize << 14);
    let mut err = [0.0f64; 2];
    for seed in 0..8u64 {
        let nets: [Box<dyn Sequence>; 2] = [
            Box::new(Sobol::scrambled(d, sampling::SobolScramble::Shift { seed }).unwrap()),
            Box::new(InterlacedSobol::scrambled(d, 2, InterlacedScramble::Shift { seed }).unwrap()),
        ];
        for (e, s) in err.iter_mut().zip(&nets) {
            let mut buf = vec![0.0; n * d];
            s.fill(0, &mut buf);
            let mean: f64 = buf.chunks_exact(d).map(smooth).sum::<f64>() / n as f64;
            *e += (mean - 1.0).abs() / 8.0;
        }
    }
    assert!(
        err[1] < err[0] / 10.0,
        "sobol {} interlaced {}",
        err[0],
        err[1]
    );
}

#[test]
fn bad_alpha_and_dimensions_are_typed_errors() {
    assert!(matches!(
        InterlacedSobol::new(2, 0),
        Err(Error::InvalidParameter(_))
    ));
    assert!(matches!(
        InterlacedSobol::new(2, 9),
        Err(Error::InvalidParameter(_))
    ));
    assert!(matches!(
        InterlacedSobol::new(0, 2),
        Err(Error::ZeroDimensions)
    ));
    assert!(matches!(
        InterlacedSobol::new(10_601, 2),
        Err(Error::TooManyDimensions { max: 10_600, .. })
    ));
    assert!(InterlacedSobol::new(10_600, 2).is_ok());
    assert!(matches!(
        InterlacedSobol::new(7_068, 3),
        Err(Error::TooManyDimensions { max: 7_067, .. })
    ));
}
