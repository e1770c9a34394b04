//! The record of a render: what ran (the settings as the render fitted and chose them) and
//! what it cost, as serde structs. `ir render` writes it as its JSON record; the `settings`
//! part also goes into partial files, which `ir merge` compares field by field.

use crate::gather::TreeStats;
use crate::gather::clamp_pilot::ClampChoice;
use crate::scene::camera::Camera;
use crate::vpl::bidirectional::{SelectionReport, SelectionSettings};
use crate::vpl::cull::CullReport;
use crate::vpl::metropolis::{MetropolisReport, MetropolisSettings};
use crate::vpl::reverse::{ReverseReport, ReverseSettings};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// The settings of a render as they ran.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct SettingsRecord {
    /// The scene's name, as the caller gave it (empty unless set).
    pub scene: String,
    /// The camera.
    pub camera: CameraRecord,
    /// `cpu` or `gpu`.
    pub backend: &'static str,
    /// The gatherer's name.
    pub gatherer: &'static str,
    /// `brute`, `lightcuts` or `stochastic`.
    pub gather_method: &'static str,
    /// The GPU adapter, if any.
    pub adapter: Option<String>,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Light paths per batch.
    pub paths: u32,
    /// Largest number of bounces.
    pub bounces: Option<u32>,
    /// Keller's `ρ̄` as the walk plan resolved it.
    pub absorption: f32,
    /// The walk's sequence.
    pub sequence: &'static str,
    /// The clamp bound the gather used (units of `1/D²`; `None`: unclamped).
    pub clamp: Option<f32>,
    /// The sub-pixel pattern.
    pub aa: &'static str,
    /// Passes.
    pub passes: u32,
    /// The interleaving tile side that ran.
    pub interleave: u32,
    /// Whether the compensation ran.
    pub compensation: bool,
    /// The seed.
    pub seed: u64,
}

/// The camera a render used.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct CameraRecord {
    position: [f32; 3],
    direction: [f32; 3],
    up: [f32; 3],
    fov_y_deg: f32,
}

impl From<&Camera> for CameraRecord {
    fn from(c: &Camera) -> Self {
        Self {
            position: c.position.to_array(),
            direction: c.direction.to_array(),
            up: c.up.to_array(),
            fov_y_deg: c.fov_y_deg,
        }
    }
}

/// Wall-clock times of a render's phases, in seconds (`scene` and `total` are the caller's:
/// the pipeline leaves them 0).
#[derive(Serialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Times {
    /// Loading the scene.
    pub scene: f64,
    /// Making the VPLs (walk or chain, selection, reverse VPLs, clamp pilot, culling).
    pub walk: f64,
    /// Gathering them.
    pub gather: f64,
    /// The whole command.
    pub total: f64,
}

/// The `target` part: a render to an error target.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct TargetRecord {
    /// The target relative RMSE.
    pub target_relative_rmse: f64,
    /// Whether it was met.
    pub met: bool,
    /// Batches rendered.
    pub batches: u32,
    /// Light paths per batch.
    pub paths_per_batch: u32,
    /// The final estimate.
    pub estimated_relative_rmse: f64,
    /// The estimate after each batch from the second on.
    pub estimates: Vec<f64>,
    /// VPLs of all batches.
    pub vpls_total: usize,
    /// What the estimate covers.
    pub estimate_covers: &'static str,
}

impl TargetRecord {
    /// What to tell the user of a target that was not met (`None` where it was): a render's
    /// warning, and the reason the command line fails after writing the images.
    pub fn unmet(&self) -> Option<String> {
        (!self.met).then(|| {
            format!(
                "the target relative RMSE {} was not met after {} batches (estimate {:.3}%)",
                sampling::float::Shown(self.target_relative_rmse),
                self.batches,
                100.0 * self.estimated_relative_rmse
            )
        })
    }
}

/// The `cull` part.
#[derive(Serialize, Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct CullRecord {
    pub input_vpls: usize,
    pub zero_power: usize,
    pub facing_away: usize,
    pub below_threshold: usize,
    pub receivers: usize,
    pub facing_skipped: bool,
    pub threshold_energy_fraction_estimate: f64,
}

impl From<&CullReport> for CullRecord {
    fn from(r: &CullReport) -> Self {
        Self {
            input_vpls: r.input,
            zero_power: r.zero_power,
            facing_away: r.facing_away,
            below_threshold: r.below_threshold,
            receivers: r.receivers,
            facing_skipped: r.facing_skipped,
            threshold_energy_fraction_estimate: r.threshold_energy_fraction,
        }
    }
}

/// The `clamp_pilot` part: how the automatic clamp chose its bound.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct ClampRecord {
    /// The bound before the pilot (units of `1/D²`).
    pub requested: f32,
    /// The bound the gather used.
    pub chosen: f32,
    /// The largest share of the VPL light the clamp may remove.
    pub share_limit: f64,
    /// The pilot's estimate of the requested bound's share.
    pub requested_share_estimate: f64,
    /// Its estimate of the chosen bound's share.
    pub share_estimate: f64,
    /// VPL–point pairs the estimate rests on.
    pub pilot_pairs: usize,
}

impl ClampRecord {
    /// The record of `c`, chosen under `share_limit`.
    pub fn new(c: &ClampChoice, share_limit: f64) -> Self {
        Self {
            requested: c.requested,
            chosen: c.clamp,
            share_limit,
            requested_share_estimate: c.requested_share,
            share_estimate: c.share,
            pilot_pairs: c.pairs,
        }
    }
}

/// The `vpl_sampling` part: a selection's or a chain's record.
#[derive(Serialize, Clone, Debug, PartialEq)]
#[serde(untagged)]
pub enum SamplingRecord {
    /// The bidirectional selection.
    Bidirectional(SelectionRecord),
    /// The Metropolis chain.
    Metropolis(MetropolisRecord),
}

/// The record of a bidirectional selection (the last batch's).
#[derive(Serialize, Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct SelectionRecord {
    pub method: &'static str,
    pub candidates_per_vpl: u32,
    pub uniform_share: f64,
    pub camera_grid: u32,
    pub camera_points: usize,
    pub candidates: usize,
    pub draws: usize,
    pub kept: usize,
    /// Share of the candidates whose light reaches a camera-visible grid point.
    pub candidates_reaching_camera: f64,
    /// Share of the draws that went to such candidates.
    pub kept_reaching_camera: f64,
}

/// The record of a Metropolis chain (the last batch's).
#[derive(Serialize, Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct MetropolisRecord {
    pub method: &'static str,
    pub chain_length: usize,
    pub large_step: f64,
    pub mutation_size: f64,
    pub camera_grid: u32,
    pub camera_points: usize,
    /// Share of the proposals accepted.
    pub acceptance_rate: f64,
    /// The estimate of `b = E_uniform[f]`, the target's normalisation.
    pub normalisation: f64,
    /// Uniform paths it was estimated from (the pilot and the large steps).
    pub normalisation_samples: usize,
    pub pilot_paths: usize,
    /// Light paths stored (chain states and weighted rejected proposals).
    pub paths: usize,
    pub vpls: usize,
    /// Share of the VPLs whose light reaches a camera-visible grid point.
    pub vpls_reaching_camera: f64,
}

impl SamplingRecord {
    /// The record of a selection with settings `s` and report `r`.
    pub fn selection(s: &SelectionSettings, r: &SelectionReport) -> Self {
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

    /// The record of a chain with settings `m` and report `r`.
    pub fn chain(m: &MetropolisSettings, r: &MetropolisReport) -> Self {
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

/// The `reverse_vpls` part (the last batch's).
#[derive(Serialize, Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct ReverseRecord {
    pub requested: u32,
    pub connections: usize,
    pub camera_grid: u32,
    pub camera_points: usize,
    pub paths_per_point: usize,
    /// Reverse VPLs in the gathered set.
    pub reverse_vpls: usize,
    /// The walk's reflected-VPL density the weights use, per m².
    pub walk_density: f64,
    /// The reverse VPLs' share of the gathered set's power.
    pub power_share: f64,
    /// Their share of the reflected (depth ≥ 1) power.
    pub reflected_power_share: f64,
}

impl ReverseRecord {
    /// The record of reverse VPLs made with settings `s` (report `r`).
    pub fn new(s: &ReverseSettings, r: &ReverseReport) -> Self {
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

/// The `lightcuts` part: the cuts and trees of a tree gather.
#[derive(Serialize, Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct TreeRecord {
    pub method: &'static str,
    /// `passes` or `surfaces`.
    pub shading: &'static str,
    pub lightcut_error: Option<f32>,
    pub max_cut: usize,
    pub cuts: u64,
    pub mean_cut_size: f64,
    pub largest_cut_size: u32,
    pub shadow_rays_per_pixel: f64,
    pub tree_build_s: f64,
    pub tree_bytes: usize,
    /// A map of the cut sizes written beside the image, if the caller wrote one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut_map: Option<Value>,
}

impl TreeRecord {
    pub(crate) fn new(
        method: &crate::gather::TreeMethod,
        shading: crate::gather::TreeShading,
        stats: TreeStats,
        shadow_rays: u64,
        pixels: usize,
    ) -> Self {
        let (name, error, max_cut) = match method {
            crate::gather::TreeMethod::Lightcut(c) => ("lightcuts", Some(c.error), c.max_cut),
            crate::gather::TreeMethod::Stochastic { samples } => ("stochastic", None, *samples),
        };
        Self {
            method: name,
            shading: shading.name(),
            lightcut_error: error,
            max_cut,
            cuts: stats.cuts,
            mean_cut_size: stats.mean_cut,
            largest_cut_size: stats.max_cut,
            shadow_rays_per_pixel: shadow_rays as f64 / pixels.max(1) as f64,
            tree_build_s: stats.build_seconds,
            tree_bytes: stats.bytes,
            cut_map: None,
        }
    }
}

/// The record of a render: the settings that ran and what the render did.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct RenderRecord {
    /// The settings as they ran.
    pub settings: SettingsRecord,
    /// Triangles of the scene.
    pub triangles: usize,
    /// VPLs gathered (summed over the batches of an error target).
    pub vpl_count: usize,
    /// Total power (W per channel) of the VPLs gathered.
    pub vpl_power: [f64; 3],
    /// VPLs per depth of the last batch.
    pub depth_counts: Vec<u64>,
    /// The VPL range gathered (an open range resolved), if not all.
    pub vpl_range: Option<[usize; 2]>,
    /// Worker threads.
    pub threads: usize,
    /// Phase times.
    pub time_s: Times,
    /// Share of the VPL light the clamp removed.
    pub clamped_energy_fraction: f64,
    /// Share the compensation added back.
    pub compensated_energy_fraction: f64,
    /// How the VPLs were sampled, if not by the standard walk.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vpl_sampling: Option<SamplingRecord>,
    /// The reverse VPLs, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reverse_vpls: Option<ReverseRecord>,
    /// The automatic clamp's choice, if it made one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clamp_pilot: Option<ClampRecord>,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Gather time per VPL and pixel, in thread-nanoseconds.
    pub ns_per_vpl_pixel: f64,
    /// The error target, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetRecord>,
    /// The culling, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cull: Option<CullRecord>,
    /// The trees of a tree gather.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lightcuts: Option<TreeRecord>,
    /// Seconds of a gather's concurrent parts (the GPU gather and the CPU compensation).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub gather_parts_s: BTreeMap<&'static str, f64>,
    /// Settings the gatherer chose itself (the GPU's hemicube face and its pilot's error).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub gatherer_choices: BTreeMap<&'static str, Value>,
}
