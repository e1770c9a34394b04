//! Property tests over arbitrary indices, dimensions and seeds.

use proptest::prelude::*;
use sampling::scramble::{hashed_permutation, owen_scramble};
use sampling::{
    Halton, Randomizer, Sequence, SequenceKind, SequenceOptions, Sobol, SobolScramble,
    build_sequence,
};

fn kind() -> impl Strategy<Value = SequenceKind> {
    prop::sample::select(SequenceKind::ALL.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn outputs_are_in_the_half_open_unit_interval(k in kind(), index in any::<u64>(), dim in 0usize..24, seed in any::<u64>()) {
        let dims = match k { SequenceKind::Vdc => 1, SequenceKind::JitteredHammersley => 2, _ => 24 };
        let dim = dim % dims;
        let s = build_sequence(k, dims, &SequenceOptions { seed, skip: 0, count: Some(1 << 40) }).unwrap();
        let index = if k == SequenceKind::HaltonLeaped { index / 409 } else { index };
        let x = s.sample(index, dim);
        let y = s.sample_f32(index, dim);
        prop_assert!((0.0..1.0).contains(&x), "{} {} {}: {}", k, index, dim, x);
        prop_assert!((0.0..1.0).contains(&y), "{} {} {}: {}", k, index, dim, y);
        // f32 and f64 agree to f32 precision.
        prop_assert!((x - y as f64).abs() <= 2f64.powi(-24) + x * f32::EPSILON as f64);
    }

    #[test]
    fn random_access_equals_sequential_at_any_start(start in any::<u64>(), seed in any::<u64>(), scr in 0u8..4) {
        let start = start.min(u64::MAX - 40);
        let scramble = [SobolScramble::None, SobolScramble::Shift { seed }, SobolScramble::Lms { seed }, SobolScramble::Owen { seed }][scr as usize];
        let s = Sobol::scrambled(70, scramble).unwrap(); // past the byte-table dimensions too
        let mut buf = vec![0.0; 70 * 33];
        s.fill(start, &mut buf);
        for (k, row) in buf.chunks_exact(70).enumerate() {
            for d in [0usize, 1, 5, 63, 64, 69] {
                prop_assert_eq!(row[d], s.sample(start + k as u64, d));
            }
        }
    }

    #[test]
    fn halton_fill_equals_random_access(start in any::<u64>(), seed in any::<u64>(), r in 0u8..4, small in any::<bool>()) {
        // Starts below 2^20 cross many chunk boundaries; arbitrary ones reach the wide paths.
        let start = if small { start % (1 << 20) } else { start.min(u64::MAX - 700) };
        let randomizer = [Randomizer::None, Randomizer::Faure, Randomizer::Permutation { seed }, Randomizer::Owen { seed }][r as usize];
        let h = Halton::scrambled(12, randomizer).unwrap();
        let mut buf = vec![0.0; 12 * 700];
        h.fill(start, &mut buf);
        for (k, row) in buf.chunks_exact(12).enumerate() {
            for (d, &x) in row.iter().enumerate() {
                prop_assert_eq!(x, h.sample(start + k as u64, d), "point {} dim {}", k, d);
            }
        }
    }

    #[test]
    fn fast_forward_equals_stepping(start in 0u64..1 << 40, n in 0u64..300, seed in any::<u64>()) {
        let s = Sobol::scrambled(3, SobolScramble::Owen { seed }).unwrap();
        let mut a = s.gray_iter(start);
        a.fast_forward(n);
        let mut b = s.gray_iter(start);
        for _ in 0..n { b.next(); }
        prop_assert_eq!(a.next(), b.next());
    }

    #[test]
    fn hashed_digit_permutations_are_bijections(b in 2u32..2000, hash in any::<u64>()) {
        let mut seen = vec![false; b as usize];
        for d in 0..b {
            let p = hashed_permutation(d, b, hash);
            prop_assert!(p < b && !seen[p as usize]);
            seen[p as usize] = true;
        }
    }

    #[test]
    fn owen_scrambling_is_nested(x in any::<u64>(), y in any::<u64>(), seed in any::<u64>()) {
        // Two fractions that share their first k digits are mapped to fractions that share
        // their first k digits (and differ at digit k+1 iff the inputs did): a nested bijection.
        let (sx, sy) = (owen_scramble(x, seed), owen_scramble(y, seed));
        let common = (x ^ y).leading_zeros();
        prop_assert_eq!((sx ^ sy).leading_zeros(), common);
    }

    #[test]
    fn digit_permutations_are_bijections_on_each_digit_level(seed in any::<u64>(), k in 1u32..4) {
        // The first 3^k scrambled base-3 values fall one per interval of length 3^-k.
        let h = Halton::scrambled(2, Randomizer::Permutation { seed }).unwrap();
        let o = Halton::scrambled(2, Randomizer::Owen { seed }).unwrap();
        let n = 3u64.pow(k);
        for s in [&h, &o] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let c = (s.sample(i, 1) * n as f64) as usize;
                prop_assert!(!seen[c]);
                seen[c] = true;
            }
        }
    }
}
