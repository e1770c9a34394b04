//! One batch of a render: the VPLs (walk or chain, selection, reverse VPLs), the clamp the
//! pilot chooses, culling, the part of the VPL list, and the gather — repeated per batch
//! of an error target with other seeds, keeping the totals the record reports.

use crate::RenderConfig;
use crate::error::Result;
use crate::gather::clamp_pilot::{ClampChoice, limit_clamp_share};
use crate::gather::{self, Accumulation, Gatherer};
use crate::pipeline::settings::{RenderSettings, VplSampling};
use crate::scene::Scene;
use crate::vpl::bidirectional::{SelectionReport, SelectionSettings, select};
use crate::vpl::cull::{CullReport, cull};
use crate::vpl::metropolis::{MetropolisReport, MetropolisSettings, metropolis};
use crate::vpl::reverse::{ReverseReport, ReverseSettings, reverse};
use crate::vpl::{VplSet, WalkPlan, walk_planned};
use std::ops::Range;
use std::time::Instant;

/// The end of an open VPL range (`a..`) before the walk has counted the VPLs.
pub const OPEN_END: usize = usize::MAX;

/// What every batch shares, and the totals and last reports of the batches so far.
pub(super) struct Batches<'a, 'g> {
    pub(super) scene: &'a Scene,
    pub(super) settings: &'a RenderSettings,
    /// The walk and gather settings, fitted to the gatherer, with the clamp to start from.
    pub(super) config: RenderConfig,
    pub(super) plan: &'a WalkPlan,
    pub(super) gatherer: &'g mut dyn Gatherer,
    /// The largest share of the VPL light the clamp may remove (`None`: the bound as given).
    pub(super) clamp_limit: Option<f64>,
    /// The bound the first batch's pilot chose; later batches keep it, so that every batch
    /// estimates the same (clamped) image.
    pub(super) clamp_choice: Option<ClampChoice>,
    pub(super) selection: Option<SelectionReport>,
    pub(super) metropolis: Option<MetropolisReport>,
    pub(super) reverse: Option<ReverseReport>,
    pub(super) cull: Option<CullReport>,
    pub(super) t_walk: f64,
    pub(super) t_gather: f64,
    pub(super) vpl_count: usize,
    pub(super) depth_counts: Vec<u64>,
    /// The VPL range of the last batch (an open range resolved).
    pub(super) range: Option<Range<usize>>,
    /// Total power of the gathered VPLs per channel, over all batches.
    pub(super) vpl_power: [f64; 3],
    /// The last batch's VPLs, where the settings keep them.
    pub(super) kept: Option<VplSet>,
}

impl Batches<'_, '_> {
    /// One whole batch (VPLs, clamp choice, culling, gather) with the VPLs seeded by `seed`
    /// and the gather's jitter by `gather_seed`.
    pub(super) fn render(
        &mut self,
        seed: u64,
        gather_seed: u64,
        rows: gather::Progress,
    ) -> Result<Accumulation> {
        let mut config = self.config.clone();
        config.seed = seed;
        config.gather.seed = gather_seed;
        let t1 = Instant::now();
        let (scene, plan, s) = (self.scene, self.plan, self.settings);
        let aspect = config.gather.width as f32 / config.gather.height as f32;
        let mut vpls: VplSet = match s.sampling {
            VplSampling::Metropolis(m) => {
                let m = MetropolisSettings { seed, ..m };
                let (set, report) = metropolis(scene, plan, aspect, &m)?;
                self.metropolis = Some(report);
                set
            }
            _ => walk_planned(scene, &config, plan)?,
        };
        if let VplSampling::Bidirectional(sel) = s.sampling {
            let sel = SelectionSettings { seed, ..sel };
            // As many draws as a walk of 1/K of the paths would make VPLs.
            let draws = (vpls.vpls.len() / sel.candidates as usize).max(1);
            let (kept, report) = select(scene, &vpls, draws, aspect, &sel)?;
            self.selection = Some(report);
            vpls = kept;
        }
        if let Some(rs) = s.reverse {
            let rs = ReverseSettings {
                candidates: s.sampling.candidates(),
                seed,
                ..rs
            };
            let (set, report) = reverse(scene, &vpls, aspect, &rs)?;
            self.reverse = Some(report);
            vpls = set;
        }
        // The pilot sees the whole VPL set (before culling and any VPL range), so every part
        // of a split render chooses the same bound.
        config.gather.clamp = self.clamp(&config, &vpls)?;
        if let Some(c) = &s.cull {
            let secondary = config.gather.compensate || scene.has_specular();
            let (v, r) = cull(scene, &vpls, &c.settings(secondary, config.gather.clamp))?;
            self.cull = Some(r);
            vpls = v;
        }
        self.t_walk += t1.elapsed().as_secs_f64();
        if let Some(shard) = s.shard {
            config.gather.vpl_range = Some(shard.range(vpls.vpls.len()));
        } else if let Some(r) = &mut config.gather.vpl_range
            && r.end == OPEN_END
        {
            r.end = vpls.vpls.len().max(r.start);
        }
        self.range.clone_from(&config.gather.vpl_range);
        self.vpl_count += vpls.vpls.len();
        let p = vpls.power();
        (0..3).for_each(|c| self.vpl_power[c] += p[c]);
        self.depth_counts.clone_from(&vpls.depth_counts);
        let t2 = Instant::now();
        let acc = gather::run(self.gatherer, scene, &vpls, &config.gather, rows)?;
        self.t_gather += t2.elapsed().as_secs_f64();
        if s.keep_vpls {
            self.kept = Some(vpls);
        }
        Ok(acc)
    }

    /// The clamp bound to gather with: the configured one, raised by the pilot (on the first
    /// batch) where a share limit applies.
    fn clamp(&mut self, config: &RenderConfig, vpls: &VplSet) -> Result<Option<f32>> {
        let (Some(limit), Some(requested)) = (self.clamp_limit, config.gather.clamp) else {
            return Ok(config.gather.clamp);
        };
        if self.clamp_choice.is_none() {
            let (w, h) = (config.gather.width, config.gather.height);
            self.clamp_choice = Some(limit_clamp_share(self.scene, vpls, w, h, requested, limit)?);
        }
        Ok(self.clamp_choice.map(|c| c.clamp))
    }

    /// The bound the gather ran with.
    pub(super) fn clamp_used(&self) -> Option<f32> {
        match self.clamp_choice {
            Some(c) => Some(c.clamp),
            None => self.config.gather.clamp,
        }
    }
}
