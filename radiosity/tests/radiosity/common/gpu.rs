//! What the GPU tests share: the CI rule for a missing adapter, the renderer, and the
//! settings and walks both sides of a GPU–CPU comparison use.

use radiosity::gpu::{GpuDevice, wgpu};
use radiosity::{Error, GatherSettings, RenderConfig, Scene, VplSet};

/// Whether the suite runs under CI, where skipping the GPU tests is not allowed.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

/// `Some` of a GPU object, or `None` (with a visible message) where no adapter exists at
/// all, outside CI; any other error fails the test.
pub fn unless_no_adapter<T>(made: Result<T, Error>) -> Option<T> {
    match made {
        Ok(t) => Some(t),
        Err(Error::GpuUnavailable(m)) => {
            assert!(
                !in_ci(),
                "CI=true but no GPU adapter exists ({m}): is lavapipe installed?"
            );
            eprintln!("SKIPPED: no GPU adapter at all ({m})");
            None
        }
        Err(e) => panic!("GPU backend unusable: {e}"),
    }
}

/// The renderer (a Vulkan adapter: lavapipe in CI), or `None` as [`unless_no_adapter`].
pub fn renderer() -> Option<GpuDevice> {
    let r = unless_no_adapter(GpuDevice::new())?;
    eprintln!("gpu tests on: {}", r.adapter());
    assert_eq!(
        r.adapter().backend,
        wgpu::Backend::Vulkan,
        "expected a Vulkan adapter (lavapipe in CI), got {}",
        r.adapter()
    );
    Some(r)
}

/// A `width × height` gather of `passes` passes without compensation or interleaving: the
/// GPU gathers every VPL at every pixel, so must the CPU image it is compared to.
pub fn settings(width: usize, height: usize, passes: u32) -> GatherSettings {
    GatherSettings {
        width,
        height,
        passes,
        compensate: false,
        interleave: 1,
        ..GatherSettings::default()
    }
}

/// The default walk of `scene` with `paths` light paths.
pub fn walk(scene: &Scene, paths: u32) -> VplSet {
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = paths;
    radiosity::walk(scene, &cfg).unwrap()
}
