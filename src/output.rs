//! Writing output files safely: into a temporary file beside the target, renamed into place
//! only when complete, so an interrupted or failed command never leaves a partial file.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files being written right now: an interrupt removes them before the process
/// exits, so Ctrl-C leaves neither a partial output nor a hidden temporary file.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Exit status of a command stopped by SIGINT (128 + 2, as shells report it).
pub const INTERRUPTED_EXIT: i32 = 130;

/// Installs the Ctrl-C (SIGINT) handler of the CLI: it deletes the temporary files
/// being written, prints one line and exits with status 130. Outputs already renamed into
/// place are complete; outputs not yet written do not exist, so an interrupted command never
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

/// Checks that `path` can be written (its directory exists, it is not a directory) before
/// any expensive work starts, so a long render does not fail at the very end.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("output path '{}' is a directory", path.display());
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        bail!(
            "the directory of output path '{}' does not exist",
            path.display()
        );
    }
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes the bytes produced by `write` to `path` atomically (temporary file + rename).
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    check_writable(path)?;
    let dir = parent_dir(path);
    let name = path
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
            .with_context(|| format!("cannot write '{}'", path.display()))?;
        Ok(())
    })();
    let out = match result {
        Ok(()) => std::fs::rename(&tmp, path)
            .with_context(|| format!("cannot move the output into '{}'", path.display())),
        Err(e) => Err(e),
    };
    if out.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    track(&tmp, false);
    out
}
