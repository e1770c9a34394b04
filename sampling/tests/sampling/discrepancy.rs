//! Discrepancy measures against closed forms, published values, exact rational
//! arithmetic and independent implementations; the seed's claims about sequences.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use proptest::prelude::*;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use sampling::discrepancy::{
    DiscrepancyError, L2Accumulator, L2Method, Method, PointSet, StarOptions, centered_squared,
    l2_squared, l2_star, l2_star_squared, mixture_squared, projections, star_bounds,
    star_discrepancy, star_exact, symmetric_squared, wrap_around_squared,
};
use sampling::{Halton, Hammersley, Randomizer, Sequence, Sobol};

type Q = BigRational;

fn q(n: i64, d: i64) -> Q {
    Q::new(BigInt::from(n), BigInt::from(d))
}

fn qf(x: f64) -> Q {
    Q::from_float(x).expect("finite")
}

fn random_points(n: usize, d: usize, seed: u64) -> Vec<f64> {
    let mut rng = SmallRng::seed_from_u64(seed);
    (0..n * d).map(|_| rng.random::<f64>()).collect()
}

/// Dyadic points `k/2^bits`: exact in `f64`, so the rational reference sees the same input.
fn dyadic_points(n: usize, d: usize, bits: u32, seed: u64) -> Vec<f64> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let m = 1u64 << bits;
    (0..n * d)
        .map(|_| rng.random_range(0..=m) as f64 / m as f64)
        .collect()
}

/// Radical inverse as an exact fraction `(num, den)`, independent of the crate's.
fn radical_inverse(mut i: u64, b: u64) -> (u64, u64) {
    let (mut num, mut den) = (0, 1);
    while i > 0 {
        num = num * b + i % b;
        den *= b;
        i /= b;
    }
    (num, den)
}

fn sequence_points<S: Sequence>(s: &S, n: usize) -> Vec<f64> {
    let d = s.dims();
    let mut out = vec![0.0; n * d];
    for (i, p) in out.chunks_mut(d).enumerate() {
        s.point(i as u64, p);
    }
    out
}

mod exact {
    //! Exact rational references: the kernel formulas, and the L2-star and star
    //! discrepancies straight from their definitions.
    use super::*;

    pub fn l2_squared(pts: &[Vec<Q>], method: L2Method) -> Q {
        let n = pts.len() as i64;
        let d = pts[0].len();
        let h = q(1, 2);
        let a = |x: &Q| (x - &h).abs();
        type Single<'a> = Box<dyn Fn(&Q) -> Q + 'a>;
        type Pair<'a> = Box<dyn Fn(&Q, &Q) -> Q + 'a>;
        let (full, single, pair): (Q, Single<'_>, Pair<'_>) = match method {
            L2Method::L2Star => (
                q(1, 3),
                Box::new(|x| (Q::one() - x * x) / q(2, 1)),
                Box::new(|x, y| Q::one() - if x > y { x.clone() } else { y.clone() }),
            ),
            L2Method::Centered => (
                q(13, 12),
                Box::new(move |x| Q::one() + a(x) / q(2, 1) - a(x) * a(x) / q(2, 1)),
                Box::new(move |x, y| Q::one() + (a(x) + a(y) - (x - y).abs()) / q(2, 1)),
            ),
            L2Method::WrapAround => (
                q(4, 3),
                Box::new(|_| q(4, 3)),
                Box::new(|x, y| {
                    let u = (x - y).abs();
                    q(3, 2) - &u * (Q::one() - &u)
                }),
            ),
            L2Method::Mixture => (
                q(19, 12),
                Box::new(move |x| q(5, 3) - a(x) / q(4, 1) - a(x) * a(x) / q(4, 1)),
                Box::new(move |x, y| {
                    let u = (x - y).abs();
                    q(15, 8) - a(x) / q(4, 1) - a(y) / q(4, 1) - q(3, 4) * &u + &u * &u / q(2, 1)
                }),
            ),
            L2Method::Symmetric => (
                q(4, 3),
                Box::new(|x| Q::one() + q(2, 1) * x - q(2, 1) * x * x),
                Box::new(|x, y| q(2, 1) * (Q::one() - (x - y).abs())),
            ),
        };
        let mut s1 = Q::zero();
        let mut s2 = Q::zero();
        for p in pts {
            s1 += p.iter().map(&single).fold(Q::one(), |acc, v| acc * v);
            for r in pts {
                s2 += p
                    .iter()
                    .zip(r)
                    .map(|(x, y)| pair(x, y))
                    .fold(Q::one(), |acc, v| acc * v);
            }
        }
        let mut c = Q::one();
        for _ in 0..d {
            c *= &full;
        }
        c - q(2, n) * s1 + s2 / q(n * n, 1)
    }

    /// `∫ (A([0,y))/N − y₁y₂)² dy` cell by cell: on each cell of the grid of point
    /// coordinates the count is constant and the integral is a polynomial (d = 2).
    pub fn l2_star_squared_by_integration_2d(pts: &[Vec<Q>]) -> Q {
        let n = Q::from_integer(BigInt::from(pts.len()));
        let grid = |k: usize| {
            let mut g: Vec<Q> = pts.iter().map(|p| p[k].clone()).collect();
            g.push(Q::zero());
            g.push(Q::one());
            g.sort();
            g.dedup();
            g
        };
        let (gx, gy) = (grid(0), grid(1));
        let mut total = Q::zero();
        for wx in gx.windows(2) {
            for wy in gy.windows(2) {
                let count = pts
                    .iter()
                    .filter(|p| p[0] <= wx[0] && p[1] <= wy[0])
                    .count();
                let c = Q::from_integer(BigInt::from(count)) / &n;
                let pw = |w: &[Q], e: u32| {
                    let hi = (0..e).fold(Q::one(), |acc, _| acc * &w[1]);
                    let lo = (0..e).fold(Q::one(), |acc, _| acc * &w[0]);
                    hi - lo
                };
                total += &c * &c * pw(wx, 1) * pw(wy, 1)
                    - q(2, 1) * &c * (pw(wx, 2) / q(2, 1)) * (pw(wy, 2) / q(2, 1))
                    + (pw(wx, 3) / q(3, 1)) * (pw(wy, 3) / q(3, 1));
            }
        }
        total
    }

    /// Star discrepancy by brute force over the critical grid, in rationals.
    pub fn star(pts: &[Vec<Q>]) -> Q {
        let n = pts.len();
        let d = pts[0].len();
        let nq = Q::from_integer(BigInt::from(n));
        let grids: Vec<Vec<Q>> = (0..d)
            .map(|k| {
                let mut g: Vec<Q> = pts.iter().map(|p| p[k].clone()).collect();
                g.push(Q::one());
                g.sort();
                g.dedup();
                g
            })
            .collect();
        let mut best = Q::zero();
        let mut idx = vec![0usize; d];
        loop {
            let y: Vec<&Q> = (0..d).map(|k| &grids[k][idx[k]]).collect();
            let vol = y.iter().fold(Q::one(), |acc, v| acc * *v);
            let open = pts
                .iter()
                .filter(|p| p.iter().zip(&y).all(|(a, b)| a < *b))
                .count();
            let closed = pts
                .iter()
                .filter(|p| p.iter().zip(&y).all(|(a, b)| a <= *b))
                .count();
            let o = &vol - Q::from_integer(BigInt::from(open)) / &nq;
            let c = Q::from_integer(BigInt::from(closed)) / &nq - &vol;
            for v in [o, c] {
                if v > best {
                    best = v;
                }
            }
            let mut k = 0;
            loop {
                if k == d {
                    return best;
                }
                idx[k] += 1;
                if idx[k] < grids[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }
}

fn to_q(data: &[f64], d: usize) -> Vec<Vec<Q>> {
    data.chunks(d)
        .map(|p| p.iter().map(|&x| qf(x)).collect())
        .collect()
}

/// `|x − exact| / |exact|`, evaluated exactly (or `|x|` when the exact value is 0).
fn rel_err(x: f64, exact: &Q) -> f64 {
    let diff = (qf(x) - exact).abs();
    if exact.is_zero() {
        diff
    } else {
        diff / exact.abs()
    }
    .to_f64()
    .expect("finite")
}

// ---------------------------------------------------------------- star discrepancy

#[test]
fn star_1d_of_the_centred_regular_grid_is_one_over_2n() {
    for n in 1..=200usize {
        let data: Vec<f64> = (1..=n)
            .map(|i| (2 * i - 1) as f64 / (2 * n) as f64)
            .collect();
        let s = star_exact(&PointSet::new(&data, 1).unwrap());
        let expect = 1.0 / (2 * n) as f64;
        assert!(s.is_exact());
        // the inputs are rounded; the error is a few ulps of the O(1) volumes
        assert!(
            (s.lower - expect).abs() <= 2.0 * f64::EPSILON,
            "N={n}: {} vs {expect}",
            s.lower
        );
        if n.is_power_of_two() {
            assert_eq!(s.lower, expect, "dyadic N={n} is exact");
        }
    }
}

/// De Clerck (1986): for the 2-D Hammersley set `(i/N, Φ₂(i))`, `N = 2^m`, `m ≥ 2`:
/// `N·D* = m/3 + 13/9 − (−1)^m·4/(9·2^m)`. The coordinates are dyadic with `m` bits, so
/// every product and difference the sweep forms is exact and `9·2^m·N·D*` is compared as
/// an integer.
#[test]
fn hammersley_2d_star_discrepancy_matches_de_clercks_formula() {
    for m in 2..=12u32 {
        let n = 1u64 << m;
        let data: Vec<f64> = (0..n)
            .flat_map(|i| {
                let (num, den) = radical_inverse(i, 2);
                [i as f64 / n as f64, num as f64 / den as f64]
            })
            .collect();
        let s = star_exact(&PointSet::new(&data, 2).unwrap());
        let lhs = 9.0 * (n as f64) * (n as f64) * s.lower;
        let sign = if m % 2 == 0 { 1i64 } else { -1 };
        let rhs = (3 * m as i64 + 13) * n as i64 - sign * 4;
        assert_eq!(lhs, rhs as f64, "m={m}: N·D* = {}", n as f64 * s.lower);
        // and the crate's Hammersley gives the same set
        let h = sequence_points(&Hammersley::new(2, n).unwrap(), n as usize);
        assert_eq!(h, data);
    }
}

#[test]
fn first_ten_halton_points_have_star_discrepancy_4_over_15() {
    let rational: Vec<Vec<Q>> = (0..10u64)
        .map(|i| {
            let (a, b) = radical_inverse(i, 2);
            let (c, d) = radical_inverse(i, 3);
            vec![q(a as i64, b as i64), q(c as i64, d as i64)]
        })
        .collect();
    // the independent rational brute force agrees with the published value
    assert_eq!(exact::star(&rational), q(4, 15));
    let data: Vec<f64> = rational
        .iter()
        .flatten()
        .map(|x| x.to_f64().unwrap())
        .collect();
    let s = star_exact(&PointSet::new(&data, 2).unwrap());
    assert!((s.lower - 4.0 / 15.0).abs() < 1e-15, "{}", s.lower);
    let crate_halton = sequence_points(&Halton::new(2).unwrap(), 10);
    assert_eq!(crate_halton, data);
}

#[test]
fn exact_star_matches_rational_brute_force_in_1_to_4_dimensions() {
    for d in 1..=4 {
        for seed in 0..8u64 {
            let n = 2 + (seed as usize * 5) % 9;
            let data = dyadic_points(n, d, 4, 1000 * d as u64 + seed);
            let s = star_exact(&PointSet::new(&data, d).unwrap());
            let e = exact::star(&to_q(&data, d));
            assert!(
                rel_err(s.lower, &e) <= 4.0 * f64::EPSILON,
                "d={d} seed={seed}: {} vs {e}",
                s.lower
            );
            // the witness really is a box with that local discrepancy
            assert!((s.witness.local_discrepancy(n) - s.lower).abs() <= 4.0 * f64::EPSILON);
        }
    }
}

/// Star discrepancy in `f64` straight from the definition: every corner of the grid of point
/// coordinates (and 1) in every dimension, open and closed boxes, points counted one by one:
/// O(N^(d+1)), independent of the sweep and of the cell decomposition.
fn star_brute_force(data: &[f64], d: usize) -> f64 {
    let n = data.len() / d;
    let grids: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut g: Vec<f64> = data.chunks(d).map(|p| p[k]).chain([1.0]).collect();
            g.sort_by(f64::total_cmp);
            g.dedup();
            g
        })
        .collect();
    let mut best = 0.0f64;
    let mut y = vec![0.0; d];
    // The last coordinate of the corner is the outer loop: only the points with
    // p[d−1] ≤ y[d−1] can be in either box, and whether they are in the open one.
    for &last in &grids[d - 1] {
        y[d - 1] = last;
        let near: Vec<(&[f64], bool)> = data
            .chunks(d)
            .filter(|p| p[d - 1] <= last)
            .map(|p| (p, p[d - 1] < last))
            .collect();
        let mut idx = vec![0usize; d - 1];
        loop {
            for k in 0..d - 1 {
                y[k] = grids[k][idx[k]];
            }
            let vol: f64 = y.iter().product();
            let (mut open, mut closed) = (0usize, 0usize);
            for &(p, open_last) in &near {
                let lower = &p[..d - 1];
                open += (open_last && lower.iter().zip(&y).all(|(a, b)| a < b)) as usize;
                closed += lower.iter().zip(&y).all(|(a, b)| a <= b) as usize;
            }
            best = best
                .max(vol - open as f64 / n as f64)
                .max(closed as f64 / n as f64 - vol);
            let mut k = 0;
            loop {
                if k == d - 1 {
                    break;
                }
                idx[k] += 1;
                if idx[k] < grids[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
            if k == d - 1 {
                break;
            }
        }
    }
    best
}

/// The witness box holds the number of points it claims and has the claimed discrepancy.
fn check_witness(data: &[f64], d: usize, s: &sampling::discrepancy::StarDiscrepancy) {
    let w = &s.witness;
    let count = data
        .chunks(d)
        .filter(|p| {
            p.iter()
                .zip(&w.corner)
                .all(|(a, b)| if w.closed { a <= b } else { a < b })
        })
        .count();
    assert_eq!(count, w.count, "{w:?}");
    assert!((w.local_discrepancy(data.len() / d) - s.lower).abs() <= 4.0 * f64::EPSILON);
}

#[test]
fn exact_star_matches_f64_brute_force_at_hundreds_of_points() {
    // 2-D, N = 300 … 500: random points, and points on a 1/16 grid (many ties in each
    // coordinate and repeated points); 3-D, N = 50 random and tied. The values agree to a few
    // ulps (the same f64 expressions, formed in another order).
    let tied = |n: usize, d: usize, seed: u64| {
        let mut rng = SmallRng::seed_from_u64(seed);
        (0..n * d)
            .map(|_| rng.random_range(0..=16) as f64 / 16.0)
            .collect::<Vec<f64>>()
    };
    let cases: Vec<(&str, Vec<f64>, usize)> = vec![
        ("random 2-D N=300", random_points(300, 2, 31), 2),
        ("random 2-D N=450", random_points(450, 2, 32), 2),
        ("tied 2-D N=400", tied(400, 2, 33), 2),
        (
            "half tied 2-D N=350",
            {
                // x on the grid, y random: ties in one coordinate only
                let mut v = random_points(350, 2, 34);
                for (i, x) in tied(350, 1, 35).into_iter().enumerate() {
                    v[2 * i] = x;
                }
                v
            },
            2,
        ),
        ("random 3-D N=50", random_points(50, 3, 36), 3),
        ("tied 3-D N=50", tied(50, 3, 37), 3),
        (
            "Sobol 3-D N=48",
            sequence_points(&Sobol::new(3).unwrap(), 48),
            3,
        ),
    ];
    for (name, data, d) in cases {
        let s = star_exact(&PointSet::new(&data, d).unwrap());
        let b = star_brute_force(&data, d);
        eprintln!("{name}: D* = {} (brute force {b})", s.lower);
        assert!(s.is_exact(), "{name}");
        assert!(
            (s.lower - b).abs() <= 4.0 * f64::EPSILON,
            "{name}: {} vs {b}",
            s.lower
        );
        check_witness(&data, d, &s);
    }
}

#[test]
fn bracketing_contains_the_exact_value_and_tightens_with_budget() {
    let data = sequence_points(&Halton::new(3).unwrap(), 150);
    let p = PointSet::new(&data, 3).unwrap();
    let e = star_exact(&p).lower;
    let mut last_width = f64::INFINITY;
    for cells in [100, 1_000, 10_000, 100_000] {
        let b = star_bounds(
            &p,
            &StarOptions {
                max_cells: cells,
                ..StarOptions::default()
            },
        );
        assert!(
            b.lower <= e && e <= b.upper,
            "cells={cells}: [{}, {}] vs {e}",
            b.lower,
            b.upper
        );
        let w = b.upper - b.lower;
        assert!(w <= last_width + 1e-15, "wider with more cells");
        last_width = w;
    }
    assert!(
        last_width < 0.1 * e,
        "the interval should close in on D* = {e}: width {last_width}"
    );
    // the automatic choice is exact here
    assert!(star_discrepancy(&p, &StarOptions::default()).is_exact());
    // and brackets when exactness is ruled out
    let b = star_discrepancy(
        &p,
        &StarOptions {
            exact_work_limit: 0.0,
            max_cells: 5_000,
            ..StarOptions::default()
        },
    );
    assert!(!b.is_exact() && b.lower <= e && e <= b.upper);
}

// ---------------------------------------------------------------- L2 discrepancies

#[test]
fn l2_measures_equal_exact_rational_arithmetic() {
    for d in 1..=3 {
        for (n, seed) in [(1, 1u64), (2, 2), (5, 3), (12, 4)] {
            let data = dyadic_points(n, d, 6, seed * 31 + d as u64);
            let p = PointSet::new(&data, d).unwrap();
            let pts = to_q(&data, d);
            for m in L2Method::ALL {
                let got = l2_squared(&p, m);
                let e = exact::l2_squared(&pts, m);
                assert!(
                    rel_err(got, &e) < 1e-13,
                    "{m} d={d} n={n}: {got} vs {}",
                    e.to_f64().unwrap()
                );
            }
        }
    }
}

#[test]
fn warnock_formula_equals_the_integral_of_the_local_discrepancy() {
    for seed in 0..4u64 {
        let data = dyadic_points(7 + seed as usize, 2, 5, 77 + seed);
        let pts = to_q(&data, 2);
        let by_integral = exact::l2_star_squared_by_integration_2d(&pts);
        assert_eq!(exact::l2_squared(&pts, L2Method::L2Star), by_integral);
        let got = l2_star_squared(&PointSet::new(&data, 2).unwrap());
        assert!(rel_err(got, &by_integral) < 1e-13);
    }
}

/// Fang, Li & Sudjianto, *Design and Modeling for Computer Experiments* (2006): the
/// centered L2 discrepancy (squared) of two 6-run designs is 0.0081 and 0.0105; the other
/// digits are scipy 1.17.1's `qmc.discrepancy` (an independent implementation).
#[test]
fn published_and_scipy_values_for_two_six_point_designs() {
    let design = |levels: [[u32; 2]; 6]| -> Vec<f64> {
        levels
            .iter()
            .flat_map(|r| r.map(|l| (2 * l - 1) as f64 / 12.0))
            .collect()
    };
    let d1 = design([[1, 3], [2, 6], [3, 2], [4, 5], [5, 1], [6, 4]]);
    let d2 = design([[1, 5], [2, 4], [3, 3], [4, 2], [5, 1], [6, 6]]);
    let scipy = [
        (
            &d1,
            [
                0.008142039609053464,
                0.01684670781892894,
                0.014895592206789487,
                0.06833606212558091,
            ],
        ),
        (
            &d2,
            [
                0.010456854423869011,
                0.019418724279835153,
                0.017660509902262422,
                0.08357411203025812,
            ],
        ),
    ];
    let p1 = PointSet::new(&d1, 2).unwrap();
    let p2 = PointSet::new(&d2, 2).unwrap();
    assert!((centered_squared(&p1) - 0.0081).abs() < 1e-4);
    assert!((centered_squared(&p2) - 0.0105).abs() < 1e-4);
    for (data, [cd, wd, md, l2s]) in scipy {
        let p = PointSet::new(data, 2).unwrap();
        let pts = to_q(data, 2);
        // scipy returns CD, WD and MD squared but L2-star not
        let ours = [
            centered_squared(&p),
            wrap_around_squared(&p),
            mixture_squared(&p),
            l2_star(&p),
        ];
        let methods = [
            L2Method::Centered,
            L2Method::WrapAround,
            L2Method::Mixture,
            L2Method::L2Star,
        ];
        for ((v, s), m) in ours.into_iter().zip([cd, wd, md, l2s]).zip(methods) {
            // scipy agrees to its own precision (its WD is 1.1e-15 off the exact value here)...
            assert!((v - s).abs() < 4e-15, "{m}: {v} vs scipy {s}");
            // ...and ours is within the rounding of the O(1) terms of the exact value of the
            // f64 inputs (the summation adds nothing to that)
            let exact = exact::l2_squared(&pts, m);
            let exact = if m == L2Method::L2Star {
                exact.to_f64().unwrap().sqrt()
            } else {
                exact.to_f64().unwrap()
            };
            assert!(
                (v - exact).abs() <= 4.0 * f64::EPSILON,
                "{m}: {v} vs exact {exact}"
            );
        }
    }
}

/// WD of the 1024-point Hammersley set, exactly: with coordinates `k/1024`, every pair
/// term is an integer over `2^40` and the whole sum fits an `i128`. A naive `f64` double
/// loop is also computed, to show what the compensated sum buys.
#[test]
fn wrap_around_at_n_1024_keeps_its_digits() {
    let n = 1024i128;
    let coords: Vec<[i128; 2]> = (0..n as u64)
        .map(|i| {
            let (num, den) = radical_inverse(i, 2);
            [i as i128, (num * (1024 / den)) as i128]
        })
        .collect();
    let mut sum: i128 = 0;
    let mut naive = 0.0f64;
    let scale = 1i128 << 20;
    for a in &coords {
        for b in &coords {
            let mut term: i128 = 1;
            let mut t = 1.0f64;
            for k in 0..2 {
                let u = (a[k] - b[k]).abs(); // |x − y|·1024
                // (3/2 − u(1 − u))·2^20 with u = u/1024
                term *= 3 * scale / 2 - u * (1024 - u);
                let uf = u as f64 / 1024.0;
                t *= 1.5 - uf * (1.0 - uf);
            }
            sum += term;
            naive += t;
        }
    }
    // WD² = −16/9 + sum / (N²·2^40) = (9·sum − 16·N²·2^40) / (9·N²·2^40)
    let den = 9 * n * n * (1i128 << 40);
    let num = 9 * sum - 16 * n * n * (1i128 << 40);
    let exact = Q::new(BigInt::from(num), BigInt::from(den));
    let data: Vec<f64> = coords
        .iter()
        .flat_map(|c| c.map(|v| v as f64 / 1024.0))
        .collect();
    let got = wrap_around_squared(&PointSet::new(&data, 2).unwrap());
    let naive = naive / (n * n) as f64 - 16.0 / 9.0;
    let (e_got, e_naive) = (rel_err(got, &exact), rel_err(naive, &exact));
    eprintln!("WD² = {got:e}: relative error {e_got:e} (naive f64 sum: {e_naive:e})");
    assert!(e_got < 1e-12, "relative error {e_got:e}");
    assert!(e_got <= e_naive);
}

#[test]
fn expected_squared_discrepancy_of_random_points() {
    // E[D²] = (E k(x,x) − ∫∫k)/N for i.i.d. uniform points; the sample mean over 600
    // seeded sets must be within 4 standard errors (estimated from the same sample).
    let (n, sets) = (32usize, 600u64);
    for d in [1usize, 3] {
        for m in L2Method::ALL {
            let vals: Vec<f64> = (0..sets)
                .map(|s| {
                    l2_squared(
                        &PointSet::new(&random_points(n, d, s * 7 + d as u64), d).unwrap(),
                        m,
                    )
                })
                .collect();
            let mean = vals.iter().sum::<f64>() / sets as f64;
            let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (sets - 1) as f64;
            let se = (var / sets as f64).sqrt();
            let expect = m.expected_squared_random(d, n);
            assert!(
                (mean - expect).abs() < 4.0 * se,
                "{m} d={d}: mean {mean:e} vs {expect:e} (se {se:e})"
            );
        }
    }
    // the closed form at d = 3, N = 10: (1/2^d − 1/3^d)/N
    assert!(
        (L2Method::L2Star.expected_squared_random(3, 10) - (1.0 / 8.0 - 1.0 / 27.0) / 10.0).abs()
            < 1e-18
    );
}

#[test]
fn incremental_update_equals_recomputation() {
    let data = random_points(700, 4, 11);
    for m in L2Method::ALL {
        let whole = l2_squared(&PointSet::new(&data, 4).unwrap(), m);
        let mut acc = L2Accumulator::new(m, 4).unwrap();
        for chunk in [&data[..4], &data[4..400], &data[400..404], &data[404..]] {
            acc.extend(&PointSet::new(chunk, 4).unwrap()).unwrap();
        }
        assert_eq!(acc.len(), 700);
        let inc = acc.squared().unwrap();
        assert!(
            (inc - whole).abs() <= 1e-14 * whole,
            "{m}: {inc} vs {whole}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// WD lives on the torus: a shift `x ↦ x + c mod 1` of one coordinate changes nothing.
    /// CD, MD and SD are invariant under the reflection `x ↦ 1 − x` of a coordinate
    /// (dyadic data keeps both maps exact).
    #[test]
    fn symmetries(seed in 0u64..1000, n in 1usize..30, d in 1usize..4, k in 0usize..3, c in 0u32..64) {
        let k = k % d;
        let data = dyadic_points(n, d, 6, seed);
        let p = PointSet::new(&data, d).unwrap();
        let mut shifted = data.clone();
        let mut reflected = data.clone();
        for i in 0..n {
            let x = &mut shifted[i * d + k];
            *x = (*x + c as f64 / 64.0) % 1.0;
            reflected[i * d + k] = 1.0 - reflected[i * d + k];
        }
        let ps = PointSet::new(&shifted, d).unwrap();
        let pr = PointSet::new(&reflected, d).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * a.abs().max(1e-6);
        prop_assert!(close(wrap_around_squared(&p), wrap_around_squared(&ps)));
        prop_assert!(close(centered_squared(&p), centered_squared(&pr)));
        prop_assert!(close(mixture_squared(&p), mixture_squared(&pr)));
        prop_assert!(close(symmetric_squared(&p), symmetric_squared(&pr)));
    }

    /// Star and L2 values do not depend on the order of the points or of the coordinates.
    #[test]
    fn permutation_invariance(seed in 0u64..1000, n in 1usize..25, d in 1usize..4) {
        let data = dyadic_points(n, d, 5, seed);
        let mut rows: Vec<Vec<f64>> = data.chunks(d).map(|r| r.to_vec()).collect();
        rows.reverse();
        for r in &mut rows { r.rotate_left(1); }
        let p = PointSet::new(&data, d).unwrap();
        let pp = PointSet::from_rows(&rows).unwrap();
        prop_assert_eq!(star_exact(&p).lower, star_exact(&pp).lower);
        for m in L2Method::ALL {
            let (a, b) = (l2_squared(&p, m), l2_squared(&pp, m));
            prop_assert!((a - b).abs() <= 1e-14 * a.max(1e-3), "{} {} {}", m, a, b);
        }
    }
}

// ---------------------------------------------------------------- the seed's claims

#[test]
fn halton_bases_17_and_19_first_16_points_lie_on_a_line_and_scrambling_helps() {
    let plain = Halton::with_bases(&[17, 19], Randomizer::None).unwrap();
    for i in 0..17u64 {
        // Φ₁₇(i) = i/17 and Φ₁₉(i) = i/19 for i < 17: the line y = 17x/19
        let (x, y) = (plain.sample(i, 0), plain.sample(i, 1));
        assert!((y - 17.0 * x / 19.0).abs() < 1e-15, "point {i}");
    }
    let n = 256;
    let plain_pts = sequence_points(&plain, n);
    let plain_star = star_exact(&PointSet::new(&plain_pts, 2).unwrap()).lower;
    let plain_cd = centered_squared(&PointSet::new(&plain_pts, 2).unwrap());
    for seed in 1..=5 {
        for r in [Randomizer::Permutation { seed }, Randomizer::Owen { seed }] {
            let s = Halton::with_bases(&[17, 19], r).unwrap();
            let pts = sequence_points(&s, n);
            let p = PointSet::new(&pts, 2).unwrap();
            let (st, cd) = (star_exact(&p).lower, centered_squared(&p));
            assert!(
                st < plain_star && cd < plain_cd,
                "{r:?}: D* {st} vs {plain_star}, CD² {cd} vs {plain_cd}"
            );
        }
    }
    // and seen through the projections of a 8-D Halton set (bases 17, 19 are dims 6, 7)
    let h8 = sequence_points(&Halton::new(8).unwrap(), n);
    let proj = projections(
        &PointSet::new(&h8, 8).unwrap(),
        Method::Star,
        2,
        false,
        &StarOptions::default(),
    )
    .unwrap();
    let worst = proj
        .iter()
        .max_by(|a, b| {
            a.value
                .point_estimate()
                .total_cmp(&b.value.point_estimate())
        })
        .unwrap();
    assert_eq!(proj.len(), 28);
    assert_eq!(
        worst.dims,
        vec![6, 7],
        "the worst 2-D projection of plain 8-D Halton"
    );
}

/// Sobol, Halton and Hammersley beat random points on every measure at N ≥ 256: each
/// QMC value is below the smallest of eight random sets (and, for the L2 measures,
/// below a quarter of the expected value for random points). The star discrepancy is
/// computed exactly (d = 3 at N = 1024 is left out only to keep the test short).
#[test]
fn qmc_beats_random_on_every_measure() {
    for (d, n) in [(2usize, 256usize), (2, 1024), (3, 256)] {
        let sets: Vec<(&str, Vec<f64>)> = vec![
            ("sobol", sequence_points(&Sobol::new(d).unwrap(), n)),
            ("halton", sequence_points(&Halton::new(d).unwrap(), n)),
            (
                "hammersley",
                sequence_points(&Hammersley::new(d, n as u64).unwrap(), n),
            ),
        ];
        let randoms: Vec<Vec<f64>> = (0..8).map(|s| random_points(n, d, 500 + s)).collect();
        let star_random = randoms
            .iter()
            .map(|r| star_exact(&PointSet::new(r, d).unwrap()).lower)
            .fold(f64::INFINITY, f64::min);
        for (name, pts) in &sets {
            let p = PointSet::new(pts, d).unwrap();
            let s = star_exact(&p).lower;
            assert!(
                s < star_random,
                "{name} d={d} N={n}: D* {s} vs random ≥ {star_random}"
            );
            for m in L2Method::ALL {
                let v = l2_squared(&p, m);
                let best_random = randoms
                    .iter()
                    .map(|r| l2_squared(&PointSet::new(r, d).unwrap(), m))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    v < best_random,
                    "{name} {m} d={d} N={n}: {v:e} vs {best_random:e}"
                );
                assert!(
                    v < 0.25 * m.expected_squared_random(d, n),
                    "{name} {m} d={d} N={n}"
                );
            }
        }
    }
}

/// Least-squares slope of `log D` against `log N`, and its standard error.
fn slope(ns: &[usize], ds: &[f64]) -> (f64, f64) {
    let xs: Vec<f64> = ns.iter().map(|&n| (n as f64).ln()).collect();
    let ys: Vec<f64> = ds.iter().map(|d| d.ln()).collect();
    let m = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let b = sxy / sxx;
    let sse: f64 = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (y - my - b * (x - mx)).powi(2))
        .sum();
    (b, (sse / (m - 2.0) / sxx).sqrt())
}

/// Discrepancy falls like `(log N)^d / N` for QMC and `N^-1/2` for random points: measure
/// the slopes of `log D` against `log N` over `N = 2^6 … 2^12` in two dimensions.
#[test]
fn measured_convergence_slopes() {
    let ns: Vec<usize> = (6..=12).map(|m| 1 << m).collect();
    let sobol = Sobol::new(2).unwrap();
    let halton = Halton::new(2).unwrap();
    let qmc_star = |s: &dyn Fn(usize) -> Vec<f64>| -> Vec<f64> {
        ns.iter()
            .map(|&n| star_exact(&PointSet::new(&s(n), 2).unwrap()).lower)
            .collect()
    };
    let sobol_star = qmc_star(&|n| sequence_points(&sobol, n));
    let halton_star = qmc_star(&|n| sequence_points(&halton, n));
    let halton_l2 = ns
        .iter()
        .map(|&n| l2_star(&PointSet::new(&sequence_points(&halton, n), 2).unwrap()))
        .collect::<Vec<_>>();
    // random: average over seeds of D (not D²), one set per seed and size
    let random_star: Vec<f64> = ns
        .iter()
        .map(|&n| {
            (0..6)
                .map(|s| star_exact(&PointSet::new(&random_points(n, 2, 90 + s), 2).unwrap()).lower)
                .sum::<f64>()
                / 6.0
        })
        .collect();
    let random_l2: Vec<f64> = ns
        .iter()
        .map(|&n| {
            (0..6)
                .map(|s| l2_star(&PointSet::new(&random_points(n, 2, 190 + s), 2).unwrap()))
                .sum::<f64>()
                / 6.0
        })
        .collect();
    let slopes = [
        ("sobol D*", slope(&ns, &sobol_star)),
        ("halton D*", slope(&ns, &halton_star)),
        ("halton L2*", slope(&ns, &halton_l2)),
        ("random D*", slope(&ns, &random_star)),
        ("random L2*", slope(&ns, &random_l2)),
    ];
    eprintln!("measured slopes ± se of log D vs log N (N = 64..4096, d = 2): {slopes:?}");
    // Disjoint bands, each slope ± 3 se inside its own: (log N)/N and (log N)²/N have local
    // slopes −1 + 1/ln N ≈ −0.86 and −1 + 2/ln N ≈ −0.71 here (1/N would give −1); random
    // points −1/2.
    let (qmc, random) = ((-1.1, -0.66), (-0.64, -0.36));
    for (name, (s, se)) in &slopes[..3] {
        assert!(*se < 0.06, "{name}: slope {s} ± {se}");
        assert!(
            qmc.0 <= s - 3.0 * se && s + 3.0 * se <= qmc.1,
            "{name}: slope {s} ± {se}"
        );
    }
    for (name, (s, se)) in &slopes[3..] {
        assert!(*se < 0.06, "{name}: slope {s} ± {se}");
        assert!(
            random.0 <= s - 3.0 * se && s + 3.0 * se <= random.1,
            "{name}: slope {s} ± {se}"
        );
    }
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_input_gives_typed_errors() {
    assert_eq!(
        PointSet::new(&[], 3).unwrap_err(),
        DiscrepancyError::EmptySet
    );
    assert_eq!(
        PointSet::new(&[0.5], 0).unwrap_err(),
        DiscrepancyError::ZeroDimensions
    );
    assert_eq!(
        PointSet::new(&[0.5; 5], 2).unwrap_err(),
        DiscrepancyError::LengthNotMultiple { len: 5, dims: 2 }
    );
    assert_eq!(
        PointSet::new(&[0.5, 0.5, f64::NAN, 0.1], 2).unwrap_err(),
        DiscrepancyError::NaN { point: 1, dim: 0 }
    );
    assert_eq!(
        PointSet::new(&[0.5, -0.0, 0.1, -1e-300], 2).unwrap_err(),
        DiscrepancyError::NotInUnitCube {
            point: 1,
            dim: 1,
            value: -1e-300
        }
    );
    assert!(matches!(
        PointSet::new(&[f64::INFINITY], 1).unwrap_err(),
        DiscrepancyError::NotInUnitCube {
            point: 0,
            dim: 0,
            ..
        }
    ));
    let rows: Vec<Vec<f64>> = vec![vec![0.1, 0.2], vec![0.3, 0.4], vec![0.5]];
    assert_eq!(
        PointSet::from_rows(&rows).unwrap_err(),
        DiscrepancyError::MixedDimensions {
            point: 2,
            expected: 2,
            found: 1
        }
    );
    assert_eq!(
        PointSet::from_rows(Vec::<Vec<f64>>::new()).unwrap_err(),
        DiscrepancyError::EmptySet
    );
    let p = PointSet::new(&[0.1, 0.2], 2).unwrap();
    assert!(matches!(
        projections(&p, Method::Star, 3, false, &StarOptions::default()),
        Err(DiscrepancyError::InvalidParameter(_))
    ));
    assert!(matches!("l2".parse::<Method>(), Err(DiscrepancyError::UnknownMethod(s)) if s == "l2"));
    let mut acc = L2Accumulator::new(L2Method::Centered, 2).unwrap();
    assert_eq!(acc.squared(), Err(DiscrepancyError::EmptySet));
    assert_eq!(
        acc.push(&[0.1, 1.5]),
        Err(DiscrepancyError::NotInUnitCube {
            point: 0,
            dim: 1,
            value: 1.5
        })
    );
    assert!(acc.is_empty(), "a rejected point leaves the state alone");
    // 1.0 itself is in the closed cube
    assert!(PointSet::new(&[1.0, 0.0], 2).is_ok());
}
