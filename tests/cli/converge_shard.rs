//! `ir converge --shard K/N` and `ir converge merge`: the merged parts are the unsharded run,
//! and parts that are not the parts of one run are refused with one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ir(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .expect("ir runs")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "ir failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ir-shard-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The small studies every test here runs: seconds, not minutes.
const STUDY: [&str; 8] = [
    "converge",
    "--quick",
    "--study",
    "integrals,pixels",
    "--reps",
    "3",
    "--log2-max",
    "8",
];

fn run_study(out: &Path, extra: &[&str]) -> Output {
    let mut a: Vec<&str> = STUDY.to_vec();
    a.extend_from_slice(extra);
    a.extend_from_slice(&["-o", out.to_str().unwrap()]);
    ir(&a)
}

/// A CSV without its last column (the measured wall time, the one value no rerun repeats).
fn without_wall_time(csv: &str) -> String {
    csv.lines()
        .map(|l| l.rsplit_once(',').unwrap().0)
        .collect::<Vec<_>>()
        .join("\n")
}

fn one_error_line(o: &Output) -> String {
    assert!(!o.status.success(), "ir succeeded");
    let err = String::from_utf8(o.stderr.clone()).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("ir: error: "), "{err}");
    err
}

#[test]
fn three_parts_merged_are_the_unsharded_run() {
    let whole = tmp("whole");
    ok(&run_study(&whole, &["--no-plots"]));
    let parts: Vec<PathBuf> = (1..=3).map(|k| tmp(&format!("p{k}"))).collect();
    for (k, p) in parts.iter().enumerate() {
        ok(&run_study(p, &["--shard", &format!("{}/3", k + 1)]));
    }
    let merged = tmp("merged");
    let mut a = vec!["converge", "merge"];
    a.extend(parts.iter().map(|p| p.to_str().unwrap()));
    a.extend(["-o", merged.to_str().unwrap()]);
    ok(&ir(&a));
    for study in ["integrals", "pixels"] {
        let w = std::fs::read_to_string(whole.join(format!("{study}.csv"))).unwrap();
        let m = std::fs::read_to_string(merged.join(format!("{study}.csv"))).unwrap();
        assert_eq!(w.lines().count(), m.lines().count());
        assert!(w.lines().count() > 80);
        // Every column but the wall time, byte for byte and in the same order.
        assert_eq!(without_wall_time(&w), without_wall_time(&m), "{study}");
        // The merge copies the parts' rows (wall times included) without changing a byte.
        let mut from_parts: Vec<String> = parts
            .iter()
            .flat_map(|p| {
                let t = std::fs::read_to_string(p.join(format!("{study}.part.csv"))).unwrap();
                t.lines().skip(1).map(String::from).collect::<Vec<_>>()
            })
            .collect();
        let mut merged_rows: Vec<String> = m.lines().skip(1).map(String::from).collect();
        from_parts.sort();
        merged_rows.sort();
        assert_eq!(from_parts, merged_rows);
        // Each part did about a third of the work.
        for p in &parts {
            let t = std::fs::read_to_string(p.join(format!("{study}.part.csv"))).unwrap();
            let share = (t.lines().count() - 1) as f64 / (w.lines().count() - 1) as f64;
            assert!((0.3..0.37).contains(&share), "{share}");
        }
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(merged.join(format!("{study}.json"))).unwrap(),
        )
        .unwrap();
        let whole_json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(whole.join(format!("{study}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(json["settings"], whole_json["settings"]);
        assert_eq!(json["shards"], 3);
        let slopes = |j: &serde_json::Value| -> Vec<serde_json::Value> {
            j["series"]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| s["fit"]["slope"].clone())
                .collect()
        };
        assert_eq!(slopes(&json), slopes(&whole_json));
    }
    let png = std::fs::read(merged.join("pixels.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));

    // Refusals, each one line naming the problem.
    let merge = |dirs: &[&Path]| {
        let mut a = vec!["converge", "merge"];
        a.extend(dirs.iter().map(|p| p.to_str().unwrap()));
        let out = tmp("refused");
        a.extend(["-o", out.to_str().unwrap(), "--no-plots"]);
        ir(&a)
    };
    let e = one_error_line(&merge(&[&parts[0], &parts[1]]));
    assert!(e.contains("part 3/3 missing"), "{e}");
    let e = one_error_line(&merge(&[&parts[0], &parts[1], &parts[1], &parts[2]]));
    assert!(e.contains("part 2/3 given twice"), "{e}");
    let other_seed = tmp("seed2");
    ok(&run_study(&other_seed, &["--shard", "3/3", "--seed", "2"]));
    let e = one_error_line(&merge(&[&parts[0], &parts[1], &other_seed]));
    assert!(
        e.contains("different runs") && e.contains("seed = 2"),
        "{e}"
    );
    let halves = tmp("half");
    ok(&run_study(&halves, &["--shard", "2/2"]));
    let e = one_error_line(&merge(&[&parts[0], &halves]));
    assert!(e.contains("is a part of"), "{e}");
    // A part whose rows were tampered with (a row removed) no longer matches its manifest.
    let cut = tmp("cut");
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["integrals.part.json", "pixels.part.json", "pixels.part.csv"] {
        std::fs::copy(parts[2].join(f), cut.join(f)).unwrap();
    }
    let csv = std::fs::read_to_string(parts[2].join("integrals.part.csv")).unwrap();
    let shorter: Vec<&str> = csv.lines().take(csv.lines().count() - 1).collect();
    std::fs::write(cut.join("integrals.part.csv"), shorter.join("\n") + "\n").unwrap();
    let e = one_error_line(&merge(&[&parts[0], &parts[1], &cut]));
    assert!(e.contains("manifest says"), "{e}");
    for d in parts
        .iter()
        .chain([&whole, &merged, &other_seed, &halves, &cut])
    {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_shards_are_refused_in_one_line() {
    let out = tmp("bad");
    for bad in ["0/3", "4/3", "1/0", "a/3", "3", "-1/3", "1/3/3", ""] {
        let o = run_study(&out, &["--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{bad}: {err}");
        // A leading minus reads as an option; everything else names the flag.
        assert!(
            err.contains("--shard") || bad.starts_with('-'),
            "{bad}: {err}"
        );
    }
    assert!(!out.exists());
    // A part reads the reference and never computes it: without one, it says so.
    let o = ir(&[
        "converge",
        "--quick",
        "--study",
        "cornell",
        "--shard",
        "1/2",
        "-o",
        out.to_str().unwrap(),
    ]);
    let e = one_error_line(&o);
    assert!(
        e.contains("no cached reference") && e.contains("reference_cornell_32x32"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
