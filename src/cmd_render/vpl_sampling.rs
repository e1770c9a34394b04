//! `--vpl-sampling`: Keller's walk as it is, light-path candidates kept by their estimated
//! contribution to what the camera sees ([`radiosity::vpl::bidirectional`]), or light paths
//! sampled by a Metropolis chain in proportion to it ([`radiosity::vpl::metropolis`]), as
//! [`VplSampling`]; and `--reverse-vpls`.

use anyhow::{Result, bail};
use radiosity::pipeline::VplSampling;
use radiosity::vpl::bidirectional::SelectionSettings;
use radiosity::vpl::metropolis::MetropolisSettings;
use radiosity::vpl::reverse::ReverseSettings;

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
    pub(super) fn settings(&self, paths: u32) -> Result<VplSampling> {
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
            VplSamplingMethod::Standard => Ok(VplSampling::Standard),
            VplSamplingMethod::Bidirectional => {
                let d = SelectionSettings::default();
                let s = SelectionSettings {
                    candidates: self.candidates.unwrap_or(d.candidates),
                    uniform: self.uniform_share.unwrap_or(d.uniform),
                    grid: self.camera_grid.unwrap_or(d.grid),
                    seed: 0,
                };
                Ok(VplSampling::Bidirectional(s))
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
                Ok(VplSampling::Metropolis(m))
            }
        }
    }
}

impl VplSamplingArgs {
    /// The reverse-VPL settings, if asked for (the pipeline checks them and refuses them with
    /// Metropolis).
    pub(super) fn reverse(&self) -> Result<Option<ReverseSettings>> {
        let Some(count) = self.reverse_vpls else {
            return Ok(None);
        };
        if self.vpl_sampling == VplSamplingMethod::Metropolis {
            bail!("--reverse-vpls needs --vpl-sampling standard or bidirectional");
        }
        let d = ReverseSettings::default();
        Ok(Some(ReverseSettings {
            count,
            connections: self.reverse_connections.unwrap_or(d.connections),
            grid: self.camera_grid.unwrap_or(d.grid),
            ..d
        }))
    }
}
