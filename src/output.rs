//! Writing output files safely: a regular file into a temporary file beside it, renamed into
//! place only when complete, so an interrupted or failed command never leaves a partial file;
//! a device or FIFO straight through (a rename would replace the node), `-` to standard
//! output, and symbolic links followed to the file they name.
//!
//! A command that writes several files stages them all in an [`OutputSet`] and commits them
//! together: either every new file is in place, or (on an error before or during the commit)
//! none is and the old files are as they were. Temporary files are named
//! `.NAME.PID-N.ir.tmp`; one that a process killed outright (SIGKILL, SIGXFSZ, a power cut)
//! left behind is removed by the next command writing into that directory once its process is
//! gone (see [`clean_stale`]).

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files being written right now: an interrupt removes them before the process
/// exits, so Ctrl-C leaves neither a partial output nor a hidden temporary file.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Held while an [`OutputSet`] renames its files into place; the interrupt handler takes it
/// before it exits, so a signal never stops a commit half-way (a commit is a few renames).
static COMMIT: Mutex<()> = Mutex::new(());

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
        let _commit = COMMIT.lock().unwrap_or_else(|p| p.into_inner());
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

/// Test hook, for the output-set tests only: a staged file whose name is this variable's value
/// fails as a full disk would, after it was written. Unset, it costs one environment lookup
/// per output file.
pub const TEST_FAIL_HOOK: &str = "IR_TEST_FAIL_OUTPUT";

fn test_fail_hook(path: &Path) -> Result<()> {
    match std::env::var_os(TEST_FAIL_HOOK) {
        Some(name) if path.file_name() == Some(name.as_os_str()) => {
            bail!("{TEST_FAIL_HOOK} fails this file")
        }
        _ => Ok(()),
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
    clean_stale(&dir);
    Ok(Target::File(real))
}

/// Checks that `path` can be written (see [`target`]) before any expensive work starts.
pub fn check_writable(path: &Path) -> Result<()> {
    target(path).map(|_| ())
}

/// What tells two outputs apart: the file a target writes, its directory canonicalised (so
/// `o.exr`, `./o.exr` and a link to it are one file), and its device and inode where it exists
/// (so two hard links to one file are too). Standard output has none: it is a stream, not a
/// file to overwrite.
#[derive(PartialEq)]
struct FileId {
    path: PathBuf,
    inode: Option<(u64, u64)>,
}

impl FileId {
    fn of(t: &Target) -> Option<Self> {
        let (Target::File(real) | Target::Stream(real)) = t else {
            return None;
        };
        let dir = parent_dir(real);
        let path = match (std::fs::canonicalize(&dir), real.file_name()) {
            (Ok(d), Some(name)) => d.join(name),
            _ => real.clone(),
        };
        #[cfg(unix)]
        let inode = {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(real).ok().map(|m| (m.dev(), m.ino()))
        };
        #[cfg(not(unix))]
        let inode = None;
        Some(Self { path, inode })
    }

    fn same(&self, other: &Self) -> bool {
        self.path == other.path || (self.inode.is_some() && self.inode == other.inode)
    }
}

/// Checks every output of one command before its work starts: each can be written (see
/// [`target`]), no two name the same file, which would leave only the one written last, and
/// none is one of the existing files the command reads, `inputs`, which writing it would
/// destroy. Each path comes with what it is, as the message names it (`--vpls-out`, `the EXR
/// of -o`).
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<()> {
    for &(what, path) in inputs {
        let Ok(t) = target(path) else { continue };
        let Some(id) = FileId::of(&t).filter(|id| id.inode.is_some()) else {
            continue;
        };
        for &(out, out_path) in outputs {
            if FileId::of(&target(out_path)?).is_some_and(|o| o.same(&id)) {
                bail!(
                    "{out} '{}' is the same file as {what} '{}', which the command reads: give \
                     the output another name",
                    out_path.display(),
                    path.display()
                );
            }
        }
    }
    let mut seen: Vec<(&str, &Path, FileId)> = Vec::new();
    for &(what, path) in outputs {
        let Some(id) = FileId::of(&target(path)?) else {
            continue;
        };
        if let Some((other, other_path, _)) = seen.iter().find(|s| s.2.same(&id)) {
            bail!(
                "{what} '{}' is the same file as {other} '{}': give each output its own name",
                path.display(),
                other_path.display()
            );
        }
        seen.push((what, path, id));
    }
    Ok(())
}

/// Checks that files can be created in `dir`, by creating (and removing) an empty one: the
/// permission bits alone do not tell (a read-only mount, ACLs, root), the attempt does.
pub fn check_dir_writable(dir: &Path) -> Result<()> {
    static PROBES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = PROBES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let probe = dir.join(format!(".ir-probe.{}-{n}{TMP_SUFFIX}", std::process::id()));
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

/// The directory holding `path`: its parent, or `.` for a bare name (whose parent is the
/// empty path, which no system call accepts).
pub(crate) fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes the bytes produced by `write` to `path`: a regular file atomically (a temporary
/// file renamed into place; through symbolic links, which are kept), a character device or
/// FIFO straight through, `-` to standard output (see [`target`]). A one-file [`OutputSet`].
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    let mut set = OutputSet::new();
    set.add(path, write)?;
    set.commit()
}

/// Whether standard output was closed at the start (see [`note_stdout_at_start`]).
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether descriptor 1 is closed now.
fn stdout_closed_now() -> bool {
    #[cfg(unix)]
    {
        // SAFETY: F_GETFD only queries the descriptor table; no memory is passed.
        let rc = unsafe { libc::fcntl(libc::STDOUT_FILENO, libc::F_GETFD) };
        rc == -1 && std::io::Error::last_os_error().raw_os_error() == Some(libc::EBADF)
    }
    #[cfg(not(unix))]
    false
}

/// Records whether standard output is closed; the binary calls it before the Rust runtime's
/// start-up, which reopens a closed standard descriptor on `/dev/null`.
pub fn note_stdout_at_start() {
    if stdout_closed_now() {
        STDOUT_CLOSED.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Fails with one clear line when the process's standard output is closed (`ir … >&-`):
/// the bytes would go nowhere (the runtime's `/dev/null`, or a handle that drops them and
/// reports success), so a command would exit 0 having printed nothing.
pub fn check_stdout() -> Result<()> {
    if STDOUT_CLOSED.load(std::sync::atomic::Ordering::Relaxed) || stdout_closed_now() {
        bail!("standard output is closed: redirect it, or write to a file with -o");
    }
    Ok(())
}

/// Writes the bytes produced by `write` to standard output; a closed pipe (`| head`) ends the
/// output quietly, as it does for other tools; a closed descriptor is an error.
pub fn write_stdout<F>(write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    check_stdout()?;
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

/// [`write_stdout`] of a text.
pub fn print_stdout(text: &str) -> Result<()> {
    write_stdout(|w| Ok(w.write_all(text.as_bytes())?))
}

/// Ending of every temporary file name (see [`clean_stale`]).
const TMP_SUFFIX: &str = ".ir.tmp";

/// A temporary file left this long (seconds since its last write) by a process that no
/// longer exists is stale. The age guards a directory shared between machines, where a
/// process id names a process of another host: a live writer touches its file constantly.
const STALE_AGE_S: u64 = 600;

/// A fresh temporary name beside `real`: `.NAME.PID-N.ir.tmp`.
fn temp_name(real: &Path) -> PathBuf {
    static NAMES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NAMES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = real
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    parent_dir(real).join(format!(".{name}.{}-{n}{TMP_SUFFIX}", std::process::id()))
}

/// The process id a temporary name of ours carries (`.NAME.PID-N.ir.tmp`), if it is one.
fn temp_pid(file_name: &str) -> Option<u32> {
    let stem = file_name.strip_prefix('.')?.strip_suffix(TMP_SUFFIX)?;
    let (_, tail) = stem.rsplit_once('.')?;
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
}

/// Whether the process `pid` is gone (`kill(pid, 0)` answers ESRCH); a process of another
/// user (EPERM) is alive.
#[cfg(unix)]
fn process_gone(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 checks that the process exists and sends nothing.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == -1 && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
}

#[cfg(not(unix))]
fn process_gone(_: u32) -> bool {
    false
}

/// Removes from `dir` the temporary files of ours (named by [`temp_name`] or the directory
/// probe) whose process is gone and which have not been written for [`STALE_AGE_S`]: what a
/// process killed outright left behind. Only our own name pattern is touched; once per
/// directory per process. Errors are ignored (a file another process removed first, a
/// directory that cannot be listed): cleaning is a courtesy, never a reason to fail.
pub(crate) fn clean_stale(dir: &Path) {
    static CLEANED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    {
        let mut done = CLEANED.lock().unwrap_or_else(|p| p.into_inner());
        let key = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        if done.contains(&key) {
            return;
        }
        done.push(key);
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_pid) else {
            continue;
        };
        let old = entry
            .metadata()
            .ok()
            .filter(|m| m.is_file())
            .and_then(|m| m.modified().ok())
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age.as_secs() >= STALE_AGE_S);
        if pid != me && old && process_gone(pid) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// One staged output of an [`OutputSet`].
struct Staged {
    /// The path as the command line named it (for messages).
    shown: PathBuf,
    /// The real file it replaces.
    real: PathBuf,
    /// The complete new contents, waiting to be renamed over `real`.
    tmp: PathBuf,
}

/// The output files of one command, written together or not at all.
///
/// [`add`](OutputSet::add) writes each file completely into a temporary file beside its
/// destination; [`commit`](OutputSet::commit) then renames them all into place. If anything
/// fails before the commit (a later file's encoding, a full disk) or the set is dropped
/// uncommitted, the temporaries are removed and every old file stays as it was; if a rename
/// fails during the commit, the files already renamed are put back from hard-link backups.
/// Devices, FIFOs and standard output cannot be staged or taken back: they are written
/// straight through by `add`, so put them last.
///
/// ```ignore
/// let mut set = OutputSet::new();
/// set.add(&exr, |w| Ok(write_exr(&image, w)?))?;
/// set.add(&png, |w| Ok(write_png(&image, exposure, w)?))?;
/// set.add(&json, |w| Ok(serde_json::to_writer_pretty(w, &record)?))?;
/// set.commit()?; // all three new, or (on an error) all three as before
/// ```
#[derive(Default)]
pub struct OutputSet {
    staged: Vec<Staged>,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes the bytes produced by `write` for `path` (see [`target`]): a regular file into
    /// a staged temporary file, a device, FIFO or `-` straight through. Errors name the file.
    pub fn add<F>(&mut self, path: &Path, write: F) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> Result<()>,
    {
        match target(path)? {
            Target::File(real) => {
                if self.staged.iter().any(|s| s.real == real) {
                    bail!("'{}' is named twice among the outputs", path.display());
                }
                let tmp = temp_name(&real);
                track(&tmp, true);
                // Pushed before the write, so that a failure removes the partial temporary.
                self.staged.push(Staged {
                    shown: path.to_path_buf(),
                    real,
                    tmp: tmp.clone(),
                });
                let file = std::fs::File::create(&tmp)
                    .with_context(|| format!("cannot create '{}'", tmp.display()))?;
                test_pause_hook(&tmp);
                let mut w = std::io::BufWriter::new(file);
                write(&mut w)
                    .and_then(|()| w.flush().map_err(Into::into))
                    .and_then(|()| test_fail_hook(path))
                    .with_context(|| format!("cannot write '{}'", path.display()))
            }
            Target::Stream(real) => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&real)
                    .with_context(|| format!("cannot open '{}'", path.display()))?;
                let mut w = std::io::BufWriter::new(file);
                write(&mut w)
                    .and_then(|()| w.flush().map_err(Into::into))
                    .with_context(|| format!("cannot write '{}'", path.display()))
            }
            Target::Stdout => write_stdout(write),
        }
    }

    /// Renames every staged file into place, all or none (see [`OutputSet`]).
    pub fn commit(mut self) -> Result<()> {
        let _commit = COMMIT.lock().unwrap_or_else(|p| p.into_inner());
        let staged = std::mem::take(&mut self.staged);
        // Backups of the files being replaced, as hard links (the old file stays in place
        // until the rename replaces it atomically). A file system without hard links still
        // gets the atomic renames, only without the way back for that file.
        let backups: Vec<Backup> = staged
            .iter()
            .map(|s| {
                if std::fs::symlink_metadata(&s.real).is_err() {
                    return Backup::NoOldFile;
                }
                let b = temp_name(&s.real);
                match std::fs::hard_link(&s.real, &b) {
                    Ok(()) => Backup::Link(b),
                    Err(_) => Backup::Unavailable,
                }
            })
            .collect();
        let mut result = Ok(());
        let mut renamed = 0;
        for s in &staged {
            if let Err(e) = std::fs::rename(&s.tmp, &s.real) {
                result = Err(e).with_context(|| {
                    format!("cannot move the output into '{}'", s.shown.display())
                });
                break;
            }
            track(&s.tmp, false);
            renamed += 1;
        }
        if result.is_err() {
            // Back to the old set: the renamed files replaced by their backups (or removed
            // where there was no old file), the rest of the temporaries removed.
            for (s, b) in staged.iter().zip(&backups).take(renamed) {
                let _ = match b {
                    Backup::Link(b) => std::fs::rename(b, &s.real),
                    Backup::NoOldFile => std::fs::remove_file(&s.real),
                    Backup::Unavailable => Ok(()),
                };
            }
            for s in &staged[renamed..] {
                let _ = std::fs::remove_file(&s.tmp);
                track(&s.tmp, false);
            }
        }
        for b in &backups {
            if let Backup::Link(b) = b {
                let _ = std::fs::remove_file(b);
            }
        }
        result
    }
}

/// How a commit can take back the rename of one file.
enum Backup {
    /// A hard link to the old file.
    Link(PathBuf),
    /// There was no old file: the new one is removed.
    NoOldFile,
    /// The old file could not be linked: the new one stays.
    Unavailable,
}

impl Drop for OutputSet {
    /// An uncommitted set (an error on the way, a panic) removes its temporaries.
    fn drop(&mut self) {
        for s in self.staged.drain(..) {
            let _ = std::fs::remove_file(&s.tmp);
            track(&s.tmp, false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_carry_the_pid_and_only_ours_are_recognised() {
        let t = temp_name(Path::new("dir/x.csv"));
        let name = t.file_name().unwrap().to_str().unwrap();
        assert_eq!(temp_pid(name), Some(std::process::id()));
        assert_eq!(temp_pid(".x.csv.123-0.ir.tmp"), Some(123));
        assert_eq!(temp_pid(".ir-probe.77-3.ir.tmp"), Some(77));
        for other in [
            ".x.csv.tmp123",
            "x.csv.123-0.ir.tmp",
            ".x.123.ir.tmp",
            ".x.a-0.ir.tmp",
        ] {
            assert_eq!(temp_pid(other), None, "{other}");
        }
    }
}
