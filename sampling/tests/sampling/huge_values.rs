//! Finite but extreme inputs pushed through the arithmetic they feed: lattice CBC weights
//! from 1e-300 to 1e300 (products past `f64`, errors below its resolution), counts near 2^64,
//! cubature tolerances and integrands of any magnitude, and numbers shown in messages. Every
//! case must give a typed error or a finite, meaningful result: no NaN, no panic, no hang.

use proptest::prelude::*;
use sampling::cubature::{NetRule, Tolerance, cub_net_g};
use sampling::float::Shown;
use sampling::lattice::{CBC_MAX_POINTS, Weights, cbc, worst_case_error};
use sampling::{Error, Sobol, SobolScramble};

/// A weight anywhere in `[1e-300, 1e300]`, uniformly in its exponent, plus the edges.
fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-300.0f64..300.0).prop_map(|e| 10f64.powf(e)),
        prop::sample::select(vec![1e-300, 1e-8, 1e38, 1e150, 1e160, 1e300, f64::MAX]),
    ]
}

fn prime() -> impl Strategy<Value = u64> {
    prop::sample::select(vec![5u64, 7, 31, 61, 101, 251, 1009])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn cbc_with_any_weights_gives_finite_errors_and_a_valid_vector(
        ws in prop::collection::vec(weight(), 1..6),
        n in prime(),
        alpha in prop::sample::select(vec![2u32, 4, 6]),
    ) {
        let d = ws.len();
        let rule = cbc(d, n, &Weights(ws.clone()), alpha).unwrap();
        prop_assert_eq!(rule.z[0], 1);
        prop_assert!(rule.z.iter().all(|&z| z >= 1 && z <= (n - 1) / 2 || n <= 3));
        // |q| ≤ Π_j (1 + γ_j max|ω|) (max|ω| < 26 for α ≤ 6) bounds what rounding can touch.
        let log_scale: f64 = ws.iter().map(|g| (1.0 + 26.0 * g).log10()).sum();
        for (s, (&p, &l)) in rule.errors.iter().zip(&rule.log10_errors).enumerate() {
            // P_α ≥ 0 is a sum of squares; past f64 it is +∞ with a finite logarithm; below
            // the sum's resolution it may round to a tiny negative number (log10 −∞).
            prop_assert!(!p.is_nan() && !l.is_nan(), "s {} P {} weights {:?}", s, p, ws);
            if log_scale < 290.0 {
                prop_assert!(p >= -1e-12 * 10f64.powf(log_scale), "s {} P {} weights {:?}", s, p, ws);
            }
            if p.is_finite() && p > 1e-300 {
                prop_assert!((p.log10() - l).abs() <= 1e-9 * l.abs().max(1.0), "{} vs {}", p, l);
            }
            prop_assert!(p > 0.0 || l == f64::NEG_INFINITY);
        }
        // Each component adds non-negative dual-lattice terms: P_α never decreases, up to
        // the rounding of its sum (P_α can be 1e-11 of the terms it is summed from).
        for w in rule.log10_errors.windows(2) {
            if w[0].is_finite() && w[1].is_finite() && w[1] < w[0] {
                let drop = w[0] + (1.0 - 10f64.powf(w[1] - w[0])).log10();
                prop_assert!(drop <= log_scale - 12.0, "{:?} weights {:?}", rule.log10_errors, ws);
            }
        }
    }

    #[test]
    fn the_fast_error_is_the_direct_one_for_moderate_weights(
        ws in prop::collection::vec((-3.0f64..3.0).prop_map(|e| 10f64.powf(e)), 1..5),
        n in prime(),
    ) {
        let rule = cbc(ws.len(), n, &Weights(ws.clone()), 2).unwrap();
        let direct = worst_case_error(&rule.z, n, &Weights(ws), 2).unwrap();
        let fast = *rule.errors.last().unwrap();
        prop_assert!((fast - direct).abs() <= 1e-9 * direct.abs() + 1e-15, "{} vs {}", fast, direct);
    }

    #[test]
    fn counts_past_the_cbc_limit_are_refused_at_once(n in (CBC_MAX_POINTS + 1)..=u64::MAX) {
        let t = std::time::Instant::now();
        let e = cbc(3, n, &Weights::inverse_square(3), 2).unwrap_err();
        prop_assert!(matches!(e, Error::TooManyPoints { .. }), "{}", e);
        prop_assert!(t.elapsed() < std::time::Duration::from_millis(100));
    }

    #[test]
    fn cubature_takes_any_finite_tolerance_and_scale(
        abs_exp in -300.0f64..300.0,
        rel_exp in -300.0f64..0.0,
        scale_exp in -300.0f64..300.0,
        seed in any::<u64>(),
    ) {
        let (abs, rel, scale) = (10f64.powf(abs_exp), 10f64.powf(rel_exp), 10f64.powf(scale_exp));
        let net = Sobol::scrambled(2, SobolScramble::Lms { seed }).unwrap();
        let rule = NetRule { m_init: 10, m_limit: 12 };
        let r = cub_net_g(&net, |x| scale * x[0] * x[1], Tolerance { abs, rel }, rule).unwrap();
        prop_assert!(r.estimate.is_finite() && r.error_bound.is_finite() && r.error_bound >= 0.0);
        prop_assert!(r.n >= 1 << 10 && r.n <= 1 << 12);
        // The estimate is that of x0·x1 scaled, whatever the magnitudes.
        prop_assert!((r.estimate / scale - 0.25).abs() < 1e-3, "{} at scale {}", r.estimate, scale);
        // A tolerance far above the value is met at once; the met flag agrees with the bound.
        if abs > 1e3 * scale {
            prop_assert!(r.met && r.n == 1 << 10);
        }
    }

    #[test]
    fn numbers_in_messages_are_short(x in any::<f64>()) {
        let text = Shown(x).to_string();
        prop_assert!(text.len() <= 24, "{}", text);
        if x.is_finite() {
            prop_assert_eq!(text.parse::<f64>().unwrap(), x);
        }
    }
}

#[test]
fn the_edges_of_the_tolerance_check_are_typed_errors() {
    let net = Sobol::scrambled(1, SobolScramble::Lms { seed: 1 }).unwrap();
    for (abs, rel) in [
        (f64::INFINITY, 0.0),
        (0.0, f64::NAN),
        (0.0, 0.0),
        (-1e300, 0.0),
    ] {
        let r = cub_net_g(&net, |x| x[0], Tolerance { abs, rel }, NetRule::default());
        assert!(matches!(r, Err(Error::InvalidParameter(_))), "{abs} {rel}");
    }
    // A message naming 1e300 shows it short.
    let e = Tolerance {
        abs: -1e300,
        rel: 0.0,
    }
    .check()
    .unwrap_err()
    .to_string();
    assert!(e.contains("-1e300") && e.len() < 120, "{e}");
}
