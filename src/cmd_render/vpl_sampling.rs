//! `--vpl-sampling`: Keller's walk as it is, light-path candidates kept by their estimated
//! contribution to what the camera sees (`radiosity::vpl::bidirectional`), or light paths sampled by a
//! Metropolis chain in proportion to it (`radiosity::vpl::metropolis`), and what the record says.

use anyhow::{Result, bail};
use radiosity::vpl::bidirectional::{SelectionReport, SelectionSettings};
use radiosity::vpl::metropolis::{MetropolisReport, MetropolisSettings};
use radiosity::vpl::reverse::{ReverseReport, ReverseSettings};
use serde::Serialize;

/// How the walk's VPLs are chosen.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum VplSamplingMethod {
    /// Keller's quasi-random walk from the luminaires.
    Standard,
    /// --candidates times the paths, then as many VPLs as the standard walk makes, drawn in
    /// proportion to their light on camera-visible points (Segovia et al. 2006's selection);
    /// unbiased.
    Bidirectional,
    /// Light paths sampled by a Metropolis–Hastings chain in proportion to their light on
    /// camera-visible points (Segovia et al. 2007), reweighted to the standard walk's
    /// expectation.
    Metropolis,
}

/// The checked VPL-sampling choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Sampling {
    /// Keller's walk.
    Standard,
    /// Walk candidates kept where the camera looks.
    Bidirectional(SelectionSettings),
    /// The Metropolis chain.
    Metropolis(MetropolisSettings),
}

impl Sampling {
    /// The selection settings, for the bidirectional method.
    pub(super) fn selection(&self) -> Option<SelectionSettings> {
        match self {
            Sampling::Bidirectional(s) => Some(*s),
            _ => None,
        }
    }

    /// The chain's settings, for the Metropolis method.
    pub(super) fn metropolis(&self) -> Option<MetropolisSettings> {
        match self {
            Sampling::Metropolis(m) => Some(*m),
            _ => None,
        }
    }

    /// The most VPLs the render can make, for the memory pre-check: the walk's `plan`, or for
    /// Metropolis about as many VPLs per stored path as per walk path (Russian roulette by ρ̄).
    pub(super) fn planned_vpls(
        &self,
        scene: &radiosity::Scene,
        walk: &radiosity::WalkSettings,
        plan: &radiosity::WalkPlan,
    ) -> Result<u64> {
        Ok(match self.metropolis() {
            Some(m) => {
                let chain = radiosity::WalkSettings {
                    paths: m.chain_length.saturating_add(1),
                    ..*walk
                };
                radiosity::WalkPlan::new(scene, &chain)?.max_vpls()
            }
            None => plan.max_vpls(),
        })
    }
}

/// The VPL-sampling options of `ir render`.
#[derive(clap::Args, Debug, Clone)]
pub struct VplSamplingArgs {
    /// Where the VPLs come from: standard (Keller's walk), bidirectional (walk candidates
    /// kept where the camera looks) or metropolis (light paths sampled where the camera looks).
    #[arg(long, value_enum, default_value = "standard")]
    pub vpl_sampling: VplSamplingMethod,
    /// Bidirectional: candidates per kept VPL, in 1..=64 [default: 16].
    #[arg(long, value_name = "K")]
    pub candidates: Option<u32>,
    /// Bidirectional: share of the draws made uniformly over the candidates, in (0, 1]
    /// (keeps the estimate unbiased where the importance misses light) [default: 0.2].
    #[arg(long, value_name = "F")]
    pub uniform_share: Option<f64>,
    /// Bidirectional and metropolis: side of the jittered grid of camera rays the importance is measured
    /// on, in 1..=256 [default: 8 for bidirectional, 16 for metropolis and --reverse-vpls].
    #[arg(long, value_name = "N")]
    pub camera_grid: Option<u32>,
    /// Metropolis: steps of the chain (each stores at most one light path), in
    /// 1..=16777216 [default: --paths].
    #[arg(long, value_name = "S")]
    pub chain_length: Option<u32>,
    /// Metropolis: probability of a large step (an independent uniform path), in (0, 1]
    /// [default: 0.3].
    #[arg(long, value_name = "P")]
    pub large_step: Option<f64>,
    /// Metropolis: largest small-step perturbation of a primary-sample coordinate, in
    /// (0, 0.5] (Kelemen et al. 2002) [default: 0.015625].
    #[arg(long, value_name = "S")]
    pub mutation_size: Option<f64>,
    /// Standard and bidirectional: also make up to K reverse VPLs, the second vertices of
    /// camera paths lit by shadow rays to the light paths' VPLs (Segovia et al. 2006), sharing
    /// the reflected light with the walk's VPLs (Lambertian scenes only).
    #[arg(long, value_name = "K")]
    pub reverse_vpls: Option<u32>,
    /// With --reverse-vpls: light-path VPLs each reverse VPL is connected to, in 1..=4096
    /// [default: 64].
    #[arg(long, value_name = "C", requires = "reverse_vpls")]
    pub reverse_connections: Option<u32>,
    /// Also write the VPLs the gather received (after the selection or the chain, and any
    /// culling) to this CSV: position, normal, RGB power, depth and light path, one row each.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "target_rmse")]
    pub vpls_out: Option<std::path::PathBuf>,
}

impl VplSamplingArgs {
    /// The checked choice; `paths` is `--paths`, the chain length's default. Refuses a
    /// method's flags without that method.
    pub(super) fn settings(&self, paths: u32) -> Result<Sampling> {
        let method = self.vpl_sampling;
        let selection_flags = self.candidates.is_some() || self.uniform_share.is_some();
        let chain_flags = self.chain_length.is_some()
            || self.large_step.is_some()
            || self.mutation_size.is_some();
        if selection_flags && method != VplSamplingMethod::Bidirectional {
            bail!("--candidates and --uniform-share need --vpl-sampling bidirectional");
        }
        if chain_flags && method != VplSamplingMethod::Metropolis {
            bail!(
                "--chain-length, --large-step and --mutation-size need --vpl-sampling metropolis"
            );
        }
        if self.camera_grid.is_some()
            && method == VplSamplingMethod::Standard
            && self.reverse_vpls.is_none()
        {
            bail!(
                "--camera-grid needs --vpl-sampling bidirectional or metropolis, or --reverse-vpls"
            );
        }
        match method {
            VplSamplingMethod::Standard => Ok(Sampling::Standard),
            VplSamplingMethod::Bidirectional => {
                let d = SelectionSettings::default();
                let s = SelectionSettings {
                    candidates: self.candidates.unwrap_or(d.candidates),
                    uniform: self.uniform_share.unwrap_or(d.uniform),
                    grid: self.camera_grid.unwrap_or(d.grid),
                    seed: 0,
                };
                s.check()?;
                Ok(Sampling::Bidirectional(s))
            }
            VplSamplingMethod::Metropolis => {
                let d = MetropolisSettings::default();
                let m = MetropolisSettings {
                    chain_length: self.chain_length.unwrap_or(paths),
                    large_step: self.large_step.unwrap_or(d.large_step),
                    mutation_size: self.mutation_size.unwrap_or(d.mutation_size),
                    grid: self.camera_grid.unwrap_or(d.grid),
                    ..d
                };
                m.check()?;
                Ok(Sampling::Metropolis(m))
            }
        }
    }
}

impl VplSamplingArgs {
    /// The checked reverse-VPL settings, if asked for (not with Metropolis).
    pub(super) fn reverse(&self) -> Result<Option<ReverseSettings>> {
        let Some(count) = self.reverse_vpls else {
            return Ok(None);
        };
        if self.vpl_sampling == VplSamplingMethod::Metropolis {
            bail!("--reverse-vpls needs --vpl-sampling standard or bidirectional");
        }
        let d = ReverseSettings::default();
        let r = ReverseSettings {
            count,
            connections: self.reverse_connections.unwrap_or(d.connections),
            grid: self.camera_grid.unwrap_or(d.grid),
            candidates: match self.vpl_sampling {
                VplSamplingMethod::Bidirectional => self
                    .candidates
                    .unwrap_or(SelectionSettings::default().candidates),
                _ => 1,
            },
            seed: 0,
        };
        r.check()?;
        Ok(Some(r))
    }
}

/// The record of the reverse VPLs (the last batch's).
#[derive(Serialize)]
pub(super) struct ReverseRecord {
    pub(super) requested: u32,
    pub(super) connections: usize,
    pub(super) camera_grid: u32,
    pub(super) camera_points: usize,
    pub(super) paths_per_point: usize,
    /// Reverse VPLs in the gathered set.
    pub(super) reverse_vpls: usize,
    /// The walk's reflected-VPL density the weights use, per m².
    pub(super) walk_density: f64,
    /// The reverse VPLs' share of the gathered set's power.
    pub(super) power_share: f64,
    /// Their share of the reflected (depth ≥ 1) power.
    pub(super) reflected_power_share: f64,
}

impl ReverseRecord {
    /// The record of reverse VPLs made with settings `s` (report `r`).
    pub(super) fn new(s: &ReverseSettings, r: &ReverseReport) -> Self {
        Self {
            requested: s.count,
            connections: r.connections,
            camera_grid: s.grid,
            camera_points: r.camera_points,
            paths_per_point: r.paths_per_point,
            reverse_vpls: r.reverse_vpls,
            walk_density: r.walk_density,
            power_share: r.reverse_power_share,
            reflected_power_share: r.reflected_power_share,
        }
    }
}

/// The walk that makes the VPLs (with a selection, its candidates): `K` times the paths.
pub(super) fn candidate_walk(
    config: &radiosity::RenderConfig,
    selection: Option<SelectionSettings>,
) -> Result<radiosity::WalkSettings> {
    let Some(s) = selection else {
        return Ok(config.walk);
    };
    let Some(paths) = config.walk.paths.checked_mul(s.candidates) else {
        bail!(
            "--paths {} × --candidates {} is more paths than a walk can make",
            config.walk.paths,
            s.candidates
        );
    };
    Ok(radiosity::WalkSettings {
        paths,
        ..config.walk
    })
}

/// The `vpl_sampling` part of the record.
#[derive(Serialize)]
#[serde(untagged)]
pub(super) enum SamplingRecord {
    /// The bidirectional selection.
    Bidirectional(SelectionRecord),
    /// The Metropolis chain.
    Metropolis(MetropolisRecord),
}

/// The record of a bidirectional selection.
#[derive(Serialize)]
pub(super) struct SelectionRecord {
    pub(super) method: &'static str,
    pub(super) candidates_per_vpl: u32,
    pub(super) uniform_share: f64,
    pub(super) camera_grid: u32,
    pub(super) camera_points: usize,
    pub(super) candidates: usize,
    pub(super) draws: usize,
    pub(super) kept: usize,
    /// Share of the candidates whose light reaches a camera-visible grid point.
    pub(super) candidates_reaching_camera: f64,
    /// Share of the draws that went to such candidates.
    pub(super) kept_reaching_camera: f64,
}

/// The record of a Metropolis chain (the last batch's).
#[derive(Serialize)]
pub(super) struct MetropolisRecord {
    pub(super) method: &'static str,
    pub(super) chain_length: usize,
    pub(super) large_step: f64,
    pub(super) mutation_size: f64,
    pub(super) camera_grid: u32,
    pub(super) camera_points: usize,
    /// Share of the proposals accepted.
    pub(super) acceptance_rate: f64,
    /// The estimate of `b = E_uniform[f]`, the target's normalisation.
    pub(super) normalisation: f64,
    /// Uniform paths it was estimated from (the pilot and the large steps).
    pub(super) normalisation_samples: usize,
    pub(super) pilot_paths: usize,
    /// Light paths stored (chain states and weighted rejected proposals).
    pub(super) paths: usize,
    pub(super) vpls: usize,
    /// Share of the VPLs whose light reaches a camera-visible grid point.
    pub(super) vpls_reaching_camera: f64,
}

impl SamplingRecord {
    /// The record of a selection with settings `s` (the last batch's report).
    pub(super) fn new(s: &SelectionSettings, r: &SelectionReport) -> Self {
        Self::Bidirectional(SelectionRecord {
            method: "bidirectional",
            candidates_per_vpl: s.candidates,
            uniform_share: s.uniform,
            camera_grid: s.grid,
            camera_points: r.camera_points,
            candidates: r.candidates,
            draws: r.draws,
            kept: r.kept,
            candidates_reaching_camera: r.candidates_reaching,
            kept_reaching_camera: r.kept_reaching,
        })
    }

    /// The record of a chain with settings `m` (the last batch's report).
    pub(super) fn chain(m: &MetropolisSettings, r: &MetropolisReport) -> Self {
        Self::Metropolis(MetropolisRecord {
            method: "metropolis",
            chain_length: r.chain_length,
            large_step: m.large_step,
            mutation_size: m.mutation_size,
            camera_grid: m.grid,
            camera_points: r.camera_points,
            acceptance_rate: r.acceptance,
            normalisation: r.normalisation,
            normalisation_samples: r.normalisation_samples,
            pilot_paths: r.pilot,
            paths: r.paths,
            vpls: r.vpls,
            vpls_reaching_camera: r.vpls_reaching,
        })
    }
}
