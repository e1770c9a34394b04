//! Memory estimates of renders, checked before the work starts so that an absurd image size
//! or VPL count is a clear error instead of an allocation failure (which aborts the process)
//! or the kernel's out-of-memory killer.
//!
//! ```
//! use radiosity::pipeline::memory::{check_limits, gather_bytes};
//! let need = gather_bytes(8192, 8192, 5_000);
//! assert!(need > 5 << 30); // 8192² pixels of f64 accumulators and an f32 image
//! let quota = [(1 << 30, "a quota".to_string())];
//! let e = check_limits(need, "the render", quota).unwrap_err();
//! assert!(e.to_string().contains("a quota"));
//! assert!(check_limits(need, "the render", []).is_ok()); // no limit known: not refused
//! ```

use crate::{Error, Result, Vpl};

/// Bytes per pixel of an Instant Radiosity render: two `f64` RGB accumulators (VPL and
/// emitted light), the `f32` image, and the EXR and PNG encodings of it.
pub const GATHER_BYTES_PER_PIXEL: u64 = 2 * 24 + 12 + 16 + 4;
/// Bytes per pixel of a path-traced reference: mean and variance images and their encodings.
pub const REFERENCE_BYTES_PER_PIXEL: u64 = 2 * 12 + 2 * 16 + 4;

/// Estimated peak memory (bytes) of gathering `vpls` VPLs into a `width × height` image: the
/// pixel buffers plus the VPL list and its per-pass copy.
pub fn gather_bytes(width: usize, height: usize, vpls: u64) -> u64 {
    let pixels = (width as u64).saturating_mul(height as u64);
    let vpl = 2 * std::mem::size_of::<Vpl>() as u64;
    pixels
        .saturating_mul(GATHER_BYTES_PER_PIXEL)
        .saturating_add(vpls.saturating_mul(vpl))
}

/// Estimated peak memory (bytes) of a `width × height` path-traced reference.
pub fn reference_bytes(width: usize, height: usize) -> u64 {
    (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(REFERENCE_BYTES_PER_PIXEL)
}

/// The machine's available memory (Linux: `MemAvailable` of `/proc/meminfo`), if known, with
/// its name for a message.
pub fn machine_available() -> Option<(u64, String)> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some((
        kib.checked_mul(1024)?,
        "the machine's available memory".into(),
    ))
}

/// Every limit on what this process may still allocate that can be read: the machine's
/// available memory and the process's own limits ([`crate::limits::process_headroom`]).
pub fn limits() -> Vec<(u64, String)> {
    machine_available()
        .into_iter()
        .chain(crate::limits::process_headroom())
        .collect()
}

/// `Ok` when `needed` bytes fit under every one of `limits` (bytes, name); otherwise an
/// [`Error::InvalidSetting`] naming the one that binds. No limit known: not refused.
pub fn check_limits(
    needed: u64,
    what: &str,
    limits: impl IntoIterator<Item = (u64, String)>,
) -> Result<()> {
    match limits.into_iter().min_by_key(|(bytes, _)| *bytes) {
        Some((avail, source)) if needed > avail => Err(Error::InvalidSetting {
            name: "memory",
            reason: format!(
                "{what} needs about {}, more than the {} left under {source} (use a smaller image or fewer VPLs)",
                human(needed),
                human(avail)
            ),
        }),
        _ => Ok(()),
    }
}

/// `1536` → `1.50 KiB`.
fn human(bytes: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut x = bytes as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < units.len() {
        x /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{x:.2} {}", units[u])
    }
}
