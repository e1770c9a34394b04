//! Every command of `ir` given nonsense: one `ir: error: …` line naming the problem, a non-zero
//! exit, no panic, and no file (partial or temporary) left in the output directory.

use std::path::PathBuf;
use std::process::{Command, Stdio};

struct Scratch {
    root: PathBuf,
}

impl Scratch {
    fn new(tag: &str) -> Self {
        let root = std::env::temp_dir().join(format!("ir-bad-input-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("out")).unwrap();
        std::fs::create_dir_all(root.join("a-directory")).unwrap();
        let files: &[(&str, &[u8])] = &[
            ("empty.csv", b""),
            ("comments.csv", b"# only a comment\n\n"),
            ("good.csv", b"0.1,0.2\n0.6,0.7\n0.3,0.9\n"),
            ("ragged.csv", b"0.1,0.2\n0.3\n"),
            ("outside.csv", b"0.1,0.2\n0.3,1.5\n"),
            ("binary.dat", b"\xff\xfe\x00\x01garbage"),
            ("truncated.npy", b"\x93NUMPY\x01\x00\xff\xff{'descr'"),
            ("empty.obj", b""),
            ("nolight.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            // tobj 4.0.5 panics on a colour with one number; the loader checks first.
            ("short.mtl", b"newmtl m\nKd 0.5\n"),
            (
                "shortkd.obj",
                b"mtllib short.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n",
            ),
            ("garbage.toml", b"this is = = not toml [[["),
            ("noobj.toml", b"[render]\nwidth = 8\n"),
            ("garbage.json", b"{\"obj\": 12,"),
            ("empty.irpart", b""),
            ("garbage.irpart", b"IRPARTxx not a partial render at all"),
            ("a-file", b"not a directory"),
        ];
        // 40 dimensions: C(40, 20) ≈ 1.4e11 projections of order 20.
        let row = vec!["0.5"; 40].join(",");
        std::fs::write(root.join("wide.csv"), format!("{row}\n{row}\n")).unwrap();
        for (name, bytes) in files {
            std::fs::write(root.join(name), bytes).unwrap();
        }
        Scratch { root }
    }

    fn p(&self, name: &str) -> String {
        self.root.join(name).to_string_lossy().into_owned()
    }

    /// Every entry of the output directory (temporary files included).
    fn outputs(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(self.root.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

/// Runs `ir` with a 4 GiB memory limit (so that memory checks do not depend on the machine).
fn ir(args: &[String]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .env("IR_MEMORY_LIMIT", (4u64 << 30).to_string())
        .stdin(Stdio::null())
        .output()
        .expect("run ir")
}

fn check(case: &[String], needle: &str, out: &std::process::Output, dir: &Scratch) {
    let r = std::panic::catch_unwind(|| check_one(case, needle, out, dir));
    if r.is_err() {
        // Leave nothing behind for the next case; the failure is reported at the end.
        for f in dir.outputs() {
            let _ = std::fs::remove_file(dir.root.join("out").join(f));
        }
        FAILED.with(|f| f.borrow_mut().push(format!("{case:?}")));
    }
}

thread_local! {
    static FAILED: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn check_one(case: &[String], needle: &str, out: &std::process::Output, dir: &Scratch) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{case:?} should fail: {err}");
    assert!(!err.contains("panicked"), "{case:?} panicked: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{case:?}: not one line: {err}");
    assert!(lines[0].starts_with("ir: error: "), "{case:?}: {err}");
    assert!(
        lines[0].to_lowercase().contains(&needle.to_lowercase()),
        "{case:?}: '{needle}' not in: {err}"
    );
    assert!(
        out.stdout.is_empty(),
        "{case:?} printed to stdout: {:?}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(dir.outputs(), Vec::<String>::new(), "{case:?} left files");
}

#[test]
fn every_command_refuses_nonsense_with_one_line() {
    let d = Scratch::new("all");
    let o = |name: &str| d.p(&format!("out/{name}"));
    let missing_dir = d.p("no-such-dir/x.exr");
    let tiny = ["--width", "2", "--height", "2", "-q"];
    // (arguments, text the error line must contain)
    let mut cases: Vec<(Vec<String>, &str)> = Vec::new();
    fn add(cases: &mut Vec<(Vec<String>, &str)>, args: &[&str], needle: &'static str) {
        cases.push((args.iter().map(|s| s.to_string()).collect(), needle));
    }

    // ir points
    let csv = o("p.csv");
    add(
        &mut cases,
        &["points", "-s", "sobolev", "-n", "4"],
        "unknown sequence",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-n", "-5"],
        "negative",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-n", "many"],
        "invalid value",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-n", "0", "-o", &csv],
        "at least 1",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-d", "0", "-n", "4", "-o", &csv],
        "dimension",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-d", "-3", "-n", "4"],
        "negative",
    );
    for s in ["halton", "sobol", "owen-sobol", "random", "hammersley"] {
        add(
            &mut cases,
            &["points", "-s", s, "-d", "1000000000", "-n", "4", "-o", &csv],
            "at most",
        );
    }
    add(
        &mut cases,
        &["points", "-s", "vdc", "-d", "2", "-n", "4"],
        "van der corput",
    );
    add(
        &mut cases,
        &["points", "-s", "hammersley", "-n", "4", "--skip", "4"],
        "",
    );
    add(
        &mut cases,
        &["points", "-s", "halton", "-n", "4", "--format", "xml"],
        "invalid value",
    );
    add(
        &mut cases,
        &[
            "points",
            "-s",
            "halton",
            "-n",
            "4",
            "-o",
            &d.p("a-directory"),
        ],
        "is a directory",
    );
    add(
        &mut cases,
        &[
            "points",
            "-s",
            "halton",
            "-n",
            "4",
            "-o",
            &d.p("no-such-dir/x.csv"),
        ],
        "does not exist",
    );
    add(
        &mut cases,
        &[
            "points",
            "-s",
            "halton",
            "-n",
            "4",
            "-o",
            &d.p("a-file/x.csv"),
        ],
        "does not exist",
    );
    add(&mut cases, &["points", "-n", "4"], "--sequence");

    // ir discrepancy
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("empty.csv")],
        "no point",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("comments.csv")],
        "no point",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "l2-star", &d.p("ragged.csv")],
        "ragged",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "centered", &d.p("outside.csv")],
        "outside the unit cube",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("binary.dat")],
        "utf-8",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("truncated.npy")],
        ".npy",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("a-directory")],
        "cannot read",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "star", &d.p("no-such-file.csv")],
        "cannot read",
    );
    add(
        &mut cases,
        &["discrepancy", "-m", "bogus", &d.p("good.csv")],
        "unknown discrepancy method",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "star",
            "--projections",
            "0",
            &d.p("good.csv"),
        ],
        "projection",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "star",
            "--projections",
            "1000000000",
            &d.p("good.csv"),
        ],
        "projection",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "star",
            "--tolerance",
            "-1",
            &d.p("good.csv"),
        ],
        "negative",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "star",
            "--tolerance",
            "nan",
            &d.p("good.csv"),
        ],
        "tolerance",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "l2-star",
            "--projections",
            "20",
            &d.p("wide.csv"),
        ],
        "more than",
    );
    add(
        &mut cases,
        &[
            "discrepancy",
            "-m",
            "star",
            "--exact-work",
            "nan",
            &d.p("good.csv"),
        ],
        "",
    );

    // ir render
    let exr = o("x.exr");
    let r = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = vec!["render".into(), "-o".into(), exr.clone()];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let mut render_cases: Vec<(Vec<String>, &str)> = vec![
        (r(&["--width", "0"]), "empty"),
        (r(&["--width", "-4"]), "negative"),
        (r(&["--width", "100000", "--height", "100000"]), "too large"),
        (r(&["--width", "32768", "--height", "8192"]), "memory"),
        (r(&["--width", "8192", "--height", "8192"]), "memory"),
        (
            r(&["--vpls", "4294967295", "--width", "1", "--height", "1"]),
            "memory",
        ),
        (r(&["--vpls", "0"]), "at least 1"),
        (r(&["--vpls", "-1"]), "negative"),
        (r(&["--sequence", "sobolev"]), "unknown sequence"),
        (r(&["--passes", "0"]), "passes"),
        (r(&["--aa", "bogus"]), "anti-aliasing"),
        (r(&["--clamp", "abc"]), "clamp"),
        (r(&["--clamp", "0"]), "clamp"),
        (r(&["--absorption", "2"]), "absorption"),
        (r(&["--absorption", "nan"]), "absorption"),
        (r(&["--exposure", "nan"]), "exposure"),
        (r(&["--exposure", "0"]), "exposure"),
        (r(&["--threads", "0"]), "threads"),
        (r(&["--threads", "100000"]), "threads"),
        (
            r(&["--scene", &d.p("no-such-scene.toml")]),
            "cannot load scene",
        ),
        (r(&["--scene", &d.p("a-directory")]), "cannot load scene"),
        (r(&["--scene", &d.p("empty.csv")]), ".toml"),
        (r(&["--scene", &d.p("empty.obj")]), "cannot load scene"),
        (r(&["--scene", &d.p("nolight.obj")]), "no material"),
        (
            r(&["--scene", &d.p("shortkd.obj")]),
            "line 2: Kd needs three numbers, got 1",
        ),
        (r(&["--scene", &d.p("garbage.toml")]), "cannot load scene"),
        (r(&["--scene", &d.p("noobj.toml")]), "cannot load scene"),
        (r(&["--scene", &d.p("garbage.json")]), "cannot load scene"),
        (r(&["--vpl-range", "9..3"]), "backwards"),
        (
            r(&[
                "--compare",
                &d.p("no-such-ref.exr"),
                "--width",
                "2",
                "--height",
                "2",
            ]),
            "reference",
        ),
        (
            r(&[
                "--compare",
                &d.p("garbage.irpart"),
                "--width",
                "2",
                "--height",
                "2",
            ]),
            "reference",
        ),
    ];
    render_cases.extend(
        [
            (vec!["render", "-o", &missing_dir], "does not exist"),
            (
                vec!["render", "-o", &d.p("a-directory")],
                "must end in .exr or .png",
            ),
            (
                vec!["render", "-o", &d.p("out/x.txt")],
                "must end in .exr or .png",
            ),
            (
                vec!["render", "--vpl-range", "9..3", "-o", &o("p.irpart")],
                "backwards",
            ),
            (
                vec!["render", "--vpl-range", "a..b", "-o", &o("p.irpart")],
                "bad start",
            ),
            (
                vec![
                    "render",
                    "--vpl-range",
                    "0..99999999",
                    "-o",
                    &o("p.irpart"),
                    "--vpls",
                    "4",
                ],
                "not inside",
            ),
        ]
        .into_iter()
        .map(|(v, n)| (v.into_iter().map(String::from).collect(), n)),
    );
    for (mut v, n) in render_cases {
        // Keep the ones that would otherwise render small, so a missed check fails fast.
        if !v.iter().any(|a| a == "--width") {
            v.extend(tiny.iter().map(|s| s.to_string()));
        }
        cases.push((v, n));
    }

    // ir reference
    add(&mut cases, &["reference", "--spp", "0", "-o", &exr], "spp");
    add(
        &mut cases,
        &["reference", "--spp", "-1", "-o", &exr],
        "negative",
    );
    add(
        &mut cases,
        &["reference", "--width", "0", "-o", &exr],
        "empty",
    );
    add(
        &mut cases,
        &[
            "reference",
            "--width",
            "100000",
            "--height",
            "100000",
            "-o",
            &exr,
        ],
        "too large",
    );
    add(
        &mut cases,
        &[
            "reference",
            "--width",
            "32768",
            "--height",
            "32768",
            "-o",
            &exr,
        ],
        "too large",
    );
    add(
        &mut cases,
        &[
            "reference",
            "--width",
            "32768",
            "--height",
            "8192",
            "-o",
            &exr,
        ],
        "memory",
    );
    add(
        &mut cases,
        &["reference", "--threads", "0", "-o", &exr],
        "threads",
    );
    add(
        &mut cases,
        &["reference", "--exposure", "-inf", "-o", &exr],
        "",
    );
    add(
        &mut cases,
        &[
            "reference",
            "--scene",
            &d.p("no-such-scene.obj"),
            "-o",
            &exr,
        ],
        "cannot load scene",
    );
    add(
        &mut cases,
        &["reference", "-o", &d.p("a-directory")],
        "must end in",
    );
    add(
        &mut cases,
        &["reference", "-o", &missing_dir],
        "does not exist",
    );

    // ir merge
    add(&mut cases, &["merge", "-o", &exr], "required");
    add(
        &mut cases,
        &["merge", &d.p("no-such.irpart"), "-o", &exr],
        "cannot open",
    );
    add(
        &mut cases,
        &["merge", &d.p("empty.irpart"), "-o", &exr],
        "partial render",
    );
    add(
        &mut cases,
        &["merge", &d.p("garbage.irpart"), "-o", &exr],
        "partial render",
    );
    add(
        &mut cases,
        &["merge", &d.p("good.csv"), "-o", &exr],
        "partial render",
    );
    add(&mut cases, &["merge", &d.p("a-directory"), "-o", &exr], "");
    add(
        &mut cases,
        &["merge", &d.p("garbage.irpart"), "-o", &d.p("a-directory")],
        "must end in",
    );
    add(
        &mut cases,
        &["merge", &d.p("garbage.irpart"), "-o", &missing_dir],
        "does not exist",
    );
    add(
        &mut cases,
        &[
            "merge",
            &d.p("garbage.irpart"),
            "--exposure",
            "nan",
            "-o",
            &exr,
        ],
        "exposure",
    );

    // ir converge: each fails before any study runs and before its output directory exists
    // (inside out/, which must stay empty).
    let cdir = o("converge");
    let quick = ["converge", "--quick", "--no-plots", "--study", "integrals"];
    let c = |extra: &[&str]| -> Vec<String> {
        quick.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    cases.push((c(&["--reps", "1", "-o", &cdir]), "repetitions"));
    cases.push((c(&["--reps", "-1", "-o", &cdir]), "negative"));
    cases.push((c(&["--log2-max", "1000", "-o", &cdir]), "log2"));
    cases.push((c(&["--log2-max", "0", "-o", &cdir]), "log2"));
    cases.push((c(&["--threads", "0", "-o", &cdir]), "threads"));
    cases.push((c(&["--threads", "100000", "-o", &cdir]), "threads"));
    cases.push((c(&["-o", &d.p("a-file")]), "output directory"));
    cases.push((
        ["converge", "--study", "teapots"]
            .map(String::from)
            .to_vec(),
        "invalid value",
    ));
    cases.push((
        ["converge", "--frobnicate"].map(String::from).to_vec(),
        "unexpected argument",
    ));

    // the top level
    cases.push((vec!["teleport".into()], "unrecognized subcommand"));
    cases.push((vec![], "no command"));

    for (args, needle) in &cases {
        let out = ir(args);
        check(args, needle, &out, &d);
    }
    let failed = FAILED.with(|f| f.borrow().clone());
    assert!(
        failed.is_empty(),
        "{} of {} cases failed: {failed:#?}",
        failed.len(),
        cases.len()
    );
}

#[test]
fn a_command_that_fails_late_leaves_no_partial_output() {
    // The reference image must have the render's size; that is found out only after the scene
    // is loaded, and must still leave the output directory untouched.
    let d = Scratch::new("late");
    let reference = d.p("out/ref.exr");
    let made = ir(&[
        "reference",
        "--width",
        "3",
        "--height",
        "3",
        "--spp",
        "1",
        "-q",
        "-o",
        &reference,
    ]
    .map(String::from));
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let before = d.outputs();
    assert_eq!(before, ["ref.exr", "ref.json", "ref.png", "ref.var.exr"]);
    let args = [
        "render",
        "--width",
        "4",
        "--height",
        "4",
        "--vpls",
        "8",
        "--passes",
        "1",
        "-q",
        "--compare",
        &reference,
        "-o",
        &d.p("out/x.exr"),
    ]
    .map(String::from);
    let out = ir(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.starts_with("ir: error: ") && err.contains("3×3"),
        "{err}"
    );
    assert_eq!(d.outputs(), before, "the failed render left files");
}
