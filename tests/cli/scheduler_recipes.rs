//! The batch-scheduler recipes of docs/sharding.md, run on this machine: the Slurm array script and
//! the Kubernetes Indexed Job's command, with the index variables each scheduler sets, and the
//! `xargs -P` line; every set of parts merges into the unsharded run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Small studies (seconds); the recipes' own default is the Cornell box study.
const ARGS: &str = "--quick --study integrals,pixels --reps 3 --log2-max 7";

fn ok(o: Output) {
    assert!(
        o.status.success(),
        "failed: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ir-recipes-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A shell with `ir` on its PATH and the recipes' variables set.
fn sh(line: &str, out: &Path, vars: &[(&str, String)]) -> Output {
    let bin = Path::new(env!("CARGO_BIN_EXE_ir")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut c = Command::new("sh");
    c.args(["-c", line])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("PATH", path)
        .env("OUT", out)
        .env("IR_CONVERGE_ARGS", ARGS);
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().expect("sh runs")
}

fn csv_without_wall_time(dir: &Path, study: &str) -> String {
    let t = std::fs::read_to_string(dir.join(format!("{study}.csv"))).unwrap();
    t.lines()
        .map(|l| l.rsplit_once(',').unwrap().0)
        .collect::<Vec<_>>()
        .join("\n")
}

fn merge_and_compare(out: &Path, parts: &str, whole: &Path) {
    ok(sh(
        &format!("ir converge merge {parts} -o \"$OUT/merged\" --no-plots"),
        out,
        &[],
    ));
    for study in ["integrals", "pixels"] {
        assert_eq!(
            csv_without_wall_time(&out.join("merged"), study),
            csv_without_wall_time(whole, study),
            "{study}"
        );
    }
}

#[test]
fn slurm_kubernetes_and_xargs_recipes_merge_into_the_unsharded_run() {
    let whole = tmp("whole");
    ok(sh(
        "ir converge $IR_CONVERGE_ARGS --no-plots -o \"$OUT\"",
        &whole,
        &[],
    ));

    // Slurm: the array script itself, once per task, as `sbatch --array=1-3` would.
    let slurm = tmp("slurm");
    for k in 1..=3 {
        ok(sh(
            "bash scripts/slurm-converge.sh",
            &slurm,
            &[
                ("SLURM_ARRAY_TASK_ID", k.to_string()),
                ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                ("SLURM_CPUS_PER_TASK", "1".into()),
            ],
        ));
    }
    merge_and_compare(&slurm, "\"$OUT\"/part-*", &whole);

    // Kubernetes: the container's command from the manifest, with the index the Job sets.
    let manifest = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/k8s-converge.yaml"),
    )
    .unwrap();
    assert!(manifest.contains("completionMode: Indexed"));
    let line = manifest
        .lines()
        .find(|l| l.contains("ir converge") && l.contains("JOB_COMPLETION_INDEX"))
        .expect("the manifest's command")
        .trim()
        .trim_start_matches("- ");
    let k8s = tmp("k8s");
    for i in 0..4 {
        ok(sh(
            line,
            &k8s,
            &[
                ("JOB_COMPLETION_INDEX", i.to_string()),
                ("PARTS", "4".into()),
            ],
        ));
    }
    merge_and_compare(&k8s, "\"$OUT\"/part-*", &whole);

    // One machine: the xargs line of docs/sharding.md (GNU parallel takes the same arguments).
    let xargs = tmp("xargs");
    ok(sh(
        "seq 1 3 | xargs -P 2 -I{} ir converge $IR_CONVERGE_ARGS --shard {}/3 -o \"$OUT/part-{}\"",
        &xargs,
        &[],
    ));
    merge_and_compare(&xargs, "\"$OUT\"/part-*", &whole);
    for d in [whole, slurm, k8s, xargs] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The Dask driver on a `LocalCluster`, with the Python of `IR_TEST_PYTHON` (the notebooks'
/// environment, `notebooks/requirements.txt`, pins dask and distributed) or `python3`;
/// skipped, saying so, where that Python has no `dask.distributed` — unless `IR_TEST_PYTHON`
/// names it (as `.ci/run` does, after building the notebooks' environment): then a missing
/// Dask fails the test instead of passing it vacuously.
#[test]
fn dask_driver_merges_into_the_unsharded_run() {
    let named = std::env::var("IR_TEST_PYTHON").ok();
    let python = named.clone().unwrap_or_else(|| "python3".into());
    let has_dask = Command::new(&python)
        .args(["-c", "import dask.distributed"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        has_dask || named.is_none(),
        "IR_TEST_PYTHON={python} has no dask.distributed"
    );
    if !has_dask {
        eprintln!("skipped: {python} has no dask.distributed (set IR_TEST_PYTHON)");
        return;
    }
    let whole = tmp("dask-whole");
    ok(sh(
        "ir converge $IR_CONVERGE_ARGS --no-plots -o \"$OUT\"",
        &whole,
        &[],
    ));
    let out = tmp("dask");
    let line = format!(
        "{python} scripts/dask_converge.py --parts 3 --workers 2 --out \"$OUT\" --ir {} -- $IR_CONVERGE_ARGS",
        env!("CARGO_BIN_EXE_ir")
    );
    ok(sh(&line, &out, &[]));
    for study in ["integrals", "pixels"] {
        assert_eq!(
            csv_without_wall_time(&out.join("merged"), study),
            csv_without_wall_time(&whole, study),
            "{study}"
        );
    }
    for d in [whole, out] {
        let _ = std::fs::remove_dir_all(d);
    }
}
