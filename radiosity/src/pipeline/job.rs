//! A render checked and planned ([`RenderJob::new`]: nothing has run, its memory is known),
//! then run ([`RenderJob::run`]) into a [`Render`]: the accumulation and the record.

use crate::RenderConfig;
use crate::error::{Error, Result};
use crate::gather::clamp_pilot::DEFAULT_CLAMP_SHARE;
use crate::gather::gpu::GpuGather;
use crate::gather::gpu::compensated::GpuCompensatedGather;
use crate::gather::{self, Accumulation, Gatherer, TreeGather};
use crate::gpu::GpuSettings;
use crate::lighttree::LightTree;
use crate::pipeline::batch::Batches;
use crate::pipeline::memory::gather_bytes;
use crate::pipeline::record::{
    ClampRecord, CullRecord, RenderRecord, ReverseRecord, SamplingRecord, SettingsRecord,
    TargetRecord, Times, TreeRecord,
};
use crate::pipeline::settings::{Backend, GatherMethod, RenderSettings, VplSampling};
use crate::pipeline::target::render_to_target;
use crate::reference::metrics::luminaire_mask;
use crate::scene::Scene;
use crate::vpl::{VplSet, WalkPlan};

/// Where a render reports what it is doing. Every method but [`RenderProgress::rows`] does
/// nothing by default; `()` ignores everything.
pub trait RenderProgress: Sync {
    /// `n` more image rows of the current gather are done (from any thread).
    fn rows(&self, n: u64);

    /// The gather runs on the device `name` (a GPU adapter), before it starts.
    fn device(&self, name: &str) {
        let _ = name;
    }

    /// A setting the gatherer does not have was turned off, or the walk is the direct light
    /// only (one sentence each), before the gather starts.
    fn note(&self, note: &str) {
        let _ = note;
    }

    /// Batch `batch` (from 0) of an error target is done; the estimated relative RMSE of the
    /// mean so far (infinite after the first).
    fn batch(&self, batch: u32, estimate: f64) {
        let _ = (batch, estimate);
    }
}

impl RenderProgress for () {
    fn rows(&self, _: u64) {}
}

/// A finished render.
pub struct Render {
    /// The accumulated light (the mean of the batches of an error target).
    pub accumulation: Accumulation,
    /// What ran and what it cost.
    pub record: RenderRecord,
    /// Warnings about the result (a clamp that removed much light, an unmet target), one
    /// sentence each.
    pub warnings: Vec<String>,
    /// The gathered VPLs, where [`RenderSettings::keep_vpls`] asked for them.
    pub vpls: Option<VplSet>,
    /// The mean cut size of every pixel, for a tree gather.
    pub cut_sizes: Option<Vec<f32>>,
}

/// A render whose settings are checked and whose walk is planned; nothing has run.
pub struct RenderJob<'a> {
    scene: &'a Scene,
    settings: RenderSettings,
    /// The walk and gather settings with the clamp to start from.
    config: RenderConfig,
    /// The walk that makes the VPLs (the selection's candidate walk).
    plan: WalkPlan,
    /// The most VPLs the render can make.
    planned_vpls: u64,
}

impl<'a> RenderJob<'a> {
    /// Checks `settings` against `scene` and plans the walk.
    pub fn new(scene: &'a Scene, settings: &RenderSettings) -> Result<Self> {
        settings.check()?;
        let config = settings.config.clone();
        let plan = WalkPlan::new(scene, &settings.sampling.candidate_walk(&config.walk)?)?;
        let planned_vpls = settings
            .sampling
            .planned_vpls(scene, &config.walk, &plan)?
            .saturating_add(settings.reverse.map_or(0, |r| u64::from(r.count)));
        let mut job = Self {
            scene,
            settings: settings.clone(),
            config,
            plan,
            planned_vpls,
        };
        if settings.auto_clamp {
            job.config.gather.clamp = Some(
                settings
                    .gather
                    .auto_clamp(planned_vpls, job.config.gather.passes),
            );
        }
        Ok(job)
    }

    /// The estimated peak memory of the render in bytes: the image buffers, the VPLs and,
    /// for a tree gather, the light trees.
    pub fn memory_bytes(&self) -> u64 {
        let g = &self.config.gather;
        gather_bytes(g.width, g.height, self.planned_vpls).saturating_add(self.tree_bytes())
    }

    fn tree_bytes(&self) -> u64 {
        match self.settings.gather {
            GatherMethod::Brute => 0,
            GatherMethod::Tree { .. } => LightTree::planned_bytes(self.planned_vpls as usize),
        }
    }

    /// What [`Self::memory_bytes`] covers, for a message.
    pub fn memory_description(&self) -> String {
        let g = &self.config.gather;
        format!(
            "a {}×{} render of {} VPLs{}",
            g.width,
            g.height,
            self.planned_vpls,
            if self.tree_bytes() > 0 {
                " with its light trees"
            } else {
                ""
            }
        )
    }

    /// The most VPLs the render can make.
    pub fn planned_vpls(&self) -> u64 {
        self.planned_vpls
    }

    /// Runs the render in the current rayon thread pool.
    pub fn run(self, progress: &dyn RenderProgress) -> Result<Render> {
        let mut gatherer = gatherer(&self.settings, self.scene)?;
        self.run_with(gatherer.as_mut(), progress)
    }

    /// [`Self::run`] with `gatherer`, which must be the one of the settings' method and
    /// backend: a caller that renders many times on one GPU keeps its device this way.
    pub fn run_with(
        self,
        gatherer: &mut dyn Gatherer,
        progress: &dyn RenderProgress,
    ) -> Result<Render> {
        let Self {
            scene,
            settings: s,
            mut config,
            plan,
            ..
        } = self;
        let adapter = gatherer.device();
        if let Some(d) = &adapter {
            progress.device(d);
        }
        let fitted = gather::fit(gatherer, scene, &config.gather)?;
        for note in &fitted.notes {
            progress.note(note);
        }
        if let Some(note) = crate::vpl::walk::direct_only_note(&plan, &s.config.walk) {
            progress.note(&note);
        }
        config.gather = fitted.settings;
        let mut settings_record = settings_record(&s, scene, gatherer, adapter, &config, &plan);
        let mut b = Batches {
            scene,
            settings: &s,
            config,
            plan: &plan,
            gatherer,
            clamp_limit: s.auto_clamp.then_some(DEFAULT_CLAMP_SHARE),
            clamp_choice: None,
            selection: None,
            metropolis: None,
            reverse: None,
            cull: None,
            t_walk: 0.0,
            t_gather: 0.0,
            vpl_count: 0,
            depth_counts: Vec::new(),
            range: None,
            vpl_power: [0.0; 3],
            kept: None,
        };
        let mut warnings = Vec::new();
        let (seed, gather_seed) = (s.config.seed, s.config.gather.seed);
        let rows = |n| progress.rows(n);
        let (accumulation, target) = match &s.target {
            None => (b.render(seed, gather_seed, &rows)?, None),
            Some(ts) => {
                let g = &b.config.gather;
                let mask = luminaire_mask(scene, g.width, g.height, 1)?;
                // Batch 0 is the plain render; the others are further scramblings of the walk
                // and of the jitter, both seeded alike.
                let out = render_to_target(
                    ts,
                    Some(&mask),
                    |k| {
                        let (w, g) = match k {
                            0 => (seed, gather_seed),
                            k => {
                                let s = seed.wrapping_add(k.wrapping_mul(0x9e37_79b9_7f4a_7c15));
                                (s, s)
                            }
                        };
                        b.render(w, g, &rows)
                    },
                    &|k, e| progress.batch(k, e),
                )?;
                let record = TargetRecord {
                    target_relative_rmse: ts.target,
                    met: out.met,
                    batches: out.batches,
                    paths_per_batch: b.config.walk.paths,
                    estimated_relative_rmse: out.estimate(),
                    estimates: out.estimates.clone(),
                    vpls_total: b.vpl_count,
                    estimate_covers: "variance between independent batches, outside the luminaire and its 1-px border; not the clamp bias or the interleaving filter's blur",
                };
                warnings.extend(record.unmet());
                (out.mean, Some(record))
            }
        };
        settings_record.clamp = b.clamp_used();
        warnings.extend(clamp_warning(&b, &accumulation));
        let record = render_record(&s, scene, settings_record, &b, &accumulation, target);
        Ok(Render {
            cut_sizes: b.gatherer.pixel_cut_sizes().map(<[f32]>::to_vec),
            vpls: b.kept,
            accumulation,
            record,
            warnings,
        })
    }
}

/// The gatherer of the settings' method and backend for `scene`.
fn gatherer(s: &RenderSettings, scene: &Scene) -> Result<Box<dyn Gatherer + Send>> {
    Ok(match (s.gather, s.backend) {
        (GatherMethod::Brute, Backend::Cpu) => gather::cpu_for(scene),
        (GatherMethod::Brute, Backend::Gpu { shadow_face }) => {
            Box::new(GpuCompensatedGather::new(GpuGather::new(GpuSettings {
                shadow_size: shadow_face,
                ..Default::default()
            })?))
        }
        (GatherMethod::Tree { method, shading }, Backend::Cpu) => {
            Box::new(TreeGather::with_shading(method, shading))
        }
        (GatherMethod::Tree { .. }, Backend::Gpu { .. }) => {
            return Err(Error::InvalidSetting {
                name: "gather",
                reason: format!("{} runs on the CPU only", s.gather.name()),
            });
        }
    })
}

/// The settings part of the record, as the render runs them (`config` fitted to the
/// gatherer; the clamp is the requested one until the pilot has chosen).
fn settings_record(
    s: &RenderSettings,
    scene: &Scene,
    gatherer: &dyn Gatherer,
    adapter: Option<String>,
    config: &RenderConfig,
    plan: &WalkPlan,
) -> SettingsRecord {
    SettingsRecord {
        scene: String::new(),
        camera: scene.camera().into(),
        backend: s.backend.name(),
        gatherer: gatherer.name(),
        gather_method: s.gather.name(),
        adapter,
        width: config.gather.width,
        height: config.gather.height,
        paths: config.walk.paths,
        bounces: config.walk.max_bounces,
        absorption: plan.absorption,
        sequence: config.sequence.name(),
        clamp: config.gather.clamp,
        aa: config.gather.aa.name(),
        passes: config.gather.passes,
        interleave: config.gather.interleave,
        compensation: config.gather.compensate,
        seed: config.seed,
    }
}

/// The record of the finished batches `b` whose result is `acc`.
fn render_record(
    s: &RenderSettings,
    scene: &Scene,
    settings: SettingsRecord,
    b: &Batches,
    acc: &Accumulation,
    target: Option<TargetRecord>,
) -> RenderRecord {
    let threads = rayon::current_num_threads();
    let vpl_sampling = match s.sampling {
        VplSampling::Standard => None,
        VplSampling::Bidirectional(sel) => b.selection.map(|r| SamplingRecord::selection(&sel, &r)),
        VplSampling::Metropolis(m) => b.metropolis.map(|r| SamplingRecord::chain(&m, &r)),
    };
    let lightcuts = match (s.gather, b.gatherer.tree_stats()) {
        (GatherMethod::Tree { method, shading }, Some(stats)) => Some(TreeRecord::new(
            &method,
            shading,
            stats,
            acc.shadow_rays,
            acc.width * acc.height,
        )),
        _ => None,
    };
    RenderRecord {
        settings,
        triangles: scene.triangle_count(),
        vpl_count: b.vpl_count,
        vpl_power: b.vpl_power,
        depth_counts: b.depth_counts.clone(),
        vpl_range: b.range.as_ref().map(|r| [r.start, r.end]),
        threads,
        time_s: Times {
            walk: b.t_walk,
            gather: b.t_gather,
            ..Times::default()
        },
        clamped_energy_fraction: acc.clamped_fraction(),
        compensated_energy_fraction: acc.compensated_fraction(),
        vpl_sampling,
        reverse_vpls: s
            .reverse
            .zip(b.reverse)
            .map(|(rs, r)| ReverseRecord::new(&rs, &r)),
        clamp_pilot: b
            .clamp_choice
            .zip(b.clamp_limit)
            .map(|(c, l)| ClampRecord::new(&c, l)),
        shadow_rays: acc.shadow_rays,
        ns_per_vpl_pixel: b.t_gather * 1e9 * threads as f64
            / (b.vpl_count.max(1) as f64 * (acc.width * acc.height) as f64),
        target,
        cull: b.cull.as_ref().map(CullRecord::from),
        lightcuts,
        gather_parts_s: b.gatherer.part_times().into_iter().collect(),
        gatherer_choices: b.gatherer.choices().into_iter().collect(),
    }
}

/// Share of the VPL light removed by an explicit clamp above which a render warns: the
/// compensation adds it back, but with the noise of its paths.
pub const CLAMP_WARN_SHARE: f64 = 0.10;

/// A warning when the clamp removed a large share of the VPL light: an explicit bound beyond
/// [`CLAMP_WARN_SHARE`], or the automatic one at twice its limit (the pilot missed).
fn clamp_warning(b: &Batches, acc: &Accumulation) -> Option<String> {
    let share = acc.clamped_fraction();
    let (limit, advice) = match (b.clamp_limit, b.clamp_choice) {
        (Some(limit), Some(c)) => (
            2.0 * limit,
            format!(
                "the automatic bound {} was estimated to remove {:.1}%; give a larger clamp bound",
                c.clamp,
                100.0 * c.share
            ),
        ),
        _ => (
            CLAMP_WARN_SHARE,
            "raise the clamp bound, or use the automatic clamp (the default) to bound the share"
                .to_string(),
        ),
    };
    (share > limit).then(|| {
        format!(
            "the clamp removed {:.1}% of the VPL light{}; {advice}",
            100.0 * share,
            if b.config.gather.compensate {
                " (the compensation adds it back, with the noise of its paths)"
            } else {
                " (lost: compensation is off)"
            }
        )
    })
}
