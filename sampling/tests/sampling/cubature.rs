//! The Walsh-coefficient stopping rule against QMCPy 2.4's CubQMCNetG on the same points,
//! its guarantee on smooth integrands, the Gaussian transforms, and bad input.

use sampling::cubature::{NetRule, Tolerance, cub_net_g, fwht};
use sampling::float::fixed_to_f64;
use sampling::normal::{MultivariateNormal, inverse_normal_cdf, keister, keister_exact};
use sampling::{Sequence, Sobol, SobolScramble};

/// Sobol XORed with given 63-bit shifts, as QMCPy's DigitalNetB2(randomize='DS').
struct Shifted {
    sobol: Sobol,
    shift: Vec<u64>,
}

impl Sequence for Shifted {
    fn dims(&self) -> usize {
        self.shift.len()
    }
    fn sample(&self, index: u64, dim: usize) -> f64 {
        fixed_to_f64(self.sobol.sample_bits(index, dim) ^ (self.shift[dim] << 1))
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
    let text = include_str!("../data/qmcpy_cubnetg.txt");
    let mut cases = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let (head, shifts) = line.split_once(" | ").unwrap();
        let f: Vec<&str> = head.split_whitespace().collect();
        let d: usize = f[1].parse().unwrap();
        let tol = Tolerance {
            abs: f[2].parse().unwrap(),
            rel: f[3].parse().unwrap(),
        };
        let (n, est, bound): (u64, f64, f64) = (
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
            f[6].parse().unwrap(),
        );
        let net = Shifted {
            sobol: Sobol::new(d).unwrap(),
            shift: shifts
                .split_whitespace()
                .map(|s| s.parse().unwrap())
                .collect(),
        };
        let g: fn(&[f64]) -> f64 = if f[0] == "expsum" { expsum } else { poly };
        let r = cub_net_g(&net, g, tol, NetRule::default()).unwrap();
        assert_eq!(r.n, n, "{line}");
        assert!(
            (r.estimate - est).abs() <= 1e-12 * est.abs(),
            "{line}: {}",
            r.estimate
        );
        // The incremental transform rounds differently from numpy's: bounds agree to ~1e-8.
        assert!(
            (r.error_bound - bound).abs() <= 1e-6 * bound,
            "{line}: {}",
            r.error_bound
        );
        cases += 1;
    }
    assert_eq!(cases, 16);
}

#[test]
fn the_true_error_is_within_tolerance_on_a_smooth_integrand_for_every_seed() {
    // ∫ exp(Σ x_j / j) = Π j (e^{1/j} − 1).
    for d in [2usize, 4] {
        let exact: f64 = (1..=d)
            .map(|j| j as f64 * ((1.0 / j as f64).exp() - 1.0))
            .product();
        for tol in [1e-3, 1e-5] {
            for seed in 0..10u64 {
                let net = Sobol::scrambled(d, SobolScramble::Lms { seed }).unwrap();
                let r = cub_net_g(
                    &net,
                    expsum,
                    Tolerance { abs: tol, rel: 0.0 },
                    NetRule::default(),
                )
                .unwrap();
                assert!(r.met);
                assert!(
                    (r.estimate - exact).abs() <= tol,
                    "d {d} tol {tol} seed {seed}: {}",
                    r.estimate - exact
                );
            }
        }
    }
}

#[test]
fn fwht_is_the_hadamard_matrix_product() {
    let y: Vec<f64> = (0..16).map(|i| ((i * 7 + 3) % 11) as f64 - 4.0).collect();
    let mut t = y.clone();
    fwht(&mut t);
    for (k, &tk) in t.iter().enumerate() {
        let direct: f64 = y
            .iter()
            .enumerate()
            .map(|(i, &v)| if (i & k).count_ones() % 2 == 0 { v } else { -v })
            .sum();
        assert_eq!(tk, direct);
    }
}

#[test]
fn gaussian_transforms_and_the_keister_integral() {
    // Φ(Φ^{-1}(u)) = u through statrs' independent normal cdf.
    use statrs::distribution::{ContinuousCDF, Normal};
    let n = Normal::new(0.0, 1.0).unwrap();
    for u in [1e-300, 1e-12, 0.001, 0.3, 0.5, 0.7, 0.999, 1.0 - 1e-12] {
        let z = inverse_normal_cdf(u);
        let back = if u < 0.5 { n.cdf(z) } else { 1.0 - n.sf(z) };
        assert!(
            (back - u).abs() <= 1e-9 * u.min(1.0 - u).max(1e-300) + 1e-300,
            "{u}: {back}"
        );
    }
    // The multivariate normal's sample covariance from a scrambled net.
    let cov = [2.0, 0.6, 0.6, 1.0];
    let mvn = MultivariateNormal::new(vec![1.0, -1.0], &cov).unwrap();
    let s = Sobol::scrambled(2, SobolScramble::Owen { seed: 3 }).unwrap();
    let n_pts = 1 << 16;
    let mut acc = [0.0f64; 5];
    let mut x = [0.0; 2];
    for i in 0..n_pts {
        mvn.transform(&[s.sample(i, 0), s.sample(i, 1)], &mut x);
        acc[0] += x[0];
        acc[1] += x[1];
        acc[2] += (x[0] - 1.0).powi(2);
        acc[3] += (x[0] - 1.0) * (x[1] + 1.0);
        acc[4] += (x[1] + 1.0).powi(2);
    }
    let m: Vec<f64> = acc.iter().map(|a| a / n_pts as f64).collect();
    assert!((m[0] - 1.0).abs() < 1e-3 && (m[1] + 1.0).abs() < 1e-3);
    assert!((m[2] - 2.0).abs() < 1e-2 && (m[3] - 0.6).abs() < 1e-2 && (m[4] - 1.0).abs() < 1e-2);
    assert!(MultivariateNormal::new(vec![0.0], &[-1.0]).is_err());
    assert!(MultivariateNormal::new(vec![0.0, 0.0], &[1.0, 0.0]).is_err());
    // The Keister integral: the cubature meets the tolerance against the exact value.
    for d in [3usize, 8] {
        let exact = keister_exact(d);
        for seed in 0..5u64 {
            let net = Sobol::scrambled(d, SobolScramble::Lms { seed }).unwrap();
            let r = cub_net_g(
                &net,
                keister,
                Tolerance {
                    abs: 1e-3,
                    rel: 0.0,
                },
                NetRule::default(),
            )
            .unwrap();
            assert!(
                (r.estimate - exact).abs() <= 1e-3,
                "d {d} seed {seed}: {} vs {exact}",
                r.estimate
            );
        }
    }
}

#[test]
fn bad_tolerances_are_typed_errors() {
    let net = Sobol::new(2).unwrap();
    for (abs, rel) in [
        (0.0, 0.0),
        (-1e-3, 0.0),
        (f64::NAN, 0.0),
        (1e-3, f64::INFINITY),
    ] {
        assert!(cub_net_g(&net, poly, Tolerance { abs, rel }, NetRule::default()).is_err());
    }
    let bad_rule = NetRule {
        m_init: 3,
        m_limit: 20,
    };
    assert!(
        cub_net_g(
            &net,
            poly,
            Tolerance {
                abs: 1e-3,
                rel: 0.0
            },
            bad_rule
        )
        .is_err()
    );
}
