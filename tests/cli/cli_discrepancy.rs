//! `ir discrepancy` end to end: files written by `ir points`, standard input, errors.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn ir(args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn ir");
    let mut pipe = child.stdin.take().expect("stdin");
    // A usage error makes ir exit before it reads its input: the write may then meet a closed
    // pipe, which is that case's expected outcome, not a failure of the test.
    if let Err(e) = pipe.write_all(stdin.unwrap_or_default()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "write stdin: {e}");
    }
    drop(pipe);
    child.wait_with_output().expect("ir runs")
}

fn stdout(o: &Output) -> String {
    assert!(
        o.status.success(),
        "ir failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).expect("utf-8")
}

#[test]
fn hammersley_star_discrepancy_from_a_csv_file_and_from_stdin() {
    let dir = std::env::temp_dir().join(format!("ir-disc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("h.csv");
    stdout(&ir(
        &[
            "points",
            "-s",
            "hammersley",
            "-n",
            "64",
            "-o",
            csv.to_str().unwrap(),
        ],
        None,
    ));
    // De Clerck: N·D* = 6/3 + 13/9 − 4/(9·64) for m = 6
    let expect = (2.0 + 13.0 / 9.0 - 4.0 / 576.0) / 64.0;
    let v: f64 = stdout(&ir(
        &["discrepancy", "--method", "star", csv.to_str().unwrap()],
        None,
    ))
    .trim()
    .parse()
    .unwrap();
    assert!((v - expect).abs() < 1e-15, "{v} vs {expect}");
    let bytes = std::fs::read(&csv).unwrap();
    let w: f64 = stdout(&ir(&["discrepancy", "-m", "star", "-"], Some(&bytes)))
        .trim()
        .parse()
        .unwrap();
    assert_eq!(v, w);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn npy_input_squared_and_projections() {
    let dir = std::env::temp_dir().join(format!("ir-disc-npy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let npy = dir.join("h.npy");
    stdout(&ir(
        &[
            "points",
            "-s",
            "halton",
            "-d",
            "3",
            "-n",
            "100",
            "-o",
            npy.to_str().unwrap(),
        ],
        None,
    ));
    let f = npy.to_str().unwrap();
    let d: f64 = stdout(&ir(&["discrepancy", "-m", "centered", f], None))
        .trim()
        .parse()
        .unwrap();
    let d2: f64 = stdout(&ir(
        &["discrepancy", "-m", "centered", "--squared", f],
        None,
    ))
    .trim()
    .parse()
    .unwrap();
    assert!((d * d - d2).abs() < 1e-15 * d2.max(1.0));
    let lines = stdout(&ir(
        &["discrepancy", "-m", "wrap-around", "--projections", "2", f],
        None,
    ));
    let coords: Vec<&str> = lines
        .lines()
        .map(|l| l.split('\t').next().unwrap())
        .collect();
    assert_eq!(coords, ["0,1", "0,2", "1,2"]);
    // a star discrepancy that must be bracketed prints an interval
    let out = stdout(&ir(
        &[
            "discrepancy",
            "-m",
            "star",
            "--exact-work",
            "0",
            "--max-cells",
            "50",
            f,
        ],
        None,
    ));
    assert!(
        out.trim().starts_with('[') && out.trim().ends_with(']'),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_names_the_line() {
    let cases: [(&[u8], &str); 4] = [
        (b"0.1,0.2\n0.3\n", "line 2"),
        (b"0.1,0.2\n0.3,x\n", "line 2, field 2"),
        (b"0.1\n\n1.5\n", "line 3"),
        (b"0.1\nNaN\n", "line 2"),
    ];
    for (input, needle) in cases {
        let o = ir(&["discrepancy", "-m", "l2-star"], Some(input));
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{err}");
    }
    let o = ir(&["discrepancy", "-m", "star"], Some(b""));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("no point"));
    let o = ir(&["discrepancy", "-m", "cd"], Some(b"0.5\n"));
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("unknown discrepancy method")
    );
}

#[test]
fn quadratic_measures_have_a_work_cap() {
    // 2000 points: 2·10^6 pair terms in 2-D, 4·10^6 sweep steps for the 2-D star. A cap
    // below that refuses before the work, naming it; the 1-D star and 2-D L2-star have fast
    // paths and no cap.
    let csv: String = (0..2000)
        .map(|i| {
            format!(
                "{},{}\n",
                (i as f64 + 0.5) / 2000.0,
                ((i * 7919) % 2000) as f64 / 2000.0
            )
        })
        .collect();
    for (method, needle) in [
        (
            "centered",
            "centered discrepancy of 2000 points in 2 dimensions takes about 4002000",
        ),
        (
            "star",
            "star discrepancy of 2000 points in 2 dimensions takes about 4000000",
        ),
        ("wrap-around", "more than --max-work 1000000"),
    ] {
        let o = ir(
            &["discrepancy", "-m", method, "--max-work", "1e6"],
            Some(csv.as_bytes()),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{method}: {err}");
    }
    let o = ir(
        &["discrepancy", "-m", "l2-star", "--max-work", "1e6"],
        Some(csv.as_bytes()),
    );
    stdout(&o);
    // The default cap admits it; projections count every one of them.
    stdout(&ir(
        &["discrepancy", "-m", "centered"],
        Some(csv.as_bytes()),
    ));
    let o = ir(
        &[
            "discrepancy",
            "-m",
            "centered",
            "--projections",
            "1",
            "--max-work",
            "3e6",
        ],
        Some(csv.as_bytes()),
    );
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("4002000"),
        "{:?}",
        o
    );
}

#[test]
fn huge_values_in_messages_are_short() {
    // 1e300 outside the unit cube: named as 1e300, not as its 301 digits.
    let o = ir(&["discrepancy", "-m", "star"], Some(b"0.5,1e300\n"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("1e300 is outside"),
        "{err}"
    );
    assert!(err.len() < 200, "{err}");
}
