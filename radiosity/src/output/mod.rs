//! Files: linear OpenEXR and tone-mapped PNG images, and the binary partial-render format
//! that `--vpl-range` writes and `merge` reads.
//!
//! Encoders write to any `Write` (the CLI passes a temporary file that is renamed into place
//! only when complete).

use crate::error::{Error, Result};
use crate::gather::{Accumulation, AntiAliasing, PartSettings};
use crate::image::Image;
use glam::{DVec3, Vec3};
use image::{ExtendedColorType, ImageEncoder};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::Path;

fn img_err(e: impl std::fmt::Display) -> Error {
    Error::Image(e.to_string())
}

fn dims_u32(im: &Image) -> Result<(u32, u32)> {
    let w = u32::try_from(im.width).map_err(img_err)?;
    let h = u32::try_from(im.height).map_err(img_err)?;
    Ok((w, h))
}

/// Encodes `im` as a 32-bit float RGB OpenEXR file (linear radiance).
pub fn write_exr(im: &Image, out: &mut dyn Write) -> Result<()> {
    let (w, h) = dims_u32(im)?;
    let bytes: Vec<u8> = im
        .to_rgb_f32()
        .iter()
        .flat_map(|f| f.to_ne_bytes())
        .collect();
    // The EXR encoder needs Seek; encode in memory, then copy.
    let mut cur = std::io::Cursor::new(Vec::new());
    image::codecs::openexr::OpenExrEncoder::new(&mut cur)
        .write_image(&bytes, w, h, ExtendedColorType::Rgb32F)
        .map_err(img_err)?;
    out.write_all(cur.get_ref()).map_err(img_err)
}

/// Encodes `im` as an 8-bit sRGB PNG after scaling by `exposure` (see [`Image::to_srgb8`]).
pub fn write_png(im: &Image, exposure: f32, out: &mut dyn Write) -> Result<()> {
    let (w, h) = dims_u32(im)?;
    image::codecs::png::PngEncoder::new(out)
        .write_image(&im.to_srgb8(exposure), w, h, ExtendedColorType::Rgb8)
        .map_err(img_err)
}

/// Encodes `width × height` 8-bit RGB samples (`[r, g, b, r, …]`, already display-encoded)
/// as a PNG: false-colour maps whose colours are chosen, not tone-mapped from radiance.
pub fn write_rgb8_png(width: usize, height: usize, rgb: &[u8], out: &mut dyn Write) -> Result<()> {
    if rgb.len() != width * height * 3 {
        return Err(img_err(format!(
            "{} samples for a {width}×{height} RGB image",
            rgb.len()
        )));
    }
    let w = u32::try_from(width).map_err(img_err)?;
    let h = u32::try_from(height).map_err(img_err)?;
    image::codecs::png::PngEncoder::new(out)
        .write_image(rgb, w, h, ExtendedColorType::Rgb8)
        .map_err(img_err)
}

/// Reads an image file (EXR for linear data; any format the `image` crate decodes) as linear
/// f32 RGB. Note that 8-bit formats are read as their encoded values, not linearised; where
/// the values must be radiance, [`read_linear_image`] refuses them instead.
pub fn read_image(path: &Path) -> Result<Image> {
    decode(path).map(|(im, _)| im)
}

/// Reads an image of linear radiance: one stored as floating-point samples (OpenEXR, as
/// [`write_exr`] writes). An integer image (an 8-bit PNG, as [`write_png`] writes) holds
/// exposure-scaled, clamped, sRGB-encoded display values, which no comparison with radiance
/// can undo; it is refused with [`Error::NotLinear`].
pub fn read_linear_image(path: &Path) -> Result<Image> {
    let (im, color) = decode(path)?;
    if !matches!(color, image::ColorType::Rgb32F | image::ColorType::Rgba32F) {
        return Err(Error::NotLinear {
            path: path.to_path_buf(),
            bits: color.bits_per_pixel() / u16::from(color.channel_count()),
        });
    }
    Ok(im)
}

/// Decodes `path` (format guessed from its content) to f32 RGB, with its stored colour type.
fn decode(path: &Path) -> Result<(Image, image::ColorType)> {
    let reader = image::ImageReader::open(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let dynimg = reader
        .with_guessed_format()
        .map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?
        .decode()
        .map_err(|e| Error::Image(format!("{}: {e}", path.display())))?;
    let color = dynimg.color();
    let rgb = dynimg.into_rgb32f();
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    let pixels = rgb
        .pixels()
        .map(|p| Vec3::new(p.0[0], p.0[1], p.0[2]))
        .collect();
    let im = Image {
        width: w,
        height: h,
        pixels,
    };
    Ok((im, color))
}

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

/// Largest scene, OBJ or MTL file [`crate::scene::loader::load_scene`] reads (1 GiB): far above any
/// mesh it can render in memory, and a bound on what a mistaken path (a huge unrelated file)
/// costs before it is refused.
pub const MAX_SCENE_FILE_BYTES: u64 = 1 << 30;

/// Reads all of `r`, refusing more than `limit` bytes with an [`std::io::ErrorKind::InvalidData`]
/// error that names the limit, so an endless stream (`/dev/zero`, a pipe that never closes)
/// costs at most `limit` bytes of memory instead of all of it.
///
/// ```
/// use radiosity::output::read_capped;
/// assert_eq!(read_capped(&b"abc"[..], 3).unwrap(), b"abc");
/// assert!(read_capped(&b"abcd"[..], 3).is_err());
/// ```
pub fn read_capped(r: impl Read, limit: u64) -> std::io::Result<Vec<u8>> {
    let mut buf = Vec::new();
    r.take(limit.saturating_add(1)).read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok(buf)
}

fn too_large(limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("larger than the limit of {limit} bytes"),
    )
}

/// Reads the regular file `path` as UTF-8 text of at most `limit` bytes. Anything else is
/// refused before it is read: a missing path as "not found", a device, FIFO or socket (whose
/// size is unknown, and which may never end) and a directory as not a regular file, a file
/// larger than `limit` by its size alone.
///
/// ```
/// use radiosity::output::read_text_file;
/// let e = read_text_file(std::path::Path::new("/dev/zero"), 1 << 20).unwrap_err();
/// assert!(e.to_string().contains("not a regular file"), "{e}");
/// ```
pub fn read_text_file(path: &Path, limit: u64) -> std::io::Result<String> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the file does not exist",
            ));
        }
        Err(e) => return Err(e),
    };
    if !meta.is_file() {
        // Reading a FIFO would block and a device may never end: refuse them unopened.
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "a FIFO, socket or device"
        };
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("not a regular file (it is {kind})"),
        ));
    }
    if meta.len() > limit {
        return Err(too_large(limit));
    }
    // The size can grow between the check and the read: the read is capped as well.
    let bytes = read_capped(std::fs::File::open(path)?, limit)?;
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}
