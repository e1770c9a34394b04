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

/// Indices anywhere, and crowded around the places where index arithmetic changes width:
/// 2^32 (u32 digit loops), 2^53 (exact f64 integers) and u64::MAX.
fn index() -> impl Strategy<Value = u64> {
    prop_oneof![
        any::<u64>(),
        0u64..1 << 20,
        (0u64..64).prop_map(|d| (1u64 << 32) - 32 + d),
        (0u64..64).prop_map(|d| (1u64 << 53) - 32 + d),
        (0u64..64).prop_map(|d| u64::MAX - d),
    ]
}

/// A sequence of kind `k` with up to `dims` dimensions (the kinds' own limits applied), and an
/// index bound: Hammersley sets are as large as allowed, leaped Halton multiplies the index.
fn build(k: SequenceKind, dims: usize, seed: u64) -> (Box<dyn Sequence>, u64) {
    let dims = match k {
        SequenceKind::Vdc => 1,
        SequenceKind::JitteredHammersley => 2,
        _ => dims,
    };
    // The largest sets: a jittered Hammersley set has at most 2^53 points.
    let count = if k == SequenceKind::JitteredHammersley {
        1 << 53
    } else {
        u64::MAX
    };
    let s = build_sequence(
        k,
        dims,
        &SequenceOptions {
            seed,
            skip: 0,
            count: Some(count),
        },
    )
    .unwrap();
    let bound = match k {
        SequenceKind::HaltonLeaped => u64::MAX / Halton::default_leap(dims),
        SequenceKind::Hammersley | SequenceKind::JitteredHammersley => count - 1,
        _ => u64::MAX,
    };
    (s, bound)
}

/// `x`'s cell among `cells` equal intervals of [0, 1).
fn cell(x: f64, cells: u64) -> u64 {
    (x * cells as f64) as u64
}

/// The cells among `cells` equal intervals of [0, 1) that `x` may stand for: its own and,
/// within 1e-9 of an edge, the neighbour across it. The outputs are exact values rounded once,
/// so an exact edge `j/b^k` can come out just below it (base 19: `fl(1806/6859)·6859 <
/// 1806`), while a value truly below an edge can lie closer to it than one rounding
/// (index 2^53 − 2 in base 2 is 1/2 − 2^-53): the cell is only known up to that.
fn cells_near(x: f64, cells: u64) -> (u64, u64) {
    let y = x * cells as f64;
    let cell = |v: f64| (v.max(0.0) as u64).min(cells - 1);
    (cell(y - 1e-9), cell(y + 1e-9))
}

/// Whether the points (by [`cells_near`]) can be put one per cell: earliest-deadline-first
/// over the candidate ranges, which finds a matching whenever one exists.
fn one_per_cell(points: &mut [(u64, u64)], cells: u64) -> Result<(), u64> {
    points.sort_unstable_by_key(|&(lo, hi)| (hi, lo));
    let mut used = vec![false; cells as usize];
    for &(lo, hi) in points.iter() {
        let free = (lo..=hi).find(|&c| !used[c as usize]).ok_or(lo)?;
        used[free as usize] = true;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn every_kind_stays_in_the_unit_interval_at_boundary_indices(k in kind(), index in index(), dims in 1usize..40, seed in any::<u64>()) {
        let (s, bound) = build(k, dims, seed);
        let index = index.min(bound);
        for d in 0..s.dims() {
            let (x, y) = (s.sample(index, d), s.sample_f32(index, d));
            prop_assert!((0.0..1.0).contains(&x), "{} index {} dim {}: {}", k, index, d, x);
            prop_assert!((0.0..1.0).contains(&y), "{} index {} dim {}: {}", k, index, d, y);
            // f32 rounds the exact value: within one f32 ulp of the f64 (half an ulp each,
            // plus 2^-24 absolute where the f32 path truncates to 24 bits).
            prop_assert!((x - f64::from(y)).abs() <= 2f64.powi(-24) + x * f64::from(f32::EPSILON), "{} index {} dim {}: {} vs {}", k, index, d, x, y);
        }
    }

    #[test]
    fn every_kind_fills_what_random_access_gives(k in kind(), start in index(), dims in 1usize..40, seed in any::<u64>()) {
        let (s, bound) = build(k, dims, seed);
        let start = start.min(bound - 40);
        let d = s.dims();
        let mut buf = vec![0.0; d * 37];
        s.fill(start, &mut buf);
        let mut f32s = vec![0.0f32; d];
        for (i, row) in buf.chunks_exact(d).enumerate() {
            let index = start + i as u64;
            s.point_f32(index, &mut f32s);
            for (dim, &x) in row.iter().enumerate() {
                prop_assert_eq!(x, s.sample(index, dim), "{} point {} dim {}", k, index, dim);
                prop_assert_eq!(f32s[dim], s.sample_f32(index, dim));
            }
        }
        // The iterator walks the same points.
        for (i, p) in s.sample_iter(start).take(5).enumerate() {
            prop_assert_eq!(&p[..], &buf[i * d..(i + 1) * d]);
        }
    }

    #[test]
    fn skipping_equals_stepping_for_every_kind(k in kind(), start in index(), skip in index(), dims in 1usize..12, seed in any::<u64>()) {
        let (s, bound) = build(k, dims, seed);
        let skip = skip.min(bound - 64);
        let start = start.min(bound - 32 - skip);
        let count = s.len().or(Some(u64::MAX));
        let skipped = build_sequence(k, s.dims(), &SequenceOptions { seed, skip, count }).unwrap();
        if let (Some(a), Some(b)) = (s.len(), skipped.len()) {
            prop_assert_eq!(b, a - skip);
        }
        let d = s.dims();
        let (mut a, mut b) = (vec![0.0; d * 16], vec![0.0; d * 16]);
        skipped.fill(start, &mut a);
        s.fill(start + skip, &mut b);
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(skipped.sample(start, d - 1), s.sample(start + skip, d - 1));
    }

    #[test]
    fn sobol_fast_forward_and_f32_fill_agree_with_random_access(start in index(), n in 0u64..5000, scr in 0u8..4, seed in any::<u64>()) {
        let scramble = [SobolScramble::None, SobolScramble::Shift { seed }, SobolScramble::Lms { seed }, SobolScramble::Owen { seed }][scr as usize];
        let s = Sobol::scrambled(5, scramble).unwrap();
        let start = start.min(u64::MAX - n - 8);
        let mut it = s.gray_iter(start);
        it.fast_forward(n);
        prop_assert_eq!(it.position(), Some(start + n));
        let mut p = [0.0; 5];
        prop_assert!(it.next_into(&mut p));
        // Gray-code position q is the point of index q ^ (q >> 1).
        let q = start + n;
        for (d, &x) in p.iter().enumerate() {
            prop_assert_eq!(x, s.sample(q ^ (q >> 1), d));
        }
        let (mut a, mut b) = (vec![0.0f64; 5 * 8], vec![0.0f32; 5 * 8]);
        s.fill(start, &mut a);
        s.fill_f32(start, &mut b);
        for (i, (&x, &y)) in a.iter().zip(&b).enumerate() {
            prop_assert_eq!(y, s.sample_f32(start + (i / 5) as u64, i % 5));
            prop_assert!((x - f64::from(y)).abs() <= 2f64.powi(-24), "{} vs {}", x, y);
        }
    }

    #[test]
    fn halton_scramblings_are_nested_bijections_per_digit_level(dim in 0usize..24, k in 1u32..4, m in index(), t in 1u64..1000, seed in any::<u64>(), r in 0u8..4) {
        let randomizer = [Randomizer::None, Randomizer::Faure, Randomizer::Permutation { seed }, Randomizer::Owen { seed }][r as usize];
        let h = Halton::scrambled(24, randomizer).unwrap();
        let b = u64::from(h.bases()[dim]);
        let mut bk = b;
        for _ in 1..k {
            if bk * b > 1 << 14 { break; }
            bk *= b;
        }
        // Nested: indices equal mod b^k share their first k radical-inverse digits, and the
        // scrambled values stay in one b-adic interval of length b^-k.
        let i = m.min(u64::MAX - t * bk);
        let j = i + t * bk;
        let (ci, cj) = (cells_near(h.sample(i, dim), bk), cells_near(h.sample(j, dim), bk));
        prop_assert!(ci.0 <= cj.1 && cj.0 <= ci.1, "base {} level {}: {} vs {}: {:?} {:?}", b, bk, i, j, ci, cj);
        // Bijective: an aligned block of b^k indices lands one per interval.
        let start = (m / bk).saturating_sub(1) * bk;
        let mut block: Vec<_> = (start..start + bk).map(|i| cells_near(h.sample(i, dim), bk)).collect();
        let placed = one_per_cell(&mut block, bk);
        prop_assert!(placed.is_ok(), "base {} level {}: the block at {} has no point for cell {:?}", b, bk, start, placed);
    }

    #[test]
    fn digit_permutations_act_on_each_digit_alone(dim in 0usize..24, level in 0u32..3, i in 0u64..1 << 40, j in 0u64..1 << 40, seed in any::<u64>(), r in 0u8..3) {
        // Unlike Owen's nested scrambling, a digit permutation maps digit k of the radical
        // inverse to digit k of the output whatever the other digits are.
        let randomizer = [Randomizer::None, Randomizer::Faure, Randomizer::Permutation { seed }][r as usize];
        let h = Halton::scrambled(24, randomizer).unwrap();
        let b = u64::from(h.bases()[dim]);
        let p = b.pow(level);
        let digit = |x: u64| (x / p) % b;
        // j with i's index digit `level` in place of its own.
        let j = j - digit(j) * p + digit(i) * p;
        let out_digit = |x: f64| cell(x, p * b) % b;
        prop_assert_eq!(out_digit(h.sample(i, dim)), out_digit(h.sample(j, dim)), "base {} digit {}: {} vs {}", b, level, i, j);
    }

    #[test]
    fn sobol_blocks_of_two_to_the_k_stratify_every_dimension(k in 1u32..12, m in index(), dims in prop::collection::vec(0usize..80, 3), scr in 0u8..4, seed in any::<u64>()) {
        // Each coordinate of a digital (0,1)-sequence: any aligned block of 2^k points has one
        // point in each interval of length 2^-k; every Sobol randomisation keeps that.
        let scramble = [SobolScramble::None, SobolScramble::Shift { seed }, SobolScramble::Lms { seed }, SobolScramble::Owen { seed }][scr as usize];
        // 80 dimensions: past the byte-table ones (64) too.
        let s = Sobol::scrambled(80, scramble).unwrap();
        let n = 1u64 << k;
        let start = (m >> k).saturating_sub(1) << k;
        let mut buf = vec![0.0; n as usize * 80];
        s.fill(start, &mut buf);
        for &d in &dims {
            let mut seen = vec![false; n as usize];
            for row in buf.chunks_exact(80) {
                let c = cell(row[d], n) as usize;
                prop_assert!(!seen[c], "dim {} block {} size {}: cell {} twice", d, start, n, c);
                seen[c] = true;
            }
        }
    }
}

// ------------------------------------------------ Owen scrambling is not a digital shift

/// Worst z-scores of the statistics that tell a nested uniform (Owen) scrambling of 64-bit
/// binary fractions apart from a digital shift. `scr(x, s)` scrambles `x` with the `s`-th of
/// `seeds` randomisations. Under Owen scrambling output digit `k+1` is input digit `k+1`
/// XOR a flip that is a fair coin for every `k`-digit prefix, independent across prefixes;
/// a digital shift uses one flip per level for every prefix, the identity none.
#[derive(Debug)]
struct OwenStats {
    /// Each output digit of a fixed input is 1 for half of the seeds.
    bit: f64,
    /// For two inputs whose prefixes differ (at any digit `j < k`), the flips of digit
    /// `k+1` agree for half of the seeds.
    pair: f64,
    /// The digit `k` and prefix digit `j` of the worst pair statistic.
    pair_at: (u32, u32),
    /// For one seed, half of the `2^k` prefixes flip digit `k+1` (k = 6 … 12).
    prefix: f64,
}

fn owen_stats(seeds: usize, scr: impl Fn(u64, usize) -> u64) -> OwenStats {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    let mut rng = SmallRng::seed_from_u64(0x0e4e);
    let z = |count: usize, trials: usize| {
        (count as f64 - trials as f64 / 2.0).abs() / (trials as f64 / 4.0).sqrt()
    };
    // Digit k (0-based from the most significant) of x.
    let digit = |x: u64, k: u32| (x >> (63 - k)) & 1;
    let mut bit = 0.0f64;
    for _ in 0..8 {
        let x: u64 = rng.random();
        let mut ones = [0usize; 64];
        for s in 0..seeds {
            let y = scr(x, s);
            for (k, o) in ones.iter_mut().enumerate() {
                *o += digit(y, k as u32) as usize;
            }
        }
        bit = ones.iter().fold(bit, |m, &o| m.max(z(o, seeds)));
    }
    let (mut pair, mut pair_at) = (0.0f64, (0, 0));
    for k in 1..64u32 {
        for j in 0..k {
            let x: u64 = rng.random();
            let y = x ^ (1 << (63 - j));
            let agree = (0..seeds)
                .filter(|&s| digit(scr(x, s) ^ x, k) == digit(scr(y, s) ^ y, k))
                .count();
            if z(agree, seeds) > pair {
                (pair, pair_at) = (z(agree, seeds), (k, j));
            }
        }
    }
    let mut prefix = 0.0f64;
    for s in 0..seeds.min(64) {
        for k in 6..=12u32 {
            let tail: u64 = rng.random::<u64>() >> k;
            let flips = (0..1u64 << k)
                .filter(|&p| {
                    let x = (p << (64 - k)) | tail;
                    digit(scr(x, s) ^ x, k) == 1
                })
                .count();
            prefix = prefix.max(z(flips, 1 << k));
        }
    }
    OwenStats {
        bit,
        pair,
        pair_at,
        prefix,
    }
}

/// Bound on the worst of about 2,000 z-scores of fair coins: a false alarm has probability
/// below 1e-4 (and the seeds are fixed, so a pass is reproducible).
const Z_MAX: f64 = 5.5;

#[test]
fn owen_scrambling_flips_each_digit_by_an_independent_coin_per_prefix() {
    const SEEDS: usize = 1024;
    let seeds: Vec<u64> = (0..SEEDS as u64)
        .map(sampling::scramble::splitmix64)
        .collect();
    let owen = owen_stats(SEEDS, |x, s| owen_scramble(x, seeds[s]));
    eprintln!(
        "owen_scramble: {owen:?} (worst pair: digit {} for prefixes differing in digit {})",
        owen.pair_at.0 + 1,
        owen.pair_at.1 + 1
    );
    assert!(
        owen.bit < Z_MAX && owen.pair < Z_MAX && owen.prefix < Z_MAX,
        "owen_scramble: {owen:?}"
    );
    // The same through the Sobol sequence: dimension 0 is the van der Corput sequence, whose
    // point of index `x.reverse_bits()` is the fraction `x`, so any input is reachable.
    let sobols: Vec<Sobol> = seeds
        .iter()
        .map(|&seed| Sobol::scrambled(1, SobolScramble::Owen { seed }).unwrap())
        .collect();
    let sobol = owen_stats(SEEDS, |x, s| sobols[s].sample_bits(x.reverse_bits(), 0));
    eprintln!("Owen-Sobol, dimension 0: {sobol:?}");
    assert!(
        sobol.bit < Z_MAX && sobol.pair < Z_MAX && sobol.prefix < Z_MAX,
        "Owen-Sobol: {sobol:?}"
    );
}

#[test]
fn the_owen_statistics_reject_a_digital_shift_and_the_identity() {
    // The statistics above have power: a digital shift (the crate's own and a plain XOR)
    // passes the per-digit uniformity but fails both prefix tests, the identity fails all.
    const SEEDS: usize = 1024;
    let seeds: Vec<u64> = (0..SEEDS as u64)
        .map(sampling::scramble::splitmix64)
        .collect();
    let xor = owen_stats(SEEDS, |x, s| x ^ seeds[s]);
    let shifts: Vec<Sobol> = seeds
        .iter()
        .map(|&seed| Sobol::scrambled(1, SobolScramble::Shift { seed }).unwrap())
        .collect();
    let shift = owen_stats(SEEDS, |x, s| shifts[s].sample_bits(x.reverse_bits(), 0));
    let identity = owen_stats(SEEDS, |x, _| x);
    eprintln!("xor: {xor:?}\nSobol shift: {shift:?}\nidentity: {identity:?}");
    for (name, st) in [("xor", &xor), ("Sobol shift", &shift)] {
        assert!(st.bit < Z_MAX, "{name}: {st:?}");
        // Every pair agrees: z = √SEEDS = 32; every prefix flips alike: z = 2^(k/2) ≥ 8.
        assert!(st.pair >= 30.0 && st.prefix >= 8.0, "{name}: {st:?}");
    }
    assert!(identity.bit >= 30.0 && identity.pair >= 30.0 && identity.prefix >= 8.0);
}

/// The cases that showed cells must allow for one rounding: the first `b^k ≤ 2^14` points of
/// plain Halton fall one per b-adic interval in every one of the first 24 bases.
#[test]
fn plain_halton_blocks_fill_every_cell_once() {
    let h = Halton::scrambled(24, Randomizer::None).unwrap();
    for (dim, &b) in h.bases().iter().enumerate() {
        let b = u64::from(b);
        let mut bk = b;
        while bk * b <= 1 << 14 {
            bk *= b;
        }
        let mut block: Vec<_> = (0..bk).map(|i| cells_near(h.sample(i, dim), bk)).collect();
        assert_eq!(one_per_cell(&mut block, bk), Ok(()), "base {b}, {bk} cells");
        // And the edge case at 2^53 in base 2.
        if b == 2 {
            let top = 1u64 << 53;
            let mut pair: Vec<_> = (top - 2..top)
                .map(|i| cells_near(h.sample(i, dim), 2))
                .collect();
            assert_eq!(one_per_cell(&mut pair, 2), Ok(()));
        }
    }
}
