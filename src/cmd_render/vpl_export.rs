//! `--vpls-out FILE.csv`: the VPLs a render gathered, one row each, and the total power the
//! record states beside the count.
//!
//! The rows are the set the gather received: after the bidirectional selection or the
//! Metropolis chain, after culling, and the whole set even where `--vpl-range` or `--shard`
//! gathers only a part of it (every part then writes the same file). Numbers are written in
//! the shortest form that reads back to the same `f32`, so the file's sums are the record's.

use crate::output::{check_writable, write_atomic};
use anyhow::Result;
use radiosity::VplSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The header of the file: position, normal, re-emitted flux per channel (W), depth (0: on a
/// luminaire) and the index of the light path.
pub(super) const HEADER: &str = "x,y,z,nx,ny,nz,power_r,power_g,power_b,depth,path";

/// Where the VPLs go, checked before the render starts.
pub(super) fn target(path: Option<&Path>) -> Result<Option<PathBuf>> {
    let Some(p) = path else { return Ok(None) };
    check_writable(p)?;
    Ok(Some(p.to_path_buf()))
}

/// Writes `set` to `path` as CSV ([`HEADER`]).
pub(super) fn write(path: &Path, set: &VplSet) -> Result<()> {
    write_atomic(path, |w| {
        let mut w = std::io::BufWriter::new(w);
        writeln!(w, "{HEADER}")?;
        for v in &set.vpls {
            let (p, n, f) = (v.position, v.normal, v.power);
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{}",
                p.x, p.y, p.z, n.x, n.y, n.z, f.x, f.y, f.z, v.depth, v.path
            )?;
        }
        w.flush()?;
        Ok(())
    })
}
