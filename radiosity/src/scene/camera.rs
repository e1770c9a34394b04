//! The pinhole camera and its per-resolution ray generator.

use crate::error::{Error, Result};
use crate::scene::geometry::Ray;
use glam::Vec3;

/// Largest image side accepted. Far above any sensible render, but it keeps
/// `width·height` and the per-pixel buffers from overflowing or exhausting memory silently.
pub const MAX_IMAGE_SIDE: usize = 1 << 15;
/// Largest pixel count accepted (a 16k × 16k image, 6 GiB of f64 RGB sums).
pub const MAX_PIXELS: usize = 1 << 28;

/// A pinhole camera (no depth of field).
///
/// Image convention: row 0 is the top of the image (the `up` side), column 0 the left, where
/// "right" is `direction × up`. For the Cornell box (looking along +z with +y up) that puts
/// +x, the red wall, on the left, as in the measured data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Centre of projection.
    pub position: Vec3,
    /// Unit viewing direction.
    pub direction: Vec3,
    /// Unit up vector, orthogonal to `direction`.
    pub up: Vec3,
    /// Full vertical field of view in degrees (for a square image also the horizontal one).
    pub fov_y_deg: f32,
}

impl Camera {
    /// A camera at `position` looking along `direction`, with `up` projected orthogonal to it.
    ///
    /// ```
    /// use glam::Vec3;
    /// use radiosity::Camera;
    /// let c = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 40.0).unwrap();
    /// assert!(Camera::new(Vec3::ZERO, Vec3::Y, Vec3::Y, 40.0).is_err()); // up ∥ direction
    /// let zero = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::ZERO, 40.0).unwrap_err();
    /// assert!(zero.to_string().contains("up vector is the zero vector"), "{zero}");
    /// // Vectors whose length overflows f32 still have a direction.
    /// let big = Camera::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 3e38), Vec3::splat(3e38), 40.0)?;
    /// assert_eq!((big.direction, big.up), (Vec3::Z, Vec3::new(1.0, 1.0, 0.0).normalize()));
    /// assert!(Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 180.0).is_err());
    /// # let _ = c;
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn new(position: Vec3, direction: Vec3, up: Vec3, fov_y_deg: f32) -> Result<Self> {
        if !position.is_finite() || !direction.is_finite() || !up.is_finite() {
            return Err(Error::InvalidCamera(
                "position, direction and up must be finite".into(),
            ));
        }
        if !(fov_y_deg > 0.0 && fov_y_deg < 179.0) {
            return Err(Error::InvalidCamera(format!(
                "field of view {fov_y_deg}° is outside (0°, 179°)"
            )));
        }
        let d = unit(direction)
            .ok_or_else(|| Error::InvalidCamera("the direction is the zero vector".into()))?;
        if up == Vec3::ZERO {
            return Err(Error::InvalidCamera(
                "the up vector is the zero vector".into(),
            ));
        }
        // An up vector whose squared length over- or underflows f32 (components past about
        // 1e19 or all below about 1e-19) is used at unit scale; any other is used as given.
        let up = if up.length_squared().is_normal() {
            up
        } else {
            up / up.abs().max_element()
        };
        let u = (up - d * up.dot(d)).normalize_or_zero();
        if u == Vec3::ZERO || up.normalize_or_zero().dot(d).abs() > 0.9999 {
            return Err(Error::InvalidCamera(
                "the up vector is parallel to the direction".into(),
            ));
        }
        Ok(Self {
            position,
            direction: d,
            up: u,
            fov_y_deg,
        })
    }

    /// A camera at `position` looking at `target`.
    ///
    /// ```
    /// use glam::Vec3;
    /// use radiosity::Camera;
    /// let far = Camera::look_at(Vec3::splat(-3e38), Vec3::splat(3e38), Vec3::Y, 40.0);
    /// assert!(far.unwrap_err().to_string().contains("overflows"));
    /// ```
    pub fn look_at(position: Vec3, target: Vec3, up: Vec3, fov_y_deg: f32) -> Result<Self> {
        let direction = target - position;
        if position.is_finite() && target.is_finite() && !direction.is_finite() {
            return Err(Error::InvalidCamera(
                "the point looked at is so far from the position that their difference \
                 overflows f32"
                    .into(),
            ));
        }
        Self::new(position, direction, up, fov_y_deg)
    }

    /// The ray generator for a `width × height` image; fails for an empty or absurd size.
    ///
    /// ```
    /// use glam::Vec3;
    /// use radiosity::Camera;
    /// let c = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 90.0).unwrap();
    /// let f = c.frame(2, 2).unwrap();
    /// // The image centre looks straight ahead; pixel (0,0) is up and to the left (+x).
    /// assert!((f.ray(1.0, 1.0).dir.normalize() - Vec3::Z).length() < 1e-6);
    /// let d = f.ray(0.5, 0.5).dir;
    /// assert!(d.x > 0.0 && d.y > 0.0);
    /// assert!(c.frame(0, 10).is_err());
    /// assert!(c.frame(1_000_000, 1_000_000).is_err());
    /// ```
    pub fn frame(&self, width: usize, height: usize) -> Result<CameraFrame> {
        check_resolution(width, height)?;
        let tan = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let right = self.direction.cross(self.up).normalize();
        Ok(CameraFrame {
            origin: self.position,
            forward: self.direction,
            right: right * (tan * aspect),
            up: self.up * tan,
            inv_w: 1.0 / width as f32,
            inv_h: 1.0 / height as f32,
        })
    }
}

/// `v` at unit length, also where its squared length over- or underflows `f32` (components
/// past about 1e19, or all below about 1e-19, where `normalize` would give infinity, zero or
/// an inaccurate vector from a subnormal square): then `v` is normalised over its largest
/// component. `None` for the zero vector. Any other vector is normalised as `normalize_or_zero`
/// does.
fn unit(v: Vec3) -> Option<Vec3> {
    let v = if v.length_squared().is_normal() {
        v
    } else {
        let m = v.abs().max_element();
        if m == 0.0 {
            return None;
        }
        v / m
    };
    let n = v.normalize_or_zero();
    (n != Vec3::ZERO).then_some(n)
}

/// Checks an image size: both sides ≥ 1, at most [`MAX_IMAGE_SIDE`], at most [`MAX_PIXELS`] in all.
pub fn check_resolution(width: usize, height: usize) -> Result<()> {
    let bad = |reason: String| {
        Err(Error::InvalidSetting {
            name: "width/height",
            reason,
        })
    };
    if width == 0 || height == 0 {
        return bad(format!("the image size {width}×{height} is empty"));
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE || width * height > MAX_PIXELS {
        return bad(format!(
            "the image size {width}×{height} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_PIXELS} pixels)"
        ));
    }
    Ok(())
}

/// Camera rays for one image size: `ray(x, y)` for continuous pixel coordinates, `x ∈ [0, width)`
/// from the left and `y ∈ [0, height)` from the top (pixel `(i, j)` covers `[i, i+1) × [j, j+1)`).
#[derive(Clone, Copy, Debug)]
pub struct CameraFrame {
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    inv_w: f32,
    inv_h: f32,
}

impl CameraFrame {
    /// The eye: the origin of every primary ray (a pinhole camera).
    #[inline]
    pub(crate) fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The angle one pixel subtends at the centre of the film (radians, small-angle): a
    /// point at distance `d` seen there spans `d ·` this.
    #[inline]
    pub(crate) fn pixel_angle(&self) -> f32 {
        2.0 * self.up.length() * self.inv_h / self.forward.length()
    }

    /// The primary ray through the film point `(x, y)` (in pixels); its direction is not normalised.
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let sx = 2.0 * x * self.inv_w - 1.0;
        let sy = 1.0 - 2.0 * y * self.inv_h;
        Ray::new(self.origin, self.forward + self.right * sx + self.up * sy)
    }
}
