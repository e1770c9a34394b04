//! A linear RGB image and its tone mapping to 8-bit sRGB.

use glam::Vec3;

/// A linear-radiance RGB image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width·height` pixels, row-major.
    pub pixels: Vec<Vec3>,
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![Vec3::ZERO; width * height],
        }
    }

    /// Pixel `(x, y)` (column, row).
    pub fn get(&self, x: usize, y: usize) -> Vec3 {
        self.pixels[y * self.width + x]
    }

    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        self.pixels.iter().all(|p| p.is_finite())
    }

    /// Mean over all pixels.
    pub fn mean(&self) -> Vec3 {
        let s: glam::DVec3 = self.pixels.iter().map(|p| p.as_dvec3()).sum();
        (s / self.pixels.len().max(1) as f64).as_vec3()
    }

    /// Tone-maps to 8-bit sRGB: scale by `exposure`, clip to `[0, 1]`, apply the sRGB transfer
    /// curve. Clipping rather than a global operator keeps the walls' colours exactly those of
    /// the linear data (the Cornell box walls are all below 1).
    ///
    /// ```
    /// use radiosity::Image;
    /// let mut im = Image::new(1, 1);
    /// im.pixels[0] = glam::Vec3::new(0.0, 0.2159, 1.5); // sRGB 0.5 ≈ linear 0.214
    /// assert_eq!(im.to_srgb8(1.0), vec![0, 128, 255]);
    /// ```
    pub fn to_srgb8(&self, exposure: f32) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| (*p * exposure).to_array())
            .map(|c| (srgb_oetf(c.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8)
            .collect()
    }

    /// Flat `[r, g, b, r, g, b, …]` f32 samples.
    pub fn to_rgb_f32(&self) -> Vec<f32> {
        self.pixels.iter().flat_map(|p| p.to_array()).collect()
    }
}

/// The sRGB transfer function (linear → encoded), for `x ∈ [0, 1]`; NaN maps to 0.
pub fn srgb_oetf(x: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}
