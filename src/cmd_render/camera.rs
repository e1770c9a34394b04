//! Camera flags shared by `render` and `reference` (they override the scene's camera, so a
//! reference is made from the same view as the render it checks), and the warning for an
//! image that came out black.

use anyhow::{Context, Result, bail};
use radiosity::{Camera, Image, Scene};

/// `--camera-position`, `--look-at`, `--up`, `--fov`: each replaces that part of the scene's
/// camera; the others keep the scene's values.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CameraArgs {
    /// Camera position X,Y,Z in scene units [default: the scene's].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_position: Option<[f32; 3]>,
    /// Point the camera looks at, X,Y,Z [default: along the scene camera's direction].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look_at: Option<[f32; 3]>,
    /// Up vector X,Y,Z [default: the scene's].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<[f32; 3]>,
    /// Full vertical field of view in degrees, in (0, 179) [default: the scene's].
    #[arg(long, value_name = "DEGREES", allow_negative_numbers = true,
          value_parser = crate::limits::f32_in_range)]
    pub fov: Option<f32>,
}

/// clap value parser: three numbers that an `f32` holds, separated by commas.
fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("'{s}' is not three numbers X,Y,Z"));
    }
    let mut v = [0.0f32; 3];
    for (x, p) in v.iter_mut().zip(&parts) {
        *x = p.parse().map_err(|_| format!("'{p}' is not a number"))?;
        if !x.is_finite() {
            return Err(format!(
                "'{p}' is out of range: coordinates must be finite and within ±{:e}",
                f32::MAX
            ));
        }
    }
    Ok(v)
}

impl CameraArgs {
    /// Replaces what the flags give of `scene`'s camera.
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        if self.camera_position.is_none()
            && self.look_at.is_none()
            && self.up.is_none()
            && self.fov.is_none()
        {
            return Ok(());
        }
        let c = *scene.camera();
        let position = self
            .camera_position
            .map_or(c.position, radiosity::glam::Vec3::from);
        let direction = match self.look_at {
            Some(t) => {
                let d = radiosity::glam::Vec3::from(t) - position;
                if !d.is_finite() {
                    bail!(
                        "--look-at is so far from the camera position that their difference \
                         overflows f32"
                    );
                }
                if d == radiosity::glam::Vec3::ZERO {
                    bail!("--look-at is the camera position itself: the camera needs a direction");
                }
                d
            }
            None => c.direction,
        };
        let up = self.up.map_or(c.up, radiosity::glam::Vec3::from);
        let fov = self.fov.unwrap_or(c.fov_y_deg);
        let camera = Camera::new(position, direction, up, fov)
            .context("the camera flags do not give a camera")?;
        scene.set_camera(camera);
        Ok(())
    }
}

/// Warns (one line on stderr) when at most 1 % of the pixels received any light: a camera
/// that sees nothing lit (looking out of an open box, or from behind a wall) gives a black
/// image that is otherwise a success.
pub fn warn_if_black(image: &Image) {
    let lit = image
        .pixels
        .iter()
        .filter(|p| p.max_element() > 0.0)
        .count();
    if lit * 100 <= image.pixels.len() {
        eprintln!(
            "ir: warning: the image is black ({lit} of {} pixels received light): the camera \
             may see nothing lit; set it with --camera-position/--look-at/--up/--fov",
            image.pixels.len()
        );
    }
}
