//! One render's walk, clamp choice, culling and gather, repeated per batch with other seeds.

use super::record::ClampRecord;
use super::vpl_sampling::SamplingRecord;
use anyhow::Result;
use radiosity::convergence::shard::Shard;
use radiosity::gather::clamp_pilot::{ClampChoice, limit_clamp_share};
use radiosity::gather::{self, Gatherer};
use radiosity::vpl::bidirectional::{SelectionReport, SelectionSettings, select};
use radiosity::vpl::metropolis::{MetropolisReport, MetropolisSettings, metropolis};
use radiosity::vpl::reverse::{ReverseReport, ReverseSettings, reverse};
use radiosity::{Accumulation, RenderConfig, Scene, VplSet, WalkPlan};
use std::ops::Range;
use std::time::Instant;

/// The end of an open `--vpl-range A..` before the walk has counted the VPLs.
pub(super) const OPEN_END: usize = usize::MAX;

/// One render's walk, culling and gather, repeated per batch with other seeds; keeps the
/// totals the record reports.
pub(super) struct Renderer<'a> {
    pub(super) scene: &'a Scene,
    pub(super) config: &'a RenderConfig,
    pub(super) plan: &'a WalkPlan,
    pub(super) pool: &'a rayon::ThreadPool,
    pub(super) gatherer: Box<dyn Gatherer + Send>,
    pub(super) cull: Option<radiosity::vpl::cull::CullSettings>,
    pub(super) cull_report: Option<radiosity::vpl::cull::CullReport>,
    /// The largest share of the VPL light the clamp may remove (`None`: the bound as given).
    pub(super) clamp_limit: Option<f64>,
    /// The bound the first batch's pilot chose; later batches keep it, so that every batch
    /// estimates the same (clamped) image.
    pub(super) clamp_choice: Option<ClampChoice>,
    /// Keep walk candidates where the camera looks (`None`: the walk's VPLs as they are).
    pub(super) selection: Option<SelectionSettings>,
    /// The last batch's selection.
    pub(super) selection_report: Option<SelectionReport>,
    /// Sample the light paths with a Metropolis chain instead of the walk (`None`: the walk).
    pub(super) metropolis: Option<MetropolisSettings>,
    /// The last batch's chain.
    pub(super) metropolis_report: Option<MetropolisReport>,
    /// Add reverse VPLs (`None`: none).
    pub(super) reverse: Option<ReverseSettings>,
    /// The last batch's reverse VPLs.
    pub(super) reverse_report: Option<ReverseReport>,
    pub(super) t_walk: f64,
    pub(super) t_gather: f64,
    pub(super) vpl_count: usize,
    pub(super) depth_counts: Vec<u64>,
    /// The VPL range of the last render (an open range resolved).
    pub(super) range: Option<Range<usize>>,
    /// Render the part's range of the walk's VPLs, once the walk has counted them.
    pub(super) shard: Option<Shard>,
    /// Where to write the gathered VPLs (`--vpls-out`).
    pub(super) vpls_out: Option<std::path::PathBuf>,
    /// Total power of the gathered VPLs per channel, over all batches.
    pub(super) vpl_power: [f64; 3],
}

impl Renderer<'_> {
    /// One whole render (walk, clamp choice, culling, gather) with the walk and the gather
    /// seeded by `seed`.
    pub(super) fn render(
        &mut self,
        seed: u64,
        pb: &indicatif::ProgressBar,
    ) -> Result<Accumulation> {
        let mut config = self.config.clone();
        config.seed = seed;
        config.gather.seed = seed;
        let t1 = Instant::now();
        let (scene, plan) = (self.scene, self.plan);
        let mut vpls: VplSet = if let Some(m) = self.metropolis {
            let aspect = config.gather.width as f32 / config.gather.height as f32;
            let m = MetropolisSettings { seed, ..m };
            let (set, report) = self.pool.install(|| metropolis(scene, plan, aspect, &m))?;
            self.metropolis_report = Some(report);
            set
        } else {
            self.pool
                .install(|| radiosity::walk_planned(scene, &config, plan))?
        };
        if let Some(sel) = self.selection {
            vpls = self.select(&config, &vpls, SelectionSettings { seed, ..sel })?;
        }
        if let Some(rs) = self.reverse {
            let aspect = config.gather.width as f32 / config.gather.height as f32;
            let rs = ReverseSettings { seed, ..rs };
            let (set, report) = self.pool.install(|| reverse(scene, &vpls, aspect, &rs))?;
            self.reverse_report = Some(report);
            vpls = set;
        }
        // The pilot sees the whole VPL set (before culling and any VPL range), so every part
        // of a split render chooses the same bound.
        config.gather.clamp = self.clamp(&config, &vpls)?;
        if let Some(cs) = &self.cull {
            let cs = radiosity::vpl::cull::CullSettings {
                clamp: config.gather.clamp,
                ..*cs
            };
            let (v, r) = radiosity::vpl::cull::cull(scene, &vpls, &cs)?;
            self.cull_report = Some(r);
            vpls = v;
        }
        self.t_walk += t1.elapsed().as_secs_f64();
        if let Some(s) = self.shard {
            config.gather.vpl_range = Some(s.range(vpls.vpls.len()));
        } else if let Some(r) = &mut config.gather.vpl_range
            && r.end == OPEN_END
        {
            r.end = vpls.vpls.len().max(r.start);
        }
        self.range.clone_from(&config.gather.vpl_range);
        self.vpl_count += vpls.vpls.len();
        let p = super::vpl_export::power(&vpls);
        (0..3).for_each(|c| self.vpl_power[c] += p[c]);
        if let Some(path) = &self.vpls_out {
            super::vpl_export::write(path, &vpls)?;
        }
        self.depth_counts.clone_from(&vpls.depth_counts);
        let t2 = Instant::now();
        let g = self.gatherer.as_mut();
        let acc = self
            .pool
            .install(|| gather::run(g, scene, &vpls, &config.gather, &|n| pb.inc(n)))?;
        self.t_gather += t2.elapsed().as_secs_f64();
        Ok(acc)
    }

    /// The candidates' share that [`select`] keeps: as many draws as a walk of `1/K` of the
    /// paths would make VPLs.
    fn select(
        &mut self,
        config: &RenderConfig,
        candidates: &VplSet,
        s: SelectionSettings,
    ) -> Result<VplSet> {
        let draws = (candidates.vpls.len() / s.candidates as usize).max(1);
        let aspect = config.gather.width as f32 / config.gather.height as f32;
        let (kept, report) = self
            .pool
            .install(|| select(self.scene, candidates, draws, aspect, &s))?;
        self.selection_report = Some(report);
        Ok(kept)
    }

    /// The clamp bound to gather with: the configured one, raised by the pilot (on the first
    /// batch) where a share limit applies.
    fn clamp(&mut self, config: &RenderConfig, vpls: &VplSet) -> Result<Option<f32>> {
        let (Some(limit), Some(requested)) = (self.clamp_limit, config.gather.clamp) else {
            return Ok(config.gather.clamp);
        };
        if self.clamp_choice.is_none() {
            let (w, h) = (config.gather.width, config.gather.height);
            let choice = self
                .pool
                .install(|| limit_clamp_share(self.scene, vpls, w, h, requested, limit))?;
            self.clamp_choice = Some(choice);
        }
        Ok(self.clamp_choice.map(|c| c.clamp))
    }

    /// The record of how the VPLs were chosen (the last batch's selection or chain), if not
    /// by the standard walk.
    pub(super) fn sampling_record(&self) -> Option<SamplingRecord> {
        self.selection
            .zip(self.selection_report)
            .map(|(s, rep)| SamplingRecord::new(&s, &rep))
            .or_else(|| {
                self.metropolis
                    .zip(self.metropolis_report)
                    .map(|(m, rep)| SamplingRecord::chain(&m, &rep))
            })
    }

    /// The record of the reverse VPLs (the last batch's), if any were made.
    pub(super) fn reverse_record(&self) -> Option<super::vpl_sampling::ReverseRecord> {
        self.reverse
            .zip(self.reverse_report)
            .map(|(s, r)| super::vpl_sampling::ReverseRecord::new(&s, &r))
    }

    /// The record of the automatic clamp's choice, if it made one.
    pub(super) fn clamp_record(&self) -> Option<ClampRecord> {
        self.clamp_choice
            .zip(self.clamp_limit)
            .map(|(c, l)| ClampRecord::new(&c, l))
    }

    /// The bound the gather ran with.
    pub(super) fn clamp_used(&self) -> Option<f32> {
        match self.clamp_choice {
            Some(c) => Some(c.clamp),
            None => self.config.gather.clamp,
        }
    }
}

/// Share of the VPL light removed by the clamp above which a render warns: the compensation
/// adds it back, but with the noise of its paths.
pub(super) const CLAMP_WARN_SHARE: f64 = 0.10;

/// Warns on stderr when the clamp removed a large share of the VPL light: an explicit bound
/// beyond [`CLAMP_WARN_SHARE`], or the automatic one at twice its limit (the pilot missed).
pub(super) fn clamp_warning(r: &Renderer, acc: &Accumulation) {
    let share = acc.clamped_fraction();
    let (limit, advice) = match (r.clamp_limit, r.clamp_choice) {
        (Some(limit), Some(c)) => (
            2.0 * limit,
            format!(
                "the automatic bound {} was estimated to remove {:.1}%; give a larger --clamp",
                c.clamp,
                100.0 * c.share
            ),
        ),
        _ => (
            CLAMP_WARN_SHARE,
            "raise --clamp, or use --clamp auto (the default) to bound the share".to_string(),
        ),
    };
    if share > limit {
        eprintln!(
            "ir: warning: the clamp removed {:.1}% of the VPL light{}; {advice}",
            100.0 * share,
            if r.config.gather.compensate {
                " (the compensation adds it back, with the noise of its paths)"
            } else {
                " (lost: compensation is off)"
            }
        );
    }
}
