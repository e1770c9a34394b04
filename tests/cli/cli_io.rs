//! What `ir` reads and writes beyond plain files: devices, FIFOs, symbolic links, standard
//! output, endless inputs, outputs too large for the disk, unwritable directories and
//! termination signals. Nothing may be destroyed (a device replaced by a file, a link by a
//! copy) or exhausted (memory by an endless read, the disk by a runaway count).

use crate::common::{ir, s, scratch};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails unless `o` is one `ir: error:` line containing `needle`, with a non-zero exit.
fn refused(o: &Output, needle: &str) {
    let e = err(o);
    assert!(!o.status.success(), "succeeded: {e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with("ir: error: "), "{e}");
    assert!(e.contains(needle), "'{needle}' not in: {e}");
}

fn ir_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("run ir")
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(ok.success());
}

const POINTS: [&str; 5] = ["points", "-s", "halton", "-n", "16"];

fn points_stdout() -> Vec<u8> {
    let o = ir(&POINTS);
    assert!(o.status.success(), "{}", err(&o));
    o.stdout
}

#[test]
fn dev_null_stays_a_device() {
    let dev = Path::new("/dev/null");
    for extra in [
        &["-o", "/dev/null"][..],
        &["--format", "npy", "-o", "/dev/null"],
    ] {
        let o = ir(&[&POINTS[..], extra].concat());
        assert!(o.status.success(), "{}", err(&o));
        assert!(std::fs::metadata(dev).unwrap().file_type().is_char_device());
    }
    let o = ir(&["lattice", "cbc", "-d", "3", "-n", "31", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::metadata(dev).unwrap().file_type().is_char_device());
    // A device that refuses the bytes: one error line, and still a device.
    let full = Path::new("/dev/full");
    if full.exists() {
        refused(
            &ir(&[&POINTS[..], &["-o", "/dev/full"]].concat()),
            "cannot write '/dev/full'",
        );
        assert!(
            std::fs::metadata(full)
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
}

#[test]
fn a_fifo_is_written_straight_through() {
    let dir = scratch("io-fifo");
    let fifo = dir.join("points.fifo");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let o = ir(&[&POINTS[..], &["-o", s(&fifo)]].concat());
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(reader.join().unwrap(), points_stdout());
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(entries(&dir), ["points.fifo"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_symlink_is_kept_and_its_target_written() {
    let dir = scratch("io-link");
    let target = dir.join("target.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let o = ir(&[&POINTS[..], &["-o", s(&link)]].concat());
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert_eq!(std::fs::read(&target).unwrap(), points_stdout());
    // A dangling link: the file it names is created.
    let dangling = dir.join("dangling.csv");
    std::os::unix::fs::symlink(dir.join("new.csv"), &dangling).unwrap();
    let o = ir(&[&POINTS[..], &["-o", s(&dangling)]].concat());
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::symlink_metadata(&dangling).unwrap().is_symlink());
    assert_eq!(std::fs::read(dir.join("new.csv")).unwrap(), points_stdout());
    assert_eq!(
        entries(&dir),
        ["dangling.csv", "link.csv", "new.csv", "target.csv"]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn dash_is_standard_output() {
    let o = ir(&[&POINTS[..], &["-o", "-"]].concat());
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(o.stdout, points_stdout());
    let o = ir(&["lattice", "cbc", "-d", "3", "-n", "31", "-o", "-"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("max_points = 31"));
    // The render writes three files from one name: no standard output.
    refused(&ir(&["render", "-o", "-"]), "must end in .exr or .png");
}

#[test]
fn a_socket_is_refused() {
    let dir = scratch("io-socket");
    let sock = dir.join("out.sock");
    let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
    refused(
        &ir(&[&POINTS[..], &["-o", s(&sock)]].concat()),
        "is a socket",
    );
    std::fs::remove_dir_all(&dir).ok();
}

const TINY: [&str; 7] = ["--width", "8", "--height", "8", "--vpls", "16", "--quiet"];

#[test]
fn scenes_that_are_not_regular_files_are_refused_unread() {
    let dir = scratch("io-scene");
    let out = dir.join("out").join("x.exr");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let fifo = dir.join("scene.toml");
    mkfifo(&fifo);
    std::fs::write(
        dir.join("zero.obj"),
        "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    for scene in [
        "/dev/zero".to_string(),
        "/dev/urandom".to_string(),
        s(&fifo).to_string(),
        s(&dir.join("zero.obj")).to_string(),
    ] {
        let o = ir(&[&["render", "--scene", &scene, "-o", s(&out)][..], &TINY].concat());
        refused(&o, "not a regular file");
    }
    assert!(entries(out.parent().unwrap()).is_empty());
    // A regular scene file over the input limit is refused by its size.
    std::fs::write(dir.join("big.toml"), "mesh = \"m.obj\"\n".repeat(100)).unwrap();
    let o = ir_env(
        &[
            &["render", "--scene", s(&dir.join("big.toml")), "-o", s(&out)][..],
            &TINY,
        ]
        .concat(),
        &[("IR_INPUT_LIMIT", "1000")],
    );
    refused(&o, "larger than the limit of 1000 bytes");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn point_file_reads_are_capped() {
    let limit = [("IR_INPUT_LIMIT", "100000")];
    // Standard input that never ends.
    let o = Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(["discrepancy", "-m", "star"])
        .envs(limit)
        .stdin(std::fs::File::open("/dev/zero").unwrap())
        .output()
        .unwrap();
    refused(&o, "standard input: larger than the limit of 100000 bytes");
    // A device named as the file.
    let o = ir_env(&["discrepancy", "-m", "star", "/dev/zero"], &limit);
    refused(&o, "larger than the limit of 100000 bytes");
    // A regular file over the limit (sparse: nothing is written to the disk), by its size.
    let dir = scratch("io-cap");
    let big = dir.join("big.npy");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(1 << 40)
        .unwrap();
    let o = ir(&["discrepancy", "-m", "star", s(&big)]);
    refused(&o, "larger than the limit");
    let o = ir_env(
        &["discrepancy", "-m", "star", "-"],
        &[("IR_INPUT_LIMIT", "x")],
    );
    refused(&o, "IR_INPUT_LIMIT='x' is not a number of bytes");
    std::fs::remove_dir_all(&dir).ok();
}

/// One point in 100,000 dimensions, under a 4 GiB address-space limit: the bracketing's
/// frontier stays within its byte budget (an unbounded one asks for hundreds of gigabytes).
#[test]
fn star_in_very_high_dimension_has_bounded_memory() {
    let dir = scratch("io-star");
    let file = dir.join("one.csv");
    std::fs::write(&file, vec!["0.5"; 100_000].join(",") + "\n").unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg(r#"ulimit -v 4194304 && exec "$0" discrepancy -m star "$1""#)
        .arg(env!("CARGO_BIN_EXE_ir"))
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let t = text.trim().trim_matches(|c| c == '[' || c == ']');
    let (lo, hi) = t.split_once(", ").expect("a bracketing interval");
    let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
    assert!(lo <= 1.0 && 1.0 <= hi, "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn outputs_larger_than_the_disk_or_the_limit_are_refused_up_front() {
    let dir = scratch("io-size");
    let npy = dir.join("p.npy");
    let o = ir(&[
        "points",
        "-s",
        "halton",
        "-n",
        "18446744073709551615",
        "-o",
        s(&npy),
    ]);
    refused(&o, "more than the free space");
    assert!(entries(&dir).is_empty());
    let limit = [("IR_OUTPUT_LIMIT", "1000")];
    let o = ir_env(
        &["points", "-s", "sobol", "-n", "100", "-o", s(&npy)],
        &limit,
    );
    refused(&o, "more than the limit IR_OUTPUT_LIMIT (1000 bytes)");
    assert!(entries(&dir).is_empty());
    let o = ir_env(
        &["points", "-s", "sobol", "-n", "50", "-o", s(&npy)],
        &limit,
    );
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::metadata(&npy).unwrap().len(), 128 + 50 * 2 * 8);
    // Streams are bounded by their reader, not by a disk: not refused.
    let o = ir_env(
        &["points", "-s", "sobol", "-n", "100", "-o", "/dev/null"],
        &limit,
    );
    assert!(o.status.success(), "{}", err(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A directory `ir` cannot create files in: a read-only one where permissions bind (not for
/// root), and `/proc`, which takes no new files from anyone.
fn unwritable_dirs(dir: &Path) -> Vec<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let ro = dir.join("read-only");
    std::fs::create_dir_all(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let mut v = vec![PathBuf::from("/proc")];
    if std::fs::write(ro.join("probe"), "").is_err() {
        v.push(ro);
    }
    v
}

#[test]
fn unwritable_output_directories_are_refused_before_the_work() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("io-readonly");
    for ro in unwritable_dirs(&dir) {
        let csv = ro.join("p.csv");
        refused(
            &ir(&[&POINTS[..], &["-o", s(&csv)]].concat()),
            "does not accept new files",
        );
        // A render that would take minutes fails at once.
        let t = std::time::Instant::now();
        let png = ro.join("x.png");
        let o = ir(&[
            "render",
            "--width",
            "4096",
            "--height",
            "4096",
            "--vpls",
            "100000",
            "-o",
            s(&png),
        ]);
        refused(&o, "does not accept new files");
        assert!(t.elapsed() < std::time::Duration::from_secs(30));
        let exr = ro.join("r.exr");
        refused(
            &ir(&["reference", "--width", "8", "--height", "8", "-o", s(&exr)]),
            "does not accept new files",
        );
        let o = ir(&["lattice", "cbc", "-d", "3", "-n", "31", "-o", s(&csv)]);
        refused(&o, "does not accept new files");
        let o = ir(&["converge", "--quick", "--out", s(&ro)]);
        refused(&o, "does not accept new files");
    }
    let ro = dir.join("read-only");
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

/// The extra outputs of a render (`--cut-map` and the values EXR beside it, `--vpls-out`) are
/// checked with `-o`'s, before the work: a render that would take minutes fails at once.
#[test]
fn unwritable_extra_outputs_of_a_render_are_refused_before_the_work() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("io-extra-outputs");
    let big = [
        "render",
        "--width",
        "4096",
        "--height",
        "4096",
        "--vpls",
        "100000",
        "--gather",
        "lightcuts",
    ];
    let o = dir.join("ok.exr");
    let mut bad: Vec<(Vec<String>, &str)> = Vec::new();
    for ro in unwritable_dirs(&dir) {
        let map = ro.join("m.png").display().to_string();
        let vpls = ro.join("v.csv").display().to_string();
        bad.push((vec!["--cut-map".into(), map], "does not accept new files"));
        bad.push((vec!["--vpls-out".into(), vpls], "does not accept new files"));
    }
    let missing = dir.join("missing/m.png").display().to_string();
    bad.push((vec!["--cut-map".into(), missing], "does not exist"));
    // The map's values EXR, `m.exr`, is where a directory stands.
    std::fs::create_dir_all(dir.join("m.exr")).unwrap();
    let beside = dir.join("m.png").display().to_string();
    bad.push((vec!["--cut-map".into(), beside], "is a directory"));
    for (extra, needle) in &bad {
        let t = std::time::Instant::now();
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        refused(
            &ir(&[&big[..], &extra, &["-q", "-o", s(&o)]].concat()),
            needle,
        );
        assert!(
            t.elapsed() < std::time::Duration::from_secs(30),
            "{extra:?}"
        );
        assert!(!o.exists() && !dir.join("m.png").exists(), "{extra:?}");
    }
    let ro = dir.join("read-only");
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

/// `signal` while `ir points` writes its output (the output code's pause hook holds it with
/// the temporary file open): exit status 130, one line, and neither the output nor the
/// temporary file left behind.
fn stopped_by(signal: &str) {
    let dir = scratch(&format!("io-signal-{signal}"));
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let marker = dir.join("tmp-path");
    let child = Command::new(env!("CARGO_BIN_EXE_ir"))
        .args([&POINTS[..], &["-o", s(&out.join("p.csv"))]].concat())
        .env("IR_TEST_PAUSE_AFTER_TMP", &marker)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start ir");
    let waited = std::time::Instant::now();
    while !marker.exists() {
        assert!(waited.elapsed() < std::time::Duration::from_secs(120));
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let tmp = PathBuf::from(std::fs::read_to_string(&marker).unwrap());
    assert!(tmp.is_file());
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", err(&o));
    assert!(err(&o).contains("interrupted"), "{}", err(&o));
    assert!(!tmp.exists(), "the temporary file survived SIG{signal}");
    assert!(entries(&out).is_empty(), "{:?}", entries(&out));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_removes_the_temporary_file() {
    stopped_by("TERM");
}

#[test]
fn sighup_removes_the_temporary_file() {
    stopped_by("HUP");
}

/// A process id that is no longer running: a child that has exited and been reaped.
fn dead_pid() -> u32 {
    let mut c = Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}

/// Sets the modification time of `path` to an hour ago.
fn age(path: &Path) {
    let f = std::fs::File::options().write(true).open(path).unwrap();
    f.set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(3600))
        .unwrap();
}

#[test]
fn stale_temporary_files_of_dead_processes_are_removed() {
    let dir = scratch("io-stale");
    let dead = dead_pid();
    let me = std::process::id();
    let stale = format!(".p.csv.{dead}-0.ir.tmp");
    let probe = format!(".ir-probe.{dead}-3.ir.tmp");
    // Kept: a live process's file, a dead one's still being written (fresh), a name that is
    // not ours.
    let live = format!(".p.csv.{me}-0.ir.tmp");
    let fresh = format!(".q.csv.{dead}-1.ir.tmp");
    let foreign = format!(".p.csv.tmp{dead}");
    for name in [&stale, &probe, &live, &fresh, &foreign] {
        std::fs::write(dir.join(name), "partial").unwrap();
    }
    for name in [&stale, &probe, &live, &foreign] {
        age(&dir.join(name));
    }
    let o = ir(&[&POINTS[..], &["-o", s(&dir.join("p.csv"))]].concat());
    assert!(o.status.success(), "{}", err(&o));
    let mut expected = vec![foreign, fresh, live, "p.csv".to_string()];
    expected.sort();
    assert_eq!(entries(&dir), expected);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_killed_write_leaves_a_temporary_that_the_next_run_removes() {
    // SIGKILL cannot be caught: the temporary file stays, named with the dead process's id,
    // until a later command writing into that directory finds it stale.
    let dir = scratch("io-sigkill");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let marker = dir.join("tmp-path");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ir"))
        .args([&POINTS[..], &["-o", s(&out.join("p.csv"))]].concat())
        .env("IR_TEST_PAUSE_AFTER_TMP", &marker)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start ir");
    let waited = std::time::Instant::now();
    while !marker.exists() {
        assert!(waited.elapsed() < std::time::Duration::from_secs(120));
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let tmp = PathBuf::from(std::fs::read_to_string(&marker).unwrap());
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(tmp.is_file(), "SIGKILL cannot remove it");
    let name = tmp.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.ends_with(".ir.tmp") && name.contains(&child.id().to_string()),
        "{name}"
    );
    age(&tmp);
    let o = ir(&[&POINTS[..], &["-o", s(&out.join("q.csv"))]].concat());
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(entries(&out), ["q.csv"]);
    std::fs::remove_dir_all(&dir).ok();
}
