//! The read-back of the GPU gather: a ring of staging buffers into which the f32 running
//! sums are copied, and the folding of each copy into the f64 sums of the accumulation.
//!
//! A sum of many f32 additions drifts (each addition is rounded at the running sum's
//! precision), so the targets are copied out after a bounded number of draws and added on the
//! host in f64; with two staging buffers the GPU fills one while the host reads the other.

use super::device::{Context, gpu_err};
use crate::error::{Error, Result};
use glam::DVec3;
use std::sync::{Arc, Mutex};

/// Staging buffers for the folds in flight.
const RING: usize = 2;

/// The f64 sums the folds add into.
pub(super) struct Sums {
    /// Per pixel: VPL radiance (target 0, rgb).
    pub(super) light: Vec<DVec3>,
    /// Per pixel: emitted radiance (target 1, rgb).
    pub(super) emitted: Vec<DVec3>,
    /// Over the image: the clamped-away energy (target 0, a).
    pub(super) clamped: f64,
    /// Over the image: the shadow tests (target 1, a).
    pub(super) tests: f64,
}

/// Where the two RGBA f32 targets lie in a staging buffer: one plane after the other, rows
/// of `row_bytes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct FoldLayout {
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) row_bytes: usize,
    pub(super) plane: usize,
}

impl FoldLayout {
    /// The layout of a `width × height` image: `packed` for the compute fallback's storage
    /// buffer, else with rows padded to the texture-copy alignment.
    pub(super) fn new(width: usize, height: usize, packed: bool) -> Self {
        let tight = width * 16;
        let row_bytes = if packed {
            tight
        } else {
            tight.next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize)
        };
        Self {
            width,
            height,
            row_bytes,
            plane: row_bytes * height,
        }
    }

    /// Bytes of both planes.
    pub(super) fn bytes(&self) -> u64 {
        2 * self.plane as u64
    }

    /// Adds one copy of both targets into the f64 sums.
    pub(super) fn fold(&self, data: &[u8], sums: &mut Sums) {
        let texel = |plane: usize, x: usize, y: usize| {
            let o = plane * self.plane + y * self.row_bytes + x * 16;
            let f = |i: usize| {
                let b = &data[o + 4 * i..o + 4 * i + 4];
                f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            };
            [f(0), f(1), f(2), f(3)]
        };
        for y in 0..self.height {
            for x in 0..self.width {
                let p = y * self.width + x;
                let l = texel(0, x, y);
                sums.light[p] += DVec3::new(l[0], l[1], l[2]);
                sums.clamped += l[3];
                let e = texel(1, x, y);
                sums.emitted[p] += DVec3::new(e[0], e[1], e[2]);
                sums.tests += e[3];
            }
        }
    }
}

/// Where the running f32 sums live on the GPU.
pub(super) enum Source<'a> {
    /// The two accumulation targets (blended accumulation; the next camera pass clears them).
    Targets(&'a wgpu::Texture, &'a wgpu::Texture),
    /// The compute fallback's packed storage buffer (zeroed after the copy).
    Packed(&'a wgpu::Buffer),
}

impl Source<'_> {
    /// Encodes the copy of the sums into `staging`.
    fn encode_copy(&self, enc: &mut wgpu::CommandEncoder, staging: &wgpu::Buffer, l: &FoldLayout) {
        match *self {
            Source::Packed(sums) => {
                enc.copy_buffer_to_buffer(sums, 0, staging, 0, l.bytes());
                enc.clear_buffer(sums, 0, None);
            }
            Source::Targets(light, extra) => {
                for (i, t) in [light, extra].into_iter().enumerate() {
                    enc.copy_texture_to_buffer(
                        wgpu::TexelCopyTextureInfo {
                            texture: t,
                            mip_level: 0,
                            origin: wgpu::Origin3d::ZERO,
                            aspect: wgpu::TextureAspect::All,
                        },
                        wgpu::TexelCopyBufferInfo {
                            buffer: staging,
                            layout: wgpu::TexelCopyBufferLayout {
                                offset: (i * l.plane) as u64,
                                bytes_per_row: Some(l.row_bytes as u32),
                                rows_per_image: Some(l.height as u32),
                            },
                        },
                        wgpu::Extent3d {
                            width: l.width as u32,
                            height: l.height as u32,
                            depth_or_array_layers: 1,
                        },
                    );
                }
            }
        }
    }
}

/// A staging buffer and the state of its mapping.
struct Staging {
    buffer: wgpu::Buffer,
    /// The mapping's outcome, set by the map callback (`None`: not yet known). One cell per
    /// buffer, reset for every mapping, so that a fold allocates nothing on the host.
    state: Arc<Mutex<Option<bool>>>,
    /// Submission that wrote it, while a mapping is pending.
    pending: Option<wgpu::SubmissionIndex>,
}

impl Staging {
    /// Requests the mapping of the buffer written by submission `idx`.
    fn start_map(&mut self, idx: wgpu::SubmissionIndex) {
        if let Ok(mut s) = self.state.lock() {
            *s = None;
        }
        let cb = self.state.clone();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            if let Ok(mut s) = cb.lock() {
                *s = Some(r.is_ok());
            }
        });
        self.pending = Some(idx);
    }

    /// Waits for the fold in flight (if any) and adds it into `sums`.
    fn wait(&mut self, ctx: &Context, layout: &FoldLayout, sums: &mut Sums) -> Result<()> {
        let Some(idx) = self.pending.take() else {
            return Ok(());
        };
        let outcome = loop {
            if let Some(ok) = self.state.lock().ok().and_then(|s| *s) {
                break ok;
            }
            ctx.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(idx.clone()),
                    timeout: None,
                })
                .map_err(|e| gpu_err("waiting for the GPU", e))?;
            ctx.check()?;
        };
        if !outcome {
            return Err(Error::Gpu(format!(
                "mapping a readback buffer failed on {}",
                ctx.info
            )));
        }
        {
            let data = self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| gpu_err("reading back the accumulation", e))?;
            layout.fold(&data, sums);
        }
        self.buffer.unmap();
        Ok(())
    }
}

/// The ring of staging buffers and the f64 sums they are folded into.
pub(super) struct Readback {
    ring: [Staging; RING],
    next: usize,
    layout: FoldLayout,
    sums: Sums,
}

impl Readback {
    pub(super) fn new(device: &wgpu::Device, layout: FoldLayout) -> Self {
        let staging = || Staging {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ir fold"),
                size: layout.bytes(),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            state: Arc::new(Mutex::new(None)),
            pending: None,
        };
        let npix = layout.width * layout.height;
        Self {
            ring: std::array::from_fn(|_| staging()),
            next: 0,
            layout,
            sums: Sums {
                light: vec![DVec3::ZERO; npix],
                emitted: vec![DVec3::ZERO; npix],
                clamped: 0.0,
                tests: 0.0,
            },
        }
    }

    /// Ends `enc` with a copy of the running sums into the next staging buffer (first
    /// folding what that buffer still holds), submits it and requests the mapping.
    pub(super) fn fold(
        &mut self,
        ctx: &Context,
        mut enc: wgpu::CommandEncoder,
        src: &Source,
    ) -> Result<()> {
        let st = &mut self.ring[self.next];
        st.wait(ctx, &self.layout, &mut self.sums)?;
        src.encode_copy(&mut enc, &st.buffer, &self.layout);
        let idx = ctx.queue.submit([enc.finish()]);
        st.start_map(idx);
        self.next = (self.next + 1) % RING;
        Ok(())
    }

    /// Waits for every fold in flight (in ring order) and returns the sums.
    pub(super) fn finish(mut self, ctx: &Context) -> Result<Sums> {
        for st in &mut self.ring {
            st.wait(ctx, &self.layout, &mut self.sums)?;
        }
        Ok(self.sums)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sums(n: usize) -> Sums {
        Sums {
            light: vec![DVec3::ZERO; n],
            emitted: vec![DVec3::ZERO; n],
            clamped: 0.0,
            tests: 0.0,
        }
    }

    #[test]
    fn layouts_pad_texture_rows_only() {
        let packed = FoldLayout::new(5, 3, true);
        assert_eq!(
            (packed.row_bytes, packed.plane, packed.bytes()),
            (80, 240, 480)
        );
        let padded = FoldLayout::new(5, 3, false);
        assert_eq!(padded.row_bytes, 256);
        assert_eq!(padded.bytes(), 2 * 256 * 3);
        // A row of exactly the alignment is not padded further.
        assert_eq!(FoldLayout::new(16, 1, false).row_bytes, 256);
    }

    /// Writes texel `(x, y)` of `plane` with `v`.
    fn put(data: &mut [u8], l: &FoldLayout, plane: usize, x: usize, y: usize, v: [f32; 4]) {
        let o = plane * l.plane + y * l.row_bytes + x * 16;
        for (i, c) in v.iter().enumerate() {
            data[o + 4 * i..o + 4 * i + 4].copy_from_slice(&c.to_le_bytes());
        }
    }

    #[test]
    fn fold_reads_both_planes_and_skips_the_padding() {
        for packed in [true, false] {
            let l = FoldLayout::new(3, 2, packed);
            // Padding filled with garbage that must not be read.
            let mut data = vec![0xffu8; l.bytes() as usize];
            for y in 0..2 {
                for x in 0..3 {
                    let p = (y * 3 + x) as f32;
                    put(&mut data, &l, 0, x, y, [p, 2.0 * p, 0.5, 1.0]);
                    put(&mut data, &l, 1, x, y, [-p, 0.25, p * p, 3.0]);
                }
            }
            let mut s = sums(6);
            l.fold(&data, &mut s);
            l.fold(&data, &mut s);
            for p in 0..6 {
                let q = p as f64;
                assert_eq!(s.light[p], 2.0 * DVec3::new(q, 2.0 * q, 0.5));
                assert_eq!(s.emitted[p], 2.0 * DVec3::new(-q, 0.25, q * q));
            }
            assert_eq!((s.clamped, s.tests), (12.0, 36.0));
        }
    }

    #[test]
    fn folding_in_f64_keeps_what_f32_would_round_away() {
        // 2²⁴ + 1 is not an f32: folding two copies of 2²⁴ and one of 1 keeps the 1.
        let l = FoldLayout::new(1, 1, true);
        let mut big = vec![0u8; l.bytes() as usize];
        put(&mut big, &l, 0, 0, 0, [16_777_216.0, 0.0, 0.0, 0.0]);
        let mut one = vec![0u8; l.bytes() as usize];
        put(&mut one, &l, 0, 0, 0, [1.0, 0.0, 0.0, 0.0]);
        let mut s = sums(1);
        l.fold(&big, &mut s);
        l.fold(&one, &mut s);
        assert_eq!(s.light[0].x, 16_777_217.0);
        let f: f32 = 16_777_216.0;
        assert_eq!(f + 1.0, f);
    }
}
