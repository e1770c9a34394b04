//! The JSON record of `ir render`, built from serde structs that state what ran.

use serde::Serialize;
use serde_json::Value;

/// The settings of a render as they ran (the `settings` of its JSON record and of its
/// partial files, which `ir merge` compares).
#[derive(Serialize)]
pub(super) struct SettingsRecord {
    pub(super) scene: String,
    pub(super) camera: super::camera::CameraRecord,
    pub(super) backend: &'static str,
    pub(super) gatherer: &'static str,
    pub(super) gather_method: &'static str,
    pub(super) adapter: Option<String>,
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) paths: u32,
    pub(super) bounces: Option<u32>,
    pub(super) absorption: f32,
    pub(super) sequence: &'static str,
    pub(super) clamp: Option<f32>,
    pub(super) aa: &'static str,
    pub(super) passes: u32,
    pub(super) interleave: u32,
    pub(super) compensation: bool,
    pub(super) seed: u64,
}

/// Wall-clock times of a render's phases, in seconds.
#[derive(Serialize)]
pub(super) struct Times {
    pub(super) scene: f64,
    pub(super) walk: f64,
    pub(super) gather: f64,
    pub(super) total: f64,
}

/// The `target` part of the record of a render to an error target.
#[derive(Serialize)]
pub(super) struct TargetRecord {
    pub(super) target_relative_rmse: f64,
    pub(super) met: bool,
    pub(super) batches: u32,
    pub(super) paths_per_batch: u32,
    pub(super) estimated_relative_rmse: f64,
    pub(super) estimates: Vec<f64>,
    pub(super) vpls_total: usize,
    pub(super) estimate_covers: &'static str,
}

/// The `cull` part of the record.
#[derive(Serialize)]
pub(super) struct CullRecord {
    pub(super) input_vpls: usize,
    pub(super) zero_power: usize,
    pub(super) facing_away: usize,
    pub(super) below_threshold: usize,
    pub(super) receivers: usize,
    pub(super) facing_skipped: bool,
    pub(super) threshold_energy_fraction_estimate: f64,
}

impl From<&radiosity::vpl::cull::CullReport> for CullRecord {
    fn from(r: &radiosity::vpl::cull::CullReport) -> Self {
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

/// The JSON record of `ir render`.
#[derive(Serialize)]
pub(super) struct RenderRecord<'a> {
    pub(super) command: &'static str,
    pub(super) settings: &'a SettingsRecord,
    pub(super) triangles: usize,
    pub(super) vpl_count: usize,
    /// Total power (W per channel) of the VPLs gathered.
    pub(super) vpl_power: [f64; 3],
    pub(super) depth_counts: &'a [u64],
    pub(super) vpl_range: Option<[usize; 2]>,
    pub(super) threads: usize,
    pub(super) time_s: Times,
    pub(super) clamped_energy_fraction: f64,
    pub(super) compensated_energy_fraction: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) vpl_sampling: Option<super::vpl_sampling::SamplingRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) reverse_vpls: Option<super::vpl_sampling::ReverseRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) clamp_pilot: Option<ClampRecord>,
    pub(super) shadow_rays: u64,
    pub(super) ns_per_vpl_pixel: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) target: Option<TargetRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) cull: Option<CullRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) lightcuts: Option<super::method::TreeRecord>,
    /// Seconds of a gather's concurrent parts (the GPU gather and the CPU compensation).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub(super) gather_parts_s: std::collections::BTreeMap<&'static str, f64>,
    /// Settings the gatherer chose itself (the GPU's hemicube face and its pilot's error).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub(super) gatherer_choices: std::collections::BTreeMap<&'static str, Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) compare: Option<Value>,
}

/// The `clamp_pilot` part of the record: how the automatic clamp chose its bound.
#[derive(Serialize)]
pub(super) struct ClampRecord {
    /// The bound before the pilot (units of 1/D²).
    pub(super) requested: f32,
    /// The bound the gather used.
    pub(super) chosen: f32,
    pub(super) share_limit: f64,
    pub(super) requested_share_estimate: f64,
    pub(super) share_estimate: f64,
    pub(super) pilot_pairs: usize,
}

impl ClampRecord {
    /// The record of `c`, chosen under `share_limit`.
    pub(super) fn new(c: &radiosity::gather::clamp_pilot::ClampChoice, share_limit: f64) -> Self {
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
