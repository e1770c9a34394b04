//! Image files: linear OpenEXR (radiance, 32-bit float) and tone-mapped 8-bit sRGB PNG, and
//! reading either back.

use crate::error::{Error, Result};
use crate::image::Image;
use glam::Vec3;
use image::{ExtendedColorType, ImageEncoder};
use std::io::Write;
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
