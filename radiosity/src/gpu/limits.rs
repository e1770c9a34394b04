//! What the GPU gather needs of a device: the limits below which it cannot run at all, the
//! sizes of one render's buffers and textures against the device's limits, and the mapping
//! of the device's allocation and validation errors onto the crate's error type.
//!
//! wgpu reports an oversized buffer or texture as a validation error on the device's error
//! sink, after the fact and in words meant for a developer; checking the sizes first turns
//! them into an [`Error::GpuLimit`] that names the limit, what needs it and by how much,
//! before anything is allocated.

use super::upload::{GpuVpl, Params};
use super::{GpuSettings, VERTEX_BYTES};
use crate::error::{Error, Result};

/// The device limits below which the GPU gather cannot run whatever the render: its bind
/// groups (four storage buffers, the atlas and its sampler, the uniform block), two
/// `Rgba32Float` colour attachments, the scene's vertex layout and the compute fallback's
/// 8 × 8 workgroups. Sizes that depend on the render are checked by [`Footprint::check`].
pub(super) fn needed() -> wgpu::Limits {
    wgpu::Limits {
        max_texture_dimension_1d: 1,
        max_texture_dimension_2d: 1,
        max_texture_dimension_3d: 1,
        max_texture_array_layers: 1,
        max_bind_groups: 1,
        max_bind_groups_plus_vertex_buffers: 2,
        max_bindings_per_bind_group: 7,
        max_storage_buffers_per_shader_stage: 4,
        max_sampled_textures_per_shader_stage: 2,
        max_samplers_per_shader_stage: 1,
        max_uniform_buffers_per_shader_stage: 1,
        max_uniform_buffer_binding_size: size_of::<Params>() as u64,
        max_storage_buffer_binding_size: 16,
        max_buffer_size: 16,
        max_vertex_buffers: 1,
        max_vertex_attributes: 4,
        max_vertex_buffer_array_stride: VERTEX_BYTES as u32,
        max_color_attachments: 2,
        max_color_attachment_bytes_per_sample: 32,
        max_compute_workgroup_size_x: 8,
        max_compute_workgroup_size_y: 8,
        max_compute_workgroup_size_z: 1,
        max_compute_invocations_per_workgroup: 64,
        max_compute_workgroups_per_dimension: 1,
        ..wgpu::Limits::downlevel_webgl2_defaults()
    }
}

/// The first limit of `needed` that `available` does not meet, as an [`Error::GpuLimit`]
/// for `what`.
pub(super) fn check_limits(
    needed: &wgpu::Limits,
    available: &wgpu::Limits,
    what: &str,
) -> Result<()> {
    let mut first = None;
    needed.check_limits_with_fail_fn(available, false, |limit, needed, available| {
        first.get_or_insert(Error::GpuLimit {
            limit,
            what: what.to_string(),
            needed,
            available,
        });
    });
    first.map_or(Ok(()), Err)
}

/// The sizes of one gather's buffers and textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Footprint {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) vpls: u64,
    pub(super) draws: u64,
    pub(super) cameras: u64,
    pub(super) one_plane: u64,
    pub(super) vertices: u64,
    pub(super) atlas: (u32, u32),
    /// Bytes of one read-back copy of both accumulation targets.
    pub(super) fold_bytes: u64,
    /// Whether the compute fallback keeps its sums in a storage buffer.
    pub(super) compute: bool,
}

impl Footprint {
    /// Checks every buffer and texture against the device's `limits`, then the total against
    /// [`GpuSettings::memory_budget`]. The storage buffers are bound whole, so each must fit
    /// `max_storage_buffer_binding_size` as well as `max_buffer_size`.
    pub(super) fn check(&self, limits: &wgpu::Limits, g: &GpuSettings) -> Result<()> {
        let over = |limit, what: &str, needed: u64, available: u64| {
            if needed > available {
                Err(Error::GpuLimit {
                    limit,
                    what: what.to_string(),
                    needed,
                    available,
                })
            } else {
                Ok(())
            }
        };
        let tex = u64::from(limits.max_texture_dimension_2d);
        over(
            "max_texture_dimension_2d",
            "the accumulation targets (the image)",
            u64::from(self.width.max(self.height)),
            tex,
        )?;
        over(
            "max_texture_dimension_2d",
            "the shadow atlas",
            u64::from(self.atlas.0.max(self.atlas.1)),
            tex,
        )?;
        let vpl_bytes = self.vpls.max(1) * size_of::<GpuVpl>() as u64;
        let storage = [
            ("the VPL buffer", vpl_bytes),
            ("the draw table", self.draws.max(1) * 16),
            ("the camera matrices", self.cameras.max(1) * 64),
            (
                "the per-pixel interleaving flags",
                self.one_plane.max(1) * 4,
            ),
            (
                "the compute accumulation's sums",
                if self.compute { self.fold_bytes } else { 16 },
            ),
        ];
        for (what, bytes) in storage {
            over(
                "max_storage_buffer_binding_size",
                what,
                bytes,
                limits.max_storage_buffer_binding_size,
            )?;
            over("max_buffer_size", what, bytes, limits.max_buffer_size)?;
        }
        let vertex_bytes = self.vertices * VERTEX_BYTES;
        over(
            "max_buffer_size",
            "the vertex buffer (the scene)",
            vertex_bytes,
            limits.max_buffer_size,
        )?;
        over(
            "max_buffer_size",
            "a read-back buffer (the image)",
            self.fold_bytes,
            limits.max_buffer_size,
        )?;
        over(
            "max_compute_workgroups_per_dimension",
            "the compute accumulation (the image)",
            u64::from(self.width.max(self.height).div_ceil(8)),
            if self.compute {
                u64::from(limits.max_compute_workgroups_per_dimension)
            } else {
                u64::MAX
            },
        )?;
        if let Some(budget) = g.memory_budget {
            let bytes = self.bytes();
            if bytes > budget {
                return Err(Error::GpuOutOfMemory(format!(
                    "the render needs {} of device memory (image {}×{}, shadow atlas {}×{}, {} \
                     VPLs), over the budget of {}",
                    mib(bytes),
                    self.width,
                    self.height,
                    self.atlas.0,
                    self.atlas.1,
                    self.vpls,
                    mib(budget)
                )));
            }
        }
        Ok(())
    }

    /// Device bytes of the gather: the uploads, two `Rgba32Float` targets and a depth
    /// buffer of the image, the `Depth32Float` atlas, the read-back ring of two copies and
    /// the compute fallback's sums.
    pub(super) fn bytes(&self) -> u64 {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let uploads = self.vpls * size_of::<GpuVpl>() as u64
            + self.draws * 16
            + self.cameras * 64
            + self.one_plane * 4
            + self.vertices * VERTEX_BYTES;
        let targets = pixels * (16 + 16 + 4);
        let atlas = u64::from(self.atlas.0) * u64::from(self.atlas.1) * 4;
        let sums = if self.compute { self.fold_bytes } else { 0 };
        uploads + targets + atlas + 2 * self.fold_bytes + sums
    }
}

/// `bytes` in MiB, for messages.
fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / f64::from(1 << 20))
}

/// The error a device error scope caught, as the crate's error: an allocation failure as
/// [`Error::GpuOutOfMemory`], anything else as [`Error::Gpu`].
pub(super) fn scope_error(what: &str, device: &str, e: &wgpu::Error) -> Error {
    match e {
        wgpu::Error::OutOfMemory { .. } => {
            Error::GpuOutOfMemory(format!("{what} failed on {device}: {e}"))
        }
        _ => Error::Gpu(format!("{what} failed on {device}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn footprint() -> Footprint {
        Footprint {
            width: 64,
            height: 48,
            vpls: 1000,
            draws: 100,
            cameras: 16,
            one_plane: 64 * 48,
            vertices: 100,
            atlas: (3 * 256 * 8, 256 * 8),
            fold_bytes: 2 * 64 * 48 * 16,
            compute: false,
        }
    }

    #[test]
    fn a_device_at_the_needed_limits_runs_the_gather() {
        let n = needed();
        assert!(check_limits(&n, &n, "the gather").is_ok());
        // Every real device's limits (the WebGPU defaults) are above them.
        assert!(check_limits(&n, &wgpu::Limits::default(), "the gather").is_ok());
        let fewer = wgpu::Limits {
            max_storage_buffers_per_shader_stage: 3,
            ..n.clone()
        };
        match check_limits(&n, &fewer, "the gather") {
            Err(Error::GpuLimit {
                limit,
                needed,
                available,
                ..
            }) => {
                assert_eq!(limit, "max_storage_buffers_per_shader_stage");
                assert_eq!((needed, available), (4, 3));
            }
            other => panic!("expected a limit error, got {other:?}"),
        }
    }

    #[test]
    fn each_size_is_checked_against_its_limit() {
        let f = footprint();
        let g = GpuSettings::default();
        let roomy = wgpu::Limits::default();
        assert!(f.check(&roomy, &g).is_ok());
        let vpl_bytes = 1000 * size_of::<GpuVpl>() as u64;
        for (limits, want, needed) in [
            (
                wgpu::Limits {
                    max_storage_buffer_binding_size: vpl_bytes - 1,
                    ..roomy.clone()
                },
                "max_storage_buffer_binding_size",
                vpl_bytes,
            ),
            (
                wgpu::Limits {
                    max_texture_dimension_2d: 63,
                    ..roomy.clone()
                },
                "max_texture_dimension_2d",
                64,
            ),
            (
                wgpu::Limits {
                    max_buffer_size: f.fold_bytes - 1,
                    ..roomy.clone()
                },
                "max_buffer_size",
                f.fold_bytes,
            ),
        ] {
            match f.check(&limits, &g) {
                Err(Error::GpuLimit {
                    limit, needed: n, ..
                }) => {
                    assert_eq!((limit, n), (want, needed));
                }
                other => panic!("expected {want}, got {other:?}"),
            }
        }
        // The memory budget: exactly the footprint passes, one byte less does not.
        let exact = GpuSettings {
            memory_budget: Some(f.bytes()),
            ..g.clone()
        };
        assert!(f.check(&roomy, &exact).is_ok());
        let short = GpuSettings {
            memory_budget: Some(f.bytes() - 1),
            ..g
        };
        assert!(matches!(
            f.check(&roomy, &short),
            Err(Error::GpuOutOfMemory(_))
        ));
    }

    #[test]
    fn an_allocation_failure_is_out_of_memory() {
        let oom = wgpu::Error::OutOfMemory {
            source: "vkAllocateMemory".into(),
        };
        assert!(matches!(
            scope_error("creating the targets", "lavapipe", &oom),
            Error::GpuOutOfMemory(_)
        ));
        let invalid = wgpu::Error::Validation {
            source: "bad".into(),
            description: "a texture too large".into(),
        };
        assert!(matches!(
            scope_error("creating the targets", "lavapipe", &invalid),
            Error::Gpu(_)
        ));
    }
}
