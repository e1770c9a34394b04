//! The limits every size and budget check takes from where the process really is: the
//! directory a bare output name lands in, the file-size, address-space and data limits of the
//! process, and a closed standard output. Each child runs under a shell prelude that would
//! stop a regression (a killed process, a watchdog) before it filled the disk or the memory.

use crate::common::{ir_limited, names, scratch};
use std::process::Output;

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails unless `o` is one `ir: error:` line containing every `needle`, with a non-zero exit
/// (not a signal: a regression killed by SIGXFSZ or SIGABRT fails here too).
fn refused(o: &Output, needles: &[&str]) {
    let e = err(o);
    assert!(
        o.status.code().is_some_and(|c| c != 0),
        "{:?}: {e}",
        o.status
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with("ir: error: "), "{e}");
    for n in needles {
        assert!(e.contains(n), "'{n}' not in: {e}");
    }
    assert!(
        !e.contains("panicked") && !e.contains("memory allocation"),
        "{e}"
    );
}

#[test]
fn a_bare_output_name_is_checked_in_the_current_directory() {
    // The parent of `x.npy` is the empty path, whose free space cannot be read: the check must
    // use the current directory. `ulimit -f` stops a regression that writes before refusing
    // (SIGXFSZ); the free-space refusal comes first since the size is past any disk.
    let dir = scratch("limits-bare");
    for (name, count) in [
        ("x.npy", "18446744073709551615"),
        ("x.csv", "18446744073709551615"),
        ("x.npy", "9223372036854775808"),
        ("x.csv", "100000000000"),
    ] {
        let t = std::time::Instant::now();
        let o = ir_limited(
            "ulimit -f 20000",
            &[
                "points",
                "--sequence",
                "sobol",
                "--dims",
                "2",
                "--count",
                count,
                "-o",
                name,
            ],
            Some(&dir),
            60,
        );
        refused(
            &o,
            &[&format!("'{name}'"), "more than the free space of '.'"],
        );
        assert!(
            t.elapsed() < std::time::Duration::from_secs(10),
            "{name} {count}"
        );
        assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_file_size_limit_is_an_output_limit() {
    // 100000 points of CSV (about 4 MB) under `ulimit -f 1000` (512 kB in dash's blocks):
    // refused up front, by
    // name, instead of the kernel's SIGXFSZ half-way (which kills the process and leaves its
    // temporary file).
    let dir = scratch("limits-fsize");
    let o = ir_limited(
        "ulimit -f 1000",
        &["points", "-s", "sobol", "-n", "100000", "-o", "p.csv"],
        Some(&dir),
        60,
    );
    refused(&o, &["'p.csv'", "file-size limit (ulimit -f)"]);
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    // A write that fails anyway (SIGXFSZ ignored: the write returns EFBIG) names the file.
    // (2500 dimensions from 504 candidates repeat components: a warning line comes first.)
    let o = ir_limited(
        "ulimit -f 4\ntrap '' XFSZ",
        &["lattice", "cbc", "-d", "2500", "-n", "1009", "-o", "v.txt"],
        Some(&dir),
        60,
    );
    let e = err(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    let last = e.lines().last().unwrap_or_default();
    assert!(last.starts_with("ir: error: cannot write 'v.txt'"), "{e}");
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_memory_check_takes_the_process_limits() {
    // 16384² needs about 14 GiB; under `ulimit -v` (4 GB) the allocation would abort the
    // process with a backtrace. The check sees the limit, whatever the machine has.
    let dir = scratch("limits-as");
    for args in [
        &[
            "reference",
            "--width",
            "16384",
            "--height",
            "16384",
            "-o",
            "r.exr",
        ][..],
        &[
            "render", "--width", "16384", "--height", "16384", "-o", "r.exr",
        ],
    ] {
        let o = ir_limited("ulimit -v 4000000", args, Some(&dir), 120);
        refused(&o, &["needs about", "address-space limit (ulimit -v)"]);
        assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    }
    // The data limit (`ulimit -d`) binds the same way.
    let o = ir_limited(
        "ulimit -d 4000000",
        &[
            "reference",
            "--width",
            "16384",
            "--height",
            "16384",
            "-o",
            "r.exr",
        ],
        Some(&dir),
        120,
    );
    refused(&o, &["needs about", "data-segment limit (ulimit -d)"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_closed_standard_output_fails_with_one_line() {
    // `>&-`: the runtime reopens the descriptor on /dev/null, so without the check every
    // byte would vanish and the command exit 0.
    let dir = scratch("limits-stdout");
    let pts = dir.join("p.csv");
    std::fs::write(&pts, "0.1,0.2\n0.6,0.7\n").unwrap();
    for args in [
        &["points", "-s", "halton", "-n", "4"][..],
        &["points", "-s", "halton", "-n", "4", "-o", "-"],
        &["lattice", "cbc", "-d", "3", "-n", "31"],
        &[
            "integrate",
            "--integrand",
            "keister",
            "--dims",
            "2",
            "--abs-tol",
            "1e-2",
        ],
        &["discrepancy", "-m", "star", crate::common::s(&pts)],
    ] {
        let o = ir_limited("exec >&-", args, Some(&dir), 60);
        refused(&o, &["standard output is closed"]);
    }
    // converge prints its tables: refused before it creates its directory.
    let o = ir_limited(
        "exec >&-",
        &[
            "converge", "--quick", "--study", "pixels", "--reps", "4", "-o", "c",
        ],
        Some(&dir),
        60,
    );
    refused(&o, &["standard output is closed"]);
    assert!(!dir.join("c").exists());
    // Redirected to /dev/null on purpose: not an error.
    let o = ir_limited(
        "exec >/dev/null",
        &["points", "-s", "halton", "-n", "4"],
        None,
        60,
    );
    assert!(o.status.success(), "{}", err(&o));
    std::fs::remove_dir_all(&dir).ok();
}
