//! Replays the fuzz corpora (`fuzz/corpus/<target>/`: the seeds and every input that once
//! crashed a target) through the fuzz targets' own functions, on stable Rust, so that CI
//! keeps every fixed crash fixed without nightly or libFuzzer.

#[allow(dead_code)]
#[path = "../../fuzz/src/lib.rs"]
mod targets;

use std::path::Path;

#[test]
fn every_corpus_file_runs_through_its_target() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut total = 0;
    for target in targets::TARGETS {
        let dir = root.join(target);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        assert!(!files.is_empty(), "no seeds for {target}");
        for file in &files {
            let data = std::fs::read(file).unwrap();
            // A panic here names the file: rerun it with `cargo +nightly fuzz run <target> <file>`.
            eprintln!("{target}: {}", file.display());
            assert!(targets::run_target(target, &data));
        }
        total += files.len();
    }
    assert!(total >= 5 * 3, "only {total} corpus files");
}

#[test]
fn the_targets_accept_every_seed_kind_without_panicking() {
    // A few hand-written edge cases beside the corpus files.
    for target in targets::TARGETS {
        for data in [
            &b""[..],
            b"\0",
            b"\xff\xff\xff",
            b"\x93NUMPY\x03\x00\xff\xff\xff\xff",
            b"IRPART01\xff\xff\xff\xff\xff\xff\xff\xff",
        ] {
            assert!(targets::run_target(target, data));
        }
    }
    assert!(!targets::run_target("no-such-target", b""));
}
