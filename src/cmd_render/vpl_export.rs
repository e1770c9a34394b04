//! `--vpls-out FILE.csv`: the VPLs a render gathered, one row each, and the total power the
//! record states beside the count.
//!
//! The rows are the set the gather received: after the bidirectional selection or the
//! Metropolis chain, after culling, and the whole set even where `--vpl-range` or `--shard`
//! gathers only a part of it (every part then writes the same file). Numbers are written in
//! the shortest form that reads back to the same `f32`, so the file's sums are the record's.

use crate::output::OutputSet;
use anyhow::Result;
use radiosity::VplSet;
use std::io::Write;
use std::path::Path;

/// The header of the file: position, normal, re-emitted flux per channel (W), depth (0: on a
/// luminaire) and the index of the light path.
pub(super) const HEADER: &str = "x,y,z,nx,ny,nz,power_r,power_g,power_b,depth,path";

/// Stages `set` for `path` as CSV ([`HEADER`]) in the render's output set `out`.
pub(super) fn stage(out: &mut OutputSet, path: &Path, set: &VplSet) -> Result<()> {
    out.add(path, |w| {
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
