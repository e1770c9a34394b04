//! The binary partial-render format that `--vpl-range` and `--shard` write and `merge` reads:
//! the f64 pixel sums of a VPL range with the settings they were gathered with, checksummed.

use crate::error::{Error, Result};
use crate::gather::{Accumulation, AntiAliasing, PartSettings};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// Magic bytes of the current partial-render format (with a trailing checksum).
const MAGIC: &[u8; 8] = b"IRPART02";
/// Magic bytes of the first format, read without a checksum so that older parts still merge.
const MAGIC_V1: &[u8; 8] = b"IRPART01";

/// 64-bit FNV-1a (Fowler, Noll and Vo), continued from `h`: a checksum that catches any
/// single changed byte (and almost every other corruption) of a partial render. Not a
/// cryptographic hash: it guards against damaged files, not forged ones.
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a 64 offset basis.
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

#[derive(Serialize, Deserialize)]
struct Header {
    width: usize,
    height: usize,
    passes: u32,
    total_vpls: usize,
    vpl_ranges: Vec<[usize; 2]>,
    kept_energy: f64,
    clamped_energy: f64,
    compensated_energy: f64,
    shadow_rays: u64,
    /// Whatever the writer wants to check at merge time (scene, settings).
    meta: serde_json::Value,
    /// The gather settings of the part; absent in files written before they were recorded
    /// (such parts merge only with each other).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gather: Option<GatherRecord>,
}

/// [`PartSettings`] as the header stores it.
#[derive(Serialize, Deserialize)]
struct GatherRecord {
    aa: String,
    clamp: Option<f32>,
    seed: u64,
    interleave: u32,
    compensate: bool,
}

impl GatherRecord {
    fn of(p: &PartSettings) -> Self {
        Self {
            aa: p.aa.name().into(),
            clamp: p.clamp,
            seed: p.seed,
            interleave: p.interleave,
            compensate: p.compensate,
        }
    }

    fn settings(&self) -> Result<PartSettings> {
        let aa: AntiAliasing = self
            .aa
            .parse()
            .map_err(|_| Error::Partial(format!("bad header: unknown aa '{}'", self.aa)))?;
        Ok(PartSettings {
            aa,
            clamp: self.clamp,
            seed: self.seed,
            interleave: self.interleave,
            compensate: self.compensate,
        })
    }
}

/// Writes a partial render: magic `IRPART02`, the header length (u64 LE), a JSON header with
/// the sizes, ranges, the gather settings (`gather`, an optional field: files without it still
/// read) and `meta`, then the f64 LE sums (`vpl_sum`, then `emitted_sum`, RGB per pixel), and
/// last the 64-bit FNV-1a of everything between the magic and it (u64 LE). Version 1
/// (`IRPART01`) is the same without the checksum.
pub fn write_partial(
    acc: &Accumulation,
    meta: &serde_json::Value,
    out: &mut dyn Write,
) -> Result<()> {
    let header = Header {
        width: acc.width,
        height: acc.height,
        passes: acc.passes,
        total_vpls: acc.total_vpls,
        vpl_ranges: acc.vpl_ranges.iter().map(|r| [r.start, r.end]).collect(),
        kept_energy: acc.kept_energy,
        clamped_energy: acc.clamped_energy,
        compensated_energy: acc.compensated_energy,
        shadow_rays: acc.shadow_rays,
        meta: meta.clone(),
        gather: acc.settings.as_ref().map(GatherRecord::of),
    };
    let h = serde_json::to_vec(&header).map_err(|e| Error::Partial(e.to_string()))?;
    let io = |e: std::io::Error| Error::Partial(e.to_string());
    out.write_all(MAGIC).map_err(io)?;
    out.write_all(&(h.len() as u64).to_le_bytes()).map_err(io)?;
    out.write_all(&h).map_err(io)?;
    let mut buf = Vec::with_capacity(48 * acc.vpl_sum.len() + 8);
    for v in acc.vpl_sum.iter().chain(&acc.emitted_sum) {
        for c in v.to_array() {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    let sum = fnv1a(
        fnv1a(fnv1a(FNV_OFFSET, &(h.len() as u64).to_le_bytes()), &h),
        &buf,
    );
    buf.extend_from_slice(&sum.to_le_bytes());
    out.write_all(&buf).map_err(io)
}

/// Reads a partial render written by [`write_partial`]; returns it and its `meta`.
pub fn read_partial(input: &mut dyn Read) -> Result<(Accumulation, serde_json::Value)> {
    let bad = |what: &str| Error::Partial(format!("not a partial render file ({what})"));
    let mut magic = [0u8; 8];
    input.read_exact(&mut magic).map_err(|_| bad("too short"))?;
    let checked = match &magic {
        m if m == MAGIC => true,
        m if m == MAGIC_V1 => false,
        _ => return Err(bad("wrong magic bytes")),
    };
    let mut len = [0u8; 8];
    input
        .read_exact(&mut len)
        .map_err(|_| bad("truncated header"))?;
    let len = u64::from_le_bytes(len);
    if len > 1 << 26 {
        return Err(bad("header length is absurd"));
    }
    let mut raw = vec![0u8; len as usize];
    input
        .read_exact(&mut raw)
        .map_err(|_| bad("truncated header"))?;
    let h: Header = serde_json::from_slice(&raw).map_err(|e| {
        Error::Partial(format!(
            "bad header: {e}{}",
            if checked {
                " (the file is corrupt)"
            } else {
                ""
            }
        ))
    })?;
    crate::scene::camera::check_resolution(h.width, h.height)?;
    let settings = h.gather.as_ref().map(GatherRecord::settings).transpose()?;
    let n = h.width * h.height;
    // Read what is there rather than allocating what the header claims: a short file with a
    // huge (but valid) size in its header must not allocate gigabytes first.
    let need = 2 * 24 * n as u64;
    let mut data = Vec::new();
    Read::take(&mut *input, need + if checked { 8 } else { 0 })
        .read_to_end(&mut data)
        .map_err(|e| Error::Partial(e.to_string()))?;
    if (data.len() as u64) < need {
        return Err(bad("truncated pixel data"));
    }
    if checked {
        let Some(stored) = data
            .get(need as usize..)
            .and_then(|s| <[u8; 8]>::try_from(s).ok())
        else {
            return Err(bad("truncated checksum"));
        };
        data.truncate(need as usize);
        let sum = fnv1a(fnv1a(fnv1a(FNV_OFFSET, &len.to_le_bytes()), &raw), &data);
        if sum != u64::from_le_bytes(stored) {
            return Err(Error::Partial(
                "the file is corrupt: its header and pixel data do not match their checksum \
                 (render this part again)"
                    .into(),
            ));
        }
    }
    let mut it = data.chunks_exact(8).map(|b| {
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        f64::from_le_bytes(a)
    });
    let mut next = || {
        DVec3::new(
            it.next().unwrap_or(0.0),
            it.next().unwrap_or(0.0),
            it.next().unwrap_or(0.0),
        )
    };
    let vpl_sum: Vec<DVec3> = (0..n).map(|_| next()).collect();
    let emitted_sum: Vec<DVec3> = (0..n).map(|_| next()).collect();
    let mut extra = [0u8; 1];
    if input
        .read(&mut extra)
        .map_err(|e| Error::Partial(e.to_string()))?
        != 0
    {
        return Err(bad("trailing data"));
    }
    let acc = Accumulation {
        width: h.width,
        height: h.height,
        passes: h.passes,
        vpl_ranges: h.vpl_ranges.iter().map(|r| r[0]..r[1]).collect(),
        total_vpls: h.total_vpls,
        vpl_sum,
        emitted_sum,
        kept_energy: h.kept_energy,
        clamped_energy: h.clamped_energy,
        compensated_energy: h.compensated_energy,
        shadow_rays: h.shadow_rays,
        settings,
    };
    Ok((acc, h.meta))
}
