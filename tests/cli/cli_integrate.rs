//! `ir integrate`: the guaranteed lattice rule meets the tolerance against
//! the exact integral over several shifts, reports an exhausted sample budget, and refuses
//! bad input with one clear line and a non-zero exit; the net rule is limited only by Sobol's
//! dimensions.

use crate::common::ir;
use std::process::Output;

fn integrate(integrand: &str, d: &str, tol: &str, seed: &str) -> (Output, serde_json::Value) {
    let out = ir(&[
        "integrate",
        "--integrand",
        integrand,
        "--dims",
        d,
        "--abs-tol",
        tol,
        "--method",
        "lattice",
        "--seed",
        seed,
        "--format",
        "json",
    ]);
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out, v)
}

#[test]
fn the_true_error_is_within_tolerance_for_several_shifts() {
    for (integrand, d, tols) in [
        ("keister", "3", &["1e-2", "1e-3", "2e-4"][..]),
        ("oscillatory", "4", &["1e-3", "1e-4", "1e-5"][..]),
    ] {
        for &tol in tols {
            let t: f64 = tol.parse().unwrap();
            for seed in ["0", "1", "2", "3", "4"] {
                let (out, v) = integrate(integrand, d, tol, seed);
                let ctx = format!("{integrand} d {d} tol {tol} seed {seed}");
                assert!(
                    out.status.success(),
                    "{ctx}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let (est, exact) = (
                    v["estimate"].as_f64().unwrap(),
                    v["exact"].as_f64().unwrap(),
                );
                assert!((est - exact).abs() <= t, "{ctx}: {est} vs {exact}");
                assert_eq!(v["method"], "lattice");
                assert_eq!(v["met"], true);
                assert!(v["error_bound"].as_f64().unwrap() <= t, "{ctx}");
                let n = v["n"].as_u64().unwrap();
                assert!(
                    n.is_power_of_two() && (1024..=1 << 20).contains(&n),
                    "{ctx}"
                );
                assert!(v["time_s"].as_f64().unwrap() >= 0.0);
            }
        }
    }
}

#[test]
fn an_exhausted_budget_prints_the_result_and_fails() {
    // 1e-9 on Keister needs far more than the 2^20 points the Kuo–Nuyens vector allows.
    let (out, v) = integrate("keister", "2", "1e-9", "0");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("budget exhausted") && err.contains("1048576 points"),
        "{err}"
    );
    assert_eq!(v["n"], 1 << 20);
    assert_eq!(v["met"], false);
    let (est, exact) = (
        v["estimate"].as_f64().unwrap(),
        v["exact"].as_f64().unwrap(),
    );
    assert!((est - exact).abs() < 1e-3 && v["error_bound"].as_f64().unwrap() > 1e-9);
}

#[test]
fn bad_input_is_one_clear_line_and_a_failure() {
    for (d, tol, needle) in [
        ("3", "0", "positive finite"),
        ("3", "-1e-3", "negative values are not accepted"),
        ("3", "NaN", "positive finite"),
        ("3", "inf", "positive finite"),
        ("9126", "1e-3", "at most 9125 dimensions"),
        ("0", "1e-3", "at least 1"),
    ] {
        let (out, _) = integrate("keister", d, tol, "0");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{d} {tol}");
        assert!(out.stdout.is_empty(), "{d} {tol}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{d} {tol}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn the_net_rule_takes_more_dimensions_than_the_lattice_vector_holds() {
    // Sobol has 21,201 dimensions, the built-in lattice vector 9,125: only the method in
    // use limits the dimension.
    let out = ir(&[
        "integrate",
        "--integrand",
        "oscillatory",
        "--dims",
        "9200",
        "--abs-tol",
        "1",
        "--method",
        "net",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dims"], 9200);
    assert!((v["estimate"].as_f64().unwrap() - v["exact"].as_f64().unwrap()).abs() <= 1.0);
}
