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

fn json_of(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null)
}

#[test]
fn net_and_rqmc_stop_at_their_sample_budget() {
    // A tolerance no rule can meet: before the budget the net rule grew to gigabytes (and
    // aborted under a memory limit) and RQMC ran on for hours. `ulimit -v` turns the former
    // into a test failure, the watchdog the latter.
    for (method, budget, n) in [
        ("net", None, 1u64 << 24),
        ("rqmc", None, 1 << 24),
        ("net", Some("100000"), 1 << 16),
        ("rqmc", Some("100000"), 1 << 16),
    ] {
        let mut args = vec![
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "2",
            "--abs-tol",
            "1e-300",
            "--method",
            method,
            "--format",
            "json",
        ];
        if let Some(b) = budget {
            args.extend(["--max-points", b]);
        }
        let o = crate::common::ir_limited("ulimit -v 4000000", &args, None, 300);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{method}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("budget exhausted") && err.contains(&format!("{n} points")),
            "{err}"
        );
        let v = json_of(&o);
        assert_eq!(
            (v["n"].as_u64(), v["met"].as_bool()),
            (Some(n), Some(false)),
            "{method}"
        );
        let (est, exact) = (
            v["estimate"].as_f64().unwrap(),
            v["exact"].as_f64().unwrap(),
        );
        assert!((est - exact).abs() < 1e-4, "{method}: {est} vs {exact}");
    }
    // A budget too small for the first step, or past the lattice's vector, is refused.
    for (method, budget, needle) in [
        ("net", "512", "less than the 1024 points"),
        ("rqmc", "1000", "less than the 1024 points"),
        ("lattice", "2097152", "built for"),
        ("net", "18446744073709551615", "2^40"),
    ] {
        let o = ir(&[
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "2",
            "--abs-tol",
            "1e-3",
            "--method",
            method,
            "--max-points",
            budget,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
        assert!(
            err.lines().count() == 1 && err.contains(needle),
            "{method} {budget}: {err}"
        );
    }
}

#[test]
fn a_budget_past_the_memory_is_refused_before_it_runs() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ir"))
        .args([
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "2",
            "--abs-tol",
            "1e-300",
            "--max-points",
            "1099511627776",
        ])
        .env("IR_MEMORY_LIMIT", "1000000000")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
    assert!(
        err.contains("a budget of 2^40 points needs about 32.00 TiB"),
        "{err}"
    );
}

#[test]
fn a_bound_that_jumps_between_sample_sizes_is_reported() {
    // Corner peak in 64 dimensions: the rules report the tolerance met while the true error
    // is up to 12 times the bound (the exact value is checked independently in the sampling
    // tests). Their intervals at two sample sizes are disjoint, so the bound cannot hold at
    // both: the cone condition fails, and the command says so.
    for (method, seed) in [
        ("net", "0"),
        ("net", "1"),
        ("lattice", "0"),
        ("lattice", "2"),
    ] {
        let args = [
            "integrate",
            "--integrand",
            "corner-peak",
            "--dims",
            "64",
            "--rel-tol",
            "1e-2",
            "--method",
            method,
            "--seed",
            seed,
        ];
        let o = ir(&[&args[..], &["--format", "json"]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{method} {seed}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("not guaranteed") && err.contains("disjoint"),
            "{err}"
        );
        let v = json_of(&o);
        assert_eq!(v["met"], true);
        assert_eq!(v["guaranteed"], false);
        assert_eq!(v["cone_condition"]["bound_jumped"], true);
        let text = ir(&args);
        let line = String::from_utf8_lossy(&text.stdout);
        assert!(line.contains("[cone condition violated"), "{line}");
    }
    // A smooth integrand at a coarse tolerance: nothing contradicts the cone.
    let o = ir(&[
        "integrate",
        "--integrand",
        "oscillatory",
        "--dims",
        "4",
        "--abs-tol",
        "1e-3",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = json_of(&o);
    assert_eq!(v["guaranteed"], true);
    assert_eq!(v["cone_condition"]["violated"], false);
    assert!(
        v["cone_condition"]["sample_sizes_compared"]
            .as_u64()
            .unwrap()
            >= 1
    );
}
