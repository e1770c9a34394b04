//! The GPU gather on a device that cannot hold the render: a device below the limits the
//! gather needs, a render whose buffers or textures exceed the device's limits, and a render
//! over the memory budget are typed errors, found before anything is allocated, and the
//! renderer still works afterwards.
//!
//! The small devices are lavapipe (or whatever adapter there is) opened with lowered limits,
//! which the device then enforces. Where no adapter exists at all (outside CI) the tests
//! skip, saying so on stderr.

use crate::common::gpu::in_ci;
use radiosity::gpu::{GpuDevice, GpuSettings, wgpu};
use radiosity::{Error, GatherSettings, RenderConfig, VplSet, cornell_box};

/// A renderer with the adapter's limits changed by `adjust`, or `None` where there is no
/// adapter at all (outside CI).
fn renderer_with(adjust: impl Fn(&mut wgpu::Limits)) -> Option<Result<GpuDevice, Error>> {
    match GpuDevice::with_limits(wgpu::Backends::VULKAN | wgpu::Backends::GL, adjust) {
        Err(Error::GpuUnavailable(m)) => {
            assert!(!in_ci(), "CI=true but no GPU adapter exists ({m})");
            eprintln!("SKIPPED: no GPU adapter at all ({m})");
            None
        }
        r => Some(r),
    }
}

fn settings(width: usize, height: usize) -> GatherSettings {
    GatherSettings {
        width,
        height,
        passes: 2,
        compensate: false,
        interleave: 1,
        ..GatherSettings::default()
    }
}

fn walk(paths: u32) -> VplSet {
    let mut cfg = RenderConfig::default();
    cfg.walk.paths = paths;
    radiosity::walk(&cornell_box().unwrap(), &cfg).unwrap()
}

/// The limit a result failed on, with what was needed and what the device allows.
fn limit_of<T: std::fmt::Debug>(r: Result<T, Error>) -> (&'static str, u64, u64) {
    match r {
        Err(Error::GpuLimit {
            limit,
            needed,
            available,
            what,
        }) => {
            let msg = Error::GpuLimit {
                limit,
                needed,
                available,
                what,
            }
            .to_string();
            assert!(!msg.contains('\n'), "one line: {msg}");
            eprintln!("{msg}");
            (limit, needed, available)
        }
        other => panic!("expected a GPU limit error, got {other:?}"),
    }
}

#[test]
fn a_device_below_the_gathers_needs_is_refused_when_opened() {
    // The shading bind group holds four storage buffers.
    let Some(r) = renderer_with(|l| l.max_storage_buffers_per_shader_stage = 3) else {
        return;
    };
    assert_eq!(limit_of(r), ("max_storage_buffers_per_shader_stage", 4, 3));
    // Two Rgba32Float colour attachments.
    let Some(r) = renderer_with(|l| l.max_color_attachments = 1) else {
        return;
    };
    assert_eq!(limit_of(r), ("max_color_attachments", 2, 1));
    // More than the adapter has.
    let Some(adapter) = renderer_with(|_| {}) else {
        return;
    };
    let max = adapter.unwrap().limits().max_texture_dimension_2d;
    let Some(r) = renderer_with(|l| l.max_texture_dimension_2d = 2 * max) else {
        return;
    };
    assert_eq!(
        limit_of(r),
        (
            "max_texture_dimension_2d",
            2 * u64::from(max),
            u64::from(max)
        )
    );
}

#[test]
fn buffers_and_textures_over_the_device_limits_are_errors() {
    let scene = cornell_box().unwrap();
    let vpls = walk(64);
    // Without interleaving the VPL buffer holds the VPLs of positive power, 80 bytes each.
    let n = vpls
        .vpls
        .iter()
        .filter(|v| v.power != glam::Vec3::ZERO)
        .count() as u64;
    assert!(n > 64);
    // The VPL buffer over the storage binding limit.
    let binding = 80 * 64;
    let Some(r) = renderer_with(|l| l.max_storage_buffer_binding_size = binding) else {
        return;
    };
    let mut gpu = r.unwrap();
    let s = settings(16, 16);
    let g = GpuSettings::default();
    assert_eq!(
        limit_of(gpu.gather(&scene, &vpls, &s, &g)),
        ("max_storage_buffer_binding_size", 80 * n, binding)
    );
    // Still usable: 64 VPLs fit (with a fixed face: the pilot that chooses one gathers
    // more of them).
    let mut few = s.clone();
    few.vpl_range = Some(0..64);
    let fixed = GpuSettings {
        shadow_size: Some(256),
        ..GpuSettings::default()
    };
    let acc = gpu.gather(&scene, &vpls, &few, &fixed).unwrap();
    assert!(acc.image().is_finite());

    // The image wider than the texture limit (which still holds a 256² hemicube).
    let Some(r) = renderer_with(|l| l.max_texture_dimension_2d = 1024) else {
        return;
    };
    let mut gpu = r.unwrap();
    assert_eq!(
        limit_of(gpu.gather(&scene, &vpls, &settings(1025, 2), &g)),
        ("max_texture_dimension_2d", 1025, 1024)
    );
    // A hemicube face whose three faces' width exceeds it.
    let wide = GpuSettings {
        shadow_size: Some(342),
        ..GpuSettings::default()
    };
    assert_eq!(
        limit_of(gpu.gather(&scene, &vpls, &s, &wide)),
        ("max_texture_dimension_2d", 3 * 342, 1024)
    );

    // A read-back copy of the two targets (2 × 16 bytes a pixel, rows padded to 256 bytes)
    // over the buffer size limit.
    let Some(r) = renderer_with(|l| l.max_buffer_size = 1 << 16) else {
        return;
    };
    let mut gpu = r.unwrap();
    let (limit, needed, available) = limit_of(gpu.gather(&scene, &vpls, &settings(64, 64), &g));
    assert_eq!((limit, available), ("max_buffer_size", 1 << 16));
    assert_eq!(needed, 2 * 64 * 64 * 16);
}

#[test]
fn a_render_over_the_memory_budget_is_out_of_memory() {
    let Some(r) = renderer_with(|_| {}) else {
        return;
    };
    let mut gpu = r.unwrap();
    let scene = cornell_box().unwrap();
    let vpls = walk(64);
    let s = settings(64, 64);
    // The 64² image alone takes 64² × 36 bytes in targets and 2 × 2 × 64² × 16 in read-back
    // buffers: over 300 KiB, with a 256² atlas of up to 64 hemicubes on top.
    let tight = GpuSettings {
        memory_budget: Some(300 << 10),
        ..GpuSettings::default()
    };
    match gpu.gather(&scene, &vpls, &s, &tight) {
        Err(e @ Error::GpuOutOfMemory(_)) => {
            let msg = e.to_string();
            eprintln!("{msg}");
            assert!(!msg.contains('\n') && msg.contains("budget"), "{msg}");
        }
        other => panic!("expected out of memory, got {other:?}"),
    }
    // A budget of 1 GiB holds it, and gives the image of no budget.
    let roomy = GpuSettings {
        memory_budget: Some(1 << 30),
        ..GpuSettings::default()
    };
    let a = gpu.gather(&scene, &vpls, &s, &roomy).unwrap();
    let b = gpu
        .gather(&scene, &vpls, &s, &GpuSettings::default())
        .unwrap();
    assert_eq!(a.vpl_sum, b.vpl_sum);
}
