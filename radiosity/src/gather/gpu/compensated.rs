//! The GPU gather with the clamp's bias compensation and the specular chains: the GPU sums
//! the VPLs at the camera's first hits (shadow maps, [`GpuGather`]) while the CPU computes the
//! rest of the same pixels concurrently — the Kollig–Keller compensation, with the camera
//! rays, interleaving subsets and filter of the CPU gatherer the scene needs
//! ([`crate::gather::cpu_for`]; BRDF-sampled paths on a glossy scene), and with mirrors or
//! glass the light past the camera chains' specular bounces, the luminaires' mirror images and
//! the caustic photons — and the two accumulations are added.
//!
//! A rasteriser sees only first hits: on a mirror or glass pixel it shades nothing (their
//! triangles have no diffuse part or lobe), and the CPU's chain adds what lies beyond. The
//! chains are a few rays per pixel and pass, plus one VPL sum at the end of every camera chain
//! that meets a mirror or glass and the caustic photons' lookups: few points where little of the
//! scene is specular, about as many as the first hits where a large mirror faces the camera.
//!
//! The compensation adds back the light the clamp removed: `∫ f·L·(G − min(G, b))`, by short
//! cosine-sampled paths from each camera hit that recurse only where the clamp acts. Both
//! parts are linear in the pixel sums and use the same sub-pixel offsets, subsets and
//! geometry-aware filter weights, so their sum is the compensated render; the compensation's
//! rays need a ray tracer, which the CPU has, while the VPL sum is what the GPU's rasteriser
//! does best. On a real GPU the two overlap; on a software rasteriser (lavapipe) they compete
//! for the same cores, and [`Gatherer::part_times`] tells how long each took.

use crate::error::Result;
use crate::gather::gpu::GpuGather;
use crate::gather::{
    Accumulation, Capabilities, GatherSettings, Gatherer, Job, Materials, PartSettings, Progress,
    gather_beyond_first_hits,
};
use std::time::Instant;

/// [`GpuGather`] plus the CPU's share (compensation, specular chains), run concurrently.
///
/// ```no_run
/// use radiosity::gather;
/// use radiosity::gather::gpu::compensated::GpuCompensatedGather;
/// use radiosity::gather::gpu::GpuGather;
/// use radiosity::{RenderConfig, cornell_box, walk};
/// let scene = cornell_box()?;
/// let cfg = RenderConfig::default(); // compensation on
/// let vpls = walk(&scene, &cfg)?;
/// let mut g = GpuCompensatedGather::new(GpuGather::new(Default::default())?);
/// let acc = gather::run(&mut g, &scene, &vpls, &cfg.gather, &|_| {})?;
/// assert!(acc.compensated_fraction() > 0.9);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub struct GpuCompensatedGather {
    /// The GPU part.
    pub gpu: GpuGather,
    /// Seconds of the last gather: GPU part, CPU compensation, both together (wall).
    times: Option<(f64, f64, f64)>,
}

impl GpuCompensatedGather {
    /// Wraps a GPU gatherer.
    pub fn new(gpu: GpuGather) -> Self {
        Self { gpu, times: None }
    }
}

impl Gatherer for GpuCompensatedGather {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            compensation: true,
            // The CPU's share follows the mirror and glass chains.
            materials: Materials::All,
            ..self.gpu.capabilities()
        }
    }

    fn device(&self) -> Option<String> {
        self.gpu.device()
    }

    fn part_times(&self) -> Vec<(&'static str, f64)> {
        self.times.map_or_else(Vec::new, |(g, c, w)| {
            vec![("gpu_gather", g), ("cpu_share", c), ("both", w)]
        })
    }

    fn choices(&self) -> Vec<(&'static str, serde_json::Value)> {
        self.gpu.choices()
    }

    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation> {
        let compensating = job.settings.compensate && job.settings.clamp.is_some();
        // With mirrors or glass the CPU also gathers the light past the camera chains'
        // specular bounces, compensation or not.
        let cpu_share = compensating || job.scene.has_specular();
        let gpu_settings = GatherSettings {
            compensate: false,
            ..job.settings.clone()
        };
        let gpu_job = Job {
            settings: &gpu_settings,
            ..job.clone()
        };
        let gpu = &mut self.gpu;
        let t0 = Instant::now();
        let ((vpls, t_gpu), comp) = rayon::join(
            || {
                let t = Instant::now();
                (
                    gpu.gather_first_hits(&gpu_job, progress),
                    t.elapsed().as_secs_f64(),
                )
            },
            || {
                cpu_share.then(|| {
                    let t = Instant::now();
                    (
                        gather_beyond_first_hits(job, &|_| {}),
                        t.elapsed().as_secs_f64(),
                    )
                })
            },
        );
        let wall = t0.elapsed().as_secs_f64();
        let mut acc = vpls?;
        let t_comp = match comp {
            Some((c, t)) => {
                let c = c?;
                for (a, b) in acc.vpl_sum.iter_mut().zip(&c.vpl_sum) {
                    *a += *b;
                }
                for (a, b) in acc.emitted_sum.iter_mut().zip(&c.emitted_sum) {
                    *a += *b;
                }
                acc.kept_energy += c.kept_energy;
                acc.clamped_energy += c.clamped_energy;
                acc.compensated_energy += c.compensated_energy;
                acc.shadow_rays += c.shadow_rays;
                t
            }
            None => 0.0,
        };
        acc.settings = Some(PartSettings::of(job.settings));
        self.times = Some((t_gpu, t_comp, wall));
        Ok(acc)
    }
}
