//! The arithmetic kernels under the sequences: constant division, float conversions.

use crate::common::is_correctly_rounded;
use rand::{Rng, SeedableRng};
use sampling::float::{fixed_to_f32, fixed_to_f64, round_ratio};
use sampling::halton::digits::FastDiv;

fn edge_numerators(d: u64) -> Vec<u64> {
    let mut v = vec![0, 1, 2, u64::MAX, u64::MAX - 1, 1 << 63, (1 << 63) - 1];
    for k in [1u64, 2, 3] {
        for m in [d.saturating_mul(k), d.saturating_mul(u64::MAX / d)] {
            v.extend([m.saturating_sub(1), m, m.saturating_add(1)]);
        }
    }
    for s in 0..64 {
        v.extend([1u64 << s, (1u64 << s).wrapping_sub(1), (1u64 << s) + 1]);
    }
    v
}

#[test]
fn fast_division_is_exact_for_every_kind_of_divisor() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(1);
    let mut divisors: Vec<u64> = sampling::halton::primes::PRIMES[..200]
        .iter()
        .map(|&p| p as u64)
        .collect();
    divisors.extend([
        1,
        2,
        3,
        243,
        729,
        2187,
        3125,
        4096,
        4095,
        104_729,
        u32::MAX as u64,
        u64::MAX,
        u64::MAX - 1,
    ]);
    divisors.extend(
        (0..200)
            .map(|_| rng.random::<u64>() >> rng.random_range(0..63))
            .map(|d| d.max(1)),
    );
    for &d in &divisors {
        let f = FastDiv::new(d);
        for n in edge_numerators(d)
            .into_iter()
            .chain((0..2000).map(|_| rng.random::<u64>()))
        {
            assert_eq!(f.div(n), n / d, "{n} / {d}");
            assert_eq!(f.div_rem(n).1, n % d, "{n} % {d}");
        }
    }
}

const TWO_64: u128 = 1 << 64;

#[test]
fn fixed_point_conversions_round_correctly() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(2);
    let mut xs: Vec<u64> = (0..20_000)
        .map(|_| rng.random::<u64>() >> rng.random_range(0..64))
        .collect();
    // f32 and f64 rounding midpoints with and without sticky bits below them.
    for _ in 0..2000 {
        let top = rng.random::<u64>() | (1 << 63);
        let m32 = (top & !((1u64 << 40) - 1)) | (1 << 39);
        let m64 = (top & !((1u64 << 11) - 1)) | (1 << 10);
        xs.extend([
            m32,
            m32 + 1,
            m32 - 1,
            m64,
            m64 + 1,
            m64 - 1,
            m32 >> 7,
            (m32 >> 7) + 1,
        ]);
    }
    xs.extend([0, 1, u64::MAX, u64::MAX - 1, 1 << 63, (1 << 40) - 1]);
    for x in xs {
        assert!(
            is_correctly_rounded(fixed_to_f64(x), x as u128, TWO_64, 53),
            "f64 of {x:#x}"
        );
        assert!(
            is_correctly_rounded(fixed_to_f32(x) as f64, x as u128, TWO_64, 24),
            "f32 of {x:#x}"
        );
    }
}

#[test]
fn exact_ratio_rounding_matches_big_integer_arithmetic() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    for _ in 0..20_000 {
        let den = (rng.random::<u128>() >> rng.random_range(41..127)).max(2);
        let num = rng.random::<u128>() % den;
        for mantissa in [24, 53] {
            let x = round_ratio(num, den, mantissa);
            assert!(
                is_correctly_rounded(x, num, den, mantissa),
                "{num}/{den} to {mantissa} bits: {x}"
            );
        }
    }
}
