//! `ir points` with the lattice and interlaced sequences, and `ir lattice cbc`: agreement
//! with the library, and bad input (one clear line, non-zero exit).

use sampling::lattice::{GeneratingVector, LatticeOrder, Weights, cbc};
use sampling::{InterlacedScramble, InterlacedSobol, Lattice, Sequence};
use std::process::Command;

fn ir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .expect("run ir")
}

fn rows(out: &std::process::Output) -> Vec<Vec<f64>> {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn scratch(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ir-cli-lattice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn same(rows: &[Vec<f64>], seq: &dyn Sequence, start: u64) {
    for (i, row) in rows.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            assert_eq!(x, seq.sample(start + i as u64, j), "point {i} dim {j}");
        }
    }
}

#[test]
fn lattice_points_in_every_order_equal_the_library() {
    let kuo = GeneratingVector::kuo();
    let cases: [(&str, &[&str], Lattice, u64); 4] = [
        ("lattice", &[], Lattice::new(4).unwrap(), 0),
        (
            "lattice",
            &["--lattice-order", "gray"],
            Lattice::from_vector(&kuo, 4, LatticeOrder::Gray).unwrap(),
            0,
        ),
        (
            "lattice",
            &["--lattice-order", "natural", "--skip", "3"],
            Lattice::from_vector(&kuo, 4, LatticeOrder::Natural { points: 67 }).unwrap(),
            3,
        ),
        (
            "shifted-lattice",
            &["--seed", "9"],
            Lattice::new(4).unwrap().shifted(9),
            0,
        ),
    ];
    for (name, extra, lattice, start) in cases {
        let mut args = vec!["points", "--sequence", name, "--dims", "4", "--count", "64"];
        args.extend_from_slice(extra);
        let r = rows(&ir(&args));
        assert_eq!(r.len(), 64);
        same(&r, &lattice, start);
    }
}

#[test]
fn interlaced_points_equal_the_library() {
    for (name, alpha, scramble) in [
        ("interlaced-sobol", 3, InterlacedScramble::None),
        (
            "shift-interlaced-sobol",
            2,
            InterlacedScramble::Shift { seed: 5 },
        ),
        (
            "lms-interlaced-sobol",
            2,
            InterlacedScramble::Lms { seed: 5 },
        ),
    ] {
        let a = alpha.to_string();
        let r = rows(&ir(&[
            "points",
            "--sequence",
            name,
            "--dims",
            "3",
            "--count",
            "40",
            "--alpha",
            &a,
            "--seed",
            "5",
        ]));
        same(
            &r,
            &InterlacedSobol::scrambled(3, alpha, scramble).unwrap(),
            0,
        );
    }
}

#[test]
fn cbc_prints_a_vector_that_points_reads_back() {
    let out = ir(&[
        "lattice",
        "cbc",
        "--dims",
        "5",
        "--count",
        "1009",
        "--weights",
        "0.5",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rule = cbc(5, 1009, &Weights(vec![0.5; 5]), 2).unwrap();
    let z: Vec<u64> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(z, rule.z);
    let p: f64 = text
        .split("P_alpha = ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((p - rule.errors[4]).abs() <= 1e-6 * p, "{p}");
    let file = scratch("cbc.txt", &text);
    let r = rows(&ir(&[
        "points",
        "--sequence",
        "lattice",
        "--lattice-order",
        "natural",
        "--dims",
        "5",
        "--count",
        "1009",
        "--generating-vector",
        file.to_str().unwrap(),
    ]));
    let v = GeneratingVector::new(rule.z.clone(), 1009).unwrap();
    same(
        &r,
        &Lattice::from_vector(&v, 5, LatticeOrder::Natural { points: 1009 }).unwrap(),
        0,
    );
}

#[test]
fn integrate_meets_the_tolerance_and_prints_json() {
    for (integrand, d, tol, method) in [
        ("keister", "3", "1e-3", "net"),
        ("oscillatory", "4", "1e-4", "net"),
        ("product-peak", "2", "1e-3", "rqmc"),
        ("keister", "3", "1e-3", "lattice"),
    ] {
        let out = ir(&[
            "integrate",
            "--integrand",
            integrand,
            "--dims",
            d,
            "--abs-tol",
            tol,
            "--method",
            method,
            "--format",
            "json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let (est, exact) = (
            v["estimate"].as_f64().unwrap(),
            v["exact"].as_f64().unwrap(),
        );
        assert!(
            (est - exact).abs() <= tol.parse::<f64>().unwrap(),
            "{integrand}: {est} vs {exact}"
        );
        assert!(v["error_bound"].as_f64().unwrap() <= tol.parse::<f64>().unwrap());
        assert!(v["n"].as_u64().unwrap() >= 1024 && v["time_s"].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn bad_input_is_one_clear_line_and_a_failure() {
    let non_integer = scratch("nonint.txt", "# max_points = 1024\n1\n3.5\n");
    let zero = scratch("zero.txt", "# max_points = 1024\n1\n0\n");
    let even = scratch("even.txt", "# max_points = 1024\n1\n6\n");
    let short = scratch("short.txt", "# max_points = 1024\n1\n");
    let no_count = scratch("no_count.txt", "1\n3\n");
    let p = |f: &std::path::PathBuf| f.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--generating-vector".into(), p(&non_integer)],
            "not a positive integer",
        ),
        (vec!["--generating-vector".into(), p(&zero)], "is zero"),
        (vec!["--generating-vector".into(), p(&even)], "odd"),
        (
            vec!["--generating-vector".into(), p(&short)],
            "at most 1 dimensions",
        ),
        (
            vec!["--generating-vector".into(), p(&no_count)],
            "max_points",
        ),
        (
            vec!["--generating-vector".into(), "/nonexistent/z.txt".into()],
            "cannot read",
        ),
        (
            vec!["--skip".into(), "1048576".into()],
            "past the 1048576 points",
        ),
        (vec!["--alpha".into(), "2".into()], "--alpha applies"),
    ];
    let base = [
        "points",
        "--sequence",
        "lattice",
        "--count",
        "16",
        "--dims",
        "2",
    ];
    let mut all: Vec<(Vec<String>, &str)> = cases
        .into_iter()
        .map(|(extra, needle)| {
            let mut a: Vec<String> = base.iter().map(|s| s.to_string()).collect();
            a.extend(extra);
            (a, needle)
        })
        .collect();
    let strs = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    all.push((
        strs(&[
            "points",
            "--sequence",
            "interlaced-sobol",
            "--count",
            "4",
            "--alpha",
            "0",
        ]),
        "alpha must be between 1 and 8",
    ));
    all.push((
        strs(&[
            "points",
            "--sequence",
            "interlaced-sobol",
            "--count",
            "4",
            "--alpha",
            "9",
        ]),
        "alpha must be between 1 and 8",
    ));
    all.push((
        strs(&[
            "points",
            "--sequence",
            "interlaced-sobol",
            "--count",
            "4",
            "--alpha",
            "3",
            "--dims",
            "7068",
        ]),
        "at most 7067 dimensions",
    ));
    all.push((
        strs(&[
            "points",
            "--sequence",
            "sobol",
            "--count",
            "4",
            "--lattice-order",
            "gray",
        ]),
        "lattice sequences only",
    ));
    all.push((
        strs(&[
            "points",
            "--sequence",
            "lattice",
            "--count",
            "4",
            "--dims",
            "9126",
        ]),
        "at most 9125 dimensions",
    ));
    all.push((
        strs(&["points", "--sequence", "lattice", "--count", "1048577"]),
        "past the 1048576 points",
    ));
    all.push((
        strs(&[
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "3",
            "--abs-tol",
            "0",
        ]),
        "positive finite",
    ));
    all.push((
        strs(&[
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "3",
            "--abs-tol",
            "NaN",
        ]),
        "positive finite",
    ));
    all.push((
        strs(&["integrate", "--integrand", "keister", "--dims", "3"]),
        "--abs-tol or --rel-tol",
    ));
    all.push((
        strs(&[
            "integrate",
            "--integrand",
            "nope",
            "--dims",
            "3",
            "--abs-tol",
            "1e-3",
        ]),
        "unknown integrand 'nope'",
    ));
    all.push((
        strs(&["lattice", "cbc", "--dims", "3", "--count", "1024"]),
        "prime",
    ));
    all.push((
        strs(&[
            "lattice",
            "cbc",
            "--dims",
            "3",
            "--count",
            "101",
            "--weights",
            "1,2",
        ]),
        "2 values for 3 dimensions",
    ));
    all.push((
        strs(&[
            "lattice",
            "cbc",
            "--dims",
            "3",
            "--count",
            "101",
            "--smoothness",
            "3",
        ]),
        "2, 4 or 6",
    ));
    all.push((
        strs(&[
            "lattice",
            "cbc",
            "--dims",
            "2",
            "--count",
            "101",
            "--weights",
            "0",
        ]),
        "positive",
    ));
    for (args, needle) in all {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = ir(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(lines[0].starts_with("ir: error: "), "{args:?}: {err}");
        assert!(
            lines[0].contains(needle),
            "{args:?}: '{needle}' not in {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?} printed");
    }
}

/// The vector and the `P_alpha` text of `ir lattice cbc ARGS`, which must succeed.
fn cbc_output(args: &[&str]) -> (Vec<u64>, String, String) {
    let o = ir(&[&["lattice", "cbc"][..], args].concat());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    let text = String::from_utf8(o.stdout).unwrap();
    let header = text.lines().next().unwrap();
    let p = header.split("P_alpha = ").nth(1).unwrap().to_string();
    let z = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.parse().unwrap())
        .collect();
    (z, p, err)
}

#[test]
fn counts_near_two_to_the_64_are_refused_at_once() {
    // The largest prime below 2^64: trial division took over a minute before the size check.
    for count in ["18446744073709551557", "4294967311", "67108879"] {
        let t = std::time::Instant::now();
        let o =
            crate::common::ir_limited("", &["lattice", "cbc", "-d", "2", "-n", count], None, 30);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
        assert!(
            err.lines().count() == 1 && err.contains("67108864 points"),
            "{err}"
        );
        assert!(
            t.elapsed() < std::time::Duration::from_secs(5),
            "{count}: {:?}",
            t.elapsed()
        );
    }
}

#[test]
fn huge_and_tiny_weights_give_finite_errors_and_real_vectors() {
    // Products of 1 + γω past f64 (γ = 1e150 in three dimensions) printed NaN, and from 1e160
    // or at 1e-8 every candidate tied and the vector was all ones: every point on the
    // diagonal. Scaled arithmetic keeps both ends exact enough to choose.
    for w in [
        "1e150", "1e160", "1e300", "1.7e308", "1e-8", "1e-100", "1e-300",
    ] {
        let (z, p, err) = cbc_output(&["-d", "5", "-n", "1009", "--weights", w]);
        assert_eq!(z.len(), 5);
        assert!(z[1..].iter().all(|&c| c > 1 && c <= 504), "{w}: {z:?}");
        let mut sorted = z.clone();
        sorted.sort_unstable();
        sorted.dedup();
        let g: f64 = w.parse().unwrap();
        // Huge weights make the d-fold interactions (γ^d) outweigh the pairs a repeated
        // component costs (γ^(d−1)), so CBC may repeat one; then it says so.
        if sorted.len() < 5 {
            assert!(g > 1.0, "{w}: repeated components {z:?}");
            assert!(
                err.contains("warning: components"),
                "{w}: {z:?} without a warning"
            );
        } else {
            assert!(err.is_empty(), "{w}: {err}");
        }
        // Mantissa and exponent apart: past f64 (1.7e308 in five dimensions) the text still
        // holds the value.
        let (mantissa, exponent) = p.split_once('e').unwrap_or_else(|| panic!("{w}: {p}"));
        let (mantissa, exponent): (f64, f64) =
            (mantissa.parse().unwrap(), exponent.parse().unwrap());
        assert!((1.0..10.0).contains(&mantissa), "{w}: P_alpha = {p}");
        // P_α grows with the weights like γ^d for large γ and like γ for small γ.
        let log = mantissa.log10() + exponent;
        if g > 1.0 {
            assert!(log > 5.0 * g.log10() - 10.0, "{w}: {p}");
        } else {
            assert!((log - g.log10()).abs() < 6.0, "{w}: {p}");
        }
    }
    // Tiny equal weights tend to the weights' own limit rule, not to z = 1: the first
    // choices agree with those of moderately small weights.
    let (z8, ..) = cbc_output(&["-d", "5", "-n", "1009", "--weights", "1e-8"]);
    let (z6, ..) = cbc_output(&["-d", "5", "-n", "1009", "--weights", "1e-6"]);
    assert_eq!(z8[1], z6[1]);
    assert_ne!(z8, [1; 5]);
    // Huge equal weights: the same choice whatever their size once 1 + γω ≈ γω.
    let (z150, ..) = cbc_output(&["-d", "5", "-n", "1009", "--weights", "1e150"]);
    let (z300, ..) = cbc_output(&["-d", "5", "-n", "1009", "--weights", "1e300"]);
    assert_eq!(z150, z300);
}

#[test]
fn a_vector_with_repeated_components_is_not_printed_silently() {
    // N = 7 has three candidates: six dimensions must repeat one, which puts two coordinates
    // on the diagonal of their projection.
    let (z, _, err) = cbc_output(&["-d", "6", "-n", "7"]);
    assert_eq!(z.len(), 6);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("ir: warning: components") && err.contains("diagonal"),
        "{err}"
    );
}
