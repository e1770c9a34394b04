//! Output files: linear OpenEXR and tone-mapped PNG images ([`image_files`]) and the binary
//! partial-render format that `--vpl-range` writes and `merge` reads ([`partial`]).
//!
//! Encoders write to any `Write` (the CLI passes a temporary file that is renamed into place
//! only when complete).

pub mod image_files;
pub mod partial;

pub use image_files::{read_image, read_linear_image, write_exr, write_png, write_rgb8_png};
pub use partial::{read_partial, write_partial};
