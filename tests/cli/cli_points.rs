//! `ir points` end to end: formats, agreement with the library, and bad input.

use sampling::{Sequence, SequenceKind, SequenceOptions, build_sequence};
use std::process::Command;

fn ir(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .expect("run ir")
}

#[test]
fn csv_round_trips_every_value_exactly() {
    for name in [
        "halton",
        "owen-sobol",
        "scrambled-halton",
        "hammersley",
        "random",
    ] {
        let out = ir(&[
            "points",
            "--sequence",
            name,
            "--dims",
            "3",
            "--count",
            "300",
            "--seed",
            "5",
        ]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let kind: SequenceKind = name.parse().unwrap();
        let seq = build_sequence(
            kind,
            3,
            &SequenceOptions {
                seed: 5,
                skip: 0,
                count: Some(300),
            },
        )
        .unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.len(), 300);
        for (i, row) in rows.iter().enumerate() {
            let xs: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(xs.len(), 3);
            for (d, x) in xs.iter().enumerate() {
                assert_eq!(*x, seq.sample(i as u64, d), "{name} point {i} dim {d}");
            }
        }
    }
}

#[test]
fn npy_has_a_valid_header_and_the_same_values() {
    let dir = std::env::temp_dir().join(format!("ir-points-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.npy");
    let out = ir(&[
        "points",
        "-s",
        "sobol",
        "-d",
        "5",
        "-n",
        "100",
        "--skip",
        "7",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + hlen) % 64, 0, "data must be 64-byte aligned");
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(
        header.contains("'descr': '<f8'") && header.contains("'shape': (100, 5)"),
        "{header}"
    );
    let data = &bytes[10 + hlen..];
    assert_eq!(data.len(), 100 * 5 * 8);
    let s = sampling::Sobol::new(5).unwrap();
    for (k, chunk) in data.chunks_exact(8).enumerate() {
        let x = f64::from_le_bytes(chunk.try_into().unwrap());
        assert_eq!(x, s.sample(7 + (k / 5) as u64, k % 5));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_one_clear_line_and_a_failure() {
    let cases: &[(&[&str], &str)] = &[
        (&["points", "-s", "sobolev", "-n", "4"], "unknown sequence"),
        (
            &["points", "-s", "halton", "-d", "0", "-n", "4"],
            "at least one dimension",
        ),
        (
            &["points", "-s", "halton", "-d", "1000000000", "-n", "4"],
            "at most",
        ),
        (
            &["points", "-s", "random", "-d", "1000000000", "-n", "4"],
            "at most",
        ),
        (
            &["points", "-s", "sobol", "-d", "21202", "-n", "4"],
            "at most 21201",
        ),
        (&["points", "-s", "halton", "-n", "0"], "at least 1"),
        (
            &["points", "-s", "hammersley", "-n", "4", "--skip", "9"],
            "outside",
        ),
        (
            &["points", "-s", "vdc", "-d", "3", "-n", "4"],
            "van der Corput",
        ),
        (
            &[
                "points",
                "-s",
                "halton",
                "-n",
                "4",
                "-o",
                "/nonexistent-dir/x.csv",
            ],
            "does not exist",
        ),
        (
            &["points", "-s", "halton", "-n", "4", "-o", "/tmp"],
            "is a directory",
        ),
    ];
    for (args, needle) in cases {
        let out = ir(args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    // clap's own errors (negative counts) also fail without a panic.
    let out = ir(&["points", "-s", "halton", "-n", "-5"]);
    assert!(!out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

#[test]
fn the_npy_extension_is_read_in_any_case() {
    let dir = crate::common::scratch("points-npy-case");
    for name in ["p.NPY", "q.Npy", "r.npy"] {
        let path = dir.join(name);
        let o = ir(&[
            "points",
            "-s",
            "halton",
            "-n",
            "4",
            "-o",
            crate::common::s(&path),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(b"\x93NUMPY"), "{name} is not NPY");
        assert_eq!(bytes.len(), 128 + 4 * 2 * 8, "{name}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_endless_generating_vector_is_refused_after_a_small_read() {
    // /dev/zero never ends: reading stops at the vector's own cap (16 MiB), not at the
    // gibibyte a point file may take.
    let t = std::time::Instant::now();
    let o = ir(&[
        "points",
        "-s",
        "lattice",
        "-n",
        "4",
        "--generating-vector",
        "/dev/zero",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("/dev/zero") && err.contains("16777216 bytes"),
        "{err}"
    );
    assert!(t.elapsed() < std::time::Duration::from_secs(20));
}
