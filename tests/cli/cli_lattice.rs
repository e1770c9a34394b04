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
