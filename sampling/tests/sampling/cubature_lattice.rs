//! The Fourier-coefficient lattice stopping rule against QMCPy 2.4's CubQMCLatticeG on
//! the same shifted lattice points, its guarantee on smooth integrands, the sample
//! budget, and bad input.

use sampling::cubature::{
    LatticeRule, Periodization, Tolerance, cub_lattice_g, cub_lattice_g_points,
};
use sampling::lattice::{GeneratingVector, LatticeOrder};
use sampling::normal::{keister, keister_exact};
use sampling::{Error, Lattice, Sequence};

/// The unshifted lattice plus an f64 shift modulo one, as QMCPy's
/// `Lattice(randomize='SHIFT')` computes it (`fmod(x + shift, 1)` in double precision).
struct FloatShifted {
    lattice: Lattice,
    shift: Vec<f64>,
}

impl Sequence for FloatShifted {
    fn dims(&self) -> usize {
        self.shift.len()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        (self.lattice.sample(index, dim) + self.shift[dim]) % 1.0
    }
    fn sample_f32(&self, index: u64, dim: usize) -> f32 {
        self.sample(index, dim) as f32
    }
}

fn expsum(x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(j, &t)| t / (j + 1) as f64)
        .sum::<f64>()
        .exp()
}

fn poly(x: &[f64]) -> f64 {
    x.iter()
        .map(|&t| 1.0 + (t - 0.5).powi(3) + t * t - 1.0 / 3.0)
        .product()
}

#[test]
fn stops_where_qmcpy_stops_with_the_same_estimate_and_bound() {
    let text = include_str!("../data/qmcpy_cublatticeg.txt");
    let (mut cases, mut unmet) = (0, 0);
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let parts: Vec<&str> = line.split(" | ").collect();
        let f: Vec<&str> = parts[0].split_whitespace().collect();
        let d: usize = f[1].parse().unwrap();
        let tol = Tolerance {
            abs: f[2].parse().unwrap(),
            rel: f[3].parse().unwrap(),
        };
        let n: u64 = f[4].parse().unwrap();
        let met = f[5] == "1";
        let (est, bound): (f64, f64) = (f[6].parse().unwrap(), f[7].parse().unwrap());
        let shift: Vec<f64> = parts[1]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let z: Vec<u64> = parts[2]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let lattice = Lattice::new(d).unwrap();
        assert_eq!(
            lattice.components(),
            &z[..],
            "QMCPy's vector is the crate's"
        );
        let points = FloatShifted { lattice, shift };
        let g: fn(&[f64]) -> f64 = match f[0] {
            "expsum" => expsum,
            "poly" => poly,
            _ => keister,
        };
        let r = cub_lattice_g_points(&points, g, tol, LatticeRule::default()).unwrap();
        assert_eq!((r.n, r.met), (n, met), "{line}");
        assert!(
            (r.estimate - est).abs() <= 1e-12 * est.abs(),
            "{line}: {}",
            r.estimate
        );
        // The incremental FFT rounds differently from scipy's full-length one.
        assert!(
            (r.error_bound - bound).abs() <= 1e-6 * bound,
            "{line}: {}",
            r.error_bound
        );
        cases += 1;
        unmet += usize::from(!met);
    }
    assert_eq!((cases, unmet), (20, 6));
}

#[test]
fn the_true_error_is_within_tolerance_for_every_shift() {
    // ∫ exp(Σ x_j / j) = Π j (e^{1/j} − 1); ∫ poly = 1 (each factor integrates to 1).
    for d in [2usize, 4] {
        let exact: f64 = (1..=d)
            .map(|j| j as f64 * ((1.0 / j as f64).exp() - 1.0))
            .product();
        for tol in [1e-3, 1e-5] {
            for seed in 0..10u64 {
                let l = Lattice::new(d).unwrap().shifted(seed);
                let t = Tolerance { abs: tol, rel: 0.0 };
                for (g, exact) in [(expsum as fn(&[f64]) -> f64, exact), (poly, 1.0)] {
                    let r = cub_lattice_g(&l, g, t, LatticeRule::default()).unwrap();
                    assert!(r.met && r.error_bound <= tol);
                    assert!(
                        (r.estimate - exact).abs() <= tol,
                        "d {d} tol {tol} seed {seed}: {}",
                        r.estimate - exact
                    );
                }
            }
        }
    }
    // The Keister integral, through the inverse normal cdf.
    let exact = keister_exact(3);
    for seed in 0..5u64 {
        let l = Lattice::new(3).unwrap().shifted(seed);
        let t = Tolerance {
            abs: 1e-3,
            rel: 0.0,
        };
        let r = cub_lattice_g(&l, keister, t, LatticeRule::default()).unwrap();
        assert!(r.met && (r.estimate - exact).abs() <= 1e-3, "seed {seed}");
    }
}

#[test]
fn a_periodic_integrand_needs_no_periodization() {
    // Π (1 + sin 2πx_j)/… is periodic: without the tent, a shifted lattice integrates
    // it exactly up to aliasing, so the rule stops at its first sample size.
    let g = |x: &[f64]| {
        x.iter()
            .map(|&t| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * t).sin())
            .product::<f64>()
    };
    let l = Lattice::new(3).unwrap().shifted(5);
    let rule = LatticeRule {
        periodization: Periodization::None,
        ..LatticeRule::default()
    };
    let t = Tolerance {
        abs: 1e-10,
        rel: 0.0,
    };
    let r = cub_lattice_g(&l, g, t, rule).unwrap();
    assert!(r.met && r.n == 1 << 10, "{r:?}");
    assert!((r.estimate - 1.0).abs() <= 1e-10);
}

#[test]
fn the_budget_ends_with_met_false_at_the_limit() {
    let l = Lattice::new(3).unwrap().shifted(2);
    let t = Tolerance {
        abs: 1e-14,
        rel: 0.0,
    };
    let rule = LatticeRule {
        m_limit: 14,
        ..LatticeRule::default()
    };
    let r = cub_lattice_g(&l, keister, t, rule).unwrap();
    assert!(!r.met && r.n == 1 << 14 && r.error_bound > 1e-14, "{r:?}");
    assert!((r.estimate - keister_exact(3)).abs() < 1e-2);
}

#[test]
fn bad_input_is_a_typed_error() {
    let l = Lattice::new(2).unwrap().shifted(1);
    let rule = LatticeRule::default();
    for (abs, rel) in [
        (0.0, 0.0),
        (-1e-3, 0.0),
        (f64::NAN, 0.0),
        (1e-3, f64::INFINITY),
    ] {
        let r = cub_lattice_g(&l, poly, Tolerance { abs, rel }, rule);
        assert!(matches!(r, Err(Error::InvalidParameter(_))), "{abs} {rel}");
    }
    let t = Tolerance {
        abs: 1e-3,
        rel: 0.0,
    };
    // Past the 2^20 points the built-in vector is built for.
    let past = LatticeRule {
        m_limit: 21,
        ..rule
    };
    assert!(matches!(
        cub_lattice_g(&l, poly, t, past),
        Err(Error::TooManyPoints {
            requested: 2097152,
            max: 1048576
        })
    ));
    // A vector for 2^12 points only: the default limit 2^20 is refused.
    let small = GeneratingVector::new(vec![1, 1597], 1 << 12).unwrap();
    let ls = Lattice::from_vector(&small, 2, LatticeOrder::RadicalInverse).unwrap();
    assert!(matches!(
        cub_lattice_g(&ls, poly, t, rule),
        Err(Error::TooManyPoints { .. })
    ));
    let ok = LatticeRule {
        m_limit: 12,
        ..rule
    };
    assert!(cub_lattice_g(&ls, poly, t, ok).unwrap().n <= 1 << 12);
    // The rule needs the radical-inverse order, and m_init ≥ r + 1 = 5.
    let gray = Lattice::from_vector(&GeneratingVector::kuo(), 2, LatticeOrder::Gray).unwrap();
    assert!(matches!(
        cub_lattice_g(&gray, poly, t, rule),
        Err(Error::InvalidParameter(_))
    ));
    let tiny = LatticeRule { m_init: 4, ..rule };
    assert!(matches!(
        cub_lattice_g(&l, poly, t, tiny),
        Err(Error::InvalidParameter(_))
    ));
    // Past the vector's 9125 dimensions.
    assert!(matches!(
        Lattice::new(9126),
        Err(Error::TooManyDimensions { .. })
    ));
}
