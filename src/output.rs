//! Writing output files safely: a regular file into a temporary file beside it, renamed into
//! place only when complete, so an interrupted or failed command never leaves a partial file;
//! a device or FIFO straight through (a rename would replace the node), `-` to standard
//! output, and symbolic links followed to the file they name.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files being written right now: an interrupt removes them before the process
/// exits, so Ctrl-C leaves neither a partial output nor a hidden temporary file.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Exit status of a command stopped by SIGINT, SIGTERM or SIGHUP (128 + 2, as shells report
/// SIGINT; the handler is not told which of the three arrived).
pub const INTERRUPTED_EXIT: i32 = 130;

/// Installs the handler of SIGINT (Ctrl-C), SIGTERM (`kill`, job schedulers) and SIGHUP (a
/// closed terminal) of the CLI (the `termination` feature of `ctrlc`): it deletes the
/// temporary files being written, prints one line and exits with status 130. Outputs already
/// renamed into place are complete; outputs not yet written do not exist, so an interrupted command never
/// leaves a corrupt file. A `--vpl-range` part that was interrupted is simply rendered again
/// before `ir merge`.
pub fn install_interrupt_handler() {
    // Failing to install (a handler already set by an embedding program) only loses the
    // clean-up, never correctness: outputs are still written by rename.
    let _ = ctrlc::set_handler(|| {
        let files = in_flight().clone();
        for f in files {
            let _ = std::fs::remove_file(f);
        }
        eprintln!("ir: interrupted; no partial output left behind");
        std::process::exit(INTERRUPTED_EXIT);
    });
}

/// The list of temporary files in flight (a panic while it was held leaves it usable).
fn in_flight() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|p| p.into_inner())
}

fn track(tmp: &Path, add: bool) {
    let mut g = in_flight();
    if add {
        g.push(tmp.to_path_buf());
    } else {
        g.retain(|p| p != tmp);
    }
}

/// Test hook, for the interrupt tests only: when this environment variable names a file,
/// every [`write_atomic`] announces its temporary file there (the file's path, written by
/// rename so it is never seen half-written) once that file exists, then sleeps 60 s, so a
/// test can send SIGINT at a known moment instead of guessing one with a timer. Unset, it
/// costs one environment lookup per output file.
pub const TEST_PAUSE_HOOK: &str = "IR_TEST_PAUSE_AFTER_TMP";

fn test_pause_hook(tmp: &Path) {
    if let Some(marker) = std::env::var_os(TEST_PAUSE_HOOK) {
        let marker = PathBuf::from(marker);
        let part = marker.with_extension("part");
        if std::fs::write(&part, tmp.as_os_str().as_encoded_bytes()).is_ok() {
            let _ = std::fs::rename(&part, &marker);
        }
        std::thread::sleep(std::time::Duration::from_secs(60));
    }
}

/// What `-o` names once resolved: where the bytes go and how they get there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Target {
    /// A regular file, existing or not (symbolic links followed to it): written into a
    /// temporary file beside it and renamed, so it is never seen half-written.
    File(PathBuf),
    /// A character device (`/dev/null`) or a FIFO: written straight through, since renaming
    /// a temporary file over it would replace the node itself with a regular file.
    Stream(PathBuf),
    /// `-`: standard output.
    Stdout,
}

/// Most symbolic links followed in a chain (the `MAXSYMLINKS` of Linux).
const MAX_SYMLINKS: usize = 40;

/// The path `path` ends at after following its symbolic links (the last one may dangle: then
/// the file it names is created, and the link keeps pointing at it).
fn resolve_links(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_SYMLINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .with_context(|| format!("cannot read the link '{}'", p.display()))?;
                p = if link.is_absolute() {
                    link
                } else {
                    parent_dir(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    bail!(
        "output path '{}': more than {MAX_SYMLINKS} symbolic links",
        path.display()
    )
}

/// The kind of a file that is neither regular nor a directory, if it is one ir may write
/// straight through (`Ok`), or the name of one it refuses (`Err`).
#[cfg(unix)]
fn special_kind(ft: std::fs::FileType) -> std::result::Result<(), &'static str> {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_char_device() || ft.is_fifo() {
        Ok(())
    } else if ft.is_block_device() {
        // Writing a disk node straight through would overwrite the disk.
        Err("a block device")
    } else {
        Err("a socket")
    }
}

#[cfg(not(unix))]
fn special_kind(_: std::fs::FileType) -> std::result::Result<(), &'static str> {
    Ok(())
}

/// Resolves `-o path`: `-` is standard output; symbolic links are followed; a character
/// device or FIFO is a stream; anything else must be a regular file (or not exist yet) in a
/// directory this process can create files in. Checked before any expensive work starts, so
/// a long render does not fail at the very end.
pub(crate) fn target(path: &Path) -> Result<Target> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    let real = resolve_links(path)?;
    match std::fs::metadata(&real) {
        Ok(m) if m.is_dir() => bail!("output path '{}' is a directory", path.display()),
        Ok(m) if m.is_file() => {}
        Ok(m) => {
            return match special_kind(m.file_type()) {
                Ok(()) => Ok(Target::Stream(real)),
                Err(kind) => bail!(
                    "output path '{}' is {kind}: ir writes regular files, character devices (such as /dev/null), FIFOs and '-' (standard output)",
                    path.display()
                ),
            };
        }
        // A missing file, or a path through a missing directory or a file: the directory
        // check below names the problem.
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
            ) => {}
        Err(e) => return Err(e).with_context(|| format!("cannot inspect '{}'", path.display())),
    }
    let dir = parent_dir(&real);
    if !dir.is_dir() {
        bail!(
            "the directory of output path '{}' does not exist",
            path.display()
        );
    }
    check_dir_writable(&dir)
        .with_context(|| format!("cannot write output '{}'", path.display()))?;
    Ok(Target::File(real))
}

/// Checks that `path` can be written (see [`target`]) before any expensive work starts.
pub fn check_writable(path: &Path) -> Result<()> {
    target(path).map(|_| ())
}

/// Checks that files can be created in `dir`, by creating (and removing) an empty one: the
/// permission bits alone do not tell (a read-only mount, ACLs, root), the attempt does.
pub fn check_dir_writable(dir: &Path) -> Result<()> {
    static PROBES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = PROBES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let probe = dir.join(format!(".ir-probe{}-{n}", std::process::id()));
    // Tracked like a temporary output, so a signal in between does not leave it behind.
    track(&probe, true);
    let made = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map(drop);
    if made.is_ok() {
        let _ = std::fs::remove_file(&probe);
    }
    track(&probe, false);
    match made {
        Ok(()) => Ok(()),
        Err(e) => Err(e).with_context(|| {
            format!(
                "the directory '{}' does not accept new files",
                dir.display()
            )
        }),
    }
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes the bytes produced by `write` to `path`: a regular file atomically (a temporary
/// file renamed into place; through symbolic links, which are kept), a character device or
/// FIFO straight through, `-` to standard output (see [`target`]).
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    match target(path)? {
        Target::File(real) => write_file(&real, path, write),
        Target::Stream(real) => {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&real)
                .with_context(|| format!("cannot open '{}'", path.display()))?;
            let mut w = std::io::BufWriter::new(file);
            write(&mut w)?;
            w.flush()
                .with_context(|| format!("cannot write '{}'", path.display()))
        }
        Target::Stdout => write_stdout(write),
    }
}

/// Writes the bytes produced by `write` to standard output; a closed pipe (`| head`) ends the
/// output quietly, as it does for other tools.
pub fn write_stdout<F>(write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    let stdout = std::io::stdout();
    let mut lock = std::io::BufWriter::new(stdout.lock());
    match write(&mut lock).and_then(|()| lock.flush().map_err(Into::into)) {
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(())
        }
        r => r.context("cannot write to standard output"),
    }
}

/// The temporary-file-and-rename write of the regular file `real` (`shown` names it in errors).
fn write_file<F>(real: &Path, shown: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    let dir = parent_dir(real);
    let name = real
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    track(&tmp, true);
    let result = (|| -> Result<()> {
        let file = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create '{}'", tmp.display()))?;
        test_pause_hook(&tmp);
        let mut w = std::io::BufWriter::new(file);
        write(&mut w)?;
        w.flush()
            .with_context(|| format!("cannot write '{}'", shown.display()))?;
        Ok(())
    })();
    let out = match result {
        Ok(()) => std::fs::rename(&tmp, real)
            .with_context(|| format!("cannot move the output into '{}'", shown.display())),
        Err(e) => Err(e),
    };
    if out.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    track(&tmp, false);
    out
}
