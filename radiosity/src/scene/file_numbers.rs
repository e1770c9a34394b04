//! The numbers of a scene file as `f32`, read as `f64` first: a finite number past the largest
//! `f32` (`fov_deg = 1e300`, `emission = [1e39, 0, 0]`) is refused with the range it must lie
//! in, where a plain `f32` field would round it to infinity and a later check would call the
//! number the user wrote infinite. Infinities and NaN pass, for that check to name. Also the
//! scene file's camera, whose every number is read this way.

use crate::error::{Error, Result};
use crate::scene::camera::Camera;
use glam::Vec3;
use serde::{Deserialize, Deserializer};

/// `x` as the `f32` it rounds to, or the error naming the range.
fn narrow<E: serde::de::Error>(x: f64) -> std::result::Result<f32, E> {
    if x.is_finite() && x.abs() > f64::from(f32::MAX) {
        return Err(E::custom(format!(
            "{} is out of range: it must lie within ±{:e} (the largest f32)",
            sampling::float::Shown(x),
            f32::MAX
        )));
    }
    Ok(x as f32)
}

/// One number (see the module documentation).
pub(crate) fn f32_field<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f32, D::Error> {
    narrow(f64::deserialize(d)?)
}

/// Three numbers.
pub(crate) fn f32x3<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<[f32; 3], D::Error> {
    let [x, y, z] = <[f64; 3]>::deserialize(d)?;
    Ok([narrow(x)?, narrow(y)?, narrow(z)?])
}

/// An optional number.
pub(crate) fn opt_f32<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<f32>, D::Error> {
    Option::<f64>::deserialize(d)?.map(narrow).transpose()
}

/// Three optional numbers.
pub(crate) fn opt_f32x3<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<[f32; 3]>, D::Error> {
    match Option::<[f64; 3]>::deserialize(d)? {
        Some([x, y, z]) => Ok(Some([narrow(x)?, narrow(y)?, narrow(z)?])),
        None => Ok(None),
    }
}

/// Camera as written in a scene file: `look_at` or `direction` (exactly one).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Centre of projection.
    #[serde(deserialize_with = "f32x3")]
    pub position: [f32; 3],
    /// Point looked at.
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub look_at: Option<[f32; 3]>,
    /// Viewing direction.
    #[serde(default, deserialize_with = "opt_f32x3")]
    pub direction: Option<[f32; 3]>,
    /// Up vector (default +y).
    #[serde(default = "default_up", deserialize_with = "f32x3")]
    pub up: [f32; 3],
    /// Full vertical field of view in degrees.
    #[serde(deserialize_with = "f32_field")]
    pub fov_deg: f32,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

impl CameraSpec {
    /// The camera this describes.
    pub fn camera(&self) -> Result<Camera> {
        let p = Vec3::from_array(self.position);
        let up = Vec3::from_array(self.up);
        match (self.look_at, self.direction) {
            (Some(t), None) => Camera::look_at(p, Vec3::from_array(t), up, self.fov_deg),
            (None, Some(d)) => Camera::new(p, Vec3::from_array(d), up, self.fov_deg),
            _ => Err(Error::InvalidCamera(
                "give exactly one of 'look_at' and 'direction'".into(),
            )),
        }
    }
}
