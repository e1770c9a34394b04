//! Limits on what a command may ask for, checked before any work starts: worker threads,
//! memory, the range of plain numeric settings, the bytes read from one input and the size of
//! one output file.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// Most worker threads `--threads` accepts (creating tens of thousands of OS threads takes
/// minutes and helps nothing).
pub const MAX_THREADS: usize = 1024;

/// Checks `--threads`.
pub fn check_threads(threads: Option<usize>) -> Result<()> {
    match threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(t) if t > MAX_THREADS => bail!("--threads {t} is more than {MAX_THREADS}"),
        _ => Ok(()),
    }
}

/// Environment variable that caps the memory a command may plan to use (bytes); it replaces
/// the available memory of the machine (for tests, and to keep a job inside a quota). The
/// process's own limits still apply.
pub const MEMORY_LIMIT_VAR: &str = "IR_MEMORY_LIMIT";

/// Refuses a command whose estimated memory `needed` (bytes) exceeds the memory it can have:
/// the smallest of `IR_MEMORY_LIMIT` (else the machine's available memory), the headroom
/// under the process's address-space and data limits (`ulimit -v`, `ulimit -d`) and under
/// the memory limit of its cgroup (v2 `memory.max`, v1 `memory.limit_in_bytes`), where they
/// can be read. An allocation past them would abort the process instead of failing cleanly.
pub fn check_memory(needed: u64, what: &str) -> Result<()> {
    let machine = match byte_var(MEMORY_LIMIT_VAR)? {
        Some(l) => Some((l, format!("the limit {MEMORY_LIMIT_VAR}"))),
        None => radiosity::pipeline::memory::machine_available(),
    };
    let limits = machine
        .into_iter()
        .chain(radiosity::limits::process_headroom());
    Ok(radiosity::pipeline::memory::check_limits(
        needed, what, limits,
    )?)
}

/// clap value parser: a number > 0 that an `f32` holds (a larger one, `1e300`, would read
/// as infinity).
pub fn positive_f32(s: &str) -> Result<f32, String> {
    let x: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!(
            "{s} is out of range: it must be greater than 0 and at most {:e} (the largest f32)",
            f32::MAX
        ))
    }
}

/// A number for an `f32` flag: a finite one beyond the largest `f32` is refused with the
/// range, instead of being rounded to infinity and then called infinite (or its inverse
/// rounded to zero) by a check that never saw the number given. Infinities and NaN written
/// as such pass, for the flag's own check to name.
pub fn f32_in_range(s: &str) -> Result<f32, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if x.is_finite() && x.abs() > f64::from(f32::MAX) {
        return Err(format!(
            "{s} is out of range: it must lie within ±{:e} (the largest f32)",
            f32::MAX
        ));
    }
    Ok(x as f32)
}

/// Environment variable that caps the bytes a command reads from one input (a point file,
/// standard input, a scene, OBJ or MTL file, a generating vector); default
/// [`MAX_INPUT_BYTES`].
pub const INPUT_LIMIT_VAR: &str = "IR_INPUT_LIMIT";

/// Default cap on one input (1 GiB): a point file of 134 million coordinates in `.npy`, far
/// beyond what the `O(N²)` discrepancies finish on. Reading stops there with an error, so
/// `/dev/zero` or an endless pipe cannot take all memory.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The input cap in force: `IR_INPUT_LIMIT` if set, else [`MAX_INPUT_BYTES`].
pub fn input_limit() -> Result<u64> {
    byte_var(INPUT_LIMIT_VAR).map(|v| v.unwrap_or(MAX_INPUT_BYTES))
}

/// A byte count from the environment variable `var`, if set.
fn byte_var(var: &str) -> Result<Option<u64>> {
    match std::env::var(var) {
        Ok(v) => v
            .trim()
            .parse::<u64>()
            .map(Some)
            .map_err(|_| anyhow::anyhow!("{var}='{v}' is not a number of bytes")),
        Err(_) => Ok(None),
    }
}

/// Reads the input file `path` (a regular file, device or FIFO) or, for `None`, standard
/// input, capped at [`input_limit`]: a regular file larger than the cap is refused by its size
/// before it is read, a stream when it passes the cap.
pub fn read_input(path: Option<&Path>) -> Result<Vec<u8>> {
    read_input_capped(path, u64::MAX)
}

/// [`read_input`] with a cap of its own for a kind of input that is always small (a
/// generating vector): the smaller of `cap` and [`input_limit`], so that `/dev/zero` or an
/// endless pipe is refused after `cap` bytes instead of a gibibyte.
pub fn read_input_capped(path: Option<&Path>, cap: u64) -> Result<Vec<u8>> {
    let limit = input_limit()?.min(cap);
    let capped = |e: std::io::Error, what: &str| {
        anyhow::anyhow!("cannot read {what}: {e} (set {INPUT_LIMIT_VAR} to raise it)")
    };
    let Some(path) = path else {
        return radiosity::bounded_read::read_capped(std::io::stdin().lock(), limit)
            .map_err(|e| capped(e, "standard input"));
    };
    let what = format!("'{}'", path.display());
    let meta = std::fs::metadata(path).with_context(|| format!("cannot read {what}"))?;
    if meta.is_dir() {
        bail!("cannot read {what}: it is a directory");
    }
    if meta.is_file() && meta.len() > limit {
        bail!(
            "cannot read {what}: {} bytes, larger than the limit of {limit} bytes (set {INPUT_LIMIT_VAR} to raise it)",
            meta.len()
        );
    }
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {what}"))?;
    radiosity::bounded_read::read_capped(file, limit).map_err(|e| capped(e, &what))
}

/// [`read_input`] of a text file (the file's contents as UTF-8).
pub fn read_text_input(path: &Path) -> Result<String> {
    read_text_input_capped(path, u64::MAX)
}

/// [`read_input_capped`] of a text file.
pub fn read_text_input_capped(path: &Path, cap: u64) -> Result<String> {
    String::from_utf8(read_input_capped(Some(path), cap)?)
        .map_err(|_| anyhow::anyhow!("'{}' is not UTF-8 text", path.display()))
}

/// The scene reader of the CLI: regular files only, capped at [`input_limit`].
pub fn read_scene_text(path: &Path) -> std::io::Result<String> {
    let limit = input_limit().map_err(std::io::Error::other)?;
    radiosity::bounded_read::read_text_file(path, limit)
}

/// Environment variable that caps the size of one output file (bytes); without it, the free
/// space of the output's file system is the limit.
pub const OUTPUT_LIMIT_VAR: &str = "IR_OUTPUT_LIMIT";

/// Refuses the output file `path` (as `-o` names it) when its estimated size `bytes` is more
/// than it may take, before anything is written, so that a runaway count fails at once
/// instead of filling the disk. `path` is resolved as [`crate::output::target`] resolves it
/// (symbolic links followed; a bare name is in the current directory), and the limits are
/// those of that real file: `IR_OUTPUT_LIMIT` if set, else the space left on its file
/// system, and the process's file-size limit (`ulimit -f`, past which the kernel kills a
/// writer with SIGXFSZ). Standard output, devices and FIFOs are bounded by their readers and
/// not checked. The message names the file.
pub fn check_output_size(bytes: u64, path: &Path) -> Result<()> {
    let crate::output::Target::File(real) = crate::output::target(path)? else {
        return Ok(());
    };
    let dir = crate::output::parent_dir(&real);
    let space = match byte_var(OUTPUT_LIMIT_VAR)? {
        Some(l) => (l, format!("the limit {OUTPUT_LIMIT_VAR}")),
        None => {
            let free = free_bytes(&dir).with_context(|| {
                format!(
                    "cannot read the free space of '{}' for '{}' (set {OUTPUT_LIMIT_VAR} to bypass)",
                    dir.display(),
                    path.display()
                )
            })?;
            (free, format!("the free space of '{}'", dir.display()))
        }
    };
    let fsize = radiosity::limits::rlimit(radiosity::limits::Resource::FileSize)
        .map(|l| (l, "the process's file-size limit (ulimit -f)".to_string()));
    // The first limit exceeded, the space before the file-size limit: a size past both is
    // named by the disk it does not fit on.
    if let Some((limit, source)) = std::iter::once(space)
        .chain(fsize)
        .find(|(l, _)| bytes > *l)
    {
        bail!(
            "'{}' would be about {bytes} bytes, more than {source} ({limit} bytes); write fewer points or to '-' (standard output)",
            path.display()
        );
    }
    Ok(())
}

/// Bytes an unprivileged process may still write on the file system holding `dir`.
#[cfg(unix)]
fn free_bytes(dir: &Path) -> std::io::Result<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes())
        .map_err(|_| std::io::Error::other("a NUL byte in the path"))?;
    // SAFETY: `statvfs` reads the NUL-terminated path `c` and writes only into `st`, a
    // zero-initialised plain C struct that it fills on success.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    if rc != 0 {
        return Err(std::io::Error::last_os_error());
    }
    #[allow(clippy::unnecessary_cast)] // the field types differ between platforms
    Ok((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

#[cfg(not(unix))]
fn free_bytes(_: &Path) -> std::io::Result<u64> {
    Ok(u64::MAX)
}
