//! Study 4: error against wall time, Instant Radiosity against the path tracer, on the
//! Cornell box or the two rooms ([`StudyScene`]).

use super::cache::{ReferenceKey, study_reference};
use super::scene::StudyScene;
use super::{errors, mean_radiance, nominal_vpls};
use crate::convergence::Row;
use crate::convergence::parts::{PartRows, UnitRows};
use crate::error::{Error, Result};
use crate::gather::gpu::GpuGather;
use crate::gather::gpu::compensated::GpuCompensatedGather;
use crate::gather::{Gatherer, TreeMethod, TreeShading};
use crate::image::Image;
use crate::lighttree::CutSettings;
use crate::pipeline::{Backend, GatherMethod, RenderJob, RenderSettings, VplSampling};
use crate::reference::{ReferenceImage, ReferenceSettings, path_trace};
use crate::scene::Scene;
use crate::shard::Shard;
use crate::vpl::bidirectional::SelectionSettings;
use crate::vpl::metropolis::MetropolisSettings;
use crate::{RenderConfig, WalkSettings};
use sampling::SequenceKind;
use std::path::Path;
use std::time::Instant;

/// Study 4: error against wall time, Instant Radiosity (CPU) at growing path counts against
/// the path tracer at growing samples per pixel, on the same image.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeStudy {
    /// The scene, which also decides the second error measure ([`StudyScene::mask`]).
    pub scene: StudyScene,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Light-path counts of the Instant Radiosity renders.
    pub paths: Vec<u32>,
    /// Samples per pixel of the path-traced renders.
    pub spp: Vec<u32>,
    /// Walk sequence of Instant Radiosity.
    pub sequence: SequenceKind,
    /// Samples per pixel of the reference (must be far above the largest of `spp`).
    pub reference_spp: u32,
    /// Base seed (the reference uses another seed than the path-traced renders it judges).
    pub seed: u64,
    /// Light-path counts of Instant Radiosity on the wgpu backend (series `ir-gpu`; empty:
    /// none), with the defaults of `ir render --backend gpu` (interleaved, the CPU's
    /// compensation concurrent with the GPU gather); the device is created once, before the
    /// first timed render.
    pub gpu_paths: Vec<u32>,
    /// Light-path counts of Instant Radiosity with the light-tree gatherers (series
    /// `ir-lightcuts` and `ir-stochastic`, shading surfaces over 16 passes, at their default
    /// error threshold, cut size and clamp, [`crate::gather::TreeShading::clamp`]; empty:
    /// none). They are meant for many VPLs, so
    /// their counts may reach past `paths`.
    pub tree_paths: Vec<u32>,
    /// Light-path counts of Instant Radiosity with the VPLs sampled where the camera looks
    /// (series `ir-bidirectional`: the selection from `K`× the walk's candidates, `K` the
    /// selection's default, and `ir-metropolis`: a Metropolis chain of as many steps as
    /// paths; each at its default parameters, gathered as the `ir-cpu` series is; empty:
    /// none).
    pub sampling_paths: Vec<u32>,
}

/// Camera rays per pixel (passes) of the tree series: shading surfaces, 16 rays resolve the
/// edges nearly as well as 64 at half the time (their compensation rays cost cuts).
const TREE_PASSES: u32 = 16;

/// The sampled series: the bidirectional selection and the Metropolis chain, each at its
/// defaults as `ir render --vpl-sampling` runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SampledSeries {
    Bidirectional,
    Metropolis,
}

impl SampledSeries {
    const ALL: [SampledSeries; 2] = [SampledSeries::Bidirectional, SampledSeries::Metropolis];

    fn name(self) -> &'static str {
        match self {
            SampledSeries::Bidirectional => "ir-bidirectional",
            SampledSeries::Metropolis => "ir-metropolis",
        }
    }

    /// The sampling at `paths` light paths: the chain takes as many steps as the walk has
    /// paths (the default of `ir render --chain-length`).
    fn sampling(self, paths: u32) -> VplSampling {
        match self {
            SampledSeries::Bidirectional => {
                VplSampling::Bidirectional(SelectionSettings::default())
            }
            SampledSeries::Metropolis => VplSampling::Metropolis(MetropolisSettings {
                chain_length: paths,
                ..MetropolisSettings::default()
            }),
        }
    }
}

/// One timed render of the study: a work unit.
#[derive(Clone, Copy, Debug)]
enum Job {
    /// Keller's walk and the brute-force CPU gather, at these paths.
    Cpu(u32),
    /// Keller's walk and the GPU gather.
    Gpu(u32),
    /// Keller's walk and a light-tree gather.
    Tree(&'static str, TreeMethod, u32),
    /// Sampled VPLs (bidirectional or Metropolis) and the brute-force CPU gather.
    Sampled(SampledSeries, u32),
    /// The path tracer at these samples per pixel.
    PathTracer(u32),
}

impl TimeStudy {
    /// The reduced study: the Cornell box at 48×48, IR with 16 … 4096 paths, the path tracer
    /// at 1 … 256 spp, a 4096-spp reference (its noise is subtracted from the errors, see the
    /// module docs).
    pub fn quick() -> Self {
        Self {
            scene: StudyScene::Cornell,
            width: 48,
            height: 48,
            paths: vec![16, 64, 256, 1024, 4096],
            spp: vec![1, 4, 16, 64, 256],
            sequence: crate::DEFAULT_SEQUENCE,
            reference_spp: 4096,
            seed: 1,
            gpu_paths: Vec::new(),
            tree_paths: Vec::new(),
            sampling_paths: Vec::new(),
        }
    }

    /// The full study: 256×256, IR with 16 … 16384 paths, the path tracer at
    /// 1 … 1024 spp, an 8192-spp reference (about 1 % relative noise, which the error
    /// subtracts; computed once, then cached).
    pub fn full() -> Self {
        Self {
            width: 256,
            height: 256,
            paths: vec![16, 64, 256, 1024, 4096, 16384],
            spp: vec![1, 4, 16, 64, 256, 1024],
            reference_spp: 8192,
            ..Self::quick()
        }
    }

    /// Checks the settings without running anything (what [`TimeStudy::run`] checks first).
    pub fn check(&self) -> Result<()> {
        crate::scene::camera::check_resolution(self.width, self.height)?;
        if self.paths.contains(&0)
            || self.gpu_paths.contains(&0)
            || self.tree_paths.contains(&0)
            || self.spp.contains(&0)
            || self.reference_spp == 0
        {
            return Err(Error::InvalidSetting {
                name: "paths",
                reason: "path and sample counts must be positive".into(),
            });
        }
        if self.sampling_paths.contains(&0) {
            return Err(Error::InvalidSetting {
                name: "sampling-paths",
                reason: "the light-path counts of the sampled series must be positive".into(),
            });
        }
        if !self.sampling_paths.is_empty() {
            let scene = self.scene.load()?;
            for &p in &self.sampling_paths {
                for s in SampledSeries::ALL {
                    RenderJob::new(&scene, &self.settings(&scene, Job::Sampled(s, p))?)?;
                }
            }
        }
        Ok(())
    }

    /// Runs the study; rows have sequence `ir-cpu` (n = VPLs) or `path-tracer` (n = spp), and
    /// those of the optional series (`ir-gpu`, `ir-lightcuts`, `ir-stochastic`,
    /// `ir-bidirectional`, `ir-metropolis`: n = the nominal VPLs of Keller's walk at their
    /// path count), cases `all` and [`StudyScene::mask_case`], and the wall time of the whole
    /// render on all cores.
    pub fn run(&self, cache: Option<&Path>) -> Result<Vec<Row>> {
        Ok(self.run_shard(cache, Shard::WHOLE, true)?.into_rows())
    }

    /// The key the study's reference is cached under. Its seed differs from the judged
    /// renders', so its noise is independent of theirs.
    fn reference_key(&self) -> ReferenceKey<'static> {
        ReferenceKey {
            scene: self.scene.name(),
            width: self.width,
            height: self.height,
            spp: self.reference_spp,
            seed: self.seed ^ 0x5eed,
        }
    }

    /// The study's reference, from `cache` or path-traced (and then cached there).
    pub fn reference(&self, cache: Option<&Path>) -> Result<ReferenceImage> {
        self.check()?;
        super::reference(&self.scene.load()?, &self.reference_key(), cache)
    }

    /// The work units in order: the `ir-cpu` path counts, then the `ir-gpu` ones, the
    /// `ir-lightcuts` and `ir-stochastic` ones, the `ir-bidirectional` and `ir-metropolis`
    /// ones, then the path tracer's sample counts.
    fn jobs(&self) -> Vec<Job> {
        let trees = [
            ("ir-lightcuts", TreeMethod::Lightcut(CutSettings::default())),
            (
                "ir-stochastic",
                TreeMethod::Stochastic {
                    samples: crate::gather::DEFAULT_STOCHASTIC_SAMPLES,
                },
            ),
        ];
        let mut jobs: Vec<Job> = self.paths.iter().map(|&p| Job::Cpu(p)).collect();
        jobs.extend(self.gpu_paths.iter().map(|&p| Job::Gpu(p)));
        for (series, method) in trees {
            jobs.extend(
                self.tree_paths
                    .iter()
                    .map(|&p| Job::Tree(series, method, p)),
            );
        }
        for s in SampledSeries::ALL {
            jobs.extend(self.sampling_paths.iter().map(|&p| Job::Sampled(s, p)));
        }
        jobs.extend(self.spp.iter().map(|&n| Job::PathTracer(n)));
        jobs
    }

    /// Runs part `shard` of the study: the work units are the renders, in the order of
    /// `jobs`. Without `compute_reference` the reference must be in `cache` already. The
    /// wall times are those of whatever else the machine runs meanwhile: parts sharing a
    /// machine slow each other.
    pub fn run_shard(
        &self,
        cache: Option<&Path>,
        shard: Shard,
        compute_reference: bool,
    ) -> Result<PartRows> {
        self.check()?;
        let scene = self.scene.load()?;
        let r = study_reference(&scene, &self.reference_key(), cache, compute_reference)?;
        let mask = self.scene.mask(&scene, self.width, self.height)?;
        let jobs = self.jobs();
        let mut device = None;
        let mut units = Vec::new();
        for (unit, &job) in jobs.iter().enumerate() {
            if !shard.contains(unit) {
                continue;
            }
            let (series, n, image, wall_s) = self.render(&scene, job, &mut device)?;
            let rows = self.rows(&r, &mask, series, n, &image, wall_s)?;
            units.push(UnitRows { unit, rows });
        }
        Ok(PartRows {
            units_total: jobs.len(),
            units,
        })
    }

    /// The render settings of every IR series: the defaults at this size and seed.
    fn config(&self, paths: u32) -> RenderConfig {
        let mut cfg = RenderConfig {
            sequence: self.sequence,
            seed: self.seed,
            ..RenderConfig::default()
        };
        cfg.walk = WalkSettings {
            paths,
            ..WalkSettings::default()
        };
        cfg.gather.width = self.width;
        cfg.gather.height = self.height;
        cfg.gather.seed = self.seed;
        cfg
    }

    /// The render settings of an Instant Radiosity work unit: `ir render`'s defaults at this
    /// size, sequence and seed, with the unit's backend, gather or VPL sampling — and the
    /// clamp at the bound its method starts from ([`GatherMethod::auto_clamp`]) without the
    /// pilot that may raise it, so that every series estimates an image of the same clamp
    /// rule at every path count. The tree series shade surfaces over [`TREE_PASSES`].
    fn settings(&self, scene: &Scene, job: Job) -> Result<RenderSettings> {
        let paths = match job {
            Job::Cpu(p) | Job::Gpu(p) | Job::Tree(_, _, p) | Job::Sampled(_, p) => p,
            Job::PathTracer(_) => 0,
        };
        let mut s = RenderSettings::plain(self.config(paths));
        match job {
            Job::Gpu(_) => s.backend = Backend::Gpu { shadow_face: None },
            Job::Tree(_, method, _) => {
                s.config.gather.passes = TREE_PASSES;
                s.gather = GatherMethod::Tree {
                    method,
                    shading: TreeShading::Surfaces,
                };
            }
            Job::Sampled(series, p) => s.sampling = series.sampling(p),
            Job::Cpu(_) | Job::PathTracer(_) => {}
        }
        let nominal = nominal_vpls(scene, paths)?;
        s.config.gather.clamp = Some(s.gather.auto_clamp(nominal, s.config.gather.passes));
        Ok(s)
    }

    /// One work unit: its series, `n`, image and wall time. The GPU device is created on the
    /// first GPU unit, before its timer starts.
    fn render(
        &self,
        scene: &Scene,
        job: Job,
        device: &mut Option<GpuCompensatedGather>,
    ) -> Result<(&'static str, u64, Image, f64)> {
        let (series, paths) = match job {
            Job::Cpu(p) => ("ir-cpu", p),
            Job::Gpu(p) => ("ir-gpu", p),
            Job::Tree(series, _, p) => (series, p),
            Job::Sampled(s, p) => (s.name(), p),
            Job::PathTracer(spp) => {
                let t = Instant::now();
                let settings = ReferenceSettings {
                    width: self.width,
                    height: self.height,
                    spp,
                    seed: self.seed,
                    ..ReferenceSettings::default()
                };
                let pt = path_trace(scene, &settings, &|_| {})?;
                return Ok((
                    "path-tracer",
                    u64::from(spp),
                    pt.mean,
                    t.elapsed().as_secs_f64(),
                ));
            }
        };
        let gpu: Option<&mut dyn Gatherer> = match job {
            Job::Gpu(_) => Some(match device {
                Some(d) => d,
                None => device.insert(GpuCompensatedGather::new(GpuGather::new(
                    Default::default(),
                )?)),
            }),
            _ => None,
        };
        let settings = self.settings(scene, job)?;
        let t = Instant::now();
        let run = RenderJob::new(scene, &settings)?;
        let out = match gpu {
            Some(g) => run.run_with(g, &())?,
            None => run.run(&())?,
        };
        let wall_s = t.elapsed().as_secs_f64();
        Ok((
            series,
            nominal_vpls(scene, paths)?,
            out.accumulation.image(),
            wall_s,
        ))
    }

    /// The rows of one render: its error over all pixels and over the scene's mask.
    fn rows(
        &self,
        r: &ReferenceImage,
        mask: &[bool],
        series: &str,
        n: u64,
        image: &Image,
        wall_s: f64,
    ) -> Result<Vec<Row>> {
        let [all, masked] = errors(image, r, mask)?;
        Ok([("all", all), (self.scene.mask_case(), masked)]
            .into_iter()
            .map(|(case, error)| Row {
                study: "time".into(),
                case: case.into(),
                dims: 0,
                sequence: series.into(),
                n,
                rep: 0,
                seed: self.seed,
                estimate: mean_radiance(image),
                exact: mean_radiance(&r.mean),
                error,
                wall_s,
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one row of `series` in `case`: (error, n, estimate).
    fn row(rows: &[Row], series: &str, case: &str) -> (f64, u64, f64) {
        let r: Vec<&Row> = rows
            .iter()
            .filter(|r| r.sequence == series && r.case == case)
            .collect();
        assert_eq!(r.len(), 1, "{series} {case}");
        (r[0].error, r[0].n, r[0].estimate)
    }

    #[test]
    fn the_tree_series_estimate_the_same_image_as_the_brute_force_series() {
        // Lightcuts bound each cluster by 2 % of the pixel's estimate and stochastic
        // lightcuts are unbiased for the brute-force sum, so at the same VPLs both land
        // near the brute-force error, and all three image means near the reference's (the
        // walk's and the interleaving's noise in one 24² render is about 1 %); a tree gather
        // that dropped or doubled light would not.
        let study = TimeStudy {
            width: 24,
            height: 24,
            paths: vec![1024],
            spp: vec![2],
            reference_spp: 256,
            tree_paths: vec![1024],
            ..TimeStudy::quick()
        };
        let rows = study.run(None).unwrap();
        let (brute, n, mean) = row(&rows, "ir-cpu", "masked");
        let exact = rows
            .iter()
            .find(|r| r.case == "masked")
            .map(|r| r.exact)
            .unwrap();
        assert!(
            (mean / exact - 1.0).abs() < 0.02,
            "brute force: mean {mean} against the reference's {exact}"
        );
        for seq in ["ir-lightcuts", "ir-stochastic"] {
            let (e, m, mu) = row(&rows, seq, "masked");
            assert_eq!(m, n, "{seq}: the same nominal VPLs");
            eprintln!(
                "{seq}: mean {mu}, error {e}; brute force {mean}, {brute}; reference {exact}"
            );
            assert!(
                (mu / exact - 1.0).abs() < 0.02,
                "{seq}: mean {mu} against the reference's {exact}"
            );
            assert!(e < brute + 0.05, "{seq}: {e} against brute force {brute}");
        }
        let (pt, ..) = row(&rows, "path-tracer", "masked");
        assert!(brute < pt, "{brute} against the 2-spp path tracer's {pt}");
    }
    #[test]
    fn the_sampled_series_estimate_the_walks_image_on_the_two_rooms() {
        // The selection and the chain keep the standard walk's expectation (their weights
        // undo how much more often a VPL is drawn), so over seeds the image means of
        // `ir-bidirectional` and `ir-metropolis` agree with `ir-cpu`'s at equal paths. The
        // tolerance is 4 standard errors of the paired differences over the seeds. Measured:
        // mean differences +0.9 % and −0.5 % of the walk's mean, standard errors 1.9 % and
        // 4.4 % (Metropolis's normalisation is estimated per chain), so the tolerances are
        // about 8 % and 18 %, and the chain's VPLs with 1.25 times their power fail it; the
        // standard error is bounded too, so the check keeps that power.
        let seeds = 1..=8u64;
        let mut diffs: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        let mut means = Vec::new();
        for seed in seeds {
            let study = TimeStudy {
                scene: StudyScene::TwoRooms,
                width: 16,
                height: 16,
                paths: vec![1024],
                spp: vec![1],
                reference_spp: 64,
                sampling_paths: vec![1024],
                seed,
                ..TimeStudy::quick()
            };
            let rows = study.run(None).unwrap();
            // Two cases for each of the four renders.
            assert_eq!(rows.len(), 8);
            let (_, n, walk) = row(&rows, "ir-cpu", "all");
            means.push(walk);
            for (k, series) in ["ir-bidirectional", "ir-metropolis"].iter().enumerate() {
                let (e, m, mean) = row(&rows, series, "all");
                let (e_a, m_a, _) = row(&rows, series, "room-a");
                assert_eq!((m, m_a), (n, n), "{series}: the walk's nominal VPLs");
                // (With a 64-spp reference the debiased error can be 0: its noise is larger.)
                assert!(e >= 0.0 && e_a >= 0.0 && (e + e_a).is_finite(), "{series}");
                diffs[k].push(mean - walk);
            }
        }
        let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let walk = avg(&means);
        for (series, d) in ["ir-bidirectional", "ir-metropolis"].iter().zip(&diffs) {
            let m = avg(d);
            let var = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (d.len() - 1) as f64;
            let se = (var / d.len() as f64).sqrt();
            assert!(se < 0.06 * walk, "{series}: standard error {se} of {walk}");
            assert!(
                m.abs() < 4.0 * se,
                "{series}: mean {} against the walk's {walk} (standard error {se})",
                walk + m
            );
        }
    }
}
