//! `--vpl-sampling`: Keller's walk as it is, or light-path candidates kept by their estimated
//! contribution to what the camera sees (`radiosity::selection`), and what the record says.

use anyhow::{Result, bail};
use radiosity::selection::{SelectionReport, SelectionSettings};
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
}

/// The VPL-sampling options of `ir render`.
#[derive(clap::Args, Debug, Clone)]
pub struct VplSamplingArgs {
    /// Where the VPLs come from: standard (Keller's walk) or bidirectional (walk candidates
    /// kept where the camera looks).
    #[arg(long, value_enum, default_value = "standard")]
    pub vpl_sampling: VplSamplingMethod,
    /// Bidirectional: candidates per kept VPL, in 1..=64 [default: 8].
    #[arg(long, value_name = "K")]
    pub candidates: Option<u32>,
    /// Bidirectional: share of the draws made uniformly over the candidates, in (0, 1]
    /// (keeps the estimate unbiased where the importance misses light) [default: 0.2].
    #[arg(long, value_name = "F")]
    pub uniform_share: Option<f64>,
    /// Bidirectional: side of the jittered grid of camera rays the importance is measured
    /// on, in 1..=256 [default: 16].
    #[arg(long, value_name = "N")]
    pub camera_grid: Option<u32>,
}

impl VplSamplingArgs {
    /// The selection settings (`None`: the standard walk), checked; refuses selection flags
    /// without `--vpl-sampling bidirectional`.
    pub(super) fn settings(&self) -> Result<Option<SelectionSettings>> {
        if self.vpl_sampling == VplSamplingMethod::Standard {
            if self.candidates.is_some()
                || self.uniform_share.is_some()
                || self.camera_grid.is_some()
            {
                bail!(
                    "--candidates, --uniform-share and --camera-grid need --vpl-sampling bidirectional"
                );
            }
            return Ok(None);
        }
        let d = SelectionSettings::default();
        let s = SelectionSettings {
            candidates: self.candidates.unwrap_or(d.candidates),
            uniform: self.uniform_share.unwrap_or(d.uniform),
            grid: self.camera_grid.unwrap_or(d.grid),
            seed: 0,
        };
        s.check()?;
        Ok(Some(s))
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
pub(super) struct SamplingRecord {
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

impl SamplingRecord {
    /// The record of a selection with settings `s` (the last batch's report).
    pub(super) fn new(s: &SelectionSettings, r: &SelectionReport) -> Self {
        Self {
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
        }
    }
}
