//! Limits on what a command may ask for, checked before any work starts: worker threads,
//! memory, and the range of plain numeric settings.

use anyhow::{Result, bail};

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
/// the available memory of the machine (for tests, and to keep a job inside a quota).
pub const MEMORY_LIMIT_VAR: &str = "IR_MEMORY_LIMIT";

/// Refuses a command whose estimated memory `needed` (bytes) exceeds the memory available
/// (`IR_MEMORY_LIMIT` if set, else the machine's available memory where it can be read).
pub fn check_memory(needed: u64, what: &str) -> Result<()> {
    let limit =
        match std::env::var(MEMORY_LIMIT_VAR) {
            Ok(v) => Some(v.trim().parse::<u64>().map_err(|_| {
                anyhow::anyhow!("{MEMORY_LIMIT_VAR}='{v}' is not a number of bytes")
            })?),
            Err(_) => radiosity::memory::available_bytes(),
        };
    radiosity::memory::check(needed, limit, what)?;
    Ok(())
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
