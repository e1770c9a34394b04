//! The process's own resource limits, beside the machine's: `getrlimit` (address space, data
//! segment, file size) and the memory limit of the process's cgroup (v2 and v1), each as
//! the headroom it leaves. A container or `ulimit -v` commonly allows far less than the
//! machine has, and an allocation past it aborts the process; size checks read them here
//! ([`crate::pipeline::memory::check_limits`]).

use std::path::{Path, PathBuf};

/// The resource limits read with `getrlimit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resource {
    /// `RLIMIT_AS`: the address space (`ulimit -v`).
    AddressSpace,
    /// `RLIMIT_DATA`: the data segment and, since Linux 4.7, private mappings (`ulimit -d`).
    Data,
    /// `RLIMIT_FSIZE`: the largest file the process may write (`ulimit -f`).
    FileSize,
}

/// The soft limit of `resource` in bytes, or `None` when unlimited or unknown.
#[cfg(unix)]
pub fn rlimit(resource: Resource) -> Option<u64> {
    let which = match resource {
        Resource::AddressSpace => libc::RLIMIT_AS,
        Resource::Data => libc::RLIMIT_DATA,
        Resource::FileSize => libc::RLIMIT_FSIZE,
    };
    // SAFETY: `getrlimit` writes only into `lim`, a plain C struct it fills on success.
    let mut lim: libc::rlimit = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrlimit(which, &mut lim) } != 0 || lim.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    #[allow(clippy::unnecessary_cast)] // rlim_t is u64 on Linux, not everywhere
    Some(lim.rlim_cur as u64)
}

#[cfg(not(unix))]
pub fn rlimit(_: Resource) -> Option<u64> {
    None
}

/// A field of `/proc/self/status` in bytes (`VmSize`, `VmData`: kB there).
fn status_bytes(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kib: u64 = line[field.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    kib.checked_mul(1024)
}

/// The memory the process may still allocate under each of its limits that is set, with the
/// limit's name: the address-space and data limits less what the process already maps, and
/// its cgroup's memory limit less the cgroup's usage.
pub fn process_headroom() -> Vec<(u64, String)> {
    let mut out = Vec::new();
    for (resource, used, name) in [
        (
            Resource::AddressSpace,
            "VmSize",
            "the process's address-space limit (ulimit -v)",
        ),
        (
            Resource::Data,
            "VmData",
            "the process's data-segment limit (ulimit -d)",
        ),
    ] {
        if let Some(limit) = rlimit(resource) {
            let used = status_bytes(used).unwrap_or(0);
            out.push((limit.saturating_sub(used), name.to_string()));
        }
    }
    if let Some((left, file)) =
        cgroup_headroom(Path::new("/proc/self/cgroup"), Path::new("/sys/fs/cgroup"))
    {
        out.push((
            left,
            format!("the cgroup memory limit ('{}')", file.display()),
        ));
    }
    out
}

/// A limit file's value: a byte count, or `None` for `max` (v2) or a value so large it means
/// no limit (v1 reports unlimited as about 2^63 rounded down to a page).
fn limit_value(path: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: u64 = text.trim().parse().ok()?;
    (v < 1 << 62).then_some(v)
}

fn usage_value(path: &Path) -> u64 {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(0)
}

/// The smallest headroom (limit − usage) over the process's cgroup and its ancestors, read
/// from `cgroup_file` (`/proc/self/cgroup`) and the hierarchy mounted at `root`: cgroup v2's
/// `memory.max` and `memory.current`, or v1's `memory.limit_in_bytes` and
/// `memory.usage_in_bytes` under the `memory` controller. With the limit file that binds.
pub fn cgroup_headroom(cgroup_file: &Path, root: &Path) -> Option<(u64, PathBuf)> {
    let text = std::fs::read_to_string(cgroup_file).ok()?;
    let mut best: Option<(u64, PathBuf)> = None;
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(id), Some(controllers), Some(path)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let (base, limit, usage) = if id == "0" && controllers.is_empty() {
            (root.to_path_buf(), "memory.max", "memory.current")
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                root.join("memory"),
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            )
        } else {
            continue;
        };
        // The cgroup's own directory and every ancestor up to the mount's root: a limit
        // higher up binds as well. Inside a cgroup namespace the path is "/", the root.
        let mut dir = base.join(path.trim_start_matches('/'));
        loop {
            if let Some(l) = limit_value(&dir.join(limit)) {
                let left = l.saturating_sub(usage_value(&dir.join(usage)));
                if best.as_ref().is_none_or(|(b, _)| left < *b) {
                    best = Some((left, dir.join(limit)));
                }
            }
            if dir == base || !dir.pop() || !dir.starts_with(&base) {
                break;
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cgroup_limits_are_read_for_v2_and_v1_with_their_ancestors() {
        let root = std::env::temp_dir().join(format!("ir-cgroup-test-{}", std::process::id()));
        let leaf = root.join("user.slice/job");
        std::fs::create_dir_all(&leaf).unwrap();
        std::fs::write(root.join("user.slice/memory.max"), "1000000\n").unwrap();
        std::fs::write(root.join("user.slice/memory.current"), "400000\n").unwrap();
        std::fs::write(leaf.join("memory.max"), "max\n").unwrap();
        let file = root.join("cgroup");
        std::fs::write(&file, "0::/user.slice/job\n").unwrap();
        let (left, which) = cgroup_headroom(&file, &root).unwrap();
        assert_eq!(left, 600000);
        assert_eq!(which, root.join("user.slice/memory.max"));
        // v1: the memory controller's own hierarchy; an "unlimited" value is no limit.
        let v1 = root.join("memory/docker/abc");
        std::fs::create_dir_all(&v1).unwrap();
        std::fs::write(v1.join("memory.limit_in_bytes"), "2000000").unwrap();
        std::fs::write(v1.join("memory.usage_in_bytes"), "500000").unwrap();
        std::fs::write(
            root.join("memory/memory.limit_in_bytes"),
            "9223372036854771712",
        )
        .unwrap();
        std::fs::write(&file, "12:cpu,cpuacct:/docker/abc\n4:memory:/docker/abc\n").unwrap();
        assert_eq!(cgroup_headroom(&file, &root).unwrap().0, 1500000);
        // No limit anywhere.
        std::fs::write(&file, "0::/\n").unwrap();
        std::fs::remove_file(root.join("user.slice/memory.max")).unwrap();
        assert_eq!(cgroup_headroom(&file, &root), None);
        std::fs::remove_dir_all(&root).ok();
    }
}
